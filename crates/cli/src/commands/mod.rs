//! One module per command group; `dispatch` is the only place that knows
//! them all.

pub mod draw;
pub mod expand;
pub mod generate;
pub mod inspect;
pub mod pose_savings;
pub mod results;
pub mod single_fault;
pub mod solve;
pub mod study;

use anyhow::Result;
use clap::Subcommand;

/// The subcommands.
#[derive(Subcommand)]
pub enum Cmd {
    /// Generate seeded random instances DIR/diag{N}x{K}_{i}.json.
    #[command(
        after_help = "Example:\n  diagseq generate --tasks 10 --faults 10 --seed 1 --count 5 --out instances/"
    )]
    Generate(generate::GenerateArgs),
    /// Check an instance and print a summary; non-zero exit if invalid.
    #[command(
        after_help = "Example:\n  diagseq validate examples/pcb4.json\n  diagseq validate bad.json --repair-out fixed.json   # metric closure"
    )]
    Validate(inspect::ValidateArgs),
    /// Evaluate a policy tree: expected duration and each fault's duration.
    #[command(
        after_help = "Example:\n  diagseq evaluate examples/pcb4.json examples/pcb4.tree.json --json"
    )]
    Evaluate(inspect::EvaluateArgs),
    /// Convert an instance between JSON and the CSV pair (signatures + durations).
    #[command(
        after_help = "Examples:\n  diagseq convert examples/pcb4.json --signatures sig.csv --durations dur.csv\n  diagseq convert --signatures sig.csv --durations dur.csv --out pcb4.json --name pcb4"
    )]
    Convert(inspect::ConvertArgs),
    /// Expand a multi-fault instance (max_faults) into the single-fault instance over its hypotheses.
    #[command(after_help = "Example:\n  diagseq expand board-mf.json --out board-hypotheses.json")]
    Expand(expand::ExpandArgs),
    /// What the single-fault assumption costs on multi-fault instances: the
    /// single-fault optimal policy run where several faults occur (wrong and
    /// incomplete diagnoses, time) against the multi-fault optimal policy.
    #[command(
        after_help = "Example:\n  diagseq generate -n 10 -k 12 -s 1 -c 5 --max-faults 2 -o mf/\n  diagseq single-fault-cost mf/*.json --csv mf/cost.csv"
    )]
    SingleFaultCost(single_fault::SingleFaultArgs),
    /// What choosing the pose saves on pose instances (over always the first
    /// pose and over the best fixed pose per task), and what the stationary
    /// tasks change in the optimal trees.
    #[command(
        after_help = "Example:\n  diagseq generate -n 10 -k 10 -s 1 -c 5 --poses 3 --stationary 2 -o ps/\n  diagseq pose-savings ps/*.json --csv ps/savings.csv"
    )]
    PoseSavings(pose_savings::PoseSavingsArgs),
    /// Draw a policy tree as a picture (.svg or .png) or as Graphviz DOT (.dot).
    #[command(
        after_help = "Examples:\n  diagseq draw examples/pcb4.json examples/pcb4.tree.json --out tree.svg\n  diagseq solve inst.json --method exact --tree-out t.json && diagseq draw inst.json t.json --out t.png"
    )]
    Draw(draw::DrawArgs),
    /// Solve an instance with one method and report (and optionally save) the tree.
    #[command(
        after_help = "Examples:\n  diagseq solve examples/pcb4.json --method ls\n  diagseq solve inst.json --method exact --time-limit 60 --json\n  diagseq solve inst.json --method milp --time-limit 30 --warm-start ls --tree-out t.json"
    )]
    Solve(solve::SolveArgs),
    /// Run an experiment config: one CSV row per (instance, method), resumable.
    #[command(
        after_help = "Examples:\n  diagseq experiment experiments/table1.toml --out results/table1 --jobs 2\n  diagseq experiment experiments/sweep.toml --out shard1 --shard 1/4"
    )]
    Experiment(results::ExperimentArgs),
    /// Render a table from a result CSV alone.
    #[command(
        after_help = "Examples:\n  diagseq report results/table1/runs.csv --format md\n  diagseq report results/sweep/runs.csv --table sweep --format latex"
    )]
    Report(results::ReportArgs),
    /// Draw the charts of a result CSV (SVG and PNG): time, gap to the
    /// optimum and savings per size and method, MILP bound against local search.
    #[command(
        after_help = "Example:\n  diagseq plot results/sweep/runs.csv --out results/sweep/plots"
    )]
    Plot(results::PlotArgs),
    /// Join shard CSVs into one (conflicting rows are an error).
    #[command(
        after_help = "Example:\n  diagseq merge shard*/runs.csv --out results/sweep/runs.csv"
    )]
    Merge(results::MergeArgs),
    /// Time a method over generated instances and print medians.
    #[command(
        after_help = "Example:\n  diagseq bench --method exact --sizes 10x10,25x40,30x60 --instances 10"
    )]
    Bench(crate::bench::BenchArgs),
    /// Step through a policy tree: interactive, JSON lines (--jsonl) or one shot (--outcomes, --outcome).
    #[command(
        after_help = "Examples:\n  diagseq run examples/pcb4.json examples/pcb4.tree.json\n  diagseq run inst.json tree.json --outcomes T1=pass,T2=fail\n  diagseq run inst.json tree.json --outcomes pf --json\n  diagseq run inst.json tree.json --outcome \"Probe, left=pass\" --outcome T2=fail\n  diagseq run inst.json tree.json --jsonl < outcomes.jsonl\nExit codes: 0 diagnosis (or next task with --outcomes), 1 bad input, 2 usage,\n  3 outcomes no known fault explains, 4 ended before a diagnosis."
    )]
    Run(crate::run::RunArgs),
    /// Export a policy tree as a flat lookup table (one row per reachable state).
    #[command(
        after_help = "Examples:\n  diagseq export examples/pcb4.json examples/pcb4.tree.json --format csv\n  diagseq export inst.json tree.json --format json-table --out table.json"
    )]
    Export(crate::export::ExportArgs),
}

/// Runs one subcommand.
pub fn dispatch(cmd: Cmd) -> Result<()> {
    match cmd {
        Cmd::Generate(a) => generate::run(a),
        Cmd::Validate(a) => inspect::validate(a),
        Cmd::Evaluate(a) => inspect::evaluate_cmd(a),
        Cmd::Convert(a) => inspect::convert(a),
        Cmd::Draw(a) => draw::run(a),
        Cmd::Expand(a) => expand::run(a),
        Cmd::SingleFaultCost(a) => single_fault::run(a),
        Cmd::PoseSavings(a) => pose_savings::run(a),
        Cmd::Solve(a) => solve::run(a),
        Cmd::Experiment(a) => results::experiment(a),
        Cmd::Report(a) => results::report(a),
        Cmd::Plot(a) => results::plot(a),
        Cmd::Merge(a) => results::merge(a),
        Cmd::Bench(a) => crate::bench::run(a),
        Cmd::Run(a) => crate::run::run(a),
        Cmd::Export(a) => crate::export::export(a),
    }
}
