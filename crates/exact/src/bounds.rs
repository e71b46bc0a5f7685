//! Admissible lower bounds on the cost-to-go V(F, j), j a position.
//!
//! Every task used below a state splits F: a task that splits a subset of F
//! splits F. A task is robotic (a fixed position pos(i)) or stationary (a
//! fixed duration d_i from anywhere, the robot stays). Let, over the tasks
//! splitting F,
//!
//! - `first(F, j)` = min `cost(j, i)` (the first move, shared by all of F),
//! - `ret(F)`      = min `return_cost(pos(i))` over the robotic ones (each
//!   fault's final move home, when its path holds a robotic task),
//! - `a_1 <= a_2 <= ...` the sorted values of e(i): for a robotic i, min
//!   over robotic splitting i' of another split class than i's of
//!   `cost(pos(i'), i)` (the cheapest way into task i from another), for a
//!   stationary one d_i; `arr = a_1`. Tasks of one split class (equal or
//!   complementary fail sets: a user task's (task, pose) pairs) split every
//!   set alike, so a path holds at most one of them: the sequence keeps
//!   each class's least e only,
//! - `H(F)`        = the Huffman cost of the priors of F, the least possible
//!   sum_k p_k d_k over binary trees with the faults of F as leaves.
//!
//! Along a fault's path, a robotic task after the path's first robotic one
//! is entered from a splitting robotic task's position, so it costs at
//! least its e; a stationary task costs its d = e; the path's first task
//! (robotic or not) costs at least `first`, and if the path's first robotic
//! task comes after stationary ones it costs at least `first` too, in place
//! of one e. So a fault whose path has d_k >= 1 tasks pays at least
//! first + S(d_k - 1) + ret with S(m) = a_1 + ... + a_m (ret: 0 when F has
//! stationary tasks and the state's position may be home). Summing, with
//! Q_m the mass of the faults deeper than m,
//!
//! ```text
//! sum_k p_k S(d_k - 1) = sum_{m>=1} a_m Q_m
//!                      = arr sum_{m>=1} Q_m + sum_{m>=2} (a_m - arr) Q_m
//!                     >= arr (H(F) - P(F)) + sum_{m>=2} (a_m - arr) L_m
//! ```
//!
//! because sum_{m>=1} Q_m = sum_k p_k d_k - P(F) >= H(F) - P(F), and at most
//! 2^m faults end at depth <= m, so Q_m >= L_m = the mass of all but the
//! 2^m largest priors of F. Hence
//!
//! ```text
//! V(F, j) >= P(F) (first + ret - arr) + arr H(F) + sum_{m>=2} (a_m - arr) L_m
//! ```
//!
//! With the Huffman switch off, H(F) is replaced by P(F) (every d_k >= 1) and
//! the depth terms are dropped; with the move bound off the static bound is
//! 0. For a child F' of F below task i, the same formula is evaluated with
//! the parent's `ret` and `a_m` (F' has fewer splitting tasks, so its minima
//! are no smaller and its sorted sequence is pointwise no smaller) and with
//! `first` = the cheapest move from i's position to another task splitting
//! F — cheap enough to price every candidate of a state. Below a
//! stationary task the child stays at the parent's position j: `first` is
//! then priced from j (or, for a bound valid for every j, the least
//! `min_in` of the other splitting tasks) and `ret` is min(ret, return
//! from j) (or 0).
//!
//! Split-size depth bound ([`Switches::split_bound`], on). Let
//! peel(F) = max over splitting tasks of min(f_i, |F| - f_i), f_i the
//! faults of F failing i: no split of F, nor of any subset of F, puts more
//! than peel(F) faults on its smaller side. In a tree over F, follow from
//! the root the larger side: at each of the first t levels it sheds at most
//! peel faults, into a subtree with at most min(peel, 2^(t-v-1)) leaves at
//! depth <= t (v its level), so at most N_t = min(2^t, 1 + sum_{v<t}
//! min(peel, 2^v)) faults end at depth <= t, and Q_t >= L_t = the mass of
//! all but the N_t largest priors, with sum_t Q_t >= sum_t L_t in place of
//! H(F) - P(F) where larger. With sparse signatures peel is small (a task
//! fails under few faults). A child uses its parent's peel (valid for a
//! subset). The caps are applied only where |F| > 6 peel: with equal
//! priors their sum beats Huffman's only from |F| / peel of about 6.7 on
//! (10 to 160 faults), and below it the loop over the depths cost 1.3 %
//! of the instructions of sparse 25x40 solves (instances 3 and 7,
//! density 0.1) while changing the states of none of the ten by more
//! than one.
//!
//! Walk bound ([`Switches::walk_bound`]): a child's static bound is the
//! larger of the bound above and the walk bound of the `walk` module,
//! which prices a fault's moves as one walk from the child's position
//! through at least its depth in tasks, over the same depth terms L_t.
//!
//! Cover bound ([`Switches::cover_bound`]): per fault, the priced tasks
//! that tell it apart from the rest of its set, joined to the depth bound;
//! see the `cover` module (`Renumbered::cover_floors` is its hook).

use crate::bits::Bits;
use crate::Switches;
use diagseq_core::Instance;
use std::cell::RefCell;

/// Per-state quantities shared by the state's bound and its children's
/// (reused in place by [`Renumbered::fill_state_info`]: no allocation per state).
#[derive(Default)]
pub(crate) struct StateInfo {
    pub mass: f64,
    /// The number of faults of the set.
    pub size: usize,
    pub split_tasks: Vec<usize>,
    pub n_split: usize,
    pub split_mask: Vec<u64>,
    pub ret: f64,
    pub arr: f64,
    /// a_m - a_1 for m = 2, 3, ...: the sorted cheapest moves into the
    /// splitting tasks, less the cheapest (module docs).
    pub incr: Vec<f64>,
    /// The class of each value of `incr` while it is built (instances with
    /// split classes).
    incr_class: Vec<u32>,
    /// The least `min_in` over the splitting tasks and the least over
    /// those of another class than the first's: (value, class).
    pub min_in_lo: [(f64, usize); 2],
    /// The most faults any split of F (or of a subset of F) can put on its
    /// smaller side: max over splitting tasks of min(f_i, |F| - f_i), with
    /// f_i = |F ∩ fails_i| ([`Switches::split_bound`]; else usize::MAX).
    pub peel: usize,
    /// Per splitting task (as `split_tasks`): a lower bound of the cost of
    /// any move into it after the state's first task.
    pub entry: Vec<f64>,
    /// Per splitting task: the cover floor of C(F, i) ([`Renumbered::cover_floors`]).
    pub floor: Vec<f64>,
    /// The cover bound's buffers.
    pub(crate) cover: crate::cover::Scratch,
}

