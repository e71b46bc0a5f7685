//! The local search's engine: best-improvement hill climbing over the
//! insertion neighbourhood with incremental neighbour pricing.
//!
//! Every candidate (vertex v, task i, operator) is priced once and kept. An
//! insertion at v changes nothing outside v's subtree except the costs of
//! v's ancestors, so after it
//! - the candidates of v's new subtree are priced from scratch;
//! - the ancestors' *duplication* prices are recomputed (their subtrees
//!   changed), their regeneration prices are kept (they depend only on the
//!   vertex's set, parent and path, which did not change);
//! - every other vertex keeps its prices (its set, parent, path and subtree
//!   are the same; the pre-order shifts them by the change in size).
//!
//! Prices are computed with the same floating-point operations as the
//! straightforward search ([`crate::reference`]), deltas are taken against
//! the current subtree costs, and the scan order and tie rule are the same,
//! so both searches take the same moves and reach the same local optimum.

use crate::flat::{DupMemo, FailWords, Flat, Node};
use crate::insertion::{has_classes, insert, is_repose, Operator, Regenerate};
use crate::local::{Operators, SearchStats, RELATIVE_EPSILON};
use crate::stop::Stop;
use diagseq_core::{Instance, PolicyTree};

/// One priced neighbour family: task `task` inserted above a vertex, with
/// the value of v's subtree after duplication and after regeneration (NaN
/// for an operator that is switched off). When `task` re-poses the vertex
/// (another task of its class), `dup` is the re-pose's value and is
/// considered as [`Operator::Repose`] whatever the operators.
#[derive(Debug, Clone, Copy)]
struct Cand {
    task: usize,
    dup: f64,
    regen: f64,
    repose: bool,
}

struct Climber<'a, 'b, R: Regenerate> {
    inst: &'a Instance,
    ops: Operators,
    fw: FailWords,
    epc: &'b mut R,
    stop: Stop,
    /// Whether re-pose moves exist (some class has two or more tasks).
    classes: bool,
    /// Scratch of [`Climber::price`]: the tasks on the vertex's path and a
    /// child's pass and fail words (kept to spare an allocation per vertex).
    scratch: Scratch,
}

#[derive(Default)]
struct Scratch {
    on_path: Vec<bool>,
    pw: Vec<u64>,
    fw: Vec<u64>,
}

impl<R: Regenerate> Climber<'_, '_, R> {
    fn late(&self) -> bool {
        self.stop.now()
    }

    fn dup_value(&self, flat: &Flat, memo: &mut DupMemo, v: usize, i: usize, base: f64) -> f64 {
        let q = self.inst.after(flat.parent_pos[v], i);
        base + flat.dup_cost(self.inst, &self.fw, memo, v, i, false, q)
            + flat.dup_cost(self.inst, &self.fw, memo, v, i, true, q)
    }

    /// Whether inserting `i` above `v` re-poses v.
    fn repose(&self, flat: &Flat, v: usize, i: usize) -> bool {
        match flat.node[v] {
            Node::Test { task, .. } => self.classes && is_repose(self.inst, task, i),
            Node::Leaf(_) => false,
        }
    }

