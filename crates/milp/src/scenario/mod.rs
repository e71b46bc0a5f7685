//! A scenario MILP (SPEC section 4; the paper publishes none, so this is
//! the SPEC's reconstruction), built family by family in this order
//! (one `add_*` function each):
//!
//! 1. paths ([`ScenarioModel`]'s `add_paths`): one scenario per fault k;
//!    positions r = 1..R, R = min(N, K-1) (N the number of user tasks: with
//!    poses, each task is a (task, pose) pair and a path runs each user task
//!    at most once); binary `x[k,i,r]`: scenario k executes task i at
//!    position r; `sum_i x[k,i,r] <= 1`, `sum_i x[k,i,r+1] <= sum_i
//!    x[k,i,r]` (contiguous), `sum_r x[k,i,r] <= 1` (each task once);
//! 2. identification: for k != k', `sum_{i in D(k,k')} sum_r x[k,i,r] >= 1`
//!    where D(k,k') are the tasks on which their signatures differ;
//! 3. non-anticipativity, for each pair k < k': `u[k,k',1] = 1` (a
//!    constant), `u[r+1] >= u[r] - sum_{i in D} x[k,i,r]` and, while u = 1,
//!    the same task: `x[k,i,r] - x[k',i,r] <= 1 - u[r]` both ways;
//! 4. u exact: `u[r+1] <= u[r]`, `u[r+1] <= 1 - sum_{i in D} x[k,i,r]`;
//! 5. splits: every executed task splits the scenario's current set:
//!    `x[k,i,r] <= sum_{k' : i in D(k,k')} u[k,k',r]` (SPEC section 4 leaves
//!    this out; without it a scenario may use a non-splitting task as a
//!    waypoint, which undercuts every tree when the matrix breaks the
//!    triangle inequality — found by the zero-duration property test);
//! 6. moves: continuous `y[k,i,j,r] >= x[k,i,r] + x[k,j,r+1] - 1` (i != j)
//!    priced `t[i][j]`, and the return `e[k,i,r] >= x[k,i,r] - sum_j
//!    x[k,j,r+1]` priced `t[i][0]`;
//! 7. the objective `sum_k p_k (first + moves + return)`, the first move
//!    priced on x: `t[0][i] x[k,i,1]`.
//!
//! Sizes: K N R binaries x, K(K-1)/2 u, K N (N-1) y and K N R e;
//! at 10x10 that is 900 + 360 + 7,200 + 900 = 9,360 columns.

use crate::Built;
use diagseq_core::{Instance, PolicyTree};
use good_lp::solvers::highs::highs;
use good_lp::{variable, Constraint, Expression, ProblemVariables, SolverModel, Variable};

/// The problem under construction and the rows added to it.
struct Rows {
    problem: good_lp::solvers::highs::HighsProblem,
    count: usize,
}

/// One family of constraints (the module docs' numbering).
type Family = fn(&ScenarioModel, &Instance, &mut Rows, &[Variable]);

impl Rows {
    fn add(&mut self, c: Constraint) {
        self.problem.add_constraint(c);
        self.count += 1;
    }
}

pub struct ScenarioModel {
    k: usize,
    n: usize,
    r: usize,
    x0: usize,
    u0: usize,
    y0: usize,
    e0: usize,
    n_cols: usize,
}

impl ScenarioModel {
    pub fn new(inst: &Instance) -> Self {
        let (k, n) = (inst.n_faults(), inst.n_tasks());
        // A path runs each user task at most once (two poses of one task
        // have one signature: the second would not split), so R counts the
        // task classes; on an instance without poses that is N.
        let mut classes: Vec<usize> = (0..n).map(|i| inst.task_class(i)).collect();
        classes.sort_unstable();
        classes.dedup();
        let r = classes.len().min(k.saturating_sub(1)).max(1);
        let x0 = 0;
        let u0 = x0 + k * n * r;
        let y0 = u0 + k * k.saturating_sub(1) / 2 * (r - 1);
        let e0 = y0 + k * n * n.saturating_sub(1) * (r - 1);
        let n_cols = e0 + k * n * r;
        ScenarioModel {
            k,
            n,
            r,
            x0,
            u0,
            y0,
            e0,
            n_cols,
        }
    }

