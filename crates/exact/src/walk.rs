//! The walk bound ([`crate::Switches::walk_bound`], on; statistic
//! `walk_raises`): the moves of a fault's path priced as one walk through
//! the positions instead of each move at its task's cheapest way in.
//!
//! Without stationary tasks, a fault's path below a robotic
//! task q is a sequence of distinct tasks u_1, ..., u_d followed by the
//! move home, each task of another split class than the one before it
//! (tasks of one class split every set alike, so a path holds at most one
//! of them) and than the one before that. Let
//!
//! ```text
//! B_0(u)      = the cheapest way home from u's position, directly or through other tasks' positions
//! B_d(u | c)  = min over tasks v of a class other than u's and c of  cost(pos(u), v) + B_{d-1}(v | class(u))
//! B_d(q)      = B_d(q | none)
//! ```
//!
//! so that B_d(q) is the least cost of a walk from q through at least d
//! more tasks (with the two class rules above) and home. A real path of
//! d' >= d tasks is such a walk (its tail after the d-th task is a way
//! home through tasks), so it costs at least B_d(q), and B_d(q) does not
//! decrease with d (by induction on d: the minimum runs over the same
//! tasks v, and B_1(u | c) >= B_0(u) because B_0(u) <= cost(pos(u), v) +
//! B_0(v)). The table keeps, per task and level, the best value and the
//! class of its successor and the best value over the other classes,
//! which answers B_{d-1}(v | class(u)) for every u: O(d m^2) for m tasks.
//!
//! In a tree over a set G of n >= 2 faults below q, fault k's path has
//! d_k >= 1 tasks, so it pays at least B_{d_k}(q). With r_t = B_{t+1}(q) -
//! B_t(q) >= 0 and Q_t the mass of the faults deeper than t,
//!
//! ```text
//! sum_k p_k B_{d_k}(q) = P(G) B_1(q) + sum_{t>=1} r_t Q_t
//!                     >= P(G) B_1(q) + r_min (H' - P(G) - sum_t L_t) + sum_{t>=1} r_t L_t
//! ```
//!
//! where Q_t >= L_t (the mass of all but the N_t largest priors: the
//! Huffman bound's depth terms, with its split-size caps), sum_t Q_t =
//! sum_k p_k d_k - P(G) >= H' - P(G) with H' = max(H(G), P(G) + sum_t L_t),
//! and r_min = min over t = 1..n-2 of r_t (no fault of G is deeper than
//! n - 1, so Q_t = 0 beyond). A child's static bound is the larger of this
//! and the bound of the `bounds` module (whose moves each pay their task's
//! cheapest way in, from any task: on tasks placed in a plane the cheapest
//! ways in seldom chain into one path). Measured at the default density:
//! 40x80 (seed 1, first instance) proven in 0.33 s against 1.9 s (90,665
//! states against 518,840); see `results/bench/exact-walk.txt`.
//!
//! Kraft relaxation ([`crate::Switches::kraft_bound`], on but on sparse
//! signatures and with poses, [`KRAFT_MIN_SPLIT`]; statistic
//! `kraft_raises`). The form above charges every depth beyond the
//! Huffman profile's at the least increment r_min; the depth profile
//! that minimises sum_k p_k B_{d_k}(q) need not be Huffman's when the
//! increments vary. Every tree's depths satisfy Kraft's inequality:
//! with c_t the number of faults at depth <= t (c_{n-1} = n, no fault
//! being deeper than n - 1), sum_t (c_t - c_{t-1}) 2^-t <= 1, which is,
//! by parts, sum_{t <= n-2} c_t 2^-(t+1) <= 1 - n 2^-(n-1) =: W; and
//! c_t <= N_t (the caps above). With the faults in descending prior
//! order the c_t largest are at depth <= t in the best tree for a given
//! profile (an exchange: B does not decrease), so
//!
//! ```text
//! sum_{t>=1} r_t Q_t = sum_t r_t (P - sum_{k <= c_t} p_k)
//! ```
//!
//! and its least value over such c is at least that of the fractional
//! knapsack whose items (t, k), k <= N_t, save r_t p_k at weight
//! 2^-(t+1) within W. The items are priced with r'_t <= r_t, where
//! r'_t 2^(t+1) = min over s >= t of r_s 2^(s+1) (lower increments give a
//! lower sum: Q_t >= 0), so that r'_t 2^(t+1) does not decrease with t
//! and the items a fault k takes at a multiplier lambda are a tail of
//! levels t >= a_k(lambda). For any lambda >= 0, weak duality gives
//!
//! ```text
//! phi(lambda) = P sum_t r'_t - lambda W - sum_{(t,k)} (r'_t p_k - lambda 2^-(t+1))^+
//!            <= the knapsack's least value <= sum_t r_t Q_t
//! ```
//!
//! computed in O(n) per lambda from the prefix sums of r'. phi is concave
//! and piecewise linear, of slope (items' weight at lambda) - W: from
//! lambda = P r'_{t0} 2^(t0+1) / n (t0 = log2 n, the Shannon depth of
//! equal priors) and a bracket (lambda = 0, or the largest ratio, where
//! no item is left), cutting-plane steps (Kelley's: phi at the meeting
//! point of the bracket's two tangents) may be taken and the largest phi
//! kept; on 1,500 random sets four steps come within 1 % of the
//! knapsack's optimum on all but 3 (`walk_tests`), but the search takes
//! none ([`LP_STEPS`]: they cost more than they prune). The walk bound's depth part is
//! the larger of phi and the Huffman-profile form. Levels deeper than
//! [`LP_LEVELS`] are not priced (their terms r_t Q_t >= 0 are dropped).
//! Measured on dense 40x80 (seed 1, first three instances): 62,375,
//! 362,629 and 294,206 states against 90,665, 509,145 and 517,852
//! without it; the integer minimum over depth profiles (a DP over
//! levels, too dear to run per child) would give 53,931, 327,374 and
//! 258,463.
//!
//! The deferred cheap bound of a candidate (the `engine::record` module)
//! gets the same term for its larger sides together: their Huffman costs
//! sum to at least its depth term D, so they pay at least P B_1 + r_min
//! (D - P) with P their mass and r_min taken over the deeper side's
//! depths (a minimum over more increments serves both sides).
//!
//! Stationary tasks (a fixed duration, the robot stays where it is):
//! dropping them from a path leaves its robotic tasks with the same moves
//! (a stationary task does not move the robot) and the same class rules,
//! so a path below q of d' tasks, j' of them stationary, costs at least
//! B_{d'-j'}(q) + s_{j'}, with s_j the sum of the j least durations of the
//! stationary tasks. Let C_d(q) = min over j <= d of B_{d-j}(q) + s_j
//! (j at most the number of stationary tasks). Every path of d' >= d tasks
//! costs at least C_d(q): if j' <= d, B_{d'-j'} >= B_{d-j'} (B does not
//! decrease); if j' > d, B_{d'-j'} + s_{j'} >= B_0 + s_d. C does not
//! decrease with d either (each term of C_{d+1} is at least one of C_d's),
//! so the formula above holds with C in place of B; the table holds C
//! (equal to B without stationary tasks). The walk bound prices children
//! below robotic tasks only (below a stationary task the position is the
//! parent's).
//!
//! Levels are kept up to K - 1 (or fewer when the table would take more
//! than [`WORK`] steps; the increments beyond are then unknown, >= 0, and
//! r_min is 0 for sets that deep), and a level where no walk exists ends
//! the table.

