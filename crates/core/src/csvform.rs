//! The CSV form of an instance, for spreadsheet users (SPEC section 3).
//!
//! Two files:
//! - a signature table, header `fault,probability,<task names...>`, one row
//!   per fault with its prior and a 0/1 cell per task ('1' = fail);
//! - a square duration matrix, header `from,home,<task names...>`, one row
//!   per position (`home` first, then the tasks in the same order).

use crate::error::Error;
use crate::instance::{Instance, InstanceData, ValidateOptions};
use serde_json::Map;
use std::path::Path;

fn csv_err(path: &Path, message: String) -> Error {
    Error::Format {
        path: path.to_path_buf(),
        message,
    }
}

fn records(path: &Path, text: &str) -> Result<Vec<csv::StringRecord>, Error> {
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    r.records()
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| csv_err(path, format!("malformed CSV: {e}")))
}

fn number(path: &Path, line: usize, column: &str, cell: &str) -> Result<f64, Error> {
    cell.parse::<f64>().map_err(|_| {
        csv_err(
            path,
            format!("line {line}, column {column:?}: {cell:?} is not a number"),
        )
    })
}

/// Reads the two CSV files into instance data (not yet validated).
pub fn instance_data_from_csv(
    name: &str,
    signatures_path: &Path,
    signatures: &str,
    durations_path: &Path,
    durations: &str,
) -> Result<InstanceData, Error> {
    let sp = signatures_path;
    let rows = records(sp, signatures)?;
    let header = rows
        .first()
        .ok_or_else(|| csv_err(sp, "the file is empty (expected a header row)".into()))?;
    if header.len() < 3
        || !header[0].eq_ignore_ascii_case("fault")
        || !header[1].eq_ignore_ascii_case("probability")
    {
        return Err(csv_err(
            sp,
            format!(
                "line 1: header {:?} must be fault,probability,<task names...>",
                header.iter().collect::<Vec<_>>().join(",")
            ),
        ));
    }
    let tasks: Vec<String> = header.iter().skip(2).map(str::to_string).collect();
    let mut faults = Vec::new();
    for (i, r) in rows.iter().enumerate().skip(1) {
        let line = i + 1;
        if r.len() != header.len() {
            return Err(csv_err(
                sp,
                format!(
                    "line {line}: has {} cells, the header has {}",
                    r.len(),
                    header.len()
                ),
            ));
        }
        let p = number(sp, line, "probability", &r[1])?;
        let mut sig = String::with_capacity(tasks.len());
        for (j, cell) in r.iter().skip(2).enumerate() {
            match cell {
                "0" | "1" => sig.push_str(cell),
                other => {
                    return Err(csv_err(
                        sp,
                        format!(
                            "line {line}, column {:?}: {other:?} is not 0 or 1",
                            tasks[j]
                        ),
                    ))
                }
            }
        }
        faults.push((r[0].to_string(), p, sig));
    }

    let dp = durations_path;
    let rows = records(dp, durations)?;
    let header = rows
        .first()
        .ok_or_else(|| csv_err(dp, "the file is empty (expected a header row)".into()))?;
    let expected: Vec<String> = std::iter::once("from".to_string())
        .chain(std::iter::once("home".to_string()))
        .chain(tasks.iter().cloned())
        .collect();
    let got: Vec<String> = header.iter().map(str::to_string).collect();
    if got != expected {
        return Err(csv_err(
            dp,
            format!(
                "line 1: header {:?} must be {:?} (the tasks of {})",
                got.join(","),
                expected.join(","),
                sp.display()
            ),
        ));
    }
    let mut matrix = Vec::new();
    for (i, r) in rows.iter().enumerate().skip(1) {
        let line = i + 1;
        let want = &expected[i];
        if r.is_empty() || &r[0] != want.as_str() {
            return Err(csv_err(
                dp,
                format!(
                    "line {line}: row label {:?}, expected {want:?}",
                    r.get(0).unwrap_or("")
                ),
            ));
        }
        if r.len() != expected.len() {
            return Err(csv_err(
                dp,
                format!(
                    "line {line}: has {} cells, the header has {}",
                    r.len(),
                    expected.len()
                ),
            ));
        }
        let row = r
            .iter()
            .skip(1)
            .zip(expected.iter().skip(1))
            .map(|(c, col)| number(dp, line, col, c))
            .collect::<Result<Vec<f64>, _>>()?;
        matrix.push(row);
        if i + 1 >= expected.len() && rows.len() > expected.len() {
            return Err(csv_err(
                dp,
                format!(
                    "line {}: more rows than positions (home + {} tasks)",
                    line + 1,
                    tasks.len()
                ),
            ));
        }
    }
    Ok(InstanceData {
        name: name.to_string(),
        tasks,
        faults,
        durations: matrix,
        ambiguity_groups: false,
        max_faults: None,
        uncertain: Default::default(),
        extra: Map::new(),
    })
}

