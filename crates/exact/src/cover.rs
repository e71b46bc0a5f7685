//! The priced cover bound ([`crate::Switches::cover_bound`], on).
//!
//! Fault k's path below a state F must hold, for every other fault k' of
//! F, a task telling k and k' apart (their signatures differ on it): the
//! path's tasks hit every set D(k, k') (restricted to the tasks splitting
//! F). Let e(o) be a lower bound of the cost of any move into task o after
//! the state's first task (`StateInfo::entry`: the cheapest move into o
//! from a robotic task of another class splitting F, or o's duration), and
//! z <= every e(o) (the least entry). Any y >= 0 over the sets with
//!
//! ```text
//! sum over the sets s holding o of y_s <= e(o) - z   for every splitting task o
//! ```
//!
//! (a feasible point of the LP dual of the hitting set priced with e - z)
//! gives, for any hitting set S, sum_{o in S} (e(o) - z) >= sum_{o in S}
//! sum_{s holding o} y_s >= sum_s y_s =: LB_k, since every set holds some
//! o of S. A set that holds another (a dominated set) is hit whenever the
//! smaller one is, so only the inclusion-minimal sets are kept (duplicates
//! once): the LP optimum is unchanged, the problem much smaller.
//!
//! Below a robotic first task i, fault k's path has d'_k later tasks (its
//! depth in i's child holding k), each costing at least its e, and a last
//! move home of at least `ret`; the sets that i hits (i in s) are done, and
//! every other set is D(k, k') for a k' on k's side of i, so the later
//! tasks hit it: they cost at least z d'_k + LB_k - used_k(i), with
//! used_k(i) = sum over the sets holding i of y_s. Summed with the priors,
//! and since sum_{k in F'} p_k d'_k >= H(F') (the Huffman cost, or the
//! split-size bound with the parent's peel, of each child F'),
//!
//! ```text
//! C(F, i) >= sum_k p_k (LB_k - used_k(i) + ret) + z (H(F_pass) + H(F_fail))
//! ```
//!
//! a floor under the robotic candidates' bounds (the larger of two
//! admissible bounds is admissible; counted in `cover_raises`). With z = 0
//! it is the plain priced hitting set; z > 0 joins it to the depth bound:
//! the cheapest move per task is paid through the depths, the excess e - z
//! through the hitting set.
//!
//! The dual: per fault, the minimal sets (`nw` words each, over tasks);
//! then y is the optimum of the packing LP max sum y by a small dense
//! primal simplex (the slack basis is feasible since e - z >= 0, every
//! pivot keeps feasibility, so a capped run still gives a valid y; Bland's
//! rule after a degenerate pivot) for faults with at least [`LP_MIN_SETS`]
//! sets, and greedily (each set raised to its tightest slack) for the
//! others, where it is optimal. Rounding: the y read from the tableau is
//! checked against every constraint and scaled down where a load exceeds
//! its price, so feasibility holds in floating point.
//!
//! Where it pays (measured, the lead's machine shared): the floors cost
//! |F|^2 set differences and an LP per fault of a state. On every state
//! they cut the states of a sparse 25x40 proof by 42 % at 1.3x its CPU,
//! and of a 15x20 multi-fault proof by 4 % at 2.7x; on a 25x40 multi-fault
//! instance they raise the root bound from 8.01 to 9.97 (incumbent 18.09),
//! and the bound after 60 s is the same with floors on every set as on
//! sets of at least 400 faults only. Hence a floor is computed only (a)
//! for a set the search expands (one pruned by its static bounds never
//! pays), once per set; (b) on sets of more than half the root's faults
//! and at least [`MIN_FAULTS`] ([`min_faults`]): the top of the tree,
//! where the global bound is decided; (c) once the root is searched again
//! (the bound raising or a search after an eviction), so a proof that
//! ends in the first depth-first search never pays for them; (d) while
//! they pay: when none of the first [`TRIAL_SETS`] sets given floors had a
//! candidate raised, no later set gets them (dense single-fault instances
//! of 1,000 faults and more: 1.2 ms a fault of a set for nothing). The
//! floors of one set give up at the deadline or an interrupt. Instances of
//! fewer than 64 faults or more than [`MAX_TASKS`] tasks never compute
//! them (at 200x400 the root's floors alone took seconds).

