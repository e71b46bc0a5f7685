//! # diagseq-exact
//!
//! The optimal policy tree with a proof. The cost still to come depends only
//! on the current ambiguity set F and the robot's position j (0 = home), so
//! with the instance's position API (`cost(j, i)`, `after(j, i)`,
//! `return_cost(j)`: SPEC 7.1-7.2)
//!
//! ```text
//! V(F, j) = min over tasks i splitting F of P(F) cost(j, i) + W(F_pass, j') + W(F_fail, j')
//! j' = after(j, i),   W({k}, j) = p_k return_cost(j),   W(F', j) = V(F', j) otherwise
//! ```
//!
//! is solved by a memoised depth-first branch and bound ([`engine`]) with the
//! admissible lower bounds of [`bounds`] (first move + moves home + a
//! Huffman bound on how many more tasks each fault needs, with the cost of
//! the deeper moves; and a priced cover bound at the top states). The store is keyed by
//! the fault set alone, a fixed-width bitset (`[u64; W]`, W chosen from K
//! up to 4096 faults); for each set it keeps what is known of C(F, i) =
//! W(F_pass, j') + W(F_fail, j') for every splitting task i, in two flat
//! arenas. A robotic task's j' is its own position whatever j, so what was
//! learnt from one position serves every other: no heap allocation per
//! state. A stationary task (a software task: fixed duration, the robot
//! stays at j) has a C that depends on j: the record keeps a bound valid
//! for every j and a side table keeps what is known per (F, j, task).
//! Instances with poses reach the solver compiled (one task per (task, pose)
//! pair, each its own position). Two-fault sets are priced from a table of
//! the cheapest distinguishing task per pair and position, three-fault
//! sets in closed form from it (the first task splits off one fault, which
//! goes home, and leaves a pair): neither is ever stored.
//!
//! Poses: a user task's (task, pose) pairs have one signature column, so
//! they split every set alike and a path holds at most one of them. The
//! bounds use it (a move into a task is from a task of another class, the
//! depth terms count one move per class), a record prices each distinct
//! split of its set once, and a pose that is never dearer to enter by
//! more than it saves on leaving dominates another where both split a set
//! alike (the `dominance` module, a switch; without split classes, as on
//! instances without poses, it checks sets of at most six faults only:
//! tasks of different fail sets seldom split larger sets alike).
//!
//! Bounds that see sparse signatures: the split-size depth bound of
//! [`bounds`], the cover bound of the `cover` module (the LP dual of each
//! fault's hitting set, joined to the depth bound; on the top states once
//! the bound raising runs: at 25x40 with `--max-faults 2` the median gap
//! after 60 s falls from 50.3 % to 40.0 %), and the similarity bound of the `similar`
//! module (a tree's cost splits over any partition of its faults: a new
//! set F's candidates start from what the store knows of F \ A, for every
//! side A of at most six faults of a split of F, plus A's own part below
//! each candidate, priced from the candidate's position; at density 0.1,
//! 25x40, ten instances: 0.57 M states against 5.23 M without it and 3.25 M
//! with its one-fault form before, and 0.37 M with the bound applied
//! again to a set about to be expanded once the store has grown by about
//! 1.41 times; it runs where tasks split off at most 26 % of the faults
//! on average (15 % above 128 faults), since on dense signatures its
//! look-ups cost more than they save; at density 0.2, 40x80, it halves
//! the time of a proof).
//!
//! Information bound ([`Switches::info_bound`], on; statistic
//! `info_raises`): below a candidate i, the splits must learn what is
//! left of the entropy of F's priors once i's own split is known, a task t
//! teaches at most what its outcomes add to those of the tasks before it
//! (a polymatroid: the entropy of the partition its outcomes cut), and a
//! vertex costs at least the cheapest move into its task. Edmonds' greedy
//! over the tasks by that move prices every candidate of a set from one
//! sequence (the `info` module, with the proof). It runs on sparse
//! signatures only (the share of [`info::INFO_MAX_SPLIT`]), where a task
//! splits off few faults and so teaches little: at density 0.1, 40x80
//! (seed 1, first instance) the root's bound rises from 6.89 to 9.01 (the
//! tree costs 16.08), and the ten seed-1 instances end a median 11.6 %
//! below the tree after 60 s, against 14.0 % without it.
//!
//! Every technique is a switch ([`Switches`]): turning one off may change
//! the time, never the optimum (the tests check every combination). Under a
//! time or memory limit the solver returns its best tree (the caller's
//! incumbent mended by the store, a tree completed at the root, or a tree
//! chosen greedily by the bounds) and a valid global lower bound: the least recorded cost over the
//! root's candidates. The memory limit caps the store's bytes: its tables'
//! allocations, counting the moment a growing table holds its old and new
//! allocation, and its candidate arrays, reserved whole under a limit, by
//! the bytes ever written. Under a time limit the store evicts at its
//! limit instead of stopping ([`Switches::evict`], the `store` module): it
//! keeps the sets that hold the most search work per byte, whose values
//! stay valid bounds, and the search goes on. Two
//! threads ([`ExactConfig::threads`]) run a portfolio of two searches (the
//! `parallel` module).
//!
//! Walk bound ([`Switches::walk_bound`], on; statistic `walk_raises`):
//! the bounds above price each move of a fault's path at its task's
//! cheapest way in, from whichever task is nearest; on tasks placed in a
//! plane those cheapest ways in seldom chain into one path. The `walk`
//! module keeps, per task q, the least cost B_d(q) of a walk from q
//! through at least d more tasks and home (no task of the class before,
//! nor of the one before that), non-decreasing in d, and prices a child
//! below q at sum_k p_k B_{d_k}(q) over the Huffman depth profile (its
//! terms L_t and H), the larger of that and the per-move bound (the proof
//! in the module; stationary tasks on the path are priced at their least
//! durations). At the default density
//! it is the bound that matters: 40x80 (seed 1, first instance) is proven
//! with 0.09 M states against 0.52 M, the ten seed-1 60x120 instances are
//! all proven, in a median of 10.4 s (2 of 10 within 60 s before), and
//! at 100x200 2 of 10 are proven and the median gap after 60 s is 6.6 %
//! (19.8 % before; `results/bench/exact-walk.txt`). The statistic counts
//! the record candidates' sides and the search's child bounds it raised
//! (not the deferred cheap bounds, the shared splits of poses, nor the
//! bounds with the cache off).
//!
//! Kraft relaxation ([`Switches::kraft_bound`], on; statistic
//! `kraft_raises`): the walk bound above charges every depth beyond the
//! Huffman profile's at the least increment of B; when the increments
//! vary, another depth profile can be cheaper than Huffman's. Every
//! binary tree's depths satisfy Kraft's inequality, and the least
//! sum_k p_k B_{d_k}(q) over the profiles it allows is bounded below by a
//! fractional knapsack whose Lagrangian dual is evaluated in O(n) per
//! multiplier (one guess of the multiplier in the search; the proof in the `walk`
//! module). The walk bound takes the larger of the two forms; it is off
//! on sparse signatures and with poses, where it cost more than it pruned
//! (`walk::KRAFT_MIN_SPLIT`). On dense
//! 40x80 (seed 1, first three instances) the proofs take 0.06, 0.36 and
//! 0.29 M states against 0.09, 0.51 and 0.52 M.
//!
//! Zone bound ([`Switches::zone_bound`], on): the changeovers between
//! groups of cheap moves (instruments) that a fault's path cannot avoid,
//! found in the durations and added to the cover floors (the `zones`
//! module).
//!
//! Deferred candidate bounds ([`Switches::lazy_bounds`], on; statistic
//! `lazy_refined`): on instances of 16 faults and 20 tasks or more, a new set's (but
//! the root's) robotic candidates are recorded with a
//! cheap bound of C(F, i) — its sides of one or two faults exactly, the
//! larger sides' moves, and arr times the larger of H(F) - P(F) (a split
//! followed by Huffman trees is a tree over F, so H(A) + H(B) >= H(F) -
//! P(F)) and the sides' entropy bounds — that needs no look-up in the
//! store and no Huffman merge per side. A candidate's full static bound
//! (the store's knowledge of its children, their own Huffman costs) is
//! computed only when a search is about to try it; the cheap bound alone
//! prunes the others. On plain 40x80 instances 80-85 % of the candidates
//! never need the full bound; the proof of 60x120 (seed 1, first instance)
//! falls from 108 s to 44-49 s (the module `engine::record`; the cheap bound
//! is at most the static one, a test checks it on 2,000+ candidates).
//!
//! Anytime bound ([`Switches::bound_raising`], on): under a time limit the
//! plain depth-first search has the first half (or
//! [`ExactConfig::raise_after`]); if it has not finished, the root is
//! searched again with budgets rising from its bound towards the incumbent
//! (steps of 0.5 % to 20 % of the remaining gap, adapted to how long
//! each search takes, a search that overruns a quarter of the time left
//! stopped and followed by a smaller step: the `raise` module). A search below a target T
//! either finds the optimum or proves V >= T, and the store keeps what each
//! step learnt, so the global bound rises after every step.
//! [`solve_traced`] returns the bound and the incumbent over time (a point
//! per step); the bound never decreases along it. Measured: proofs that
//! finish within half the limit search exactly the states they did before;
//! raising from the start costs 1.3-1.9x the states of a plain proof with
//! the local-search incumbent (25x40 and 40x80). After 60 s at 100x200
//! (seed 1) the bound is 29 % below the tree (34 % without); after 20 s at
//! 40x80, density 0.1 (seed 9), 31 % (58 % without)
//! (`results/bench/exact-sparse.txt`).
//!
//! Improver ([`ExactConfig::improver`], [`Switches::improver`]; statistic
//! `improver_value`): when the bound raising takes over (at half the time
//! limit, or at the first eviction under a memory limit), the caller's
//! stronger heuristic (the runner's: the rollout) is called once with a
//! tenth of the time left ([`IMPROVER_SHARE`]); a tree the evaluator prices
//! below the incumbent becomes the incumbent, which the raising then aims
//! at and a stop returns (mended). A proof within the first half never
//! calls it, so proofs take the time they did.
//!
//! Mended incumbent (statistic `spliced_subtrees`): a search stopped early
//! (a time or memory limit, an interrupt; not the uncertain-outcome
//! solver's) returns the incumbent with every subtree that the store proves
//! dearer than one of its exact candidates replaced by that candidate's
//! tree, bottom-up, so never dearer than the incumbent, and checked by the
//! evaluator (the `engine::splice` module); the best root candidate proven
//! exact still wins if cheaper. The trace and the progress lines show the
//! mended incumbent's value as it falls. On the ten seed-1 100x200
//! instances at 60 s, side by side with the solver before it, the returned
//! tree is cheaper on 5 (by 0.03-0.45 %), the median gap 6.67 % against
//! 6.89 % (`results/bench/exact-mended.txt`).
//!
//! Statistics: [`ExactStats`], flattened into
//! [`diagseq_core::Outcome::stats`]. The reported value is the search's own
//! (the DP value of the rebuilt tree), so [`diagseq_core::Outcome::verify`]
//! is a real check of the rebuilt tree; a mended incumbent's is the
//! evaluator's. [`ExactConfig::control`] carries the
//! deadline (checked every 256 expanded states), an interrupt flag (status
//! `interrupted`) and a progress sink called about every second.
//!
//! Measured on this project's 2-core machine (`diagseq bench --method exact
//! --sizes 10x10,25x40,30x60,40x80,50x100 --instances 10 --repeat 1
//! --time-limit 60`, medians, local-search incumbent included): see
//! `results/bench/exact.txt`. On those plain instances, against the binary
//! behind that file (f27cd4d), paired whole-process CPU is 0.99x at 25x40
//! and 30x60, 1.06x at 40x80 and 1.05x on one 50x100 instance (a shared
//! machine), with the same optima, 4-7 % fewer states and fewer
//! instructions (`results/bench/exact-plain-ratio.txt`).
//!
//! The solver does not depend on the heuristics; a caller may pass an
//! incumbent tree ([`ExactConfig::incumbent`]) to prune from the start.
//!
//! ```
//! use diagseq_core::generator::{generate, GeneratorConfig};
//! use diagseq_exact::{solve, ExactConfig};
//! let inst = generate(&GeneratorConfig::new(8, 10, 3), 1).unwrap();
//! let mut out = solve(&inst, &ExactConfig::default());
//! assert_eq!(out.status, diagseq_core::Status::Optimal);
//! assert_eq!(out.lower_bound, out.value); // the DP value, both
//! out.verify(&inst, 1e-9).unwrap(); // the evaluator agrees with it
//! ```

