//! The information bound ([`crate::Switches::info_bound`]): what the
//! splits of a set must learn, bought at the cheapest moves that can teach it.
//!
//! Take a tree for F (mass P, priors p_k) whose root task is i, and write
//! Y_t for task t's outcome, a function of the fault. At a vertex v (mass
//! P(v), task t) the tree learns P(v) h(v) bits-times-mass, h(v) <= 1 the
//! binary entropy of v's split of its faults' priors; over the whole tree
//! these add up to P H(F), H(F) the entropy of F's normalised priors (the
//! chain rule: every fault ends alone). The root learns P h_i, h_i the
//! entropy of i's split of F, so the other vertices learn P (H(F) - h_i).
//!
//! What the vertices of a set S of tasks learn, over all paths, is at most
//! P H(Y_S), the entropy of the partition of F by S's outcomes: each such
//! vertex learns I(Y_t; X | the path so far), which for t in S is
//! I(Y_t; Y_S | the path so far), and by the chain rule of mutual
//! information over the tree's (adaptive) transcript T these terms add up
//! to at most I(T; Y_S) <= H(Y_S). The function S -> P H(Y_S) is
//! submodular (a polymatroid rank).
//!
//! A vertex other than the root is entered from another task that splits
//! F (without stationary tasks), so it costs at least e_t, the cheapest
//! move into t from another task splitting F (the state's `entry`); and
//! since h(v) <= 1, the mass M_t of t's vertices is at least what they
//! learn, L_t. So
//!
//! ```text
//! C(F, i) >= P ret + sum over tasks t of e_t M_t
//!          >= P ret + min { sum_t e_t L_t : L in the polymatroid, sum_t L_t = P (H(F) - h_i) }
//! ```
//!
//! with `ret` the cheapest move home from a task splitting F (every path
//! ends with one). The minimum of a linear function over a (truncated)
//! polymatroid's base is Edmonds' greedy: the tasks by e ascending, each
//! learning what it adds to the partition of those before it. So one
//! greedy sequence per set prices every candidate: `g(x)` = the cost of
//! the cheapest x bits along it, and C(F, i) >= P ret + g(P (H(F) - h_i)).
//!
//! Where the set is large (the root and the few sets just below it), each
//! candidate gets a greedy of its own, started from its split: below i the
//! vertices learn at most I(T; Y_S | Y_i) <= H(Y_{S + i}) - H(Y_i) from S
//! (the same chain rule, the root's outcome known), a polymatroid too.
//!
//! On sparse signatures a task splits off few faults (h_i about h(0.1) =
//! 0.47 bits at density 0.1), so F needs many tasks' moves, where the
//! Huffman bound counts about H(F) of them.

use crate::bits::Bits;
use crate::bounds::{Renumbered, StateInfo};
use crate::engine::{log2_below, log2_table};

/// The greedy's buffers, reused from one set to the next.
#[derive(Default)]
pub(crate) struct Scratch<const W: usize> {
    /// The splitting tasks by `entry` ascending: (entry's bits, task);
    /// entries are >= 0, so their bits order as they do.
    order: Vec<(u64, u16)>,
    /// The cells of the partition so far: (faults, mass, an upper bound of
    /// mass log2 mass).
    cells: Vec<(Bits<W>, f64, f64)>,
    /// The greedy's pieces: (mass-times-bits learnt, cost per unit).
    pieces: Vec<(f64, f64)>,
    /// The set's own greedy's pieces, while a candidate's are in `pieces`,
    /// with running sums: (mass-times-bits learnt before the piece, their
    /// cost, the piece's own mass-times-bits and cost per unit).
    base: Vec<(f64, f64, f64, f64)>,
}

/// The most by which [`log2_below`] falls short of log2 (its chord's 3e-6
/// and its margin's 1e-9, rounded up).
const LOG2_SHORT: f64 = 3.1e-6;