/// The instance in the solver's internal numbering: faults sorted by prior
/// ascending (so a set's members iterate in Huffman order). Moves are
/// priced through the instance's position API, copied into flat tables.
pub(crate) struct Renumbered<const W: usize> {
    pub n: usize,
    /// Positions 0..np (0 = home).
    pub np: usize,
    pub p: Vec<f64>,
    pub to_orig: Vec<usize>,
    pub fails: Vec<Bits<W>>,
    /// `cost[pos * n + task]`: executing `task` right after being at `pos`.
    cost: Vec<f64>,
    /// The fixed position of each task, [`STATIONARY`] for a stationary one.
    pos_of: Vec<u32>,
    /// Each task's split class: tasks whose fail sets are equal or
    /// complementary split every set alike, so a path holds at most one
    /// task of a class (the (task, pose) pairs of one user task).
    pub class: Vec<u32>,
    /// For each robotic task, the tasks that dominate it where they split
    /// a set alike (the `dominance` module).
    pub dominators: Vec<Vec<u16>>,
    /// Whether two tasks are of one split class (a user task's poses).
    pub shared_classes: bool,
    /// The time home from each position (0 from home).
    ret: Vec<f64>,
    /// The time home from each robotic task's position (infinite for a
    /// stationary task, which leaves the robot where it was).
    task_ret: Vec<f64>,
    /// Whether some task is stationary.
    pub has_stationary: bool,
    /// Whether the similarity bound runs: sparse signatures (see
    /// [`SIMILARITY_MAX_SPLIT`]) and durations that satisfy the triangle
    /// inequality over the positions (home included), within 1e-9 relative
    /// (checked only on sparse signatures).
    pub similarity: bool,
    /// For each robotic task, the other tasks by `cost(pos(task), other)`
    /// ascending (empty for a stationary task).
    out_sorted: Vec<Vec<u16>>,
    /// For each robotic task, the other robotic tasks by
    /// `cost(pos(other), task)` ascending (empty for a stationary task).
    in_sorted: Vec<Vec<u16>>,
    scratch: RefCell<(Vec<f64>, Vec<f64>)>,
    k: usize,
    /// For each task, the cheapest move into it from any position (a
    /// stationary task: its duration).
    pub min_in: Vec<f64>,
    /// pair_unit for every pair a < b and position j, when small enough.
    pair_table: Option<Vec<(f64, u16)>>,
    /// Words per signature bitset over tasks.
    pub(crate) nw: usize,
    /// Each fault's signature over tasks, `nw` words per fault.
    pub(crate) sig: Vec<u64>,
    /// The zones of the zone bound (the `zones` module), if derived.
    pub(crate) zones: Option<crate::zones::Zones>,
    /// Whether the information bound runs (the `info` module): no
    /// stationary task and sparse signatures ([`crate::info::INFO_MAX_SPLIT`]).
    pub(crate) info: bool,
    /// Whether the walk bound's Kraft relaxation runs: not on sparse
    /// signatures ([`crate::walk::KRAFT_MIN_SPLIT`]) nor with split classes
    /// (poses).
    pub(crate) kraft: bool,
    /// The least set size it acts on ([`crate::info::INFO_MIN_FAULTS`];
    /// tests lower it).
    pub(crate) info_min: usize,
    /// The least set size whose candidates get the greedy again from their
    /// own split (the `info` module).
    pub(crate) info_cond_min: usize,
    /// The walk bound's table (the `walk` module).
    pub(crate) walk: Option<crate::walk::Walk>,
}

/// The similarity bound (the `similar` module) runs on an instance whose
/// tasks split off, on average, at most this share of the faults (the mean
/// of min(f_i, K - f_i) / K, f_i the faults failing task i; about the fail
/// density below one half). Measured with the bound's present form (sides
/// of up to six faults, priced from the position), `solve --method exact`
/// on seed-1 instances with and without it, one core, medians of each
/// instance's run: at fail density 0.2 (shares 0.19-0.23), 25x40, ten
/// instances, 147 ms against 188 ms (5-8 times fewer states), 30x60, four,
/// 7.2 s against 9.3 s in all, 40x80, three, 26 s against 49 s on the
/// first (0.6 GB against 1.8 GB) and on the other two a bound 6.8 % below
/// the tree after 60 s against 11.9 %, and a proof in 59 s against none;
/// at 0.25 (shares 0.24-0.29) 25x40 took a median 120 ms against 110 ms,
/// 30x60 the same 4.2 s in all, 40x80 6.9 s against 7.3 s and 39 s
/// against 56 s; at the default 0.3 (shares about 0.30) its look-ups miss
/// a store larger than the cache and it costs time: 1.4 times at 25x40
/// (three instances) and 1.5 times at 40x80 (two: 14.9 s against 10.8 s),
/// for 2-4 times fewer states.
pub const SIMILARITY_MAX_SPLIT: f64 = 0.26;

/// Above [`SIMILARITY_MAX_FAULTS`] faults the similarity bound runs only up
/// to this share (its earlier threshold): on the quotients of `max_faults:
/// 2` instances at fail density 0.1 (15x20, 150-210 hypotheses, shares
/// between the two thresholds) it halved the states but cost 12-18 % more
/// instructions (cachegrind, two instances).
pub const SIMILARITY_MAX_SPLIT_WIDE: f64 = 0.15;

/// The most faults at which [`SIMILARITY_MAX_SPLIT`] applies.
pub const SIMILARITY_MAX_FAULTS: usize = 128;

/// The mean over tasks of min(f_i, K - f_i) / K.
fn mean_split_share<const W: usize>(fails: &[Bits<W>], k: usize) -> f64 {
    if fails.is_empty() || k == 0 {
        return 0.0;
    }
    let sum: f64 = fails
        .iter()
        .map(|f| {
            let c = (f.len() as usize).min(k);
            c.min(k - c) as f64 / k as f64
        })
        .sum();
    sum / fails.len() as f64
}

/// Whether `t[a][c] <= t[a][b] + t[b][c]` for all distinct positions a, b, c
/// (1e-9 relative), `t[a * np + b]` the travel time from a to b.
fn metric(t: &[f64], np: usize) -> bool {
    (0..np).all(|a| {
        (0..np).filter(|&b| b != a).all(|b| {
            let ab = t[a * np + b];
            (0..np)
                .filter(|&c| c != a && c != b)
                .all(|c| t[a * np + c] <= (ab + t[b * np + c]) * (1.0 + 1e-9) + 1e-12)
        })
    })
}