mod bits;
pub mod bounds;
mod cover;
mod dominance;
pub mod engine;
pub mod info;
mod parallel;
mod raise;
mod similar;
mod store;
pub mod uncertain;
mod walk;
mod zones;

pub use uncertain::solve_uncertain;

use bits::Bits;
use bounds::Renumbered;
use diagseq_core::{evaluate, Control, Instance, Outcome, PolicyTree, Status};
use engine::{Abort, Engine};
use std::time::{Duration, Instant};

/// The pruning techniques, each a switch (all on by default).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Switches {
    /// Start from the caller's incumbent value as the budget.
    pub incumbent: bool,
    /// The move bound (first move, moves home, later moves).
    pub move_bound: bool,
    /// The Huffman bound on the number of tasks per fault.
    pub huffman_bound: bool,
    /// Try the candidate tasks in order of their lower bound.
    pub child_ordering: bool,
    /// Memoise states (off: plain exhaustive recursion; tiny instances only).
    pub cache: bool,
    /// Solve two- and three-fault sets directly (in closed form, never
    /// stored).
    pub terminal: bool,
    /// The cover bound: per fault, the LP dual of the hitting set of the
    /// tasks that tell it apart from the rest of its set, priced with the
    /// cheapest moves into those tasks beyond the least, joined to the
    /// depth bound; applied to the top states once the root is searched
    /// again (the bound raising), see the `cover` module.
    pub cover_bound: bool,
    /// Iterative bound raising at the root: under a time limit, once half
    /// of it is spent, search with budgets that rise from the root's bound
    /// towards the incumbent, so the global lower bound rises steadily (an
    /// anytime bound) instead of only when a root candidate is finished.
    pub bound_raising: bool,
    /// The split-size depth bound: when every task splits off few faults
    /// (sparse signatures), fewer faults can end shallow than Kraft's 2^m.
    pub split_bound: bool,
    /// Similarity: a new set's candidates start from what the store knows
    /// of its subsets F \ A, A a small side of one of its splits, plus A's
    /// own part (on sparse instances satisfying the triangle inequality;
    /// see the `similar` module).
    pub similarity: bool,
    /// At the memory limit, under a time limit: keep the sets that hold the
    /// most search work per byte, drop the rest and search on (see the
    /// `store` module) instead of stopping.
    pub evict: bool,
    /// Dominance: a robotic task is no candidate of a set where a task
    /// that is never dearer to enter by more than it saves on leaving
    /// splits the set alike (see the `dominance` module).
    pub dominance: bool,
    /// The zone bound: with the cover floors, the changeovers between
    /// zones of cheap moves (instruments, found in the durations) that a
    /// fault's path cannot avoid (see the `zones` module).
    pub zone_bound: bool,
    /// Deferred candidate bounds: a new set's robotic candidates get a
    /// cheap bound (the children's moves and a Huffman term shared by both
    /// sides) and their full static bound only when a search is about to
    /// try them (most never are: pruned by the cheap bound alone).
    pub lazy_bounds: bool,
    /// The information bound: what the splits below a candidate must
    /// learn of the fault (the entropy of the set's priors less the
    /// candidate's split), bought at the cheapest moves into the tasks
    /// that can teach it (a polymatroid greedy; see the `info` module).
    pub info_bound: bool,
    /// The walk bound: a fault's moves below a task priced as one walk
    /// through the positions (the least walk of at least as many tasks,
    /// with a table over the tasks), joined to the Huffman depth terms;
    /// children below robotic tasks (see the `walk` module).
    pub walk_bound: bool,
    /// The Kraft relaxation of the walk bound's depth part: the least
    /// sum_k p_k B_{d_k}(q) over depth profiles that satisfy Kraft's
    /// inequality, relaxed to a fractional knapsack and priced by its
    /// Lagrangian dual, where it is above the Huffman-profile form (see
    /// the `walk` module; with the walk bound only).
    pub kraft_bound: bool,
    /// Under a time limit, once the bound raising takes over, ask the
    /// [`ExactConfig::improver`] (if the caller gave one) for a better
    /// incumbent. Not among [`Switches::TOGGLES`]: it acts only under a
    /// time limit, as `evict` does.
    pub improver: bool,
}

