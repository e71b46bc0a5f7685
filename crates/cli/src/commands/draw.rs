//! `diagseq draw`: a picture of a policy tree (SVG, PNG or Graphviz DOT).

use crate::commands::inspect::{load, load_tree};
use crate::output;
use anyhow::{bail, Result};
use clap::Args;
use diagseq_core::write::write_atomic;
use std::path::PathBuf;

/// Arguments of `draw`.
#[derive(Args)]
pub struct DrawArgs {
    /// The instance file (JSON).
    #[arg(value_name = "INSTANCE")]
    instance: PathBuf,
    /// The policy tree file (JSON).
    #[arg(value_name = "TREE")]
    tree: PathBuf,
    /// The picture to write: FILE.svg, FILE.png or FILE.dot (folder created if missing).
    #[arg(short, long, value_name = "FILE")]
    out: PathBuf,
    /// Read a tree whose `instance` field names another instance.
    #[arg(long)]
    ignore_name: bool,
}

/// Draws the tree into `--out`, chosen by the file's extension.
pub fn run(a: DrawArgs) -> Result<()> {
    let ext = a
        .out
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    if !matches!(ext.as_str(), "dot" | "gv" | "svg" | "png") {
        bail!(
            "{}: unsupported picture format {ext:?}: use .svg, .png or .dot",
            a.out.display()
        );
    }
    output::check_writable(&a.out, "--out")?;
    let inst = load(&a.instance, false)?;
    let (tf, _) = load_tree(&inst, &a.tree, a.ignore_name)?;
    if ext == "dot" || ext == "gv" {
        write_atomic(
            &a.out,
            diagseq_core::dot::to_dot(&inst, &tf.tree).as_bytes(),
        )?;
    } else {
        let title = if tf.method.is_empty() {
            inst.name().to_string()
        } else {
            format!("{} — {}", inst.name(), tf.method)
        };
        diagseq_runner::plot::tree(&inst, &tf.tree, &title, &a.out)?;
    }
    eprintln!("wrote {}", a.out.display());
    Ok(())
}