    /// Every neighbour of vertex `v`, priced into `out` (cleared first).
    fn price(&mut self, flat: &Flat, memo: &mut DupMemo, v: usize, out: &mut Vec<Cand>) {
        out.clear();
        if !matches!(flat.node[v], Node::Test { .. }) {
            return;
        }
        let inst = self.inst;
        let n = inst.n_tasks();
        let mut sc = std::mem::take(&mut self.scratch);
        flat.path_into(n, v, &mut sc.on_path);
        let k = inst.n_faults();
        let w = self.fw.w;
        sc.pw.resize(w, 0);
        sc.fw.resize(w, 0);
        let (pw, fw) = (&mut sc.pw[..w], &mut sc.fw[..w]);
        let regen_tasks = if self.ops.regeneration {
            self.epc.regen_tasks(flat.set(v), k, flat.parent_pos[v])
        } else {
            None
        };
        // A vertex's subtree of s vertices has (s + 1) / 2 leaves.
        let big = flat.size[v] >= 511;
        for (i, &on) in sc.on_path.iter().enumerate() {
            if on || !flat.splits(&self.fw, v, i) {
                continue;
            }
            // Past the deadline the list stays incomplete: the climb stops
            // before reading it. At thousands of faults one task's
            // regeneration prices two EPC trees of thousands of faults
            // (60x4096: 0.6 s past a 5 s limit before this check); the
            // clock is read on vertices of 256 faults or more only.
            if big && self.late() {
                break;
            }
            let base = flat.mass[v] * inst.cost(flat.parent_pos[v], i);
            let repose = self.repose(flat, v, i);
            let dup = if self.ops.duplication || repose {
                self.dup_value(flat, memo, v, i, base)
            } else {
                f64::NAN
            };
            let regen = if self.ops.regeneration && regen_tasks.as_ref().is_none_or(|m| m[i]) {
                let (set, fail) = (flat.set(v), self.fw.of(i));
                for j in 0..w {
                    pw[j] = set[j] & !fail[j];
                    fw[j] = set[j] & fail[j];
                }
                let q = inst.after(flat.parent_pos[v], i);
                base + self.epc.cost_words(pw, k, q) + self.epc.cost_words(fw, k, q)
            } else {
                f64::NAN
            };
            out.push(Cand {
                task: i,
                dup,
                regen,
                repose,
            });
        }
        self.scratch = sc;
    }

    /// The best neighbour in scan order: (delta, vertex, task, operator).
    fn best(
        &self,
        flat: &Flat,
        cands: &[Vec<Cand>],
        stats: &mut SearchStats,
    ) -> Option<(f64, usize, usize, Operator)> {
        let mut best: Option<(f64, usize, usize, Operator)> = None;
        for (v, list) in cands.iter().enumerate() {
            let cost = flat.cost[v];
            for c in list {
                let mut consider = |value: f64, op: Operator| {
                    stats.neighbours += 1;
                    let delta = value - cost;
                    if best.as_ref().is_none_or(|b| delta < b.0) {
                        best = Some((delta, v, c.task, op));
                    }
                };
                if c.repose {
                    consider(c.dup, Operator::Repose);
                } else if self.ops.duplication {
                    consider(c.dup, Operator::Duplication);
                }
                if self.ops.regeneration {
                    consider(c.regen, Operator::Regeneration);
                }
            }
        }
        best
    }
}

/// The incumbent with its flattened form and every neighbour's price.
struct State {
    tree: PolicyTree,
    flat: Flat,
    cands: Vec<Vec<Cand>>,
    memo: DupMemo,
}

impl<R: Regenerate> Climber<'_, '_, R> {
    /// Prices every vertex of `tree`; when the deadline passes first, the
    /// tree and its value (the flat tree's, so that a stop at thousands of
    /// faults does not build it again: 0.2 s at 37,881 hypotheses).
    fn start(&mut self, tree: PolicyTree) -> Result<State, (PolicyTree, f64)> {
        let flat = Flat::new(self.inst, &self.fw, &tree);
        let mut cands: Vec<Vec<Cand>> = (0..flat.len()).map(|_| Vec::new()).collect();
        let mut memo = DupMemo((0..flat.len()).map(|_| Vec::new()).collect());
        // Children first, so that their walks are in the memo for the parents.
        for v in (0..flat.len()).rev() {
            if self.late() {
                return Err((tree, flat.cost[0]));
            }
            self.price(&flat, &mut memo, v, &mut cands[v]);
        }
        Ok(State {
            tree,
            flat,
            cands,
            memo,
        })
    }

    /// Applies the move (v, i, op) and re-prices what it changed; false when
    /// the deadline stopped the re-pricing (the state's tree is then the new
    /// tree, its prices incomplete).
    fn apply(&mut self, st: &mut State, v: usize, i: usize, op: Operator) -> bool {
        let tree = insert(self.inst, &st.tree, st.flat.id[v], i, op, self.epc);
        self.replace(st, v, tree)
    }