impl Switches {
    /// How many switches [`Switches::combination`] varies.
    pub const TOGGLES: u32 = 16;

    /// One combination of the switches, for tests that try them all: bit b
    /// of `mask` sets the b-th switch in the order incumbent, move_bound,
    /// huffman_bound, child_ordering, cache, terminal, cover_bound,
    /// bound_raising, split_bound, similarity, dominance, zone_bound,
    /// lazy_bounds, info_bound, walk_bound, kraft_bound;
    /// `evict` stays on
    /// (it acts only at a memory limit).
    pub fn combination(mask: u32) -> Switches {
        let on = |b: u32| mask & (1 << b) != 0;
        Switches {
            incumbent: on(0),
            move_bound: on(1),
            huffman_bound: on(2),
            child_ordering: on(3),
            cache: on(4),
            terminal: on(5),
            cover_bound: on(6),
            bound_raising: on(7),
            split_bound: on(8),
            similarity: on(9),
            dominance: on(10),
            zone_bound: on(11),
            lazy_bounds: on(12),
            info_bound: on(13),
            walk_bound: on(14),
            kraft_bound: on(15),
            evict: true,
            improver: true,
        }
    }
}

impl Default for Switches {
    fn default() -> Self {
        Switches {
            incumbent: true,
            move_bound: true,
            huffman_bound: true,
            child_ordering: true,
            cache: true,
            terminal: true,
            cover_bound: true,
            bound_raising: true,
            split_bound: true,
            similarity: true,
            evict: true,
            dominance: true,
            zone_bound: true,
            lazy_bounds: true,
            info_bound: true,
            walk_bound: true,
            kraft_bound: true,
            improver: true,
        }
    }
}

