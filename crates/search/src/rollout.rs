//! Rollout over a hybrid base heuristic, polished by local search: the
//! stronger method beside the paper's (issue 16; Tu and Pattipati,
//! "Rollout strategies for sequential fault diagnosis", 2003).
//!
//! The **base heuristic** H(F, j) builds a subtree for ambiguity set F below
//! position j: exactly (a memoised dynamic program over (set, parent)) when
//! |F| <= `leaf_size`, otherwise by the EPC choice at F and H on both
//! children. H is *sequentially consistent* (its subtree for (F, j) depends
//! on nothing else), so **rollout** over it — at each vertex, execute the
//! task i minimising `P(F) t[j][i] + H(F_pass, i) + H(F_fail, i)` and recurse —
//! is never worse than H itself, which is never worse than EPC.
//!
//! Candidate lists keep it fast: the look-ahead tries only the `cands`
//! splitting tasks with the best EPC ratio at a vertex, and the local search
//! over H prices insertion-with-regeneration for the `regen` best tasks by
//! EPC ratio only (see [`crate::candidates`]).
//!
//! The rollout tree is then improved by the paper's local search (both
//! operators); the local optimum's small subtrees (|F| <= `leaf_size`) are
//! replaced by exact ones where that is cheaper, and local search runs
//! again, until a round changes nothing (at most `rounds` rounds). The
//! paper's LS from EPC runs too, and the best tree is returned, so the
//! method is never worse than EPC or LS.
//!
//! Everything is deterministic (no random choice; ties go to the lowest task
//! index), so the seed does not matter. Under a deadline every phase stops
//! and the best complete tree so far is returned with status time_limit.

use crate::climb::{climb, climb_from, Priced, Start};
use crate::epc::Epc;
use crate::flat::{FailWords, Flat};
pub use crate::hybrid::{ByRollout, Hybrid};
use crate::local::Operators;
use crate::stop::Stop;
use diagseq_core::{Instance, Outcome, PolicyTree, Status};
use std::time::Instant;

/// The rollout method's parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct RolloutConfig {
    /// Subtrees of at most this many faults are solved exactly.
    pub leaf_size: usize,
    /// Most rounds of (local search, exact leaves) per start.
    pub rounds: usize,
    /// Starts: the best `starts` root tasks by rollout value, each with
    /// rollout below it, then local search.
    pub starts: usize,
    /// Kicks after the starts (see [`crate::kick`]).
    pub kicks: usize,
    /// Other tasks tried per kicked vertex: the best `alts` by look-ahead.
    pub alts: usize,
    /// Kicked vertices: the `heavy` heaviest of the best tree.
    pub heavy: usize,
    /// In the local search, regenerate sets of at most this many faults by
    /// rollout (stronger, up to N times slower per set), larger ones by the
    /// base heuristic; 0 = never.
    pub deep: usize,
    /// Candidates looked ahead per vertex by rollout: the best `cands`
    /// splitting tasks by EPC's ratio (0 = every splitting task).
    pub cands: usize,
    /// In the local search over the base heuristic, insertion-with-
    /// regeneration is priced for the best `regen` tasks by EPC's ratio at
    /// each vertex only (0 = every task).
    pub regen: usize,
    /// Above [`LIGHT_ABOVE`] units of work, use [`RolloutConfig::light`]
    /// instead (what `--method best` does: rollout's work grows steeply
    /// with size; see [`settings_for`]).
    pub scaled: bool,
}

/// Instances whose work estimate K^2 N (K faults or hypotheses, N tasks)
/// exceeds this get the light settings when [`RolloutConfig::scaled`] is
/// set. Measured (idle machine, `solve -m best` and `-m rollout`, seed 1,
/// first instance; the defaults take about 0.1-0.25 µs per unit):
///
/// | instance | K^2 N | defaults | light |
/// |---|---|---|---|
/// | 100x200 | 4.0 M | 10.5015 in 0.97 s | 10.5200 in 0.32 s |
/// | 25x40, m = 2 (820 hypotheses) | 16.8 M | 17.804 in 2.03 s | 18.094 in 0.47 s |
/// | 200x400 | 32 M | 10.7253 in 5.71 s | 10.7448 in 2.71 s |
/// | 40x60, m = 2 (1830 hypotheses) | 134 M | 16.115 in 7.15 s | 16.258 in 3.05 s |
///
/// The defaults are better everywhere, at 2-4 times the time; up to this
/// bound they take at most about 10 s. (Before, the light settings began
/// above 100 faults, which put a multi-fault 25x40 in them.)
pub const LIGHT_ABOVE: u64 = 40_000_000;

/// The settings rollout runs `cfg` with on `inst`: `cfg` itself, or with
/// [`RolloutConfig::scaled`] the light settings above [`LIGHT_ABOVE`].
pub fn settings_for(inst: &Instance, cfg: RolloutConfig) -> RolloutConfig {
    let (k, n) = (inst.n_faults() as u64, inst.n_tasks() as u64);
    if cfg.scaled && k.saturating_mul(k).saturating_mul(n) > LIGHT_ABOVE {
        RolloutConfig::light()
    } else {
        cfg
    }
}