/// The most steps (levels x tasks^2) the table may take.
const WORK: usize = 40_000_000;

/// The walk bound's table: per robotic task q (the position a child
/// starts from), B_1(q), the increments r_t and their running minima.
pub(crate) struct Walk {
    /// Increments kept per task: r_1 .. r_{levels - 1}.
    stride: usize,
    /// B_1(q) per task (0 for a task that splits nothing).
    b1: Vec<f64>,
    /// r_t at `task * stride + t - 1`.
    incr: Vec<f64>,
    /// min over t = 1..=m of r_t at `task * (stride + 1) + m` (m >= 1).
    rmin: Vec<f64>,
    /// The table's last B_d(q) per task: no term of the bound has a larger
    /// factor (its rounding margin, see [`Walk::value`]).
    bmax: Vec<f64>,
    /// Levels kept for the Kraft relaxation (at most [`LP_LEVELS`]).
    lp_stride: usize,
    /// g'_t = min over s >= t of r_s 2^(s+1) at `task * lp_stride + t - 1`
    /// (non-decreasing in t; r'_t = g'_t 2^-(t+1) <= r_t).
    lp_g: Vec<f64>,
    /// sum_{s < t} r'_s at `task * (lp_stride + 1) + t - 1`.
    lp_cum: Vec<f64>,
}