/// The least set size that gets information floors: on smaller sets the
/// similarity and terminal bounds leave it little to add for its cost
/// (ten sparse 25x40 solves, paired CPU against the bound off: 0.92 from
/// 16 faults on, about 1.0 from 8, 1.05 from 3; at density 0.2, 40x80,
/// from 3 faults on it cost 13-19 % more time for 4-8 % fewer states,
/// from 16 on it takes 4-7 % less time).
pub const INFO_MIN_FAULTS: usize = 16;

/// Sets of at least this share of the instance's faults (the root and the
/// few just below it) price each candidate from its own greedy, started
/// from the candidate's split: there the tasks teach what they add to it
/// (the contraction f(S + i) - f(i) of the polymatroid), not to nothing.
/// At density 0.1, 40x80 (seed 1, first instance) the root's bound, which
/// is the global bound for the first half of a time limit, rises from
/// 8.16 to 9.01 (6.89 without the information bound; the tree costs
/// 16.08); after 20 s the bounds of the two are within 0.5 % of each other.
pub const INFO_CONDITIONED_SHARE: f64 = 0.9;

/// Relative margin taken off every floor, for rounding.
const MARGIN: f64 = 1e-10;

/// The information bound runs on an instance whose tasks split off, on
/// average, at most this share of the faults (as the similarity bound's
/// [`crate::bounds::SIMILARITY_MAX_SPLIT`]): on dense signatures its
/// floors seldom beat the depth bound.
pub const INFO_MAX_SPLIT: f64 = 0.26;

impl<const W: usize> Renumbered<W> {
    /// x log2 x from below (x >= 0).
    #[inline(always)]
    fn xlog_below(x: f64, table: &[f64]) -> f64 {
        if x > 0.0 {
            x * log2_below(x, table)
        } else {
            0.0
        }
    }

    /// The information floors of the robotic candidates `tasks` of `set`
    /// (state information `info`, with its `entry` filled; `plogp`: p
    /// log2 p per fault): `out[x]` is a lower bound of C(set, tasks[x])
    /// (module docs). Empty where it does not apply (an instance with
    /// stationary tasks or dense signatures, or a set of fewer than
    /// [`INFO_MIN_FAULTS`] faults).
    pub(crate) fn info_floors(
        &self,
        set: &Bits<W>,
        info: &StateInfo,
        tasks: &[u16],
        plogp: &[f64],
        s: &mut Scratch<W>,
        out: &mut Vec<f64>,
    ) {
        out.clear();
        let applies = self.info && info.size >= self.info_min.max(3);
        if !applies || info.entry.len() != info.split_tasks.len() {
            return;
        }
        let table = log2_table();
        let p_total = info.mass;
        let top = p_total * p_total.log2();
        // P H(F) = P log2 P - sum p log2 p.
        let mut sum = 0.0;
        set.for_each(|k| sum += plogp[k]);
        let whole = top - sum;
        // Each candidate's root split from above: P h_i <= P log2 P - f
        // log2 f - (P - f) log2 (P - f), the last two from below.
        let mut least_root = f64::INFINITY;
        for &t in tasks {
            let fs = set.and(&self.fails[t as usize]);
            let f = if 2 * fs.len() <= info.size as u32 {
                self.mass(&fs)
            } else {
                (p_total - self.mass(&set.and_not(&fs))).max(0.0)
            };
            let h = top - Self::xlog_below(f, table) - Self::xlog_below(p_total - f, table);
            out.push(h);
            least_root = least_root.min(h);
        }
        let need = whole - least_root;
        // The greedy over the splitting tasks by entry ascending; what a
        // task teaches is what it adds to the partition of the faults by
        // the tasks before it, from above.
        s.order.clear();
        s.order.extend(
            info.split_tasks
                .iter()
                .zip(&info.entry)
                // +0 for any entry not above 0 (a -0.0 duration is valid
                // input, and its bits would sort after every positive one).
                .map(|(&i, &e)| ((if e > 0.0 { e } else { 0.0 }).to_bits(), i as u16)),
        );
        s.order.sort_unstable();
        s.cells.clear();
        s.cells.push((*set, p_total, top));
        self.greedy(s, need, table);
        s.base.clear();
        let (mut learnt, mut paid) = (0.0, 0.0);
        for &(gain, e) in &s.pieces {
            s.base.push((learnt, paid, gain, e));
            learnt += gain;
            paid += gain * e;
        }
        // Each candidate's floor: P ret + g(P H(F) - P h_i).
        let conditioned = info.size >= self.info_cond_min;
        for (x, h) in out.iter_mut().enumerate() {
            let want = whole - *h;
            // The piece that completes `want` (the last that starts below
            // it), by bisection; past the last piece, all of them.
            let m = s.base.partition_point(|&(start, ..)| start < want);
            let mut cost = match m.checked_sub(1).map(|m| s.base[m]) {
                Some((start, before, gain, e)) => before + (want - start).min(gain) * e,
                None => 0.0,
            };
            if conditioned {
                // The greedy again from the candidate's own split: what
                // the others teach once its outcome is known.
                let t = tasks[x];
                let fails = &self.fails[t as usize];
                let (a, b) = (set.and(fails), set.and_not(fails));
                s.cells.clear();
                for part in [a, b] {
                    if part.len() > 1 {
                        let m = self.mass(&part);
                        let xl = Self::xlog_below(m, table) + m * LOG2_SHORT;
                        s.cells.push((part, m, xl));
                    }
                }
                self.greedy(s, want, table);
                cost = cost.max(Self::priced(&s.pieces, want));
            }
            *h = (p_total * info.ret + cost) * (1.0 - MARGIN);
        }
    }