/// Inserts `v` of class `c` into the ascending `values` (classes in
/// `classes`), keeping at most one value per class (its least) and the
/// `want` least of those: a path holds at most one task of a class, so the
/// m-th cheapest move into its later tasks is at least the m-th of the
/// classes' cheapest.
fn keep_least_per_class(
    values: &mut Vec<f64>,
    classes: &mut Vec<u32>,
    want: usize,
    v: f64,
    c: u32,
) {
    if let Some(x) = classes.iter().position(|&k| k == c) {
        if values[x] <= v {
            return;
        }
        values.remove(x);
        classes.remove(x);
    }
    if values.len() < want || v < values[values.len() - 1] {
        let at = values.partition_point(|&x| x <= v);
        values.insert(at, v);
        classes.insert(at, c);
        values.truncate(want);
        classes.truncate(want);
    }
}

/// Sets of at most this many faults build their Huffman queues on the stack.
const STACK_QUEUE: usize = 16;

/// The split-size caps are applied only where a set has more than this
/// many faults per fault its splits can peel off (module docs).
const SPLIT_MIN_RATIO: usize = 6;

/// A set's Huffman terms with the walk bound's (the `walk` module).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Terms {
    pub mass: f64,
    /// H, raised to P + sum_t L_t where that is larger.
    pub h: f64,
    /// sum over t >= 2 of `incr[t - 2]` L_t.
    pub extra: f64,
    /// sum over t >= 1 of `walk[t - 1]` L_t.
    pub wextra: f64,
    /// sum over t >= 1 of L_t.
    pub sum_l: f64,
    /// The Kraft relaxation of sum_t r_t Q_t (0 without a walk row).
    pub kraft: f64,
}

/// A child's Huffman terms and walk bound
/// ([`Renumbered::child_terms_of_len`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ChildTerms {
    pub mass: f64,
    /// H, raised to P + sum_t L_t where that is larger.
    pub h: f64,
    /// The per-move bound's depth terms.
    pub extra: f64,
    /// The walk bound (0 where it does not run).
    pub walk: f64,
    /// The walk bound's depth part came from the Kraft relaxation.
    pub by_kraft: bool,
}

/// [`Renumbered::huffman`] of the ascending priors `q1` of sum `mass`
/// (summed in that order; `q2`: scratch of the same length), with the
/// walk increments `walk` (r_1, r_2, ...; the `walk` module).
fn huffman_of_sorted_walk(
    q1: &[f64],
    q2: &mut [f64],
    mass: f64,
    incr: &[f64],
    peel: usize,
    walk: &[f64],
    lp: Option<(&[f64], &[f64], f64)>,
) -> Terms {
    let n = q1.len();
    if n < 2 {
        return Terms {
            mass,
            h: 0.0,
            extra: 0.0,
            wextra: 0.0,
            sum_l: 0.0,
            kraft: 0.0,
        };
    }
    let mut wextra = 0.0;
    // L_t (the mass of all but the N_t largest priors) from the prefix
    // sums of the ascending priors. N_t = 2^t (Kraft); with a split
    // bound, N_t <= 1 + sum_{v < t} min(peel, 2^v): along the spine of
    // larger sides each level sheds at most `peel` faults, and a shed
    // subtree rooted at depth v + 1 has at most min(peel, 2^(t-v-1))
    // leaves at depth <= t.
    let mut extra = 0.0;
    let mut sum_l = 0.0;
    let peel = peel.max(1);
    // Where 6 peel >= n the split caps are skipped (module docs; with
    // peel >= n/2 they equal Kraft's at every depth that counts): N_t =
    // 2^t, valid for any binary tree, so sum_t L_t <= H - P and only the
    // depth terms are needed.
    let kraft = peel.saturating_mul(SPLIT_MIN_RATIO) >= n;
    // The caps N_t first (non-decreasing in t), then each L_t as the sum
    // of the n - N_t smallest priors, added upwards in one pass: never a
    // difference against the mass, which would lose the small priors'
    // digits when the priors span more than 16 orders of magnitude.
    let mut caps = [0usize; 63];
    let mut depths = 0;
    let (mut t, mut shed) = (1usize, 0usize);
    while t < 63 {
        if kraft && t >= 2 && t - 2 >= incr.len() && t - 1 > walk.len() {
            break;
        }
        // Kraft's N_t = 2^t (the split caps, where they apply, are never
        // larger).
        let cap = if kraft {
            1usize << t
        } else {
            shed = shed.saturating_add(peel.min(1usize << (t - 1)));
            shed.saturating_add(1).min(1usize << t)
        };
        if cap >= n {
            break;
        }
        caps[depths] = cap;
        depths += 1;
        t += 1;
    }
    let mut ls = [0.0f64; 63];
    let (mut acc, mut at) = (0.0, 0usize);
    for x in (0..depths).rev() {
        while at < n - caps[x] {
            acc += q1[at];
            at += 1;
        }
        ls[x] = acc;
    }
    for (x, &l) in ls[..depths].iter().enumerate() {
        let t = x + 1;
        sum_l += l;
        if t >= 2 {
            extra += incr.get(t - 2).copied().unwrap_or(0.0) * l;
        }
        wextra += walk.get(t - 1).copied().unwrap_or(0.0) * l;
    }
    // In Kraft mode the loop above may stop early: the relaxation then
    // takes N_t = 2^t itself.
    // The two-queue merge: q2 holds the merged weights, ascending.
    let (mut i1, mut i2, mut w2, mut total) = (0usize, 0usize, 0usize, 0.0);
    for _ in 0..n - 1 {
        let mut take = || {
            if i1 < n && (i2 >= w2 || q1[i1] <= q2[i2]) {
                i1 += 1;
                q1[i1 - 1]
            } else {
                i2 += 1;
                q2[i2 - 1]
            }
        };
        let a = take();
        let b = take();
        total += a + b;
        q2[w2] = a + b;
        w2 += 1;
    }
    let h = total.max(mass + sum_l);
    // The Kraft relaxation (the `walk` module), where it can beat the
    // Huffman-profile form of the walk's depth part.
    let kraft_term = match lp {
        Some((g, cum, rmin)) => {
            let floor = rmin * (h - mass - sum_l) + wextra;
            crate::walk::kraft_term(
                q1,
                mass,
                (g, cum),
                &caps[..depths],
                kraft,
                floor,
                crate::walk::LP_STEPS,
            )
        }
        None => 0.0,
    };
    Terms {
        mass,
        h,
        extra,
        wextra,
        sum_l,
        kraft: kraft_term,
    }
}