    /// Makes `tree`, which is the state's tree with the subtree at vertex
    /// `v` (pre-order index) replaced, the state's tree and re-prices what
    /// changed (see [`Climber::apply`]).
    fn replace(&mut self, st: &mut State, v: usize, tree: PolicyTree) -> bool {
        let inst = self.inst;
        st.tree = tree;
        let old_size = st.flat.size[v];
        st.flat.refill(inst, &self.fw, &st.tree);
        let flat = &st.flat;
        let new_size = flat.size[v];
        // v's subtree now has new_size vertices: the slots of the old one
        // are reused (cleared: no prices, no walks), more added or the
        // surplus dropped.
        resize_range(&mut st.cands, v, old_size, new_size);
        resize_range(&mut st.memo.0, v, old_size, new_size);
        for u in (v..v + new_size).rev() {
            st.memo.0[u].clear();
        }
        for u in (v..v + new_size).rev() {
            if self.late() {
                return false;
            }
            self.price(flat, &mut st.memo, u, &mut st.cands[u]);
        }
        // The ancestors' subtrees changed: forget their walks, re-price.
        let mut u = flat.up[v];
        while u != usize::MAX {
            st.memo.0[u].clear();
            u = flat.up[u];
        }
        if self.ops.duplication || self.classes {
            let mut u = flat.up[v];
            while u != usize::MAX {
                for k in 0..st.cands[u].len() {
                    let Cand {
                        task: i, repose, ..
                    } = st.cands[u][k];
                    if !(self.ops.duplication || repose) {
                        continue;
                    }
                    let base = flat.mass[u] * inst.cost(flat.parent_pos[u], i);
                    st.cands[u][k].dup = self.dup_value(flat, &mut st.memo, u, i, base);
                }
                u = flat.up[u];
            }
        }
        true
    }
}

/// Makes `list[v..v + old]` `new` long, keeping the first `min(old, new)`
/// entries in place (their buffers are reused) and inserting empty ones or
/// dropping the rest after them.
fn resize_range<T>(list: &mut Vec<Vec<T>>, v: usize, old: usize, new: usize) {
    if new > old {
        let at = v + old;
        list.splice(at..at, (old..new).map(|_| Vec::new()));
    } else {
        list.drain(v + new..v + old);
    }
}

/// What [`climb`] returns: the tree, its value, the counters, and whether
/// the deadline stopped the search before a local optimum.
pub struct Climbed {
    pub tree: PolicyTree,
    pub value: f64,
    pub stats: SearchStats,
    pub stopped: bool,
}

/// Improves `start` until a local optimum or `stop` (a deadline or an
/// interrupt), whichever first.
/// Regenerated children come from `epc` (the paper's EPC, or any other
/// [`Regenerate`]).
pub fn climb<R: Regenerate>(
    inst: &Instance,
    start: PolicyTree,
    ops: Operators,
    epc: &mut R,
    stop: impl Into<Stop>,
) -> Climbed {
    climb_from(inst, Start::Tree(start), ops, epc, stop.into(), false).0
}

/// A local optimum with every neighbour's price, to climb again from after
/// one subtree is replaced ([`climb_from`] with [`Start::Replaced`]).
pub(crate) struct Priced(State);

/// Where [`climb_from`] starts.
pub(crate) enum Start<'p> {
    /// A tree, every vertex priced from scratch.
    Tree(PolicyTree),
    /// `tree`, which is the priced tree with the subtree at pre-order
    /// vertex `v` replaced: only that subtree and its ancestors are priced
    /// again. The climb is the same as from [`Start::Tree`] (the prices
    /// are equal to the bit), only cheaper.
    Replaced {
        priced: &'p Priced,
        v: usize,
        tree: PolicyTree,
    },
}

