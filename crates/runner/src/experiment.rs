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
use std::collections::{BTreeSet, HashMap, HashSet};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Duration;

/// One block of generated instances.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct InstanceBlock {
    pub tasks: usize,
    pub faults: usize,
    pub count: usize,
    /// Methods for this block only (default: the config's methods).
    pub methods: Option<Vec<Method>>,
    /// Up to this many poses per robotic task (the generator's `--poses`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub poses: Option<usize>,
    /// This many stationary software tasks (the generator's `--stationary`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stationary: Option<usize>,
}

impl InstanceBlock {
    /// The generator's settings of this block.
    pub fn generator(&self, seed: u64) -> GeneratorConfig {
        let mut g = GeneratorConfig::new(self.tasks, self.faults, seed);
        g.pose_model = self
            .poses
            .filter(|&p| p > 0)
            .map(diagseq_core::generator::extend::PoseModel::new);
        g.stationary = self.stationary.unwrap_or(0);
        g
    }
}

/// An experiment config (experiments/*.toml). Unknown keys are an error
/// (a typo such as `milp_time_limt` would otherwise run with the default).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Config {
    pub name: String,
    pub seed: u64,
    pub methods: Vec<Method>,
    pub instances: Vec<InstanceBlock>,
    /// Seconds for the MILP (default 600, the paper's).
    pub milp_time_limit: Option<f64>,
    /// Seconds for the exact solver (default: none).
    pub exact_time_limit: Option<f64>,
    /// Seconds for every other method that takes a limit (EPC, the local
    /// searches, the rollout, best; default: none). Under a limit a
    /// heuristic returns the best tree found by then.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heuristic_time_limit: Option<f64>,
    /// MIP start of the MILP: none, epc, ls (default none: our inference of
    /// the paper's run, which does not say).
    pub milp_warm_start: Option<WarmStart>,
}

/// The MILP's time limit when neither the config nor the command line sets
/// one: the paper's 600 s.
pub const DEFAULT_MILP_TIME_LIMIT: f64 = 600.0;

/// The longest time limit a config may set, in seconds.
pub const MAX_TIME_LIMIT: f64 = 1e9;

/// An error of the runner.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    #[error("{}: {message}", path.display())]
    Config { path: PathBuf, message: String },
    #[error("{}: {message}", path.display())]
    Io { path: PathBuf, message: String },
    #[error("{}: {message}", path.display())]
    Folder { path: PathBuf, message: String },
    #[error("{first} and {second}: conflicting rows for {instance} {method}: {what}")]
    Conflict {
        first: String,
        second: String,
        instance: String,
        method: String,
        what: String,
    },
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
    pub status: Status,
    pub time_s: f64,
    pub message: String,
    /// The first 16 hex digits of the SHA-256 of the instance's JSON: what
    /// identifies the instance whatever its name (empty in older files).
    #[serde(default)]
    pub digest: String,
    /// The method's settings that change its result (time limits, MIP
    /// start), as `key=value;...` (empty where none apply).
    #[serde(default)]
    pub settings: String,
}

/// What identifies a run: the instance's content, the method and its settings.
pub type RunKey = (String, String, String);

impl Row {
    /// The run this row is the result of.
    pub fn key(&self) -> RunKey {
        (
            self.digest.clone(),
            self.method.clone(),
            self.settings.clone(),
        )
    }

    /// Whether two rows report the same result (times and messages aside).
    pub fn same_result(&self, other: &Row) -> bool {
        let close = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(x), Some(y)) => diagseq_core::values_agree(x, y, 1e-9),
            (None, None) => true,
            _ => false,
        };
        self.instance == other.instance
            && self.status == other.status
            && close(self.value, other.value)
            && close(self.lower_bound, other.lower_bound)
    }
}

/// The content digest of an instance (see [`Row::digest`]).
pub fn instance_digest(inst: &Instance) -> String {
    use sha2::{Digest, Sha256};
    let d = Sha256::digest(diagseq_core::json::instance_to_string(inst).as_bytes());
    d.iter().take(8).map(|b| format!("{b:02x}")).collect()
}

/// The position of a method in tables and in the canonical row order.
pub use crate::methods::method_rank;