/// Limits and options of an exact solve.
#[derive(Debug, Clone, Default)]
pub struct ExactConfig {
    /// Deadline, interrupt flag and progress sink.
    pub control: Control,
    /// A cap on the bytes of the state store.
    pub memory_limit_bytes: Option<u64>,
    pub switches: Switches,
    /// An incumbent tree from any source (its value is the evaluator's).
    pub incumbent: Option<PolicyTree>,
    /// With [`Switches::bound_raising`]: how long the plain depth-first
    /// search runs before the bound raising takes over. None: half the time
    /// limit, and no raising without one.
    pub raise_after: Option<Duration>,
    /// Threads: 2 runs the portfolio of the `parallel` module (two
    /// searches, the better answer of the two); 0 or 1, one thread.
    pub threads: usize,
    /// A stronger heuristic, called once when the bound raising takes
    /// over: at the switch (the plain search has not finished within half
    /// the time limit, so never on a proof within it) or at the first
    /// eviction under a memory limit. A tree it returns that the
    /// evaluator prices below the incumbent becomes the incumbent: the
    /// raising aims at it and a stop returns it (mended by the store).
    pub improver: Option<Improver>,
}

/// A heuristic the solver may call for a better incumbent: given the
/// instance it searches and a deadline, a tree or None. The caller's (the
/// runner passes the rollout), so that the exact crate stays independent
/// of the heuristics.
#[derive(Clone)]
pub struct Improver(pub std::sync::Arc<ImproverFn>);

