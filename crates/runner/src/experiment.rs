//! Experiments: a TOML config of instance sizes and methods, run in
//! parallel (each run single-threaded), one CSV row per (instance, method),
//! appended and flushed as each run ends. A rerun skips the rows already
//! there; `--shard I/N` runs a deterministic 1/N of the runs. When every run
//! is done the file is rewritten in canonical order (atomically), so the same
//! config gives the same bytes, times aside, whatever the thread count.

use crate::methods::{run, Method, RunOptions, WarmStart};
use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_core::{Instance, Status};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::{HashMap, HashSet};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Duration;

/// One block of generated instances.
#[derive(Debug, Clone, Deserialize)]
pub struct InstanceBlock {
    pub tasks: usize,
    pub faults: usize,
    pub count: usize,
    /// Methods for this block only (default: the config's methods).
    pub methods: Option<Vec<String>>,
}

/// An experiment config (experiments/*.toml).
#[derive(Debug, Clone, Deserialize)]
pub struct Config {
    pub name: String,
    pub seed: u64,
    pub methods: Vec<String>,
    pub instances: Vec<InstanceBlock>,
    /// Seconds for the MILP (default 600, the paper's).
    pub milp_time_limit: Option<f64>,
    /// Seconds for the exact solver (default: none).
    pub exact_time_limit: Option<f64>,
    /// MIP start of the MILP: none, epc, ls (default none, as in the paper).
    pub milp_warm_start: Option<String>,
}

/// An error of the runner.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    #[error("{}: {message}", path.display())]
    Config { path: PathBuf, message: String },
    #[error("{}: {message}", path.display())]
    Io { path: PathBuf, message: String },
    #[error(transparent)]
    Core(#[from] diagseq_core::Error),
}

/// One row of a result CSV (SPEC section 3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    pub instance: String,
    pub tasks: usize,
    pub faults: usize,
    pub seed: u64,
    pub method: String,
    pub value: Option<f64>,
    pub lower_bound: Option<f64>,
    /// (value - lower_bound) / value, where there is a bound.
    pub gap: Option<f64>,
    pub status: String,
    pub time_s: f64,
    pub message: String,
}

impl Row {
    pub fn key(&self) -> (String, String) {
        (self.instance.clone(), self.method.clone())
    }
}

/// The position of a method in tables and in the canonical row order.
pub fn method_rank(method: &str) -> usize {
    const ORDER: [&str; 9] = [
        "milp",
        "milp-sg",
        "epc",
        "ls",
        "ls-dup",
        "ls-regen",
        "exact",
        "fixed-full",
        "fixed-stop",
    ];
    ORDER
        .iter()
        .position(|&x| x == method)
        .unwrap_or(ORDER.len())
}

/// The canonical order of rows: by size, instance index, then method.
pub fn canonical_sort(rows: &mut [Row]) {
    fn index(name: &str) -> u64 {
        name.rsplit('_')
            .next()
            .and_then(|s| s.parse().ok())
            .unwrap_or(0)
    }
    let m = method_rank;
    rows.sort_by(|a, b| {
        (
            a.tasks,
            a.faults,
            index(&a.instance),
            a.instance.as_str(),
            m(&a.method),
            a.method.as_str(),
        )
            .cmp(&(
                b.tasks,
                b.faults,
                index(&b.instance),
                b.instance.as_str(),
                m(&b.method),
                b.method.as_str(),
            ))
    });
}

/// Reads a config file.
pub fn read_config(path: &Path) -> Result<Config, ExperimentError> {
    let text = std::fs::read_to_string(path).map_err(|e| ExperimentError::Config {
        path: path.into(),
        message: e.to_string(),
    })?;
    let cfg: Config = toml::from_str(&text).map_err(|e| ExperimentError::Config {
        path: path.into(),
        message: e.to_string().replace('\n', " "),
    })?;
    for m in cfg.methods.iter().chain(
        cfg.instances
            .iter()
            .flat_map(|b| b.methods.iter().flatten()),
    ) {
        Method::parse(m).map_err(|message| ExperimentError::Config {
            path: path.into(),
            message,
        })?;
    }
    if let Some(w) = &cfg.milp_warm_start {
        WarmStart::parse(w).map_err(|message| ExperimentError::Config {
            path: path.into(),
            message,
        })?;
    }
    for (i, b) in cfg.instances.iter().enumerate() {
        GeneratorConfig::new(b.tasks, b.faults, cfg.seed)
            .check()
            .map_err(|e| ExperimentError::Config {
                path: path.into(),
                message: format!(
                    "instances[{i}] (tasks = {}, faults = {}): {e}",
                    b.tasks, b.faults
                ),
            })?;
    }
    Ok(cfg)
}