/// The canonical order of rows: by size, instance index, then method.
pub fn canonical_sort(rows: &mut [Row]) {
    fn index(name: &str) -> u64 {
        name.rsplit('_')
            .next()
            .and_then(|s| s.parse().ok())
            .unwrap_or(0)
    }
    rows.sort_by_cached_key(|r| {
        (
            r.tasks,
            r.faults,
            index(&r.instance),
            r.instance.clone(),
            method_rank(&r.method),
            r.method.clone(),
            r.settings.clone(),
        )
    });
}

fn config_error(path: &Path, message: String) -> ExperimentError {
    ExperimentError::Config {
        path: path.into(),
        message,
    }
}

/// A TOML error as one line: `line L, column C: message`.
fn toml_message(text: &str, e: &toml::de::Error) -> String {
    let msg = e.message().trim().replace('\n', " ");
    match e.span() {
        Some(span) => {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
            format!("line {line}, column {col}: invalid TOML: {msg}")
        }
        None => format!("invalid TOML: {msg}"),
    }
}

/// Reads a config file: unknown keys, bad methods, bad limits and sizes
/// the generator cannot make are refused here, before any run.
pub fn read_config(path: &Path) -> Result<Config, ExperimentError> {
    let text = std::fs::read_to_string(path).map_err(|e| config_error(path, e.to_string()))?;
    let cfg: Config =
        toml::from_str(&text).map_err(|e| config_error(path, toml_message(&text, &e)))?;
    for (key, v) in [
        ("milp_time_limit", cfg.milp_time_limit),
        ("exact_time_limit", cfg.exact_time_limit),
        ("heuristic_time_limit", cfg.heuristic_time_limit),
    ] {
        if let Some(t) = v {
            if !(t.is_finite() && t > 0.0 && t <= MAX_TIME_LIMIT) {
                return Err(config_error(
                    path,
                    format!("{key} = {t}: must be a positive number of seconds, at most {MAX_TIME_LIMIT:e}"),
                ));
            }
        }
    }
    if cfg.methods.is_empty() {
        return Err(config_error(path, "methods: the list is empty".into()));
    }
    for (i, b) in cfg.instances.iter().enumerate() {
        let at = format!(
            "instances[{i}] (tasks = {}, faults = {})",
            b.tasks, b.faults
        );
        if b.count == 0 {
            return Err(config_error(
                path,
                format!("{at}: count = 0: must be at least 1"),
            ));
        }
        b.generator(cfg.seed)
            .check()
            .map_err(|e| config_error(path, format!("{at}: {e}")))?;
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
    /// Overrides the config's `heuristic_time_limit`.
    pub heuristic_time_limit: Option<f64>,
    /// Show progress on stderr: a bar on a terminal, otherwise one line per
    /// finished run (for Slurm logs).
    pub progress: bool,
}

/// One run of the experiment: an instance, a method and its options.
struct Job {
    instance: usize,
    method: Method,
    options: RunOptions,
    /// [`Row::settings`].
    settings: String,
}

/// The effective limits and start of a config's runs.
struct Limits {
    milp: f64,
    exact: Option<f64>,
    heuristic: Option<f64>,
    warm: WarmStart,
}

impl Limits {
    fn new(cfg: &Config, opts: &ExperimentOptions) -> Limits {
        Limits {
            milp: opts
                .milp_time_limit
                .or(cfg.milp_time_limit)
                .unwrap_or(DEFAULT_MILP_TIME_LIMIT),
            exact: opts.exact_time_limit.or(cfg.exact_time_limit),
            heuristic: opts.heuristic_time_limit.or(cfg.heuristic_time_limit),
            warm: cfg.milp_warm_start.unwrap_or(WarmStart::None),
        }
    }

    /// The options of `method` and their `key=value` record.
    fn for_method(&self, method: Method, seed: u64) -> (RunOptions, String) {
        let mut ro = RunOptions {
            warm_start: self.warm,
            seed,
            ..RunOptions::default()
        };
        let settings = match method {
            Method::Milp { .. } => {
                ro.time_limit = Some(Duration::from_secs_f64(self.milp));
                format!("time_limit={};warm_start={}", self.milp, self.warm.as_str())
            }
            Method::Exact => {
                ro.time_limit = self.exact.map(Duration::from_secs_f64);
                match self.exact {
                    Some(t) => format!("time_limit={t}"),
                    None => "time_limit=none".into(),
                }
            }
            // A rollout's parameters change its result.
            Method::Rollout(c) => format!(
                "leaf={};starts={};kicks={};alts={};heavy={};rounds={};deep={};cands={};regen={};scaled={}",
                c.leaf_size,
                c.starts,
                c.kicks,
                c.alts,
                c.heavy,
                c.rounds,
                c.deep,
                c.cands,
                c.regen,
                c.scaled
            ),
            _ => String::new(),
        };
        // The heuristics' limit, where set (without one the settings stay
        // what they were, so older folders resume).
        let settings = match self.heuristic {
            Some(t)
                if method.takes_time_limit()
                    && !matches!(method, Method::Milp { .. } | Method::Exact) =>
            {
                ro.time_limit = Some(Duration::from_secs_f64(t));
                if settings.is_empty() {
                    format!("time_limit={t}")
                } else {
                    format!("time_limit={t};{settings}")
                }
            }
            _ => settings,
        };
        (ro, settings)
    }
}

/// The instances of a config and all its runs (before sharding).
fn plan(
    cfg: &Config,
    opts: &ExperimentOptions,
) -> Result<(Vec<Instance>, Vec<Job>), ExperimentError> {
    let limits = Limits::new(cfg, opts);
    let instances = config_instances(cfg)?;
    let mut jobs = Vec::new();
    let mut at = 0;
    for block in &cfg.instances {
        let methods = block.methods.as_ref().unwrap_or(&cfg.methods);
        for _ in 1..=block.count {
            for &method in methods {
                let (options, settings) = limits.for_method(method, cfg.seed);
                jobs.push(Job {
                    instance: at,
                    method,
                    options,
                    settings,
                });
            }
            at += 1;
        }
    }
    Ok((instances, jobs))
}

/// The instances of a config, block by block, as its runs see them.
pub fn config_instances(cfg: &Config) -> Result<Vec<Instance>, ExperimentError> {
    let mut instances = Vec::new();
    for block in &cfg.instances {
        let g = block.generator(cfg.seed);
        for i in 1..=block.count {
            instances.push(generate(&g, i)?);
        }
    }
    Ok(instances)
}

/// Reads a result CSV (missing file: no rows).
pub fn read_rows(path: &Path) -> Result<Vec<Row>, ExperimentError> {
    Ok(read_rows_noting_cut(path)?.0)
}

/// Reads a result CSV (missing file: no rows), and says whether its last
/// line was left out for want of a newline (a run cut mid-write, which an
/// experiment does again; a report should say so).
///
/// Refused: a value, lower bound or time that is negative or not finite,
/// and two rows of one run (instance, method, settings) with different
/// results, each error naming the line. Rows of one run that agree are
/// kept once.
pub fn read_rows_noting_cut(path: &Path) -> Result<(Vec<Row>, bool), ExperimentError> {
    if !path.exists() {
        return Ok((Vec::new(), false));
    }
    let mut bytes = std::fs::read(path).map_err(|e| ExperimentError::Io {
        path: path.into(),
        message: e.to_string(),
    })?;
    // Every finished row ends in a newline: a last line without one was cut
    // by a crash mid-write, and is dropped (its run is then done again).
    let cut = bytes.last().is_some_and(|&b| b != b'\n');
    if cut {
        let keep = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        bytes.truncate(keep);
    }
    let mut r = csv::Reader::from_reader(bytes.as_slice());
    if !bytes.is_empty() {
        // A file that is not a result CSV is refused even without rows.
        let headers = r.headers().map_err(|e| ExperimentError::Io {
            path: path.into(),
            message: e.to_string(),
        })?;
        let missing: Vec<&str> = ["instance", "method", "value", "status"]
            .into_iter()
            .filter(|c| !headers.iter().any(|h| h == *c))
            .collect();
        if !missing.is_empty() {
            return Err(ExperimentError::Io {
                path: path.into(),
                message: format!("not a result CSV: the header lacks {}", missing.join(", ")),
            });
        }
    }
    let headers = r
        .headers()
        .map_err(|e| ExperimentError::Io {
            path: path.into(),
            message: e.to_string(),
        })?
        .clone();
    let mut rows: Vec<Row> = Vec::new();
    // Each run's first row: its line and its index in `rows`.
    let mut first: HashMap<RunKey, (u64, usize)> = HashMap::new();
    for (i, rec) in r.records().enumerate() {
        let bad = |line: u64, message: String| ExperimentError::Io {
            path: path.into(),
            message: format!("line {line}: {message}"),
        };
        // The record's own line (empty lines are skipped, a quoted field
        // may span lines); the record count where csv gives none.
        let guess = i as u64 + 2;
        let line_at = |p: &csv::Position| diagseq_core::csvform::record_line(&bytes, p);
        let rec = rec.map_err(|e| bad(e.position().map_or(guess, line_at), e.to_string()))?;
        let line = rec.position().map_or(guess, line_at);
        let bad = |message: String| bad(line, message);
        let row: Row = diagseq_core::csvform::deserialize_record(&rec, &headers).map_err(bad)?;
        diagseq_core::csvform::non_negative_cells(&[
            ("value", row.value),
            ("lower_bound", row.lower_bound),
            ("time_s", Some(row.time_s)),
        ])
        .map_err(bad)?;
        let key = (
            row.instance.clone() + "\u{0}" + &row.digest,
            row.method.clone(),
            row.settings.clone(),
        );
        match first.get(&key) {
            Some(&(at, j)) if !rows[j].same_result(&row) => {
                let v = |x: Option<f64>| x.map_or("none".to_string(), |v| v.to_string());
                return Err(bad(format!(
                    "{} {} was run once but has two results: value {} ({}) here, \
                     value {} ({}) at line {at}",
                    row.instance,
                    row.method,
                    v(row.value),
                    row.status,
                    v(rows[j].value),
                    rows[j].status
                )));
            }
            Some(_) => {}
            None => {
                first.insert(key, (line, rows.len()));
                rows.push(row);
            }
        }
    }
    Ok((rows, cut))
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

/// Flags rows that contradict a proven optimum (a value below it, or a
/// bound above it).
pub fn cross_check(rows: &mut [Row]) {
    let mut optimum: HashMap<String, f64> = HashMap::new();
    for r in rows.iter() {
        if r.status == Status::Optimal {
            if let Some(v) = r.value {
                let e = optimum.entry(r.digest.clone() + &r.instance).or_insert(v);
                *e = e.min(v);
            }
        }
    }
    for r in rows.iter_mut() {
        let Some(&opt) = optimum.get(&(r.digest.clone() + &r.instance)) else {
            continue;
        };
        if r.status == Status::Error {
            continue;
        }
        if let Some(v) = r.value.filter(|&v| v < opt * (1.0 - 1e-6)) {
            r.message = format!("value {v} is below the proven optimum {opt}");
            r.status = Status::Error;
        } else if let Some(lb) = r.lower_bound.filter(|&lb| lb > opt * (1.0 + 1e-6)) {
            r.message = format!("lower bound {lb} is above the proven optimum {opt}");
            r.status = Status::Error;
        }
    }
}

/// Refuses a results folder whose rows are not all runs of this config
/// (another seed, size, method or limit): results are never mixed.
fn check_folder(
    csv_path: &Path,
    existing: &[Row],
    keys: &HashSet<RunKey>,
) -> Result<(), ExperimentError> {
    if let Some(r) = existing.iter().find(|r| !keys.contains(&r.key())) {
        let extra = existing.iter().filter(|r| !keys.contains(&r.key())).count();
        let what = if r.digest.is_empty() {
            "made by an older diagseq (no instance digest)".to_string()
        } else {
            format!(
                "e.g. {} {} {} is not a run of this config",
                r.instance,
                r.method,
                if r.settings.is_empty() {
                    ""
                } else {
                    &r.settings
                }
            )
        };
        return Err(ExperimentError::Folder {
            path: csv_path.into(),
            message: format!(
                "holds {extra} rows of another config ({what}); use another --out folder or remove it"
            ),
        });
    }
    Ok(())
}

/// Why a run that did not fail has no tree (the row's message): a MILP
/// whose model could not be built and set up in the time left, or a limit
/// that came before any tree.
fn no_tree_message(o: &diagseq_core::Outcome) -> String {
    let stat = |k: &str| o.stats.get(k).copied();
    match (stat("model_built"), stat("estimated_mb")) {
        (Some(0.0), Some(mb)) => format!(
            "no tree: the model (about {mb:.0} MB, {} columns) could not be built in the time left",
            stat("columns").unwrap_or(0.0)
        ),
        _ => format!("no tree: status {}", o.status),
    }
}

/// The CSV row of one finished (or failed) run.
fn run_row(inst: &Instance, digest: &str, job: &Job, seed: u64) -> Row {
    let start = std::time::Instant::now();
    let mut row = Row {
        instance: inst.name().into(),
        tasks: inst.n_tasks(),
        faults: inst.n_faults(),
        seed,
        method: job.method.name().into(),
        value: None,
        lower_bound: None,
        gap: None,
        status: Status::Error,
        time_s: 0.0,
        message: String::new(),
        digest: digest.into(),
        settings: job.settings.clone(),
    };
    match run(inst, job.method, &job.options) {
        Ok(o) => {
            row.gap = crate::summary::bound_gap(o.value, o.lower_bound);
            row.value = o.value;
            row.lower_bound = o.lower_bound;
            row.status = o.status;
            row.time_s = o.time_s;
            if o.value.is_none() {
                row.message = no_tree_message(&o);
            }
        }
        Err(e) => {
            row.time_s = start.elapsed().as_secs_f64();
            row.message = e.to_string();
        }
    }
    row
}

/// Progress on stderr: a ticking bar naming the running runs on a terminal,
/// one line per finished run otherwise.
struct Progress {
    bar: ProgressBar,
    lines: bool,
    total: usize,
    running: Mutex<(BTreeSet<String>, usize)>,
}

impl Progress {
    fn new(show: bool, total: usize) -> Progress {
        let terminal = std::io::stderr().is_terminal();
        let bar = if show && terminal {
            let b = ProgressBar::new(total as u64);
            b.set_style(
                ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:30}] {pos}/{len} runs, ETA {eta}; running: {msg}",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            b.enable_steady_tick(Duration::from_secs(1));
            b
        } else {
            ProgressBar::hidden()
        };
        Progress {
            bar,
            lines: show && !terminal,
            total,
            running: Mutex::new((BTreeSet::new(), 0)),
        }
    }

    fn started(&self, what: &str) {
        let mut r = self.running.lock().unwrap_or_else(|p| p.into_inner());
        r.0.insert(what.to_string());
        self.bar
            .set_message(r.0.iter().cloned().collect::<Vec<_>>().join(", "));
    }

    fn finished(&self, what: &str, row: &Row) {
        let mut r = self.running.lock().unwrap_or_else(|p| p.into_inner());
        r.0.remove(what);
        r.1 += 1;
        self.bar
            .set_message(r.0.iter().cloned().collect::<Vec<_>>().join(", "));
        self.bar.inc(1);
        if self.lines {
            let value = row.value.map_or("-".to_string(), |v| format!("{v:.6}"));
            eprintln!(
                "[{}/{}] {} {}: value {value}, {}, {:.3} s",
                r.1, self.total, row.instance, row.method, row.status, row.time_s
            );
        }
    }
}

/// Runs (the rest of) an experiment; returns the rows of the whole file.
pub fn run_experiment(cfg: &Config, opts: &ExperimentOptions) -> Result<Vec<Row>, ExperimentError> {
    let io = |path: &Path, e: &dyn std::fmt::Display| ExperimentError::Io {
        path: path.into(),
        message: e.to_string(),
    };
    std::fs::create_dir_all(&opts.out).map_err(|e| io(&opts.out, &e))?;
    let csv_path = opts.out.join("runs.csv");
    let (instances, jobs) = plan(cfg, opts)?;
    let digests: Vec<String> = instances.iter().map(instance_digest).collect();
    let key = |j: &Job| -> RunKey {
        (
            digests[j.instance].clone(),
            j.method.name().to_string(),
            j.settings.clone(),
        )
    };
    let jobs: Vec<Job> = jobs
        .into_iter()
        .enumerate()
        .filter(|(i, _)| opts.shard.is_none_or(|(s, n)| i % n == s - 1))
        .map(|(_, j)| j)
        .collect();
    let existing = read_rows(&csv_path)?;
    check_folder(&csv_path, &existing, &jobs.iter().map(key).collect())?;
    let done: HashSet<RunKey> = existing.iter().map(Row::key).collect();
    let todo: Vec<&Job> = jobs.iter().filter(|j| !done.contains(&key(j))).collect();
    // Rewrite what is there (drops a half-written last row), then append.
    write_rows(&csv_path, &existing)?;
    let file = std::fs::OpenOptions::new()
        .append(true)
        .open(&csv_path)
        .map_err(|e| io(&csv_path, &e))?;
    let writer = Mutex::new(
        csv::WriterBuilder::new()
            .has_headers(existing.is_empty())
            .from_writer(file),
    );
    if !done.is_empty() && opts.progress {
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
        .map_err(|e| io(&opts.out, &e))?;
    let progress = Progress::new(opts.progress, todo.len());
    let write_error: Mutex<Option<String>> = Mutex::new(None);
    pool.install(|| {
        todo.par_iter().for_each(|job| {
            let inst = &instances[job.instance];
            let what = format!("{} {}", inst.name(), job.method);
            progress.started(&what);
            let row = run_row(inst, &digests[job.instance], job, cfg.seed);
            let mut w = writer.lock().unwrap_or_else(|p| p.into_inner());
            let res = w
                .serialize(&row)
                .and_then(|_| w.flush().map_err(csv::Error::from));
            if let Err(e) = res {
                *write_error.lock().unwrap_or_else(|p| p.into_inner()) = Some(e.to_string());
            }
            drop(w);
            progress.finished(&what, &row);
        });
    });
    progress.bar.finish_and_clear();
    drop(writer);
    if let Some(e) = write_error.into_inner().unwrap_or(None) {
        return Err(io(&csv_path, &e));
    }
    let mut rows = read_rows(&csv_path)?;
    cross_check(&mut rows);
    canonical_sort(&mut rows);
    write_rows(&csv_path, &rows)?;
    Ok(rows)
}

/// Joins result CSVs: one row per run, in canonical order. Rows of the same
/// run that agree (times aside) merge; rows that disagree are an error
/// naming both files.
pub fn merge(inputs: &[PathBuf]) -> Result<Vec<Row>, ExperimentError> {
    let mut seen: HashMap<RunKey, (Row, PathBuf)> = HashMap::new();
    let mut rows = Vec::new();
    for p in inputs {
        if !p.exists() {
            return Err(ExperimentError::Io {
                path: p.clone(),
                message: "no such file".into(),
            });
        }
        for r in read_rows(p)? {
            let key = (
                r.instance.clone() + "\u{0}" + &r.digest,
                r.method.clone(),
                r.settings.clone(),
            );
            match seen.get(&key) {
                Some((old, from)) if !old.same_result(&r) => {
                    return Err(ExperimentError::Conflict {
                        first: from.display().to_string(),
                        second: p.display().to_string(),
                        instance: r.instance.clone(),
                        method: r.method.clone(),
                        what: {
                            let v =
                                |x: Option<f64>| x.map_or("none".to_string(), |v| v.to_string());
                            format!(
                                "value {} ({}) vs {} ({})",
                                v(old.value),
                                old.status,
                                v(r.value),
                                r.status
                            )
                        },
                    })
                }
                Some(_) => {}
                None => {
                    seen.insert(key, (r.clone(), p.clone()));
                    rows.push(r);
                }
            }
        }
    }
    cross_check(&mut rows);
    canonical_sort(&mut rows);
    Ok(rows)
}

/// Writes a report's text to a file, atomically.
pub fn write_text(path: &Path, text: &str) -> Result<(), ExperimentError> {
    diagseq_core::write::write_atomic(path, text.as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use diagseq_core::{Outcome, Status};

    /// A row without a tree says why: the MILP's model too large for the
    /// time left (its estimate), or else the status.
    #[test]
    fn a_run_without_a_tree_says_why() {
        let mut o = Outcome {
            method: "milp".into(),
            tree: None,
            value: None,
            lower_bound: None,
            status: Status::NoSolution,
            time_s: 0.0,
            stats: Default::default(),
            sequence: None,
        };
        assert_eq!(no_tree_message(&o), "no tree: status no_solution");
        o.stats.insert("model_built".into(), 0.0);
        o.stats.insert("estimated_mb".into(), 1234.4);
        o.stats.insert("columns".into(), 5e6);
        let m = no_tree_message(&o);
        assert!(
            m.contains("about 1234 MB") && m.contains("5000000 columns"),
            "{m}"
        );
    }
}