impl Default for RolloutConfig {
    fn default() -> Self {
        // Measured on the seed-1 instances against the proven optimum
        // (README, Performance; results/bench/best.txt): one start, then 34
        // kicks over the 8 heaviest vertices' 6 best alternatives, tried by
        // look-ahead ratio, give mean gaps of 0.000 / 0.073 / 0.007 / 0.045 %
        // at 25x40 / 30x60 / 40x80 / 50x100, where 3 starts and 8 kicks of
        // one alternative each gave 0.002 / 0.196 / 0.068 / 0.063 % (24
        // kicks: 0.090 % at 30x60; 48: the same as 34).
        // Exact subtrees of 7 faults; candidate lists of 6 look-ahead tasks
        // and 8 regenerations per vertex.
        RolloutConfig {
            leaf_size: 7,
            rounds: 4,
            starts: 1,
            kicks: 34,
            alts: 6,
            heavy: 8,
            deep: 0,
            cands: 6,
            regen: 8,
            scaled: false,
        }
    }
}

impl RolloutConfig {
    /// The settings `--method best` uses: the defaults up to
    /// [`LIGHT_ABOVE`] units of work, [`RolloutConfig::light`] above.
    pub fn best() -> RolloutConfig {
        RolloutConfig {
            scaled: true,
            ..RolloutConfig::default()
        }
    }

    /// One start, no kicks, exact subtrees of at most 4 faults, every task
    /// looked ahead and regenerated: about 20 times faster than the
    /// defaults without candidate lists at 100x200.
    pub fn light() -> RolloutConfig {
        RolloutConfig {
            leaf_size: 4,
            starts: 1,
            kicks: 0,
            cands: 0,
            regen: 0,
            ..RolloutConfig::default()
        }
    }

    /// Parses the parameters after `rollout:` on the command line: a comma
    /// list of `leaf=S` (1 to 16), `starts=M` (1 to 64), `kicks=K` (0 to
    /// 1000), `alts=A` (1 to 64), `heavy=H` (1 to 64), `rounds=R` (1 to
    /// 100), `deep=D` (0 to 100000), `deep` (every set) and `cands=C` (0 to
    /// 100000, 0 = every task), `regen=G` (the same); an empty string
    /// gives the defaults; a parameter given twice is refused.
    pub fn parse(spec: &str) -> Result<RolloutConfig, String> {
        let mut c = RolloutConfig::default();
        let mut seen: Vec<&str> = Vec::new();
        for part in spec.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let name = part.split_once('=').map_or(part, |(k, _)| k);
            if seen.contains(&name) {
                return Err(format!("rollout parameter {name} is given twice"));
            }
            seen.push(name);
            if part == "deep" {
                c.deep = usize::MAX;
                continue;
            }
            let (key, value) = part.split_once('=').unwrap_or((part, ""));
            let range = match key {
                "leaf" => 1..=16,
                "starts" => 1..=64,
                "kicks" => 0..=1000,
                "alts" | "heavy" => 1..=64,
                "rounds" => 1..=100,
                "deep" => 0..=100_000,
                "cands" | "regen" => 0..=100_000,
                _ => {
                    return Err(format!(
                        "rollout parameter {part:?}: expected leaf=S, starts=M, kicks=K, alts=A, heavy=H, rounds=R, deep=D (or deep alone: every set), cands=C or regen=G"
                    ))
                }
            };
            let v = value
                .parse::<usize>()
                .ok()
                .filter(|v| range.contains(v))
                .ok_or_else(|| {
                    format!(
                        "rollout parameter {key}: {value:?} is not a whole number from {} to {}",
                        range.start(),
                        range.end()
                    )
                })?;
            match key {
                "leaf" => c.leaf_size = v,
                "starts" => c.starts = v,
                "kicks" => c.kicks = v,
                "alts" => c.alts = v,
                "heavy" => c.heavy = v,
                "deep" => c.deep = v,
                "cands" => c.cands = v,
                "regen" => c.regen = v,
                _ => c.rounds = v,
            }
        }
        Ok(c)
    }
}

/// What [`polish`] returns: the tree, its value, whether the deadline
/// stopped it, and its prices when it is a local optimum of the last climb.
pub(crate) type Polished = (PolicyTree, f64, bool, Option<Priced>);