/// [`Improver`]'s function.
pub type ImproverFn = dyn Fn(&Instance, Option<Instant>) -> Option<PolicyTree> + Send + Sync;

impl std::fmt::Debug for Improver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Improver")
    }
}

/// The share of the time left that [`ExactConfig::improver`] may use.
pub const IMPROVER_SHARE: f64 = 0.1;

impl ExactConfig {
    /// A configuration whose deadline lies `limit` from now.
    pub fn with_time_limit(limit: Duration) -> Self {
        let mut cfg = ExactConfig::default();
        cfg.control.deadline = Control::deadline_after(Instant::now(), Some(limit));
        cfg
    }
}

/// The exact search's counters (flattened into
/// [`diagseq_core::Outcome::stats`] by [`diagseq_core::flatten_stats`]).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ExactStats {
    /// States whose candidates were searched.
    pub states_expanded: u64,
    /// Fault sets in the store.
    pub sets_stored: u64,
    /// Candidates (set, task) in the store.
    pub candidates_stored: u64,
    /// Visits answered from the store.
    pub memo_hits: u64,
    /// Visits whose least candidate bound reached the budget.
    pub bound_prunes: u64,
    /// Candidates skipped by their bound.
    pub candidate_prunes: u64,
    /// Two- and three-fault sets priced in closed form.
    pub terminal_solves: u64,
    /// Candidates whose static bound the cover floor raised.
    pub cover_raises: u64,
    /// Candidates whose cover floor the zone bound raised.
    pub zone_raises: u64,
    /// Candidate bounds raised from a stored subset (the similarity bound).
    pub similarity_raises: u64,
    /// Visits that applied the similarity bound again, the store having
    /// grown since it was last applied to their set.
    pub similarity_reapplied: u64,
    /// Candidates left out of a record by a dominating task that splits
    /// the set alike.
    pub dominated_candidates: u64,
    /// Candidates not searched because their children's bounds at the
    /// position reached the budget.
    pub child_prunes: u64,
    /// Deferred candidate bounds made full before a search tried the
    /// candidate ([`Switches::lazy_bounds`]; the rest of
    /// `candidates_stored` kept their cheap bound).
    pub lazy_refined: u64,
    /// Candidate bounds raised by their information floor
    /// ([`Switches::info_bound`]).
    pub info_raises: u64,
    /// Static child bounds of the search and sides of new records' full
    /// candidate bounds that the walk bound raised ([`Switches::walk_bound`];
    /// the deferred cheap bounds and the shared splits of poses are not
    /// counted).
    pub walk_raises: u64,
    /// Of those, the walk bounds whose depth part came from the Kraft
    /// relaxation ([`Switches::kraft_bound`]).
    pub kraft_raises: u64,
    /// Root searches of the bound raising (1 without it).
    pub root_searches: u64,
    /// Evictions at the memory limit ([`Switches::evict`]).
    pub evictions: u64,
    /// Sets dropped by the evictions.
    pub sets_evicted: u64,
    /// The store's bytes at the end (as the memory limit counts them).
    pub store_bytes: u64,
    /// The incumbent's value, when one was given.
    pub incumbent_value: Option<f64>,
    /// Subtrees of the incumbent that the store's exact candidates
    /// replaced when the search stopped early (the module
    /// `engine::splice`; 0 when the mended tree was not kept).
    pub spliced_subtrees: u64,
    /// The value of the [`ExactConfig::improver`]'s tree, when it was
    /// called (it became the incumbent if below `incumbent_value`).
    pub improver_value: Option<f64>,
}

/// The largest K the solver takes: its fault sets have fixed widths, the
/// widest 64 words. [`solve`] of a larger instance returns no tree, status
/// [`Status::Error`] (the runner refuses it first, with a message).
pub const MAX_FAULTS: usize = 64 * 64;