/// The cheapest move into each task: from home, or (a robotic task) from
/// a robotic task of another class (one of its own class leaves it
/// nothing to split). `cost[q * n + i]` is the move from position q.
fn min_moves_in(cost: &[f64], pos_of: &[u32], class: &[u32]) -> Vec<f64> {
    let n = pos_of.len();
    let c = |q: usize, i: usize| cost[q * n + i];
    let robotic = |i: usize| pos_of[i] != STATIONARY;
    (0..n)
        .map(|i| match pos_of[i] {
            STATIONARY => c(0, i),
            _ => (0..n)
                .filter(|&o| robotic(o) && class[o] != class[i])
                .map(|o| c(pos_of[o] as usize, i))
                .fold(c(0, i), f64::min),
        })
        .collect()
}

/// The split class of each task (see [`Renumbered::class`]): the index of the
/// first task with the same fail set or its complement.
fn split_classes<const W: usize>(fails: &[Bits<W>], k: usize) -> Vec<u32> {
    let all = Bits::<W>::full(k);
    let mut first: rustc_hash::FxHashMap<Bits<W>, u32> = rustc_hash::FxHashMap::default();
    fails
        .iter()
        .enumerate()
        .map(|(i, f)| {
            // The representative of {f, all \ f}: the one holding fault 0.
            let key = if f.contains(0) { *f } else { all.and_not(f) };
            *first.entry(key).or_insert(i as u32)
        })
        .collect()
}

/// [`Renumbered`]' position of a stationary task.
pub(crate) const STATIONARY: u32 = u32::MAX;

/// Depth terms of the bound kept: sets of up to 2^(MAX_DEPTH_TERMS + 2) faults.
const MAX_DEPTH_TERMS: usize = 10;

/// The largest pair table built (entries of 16 bytes): 256 MiB at most.
const PAIR_TABLE_MAX: usize = 1 << 24;

impl<const W: usize> Renumbered<W> {
    /// The tests' constructor: every table built.
    #[cfg(test)]
    pub fn new(inst: &Instance) -> Self {
        Self::with_walk(inst, true)
    }

    /// [`Renumbered::new`], with the walk table only if `walk` (the
    /// switch [`Switches::walk_bound`]: without it the table is not used).
    pub fn with_walk(inst: &Instance, walk: bool) -> Self {
        let n = inst.n_tasks();
        let k = inst.n_faults();
        let np = inst.n_positions();
        let (order, p, fails) = Self::renumbered_faults(inst);
        let class = split_classes(&fails, k);
        let cost: Vec<f64> = (0..np * n).map(|x| inst.cost(x / n, x % n)).collect();
        let pos_of: Vec<u32> = (0..n)
            .map(|i| inst.position_of(i).map_or(STATIONARY, |q| q as u32))
            .collect();
        let ret: Vec<f64> = (0..np).map(|q| inst.return_cost(q)).collect();
        let has_stationary = pos_of.contains(&STATIONARY);
        let c = |q: usize, i: usize| cost[q * n + i];
        let robotic = |i: usize| pos_of[i] != STATIONARY;
        let sorted = |key: &dyn Fn(usize, usize) -> f64, want: &dyn Fn(usize) -> bool| {
            let mut keyed: Vec<(f64, u16)> = Vec::with_capacity(n);
            (0..n)
                .map(|i| {
                    if !robotic(i) {
                        return Vec::new();
                    }
                    // A path holds at most one task of a class. The keys
                    // are taken once; the stable sort keeps ties in index
                    // order.
                    keyed.clear();
                    keyed.extend(
                        (0..n)
                            .filter(|&o| class[o] != class[i] && want(o))
                            .map(|o| (key(i, o), o as u16)),
                    );
                    keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
                    keyed.iter().map(|&(_, o)| o).collect()
                })
                .collect::<Vec<Vec<u16>>>()
        };
        let out_sorted = sorted(&|i, o| c(pos_of[i] as usize, o), &|_| true);
        let in_sorted = sorted(&|i, o| c(pos_of[o] as usize, i), &robotic);
        // The travel times between positions, read once for the dominance
        // table and the triangle check.
        let t: Vec<f64> = (0..np * np).map(|x| inst.t(x / np, x % np)).collect();
        // Task i is entered from home or from a robotic task of another
        // class (one of its own class leaves it nothing to split).
        let dominators =
            crate::dominance::dominators(n, np, c, |a, b| t[a * np + b], &pos_of, &class);
        let task_ret = pos_of
            .iter()
            .map(|&q| match q {
                STATIONARY => f64::INFINITY,
                q => ret[q as usize],
            })
            .collect();
        let shared_classes = class.iter().enumerate().any(|(i, &c)| c as usize != i);
        let min_in = min_moves_in(&cost, &pos_of, &class);
        let mut b = Renumbered {
            n,
            np,
            p,
            to_orig: order,
            fails,
            cost,
            pos_of,
            class,
            dominators,
            shared_classes,
            task_ret,
            ret,
            has_stationary,
            similarity: false,
            out_sorted,
            in_sorted,
            scratch: RefCell::new((Vec::with_capacity(k), Vec::with_capacity(k))),
            k,
            min_in,
            pair_table: None,
            nw: n.div_ceil(64),
            sig: Vec::new(),
            zones: None,
            info: false,
            kraft: false,
            info_min: crate::info::INFO_MIN_FAULTS,
            info_cond_min: usize::MAX,
            walk: None,
        };
        let max_split = if k <= SIMILARITY_MAX_FAULTS {
            SIMILARITY_MAX_SPLIT
        } else {
            SIMILARITY_MAX_SPLIT_WIDE
        };
        let share = mean_split_share(&b.fails, k);
        b.similarity = share <= max_split && metric(&t, np);
        b.info = share <= crate::info::INFO_MAX_SPLIT && !b.has_stationary;
        b.kraft = share > crate::walk::KRAFT_MIN_SPLIT && !b.shared_classes;
        b.info_cond_min = (crate::info::INFO_CONDITIONED_SHARE * k as f64).ceil() as usize;
        b.sig = vec![0; k * b.nw];
        for (i, f) in b.fails.iter().enumerate() {
            f.for_each(|kk| b.sig[kk * b.nw + i / 64] |= 1 << (i % 64));
        }
        if k * k * np <= PAIR_TABLE_MAX {
            b.pair_table = Some(b.pair_table());
        }
        if walk {
            let all = Bits::<W>::full(k);
            let splits = |i: &usize| {
                let f = all.and(&b.fails[*i]);
                f != Bits::EMPTY && f != all
            };
            let moves = |i: usize| b.pos_of[i] != STATIONARY;
            let tasks: Vec<usize> = (0..n).filter(|i| splits(i) && moves(*i)).collect();
            let durations: Vec<f64> = (0..n)
                .filter(|i| splits(i) && !moves(*i))
                .map(|i| b.cost(0, i))
                .collect();
            let pos = |t: usize| b.pos_of[t] as usize;
            b.walk = Some(crate::walk::Walk::build(
                n,
                k,
                &tasks,
                &b.class,
                |a, t| b.cost(pos(a), t),
                |a| b.ret[pos(a)],
                &durations,
            ));
        }
        // Zones serve the cover floors only: none where those never run.
        if crate::cover::min_faults(k, n) <= k {
            b.derive_zones();
        }
        b
    }

