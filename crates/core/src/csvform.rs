//! The CSV form of an instance, for spreadsheet users (SPEC section 3).
//!
//! Two files:
//! - a signature table, header `fault,probability,<task names...>`, one row
//!   per fault with its prior and a 0/1 cell per task ('1' = fail);
//! - a square duration matrix, header `from,home,<positions...>`, one row
//!   per position (`home` first, then the positions in the same order). The
//!   positions are the robotic tasks in task order; with poses (SPEC 7.1)
//!   they are the poses in file order, and a second row
//!   `task,,<the task of each pose>` follows the header. Stationary tasks
//!   (SPEC 7.2) have no row or column: each is a row
//!   `stationary,<task>,<duration>` after the matrix.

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

/// The line of `text` (1-based) a CSV record read from it starts on. The
/// csv reader's own position counts the blank lines it skipped before the
/// record inconsistently, so the line is counted here from the record's
/// byte offset, past those blank lines.
pub fn record_line(text: &[u8], pos: &csv::Position) -> u64 {
    let from = (pos.byte() as usize).min(text.len());
    let start = from
        + text[from..]
            .iter()
            .take_while(|&&b| b == b'\n' || b == b'\r')
            .count();
    1 + text[..start].iter().filter(|&&b| b == b'\n').count() as u64
}

/// A CSV record deserialized by its header; an error names the column and
/// its value, not csv's field index (the caller adds the file and line).
pub fn deserialize_record<T: serde::de::DeserializeOwned>(
    rec: &csv::StringRecord,
    headers: &csv::StringRecord,
) -> Result<T, String> {
    rec.deserialize(Some(headers)).map_err(|e| match e.kind() {
        csv::ErrorKind::Deserialize { err, .. } => match err.field() {
            Some(f) => format!(
                "column {} = {:?}: {}",
                headers.get(f as usize).unwrap_or("?"),
                rec.get(f as usize).unwrap_or(""),
                err.kind()
            ),
            None => err.kind().to_string(),
        },
        _ => e.to_string(),
    })
}

/// Refuses the first cell of `cells` (column, value if any) that is
/// negative or not finite.
pub fn non_negative_cells(cells: &[(&str, Option<f64>)]) -> Result<(), String> {
    match cells
        .iter()
        .find_map(|&(c, v)| v.filter(|v| !(v.is_finite() && *v >= 0.0)).map(|v| (c, v)))
    {
        Some((column, v)) => Err(format!(
            "column {column} = {v}: must be a finite number >= 0"
        )),
        None => Ok(()),
    }
}

/// The file line a record starts on, else `counted`.
fn line_of(text: &str, r: &csv::StringRecord, counted: usize) -> usize {
    r.position()
        .map_or(counted, |p| record_line(text.as_bytes(), p) as usize)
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
                "line {}: header {:?} must be fault,probability,<task names...>",
                line_of(signatures, header, 1),
                header.iter().collect::<Vec<_>>().join(",")
            ),
        ));
    }
    let tasks: Vec<String> = header.iter().skip(2).map(str::to_string).collect();
    let mut faults = Vec::new();
    for (i, r) in rows.iter().enumerate().skip(1) {
        let line = line_of(signatures, r, i + 1);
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

    let (durations, poses, stationary) = read_durations(durations_path, durations, &tasks, sp)?;
    Ok(InstanceData {
        name: name.to_string(),
        tasks,
        faults,
        durations,
        poses,
        stationary,
        extra: Map::new(),
        ..InstanceData::default()
    })
}

/// The durations file's trailing `stationary,TASK,DURATION` rows.
fn read_stationary_rows(
    dp: &Path,
    text: &str,
    rows: &[csv::StringRecord],
    first_line: usize,
) -> Result<Vec<(String, f64)>, Error> {
    let mut out = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        let line = line_of(text, r, first_line + i);
        if r.len() != 3 || &r[0] != "stationary" {
            return Err(csv_err(
                dp,
                format!(
                    "line {line}: after the matrix, expected a row stationary,TASK,DURATION, found {:?}",
                    r.iter().collect::<Vec<_>>().join(",")
                ),
            ));
        }
        out.push((r[1].to_string(), number(dp, line, "DURATION", &r[2])?));
    }
    Ok(out)
}

