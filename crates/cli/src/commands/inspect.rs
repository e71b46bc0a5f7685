//! `validate`, `evaluate` and `convert`: reading, checking and converting
//! instances, and judging a tree with the core evaluator.

use crate::output::{self, line};
use anyhow::{bail, Result};
use clap::Args;
use diagseq_core::json::{self, json_f64};
use diagseq_core::write::write_atomic;
use diagseq_core::{evaluate, Instance, ValidateOptions};
use serde_json::{json, Map, Value};
use std::path::{Path, PathBuf};

/// What a `max_faults` instance was read from (SPEC 7.4): it is solved
/// over its hypotheses, so the [`Instance`]'s faults are those.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MultiFault {
    /// The faults of the file.
    pub faults: usize,
    /// `max_faults` as written.
    pub max_faults: usize,
}

impl MultiFault {
    /// The file's multi-fault fields, if it has `max_faults`.
    fn of(data: &diagseq_core::InstanceData) -> Option<MultiFault> {
        data.max_faults.map(|max_faults| MultiFault {
            faults: data.faults.len(),
            max_faults,
        })
    }

    /// The bound in effect: m > K means m = K (SPEC 7.4).
    pub fn effective(&self) -> usize {
        self.max_faults.min(self.faults)
    }
}

/// Reads and validates an instance, printing the notes (e.g. normalisation).
pub fn load(path: &Path, normalise: bool) -> Result<Instance> {
    Ok(load_multi(path, normalise)?.0)
}

/// [`load`], with what a `max_faults` instance was expanded from.
pub fn load_multi(path: &Path, normalise: bool) -> Result<(Instance, Option<MultiFault>)> {
    let data = json::instance_data_from_str(&json::read_text(path)?, path)?;
    let multi = MultiFault::of(&data);
    Ok((load_data(path, data, normalise)?, multi))
}

/// Validates instance data read from `path`, printing the notes.
fn load_data(path: &Path, data: diagseq_core::InstanceData, normalise: bool) -> Result<Instance> {
    // A misspelt model field often makes the file invalid (`max_fault`:
    // marginal rates that do not sum to 1): the error then says it too.
    let misspelt = diagseq_core::instance::misspelt_fields(&data.extra);
    let (inst, notes) = Instance::new(data, ValidateOptions { normalise }).map_err(|e| {
        let e = diagseq_core::Error::Validation(e).in_file(path);
        match misspelt.is_empty() {
            true => anyhow::Error::from(e),
            false => anyhow::anyhow!("{e} (note: {})", misspelt.join("; ")),
        }
    })?;
    for n in notes {
        eprintln!("note: {}: {n}", path.display());
    }
    Ok(inst)
}

/// Reads a tree file for `inst` and checks it with the evaluator.
pub fn load_tree(
    inst: &Instance,
    path: &Path,
    ignore_name: bool,
) -> Result<(json::TreeFile, diagseq_core::Evaluation)> {
    let tf = json::read_tree_for(inst, path, !ignore_name)?;
    let e = evaluate(inst, &tf.tree).map_err(|error| diagseq_core::Error::Tree {
        path: path.to_path_buf(),
        error,
    })?;
    Ok((tf, e))
}

/// Arguments of `validate`.
#[derive(Args)]
pub struct ValidateArgs {
    /// The instance file (JSON).
    #[arg(value_name = "INSTANCE")]
    instance: PathBuf,
    /// Rescale probabilities that do not sum to 1 (and say so).
    #[arg(long)]
    normalise: bool,
    /// Write the metric closure of the durations to FILE (never applied silently).
    #[arg(long, value_name = "FILE")]
    repair_out: Option<PathBuf>,
    /// Print the summary as one JSON object.
    #[arg(long)]
    json: bool,
}