use crate::bits::Bits;
use crate::bounds::{Renumbered, StateInfo};
use crate::engine::{Engine, Rec, EXACT, TASK};
use std::cell::RefCell;

/// Faults with at least this many minimal sets get the LP dual; the
/// others the greedy one (a greedy dual is optimal on disjoint sets).
pub(crate) const LP_MIN_SETS: usize = 3;

/// Sets of fewer faults than this never get cover floors.
pub(crate) const MIN_FAULTS: usize = 64;

/// Instances of more tasks than this never get cover floors (their top
/// states' sets and LPs cost seconds each: 200x400).
pub(crate) const MAX_TASKS: usize = 64;

/// The largest simplex tableau (cells); larger problems get the greedy dual.
const MAX_CELLS: usize = 1 << 14;

/// The least size of a set that gets cover floors, for a root of `k`
/// faults and `n` tasks: the top of the tree only (more than half the
/// root's faults, and at least [`MIN_FAULTS`]), where the global bound is
/// decided and the per-state cost (|F|^2 set differences, an LP per fault)
/// is paid by few states (module docs: measured); none above [`MAX_TASKS`].
pub(crate) fn min_faults(k: usize, n: usize) -> usize {
    match n > MAX_TASKS {
        true => usize::MAX,
        false => (k / 2 + 1).max(MIN_FAULTS),
    }
}

/// When the first this many sets given floors raised no candidate, no
/// further set gets them: with dense enough signatures every pair of
/// faults differs on many tasks and the depth bounds already exceed the
/// floors, which cost |F|^2 set differences a set (60 tasks, density 0.2,
/// 1,000 to 2,000 faults: no raise in 30 s, 1.2 ms a fault; switched off,
/// the bound after 30 s is 7-10 % higher).
pub(crate) const TRIAL_SETS: u64 = 3;

/// Faults of a set between two questions whether to give up its floors
/// ([`Renumbered::cover_floors_of`]).
pub(crate) const STOP_EVERY: usize = 8;

/// Simplex pivots per fault at most, a multiple of rows + columns.
const PIVOTS_PER_ROW: usize = 4;

/// Buffers reused across states (no allocation per state once grown).
#[derive(Default)]
pub(crate) struct Scratch {
    /// The minimal sets of the fault being priced, `nw` words each.
    sets: Vec<u64>,
    /// Candidate sets before the reduction, with their popcount.
    raw: Vec<(u32, usize)>,
    raw_words: Vec<u64>,
    /// The dual values of the sets.
    y: Vec<f64>,
    /// The simplex tableau, rows x cols, row-major.
    tab: Vec<f64>,
    /// Task of each tableau row; row of each task.
    row_task: Vec<usize>,
    task_row: Vec<usize>,
    /// Basic variable of each row.
    basis: Vec<usize>,
    members: Vec<usize>,
    /// Price of each task (`entry` by task index), and scratch loads.
    price: Vec<f64>,
    load: Vec<f64>,
    used: Vec<f64>,
    /// Index in `split_tasks` of each task.
    task_x: Vec<usize>,
}

/// Whether the words `a` are a subset of `b`.
#[inline]
fn subset(a: &[u64], b: &[u64]) -> bool {
    a.iter().zip(b).all(|(x, y)| x & !y == 0)
}