/// Reads and validates an instance from its two CSV files.
pub fn read_instance_csv(
    name: &str,
    signatures: &Path,
    durations: &Path,
    opts: ValidateOptions,
) -> Result<(Instance, Vec<String>), Error> {
    let s = crate::json::read_text(signatures)?;
    let d = crate::json::read_text(durations)?;
    let data = instance_data_from_csv(name, signatures, &s, durations, &d)?;
    Instance::new(data, opts).map_err(|source| Error::Instance {
        path: signatures.to_path_buf(),
        error: source,
    })
}

fn write_row(out: &mut String, cells: impl IntoIterator<Item = String>) {
    let mut w = csv::WriterBuilder::new().from_writer(Vec::new());
    let cells: Vec<String> = cells.into_iter().collect();
    let _ = w.write_record(&cells);
    if let Ok(bytes) = w.into_inner() {
        out.push_str(&String::from_utf8_lossy(&bytes));
    }
}

/// The signature table and the duration matrix as CSV text.
pub fn instance_to_csv(instance: &Instance) -> (String, String) {
    let mut s = String::new();
    write_row(
        &mut s,
        ["fault".to_string(), "probability".to_string()]
            .into_iter()
            .chain(instance.tasks().iter().cloned()),
    );
    for f in instance.faults() {
        write_row(
            &mut s,
            [f.name.clone(), f.probability.to_string()]
                .into_iter()
                .chain(
                    f.signature
                        .iter()
                        .map(|&b| if b { "1" } else { "0" }.to_string()),
                ),
        );
    }
    let mut d = String::new();
    write_row(
        &mut d,
        ["from".to_string(), "home".to_string()]
            .into_iter()
            .chain(instance.tasks().iter().cloned()),
    );
    let n1 = instance.n_tasks() + 1;
    for i in 0..n1 {
        write_row(
            &mut d,
            std::iter::once(instance.position_name(i).to_string())
                .chain((0..n1).map(|j| instance.t(i, j).to_string())),
        );
    }
    (s, d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::instance::build::*;

    #[test]
    fn csv_form_round_trips() {
        let inst = instance(
            "c",
            &["00", "01", "11"],
            &[0.5, 0.25, 0.25],
            vec![
                vec![0.0, 1.5, 2.0],
                vec![1.0, 0.0, 0.75],
                vec![2.0, 0.5, 0.0],
            ],
        )
        .unwrap();
        let (s, d) = instance_to_csv(&inst);
        assert!(
            s.starts_with("fault,probability,T1,T2\nF1,0.5,0,0\n"),
            "{s}"
        );
        let data =
            instance_data_from_csv("c", Path::new("s.csv"), &s, Path::new("d.csv"), &d).unwrap();
        assert_eq!(data.faults, inst.to_data().faults);
        assert_eq!(data.durations, inst.to_data().durations);
    }

    #[test]
    fn a_bad_header_or_cell_names_the_file_and_line() {
        let e = instance_data_from_csv(
            "c",
            Path::new("s.csv"),
            "name,p,A\nx,1,0\n",
            Path::new("d.csv"),
            "",
        )
        .unwrap_err()
        .to_string();
        assert!(e.starts_with("s.csv: line 1: header"), "{e}");
        let e = instance_data_from_csv(
            "c",
            Path::new("s.csv"),
            "fault,probability,A\nx,1,2\n",
            Path::new("d.csv"),
            "",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("line 2, column \"A\": \"2\" is not 0 or 1"),
            "{e}"
        );
        let e = instance_data_from_csv(
            "c",
            Path::new("s.csv"),
            "fault,probability,A\nx,1,0\n",
            Path::new("d.csv"),
            "from,home,B\nhome,0,1\nB,1,0\n",
        )
        .unwrap_err()
        .to_string();
        assert!(e.starts_with("d.csv: line 1: header"), "{e}");
    }
}