    /// The pairs of faults a < b, in the order of their index q (made on
    /// the fly: K^2 / 2 of them, which the size estimate must not hold).
    fn pairs(&self) -> impl Iterator<Item = (usize, usize)> {
        let k = self.k;
        (0..k).flat_map(move |a| (a + 1..k).map(move |b| (a, b)))
    }

    fn xi(&self, k: usize, i: usize, r: usize) -> usize {
        self.x0 + (k * self.n + i) * self.r + r
    }
    /// u for pair index q at position r >= 1 (r = 0 is the constant 1).
    fn ui(&self, q: usize, r: usize) -> usize {
        self.u0 + q * (self.r - 1) + (r - 1)
    }
    /// y for the move i -> j (i != j) after position r.
    fn yi(&self, k: usize, i: usize, j: usize, r: usize) -> usize {
        let other = if j < i { j } else { j - 1 };
        self.y0 + ((k * self.n + i) * (self.n - 1) + other) * (self.r - 1) + r
    }
    fn ei(&self, k: usize, i: usize, r: usize) -> usize {
        self.e0 + (k * self.n + i) * self.r + r
    }

    fn differ(inst: &Instance, a: usize, b: usize) -> Vec<usize> {
        let (sa, sb) = (&inst.faults()[a].signature, &inst.faults()[b].signature);
        (0..sa.len()).filter(|&i| sa[i] != sb[i]).collect()
    }

    /// The sum over the pairs of faults of the tasks telling them apart:
    /// task i tells each of its f_i failing faults from each of the K - f_i
    /// passing ones (O(K N), not the K^2 / 2 pairs).
    fn differing(inst: &Instance) -> u64 {
        let k = inst.n_faults() as u64;
        (0..inst.n_tasks())
            .map(|i| {
                let f = inst.faults().iter().filter(|x| x.signature[i]).count() as u64;
                f * (k - f)
            })
            .sum()
    }

    /// Columns, rows and nonzeros of the model for `inst`, without building
    /// it (the row families of the model's build, counted).
    pub fn size(&self, inst: &Instance) -> crate::ModelSize {
        let (k, n, rr) = (self.k as u64, self.n as u64, self.r as u64);
        let d_sum = Self::differing(inst);
        let q = k * k.saturating_sub(1) / 2;
        let per_scenario_rows = rr + (rr - 1) + n + n * rr + n * (n - 1) * (rr - 1);
        let per_scenario_nz = rr * n
            + (rr - 1) * 2 * n
            + n * rr
            + n * rr * 2
            + (rr - 1) * n * n
            + n * (n - 1) * (rr - 1) * 3;
        let pair_rows = 2 + (rr - 1) * 3 + rr * 2 * n;
        let pair_nz = 2 * rr * d_sum + q * ((rr - 1) * 7 + rr * 2 * n * 3) + (rr - 1) * 2 * d_sum;
        let split_rows = k * n * rr;
        let split_nz = split_rows + rr * 2 * d_sum;
        crate::ModelSize {
            columns: self.n_cols as u64,
            rows: k * per_scenario_rows + q * pair_rows + split_rows,
            nonzeros: k * per_scenario_nz + pair_nz + split_nz,
        }
    }

    /// Builds the model (with `start` as a full MIP start); None when `stop`
    /// says so between constraint families (deadline or interrupt).
    pub(crate) fn build(
        &self,
        inst: &Instance,
        start: Option<&PolicyTree>,
        stop: &dyn Fn() -> bool,
    ) -> Option<Built> {
        let mut vars = ProblemVariables::new();
        let cols = self.add_columns(&mut vars);
        let costs = self.costs(inst);
        let mut obj = Expression::with_capacity(self.n_cols);
        for (c, &cost) in costs.iter().enumerate() {
            if cost != 0.0 {
                obj.add_mul(cost, cols[c]);
            }
        }
        let mut rows = Rows {
            problem: vars.minimise(obj).using(highs),
            count: 0,
        };
        let families: [Family; 6] = [
            Self::add_paths,
            Self::add_identification,
            Self::add_non_anticipativity,
            Self::add_u_exact,
            Self::add_splits,
            Self::add_moves,
        ];
        for family in families {
            if stop() {
                return None;
            }
            family(self, inst, &mut rows, &cols);
        }
        let start = start.map(|t| self.encode(inst, t));
        Some(Built {
            problem: rows.problem,
            start,
            costs,
            n_cols: self.n_cols,
            n_rows: rows.count,
            presolve: true,
        })
    }