/// Options of one experiment run.
#[derive(Debug, Clone)]
pub struct ExperimentOptions {
    pub out: PathBuf,
    pub jobs: usize,
    /// (I, N): run only the runs with index % N == I - 1.
    pub shard: Option<(usize, usize)>,
    pub milp_time_limit: Option<f64>,
    pub exact_time_limit: Option<f64>,
    pub progress: bool,
}

struct Job {
    instance: usize,
    method: Method,
}

/// Reads a result CSV (missing file: no rows).
pub fn read_rows(path: &Path) -> Result<Vec<Row>, ExperimentError> {
    if !path.exists() {
        return Ok(Vec::new());
    }
    let mut bytes = std::fs::read(path).map_err(|e| ExperimentError::Io {
        path: path.into(),
        message: e.to_string(),
    })?;
    // Every finished row ends in a newline: a last line without one was cut
    // by a crash mid-write, and is dropped (its run is then done again).
    if bytes.last().is_some_and(|&b| b != b'\n') {
        let keep = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        bytes.truncate(keep);
    }
    let mut r = csv::Reader::from_reader(bytes.as_slice());
    let mut rows = Vec::new();
    for (i, rec) in r.deserialize::<Row>().enumerate() {
        match rec {
            Ok(row) => rows.push(row),
            Err(e) => {
                return Err(ExperimentError::Io {
                    path: path.into(),
                    message: format!("row {}: {e}", i + 2),
                })
            }
        }
    }
    Ok(rows)
}

/// Writes rows as CSV, atomically.
pub fn write_rows(path: &Path, rows: &[Row]) -> Result<(), ExperimentError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(|e| ExperimentError::Io {
            path: path.into(),
            message: e.to_string(),
        })?;
    }
    let bytes = w.into_inner().map_err(|e| ExperimentError::Io {
        path: path.into(),
        message: e.to_string(),
    })?;
    diagseq_core::write::write_atomic(path, &bytes)?;
    Ok(())
}

/// Flags rows that contradict a proven optimum (a value below it).
pub fn cross_check(rows: &mut [Row]) {
    let mut optimum: HashMap<String, f64> = HashMap::new();
    for r in rows.iter() {
        if r.status == "optimal" {
            if let Some(v) = r.value {
                let e = optimum.entry(r.instance.clone()).or_insert(v);
                *e = e.min(v);
            }
        }
    }
    for r in rows.iter_mut() {
        if let (Some(v), Some(&opt)) = (r.value, optimum.get(&r.instance)) {
            if v < opt * (1.0 - 1e-6) && r.status != "error" {
                r.message = format!("value {v} is below the proven optimum {opt}");
                r.status = "error".into();
            }
        }
        if let (Some(lb), Some(&opt)) = (r.lower_bound, optimum.get(&r.instance)) {
            if lb > opt * (1.0 + 1e-6) && r.status != "error" {
                r.message = format!("lower bound {lb} is above the proven optimum {opt}");
                r.status = "error".into();
            }
        }
    }
}