/// The durations file's content: the matrix, the poses, the stationary tasks.
type DurationsPart = (
    Vec<Vec<f64>>,
    Option<Vec<(String, String)>>,
    Vec<(String, f64)>,
);

/// The matrix and what its positions are: the header names the positions
/// (robotic tasks in task order, or poses), an optional `task` row gives
/// each pose's task, and `stationary` rows follow the matrix.
fn read_durations(
    dp: &Path,
    text: &str,
    tasks: &[String],
    sp: &Path,
) -> Result<DurationsPart, Error> {
    let rows = records(dp, text)?;
    let header = rows
        .first()
        .ok_or_else(|| csv_err(dp, "the file is empty (expected a header row)".into()))?;
    if header.len() < 2 || &header[0] != "from" || &header[1] != "home" {
        return Err(csv_err(
            dp,
            format!(
                "line {}: header {:?} must be from,home,<positions: the robotic tasks of {}, or the poses>",
                line_of(text, header, 1),
                header.iter().collect::<Vec<_>>().join(","),
                sp.display()
            ),
        ));
    }
    let expected: Vec<String> = header.iter().map(str::to_string).collect();
    let has_task_row = rows.get(1).is_some_and(|r| r.get(0) == Some("task"));
    let poses = if has_task_row {
        let r = &rows[1];
        if r.len() != expected.len() || !r[1].is_empty() {
            return Err(csv_err(
                dp,
                format!(
                    "line {}: the task row must be task,,<the task of each pose> (one cell per column)",
                    line_of(text, r, 2)
                ),
            ));
        }
        Some(
            expected
                .iter()
                .skip(2)
                .zip(r.iter().skip(2))
                .map(|(p, t)| (p.clone(), t.to_string()))
                .collect(),
        )
    } else {
        None
    };
    let skip = 1 + usize::from(has_task_row);
    let n_rows = expected.len() - 1;
    let matrix_rows = rows.iter().skip(skip).take(n_rows).collect::<Vec<_>>();
    let stationary = read_stationary_rows(
        dp,
        text,
        rows.get(skip + n_rows..).unwrap_or(&[]),
        skip + n_rows + 1,
    )?;
    if poses.is_none() {
        let robotic: Vec<&String> = tasks
            .iter()
            .filter(|t| !stationary.iter().any(|(s, _)| s == *t))
            .collect();
        let got: Vec<&String> = expected.iter().skip(2).collect();
        if got != robotic {
            return Err(csv_err(
                dp,
                format!(
                    "line {}: header {:?} must be from,home,{} (the tasks of {} that are not stationary, in order)",
                    line_of(text, header, 1),
                    expected.join(","),
                    robotic.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(","),
                    sp.display()
                ),
            ));
        }
    }
    let matrix = read_matrix_rows(dp, text, &matrix_rows, &expected, skip)?;
    Ok((matrix, poses, stationary))
}

/// The matrix rows (`skip` lines after the file's start): each labelled with
/// its position (`expected`: the header's cells) and as wide as the header.
fn read_matrix_rows(
    dp: &Path,
    text: &str,
    matrix_rows: &[&csv::StringRecord],
    expected: &[String],
    skip: usize,
) -> Result<Vec<Vec<f64>>, Error> {
    let mut matrix = Vec::new();
    for (i, r) in matrix_rows.iter().enumerate() {
        let line = line_of(text, r, skip + i + 1);
        let want = &expected[i + 1];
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
    }
    Ok(matrix)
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
    Instance::new(data, opts).map_err(|source| {
        if !source.concerns_durations() {
            return Error::Instance {
                path: signatures.to_path_buf(),
                error: source,
            };
        }
        match durations_line(&d, &source) {
            Some(line) => csv_err(durations, format!("line {line}: {source}")),
            None => Error::Instance {
                path: durations.to_path_buf(),
                error: source,
            },
        }
    })
}