/// The Kraft relaxation runs on an instance whose tasks split off, on
/// average, more than this share of the faults (the mean of min(f_i, K -
/// f_i) / K, as [`crate::bounds::SIMILARITY_MAX_SPLIT`]): on sparse
/// signatures it raised most walk bounds but pruned little, since other
/// bounds bind there. Measured on ten seed-1 25x40 instances (farm-bench,
/// whole-process CPU of the ten solves, five pairs, medians): 1.18 times
/// the CPU without it at fail density 0.1, 1.15 at 0.15, 1.04 at 0.2, 1.02
/// at 0.25; at 0.1, 40x80, three instances at 30 s ended with gaps within
/// 0.4 points of those without it; at 0.2, 40x80, two proofs took 0.74 and
/// 0.91 times the states (7.4 s against 9.0 s, 42 s against 39 s side by
/// side); at the default 0.3, 40x80 and 50x100, 0.80 and 0.73 times the
/// CPU. Nor does it run on instances with split classes (poses: a set's
/// bounds there take the walk bound once per pose of a split, and the
/// relaxation took 40 % of the time): on the ten 25x40 instances with 3
/// poses it cost 1.37 times the CPU for 10-25 % fewer states.
pub const KRAFT_MIN_SPLIT: f64 = 0.18;

/// The deepest level the Kraft relaxation prices (its weights 2^-(t+1)
/// stay exact far above this).
const LP_LEVELS: usize = 61;

/// Cutting-plane steps of the Kraft relaxation's multiplier in the search
/// (each gives a valid bound; the best is kept): none, the first guess (and
/// lambda = 0 where the guess leaves Kraft's budget unspent) only. More
/// steps come nearer the knapsack's optimum but cost more than they prune:
/// instructions of the whole solve (callgrind) on dense 30x60 #3, 40x80 #1
/// and #2 (seed 1), 0 steps: 1.38, 1.46 and 8.76 G; 1: 1.48, 1.53, 9.24 G;
/// 2: 1.54, 1.50, 9.51 G; 4: 1.69, 1.58, 10.24 G; without the relaxation
/// 1.35, 1.89 and 10.99 G (states on #2: 362,629, 358,670, 347,671,
/// 340,276 and 509,145).
pub(crate) const LP_STEPS: usize = 0;

/// 2^-a for a <= 1022, exactly.
#[inline(always)]
fn pow2_neg(a: usize) -> f64 {
    f64::from_bits((1023 - a as u64) << 52)
}

