//! `diagseq generate`: seeded random instances.

use crate::args;
use anyhow::{bail, Result};
use clap::Args;
use diagseq_core::generator::extend::PoseModel;
use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_core::uncertain::generate::{make_uncertain, UncertainGenerator};
use diagseq_core::{json, multifault, Instance, InstanceData, ValidateOptions};
use serde_json::{Map, Value};
use std::path::{Path, PathBuf};

/// Arguments of `generate`.
#[derive(Args)]
pub struct GenerateArgs {
    /// Number of tasks N (probes).
    #[arg(short = 'n', long, value_name = "N")]
    tasks: usize,
    /// Number of faults K (at most 2^N).
    #[arg(short = 'k', long, value_name = "K")]
    faults: usize,
    /// The random seed: the same arguments and seed give byte-identical files.
    #[arg(short, long)]
    seed: u64,
    /// How many instances to write (diag{N}x{K}_1 .. _{COUNT}).
    #[arg(short, long, default_value_t = 1, value_parser = args::positive)]
    count: usize,
    /// The folder to write into (created if missing).
    #[arg(short, long, value_name = "DIR", default_value = ".")]
    out: PathBuf,
    /// Overwrite an existing file that holds a different instance.
    #[arg(long)]
    force: bool,
    /// Probability that a task fails under a random fault (signature density).
    #[arg(long, default_value_t = 0.3, value_parser = args::open_fraction, value_name = "P")]
    fail_density: f64,
    /// Dirichlet concentration of the priors (1 = uniform over the simplex).
    #[arg(long, default_value_t = 1.0, value_parser = args::positive_f64, value_name = "A")]
    alpha: f64,
    /// Do not include the fault-free (all pass) fault F1.
    #[arg(long)]
    no_fault_free: bool,
    /// Do not include the dead-board (all fail) fault FK.
    #[arg(long)]
    no_dead_board: bool,
    /// Plant G ambiguity groups: G random faults copy another random fault's
    /// signature (the instance gets "ambiguity_groups": true).
    #[arg(long, value_name = "G", default_value_t = 0)]
    groups: usize,
    /// Poses: each robotic task gets 1..P approach poses around its
    /// measurement point, each with its own travel, reorientation and own
    /// time (the first is the plain instance's); 0 = no poses.
    #[arg(long, value_name = "P", default_value_t = 0)]
    poses: usize,
    /// Add S stationary software tasks (POWER_CYCLE, BIST, BOOT_LOG, ...)
    /// with their own durations and signature columns.
    #[arg(long, value_name = "S", default_value_t = 0)]
    stationary: usize,
    /// Write multi-fault instances (`"max_faults": M`): faults occur
    /// independently, fault k with marginal probability RATE x prior_k (the
    /// single-fault prior the generator draws), and up to M at once. F1 (the
    /// fault-free board) is left out: a hypothesis has 1..M faults.
    #[arg(long, value_name = "M", value_parser = args::positive)]
    max_faults: Option<usize>,
    /// With --max-faults: the expected number of faults present on a board,
    /// in (0, 1].
    #[arg(long, value_name = "RATE", default_value_t = 0.3, value_parser = args::rate, requires = "max_faults")]
    fault_rate: f64,
    /// Uncertain outcomes (SPEC 7.5): make this fraction of the (fault, task)
    /// entries don't-care (`x`, fail probability 0.5) and add a
    /// misdiagnosis cost; without it the output is the deterministic file.
    #[arg(long, value_name = "FRACTION", value_parser = args::fraction, conflicts_with = "max_faults")]
    uncertain: Option<f64>,
    /// Per-task false-alarm rate (with --uncertain).
    #[arg(long, value_name = "P", value_parser = args::fraction, requires = "uncertain")]
    false_alarm: Option<f64>,
    /// Per-task missed-detection rate (with --uncertain).
    #[arg(long, value_name = "P", value_parser = args::fraction, requires = "uncertain")]
    missed_detection: Option<f64>,
    /// The cost of a wrong diagnosis, in seconds (with --uncertain; default 100).
    #[arg(long, value_name = "C", requires = "uncertain")]
    misdiagnosis_cost: Option<f64>,
}