/// The line of the durations file that a pose or stationary error is
/// about: the task row (a pose's task), the header (the poses' names), the
/// stationary task's row (the last of its rows for a repeated one).
fn durations_line(text: &str, e: &crate::error::ValidationError) -> Option<usize> {
    use crate::error::ValidationError as V;
    let rows = records(Path::new(""), text).ok()?;
    let line = |r: &csv::StringRecord| line_of(text, r, 0);
    let stationary_row = |task: &str| {
        rows.iter()
            .rev()
            .find(|r| r.get(0) == Some("stationary") && r.get(1) == Some(task))
            .map(line)
    };
    let task_row = || rows.get(1).filter(|r| r.get(0) == Some("task")).map(line);
    match e {
        V::PoseUnknownTask { .. } | V::StationaryWithPose { .. } => task_row(),
        V::TaskWithoutPose { .. } => task_row().or_else(|| rows.first().map(line)),
        V::EmptyName { field } if field.starts_with("poses[") => rows.first().map(line),
        V::DuplicateName { field: "poses", .. } => rows.first().map(line),
        V::DuplicateName {
            field: "stationary",
            name,
        } => stationary_row(name),
        V::StationaryUnknownTask { task } | V::BadStationaryDuration { task, .. } => {
            stationary_row(task)
        }
        _ => None,
    }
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
    let n1 = instance.n_positions();
    write_row(
        &mut d,
        ["from".to_string()]
            .into_iter()
            .chain((0..n1).map(|i| instance.position_name(i).to_string())),
    );
    if let Some(p) = instance.poses() {
        write_row(
            &mut d,
            ["task".to_string(), String::new()]
                .into_iter()
                .chain((0..p.len()).map(|j| instance.tasks()[p.task(j)].clone())),
        );
    }
    for i in 0..n1 {
        write_row(
            &mut d,
            std::iter::once(instance.position_name(i).to_string())
                .chain((0..n1).map(|j| instance.t(i, j).to_string())),
        );
    }
    for (task, duration) in instance.stationary() {
        write_row(
            &mut d,
            ["stationary".to_string(), task.clone(), duration.to_string()],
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

    /// The error of reading the CSV pair s.csv (`signatures`) and d.csv
    /// (`durations`).
    fn pair_error(signatures: &str, durations: &str) -> String {
        instance_data_from_csv(
            "c",
            Path::new("s.csv"),
            signatures,
            Path::new("d.csv"),
            durations,
        )
        .unwrap_err()
        .to_string()
    }

    #[test]
    fn a_bad_header_or_cell_names_the_file_and_line() {
        let e = pair_error("name,p,A\nx,1,0\n", "");
        assert!(e.starts_with("s.csv: line 1: header"), "{e}");
        let e = pair_error("fault,probability,A\nx,1,2\n", "");
        assert!(
            e.contains("line 2, column \"A\": \"2\" is not 0 or 1"),
            "{e}"
        );
        let e = pair_error(
            "fault,probability,A\nx,1,0\n",
            "from,home,B\nhome,0,1\nB,1,0\n",
        );
        assert!(e.starts_with("d.csv: line 1: header"), "{e}");
        // A blank line does not shift the line named.
        let e = pair_error("fault,probability,A\n\nx,0.5,0\n\ny,0.5,2\n", "");
        assert!(e.contains("line 5, column \"A\""), "{e}");
        let e = pair_error("\nname,p,A\nx,1,0\n", "");
        assert!(e.starts_with("s.csv: line 2: header"), "{e}");
    }
}