impl Walk {
    /// The table over the robotic `tasks` that split the whole set, for
    /// `k` faults; `cost(a, b)`: executing b right after a, `home(a)`: the
    /// move home from a, `class`: split classes; `stationary`: the
    /// durations of the stationary tasks that split the whole set.
    pub(crate) fn build(
        n: usize,
        k: usize,
        tasks: &[usize],
        class: &[u32],
        cost: impl Fn(usize, usize) -> f64,
        home: impl Fn(usize) -> f64,
        stationary: &[f64],
    ) -> Walk {
        let m = tasks.len();
        let want = k.saturating_sub(1).min(WORK / (m * m).max(1)).max(1);
        // B_0: the cheapest way home, through other tasks if shorter
        // (Dijkstra towards home over the complete graph; moves are >= 0).
        let mut sp: Vec<f64> = tasks.iter().map(|&t| home(t)).collect();
        let mut done = vec![false; m];
        for _ in 0..m {
            let Some(x) = (0..m)
                .filter(|&x| !done[x])
                .min_by(|&a, &b| sp[a].total_cmp(&sp[b]))
            else {
                break;
            };
            done[x] = true;
            for y in 0..m {
                let v = cost(tasks[y], tasks[x]) + sp[x];
                if !done[y] && v < sp[y] {
                    sp[y] = v;
                }
            }
        }
        // Per task: (best, its successor's class, best over other classes).
        let mut prev: Vec<(f64, u32, f64)> = sp.iter().map(|&v| (v, u32::MAX, v)).collect();
        let mut cur = prev.clone();
        // B_d per task for d = 1..=levels.
        let mut b: Vec<Vec<f64>> = vec![Vec::with_capacity(want); m];
        let mut levels = 0;
        while levels < want {
            for x in 0..m {
                let cx = class[tasks[x]];
                let (mut b1, mut c1, mut b2) = (f64::INFINITY, u32::MAX, f64::INFINITY);
                for y in 0..m {
                    let cy = class[tasks[y]];
                    if cy == cx {
                        continue;
                    }
                    let (p1, pc, p2) = prev[y];
                    let v = cost(tasks[x], tasks[y]) + if pc != cx { p1 } else { p2 };
                    if v < b1 {
                        if cy != c1 {
                            b2 = b1;
                        }
                        (b1, c1) = (v, cy);
                    } else if cy != c1 && v < b2 {
                        b2 = v;
                    }
                }
                cur[x] = (b1, c1, b2);
            }
            // A level where some task has no walk ends the table (its
            // increments would be unbounded).
            if cur.iter().any(|c| !c.0.is_finite()) {
                break;
            }
            for x in 0..m {
                b[x].push(cur[x].0);
            }
            std::mem::swap(&mut prev, &mut cur);
            levels += 1;
        }
        let stride = levels.saturating_sub(1);
        let lp_stride = stride.min(LP_LEVELS);
        let mut walk = Walk {
            stride,
            b1: vec![0.0; n],
            incr: vec![0.0; n * stride],
            rmin: vec![0.0; n * (stride + 1)],
            bmax: vec![0.0; n],
            lp_stride,
            lp_g: vec![0.0; n * lp_stride],
            lp_cum: vec![0.0; n * (lp_stride + 1)],
        };
        // With stationary tasks: C_d = min over j of B_{d-j} + the j
        // cheapest stationary durations (module docs).
        let mut sigma = vec![0.0];
        let mut durations = stationary.to_vec();
        durations.sort_by(f64::total_cmp);
        for d in durations {
            sigma.push(sigma[sigma.len() - 1] + d);
        }
        if levels == 0 {
            return walk;
        }
        let mut c = vec![0.0; levels];
        for (x, &t) in tasks.iter().enumerate() {
            for (d, cd) in c.iter_mut().enumerate() {
                // B_{d+1-j} for j = 0..=min(d + 1, stationary tasks).
                let walk_of = |r: usize| if r == 0 { sp[x] } else { b[x][r - 1] };
                *cd = (0..sigma.len().min(d + 2))
                    .map(|j| walk_of(d + 1 - j) + sigma[j])
                    .fold(f64::INFINITY, f64::min);
            }
            let first = c[0];
            walk.b1[t] = first;
            walk.bmax[t] = c[levels - 1];
            let mut lo = f64::INFINITY;
            for lvl in 1..levels {
                // Non-negative by the induction of the module docs; the
                // max guards the rounding of the sums.
                let r = (c[lvl] - c[lvl - 1]).max(0.0);
                walk.incr[t * stride + lvl - 1] = r;
                lo = lo.min(r);
                walk.rmin[t * (stride + 1) + lvl] = lo;
            }
            // The Kraft relaxation's increments r'_t <= r_t, with r'_t
            // 2^(t+1) non-decreasing (a suffix minimum), and their sums.
            let g = &mut walk.lp_g[t * lp_stride..(t + 1) * lp_stride];
            let mut m = f64::INFINITY;
            for lvl in (1..=lp_stride).rev() {
                m = m.min(walk.incr[t * stride + lvl - 1] / pow2_neg(lvl + 1));
                g[lvl - 1] = m;
            }
            let cum = &mut walk.lp_cum[t * (lp_stride + 1)..(t + 1) * (lp_stride + 1)];
            for lvl in 1..=lp_stride {
                cum[lvl] = cum[lvl - 1] + g[lvl - 1] * pow2_neg(lvl + 1);
            }
        }
        walk
    }