impl<const W: usize> Renumbered<W> {
    /// The cover floors of the robotic candidates of `set` (module docs):
    /// `info.floor[x]` bounds C(F, i) for `i = info.split_tasks[x]` from
    /// below; `info.entry` must hold the entries (the move bound on).
    /// `stop` is asked first and every [`STOP_EVERY`] faults: when it says so the
    /// floors are given up (`info.floor` left empty), so that a time limit
    /// or an interrupt is kept on a large set (|F|^2 set differences).
    pub(crate) fn cover_floors_of(
        &self,
        set: &Bits<W>,
        info: &mut StateInfo,
        stop: &dyn Fn() -> bool,
    ) {
        let mut s = std::mem::take(&mut info.cover);
        // z: the least entry, each later task's share priced by depth.
        let z = info.entry.iter().copied().fold(f64::INFINITY, f64::min);
        let z = if z.is_finite() { z.max(0.0) } else { 0.0 };
        s.price.clear();
        s.price.resize(self.n, 0.0);
        for (x, &i) in info.split_tasks.iter().enumerate() {
            s.price[i] = (info.entry[x] - z).max(0.0);
        }
        s.used.clear();
        s.used.resize(info.split_tasks.len(), 0.0);
        s.task_x.clear();
        s.task_x.resize(self.n, usize::MAX);
        for (x, &i) in info.split_tasks.iter().enumerate() {
            s.task_x[i] = x;
        }
        s.members.clear();
        set.for_each(|k| s.members.push(k));
        let mut total = 0.0;
        for x in 0..s.members.len() {
            if x % STOP_EVERY == 0 && stop() {
                info.floor.clear();
                info.cover = s;
                return;
            }
            let k = s.members[x];
            self.minimal_sets(k, &info.split_mask, &mut s);
            let lb = dual(&mut s, self.nw, self.n);
            let pk = self.p[k];
            total += pk * lb;
            // used_k(i): the y of the sets holding i.
            for c in 0..s.y.len() {
                let v = pk * s.y[c];
                if v > 0.0 {
                    for_tasks(&s.sets, self.nw, c, |o| s.used[s.task_x[o]] += v);
                }
            }
        }
        let base = total + info.mass * info.ret;
        info.floor.clear();
        for (x, &i) in info.split_tasks.iter().enumerate() {
            let mut f = base - s.used[x];
            if z > 0.0 {
                // The depth share: z per later task, at least z times the
                // children's Huffman costs.
                let fs = set.and(&self.fails[i]);
                let h = |g: &Bits<W>| self.huffman(g, &[], info.peel).1;
                f += z * (h(&fs) + h(&set.and_not(&fs)));
            }
            info.floor.push(f.max(0.0));
        }
        info.cover = s;
    }

    /// The inclusion-minimal sets D(k, k') ∩ `mask` over the other members
    /// of the state, into `s.sets`, fewest tasks first (empty sets left
    /// out: a fault no splitting task tells from k shares its leaf).
    fn minimal_sets(&self, k: usize, mask: &[u64], s: &mut Scratch) {
        let nw = self.nw;
        let sk = &self.sig[k * nw..(k + 1) * nw];
        s.raw.clear();
        s.raw_words.clear();
        s.sets.clear();
        if nw == 1 {
            // One word per set: the words themselves, sorted by popcount
            // (a duplicate is then dropped as a superset of its twin).
            let (sk, m) = (sk[0], mask[0]);
            for &o in &s.members {
                let d = (sk ^ self.sig[o]) & m;
                if d == 0 || s.sets.iter().any(|&kept| kept & !d == 0) {
                    continue;
                }
                // d is minimal so far: drop the kept sets it is in.
                s.sets.retain(|&kept| d & !kept != 0);
                s.sets.push(d);
            }
            // Fewest tasks first, for the greedy dual.
            s.sets.sort_unstable_by_key(|d| d.count_ones());
            return;
        }
        for &o in &s.members {
            let so = &self.sig[o * nw..(o + 1) * nw];
            let at = s.raw_words.len();
            let mut pop = 0;
            for w in 0..nw {
                let d = (sk[w] ^ so[w]) & mask[w];
                pop += d.count_ones();
                s.raw_words.push(d);
            }
            if pop == 0 {
                s.raw_words.truncate(at);
            } else {
                s.raw.push((pop, at));
            }
        }
        s.raw.sort_unstable_by_key(|r| r.0);
        for &(_, at) in &s.raw {
            let cand = &s.raw_words[at..at + nw];
            if !s.sets.chunks_exact(nw).any(|kept| subset(kept, cand)) {
                s.sets.extend_from_slice(cand);
            }
        }
    }
}

thread_local! {
    /// The state information of [`Engine::cover_raise`] (reused).
    static INFO: RefCell<StateInfo> = RefCell::new(StateInfo::default());
}