/// Local search rounds from `start` (see the module docs): LS, then exact
/// small subtrees, until a round changes nothing.
pub(crate) fn polish(
    inst: &Instance,
    cfg: RolloutConfig,
    hybrid: &mut Hybrid<'_>,
    mut start: Start<'_>,
    deadline: Option<Instant>,
) -> Polished {
    let ops = Operators::default();
    let stop = Stop {
        deadline,
        interrupt: None,
    };
    for _ in 0..cfg.rounds.max(1) {
        let (c, priced) = if cfg.deep > 0 {
            let mut by = ByRollout(hybrid, cfg.deep);
            climb_from(inst, start, ops, &mut by, stop.clone(), true)
        } else {
            climb_from(inst, start, ops, hybrid, stop.clone(), true)
        };
        if c.stopped {
            return (c.tree, c.value, true, None);
        }
        match hybrid.exact_leaves(&c.tree) {
            Some(t) => start = Start::Tree(t),
            None => return (c.tree, c.value, false, priced),
        }
    }
    // The last round's exact subtrees changed the tree: not priced.
    let (Start::Tree(tree) | Start::Replaced { tree, .. }) = start;
    let value = Flat::new(inst, &FailWords::new(inst), &tree).cost[0];
    (tree, value, false, None)
}

/// Rollout, local search and exact leaves (see the module docs) under
/// `deadline`: status heuristic, or time_limit when the deadline stopped it.
pub fn rollout_until(inst: &Instance, cfg: RolloutConfig, deadline: Option<Instant>) -> Outcome {
    let cfg = settings_for(inst, cfg);
    let start = Instant::now();
    let mut epc = Epc::with_deadline(inst, deadline);
    let (initial, initial_value) = epc.tree();
    let mut stopped = epc.was_late();
    let mut best = (initial.clone(), initial_value);
    let keep = |t: PolicyTree, v: f64, best: &mut (PolicyTree, f64)| {
        if v < best.1 {
            *best = (t, v);
        }
    };
    // The paper's LS from EPC: the method is never worse than it.
    let ls = climb(inst, initial, Operators::default(), &mut epc, deadline);
    stopped |= ls.stopped;
    let ls_value = ls.value;
    keep(ls.tree, ls.value, &mut best);
    let mut hybrid = Hybrid::new(inst, cfg.leaf_size, deadline);
    hybrid.set_candidates(cfg.cands);
    hybrid.set_regen_candidates(cfg.regen);
    // The root tasks by their rollout value; each of the first `starts`
    // gives a start: that task at the root, rollout below, then polish.
    let all = inst.all_faults();
    // Not past the deadline: each root task's rollout is a whole
    // base-heuristic tree (seconds at 20,000 faults).
    let mut roots: Vec<(f64, usize)> = Vec::new();
    if all.len() > 1 && !stopped {
        for i in hybrid.candidates(&all, 0, |_| false) {
            if hybrid.late() {
                break;
            }
            roots.push((hybrid.with_task(&all, 0, i), i));
        }
    }
    roots.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut tried = 0;
    // The prices of `best` when a start's climb made it.
    let mut priced: Option<Priced> = None;
    for &(_, i) in roots.iter().take(cfg.starts.max(1)) {
        if stopped || hybrid.late() {
            break;
        }
        let (ps, fs) = inst.split(&all, i);
        let q = inst.after(0, i);
        let mut b = PolicyTree::builder();
        let (Some(p), Some(f)) = (
            hybrid.rollout_into(&ps, q, &mut b),
            hybrid.rollout_into(&fs, q, &mut b),
        ) else {
            break;
        };
        let root = b.test(i, p, f);
        let start = Start::Tree(b.finish(root));
        let (t, v, late, p) = polish(inst, cfg, &mut hybrid, start, deadline);
        stopped |= late;
        tried += 1;
        if v < best.1 {
            best = (t, v);
            priced = p;
        }
    }
    if !stopped {
        stopped |= crate::kick::kick(inst, cfg, &mut hybrid, (&mut best, priced), deadline);
    }
    stopped |= hybrid.was_late();
    let status = if stopped {
        Status::TimeLimit
    } else {
        Status::Heuristic
    };
    let mut out = Outcome::with_tree("rollout", best.0, best.1, status);
    out.time_s = start.elapsed().as_secs_f64();
    out.stats = diagseq_core::flatten_stats(&RolloutStats {
        initial_value,
        ls_value,
        starts: tried,
        leaf_size: cfg.leaf_size,
        hybrid_memo: hybrid.memo_len(),
    });
    hybrid.release();
    // Dropped here, local search's memo of EPC subtrees took 0.5-0.7 s
    // after a 5 s limit at 60x4096 (its sets freed one by one).
    epc.into_memo().release();
    out
}

/// The statistics of a rollout run (`Outcome::stats`, flattened by
/// [`diagseq_core::flatten_stats`]).
#[derive(Debug, Clone, serde::Serialize)]
struct RolloutStats {
    /// The EPC tree's value.
    initial_value: f64,
    /// The value of LS from EPC's tree.
    ls_value: f64,
    /// Root candidates started from.
    starts: usize,
    /// The largest fault set solved exactly.
    leaf_size: usize,
    /// Subtrees the hybrid memoised.
    hybrid_memo: usize,
}

/// [`rollout_until`] without a deadline.
pub fn rollout(inst: &Instance, cfg: RolloutConfig) -> Outcome {
    rollout_until(inst, cfg, None)
}