    /// The Kraft relaxation's row below `task` for a set of `n` faults:
    /// (g', cumulative r', the r_min of [`Walk::value`]).
    #[inline(always)]
    pub(crate) fn lp_row(&self, task: usize, n: usize) -> (&[f64], &[f64], f64) {
        let s = self.lp_stride;
        (
            &self.lp_g[task * s..(task + 1) * s],
            &self.lp_cum[task * (s + 1)..(task + 1) * (s + 1)],
            self.rmin(task, n),
        )
    }

    /// The least increment r_min over the depths of a set of `n` faults
    /// below `task` (0 where none is known).
    #[inline(always)]
    fn rmin(&self, task: usize, n: usize) -> f64 {
        let deep = n.saturating_sub(2);
        if deep >= 1 && deep <= self.stride {
            self.rmin[task * (self.stride + 1) + deep]
        } else {
            0.0
        }
    }

    /// The increments r_1, r_2, ... below `task` (empty if none known).
    #[inline(always)]
    pub(crate) fn incr(&self, task: usize) -> &[f64] {
        &self.incr[task * self.stride..(task + 1) * self.stride]
    }

    /// The walk bound of a set of `n` faults below `task`, from its terms
    /// `t`: the mass P, the Huffman terms H' (`h`), sum_t r_t L_t
    /// (`wextra`) and sum_t L_t (`sum_l`), or the Kraft relaxation's
    /// `kraft` where larger (module docs; `extra` is not read), less a
    /// margin for rounding: the
    /// L_t are sums of priors (relative error at most n eps), but H' - P -
    /// sum L_t is a difference of sums of the mass's order, so its error,
    /// times r_min, is up to about n eps P B_max; the margin is 8 (n + 2)
    /// eps P B_max, and the table's own sums are covered by a relative
    /// 1e-12.
    #[inline]
    pub(crate) fn value(&self, task: usize, n: usize, t: &crate::bounds::Terms) -> (f64, bool) {
        let (mass, kraft) = (t.mass, t.kraft);
        if n < 2 {
            return (0.0, false);
        }
        let rmin = self.rmin(task, n);
        let huffman = rmin * (t.h - mass - t.sum_l).max(0.0) + t.wextra;
        let v = mass * self.b1[task] + huffman.max(kraft);
        let margin = 8.0 * (n + 2) as f64 * f64::EPSILON * mass * self.bmax[task];
        ((v * (1.0 - 1e-12) - margin).max(0.0), kraft > huffman)
    }
}