/// Runs (the rest of) an experiment; returns the rows of the whole file.
pub fn run_experiment(cfg: &Config, opts: &ExperimentOptions) -> Result<Vec<Row>, ExperimentError> {
    std::fs::create_dir_all(&opts.out).map_err(|e| ExperimentError::Io {
        path: opts.out.clone(),
        message: e.to_string(),
    })?;
    let csv_path = opts.out.join("runs.csv");
    let mut instances: Vec<Instance> = Vec::new();
    let mut jobs = Vec::new();
    for block in &cfg.instances {
        let g = GeneratorConfig::new(block.tasks, block.faults, cfg.seed);
        let methods = block.methods.as_ref().unwrap_or(&cfg.methods);
        for i in 1..=block.count {
            instances.push(generate(&g, i)?);
            for m in methods {
                let method = Method::parse(m).map_err(|message| ExperimentError::Config {
                    path: "config".into(),
                    message,
                })?;
                jobs.push(Job {
                    instance: instances.len() - 1,
                    method,
                });
            }
        }
    }
    let jobs: Vec<Job> = jobs
        .into_iter()
        .enumerate()
        .filter(|(i, _)| opts.shard.is_none_or(|(s, n)| i % n == s - 1))
        .map(|(_, j)| j)
        .collect();
    let existing = read_rows(&csv_path)?;
    let done: HashSet<(String, String)> = existing.iter().map(Row::key).collect();
    let todo: Vec<&Job> = jobs
        .iter()
        .filter(|j| {
            !done.contains(&(
                instances[j.instance].name().to_string(),
                j.method.name().to_string(),
            ))
        })
        .collect();
    // Rewrite what is there (drops a half-written last row), then append.
    write_rows(&csv_path, &existing)?;
    let file = std::fs::OpenOptions::new()
        .append(true)
        .open(&csv_path)
        .map_err(|e| ExperimentError::Io {
            path: csv_path.clone(),
            message: e.to_string(),
        })?;
    let header_needed = existing.is_empty();
    let writer = Mutex::new((
        csv::WriterBuilder::new()
            .has_headers(header_needed)
            .from_writer(file),
        0usize,
    ));
    let bar = if opts.progress {
        ProgressBar::new(todo.len() as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:30}] {pos}/{len} runs, ETA {eta} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    if !done.is_empty() {
        eprintln!(
            "{}: {} runs already done, {} to go",
            csv_path.display(),
            existing.len(),
            todo.len()
        );
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.max(1))
        .build()
        .map_err(|e| ExperimentError::Io {
            path: opts.out.clone(),
            message: e.to_string(),
        })?;
    let milp_limit = opts
        .milp_time_limit
        .or(cfg.milp_time_limit)
        .unwrap_or(600.0);
    let exact_limit = opts.exact_time_limit.or(cfg.exact_time_limit);
    let warm = cfg
        .milp_warm_start
        .as_deref()
        .map(WarmStart::parse)
        .transpose()
        .ok()
        .flatten()
        .unwrap_or(WarmStart::None);
    let write_error: Mutex<Option<String>> = Mutex::new(None);
    pool.install(|| {
        todo.par_iter().for_each(|job| {
            let inst = &instances[job.instance];
            let mut ro = RunOptions {
                warm_start: warm,
                seed: cfg.seed,
                ..RunOptions::default()
            };
            ro.time_limit = match job.method {
                Method::Milp { .. } => Some(Duration::from_secs_f64(milp_limit)),
                Method::Exact => exact_limit.map(Duration::from_secs_f64),
                _ => None,
            };
            let start = std::time::Instant::now();
            // The columns every row has; the outcome's or the error's after.
            let mut row = Row {
                instance: inst.name().into(),
                tasks: inst.n_tasks(),
                faults: inst.n_faults(),
                seed: cfg.seed,
                method: job.method.name().into(),
                value: None,
                lower_bound: None,
                gap: None,
                status: Status::Error.as_str().into(),
                time_s: 0.0,
                message: String::new(),
            };
            match run(inst, job.method, &ro) {
                Ok(o) => {
                    row.gap = match (o.value, o.lower_bound) {
                        (Some(v), Some(lb)) if v > 0.0 => Some(((v - lb) / v).max(0.0)),
                        (Some(_), Some(_)) => Some(0.0),
                        _ => None,
                    };
                    row.value = o.value;
                    row.lower_bound = o.lower_bound;
                    row.status = o.status.as_str().into();
                    row.time_s = o.time_s;
                }
                Err(e) => {
                    row.time_s = start.elapsed().as_secs_f64();
                    row.message = e.to_string();
                }
            }
            let mut w = writer.lock().unwrap_or_else(|p| p.into_inner());
            let res =
                w.0.serialize(&row)
                    .and_then(|_| w.0.flush().map_err(csv::Error::from));
            if let Err(e) = res {
                *write_error.lock().unwrap_or_else(|p| p.into_inner()) = Some(e.to_string());
            }
            w.1 += 1;
            bar.set_message(format!("{} {}", row.instance, row.method));
            bar.inc(1);
        });
    });
    bar.finish_and_clear();
    drop(writer);
    if let Some(e) = write_error.into_inner().unwrap_or(None) {
        return Err(ExperimentError::Io {
            path: csv_path,
            message: e,
        });
    }
    let mut rows = read_rows(&csv_path)?;
    cross_check(&mut rows);
    canonical_sort(&mut rows);
    write_rows(&csv_path, &rows)?;
    Ok(rows)
}

/// Joins shard CSVs: the rows of all, one per (instance, method), in
/// canonical order.
pub fn merge(inputs: &[PathBuf]) -> Result<Vec<Row>, ExperimentError> {
    let mut seen = HashSet::new();
    let mut rows = Vec::new();
    for p in inputs {
        if !p.exists() {
            return Err(ExperimentError::Io {
                path: p.clone(),
                message: "no such file".into(),
            });
        }
        for r in read_rows(p)? {
            if seen.insert(r.key()) {
                rows.push(r);
            }
        }
    }
    cross_check(&mut rows);
    canonical_sort(&mut rows);
    Ok(rows)
}

/// Writes a `Write` sink's worth of text, for reports.
pub fn write_text(path: &Path, text: &str) -> Result<(), ExperimentError> {
    let mut buf = Vec::new();
    let _ = buf.write_all(text.as_bytes());
    diagseq_core::write::write_atomic(path, &buf)?;
    Ok(())
}