/// Prints an instance's summary; non-zero exit if invalid.
pub fn validate(a: ValidateArgs) -> Result<()> {
    if let Some(out) = &a.repair_out {
        output::check_output(out, "--repair-out", &[&a.instance])?;
    }
    // A max_faults instance is read expanded: its "faults" are hypotheses.
    let (inst, multi) = match load_multi(&a.instance, a.normalise) {
        Ok(read) => read,
        Err(e) if a.json => {
            // A reader of the JSON learns the verdict there too; the error
            // still goes to stderr and the exit status is 1.
            let out = json!({"file": a.instance.display().to_string(), "valid": false, "error": format!("{e:#}")});
            line(&out.to_string());
            return Err(e);
        }
        Err(e) => return Err(e),
    };
    let v = inst.triangle_violations();
    let mass: f64 = inst.probabilities().iter().sum();
    // Written before the summary is printed: a closed stdout (`| head`)
    // must not cost the file.
    if let Some(out) = &a.repair_out {
        let fixed = inst.metric_closure();
        write_atomic(out, json::instance_to_string(&fixed).as_bytes())?;
        eprintln!("wrote the metric closure to {}", out.display());
    }
    if a.json {
        // "file" and "valid" as in the invalid case's object.
        let out = json!({
            "file": a.instance.display().to_string(),
            "instance": inst.name(), "tasks": inst.n_tasks(), "faults": multi.map_or(inst.n_faults(), |m| m.faults),
            "max_faults": multi.map(|m| m.max_faults),
            "hypotheses": multi.map(|_| inst.n_faults()),
            "probability_mass": json_f64(mass), "triangle_violations": v.len(), "valid": true,
            "ambiguity_groups": groups(&inst),
            "misdiagnosis_cost": inst.uncertain().map(|u| json_f64(u.misdiagnosis_cost)),
        });
        line(&out.to_string());
    } else {
        line(&format!("{}: valid", a.instance.display()));
        line(&format!("  instance      {}", inst.name()));
        line(&format!("  tasks         {}", inst.n_tasks()));
        if inst.has_stationary() {
            let names: Vec<&str> = inst.stationary().iter().map(|(t, _)| t.as_str()).collect();
            line(&format!("  stationary    {}", names.join(" ")));
        }
        if let Some(p) = inst.poses() {
            line(&format!(
                "  poses         {} (the duration matrix is over home and these)",
                p.len()
            ));
        }
        match multi {
            Some(m) => line(&format!(
                "  faults        {} (max_faults {}{}: {} hypotheses, each a set of 1 to {} faults)",
                m.faults,
                m.max_faults,
                if m.effective() < m.max_faults {
                    format!(", so at most {} at once", m.effective())
                } else {
                    String::new()
                },
                inst.n_faults(),
                m.effective()
            )),
            None => line(&format!("  faults        {}", inst.n_faults())),
        }
        // A max_faults file's marginal rates need not sum to 1: the figure
        // is the hypotheses' (normalised) priors'.
        let whose = if multi.is_some() {
            "the hypotheses' priors"
        } else {
            "priors"
        };
        line(&format!("  probability   {mass:.9} (sum of {whose})"));
        if inst.has_groups() {
            line(&format!(
                "  groups        {} ambiguity group(s) of two or more faults",
                groups(&inst)
            ));
        }
        if let Some(u) = inst.uncertain() {
            line(&format!(
                "  uncertain     outcomes with probabilities; misdiagnosis cost {}",
                u.misdiagnosis_cost
            ));
        }
        if v.is_empty() {
            line("  triangle      ok (every t[i][k] <= t[i][j] + t[j][k])");
        } else {
            line(&format!("  triangle      {} violations (warning; --repair-out FILE writes the metric closure)", v.len()));
            for x in v.iter().take(10) {
                let p = |i| inst.position_name(i);
                line(&format!(
                    "    t[{}][{}] = {} > t[{}][{}] + t[{}][{}] = {}",
                    p(x.from),
                    p(x.to),
                    x.direct,
                    p(x.from),
                    p(x.via),
                    p(x.via),
                    p(x.to),
                    x.detour
                ));
            }
        }
    }
    if !v.is_empty() {
        eprintln!(
            "warning: {}: {} triangle-inequality violations",
            a.instance.display(),
            v.len()
        );
    }
    Ok(())
}