/// The Kraft relaxation of the depth part sum_{t >= 1} r_t Q_t of the
/// walk bound (module docs) for the ascending priors `q1` (mass `mass`),
/// the row (g', cumulative r') of [`Walk::lp_row`] and the caps: at most
/// `caps[t - 1]` faults at depth <= t for t <= `caps.len()`, at most 2^t
/// with `kraft` (then `caps` is not read). Any multiplier gives a valid
/// bound; up to `steps` cutting-plane steps towards the best are taken
/// after the first guess and the best is kept.
/// They stop once the relaxation provably stays at or below `floor` (the
/// Huffman-profile form, which the walk bound takes then): the value
/// returned is then the best found, at most `floor`.
pub(crate) fn kraft_term(
    q1: &[f64],
    mass: f64,
    (g, cum): (&[f64], &[f64]),
    caps: &[usize],
    kraft: bool,
    floor: f64,
    steps: usize,
) -> f64 {
    let n = q1.len();
    // Priced levels t = 1..d-1 (no fault is deeper than n - 1).
    let d = n.saturating_sub(1).min(g.len() + 1);
    if d < 2 {
        return 0.0;
    }
    let top = cum[d - 1];
    // phi <= P sum_t r'_t for every lambda >= 0.
    if top <= 0.0 || mass * top <= floor {
        return 0.0;
    }
    // Kraft over depths <= n - 1, by parts: sum_{t <= n-2} c_t 2^-(t+1)
    // <= 1 - n 2^-(n-1); levels past d - 1 are dropped (c_t >= 0).
    let budget = if n < 64 {
        1.0 - n as f64 * pow2_neg(n - 1)
    } else {
        1.0
    };
    let tail = pow2_neg(d);
    // phi(lambda) and the items' weight at lambda (phi's slope is
    // weight - budget: phi is concave, piecewise linear).
    let eval = |lambda: f64| -> (f64, f64) {
        let (mut w, mut sav) = (0.0, 0.0);
        let (mut tau, mut tcap) = (1usize, 1usize);
        for rank in 1..=n {
            let p = q1[n - rank];
            if kraft {
                while (1usize << tcap) < rank {
                    tcap += 1;
                }
            } else {
                while tcap <= caps.len() && caps[tcap - 1] < rank {
                    tcap += 1;
                }
            }
            while tau < d && g[tau - 1] * p <= lambda {
                tau += 1;
            }
            let a = tau.max(tcap);
            if a >= d {
                // Smaller priors and larger ranks: no item either.
                break;
            }
            let kw = pow2_neg(a) - tail;
            w += kw;
            sav += p * (top - cum[a - 1]) - lambda * kw;
        }
        (mass * top - lambda * budget - sav, w)
    };
    // First guess: the Shannon depth t0 = log2 n of equal priors.
    let t0 = (n.ilog2() as usize).clamp(1, d - 1);
    let guess = g[t0 - 1] * mass / n as f64;
    let (phi, w) = eval(guess);
    let mut best = phi;
    // A bracket lo < hi with slopes s_lo > 0 >= s_hi: above the largest
    // ratio g'_{d-1} p_max no item is left (slope -budget).
    let (mut lo, mut hi);
    if w > budget {
        lo = (guess, phi, w - budget);
        let top_ratio = g[d - 2] * q1[n - 1];
        hi = (top_ratio, mass * top - top_ratio * budget, -budget);
    } else {
        hi = (guess, phi, w - budget);
        let (phi0, w0) = eval(0.0);
        best = best.max(phi0);
        if w0 <= budget {
            // Every item fits: lambda = 0 is optimal.
            return best;
        }
        lo = (0.0, phi0, w0 - budget);
    }
    // Kelley's cutting planes: the two tangents meet at lambda, where phi
    // is at most `upper`.
    for _ in 0..steps {
        let den = lo.2 - hi.2;
        if den <= 0.0 || hi.0 <= lo.0 {
            break;
        }
        let lambda = ((hi.1 - lo.1 + lo.2 * lo.0 - hi.2 * hi.0) / den).clamp(lo.0, hi.0);
        let upper = lo.1 + lo.2 * (lambda - lo.0);
        if upper <= floor || upper - best <= 1e-4 * upper.abs() {
            break;
        }
        let (phi, w) = eval(lambda);
        best = best.max(phi);
        if w > budget {
            lo = (lambda, phi, w - budget);
        } else {
            hi = (lambda, phi, w - budget);
        }
    }
    best
}

#[cfg(test)]
#[path = "walk_tests.rs"]
mod tests;