/// Solves `inst` to optimality, or to the limits of `cfg`.
pub fn solve(inst: &Instance, cfg: &ExactConfig) -> Outcome {
    solve_traced(inst, cfg).0
}

/// One point of the anytime trace: the proven lower bound and the best
/// tree's value at a moment of the solve.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TracePoint {
    /// Seconds since the solve started.
    pub time_s: f64,
    /// The global lower bound proven by then.
    pub bound: f64,
    /// The best known tree's value by then (None before there is one).
    pub incumbent: Option<f64>,
}

/// [`solve`], with the trace of the global bound and the incumbent over
/// time: a point after every root search (each step of the bound raising)
/// and one at the end. The bound never decreases along the trace.
pub fn solve_traced(inst: &Instance, cfg: &ExactConfig) -> (Outcome, Vec<TracePoint>) {
    let k = inst.n_faults();
    let mut trace = Vec::new();
    if k > MAX_FAULTS {
        let out = Outcome {
            method: "exact".into(),
            tree: None,
            value: None,
            lower_bound: None,
            status: Status::Error,
            time_s: 0.0,
            stats: Default::default(),
            sequence: None,
        };
        return (out, trace);
    }
    if cfg.threads >= 2 {
        return parallel::solve_two(inst, cfg);
    }
    let out = match k.div_ceil(64) {
        0 | 1 => run::<1>(inst, cfg, &mut trace),
        2 => run::<2>(inst, cfg, &mut trace),
        3 | 4 => run::<4>(inst, cfg, &mut trace),
        5..=8 => run::<8>(inst, cfg, &mut trace),
        9..=16 => run::<16>(inst, cfg, &mut trace),
        17..=32 => run::<32>(inst, cfg, &mut trace),
        _ => run::<64>(inst, cfg, &mut trace),
    };
    (out, trace)
}

/// A budget slightly above the incumbent's value, so that an optimum equal
/// to it is proven and its tree rebuilt by the search.
fn budget_above(v: f64) -> f64 {
    v + BUDGET_SLACK * v.abs().max(f64::MIN_POSITIVE) + f64::MIN_POSITIVE
}

/// The relative margin of [`budget_above`]: an optimum within it of the
/// incumbent's value is reported as the incumbent.
const BUDGET_SLACK: f64 = 1e-9;

fn run<const W: usize>(
    inst: &Instance,
    cfg: &ExactConfig,
    trace_out: &mut Vec<TracePoint>,
) -> Outcome {
    let start = Instant::now();
    let k = inst.n_faults();
    if k == 1 {
        return single_fault(start, trace_out);
    }
    let b = Renumbered::<W>::with_walk(inst, cfg.switches.walk_bound);
    let all = Bits::<W>::full(k);
    // Under a memory limit the candidate arenas are reserved whole, so that
    // an eviction compacts the store in place (the `store` module). Should
    // the reservation fail, an evicting search runs below the limit less
    // the share kept, so that the old and the compacted store fit within
    // the limit together.
    let keep = match (cfg.memory_limit_bytes, cfg.control.deadline) {
        (Some(m), Some(_)) if cfg.switches.evict => Some(m as f64 * store::KEEP_SHARE),
        _ => None,
    };
    let mut eng = Engine::<W>::new(&b, cfg, start, all);
    if !eng.reserve_arenas() {
        if let Some(k) = keep {
            eng.max_bytes -= k;
        }
    }
    let mut evictor = store::Evictor::default();
    let incumbent = cfg
        .incumbent
        .as_ref()
        .filter(|_| cfg.switches.incumbent)
        .and_then(|t| {
            evaluate(inst, t)
                .ok()
                .map(|e| (t.clone(), e.expected_duration))
        });
    eng.incumbent_value = incumbent.as_ref().map(|(_, v)| *v);
    let given = eng.incumbent_value;
    eng.incumbent_tree = incumbent.as_ref().map(|(t, _)| t.clone());
    let budget = incumbent
        .as_ref()
        .map_or(f64::INFINITY, |(_, v)| budget_above(*v));
    // Under a time limit, the plain depth-first search has the first
    // half; if it has not finished by then, the bound raising continues
    // from what the store has learnt.
    if cfg.switches.bound_raising {
        eng.switch_at = match cfg.raise_after {
            Some(after) => Some(start + after),
            None => cfg
                .control
                .deadline
                .map(|d| start + d.saturating_duration_since(start) / 2),
        };
    }
    let first = eng.solve(all, 0, budget, 0);
    // When the bound raising takes over (at the switch, or at the first
    // eviction under a memory limit), the improver's turn.
    let improver = cfg.improver.as_ref().filter(|_| cfg.switches.improver);
    let mut on_raise = |eng: &mut Engine<'_, W>| {
        if let Some(imp) = improver {
            improve(inst, eng, imp, cfg.control.deadline);
        }
    };
    let answer = store::resume(
        &mut eng,
        all,
        budget,
        keep,
        &mut evictor,
        first,
        &mut on_raise,
    );
    // The improver's tree, if it replaced the caller's.
    let incumbent = match (eng.incumbent_tree.clone(), eng.incumbent_value) {
        (Some(t), Some(v)) => Some((t, v)),
        _ => incumbent,
    };
    let (value, exact) = (answer.value(), answer.is_exact());
    let mut stats = stats_of(&eng, &evictor);
    stats.incumbent_value = given;
    // The value reported is the search's own (the DP value, or the
    // incumbent's; a mended incumbent's is the evaluator's):
    // `Outcome::verify` compares it with the evaluator's.
    let (tree, tree_value, lower_bound, status) = if exact && eng.abort.is_none() {
        (eng.tree(all), value, value, Status::Optimal)
    } else if eng.abort.is_none() {
        // Not below the budget: the incumbent is optimal (within BUDGET_SLACK).
        match incumbent {
            Some((t, v)) => (t, v, value.min(v), Status::Optimal),
            None => {
                let t = eng.tree(all);
                let v = value_of(inst, &t);
                (t, v, value.min(v), Status::Optimal)
            }
        }
    } else {
        let (t, v, lb, status, spliced) = stopped_early(inst, &mut eng, all, incumbent);
        stats.spliced_subtrees = spliced;
        // The trace's last point shows the returned tree's value.
        eng.incumbent_tree = None;
        eng.mended = None;
        eng.incumbent_value = Some(v);
        (t, v, lb, status)
    };
    eng.mark(lower_bound);
    trace_out.clear();
    trace_out.extend(eng.trace.iter().copied());
    let mut out = Outcome::with_tree("exact", tree, tree_value, status);
    out.lower_bound = Some(lower_bound);
    out.stats = diagseq_core::flatten_stats(&stats);
    out.time_s = start.elapsed().as_secs_f64();
    out
}