/// The number of ambiguity groups with two or more faults.
fn groups(inst: &Instance) -> usize {
    (0..inst.n_faults())
        .filter(|&k| inst.representative(k) == k && inst.group(k).len() > 1)
        .count()
}

/// Arguments of `evaluate`.
#[derive(Args)]
pub struct EvaluateArgs {
    /// The instance file (JSON).
    #[arg(value_name = "INSTANCE")]
    instance: PathBuf,
    /// The policy tree file (JSON, as `solve --tree-out` writes it).
    #[arg(value_name = "TREE")]
    tree: PathBuf,
    /// Print the result as one JSON object.
    #[arg(long)]
    json: bool,
    /// Read a tree whose `instance` field names another instance.
    #[arg(long)]
    ignore_name: bool,
}

/// Prints a tree's expected duration and each fault's duration.
pub fn evaluate_cmd(a: EvaluateArgs) -> Result<()> {
    let inst = load(&a.instance, false)?;
    let (_, e) = load_tree(&inst, &a.tree, a.ignore_name)?;
    if a.json {
        let per: Map<String, Value> = inst
            .faults()
            .iter()
            .zip(&e.durations)
            .map(|(f, d)| (f.name.clone(), json_f64(*d)))
            .collect();
        let depths: Map<String, Value> = inst
            .faults()
            .iter()
            .zip(&e.depths)
            .map(|(f, d)| (f.name.clone(), json!(d)))
            .collect();
        let mut out = json!({"instance": inst.name(), "expected_duration": json_f64(e.expected_duration),
            "durations": per, "tasks_executed": depths});
        if let (Some(u), Some(obj)) = (&e.uncertain, out.as_object_mut()) {
            obj.insert(
                "misdiagnosis_probability".into(),
                json_f64(u.misdiagnosis_probability),
            );
            obj.insert("objective".into(), json_f64(u.objective));
            obj.insert("confusion".into(), confusion_json(&inst, u));
            obj.remove("tasks_executed");
        }
        line(&out.to_string());
    } else if let Some(u) = &e.uncertain {
        print_uncertain(&inst, u);
    } else {
        line(&format!("expected duration {:.6} s", e.expected_duration));
        line(&format!(
            "{:<16} {:>12} {:>14} {:>6}",
            "fault", "probability", "duration (s)", "tasks"
        ));
        for (k, f) in inst.faults().iter().enumerate() {
            line(&format!(
                "{:<16} {:>12.6} {:>14.6} {:>6}",
                f.name, f.probability, e.durations[k], e.depths[k]
            ));
        }
    }
    Ok(())
}

/// `confusion[present][diagnosed]` as nested JSON objects (non-zero entries).
fn confusion_json(inst: &Instance, u: &diagseq_core::uncertain::UncertainEvaluation) -> Value {
    let names: Vec<&str> = inst.faults().iter().map(|f| f.name.as_str()).collect();
    Value::Object(
        u.confusion
            .iter()
            .enumerate()
            .map(|(k, row)| {
                let m: Map<String, Value> = row
                    .iter()
                    .enumerate()
                    .filter(|(_, p)| **p > 0.0)
                    .map(|(d, p)| (names[d].to_string(), json_f64(*p)))
                    .collect();
                (names[k].to_string(), Value::Object(m))
            })
            .collect(),
    )
}

/// The uncertain model's report: objective, its parts, and the confusion.
fn print_uncertain(inst: &Instance, u: &diagseq_core::uncertain::UncertainEvaluation) {
    let c = inst.uncertain().map_or(0.0, |m| m.misdiagnosis_cost);
    line(&format!("objective                {:.6}", u.objective));
    line(&format!(
        "expected duration        {:.6} s",
        u.expected_duration
    ));
    line(&format!(
        "misdiagnosis probability {:.6} (cost {c} each)",
        u.misdiagnosis_probability
    ));
    line("confusion (present fault -> diagnosed fault: probability)");
    for (k, row) in u.confusion.iter().enumerate() {
        let cells: Vec<String> = row
            .iter()
            .enumerate()
            .filter(|(_, p)| **p > 0.0)
            .map(|(d, p)| format!("{} {:.4}", inst.faults()[d].name, p))
            .collect();
        line(&format!(
            "  {:<16} -> {}",
            inst.faults()[k].name,
            cells.join(", ")
        ));
    }
}