    /// The position of robotic task `task` (a stationary one's is not one).
    #[inline(always)]
    pub(crate) fn pos_of_task(&self, task: usize) -> usize {
        self.pos_of[task] as usize
    }

    /// The other robotic tasks of another class by the move into `task`,
    /// cheapest first (empty for a stationary task).
    #[inline]
    pub(crate) fn in_sorted_of(&self, task: usize) -> &[u16] {
        &self.in_sorted[task]
    }

    /// The faults by ascending prior (ties by index): the order, the priors
    /// in it, and each task's fail set over the renumbered faults.
    fn renumbered_faults(inst: &Instance) -> (Vec<usize>, Vec<f64>, Vec<Bits<W>>) {
        let n = inst.n_tasks();
        let k = inst.n_faults();
        let mut order: Vec<usize> = (0..k).collect();
        order.sort_by(|&a, &b| {
            inst.probabilities()[a]
                .total_cmp(&inst.probabilities()[b])
                .then(a.cmp(&b))
        });
        let p = order.iter().map(|&o| inst.probabilities()[o]).collect();
        let fails: Vec<Bits<W>> = (0..n)
            .map(|i| {
                let mut b = Bits::<W>::EMPTY;
                for (internal, &o) in order.iter().enumerate() {
                    if inst.faults()[o].signature[i] {
                        b.insert(internal);
                    }
                }
                b
            })
            .collect();
        (order, p, fails)
    }

    /// For each pair a < b and position j, the cheapest task telling them
    /// apart then home. Per position, the tasks by cost (ties by index): the
    /// first that tells a pair apart is its entry, and a random task tells
    /// a random pair apart often, so scans are short.
    fn pair_table(&self) -> Vec<(f64, u16)> {
        let (k, n, np) = (self.k, self.n, self.np);
        let mut table = vec![(f64::INFINITY, u16::MAX); k * k * np];
        let mut by_cost: Vec<(f64, usize)> = Vec::with_capacity(n);
        for j in 0..np {
            let cost = |i: usize| self.cost(j, i) + self.ret[self.after(j, i)];
            by_cost.clear();
            by_cost.extend((0..n).map(|i| (cost(i), i)));
            by_cost.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
            for a in 0..k {
                for c in a + 1..k {
                    if let Some(&(ci, i)) = by_cost
                        .iter()
                        .find(|&&(_, i)| self.fails[i].contains(a) != self.fails[i].contains(c))
                    {
                        table[(a * k + c) * np + j] = (ci, i as u16);
                    }
                }
            }
        }
        table
    }

    /// Time to execute `task` right after being at position `pos`.
    #[inline(always)]
    pub fn cost(&self, pos: usize, task: usize) -> f64 {
        self.cost[pos * self.n + task]
    }

    /// The position after executing `task` from `pos`.
    #[inline(always)]
    pub fn after(&self, pos: usize, task: usize) -> usize {
        match self.pos_of[task] {
            STATIONARY => pos,
            q => q as usize,
        }
    }

    /// Whether a dominator of robotic task `i` splits `set` as `i` does
    /// (then `i` need not be a candidate of `set`).
    #[inline]
    pub fn dominated(&self, set: &Bits<W>, i: usize) -> bool {
        let doms = &self.dominators[i];
        if doms.is_empty() {
            return false;
        }
        let fi = set.and(&self.fails[i]);
        let pi = set.and_not(&fi);
        doms.iter().any(|&d| {
            let fd = set.and(&self.fails[d as usize]);
            fd == fi || fd == pi
        })
    }

    /// Whether `task` is stationary.
    #[inline(always)]
    pub fn stationary(&self, task: usize) -> bool {
        self.has_stationary && self.pos_of[task] == STATIONARY
    }

    /// The time home from position `pos`.
    #[inline(always)]
    pub fn ret(&self, pos: usize) -> f64 {
        self.ret[pos]
    }

    /// Exact cost of a two-fault set below position j, and its task: the
    /// cheapest task distinguishing the two, then home.
    #[inline(always)]
    pub fn pair(&self, set: &Bits<W>, j: usize) -> (f64, u16) {
        let a = set.first();
        let b = set.last();
        let mass = self.p[a] + self.p[b];
        if let Some(table) = &self.pair_table {
            let (unit, task) = table[(a * self.k + b) * self.np + j];
            return (mass * unit, task);
        }
        let (unit, task) = self.pair_unit(a, b, j);
        (mass * unit, task)
    }

    /// Exact cost of a three-fault set below position j, and its task (the
    /// lowest of equal cost): the cheapest over the tasks that split it of
    /// P(F) t[j][i], the lone fault's way home and the other two's
    /// [`Renumbered::pair`] below i. Exact: a tree for three faults starts
    /// with a task that splits them (the solver's trees hold no other), which
    /// leaves one fault alone and a pair, each priced exactly. None without
    /// the pair table (thousands of faults), where it would cost a scan of
    /// the tasks per pair. Measured on sparse 40x80 under a 64 MiB store
    /// (`results/bench/exact-triples.txt`): 3-sets no longer stored, the gap
    /// after 60 s falls by 0.4-0.6 points.
    #[inline]
    pub fn triple(&self, set: &Bits<W>, j: usize) -> Option<(f64, u16)> {
        let table = self.pair_table.as_ref()?;
        let (a, c) = (set.first(), set.last());
        let mut ends = Bits::<W>::EMPTY;
        ends.insert(a);
        ends.insert(c);
        let b = set.and_not(&ends).first();
        let mass = self.p[a] + self.p[b] + self.p[c];
        let (k, np, nw) = (self.k, self.np, self.nw);
        let cost = &self.cost[j * self.n..(j + 1) * self.n];
        // Each task that splits the set leaves one fault alone (it goes
        // home) and a pair below it: by the lone fault, three loops
        // without a branch on it.
        let mut best = (f64::INFINITY, u16::MAX);
        for (lone, x, y) in [(a, b, c), (b, a, c), (c, a, b)] {
            let row = &table[(x * k + y) * np..(x * k + y + 1) * np];
            let (pl, pp) = (self.p[lone], self.p[x] + self.p[y]);
            for w in 0..nw {
                let (sl, sx, sy) = (
                    self.sig[lone * nw + w],
                    self.sig[x * nw + w],
                    self.sig[y * nw + w],
                );
                let mut split = (sl ^ sx) & (sl ^ sy);
                while split != 0 {
                    let i = w * 64 + split.trailing_zeros() as usize;
                    split &= split - 1;
                    let q = self.after(j, i);
                    let v = mass * cost[i] + (pl * self.ret[q] + pp * row[q].0);
                    if v < best.0 || (v == best.0 && (i as u16) < best.1) {
                        best = (v, i as u16);
                    }
                }
            }
        }
        Some(best)
    }

