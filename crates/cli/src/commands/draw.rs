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
    /// tidy: top-down, leaves side by side; compact: left to right, one
    /// leaf per row (a 60-leaf tree fits a page); auto: tidy up to about
    /// 20 leaves, else compact (the default). Pictures only.
    #[arg(long, value_parser = ["auto", "tidy", "compact"])]
    layout: Option<String>,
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
    if (ext == "dot" || ext == "gv") && a.layout.is_some() {
        return Err(crate::args::Usage(
            "--layout applies to .svg and .png pictures, not to DOT (Graphviz lays it out)".into(),
        )
        .into());
    }
    output::check_output(&a.out, "--out", &[&a.instance, &a.tree])?;
    let inst = load(&a.instance, false)?;
    let (tf, _) = load_tree(&inst, &a.tree, a.ignore_name)?;
    if ext == "dot" || ext == "gv" {
        write_atomic(
            &a.out,
            diagseq_core::dot::to_dot(&inst, &tf.tree, &tf.method).as_bytes(),
        )?;
    } else {
        let layout = a
            .layout
            .as_deref()
            .unwrap_or("auto")
            .parse()
            .map_err(anyhow::Error::msg)?;
        diagseq_runner::plot::tree(&inst, &tf.tree, &tf.method, layout, &a.out)?;
    }
    eprintln!("wrote {}", a.out.display());
    Ok(())
}
