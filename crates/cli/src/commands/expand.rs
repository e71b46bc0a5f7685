//! `diagseq expand`: a multi-fault instance (`max_faults`) written as the
//! equivalent single-fault instance over its hypotheses (SPEC 7.4), which
//! every method and any other tool can read.

use crate::output;
use anyhow::{bail, Result};
use clap::Args;
use diagseq_core::{json, Instance, ValidateOptions};
use std::path::PathBuf;

/// Arguments of `expand`.
#[derive(Args)]
pub struct ExpandArgs {
    /// The instance with `max_faults` (JSON).
    #[arg(value_name = "INSTANCE")]
    instance: PathBuf,
    /// The single-fault instance to write (JSON; folder created if missing).
    #[arg(short, long, value_name = "FILE")]
    out: PathBuf,
}

/// Expands and writes; prints the number of hypotheses.
pub fn run(a: ExpandArgs) -> Result<()> {
    output::check_output(&a.out, "--out", &[&a.instance])?;
    let text = json::read_text(&a.instance)?;
    let data = json::instance_data_from_str(&text, &a.instance)?;
    let Some(m) = data.max_faults else {
        bail!(
            "{}: has no max_faults field: it is a single-fault instance already",
            a.instance.display()
        );
    };
    let k = data.faults.len();
    let (inst, _) = Instance::new(data, ValidateOptions::default())
        .map_err(|e| diagseq_core::Error::from(e).in_file(&a.instance))?;
    diagseq_core::write::write_atomic(&a.out, json::instance_to_string(&inst).as_bytes())?;
    eprintln!(
        "wrote {}: {} hypotheses of at most {} of {k} faults",
        a.out.display(),
        inst.n_faults(),
        m.min(k)
    );
    Ok(())
}