    /// min over tasks i distinguishing faults a and b of the cost of i from
    /// j plus the return home after it.
    #[inline(never)]
    fn pair_unit(&self, a: usize, b: usize, j: usize) -> (f64, u16) {
        let mut best = (f64::INFINITY, u16::MAX);
        for i in 0..self.n {
            if self.fails[i].contains(a) != self.fails[i].contains(b) {
                let v = self.cost(j, i) + self.ret[self.after(j, i)];
                if v < best.0 {
                    best = (v, i as u16);
                }
            }
        }
        best
    }

    /// The largest sets priced in closed form ([`Renumbered::closed_form`]):
    /// one fault; two with the `terminal` switch; three with it and the
    /// pair table. Larger sets are searched and stored.
    #[inline(always)]
    pub fn closed_max(&self, terminal: bool) -> usize {
        match (terminal, self.pair_table.is_some()) {
            (false, _) => 1,
            (true, false) => 2,
            (true, true) => 3,
        }
    }

    /// Exact W(F, j) and its first task (`u16::MAX` for a single fault,
    /// which goes home) for a set of `n` <= [`Renumbered::closed_max`]
    /// faults; else None.
    #[inline]
    pub fn closed_form(
        &self,
        set: &Bits<W>,
        n: usize,
        j: usize,
        terminal: bool,
    ) -> Option<(f64, u16)> {
        match n {
            1 => Some((self.p[set.first()] * self.ret(j), u16::MAX)),
            2 if terminal => Some(self.pair(set, j)),
            3 if terminal => self.triple(set, j),
            _ => None,
        }
    }

    #[inline]
    pub fn mass(&self, set: &Bits<W>) -> f64 {
        let mut m = 0.0;
        set.for_each(|k| m += self.p[k]);
        m
    }

    /// Huffman cost sum_k p_k d_k of the set (two-queue merge: members
    /// iterate in ascending prior order), and the depth term
    /// sum over m >= 2 of `incr[m - 2]` * L_m, with L_m the mass of all but the
    /// N_m largest priors (module docs: N_m = 2^m, or fewer when every
    /// split below peels off at most `peel` faults and the set has more
    /// than `SPLIT_MIN_RATIO` (6) faults per peeled fault).
    /// Also returns the set's mass, summed on the way: (mass, H, extra),
    /// H raised to P(F) + sum_m L_m where that is larger.
    pub fn huffman(&self, set: &Bits<W>, incr: &[f64], peel: usize) -> (f64, f64, f64) {
        self.huffman_of_len(set, set.len() as usize, incr, peel)
    }

    /// [`Renumbered::huffman`] of a set of `n` faults (its size, known to
    /// the caller: one count less).
    #[inline]
    pub fn huffman_of_len(
        &self,
        set: &Bits<W>,
        n: usize,
        incr: &[f64],
        peel: usize,
    ) -> (f64, f64, f64) {
        let t = self.terms_of_len(set, n, incr, peel, &[], None);
        (t.mass, t.h, t.extra)
    }

    /// [`Renumbered::huffman_of_len`] with the walk increments `walk`.
    #[inline]
    pub(crate) fn terms_of_len(
        &self,
        set: &Bits<W>,
        n: usize,
        incr: &[f64],
        peel: usize,
        walk: &[f64],
        lp: Option<(&[f64], &[f64], f64)>,
    ) -> Terms {
        if n == 3 {
            // L_1 = the least prior, the only depth term.
            let (mass, h, extra) = self.huffman3(set);
            let l1 = self.p[set.first()];
            return Terms {
                mass,
                h,
                extra,
                wextra: walk.first().copied().unwrap_or(0.0) * l1,
                sum_l: l1,
                kraft: 0.0,
            };
        }
        self.queues_walk(set, n, incr, peel, walk, lp)
    }

    /// [`Renumbered::huffman`] by the two-queue merge, any set.
    #[cfg(test)]
    fn huffman_queues(&self, set: &Bits<W>, incr: &[f64], peel: usize) -> (f64, f64, f64) {
        let t = self.queues_walk(set, set.len() as usize, incr, peel, &[], None);
        (t.mass, t.h, t.extra)
    }

    /// The two-queue merge of a set of `n` faults, with the walk
    /// increments `walk`; the mass is summed while the queue is filled
    /// (ascending, as before).
    #[inline]
    fn queues_walk(
        &self,
        set: &Bits<W>,
        n: usize,
        incr: &[f64],
        peel: usize,
        walk: &[f64],
        lp: Option<(&[f64], &[f64], f64)>,
    ) -> Terms {
        let mut mass = 0.0;
        if n <= STACK_QUEUE {
            // Small sets on the stack: no scratch borrow, no growth checks.
            let (mut q1, mut q2) = ([0.0; STACK_QUEUE], [0.0; STACK_QUEUE]);
            let mut x = 0;
            set.for_each(|k| {
                let p = self.p[k];
                q1[x] = p;
                mass += p;
                x += 1;
            });
            return huffman_of_sorted_walk(&q1[..n], &mut q2[..n], mass, incr, peel, walk, lp);
        }
        let mut s = self.scratch.borrow_mut();
        let (q1, q2) = &mut *s;
        q1.clear();
        set.for_each(|k| {
            let p = self.p[k];
            q1.push(p);
            mass += p;
        });
        // Written before read: grown once, never cleared.
        if q2.len() < n {
            q2.resize(n, 0.0);
        }
        huffman_of_sorted_walk(q1, &mut q2[..n], mass, incr, peel, walk, lp)
    }

    /// [`Renumbered::huffman`] of a three-fault set a <= b <= c, the same
    /// operations without the queues: H = (a + b) + (a + b + c); no depth
    /// term (N_2 >= 3 whatever the peel) and L_1 = a.
    #[inline]
    fn huffman3(&self, set: &Bits<W>) -> (f64, f64, f64) {
        let mut q = [0.0; 3];
        let mut x = 0;
        set.for_each(|k| {
            q[x] = self.p[k];
            x += 1;
        });
        let [a, b, c] = q;
        let mass = a + b + c;
        // L_1: all but the two largest (no difference against the mass).
        let l1 = a;
        let total = (a + b) + ((a + b) + c);
        (mass, total.max(mass + l1), 0.0)
    }