/// [`climb`] from `start`; with `keep`, also returns the final prices when
/// the climb reached a local optimum.
pub(crate) fn climb_from<R: Regenerate>(
    inst: &Instance,
    start: Start<'_>,
    ops: Operators,
    epc: &mut R,
    stop: Stop,
    keep: bool,
) -> (Climbed, Option<Priced>) {
    let mut c = Climber {
        inst,
        ops,
        fw: FailWords::new(inst),
        epc,
        stop,
        classes: has_classes(inst),
        scratch: Scratch::default(),
    };
    let mut stats = SearchStats::default();
    let started = match start {
        Start::Tree(tree) => c.start(tree),
        Start::Replaced { priced, v, tree } => {
            let base = &priced.0;
            let mut st = State {
                tree: base.tree.clone(),
                flat: Flat::new(inst, &c.fw, &base.tree),
                cands: base.cands.clone(),
                memo: DupMemo(base.memo.0.clone()),
            };
            if c.replace(&mut st, v, tree) {
                Ok(st)
            } else {
                // `replace` refilled the flat tree for the new tree first.
                Err((st.tree, st.flat.cost[0]))
            }
        }
    };
    let mut st = match started {
        Ok(st) => st,
        Err((tree, value)) => {
            let stopped = Climbed {
                tree,
                value,
                stats,
                stopped: true,
            };
            return (stopped, None);
        }
    };
    loop {
        let total = st.flat.cost[0];
        let late = c.late();
        let best = if late {
            None
        } else {
            c.best(&st.flat, &st.cands, &mut stats)
        };
        match best {
            Some((delta, v, i, op))
                if delta < -RELATIVE_EPSILON * total.abs().max(f64::MIN_POSITIVE) =>
            {
                stats.iterations += 1;
                match op {
                    Operator::Duplication => stats.improvements_duplication += 1,
                    Operator::Regeneration => stats.improvements_regeneration += 1,
                    Operator::Repose => stats.improvements_repose += 1,
                }
                if !c.apply(&mut st, v, i, op) {
                    let stopped = Climbed {
                        value: st.flat.cost[0],
                        tree: st.tree,
                        stats,
                        stopped: true,
                    };
                    return (stopped, None);
                }
            }
            _ if keep && !late => {
                let done = Climbed {
                    tree: st.tree.clone(),
                    value: total,
                    stats,
                    stopped: false,
                };
                return (done, Some(Priced(st)));
            }
            _ => {
                let done = Climbed {
                    tree: st.tree,
                    value: total,
                    stats,
                    stopped: late,
                };
                return (done, None);
            }
        }
    }
}