/// The file of a multi-fault instance (SPEC 7.4): the single-fault layout
/// with the marginal rates and `"max_faults"` after the durations; checked
/// by reading it back (the number of hypotheses is bounded).
fn multi_fault_text(multi: &InstanceData, path: &Path) -> Result<String> {
    let Some(m) = multi.max_faults else {
        bail!("internal: a multi-fault instance without max_faults");
    };
    let mut plain = multi.clone();
    plain.max_faults = None;
    // Read as one fault at a time, the marginals need not sum to 1.
    let opts = ValidateOptions { normalise: true };
    let (inst, _) = Instance::new(plain, opts)?;
    let single: Value = serde_json::from_str(&json::instance_to_string(&inst))?;
    let Value::Object(fields) = single else {
        bail!("internal: an instance file is not a JSON object");
    };
    let mut out = Map::new();
    for (key, mut value) in fields {
        if key == "faults" {
            if let Value::Array(faults) = &mut value {
                for (f, (_, p, _)) in faults.iter_mut().zip(&multi.faults) {
                    if let Some(obj) = f.as_object_mut() {
                        obj.insert("probability".into(), json::json_f64(*p));
                    }
                }
            }
        }
        let after_durations = key == "durations";
        out.insert(key, value);
        if after_durations {
            out.insert("max_faults".into(), Value::from(m));
        }
    }
    let text = json::value_to_file_string(&Value::Object(out));
    json::instance_from_str(&text, path, Default::default())?;
    Ok(text)
}

/// Writes the instances; refuses to replace a different file unless `--force`.
pub fn run(a: GenerateArgs) -> Result<()> {
    let mut cfg = GeneratorConfig::new(a.tasks, a.faults, a.seed);
    cfg.fail_density = a.fail_density;
    cfg.alpha = a.alpha;
    cfg.fault_free = !a.no_fault_free;
    cfg.dead_board = !a.no_dead_board;
    cfg.groups = a.groups;
    cfg.pose_model = (a.poses > 0).then(|| PoseModel::new(a.poses));
    cfg.stationary = a.stationary;
    cfg.check()?;
    let uncertain = a.uncertain.map(|dont_care| UncertainGenerator {
        dont_care,
        false_alarm: a.false_alarm.unwrap_or(0.0),
        missed_detection: a.missed_detection.unwrap_or(0.0),
        misdiagnosis_cost: a.misdiagnosis_cost.unwrap_or(100.0),
    });
    if let Some(g) = &uncertain {
        g.check()?;
    }
    let mut files = Vec::new();
    for i in 1..=a.count {
        let (path, text) = match a.max_faults {
            Some(m) => {
                let data = multifault::generated(&cfg, i, m, a.fault_rate)?;
                let path = a.out.join(format!("{}.json", data.name));
                let text = multi_fault_text(&data, &path)?;
                (path, text)
            }
            None => {
                let mut inst = generate(&cfg, i)?;
                if let Some(g) = &uncertain {
                    inst = make_uncertain(&inst, g, a.seed, i)?;
                }
                let path = a.out.join(format!("{}.json", inst.name()));
                (path, json::instance_to_string(&inst))
            }
        };
        if !a.force {
            if let Ok(old) = std::fs::read_to_string(&path) {
                if old != text {
                    bail!(
                        "{}: exists and holds a different instance (another seed or generator setting); \
                         use another --out folder, or --force to overwrite",
                        path.display()
                    );
                }
            }
        }
        files.push((path, text));
    }
    crate::output::create_parent_dir(&a.out.join("x"))?;
    for (path, text) in files {
        diagseq_core::write::write_atomic(&path, text.as_bytes())?;
        crate::output::line(&path.display().to_string());
    }
    Ok(())
}