    /// The splitting tasks, mass and move minima of a state.
    pub fn state_info(&self, set: &Bits<W>, sw: &Switches) -> StateInfo {
        let mut info = StateInfo::default();
        self.fill_state_info(set, sw, &mut info);
        info
    }

    /// [`Renumbered::state_info`] into an existing value, reusing its buffers.
    pub fn fill_state_info(&self, set: &Bits<W>, sw: &Switches, info: &mut StateInfo) {
        let ret = self.scan_splits(set, sw, info);
        info.ret = if ret.is_finite() { ret } else { 0.0 };
        self.fill_move_minima(set, sw, info);
    }

    /// The splitting tasks of `set` (list and mask), the least moves into
    /// them (for stationary tasks' children), the largest peel, the
    /// single-fault splits; returns the cheapest return home after one.
    #[inline]
    fn scan_splits(&self, set: &Bits<W>, sw: &Switches, info: &mut StateInfo) -> f64 {
        info.split_tasks.clear();
        info.split_mask.clear();
        info.split_mask.resize(self.n.div_ceil(64), 0);
        let mut ret = f64::INFINITY;
        let mut lo = [(f64::INFINITY, usize::MAX); 2];
        let size = set.len();
        let want_peel = sw.split_bound && sw.huffman_bound;
        let mut peel = 0;
        for i in 0..self.n {
            // Splits iff 0 < f < |F|, f = |F ∩ fails_i|.
            let fs = set.and(&self.fails[i]);
            if fs == Bits::EMPTY || fs == *set {
                continue;
            }
            info.split_tasks.push(i);
            info.split_mask[i / 64] |= 1 << (i % 64);
            ret = ret.min(self.task_ret[i]);
            // lo[0]: the least; lo[1]: the least of another class (for
            // the children of stationary tasks only).
            if self.has_stationary {
                let (m, c) = (self.min_in[i], self.class[i] as usize);
                if m < lo[0].0 {
                    if c != lo[0].1 {
                        lo[1] = lo[0];
                    }
                    lo[0] = (m, c);
                } else if c != lo[0].1 && m < lo[1].0 {
                    lo[1] = (m, c);
                }
            }
            // No split puts more than |F| / 2 faults on its smaller side:
            // once one does, the others need no count.
            if want_peel && peel < size / 2 {
                let f = fs.len();
                peel = peel.max(f.min(size - f));
            }
        }
        info.min_in_lo = lo;
        info.peel = if want_peel { peel as usize } else { usize::MAX };
        ret
    }

    /// The part of a state's information that its children's static
    /// bounds read (the splitting tasks' mask), the rest from its record
    /// (`mass`, `ret`, `arr`, `peel`), without the depth terms' increments:
    /// a cheaper, weaker [`Renumbered::fill_state_info`] for the deferred
    /// bounds ([`Switches::lazy_bounds`]).
    pub(crate) fn fill_light_info(
        &self,
        set: &Bits<W>,
        (mass, ret, arr, peel): (f64, f64, f64, usize),
        info: &mut StateInfo,
    ) {
        info.split_mask.clear();
        info.split_mask.resize(self.n.div_ceil(64), 0);
        for i in 0..self.n {
            let fs = set.and(&self.fails[i]);
            if fs != Bits::EMPTY && fs != *set {
                info.split_mask[i / 64] |= 1 << (i % 64);
            }
        }
        info.incr.clear();
        info.mass = mass;
        info.ret = ret;
        info.arr = arr;
        info.peel = peel;
        info.size = set.len() as usize;
    }

    /// The cheapest moves into the splitting tasks (the arrival and the
    /// depth terms' increments), the cover bound's entries, and the mass.
    #[inline]
    fn fill_move_minima(&self, set: &Bits<W>, sw: &Switches, info: &mut StateInfo) {
        let mask = &info.split_mask;
        let in_mask = |o: usize| (mask[o / 64] >> (o % 64)) & 1 == 1;
        // The cheapest move into each splitting task from another one; only
        // the smallest few are needed (the depth terms of sets this large).
        let members = set.len() as usize;
        let mut terms = 0;
        while terms < MAX_DEPTH_TERMS && (1usize << (terms + 2)) < members {
            terms += 1;
        }
        let want = if sw.huffman_bound && sw.move_bound {
            terms + 1
        } else {
            1
        };
        // `entry` serves the cover and information bounds alone.
        let want_entry = (sw.cover_bound || sw.info_bound) && sw.move_bound;
        info.incr.clear();
        info.incr_class.clear();
        info.entry.clear();
        let smallest = &mut info.incr;
        for &i in &info.split_tasks {
            let v = match self.robotic_pos(i) {
                None => self.min_in[i],
                Some(_) => {
                    let Some(&o) = self.in_sorted[i].iter().find(|&&o| in_mask(o as usize)) else {
                        // Never a later task (no other robotic task to
                        // come from): any bound serves.
                        if want_entry {
                            info.entry.push(self.min_in[i]);
                        }
                        continue;
                    };
                    self.cost(self.pos_of[o as usize] as usize, i)
                }
            };
            if want_entry {
                info.entry.push(v);
            }
            if self.shared_classes {
                keep_least_per_class(smallest, &mut info.incr_class, want, v, self.class[i]);
            } else if smallest.len() < want || v < smallest[smallest.len() - 1] {
                // Keep the `want` smallest, sorted (insertion into a short list).
                let at = smallest.partition_point(|&x| x <= v);
                smallest.insert(at, v);
                smallest.truncate(want);
            }
        }
        let arr = smallest.first().copied().unwrap_or(0.0);
        if !smallest.is_empty() {
            smallest.remove(0);
        }
        for a in smallest.iter_mut() {
            *a -= arr;
        }
        info.arr = arr;
        info.n_split = info.split_tasks.len();
        info.mass = self.mass(set);
        info.size = members;
    }

    /// The cover floors of the robotic candidates (the `cover` module):
    /// `floor[x]` bounds C(F, i) for `i = split_tasks[x]` from below; empty
    /// when the switch is off or `stop` said so (asked every few faults).
    pub fn cover_floors(
        &self,
        set: &Bits<W>,
        info: &mut StateInfo,
        sw: &Switches,
        stop: &dyn Fn() -> bool,
    ) {
        info.floor.clear();
        if sw.cover_bound && sw.move_bound {
            self.cover_floors_of(set, info, stop);
        }
    }