impl<const W: usize> Engine<'_, W> {
    /// The cover floors of `set`, the first time it is expanded (a set
    /// pruned by its static bounds never pays for them) with at least
    /// `cover_min` faults, once the root is searched again (or from the
    /// start with `cover_from_start`): raises its robotic
    /// candidates' bounds to their floors and its `lb_any`. Returns whether
    /// a bound rose.
    pub(crate) fn cover_raise(&mut self, set: &Bits<W>, rec: &Rec) -> bool {
        // Only once the root is searched again (the bound raising, or after
        // an eviction; a trace point marks it): a proof that ends in the
        // first search never pays for the floors.
        if !(self.sw.cover_bound && self.sw.move_bound)
            || (self.trace.is_empty() && !self.cover_from_start)
            || (set.len() as usize) < self.cover_min
            || (self.cover_tried >= TRIAL_SETS && self.cover_paid == 0 && !self.cover_from_start)
            || !self.covered.insert(*set)
        {
            return false;
        }
        let b = self.b;
        let control = self.control.clone();
        let stop = move || control.interrupted() || control.past_deadline();
        INFO.with_borrow_mut(|info| {
            b.fill_state_info(set, &self.sw, info);
            b.cover_floors(set, info, &self.sw, &stop);
            if info.floor.is_empty() {
                return false;
            }
            self.cover_tried += 1;
            let s = &mut info.cover;
            s.task_x.clear();
            s.task_x.resize(b.n, usize::MAX);
            for (x, &i) in info.split_tasks.iter().enumerate() {
                s.task_x[i] = x;
            }
            let mut raised = false;
            // The zone terms join the floors (the `zones` module).
            let zones = self.sw.zone_bound && b.zones.is_some();
            if zones {
                b.prepare_zones(set, info, &mut self.zone_state);
            }
            for c in rec.off as usize..rec.off as usize + rec.len as usize {
                let t = self.cand_task[c];
                let i = (t & TASK) as usize;
                if t & EXACT != 0 || b.stationary(i) {
                    continue;
                }
                let floor = info.floor[info.cover.task_x[i]];
                let mut f = floor;
                if zones {
                    let fails = &b.fails[i];
                    for side in [set.and_not(fails), set.and(fails)] {
                        if !side.is_single() {
                            f += b.zone_term(&side, Some(i), &mut self.zone_state);
                        }
                    }
                }
                if f > self.cand_value[c] {
                    self.cand_value[c] = f;
                    self.counters.cover_raises += 1;
                    self.counters.zone_raises += u64::from(f > floor);
                    raised = true;
                }
            }
            if raised {
                self.cover_paid += 1;
                let lb_any = self.lb_any(rec.off as usize, rec.len as usize, rec.mass);
                if let Some(r) = self.memo.get_mut(set) {
                    r.lb_any = lb_any;
                }
            }
            raised
        })
    }
}

/// A feasible dual y of the minimal sets in `s.sets` (module docs) into
/// `s.y`; returns sum y.
fn dual(s: &mut Scratch, nw: usize, n: usize) -> f64 {
    let m = s.sets.len() / nw.max(1);
    s.y.clear();
    s.y.resize(m, 0.0);
    if m == 0 {
        return 0.0;
    }
    if m >= LP_MIN_SETS && n * (m + n) <= MAX_CELLS {
        simplex(s, nw, n);
    } else {
        greedy(s, nw);
    }
    make_feasible(s, nw)
}

/// Calls `f` with each task of set `c`.
#[inline]
fn for_tasks(sets: &[u64], nw: usize, c: usize, mut f: impl FnMut(usize)) {
    for w in 0..nw {
        let mut d = sets[c * nw + w];
        while d != 0 {
            f(w * 64 + d.trailing_zeros() as usize);
            d &= d - 1;
        }
    }
}

/// The greedy dual: sets in order (fewest tasks first), each raised to
/// the least slack of its tasks.
fn greedy(s: &mut Scratch, nw: usize) {
    s.load.clear();
    s.load.extend_from_slice(&s.price);
    for c in 0..s.y.len() {
        let mut v = f64::INFINITY;
        for_tasks(&s.sets, nw, c, |o| v = v.min(s.load[o]));
        if v.is_finite() && v > 0.0 {
            s.y[c] = v;
            for_tasks(&s.sets, nw, c, |o| s.load[o] -= v);
        }
    }
}

