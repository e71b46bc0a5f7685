//! The incumbent mended by the store, when a search stops early.
//!
//! A search stopped by a limit leaves the incumbent (the local search's
//! tree) and a store in which many sets have candidates proven exact:
//! below a task i, C(F, i) is exact when both children were solved. The
//! incumbent's subtree below a vertex (F, j) costs what the evaluator says
//! of it; if the store holds an exact candidate i of F (proven optimal for
//! F or not) with P(F) t[j][i] + C(F, i) below that cost, the store's tree
//! for that candidate replaces it (below i, each set's cheapest exact
//! candidate: C(F, i) exact means both children were solved exactly). Taken
//! bottom-up, every vertex's own cost is its children's mended costs plus
//! its move, so the mended tree is never dearer than the incumbent: its
//! value is the sum of the kept moves and the replaced subtrees' exact
//! costs. The value is checked by the evaluator like every returned tree.
//!
//! The mending also runs at each trace point and progress line (microseconds
//! to a millisecond: the incumbent's vertices, a look-up each), and the
//! cheapest mended tree so far is kept (an eviction may drop the knowledge
//! behind a swap): the trace's incumbent falls as the search proves
//! subtrees, while the bound raising still aims at the incumbent's and
//! the proven root candidates' values only (its steps as before).
//!
//! Measured at the limit of 60 s on the ten seed-1 100x200 instances
//! (`results/bench/exact-mended.txt`): the returned tree is cheaper on 5
//! of them, by 0.03-0.45 %.

use super::{Engine, TASK};
use crate::bits::Bits;
use diagseq_core::{PolicyTree, TreeBuilder, Vertex, VertexId};
use rustc_hash::FxHashMap;

/// A replaced subtree must be cheaper by this relative margin (rounding
/// in the sums must not swap equal subtrees).
const MARGIN: f64 = 1e-12;