/// The integration tests' small instances with poses and stationary tasks.
#[cfg(test)]
#[path = "../tests/common/mod.rs"]
mod common;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::epc::Epc;
    use crate::insertion::{candidates, restricted_cost, vertex_infos, Candidate};
    use diagseq_core::generator::{generate, GeneratorConfig};
    use diagseq_core::Vertex;
    use std::time::Instant;

    /// The price list of every vertex, computed from scratch on the tree
    /// (the straightforward search's pricing).
    fn full_prices(inst: &Instance, tree: &PolicyTree, epc: &mut Epc<'_>) -> Vec<Vec<Cand>> {
        let mut out = Vec::new();
        for info in vertex_infos(inst, tree) {
            let mut list = Vec::new();
            if matches!(tree.get(info.id), Some(Vertex::Test { .. })) {
                for Candidate {
                    task: i,
                    ps,
                    fs,
                    base,
                    q,
                } in candidates(inst, &info)
                {
                    let dup = base
                        + restricted_cost(inst, tree, info.id, &ps, q)
                        + restricted_cost(inst, tree, info.id, &fs, q);
                    let regen = base + epc.cost(&ps, q) + epc.cost(&fs, q);
                    let repose = match tree.get(info.id) {
                        Some(&Vertex::Test { task, .. }) => {
                            has_classes(inst) && is_repose(inst, task, i)
                        }
                        _ => false,
                    };
                    list.push(Cand {
                        task: i,
                        dup,
                        regen,
                        repose,
                    });
                }
            }
            out.push(list);
        }
        out
    }

    #[test]
    fn incremental_prices_equal_full_re_evaluation_after_random_moves() {
        // 30x150 uses the word-vector sets beyond 128 faults.
        for (n, k, seed) in [(6, 12, 1), (12, 30, 2), (20, 60, 3), (30, 150, 4)] {
            random_moves(
                &generate(&GeneratorConfig::new(n, k, seed), 1).unwrap(),
                seed,
            );
        }
    }

    #[test]
    fn incremental_prices_equal_full_re_evaluation_with_poses_and_stationary_tasks() {
        use super::common::{compiled, user_data};
        for (n, st, poses, k, seed) in [(6, 2, 3, 14, 1), (8, 2, 3, 24, 2), (10, 3, 2, 40, 3)] {
            let inst = compiled(&user_data(n, st, poses, k, seed));
            assert!(
                has_classes(&inst) && inst.has_stationary(),
                "{:?} {:?}",
                inst.tasks(),
                inst.stationary()
            );
            random_moves(&inst, seed);
        }
    }

    /// Applies 12 random moves and compares every price with the full
    /// re-evaluation after each.
    fn random_moves(inst: &Instance, seed: u64) {
        let (n, k) = (inst.n_tasks(), inst.n_faults());
        let inst = inst.clone();
        {
            let mut epc = Epc::new(&inst);
            let (t0, _) = epc.tree();
            let mut c = Climber {
                inst: &inst,
                ops: Operators::default(),
                fw: FailWords::new(&inst),
                epc: &mut epc,
                stop: Stop::default(),
                classes: has_classes(&inst),
                scratch: Scratch::default(),
            };
            let Ok(mut st) = c.start(t0) else {
                panic!("no deadline")
            };
            let mut r = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
            for _ in 0..12 {
                r ^= r << 13;
                r ^= r >> 7;
                r ^= r << 17;
                let moves: Vec<(usize, usize, bool)> = (st.cands.iter().enumerate())
                    .flat_map(|(v, l)| l.iter().map(move |c| (v, c.task, c.repose)))
                    .collect();
                let (v, i, repose) = moves[(r % moves.len() as u64) as usize];
                let op = if repose {
                    Operator::Repose
                } else if r & (1 << 40) == 0 {
                    Operator::Duplication
                } else {
                    Operator::Regeneration
                };
                assert!(c.apply(&mut st, v, i, op));
                let full = full_prices(&inst, &st.tree, c.epc);
                let infos = vertex_infos(&inst, &st.tree);
                assert_eq!(full.len(), st.cands.len(), "{n}x{k}");
                for (u, (a, b)) in full.iter().zip(&st.cands).enumerate() {
                    assert_eq!(infos[u].cost.to_bits(), st.flat.cost[u].to_bits());
                    assert_eq!(a.len(), b.len(), "{n}x{k} vertex {u}");
                    for (x, y) in a.iter().zip(b) {
                        assert_eq!((x.task, x.repose), (y.task, y.repose));
                        assert_eq!(x.dup.to_bits(), y.dup.to_bits(), "{n}x{k} dup {u}");
                        assert_eq!(x.regen.to_bits(), y.regen.to_bits(), "{n}x{k} regen {u}");
                    }
                }
            }
        }
    }

    #[test]
    fn a_climb_from_the_prices_of_a_replaced_subtree_equals_one_from_scratch() {
        // The kicks' shortcut: same moves, same optimum, to the bit.
        for (n, k, seed) in [(12, 24, 1), (20, 40, 2), (30, 150, 3)] {
            let inst = generate(&GeneratorConfig::new(n, k, seed), 1).unwrap();
            let mut epc = Epc::new(&inst);
            let (t0, _) = epc.tree();
            let ops = Operators::default();
            let stop = Stop::default;
            let (opt, priced) = climb_from(&inst, Start::Tree(t0), ops, &mut epc, stop(), true);
            let priced = priced.expect("no deadline: a local optimum");
            let fw = FailWords::new(&inst);
            let flat = Flat::new(&inst, &fw, &opt.tree);
            let mut kicked = 0;
            for v in (0..flat.len()).filter(|&v| matches!(flat.node[v], Node::Test { .. })) {
                // Another task at v, EPC below: a subtree the climb did not make.
                let on_path = flat.path(n, v);
                let Node::Test { task: now, .. } = flat.node[v] else {
                    continue;
                };
                let Some(i) = (0..n).find(|&i| !on_path[i] && i != now && flat.splits(&fw, v, i))
                else {
                    continue;
                };
                let tree = insert(
                    &inst,
                    &opt.tree,
                    flat.id[v],
                    i,
                    Operator::Regeneration,
                    &mut epc,
                );
                let replaced = Start::Replaced {
                    priced: &priced,
                    v,
                    tree: tree.clone(),
                };
                let (a, _) = climb_from(&inst, replaced, ops, &mut epc, stop(), false);
                let (b, _) = climb_from(&inst, Start::Tree(tree), ops, &mut epc, stop(), false);
                assert_eq!(a.tree.canonical(), b.tree.canonical(), "{n}x{k} v {v}");
                assert_eq!(a.value.to_bits(), b.value.to_bits(), "{n}x{k} v {v}");
                assert_eq!(a.stats.iterations, b.stats.iterations);
                kicked += 1;
            }
            assert!(kicked > 3, "{n}x{k}: {kicked} vertices kicked");
        }
    }

    #[test]
    fn resize_range_keeps_the_slots_before_and_after_the_range() {
        let list = || (0..6).map(|x| vec![x]).collect::<Vec<Vec<i32>>>();
        // Grow the range 2..4 to 4 slots: two empty ones after the kept two.
        let mut grown = list();
        resize_range(&mut grown, 2, 2, 4);
        assert_eq!(
            grown,
            vec![
                vec![0],
                vec![1],
                vec![2],
                vec![3],
                vec![],
                vec![],
                vec![4],
                vec![5]
            ]
        );
        // Shrink the range 1..5 to 1 slot.
        let mut shrunk = list();
        resize_range(&mut shrunk, 1, 4, 1);
        assert_eq!(shrunk, vec![vec![0], vec![1], vec![5]]);
        let mut same = list();
        resize_range(&mut same, 3, 2, 2);
        assert_eq!(same, list());
    }

    #[test]
    fn a_refilled_flat_tree_equals_a_new_one() {
        let inst = generate(&GeneratorConfig::new(12, 30, 3), 1).unwrap();
        let fw = FailWords::new(&inst);
        let mut epc = Epc::new(&inst);
        let (t0, _) = epc.tree();
        let c = climb(&inst, t0.clone(), Operators::default(), &mut epc, None);
        assert!(c.stats.iterations > 0, "the climb moved");
        let mut flat = Flat::new(&inst, &fw, &t0);
        flat.refill(&inst, &fw, &c.tree);
        let fresh = Flat::new(&inst, &fw, &c.tree);
        assert_eq!(flat.len(), fresh.len());
        assert_eq!(flat.id, fresh.id);
        assert_eq!(flat.node, fresh.node);
        assert_eq!(flat.sets, fresh.sets);
        assert_eq!(flat.parent_pos, fresh.parent_pos);
        assert_eq!((&flat.up, &flat.size), (&fresh.up, &fresh.size));
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&flat.mass), bits(&fresh.mass));
        assert_eq!(bits(&flat.cost), bits(&fresh.cost));
        assert_eq!(fresh.cost[0].to_bits(), c.value.to_bits());
    }

    #[test]
    fn a_passed_deadline_returns_the_start_tree_as_time_limited() {
        let inst = generate(&GeneratorConfig::new(20, 40, 5), 1).unwrap();
        let mut epc = Epc::new(&inst);
        let (t0, v0) = epc.tree();
        let c = climb(
            &inst,
            t0.clone(),
            Operators::default(),
            &mut epc,
            Some(Instant::now()),
        );
        assert!(c.stopped);
        assert_eq!(c.tree, t0);
        assert_eq!(c.value, v0);
    }
}