    /// The position of a robotic task, None for a stationary one.
    #[inline(always)]
    pub fn robotic_pos(&self, task: usize) -> Option<usize> {
        match self.pos_of[task] {
            STATIONARY => None,
            q => Some(q as usize),
        }
    }

    /// A cheap lower bound of W(F', after(j, i)) for a child F' of a state
    /// with `info` below its task i. For a robotic task the child's position
    /// is the task's; below a stationary task it is the parent's position
    /// `j` if given (`None`: a bound valid for every position).
    pub fn child_lower_bound(
        &self,
        set: &Bits<W>,
        i: usize,
        parent: &StateInfo,
        sw: &Switches,
        j: Option<usize>,
    ) -> f64 {
        if !sw.move_bound {
            return 0.0;
        }
        let (first, ret) = self.child_moves(i, parent, j);
        if self.robotic_pos(i).is_some() {
            let n = set.len() as usize;
            let t = self.child_terms_of_len(set, n, &parent.incr, parent.peel, sw, i);
            return combine(t.mass, t.h, t.extra, first, ret, parent.arr).max(t.walk);
        }
        let (mass, h, extra) = self.child_depth(set, &parent.incr, parent.peel, sw);
        combine(mass, h, extra, first, ret, parent.arr)
    }

    /// The moves of a child's bound below task i: (the cheapest first
    /// move, the cheapest return home). For a robotic task the child starts
    /// at the task's position; below a stationary task at `j` (None: any
    /// position).
    pub fn child_moves(&self, i: usize, parent: &StateInfo, j: Option<usize>) -> (f64, f64) {
        let in_mask = |o: usize| (parent.split_mask[o / 64] >> (o % 64)) & 1 == 1;
        let (first, ret) = match (self.robotic_pos(i), j) {
            (Some(q), _) => {
                let first = self.out_sorted[i]
                    .iter()
                    .find(|&&o| in_mask(o as usize))
                    .map(|&o| self.cost(q, o as usize))
                    .unwrap_or(0.0);
                (first, parent.ret)
            }
            // The child's first move is from j; its last position is j (no
            // robotic task on its path) or a robotic splitting task's.
            (None, Some(j)) => {
                let first = parent
                    .split_tasks
                    .iter()
                    .filter(|&&o| self.class[o] != self.class[i])
                    .map(|&o| self.cost(j, o))
                    .fold(f64::INFINITY, f64::min);
                (first, parent.ret.min(self.ret[j]))
            }
            (None, None) => {
                let lo = &parent.min_in_lo;
                let c = self.class[i] as usize;
                (if lo[0].1 != c { lo[0].0 } else { lo[1].0 }, 0.0)
            }
        };
        (if first.is_finite() { first } else { 0.0 }, ret)
    }

    /// The part of a child's bound that depends on its set alone: (mass,
    /// Huffman cost H, depth terms), with the parent's `incr` and `peel`;
    /// (mass, mass, 0) with the Huffman switch off.
    #[inline]
    pub fn child_depth(
        &self,
        set: &Bits<W>,
        incr: &[f64],
        peel: usize,
        sw: &Switches,
    ) -> (f64, f64, f64) {
        if sw.huffman_bound {
            self.huffman(set, incr, peel)
        } else {
            let m = self.mass(set);
            (m, m, 0.0)
        }
    }

    /// [`Renumbered::child_depth_of_len`] and the walk bound of the set
    /// below robotic task `task` (the `walk` module; 0 where it does not
    /// run).
    #[inline]
    pub(crate) fn child_terms_of_len(
        &self,
        set: &Bits<W>,
        n: usize,
        incr: &[f64],
        peel: usize,
        sw: &Switches,
        task: usize,
    ) -> ChildTerms {
        if !sw.huffman_bound {
            let m = self.mass(set);
            return ChildTerms {
                mass: m,
                h: m,
                extra: 0.0,
                walk: 0.0,
                by_kraft: false,
            };
        }
        let walk = self.walk.as_ref().filter(|_| sw.walk_bound);
        let lp = walk
            .filter(|_| sw.kraft_bound && self.kraft)
            .map(|w| w.lp_row(task, n));
        let t = self.terms_of_len(
            set,
            n,
            incr,
            peel,
            walk.map_or(&[][..], |w| w.incr(task)),
            lp,
        );
        let (walk, by_kraft) = walk.map_or((0.0, false), |w| w.value(task, n, &t));
        ChildTerms {
            mass: t.mass,
            h: t.h,
            extra: t.extra,
            walk,
            by_kraft,
        }
    }

    /// The walk bound of a set of `n` faults below robotic task `task`
    /// alone (without the per-move depth terms; 0 where it does not run).
    pub(crate) fn walk_bound(
        &self,
        set: &Bits<W>,
        n: usize,
        peel: usize,
        sw: &Switches,
        task: usize,
    ) -> f64 {
        self.child_terms_of_len(set, n, &[], peel, sw, task).walk
    }

    /// The walk bound of a side of `n` faults of mass `mass` below robotic
    /// task `task` from a lower bound `depth` of its Huffman cost alone
    /// (no depth terms; 0 where it does not run).
    #[inline]
    pub(crate) fn walk_of_depth(
        &self,
        task: usize,
        n: usize,
        mass: f64,
        depth: f64,
        sw: &Switches,
    ) -> f64 {
        match &self.walk {
            Some(w) if sw.walk_bound && sw.huffman_bound => {
                let t = Terms {
                    mass,
                    h: depth,
                    extra: 0.0,
                    wextra: 0.0,
                    sum_l: 0.0,
                    kraft: 0.0,
                };
                w.value(task, n, &t).0
            }
            _ => 0.0,
        }
    }

    /// [`Renumbered::child_depth`] of a set of `n` faults.
    #[inline]
    pub fn child_depth_of_len(
        &self,
        set: &Bits<W>,
        n: usize,
        incr: &[f64],
        peel: usize,
        sw: &Switches,
    ) -> (f64, f64, f64) {
        if sw.huffman_bound {
            self.huffman_of_len(set, n, incr, peel)
        } else {
            let m = self.mass(set);
            (m, m, 0.0)
        }
    }
}

/// The static bound of a child (module docs): P(F') (first + ret - arr) +
/// arr H(F') + the depth terms, at least 0.
#[inline]
pub(crate) fn combine(mass: f64, h: f64, extra: f64, first: f64, ret: f64, arr: f64) -> f64 {
    (mass * (first + ret - arr) + arr * h + extra).max(0.0)
}

#[cfg(test)]
#[path = "bounds_tests.rs"]
mod tests;