/// Calls the improver with its share of the time left and keeps its tree
/// as the incumbent if the evaluator prices it lower.
fn improve<const W: usize>(
    inst: &Instance,
    eng: &mut Engine<'_, W>,
    imp: &Improver,
    cfg_deadline: Option<Instant>,
) {
    let now = Instant::now();
    let until = cfg_deadline.map(|d| {
        let left = d.saturating_duration_since(now);
        now + left.mul_f64(IMPROVER_SHARE)
    });
    let Some(tree) = (imp.0)(inst, until) else {
        return;
    };
    let Ok(e) = evaluate(inst, &tree) else {
        return;
    };
    eng.improver_value = Some(e.expected_duration);
    if eng.incumbent_value.is_none_or(|v| e.expected_duration < v) {
        eng.incumbent_value = Some(e.expected_duration);
        eng.incumbent_tree = Some(tree);
    }
}

/// The statistics of a finished search.
fn stats_of<const W: usize>(eng: &Engine<'_, W>, evictor: &store::Evictor) -> ExactStats {
    let c = &eng.counters;
    ExactStats {
        states_expanded: c.expanded,
        sets_stored: eng.memo.len() as u64,
        candidates_stored: eng.cand_value.len() as u64,
        memo_hits: c.memo_hits,
        bound_prunes: c.bound_prunes,
        candidate_prunes: c.candidate_prunes,
        terminal_solves: c.terminal,
        cover_raises: c.cover_raises,
        zone_raises: c.zone_raises,
        similarity_raises: c.similarity_raises,
        similarity_reapplied: c.similarity_reapplied,
        dominated_candidates: c.dominated,
        child_prunes: c.child_prunes,
        lazy_refined: c.refined,
        info_raises: c.info_raises,
        walk_raises: c.walk_raises,
        kraft_raises: c.kraft_raises,
        root_searches: eng.trace.len().max(1) as u64,
        evictions: evictor.evictions,
        sets_evicted: evictor.sets_dropped,
        store_bytes: eng.store_bytes() as u64,
        incumbent_value: eng.incumbent_value,
        spliced_subtrees: 0,
        improver_value: eng.improver_value,
    }
}

/// One fault: the leaf, optimal at 0.
fn single_fault(start: Instant, trace_out: &mut Vec<TracePoint>) -> Outcome {
    trace_out.push(TracePoint {
        time_s: 0.0,
        bound: 0.0,
        incumbent: Some(0.0),
    });
    let mut o = Outcome::with_tree("exact", PolicyTree::leaf(0), 0.0, Status::Optimal);
    o.lower_bound = Some(0.0);
    o.time_s = start.elapsed().as_secs_f64();
    o
}

