//! `diagseq generate`: seeded random instances.

use crate::args;
use crate::model_args::{Generated, ModelArgs};
use anyhow::{bail, Result};
use clap::Args;
use diagseq_core::{json, Instance, InstanceData, ValidateOptions};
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
    #[command(flatten)]
    model: ModelArgs,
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
    let cfg = a.model.config(a.tasks, a.faults, a.seed)?;
    let mut files = Vec::new();
    for i in 1..=a.count {
        let (path, text) = match a.model.generate(&cfg, i)? {
            Generated::MultiFault(data) => {
                let path = a.out.join(format!("{}.json", data.name));
                let text = multi_fault_text(&data, &path)?;
                (path, text)
            }
            Generated::Instance(inst) => {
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
