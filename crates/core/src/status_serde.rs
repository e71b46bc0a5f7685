//! [`Status`] in text form: serde and `FromStr`, by the CSV/JSON spelling
//! of [`Status::as_str`], so result files and configs hold one spelling.

use crate::outcome::Status;

impl std::str::FromStr for Status {
    type Err = String;
    fn from_str(s: &str) -> Result<Status, String> {
        Status::parse(s).ok_or_else(|| format!("unknown status {s:?}"))
    }
}

impl serde::Serialize for Status {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

impl<'de> serde::Deserialize<'de> for Status {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Status, D::Error> {
        let s = String::deserialize(d)?;
        Status::parse(&s).ok_or_else(|| serde::de::Error::custom(format!("unknown status {s:?}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_status_reads_back_from_its_spelling() {
        for s in [
            Status::Optimal,
            Status::TimeLimit,
            Status::MemoryLimit,
            Status::LocalOptimum,
            Status::Heuristic,
            Status::NoSolution,
            Status::Error,
        ] {
            let text = serde_json::to_string(&s).unwrap();
            assert_eq!(text, format!("\"{}\"", s.as_str()));
            assert_eq!(serde_json::from_str::<Status>(&text).unwrap(), s);
            assert_eq!(s.as_str().parse::<Status>(), Ok(s));
        }
        assert!("finished".parse::<Status>().is_err());
    }
}