/// Arguments of `convert`.
#[derive(Args)]
pub struct ConvertArgs {
    /// A JSON instance to convert to the CSV pair; without it, the CSV pair is read.
    #[arg(value_name = "INSTANCE")]
    input: Option<PathBuf>,
    /// The signature table (fault,probability,T1,...): written, or read without INSTANCE.
    #[arg(long, value_name = "FILE")]
    signatures: PathBuf,
    /// The duration matrix (from,home,T1,...): written, or read without INSTANCE.
    #[arg(long, value_name = "FILE")]
    durations: PathBuf,
    /// The JSON file to write (CSV to JSON).
    #[arg(short, long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// The instance name (CSV to JSON; default: the signature file's stem).
    #[arg(long)]
    name: Option<String>,
    /// Rescale probabilities that do not sum to 1 (and say so).
    #[arg(long)]
    normalise: bool,
}

/// Converts JSON to the CSV pair or back; every output is checked first,
/// so nothing is written when any of them cannot be.
pub fn convert(a: ConvertArgs) -> Result<()> {
    match &a.input {
        Some(src) => {
            if a.out.is_some() {
                bail!("convert: --out is for CSV to JSON; with INSTANCE, give --signatures and --durations to write");
            }
            output::check_output(&a.signatures, "--signatures", &[src])?;
            output::check_output(&a.durations, "--durations", &[src])?;
            if a.signatures == a.durations {
                bail!(
                    "convert: --signatures and --durations are one file ({}); give two names",
                    a.signatures.display()
                );
            }
            let inst = load(src, a.normalise)?;
            if inst.ambiguity_groups() || inst.uncertain().is_some() {
                let field = if inst.uncertain().is_some() {
                    "the uncertain outcomes (misdiagnosis_cost, x, fail_probability, false_alarm, missed_detection)"
                } else {
                    "ambiguity_groups (or max_faults)"
                };
                bail!(
                    "{}: the CSV pair has no field for {field}: keep this instance in JSON",
                    src.display()
                );
            }
            // The CSV reader trims the spaces around a cell, so a name with
            // them would come back renamed (or clash with another).
            let names = inst
                .tasks()
                .iter()
                .map(|t| ("task", t.as_str()))
                .chain(inst.faults().iter().map(|f| ("fault", f.name.as_str())))
                .chain(
                    inst.poses()
                        .map(|p| p.names().iter().map(|n| ("pose", n.as_str())).collect())
                        .unwrap_or_else(Vec::new),
                );
            for (what, n) in names {
                if n.trim() != n {
                    bail!(
                        "{}: {what} name {n:?} starts or ends with a space, which the CSV pair \
                         trims (it would come back renamed): rename it, or keep this instance in JSON",
                        src.display()
                    );
                }
            }
            let (s, d) = diagseq_core::csvform::instance_to_csv(&inst);
            write_atomic(&a.signatures, s.as_bytes())?;
            write_atomic(&a.durations, d.as_bytes())?;
            eprintln!(
                "wrote {} and {}",
                a.signatures.display(),
                a.durations.display()
            );
        }
        None => {
            let Some(out) = &a.out else {
                bail!("convert: give a JSON INSTANCE to write CSV, or --out FILE.json to read CSV");
            };
            output::check_output(out, "--out", &[&a.signatures, &a.durations])?;
            let name = a.name.clone().unwrap_or_else(|| {
                a.signatures
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "instance".into())
            });
            let (inst, notes) = diagseq_core::csvform::read_instance_csv(
                &name,
                &a.signatures,
                &a.durations,
                ValidateOptions {
                    normalise: a.normalise,
                },
            )?;
            for n in notes {
                eprintln!("note: {n}");
            }
            write_atomic(out, json::instance_to_string(&inst).as_bytes())?;
            eprintln!("wrote {}", out.display());
        }
    }
    Ok(())
}