/// The evaluator's value of a tree the search did not price.
fn value_of(inst: &Instance, t: &PolicyTree) -> f64 {
    evaluate(inst, t)
        .map(|e| e.expected_duration)
        .unwrap_or(f64::INFINITY)
}

/// After a limit or an interrupt: the best of the incumbent (mended by
/// the store, with the number of subtrees replaced) and the best root
/// candidate proven exact, else a tree chosen by the bounds; the global
/// bound is the least recorded cost over the root's candidates.
fn stopped_early<const W: usize>(
    inst: &Instance,
    eng: &mut Engine<'_, W>,
    all: Bits<W>,
    incumbent: Option<(PolicyTree, f64)>,
) -> (PolicyTree, f64, f64, Status, u64) {
    let lb = eng.root_bound(all);
    let mut best = incumbent;
    // The incumbent mended by the store's exact candidates (the module
    // `engine::splice`), checked by the evaluator.
    let mut spliced = 0;
    eng.mend();
    if let Some((t, _, n)) = eng.mended.take() {
        let v = value_of(inst, &t);
        if best.as_ref().is_none_or(|b| v < b.1) {
            best = Some((t, v));
            spliced = n;
        }
    }
    if let Some((v, task)) = eng.root_best(all) {
        if best.as_ref().is_none_or(|b| v < b.1) {
            let mut tb = PolicyTree::builder();
            let root = eng.build_with(all, 0, task, &mut tb);
            best = Some((tb.finish(root), v));
            spliced = 0;
        }
    }
    let (t, v) = best.unwrap_or_else(|| {
        let t = eng.tree(all);
        let v = value_of(inst, &t);
        (t, v)
    });
    let status = match eng.abort {
        Some(Abort::Memory) => Status::MemoryLimit,
        Some(Abort::Interrupt) => Status::Interrupted,
        _ => Status::TimeLimit,
    };
    let lb = if lb.is_finite() { lb.min(v) } else { 0.0 };
    (t, v, lb, status, spliced)
}

#[cfg(test)]
mod width_tests {
    use super::*;
    use diagseq_core::generator::{generate, GeneratorConfig};
    use diagseq_core::oracle::brute_force;

    /// One instance solved with fault sets of 1, 16, 32 and 64 words: the
    /// same optimum and the same tree whatever the width (the widths above
    /// 16 words take 1,025 to 4,096 faults), and the brute-force optimum
    /// where it runs.
    #[test]
    fn every_set_width_gives_the_same_optimum_and_tree() {
        let mut compared = 0;
        for seed in 0..40u64 {
            let (n, k) = (4 + (seed % 5) as usize, 5 + (seed % 13) as usize * 4);
            if k > 1 << n {
                continue;
            }
            let mut g = GeneratorConfig::new(n, k, seed);
            g.fail_density = [0.1, 0.3, 0.5][(seed % 3) as usize];
            let inst = generate(&g, 1).unwrap();
            let cfg = ExactConfig::default();
            let mut trace = Vec::new();
            let outs = [
                run::<1>(&inst, &cfg, &mut trace),
                run::<16>(&inst, &cfg, &mut trace),
                run::<32>(&inst, &cfg, &mut trace),
                run::<64>(&inst, &cfg, &mut trace),
            ];
            for o in &outs {
                assert_eq!(o.status, Status::Optimal, "seed {seed}");
                assert_eq!(o.value, outs[0].value, "seed {seed} {n}x{k}");
                assert_eq!(o.tree, outs[0].tree, "seed {seed} {n}x{k}");
            }
            if n <= 6 && k <= 9 {
                let (bf, _) = brute_force(&inst).unwrap();
                let v = outs[3].value.unwrap();
                assert!(
                    (v - bf).abs() <= 1e-9 * bf.max(1.0),
                    "seed {seed}: {v} vs {bf}"
                );
            }
            compared += 1;
        }
        assert!(compared >= 30, "{compared} instances");
    }

    /// A saturated peel reads back as unbounded (valid for any set), and
    /// a peel below the saturation as itself.
    #[test]
    fn a_saturated_peel_reads_back_as_unbounded() {
        let rec = |peel: usize| engine::Rec {
            mass: 1.0,
            lb_any: 0.0,
            ret: 0.0,
            arr: 0.0,
            off: 0,
            len: 0,
            peel: engine::Rec::with_generation(peel.min(engine::PEEL as usize) as u16, 5),
            work: 0,
        };
        assert_eq!(rec(7).peel(), 7);
        assert_eq!(rec(1022).peel(), 1022);
        assert_eq!(rec(1023).peel(), usize::MAX);
        assert_eq!(rec(2048).peel(), usize::MAX);
        assert_eq!(rec(usize::MAX).peel(), usize::MAX);
        assert_eq!(rec(2048).generation(), 5);
    }
}