impl<const W: usize> Engine<'_, W> {
    /// `tree` (a tree for the whole set `all`) with every subtree that the
    /// store proves dearer than one of its exact candidates replaced, and
    /// its value and the number of replaced subtrees; None when nothing is
    /// replaced or the tree does not fit the instance.
    pub fn splice(&mut self, tree: &PolicyTree, all: Bits<W>) -> Option<(PolicyTree, f64, u64)> {
        let mut swaps = FxHashMap::default();
        let v = self.mended_cost(tree, tree.root(), all, 0, &mut swaps)?;
        if swaps.is_empty() {
            return None;
        }
        let mut tb = PolicyTree::builder();
        // Swaps below a swapped vertex are not reached: count those made.
        let mut made = 0;
        let root = self.mended_build(tree, tree.root(), all, 0, &swaps, &mut tb, &mut made);
        Some((tb.finish(root), v, made))
    }

    /// The mended cost of the subtree at vertex `v`, reached with the set
    /// `set` at position j; the vertices whose subtree the store's
    /// candidate replaces go into `swaps` (with the candidate's task).
    fn mended_cost(
        &mut self,
        tree: &PolicyTree,
        v: VertexId,
        set: Bits<W>,
        j: usize,
        swaps: &mut FxHashMap<VertexId, usize>,
    ) -> Option<f64> {
        let (task, pass, fail) = match *tree.get(v)? {
            Vertex::Leaf { .. } => {
                return (set.len() == 1).then(|| self.b.p[set.first()] * self.b.ret(j));
            }
            Vertex::Test { task, pass, fail } => (task, pass, fail),
        };
        if set.len() < 2 || task >= self.b.n {
            return None;
        }
        let (ps, fs, to) = self.children(&set, j, task);
        if ps.len() == 0 || fs.len() == 0 {
            return None;
        }
        let vp = self.mended_cost(tree, pass, ps, to, swaps)?;
        let vf = self.mended_cost(tree, fail, fs, to, swaps)?;
        let own = self.b.mass(&set) * self.b.cost(j, task) + (vp + vf);
        let proven = if let Some((value, t)) =
            self.b
                .closed_form(&set, set.len() as usize, j, self.sw.terminal)
        {
            Some((value, t as usize))
        } else {
            self.cheapest_exact(&set, j)
        };
        match proven {
            Some((value, t)) if t != task && value < own * (1.0 - MARGIN) => {
                swaps.insert(v, t);
                Some(value)
            }
            _ => Some(own),
        }
    }

    /// The cheapest candidate of (set, j) whose cost is exact, proven
    /// optimal or not: (P(F) t[j][i] + C(F, i), i).
    pub(crate) fn cheapest_exact(&self, set: &Bits<W>, j: usize) -> Option<(f64, usize)> {
        let r = self.memo.get(set)?;
        let mut best: Option<(f64, usize)> = None;
        for c in r.off as usize..r.off as usize + r.len as usize {
            let (known, exact) = self.known(set, j, c);
            if !exact {
                continue;
            }
            let i = (self.cand_task[c] & TASK) as usize;
            let v = r.mass * self.b.cost(j, i) + known;
            if best.is_none_or(|(bv, bi)| v < bv || (v == bv && i < bi)) {
                best = Some((v, i));
            }
        }
        best
    }

    /// The mended tree below vertex `v` (see [`Engine::mended_cost`]),
    /// counting the swaps made in `made`.
    #[allow(clippy::too_many_arguments)]
    fn mended_build(
        &mut self,
        tree: &PolicyTree,
        v: VertexId,
        set: Bits<W>,
        j: usize,
        swaps: &FxHashMap<VertexId, usize>,
        tb: &mut TreeBuilder,
        made: &mut u64,
    ) -> VertexId {
        if let Some(&t) = swaps.get(&v) {
            *made += 1;
            // Below the swap, each set's cheapest exact candidate.
            return self.build_with_choosing(set, j, t, tb, true);
        }
        match tree.get(v) {
            Some(&Vertex::Test { task, pass, fail }) => {
                let (ps, fs, to) = self.children(&set, j, task);
                let p = self.mended_build(tree, pass, ps, to, swaps, tb, made);
                let f = self.mended_build(tree, fail, fs, to, swaps, tb, made);
                tb.test(task, p, f)
            }
            // A leaf (mended_cost checked that its set is one fault).
            _ => tb.leaf(self.b.to_orig[set.first()]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bounds::Renumbered;
    use crate::ExactConfig;
    use diagseq_core::generator::{generate, GeneratorConfig};
    use diagseq_core::{evaluate, Instance};

    /// A valid but poor tree: at each vertex the splitting task of the
    /// largest index.
    fn last_task_tree(inst: &Instance) -> PolicyTree {
        fn below(inst: &Instance, faults: Vec<usize>, tb: &mut TreeBuilder) -> VertexId {
            if faults.len() == 1 {
                return tb.leaf(faults[0]);
            }
            let fails = |k: usize, t: usize| inst.faults()[k].signature[t];
            let t = (0..inst.n_tasks())
                .rev()
                .find(|&t| {
                    let f = faults.iter().filter(|&&k| fails(k, t)).count();
                    f > 0 && f < faults.len()
                })
                .expect("distinct signatures");
            let (f, p): (Vec<usize>, Vec<usize>) = faults.iter().partition(|&&k| fails(k, t));
            let pv = below(inst, p, tb);
            let fv = below(inst, f, tb);
            tb.test(t, pv, fv)
        }
        let mut tb = PolicyTree::builder();
        let root = below(inst, (0..inst.n_faults()).collect(), &mut tb);
        tb.finish(root)
    }

    #[test]
    fn the_mended_tree_is_priced_right_never_dearer_and_optimal_after_a_proof() {
        let (mut mended, mut cases) = (0, 0);
        for seed in 0..40u64 {
            for density in [0.1, 0.3] {
                let mut g = GeneratorConfig::new(8, 14, seed);
                g.fail_density = density;
                // Every fourth with two software tasks (they keep the
                // robot where it was).
                g.stationary = if seed % 4 == 3 { 2 } else { 0 };
                let inst = generate(&g, 1).unwrap();
                let b = Renumbered::<1>::new(&inst);
                let all = Bits::<1>::full(inst.n_faults());
                let cfg = ExactConfig::default();
                let mut full = Engine::<1>::new(&b, &cfg, std::time::Instant::now(), all);
                let opt = full.solve(all, 0, f64::INFINITY, 0).value();
                let heuristic = |o: diagseq_core::Outcome| o.tree.expect("a tree");
                let incumbents = [
                    last_task_tree(&inst),
                    heuristic(diagseq_search::epc(&inst)),
                    heuristic(diagseq_search::ls(&inst, Default::default())),
                    full.tree(all),
                ];
                for inc in &incumbents {
                    let inc_v = evaluate(&inst, inc).unwrap().expected_duration;
                    // A store from a search stopped below the optimum (part
                    // of it exact, the root not), then a proof's.
                    let mut eng = Engine::<1>::new(&b, &cfg, std::time::Instant::now(), all);
                    for budget in [opt * 0.97, f64::INFINITY] {
                        eng.solve(all, 0, budget, 0);
                        let Some((t, v, n)) = eng.splice(inc, all) else {
                            continue;
                        };
                        cases += 1;
                        assert!(n > 0);
                        assert_ne!(t, *inc, "seed {seed}: {n} swaps, the same tree");
                        let e = evaluate(&inst, &t).unwrap().expected_duration;
                        assert!(
                            (e - v).abs() <= 1e-9 * e,
                            "seed {seed}: claimed {v}, evaluated {e}"
                        );
                        assert!(
                            e < inc_v,
                            "seed {seed}: {e} not below the incumbent's {inc_v}"
                        );
                        assert!(
                            e >= opt * (1.0 - 1e-9),
                            "seed {seed}: {e} below the optimum {opt}"
                        );
                        if budget.is_infinite() {
                            // After a proof the root's exact candidate replaces all.
                            assert!((e - opt).abs() <= 1e-9 * opt, "seed {seed}: {e} vs {opt}");
                        } else {
                            mended += 1;
                        }
                    }
                }
            }
        }
        assert!(
            cases >= 250 && mended >= 100,
            "{cases} cases, {mended} from a partial store"
        );
    }

    #[test]
    fn the_traced_incumbent_falls_with_the_mending_and_stays_above_the_optimum() {
        let mut fell = 0;
        for index in 1..=6usize {
            let inst = generate(&GeneratorConfig::new(20, 40, 3), index).unwrap();
            let epc = diagseq_search::epc(&inst);
            let epc_v = epc.value.unwrap();
            // Raising from the first expansion: a trace point per root search.
            let cfg = ExactConfig {
                incumbent: epc.tree,
                raise_after: Some(std::time::Duration::ZERO),
                ..Default::default()
            };
            let (out, trace) = crate::solve_traced(&inst, &cfg);
            assert_eq!(out.status, diagseq_core::Status::Optimal);
            let opt = out.value.unwrap();
            let mut prev = f64::INFINITY;
            for p in &trace {
                let inc = p.incumbent.unwrap();
                assert!(inc <= prev, "instance {index}: the incumbent rose to {inc}");
                assert!(
                    inc >= opt * (1.0 - 1e-9),
                    "instance {index}: {inc} below {opt}"
                );
                assert!(
                    p.bound <= inc,
                    "instance {index}: bound {} above {inc}",
                    p.bound
                );
                prev = inc;
            }
            // Before the proof's last point, below EPC's tree and above
            // the optimum: a mended tree (no root candidate proven yet).
            let before_last = &trace[..trace.len() - 1];
            if before_last
                .iter()
                .any(|p| p.incumbent.unwrap() < epc_v * (1.0 - 1e-9))
            {
                fell += 1;
            }
        }
        assert!(
            fell >= 5,
            "{fell} of 6 traces fell below EPC's value before the end"
        );
    }

    #[test]
    fn a_search_stopped_by_its_memory_limit_returns_the_mended_local_search_tree() {
        let mut spliced = 0;
        // The CLI's `generate -n 50 -k 100 -s 1 -c 4`: 8 MiB stop each
        // search before its proof (16 MiB let seed 2 prove once the store
        // reserved its arenas and stopped doubling them). Seeds 1 and 4
        // are mended (3 before the Kraft relaxation: with it the search
        // visits other subtrees before the limit; 3 of seeds 1-8).
        for seed in 1..=4usize {
            let inst = generate(&GeneratorConfig::new(50, 100, 1), seed).unwrap();
            let ls = diagseq_search::ls(&inst, Default::default());
            let ls_v = ls.value.unwrap();
            let cfg = ExactConfig {
                incumbent: ls.tree,
                memory_limit_bytes: Some(8 << 20),
                ..Default::default()
            };
            let mut out = crate::solve(&inst, &cfg);
            assert_eq!(out.status, diagseq_core::Status::MemoryLimit, "seed {seed}");
            out.verify(&inst, 1e-9).unwrap();
            let v = out.value.unwrap();
            let n = out.stats["spliced_subtrees"];
            assert!(
                v <= ls_v * (1.0 + 1e-12),
                "seed {seed}: {v} above the local search's {ls_v}"
            );
            if n > 0.0 {
                assert!(v < ls_v, "seed {seed}: {n} swaps and no gain");
                spliced += 1;
            }
        }
        assert!(spliced >= 2, "{spliced} of 4 mended");
    }
}
