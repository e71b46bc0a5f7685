//! [`Status`] in text form: `FromStr` by the CSV/JSON spelling of
//! [`Status::as_str`], which serde's snake_case spelling equals (tested).

use crate::outcome::Status;

impl std::str::FromStr for Status {
    type Err = String;
    fn from_str(s: &str) -> Result<Status, String> {
        Status::parse(s).ok_or_else(|| format!("unknown status {s:?}"))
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
            Status::Interrupted,
        ] {
            let text = serde_json::to_string(&s).unwrap();
            assert_eq!(text, format!("\"{}\"", s.as_str()));
            assert_eq!(serde_json::from_str::<Status>(&text).unwrap(), s);
            assert_eq!(s.as_str().parse::<Status>(), Ok(s));
        }
        assert!("finished".parse::<Status>().is_err());
    }
}