    /// The columns in index order: x binary, u, y and e continuous in [0, 1].
    fn add_columns(&self, vars: &mut ProblemVariables) -> Vec<Variable> {
        (0..self.n_cols)
            .map(|c| {
                if c < self.u0 {
                    vars.add(variable().binary())
                } else {
                    vars.add(variable().min(0.0).max(1.0))
                }
            })
            .collect()
    }

    /// The objective coefficient of every column (family 7).
    fn costs(&self, inst: &Instance) -> Vec<f64> {
        let (k, n, rr) = (self.k, self.n, self.r);
        let p = inst.probabilities();
        let mut costs = vec![0.0; self.n_cols];
        for a in 0..k {
            for i in 0..n {
                // Every task is robotic here (stationary ones are refused),
                // so the position after task i is the same from anywhere.
                let at = inst.after(0, i);
                costs[self.xi(a, i, 0)] = p[a] * inst.cost(0, i);
                for r in 0..rr {
                    costs[self.ei(a, i, r)] = p[a] * inst.return_cost(at);
                }
                for j in (0..n).filter(|&j| j != i) {
                    for r in 0..rr - 1 {
                        costs[self.yi(a, i, j, r)] = p[a] * inst.cost(at, j);
                    }
                }
            }
        }
        costs
    }

    /// Family 1: at most one task per position, contiguous positions, each
    /// task at most once.
    fn add_paths(&self, _inst: &Instance, rows: &mut Rows, cols: &[Variable]) {
        let (n, rr) = (self.n, self.r);
        for a in 0..self.k {
            let at = |r: usize| -> Expression { (0..n).map(|i| cols[self.xi(a, i, r)]).sum() };
            for r in 0..rr {
                rows.add(at(r).leq(1.0));
                if r + 1 < rr {
                    rows.add(at(r + 1).leq(at(r)));
                }
            }
            for i in 0..n {
                let once: Expression = (0..rr).map(|r| cols[self.xi(a, i, r)]).sum();
                rows.add(once.leq(1.0));
            }
        }
    }

    /// Family 2: each scenario runs a task that tells it from each other.
    fn add_identification(&self, inst: &Instance, rows: &mut Rows, cols: &[Variable]) {
        for (a, b) in self.pairs() {
            let d = Self::differ(inst, a, b);
            for s in [a, b] {
                let ident: Expression = d
                    .iter()
                    .flat_map(|&i| (0..self.r).map(move |r| (i, r)))
                    .map(|(i, r)| cols[self.xi(s, i, r)])
                    .sum();
                rows.add(ident.geq(1.0));
            }
        }
    }

    /// u of pair q at position r: the constant 1 at r = 0.
    fn u(&self, cols: &[Variable], q: usize, r: usize) -> Expression {
        if r == 0 {
            Expression::from(1.0)
        } else {
            cols[self.ui(q, r)].into()
        }
    }

    /// Family 3: u stays 1 until a distinguishing task has run, and while
    /// it is 1 the pair runs the same task.
    fn add_non_anticipativity(&self, inst: &Instance, rows: &mut Rows, cols: &[Variable]) {
        let x = |a: usize, i: usize, r: usize| cols[self.xi(a, i, r)];
        for (q, (a, b)) in self.pairs().enumerate() {
            let d = Self::differ(inst, a, b);
            for r in 0..self.r {
                let u_r = self.u(cols, q, r);
                if r + 1 < self.r {
                    let dist: Expression = d.iter().map(|&i| x(a, i, r)).sum();
                    rows.add((self.u(cols, q, r + 1) + dist).geq(u_r.clone()));
                }
                for i in 0..self.n {
                    let slack = Expression::from(1.0) - u_r.clone();
                    rows.add((x(a, i, r) - x(b, i, r)).leq(slack.clone()));
                    rows.add((x(b, i, r) - x(a, i, r)).leq(slack));
                }
            }
        }
    }