/// The optimum of max sum y, A y <= price, y >= 0 by the primal simplex
/// on a dense tableau (rows: the tasks of the sets; columns: the sets,
/// then the slacks, then the right-hand side), at most [`PIVOTS_PER_ROW`]
/// x (rows + columns) pivots (feasible at every pivot).
fn simplex(s: &mut Scratch, nw: usize, n: usize) {
    let m = s.y.len();
    s.task_row.clear();
    s.task_row.resize(n, usize::MAX);
    s.row_task.clear();
    for c in 0..m {
        for_tasks(&s.sets, nw, c, |o| {
            if s.task_row[o] == usize::MAX {
                s.task_row[o] = s.row_task.len();
                s.row_task.push(o);
            }
        });
    }
    let r = s.row_task.len();
    let cols = m + r + 1;
    // Row r is the objective: reduced costs, -z in the last column.
    s.tab.clear();
    s.tab.resize((r + 1) * cols, 0.0);
    for c in 0..m {
        for_tasks(&s.sets, nw, c, |o| s.tab[s.task_row[o] * cols + c] = 1.0);
        s.tab[r * cols + c] = 1.0;
    }
    s.basis.clear();
    for row in 0..r {
        s.tab[row * cols + m + row] = 1.0;
        s.tab[row * cols + cols - 1] = s.price[s.row_task[row]];
        s.basis.push(m + row);
    }
    const EPS: f64 = 1e-12;
    // Dantzig's rule, and Bland's (least index, no cycling) after a
    // degenerate pivot until the objective moves again.
    let mut bland = false;
    for _ in 0..PIVOTS_PER_ROW * (r + m) + 2 {
        let obj = &s.tab[r * cols..r * cols + cols - 1];
        let (mut enter, mut best) = (usize::MAX, 1e-9);
        for (c, &v) in obj.iter().enumerate() {
            if v > best {
                (enter, best) = (c, v);
                if bland {
                    break;
                }
            }
        }
        if enter == usize::MAX {
            break;
        }
        let mut leave = usize::MAX;
        let mut ratio = f64::INFINITY;
        for row in 0..r {
            let a = s.tab[row * cols + enter];
            if a > EPS {
                let q = s.tab[row * cols + cols - 1].max(0.0) / a;
                let tie = bland && q == ratio && s.basis[row] < s.basis[leave];
                if q < ratio || tie {
                    (leave, ratio) = (row, q);
                }
            }
        }
        if leave == usize::MAX {
            break; // unbounded: impossible with a positive column
        }
        bland = ratio <= EPS;
        pivot(&mut s.tab, cols, leave, enter);
        s.basis[leave] = enter;
    }
    for row in 0..r {
        let v = s.basis[row];
        if v < m {
            s.y[v] = s.tab[row * cols + cols - 1].max(0.0);
        }
    }
}

/// One pivot of the tableau (rows of `cols`) on (row, col).
fn pivot(tab: &mut [f64], cols: usize, row: usize, col: usize) {
    let inv = 1.0 / tab[row * cols + col];
    for x in 0..cols {
        tab[row * cols + x] *= inv;
    }
    tab[row * cols + col] = 1.0;
    let (before, rest) = tab.split_at_mut(row * cols);
    let (prow, after) = rest.split_at_mut(cols);
    let others = before
        .chunks_exact_mut(cols)
        .chain(after.chunks_exact_mut(cols));
    for line in others {
        let f = line[col];
        if f != 0.0 {
            for x in 0..cols {
                line[x] -= f * prow[x];
            }
            line[col] = 0.0;
        }
    }
}

/// Scales y down where a task's load exceeds its price (rounding), so that
/// y is feasible in floating point; returns sum y.
fn make_feasible(s: &mut Scratch, nw: usize) -> f64 {
    s.load.clear();
    s.load.resize(s.price.len(), 0.0);
    for c in 0..s.y.len() {
        let v = s.y[c];
        if v > 0.0 {
            for_tasks(&s.sets, nw, c, |o| s.load[o] += v);
        }
    }
    let mut scale: f64 = 1.0;
    for (o, &l) in s.load.iter().enumerate() {
        if l > s.price[o] {
            scale = scale.min(s.price[o] / l);
        }
    }
    // A margin for the rounding of the sums themselves.
    let scale = scale * (1.0 - 1e-12);
    let mut total = 0.0;
    for v in s.y.iter_mut() {
        *v *= scale;
        total += *v;
    }
    total
}

#[cfg(test)]
#[path = "cover_tests.rs"]
pub(crate) mod tests;