    /// The cost of the cheapest `want` mass-times-bits along `pieces`
    /// (ascending costs per unit).
    fn priced(pieces: &[(f64, f64)], mut want: f64) -> f64 {
        let mut cost = 0.0;
        for &(gain, e) in pieces {
            if want <= 0.0 {
                break;
            }
            let take = gain.min(want);
            cost += take * e;
            want -= take;
        }
        cost
    }

    /// Edmonds' greedy from the partition `s.cells` (cells of two faults
    /// or more) over the tasks of `s.order` until `need` is learnt: the
    /// pieces (what each task adds, from above; its entry) into `s.pieces`.
    fn greedy(&self, s: &mut Scratch<W>, need: f64, table: &[f64]) {
        s.pieces.clear();
        let mut learnt = 0.0;
        for &(e, t) in &s.order {
            if learnt >= need || s.cells.is_empty() {
                break;
            }
            let fails = &self.fails[t as usize];
            let mut gain = 0.0;
            // Cells of one fault are dropped (nothing more to learn there).
            let mut c = 0;
            let mut keep = s.cells.len();
            while c < keep {
                let (cell, m, xh) = s.cells[c];
                let a = cell.and(fails);
                if a == Bits::EMPTY || a == cell {
                    c += 1;
                    continue;
                }
                let b = cell.and_not(fails);
                let (na, nb) = (a.len(), b.len());
                let (m1, m2) = if na <= nb {
                    let m1 = self.mass(&a);
                    (m1, (m - m1).max(0.0))
                } else {
                    let m2 = self.mass(&b);
                    ((m - m2).max(0.0), m2)
                };
                let (x1, x2) = (Self::xlog_below(m1, table), Self::xlog_below(m2, table));
                gain += xh - x1 - x2;
                if nb > 1 {
                    s.cells.push((b, m2, x2 + m2 * LOG2_SHORT));
                }
                if na > 1 {
                    s.cells[c] = (a, m1, x1 + m1 * LOG2_SHORT);
                    c += 1;
                } else {
                    // The cell's place goes to the last of this step's
                    // cells still to look at (then to a new one).
                    keep -= 1;
                    s.cells.swap(c, keep);
                    let last = s.cells.len() - 1;
                    if keep != last {
                        s.cells.swap(keep, last);
                    }
                    s.cells.pop();
                }
            }
            if gain > 0.0 {
                s.pieces.push((gain, f64::from_bits(e)));
                learnt += gain;
            }
        }
    }
}

#[cfg(test)]
#[path = "info_tests.rs"]
mod tests;