    /// Family 4: u is exactly "still together": it never rises, and drops
    /// once a distinguishing task has run.
    fn add_u_exact(&self, inst: &Instance, rows: &mut Rows, cols: &[Variable]) {
        for (q, (a, b)) in self.pairs().enumerate() {
            let d = Self::differ(inst, a, b);
            for r in 0..self.r.saturating_sub(1) {
                let dist: Expression = d.iter().map(|&i| cols[self.xi(a, i, r)]).sum();
                let u_next = self.u(cols, q, r + 1);
                rows.add(u_next.clone().leq(self.u(cols, q, r)));
                rows.add((u_next + dist).leq(1.0));
            }
        }
    }

    /// Family 5: every executed task splits the scenario's current ambiguity
    /// set: it distinguishes the scenario from a fault still together with
    /// it. (Without this a scenario could pass through a non-splitting task
    /// as a waypoint, cheaper than the direct move when the matrix breaks
    /// the triangle inequality, and the model would undercut every tree.)
    fn add_splits(&self, inst: &Instance, rows: &mut Rows, cols: &[Variable]) {
        let k = self.k;
        let mut pair_of = vec![usize::MAX; k * k];
        for (q, (a, b)) in self.pairs().enumerate() {
            pair_of[a * k + b] = q;
            pair_of[b * k + a] = q;
        }
        let sigs: Vec<&[bool]> = inst.faults().iter().map(|f| &f.signature[..]).collect();
        for a in 0..k {
            for (i, &own) in sigs[a].iter().enumerate().take(self.n) {
                for r in 0..self.r {
                    let together: Expression = (0..k)
                        .filter(|&b| b != a && own != sigs[b][i])
                        .map(|b| self.u(cols, pair_of[a * k + b], r))
                        .sum();
                    rows.add(Expression::from(cols[self.xi(a, i, r)]).leq(together));
                }
            }
        }
    }

    /// Family 6: the move and return columns follow the path.
    fn add_moves(&self, _inst: &Instance, rows: &mut Rows, cols: &[Variable]) {
        let (n, rr) = (self.n, self.r);
        let x = |a: usize, i: usize, r: usize| cols[self.xi(a, i, r)];
        for a in 0..self.k {
            for i in 0..n {
                for r in 0..rr {
                    let next: Expression = if r + 1 < rr {
                        (0..n).map(|j| x(a, j, r + 1)).sum()
                    } else {
                        Expression::default()
                    };
                    rows.add((cols[self.ei(a, i, r)] + next).geq(x(a, i, r)));
                    if r + 1 < rr {
                        for j in (0..n).filter(|&j| j != i) {
                            let y = cols[self.yi(a, i, j, r)];
                            rows.add((y + 1.0).geq(x(a, i, r) + x(a, j, r + 1)));
                        }
                    }
                }
            }
        }
    }
}

mod tree;

#[cfg(test)]
mod tests {
    use super::*;
    use diagseq_core::generator::{generate, GeneratorConfig};

    /// The module docs' column count, and the rows that `size` counts
    /// without building, are those of the built model.
    #[test]
    fn the_built_model_has_the_documented_columns_and_the_counted_rows() {
        for (n, k) in [(10, 10), (4, 7), (6, 3)] {
            let inst = generate(&GeneratorConfig::new(n, k, 1), 1).unwrap();
            let m = ScenarioModel::new(&inst);
            let r = n.min(k - 1);
            let columns =
                k * n * r + k * (k - 1) / 2 * (r - 1) + k * n * (n - 1) * (r - 1) + k * n * r;
            let built = m.build(&inst, None, &|| false).unwrap();
            assert_eq!(built.n_cols, columns, "{n}x{k}");
            let size = m.size(&inst);
            assert_eq!(size.columns, columns as u64, "{n}x{k}");
            assert_eq!(size.rows, built.n_rows as u64, "{n}x{k}");
            let pairs: Vec<(usize, usize)> = m.pairs().collect();
            assert_eq!(pairs.len(), k * (k - 1) / 2);
            let by_pairs: usize = pairs
                .iter()
                .map(|&(a, b)| ScenarioModel::differ(&inst, a, b).len())
                .sum();
            assert_eq!(ScenarioModel::differing(&inst), by_pairs as u64, "{n}x{k}");
        }
    }
}
