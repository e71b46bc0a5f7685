//! Rollout over the hybrid base heuristic, exact small subtrees of a
//! given tree, and the hybrid as local search's regeneration operator.

use super::{Hybrid, LEAF};
use crate::flat::{FailWords, Flat, Node};
use crate::insertion::Regenerate;
use diagseq_core::{FaultSet, PolicyTree, TreeBuilder, VertexId};

impl Hybrid<'_> {
    /// The rollout choice at (set, parent): the candidate with the
    /// cheapest one-step look-ahead over the base heuristic (ties to the
    /// lower index). The choice depends on (set, parent) alone, so it is
    /// remembered: kicks and starts rebuild the same sets many times.
    fn rollout_choice(&mut self, set: &FaultSet, parent: usize) -> Option<usize> {
        let key = (set.clone(), parent as u32, self.limit as u32);
        if let Some(&c) = self.choices.get(&key) {
            return (c != LEAF).then_some(c as usize);
        }
        let choice = self.look_ahead(set, parent);
        // Past the deadline the base heuristic skips its exact part: such a
        // choice is used once, not kept.
        if !self.late {
            self.choices.insert(key, choice.map_or(LEAF, |i| i as u32));
        }
        choice
    }

    /// The look-ahead of [`Hybrid::rollout_choice`], without the memo.
    fn look_ahead(&mut self, set: &FaultSet, parent: usize) -> Option<usize> {
        let mut best: Option<(f64, usize)> = None;
        let mass = self.inst.probability(set);
        for i in self.candidates(set, parent, |_| false) {
            if let Some((b, _)) = best {
                // No subtree beats the bound: the look-ahead cannot win.
                let (ps, fs) = self.inst.split(set, i);
                let q = self.inst.after(parent, i);
                let c = mass * self.inst.cost(parent, i);
                if c + self.lower(&ps, q) + self.lower(&fs, q) > b {
                    continue;
                }
            }
            let v = self.with_task(set, parent, i);
            if best.is_none_or(|b| v < b.0 || (v == b.0 && i < b.1)) {
                best = Some((v, i));
            }
        }
        best.map(|b| b.1)
    }

    /// The rollout subtree's cost and root task for (set, parent): rollout
    /// is sequentially consistent too, so it is memoised like the base.
    pub fn rollout_entry(&mut self, set: &FaultSet, parent: usize) -> (f64, u32) {
        if set.len() <= self.leaf_size.max(1) {
            return self.entry(set, parent);
        }
        let key = (set.clone(), parent as u32);
        if let Some(&e) = self.rmemo.get(&key) {
            return e;
        }
        let e = match self.rollout_choice(set, parent) {
            Some(i) => {
                let (ps, fs) = self.inst.split(set, i);
                let q = self.inst.after(parent, i);
                let c = self.inst.probability(set) * self.inst.cost(parent, i)
                    + self.rollout_entry(&ps, q).0
                    + self.rollout_entry(&fs, q).0;
                (c, i as u32)
            }
            None => (f64::INFINITY, LEAF),
        };
        self.rmemo.insert(key, e);
        e
    }

    /// Builds the rollout subtree for (set, parent).
    pub fn rollout_build(
        &mut self,
        set: &FaultSet,
        parent: usize,
        b: &mut TreeBuilder,
    ) -> VertexId {
        self.build_by(set, parent, b, Self::rollout_entry)
    }

    pub(crate) fn rollout_into(
        &mut self,
        set: &FaultSet,
        parent: usize,
        b: &mut TreeBuilder,
    ) -> Option<VertexId> {
        if set.len() <= self.leaf_size.max(1) {
            return Some(self.build(set, parent, b));
        }
        if self.late() {
            return None;
        }
        let i = self.rollout_choice(set, parent)?;
        let (ps, fs) = self.inst.split(set, i);
        let q = self.inst.after(parent, i);
        let p = self.rollout_into(&ps, q, b)?;
        let f = self.rollout_into(&fs, q, b)?;
        Some(b.test(i, p, f))
    }

    /// The rollout tree, or `None` when the deadline stopped it.
    pub fn rollout(&mut self) -> Option<PolicyTree> {
        let mut b = PolicyTree::builder();
        let root = self.rollout_into(&self.inst.all_faults(), 0, &mut b)?;
        Some(b.finish(root))
    }

    /// `tree` with every subtree of at most `leaf_size` faults replaced by
    /// the exact one where that is cheaper; `None` when nothing changed.
    pub fn exact_leaves(&mut self, tree: &PolicyTree) -> Option<PolicyTree> {
        let fw = FailWords::new(self.inst);
        let flat = Flat::new(self.inst, &fw, tree);
        let mut b = PolicyTree::builder();
        let mut changed = false;
        let root = self.leaves_into(&flat, 0, &mut b, &mut changed);
        changed.then(|| b.finish(root))
    }

    fn leaves_into(
        &mut self,
        flat: &Flat,
        v: usize,
        b: &mut TreeBuilder,
        changed: &mut bool,
    ) -> VertexId {
        match flat.node[v] {
            Node::Leaf(fault) => b.leaf(fault),
            Node::Test { task, pass, fail } => {
                let set = flat.fault_set(self.inst, v);
                if set.len() <= self.leaf_size && !self.late() {
                    let parent = flat.parent_pos[v];
                    let (best, _) = self.entry(&set, parent);
                    if best < flat.cost[v] * (1.0 - 1e-12) {
                        *changed = true;
                        return self.build(&set, parent, b);
                    }
                }
                let p = self.leaves_into(flat, pass, b, changed);
                let f = self.leaves_into(flat, fail, b, changed);
                b.test(task, p, f)
            }
        }
    }
}

impl Regenerate for Hybrid<'_> {
    fn cost(&mut self, set: &FaultSet, parent: usize) -> f64 {
        self.entry(set, parent).0
    }
    fn build(&mut self, set: &FaultSet, parent: usize, b: &mut TreeBuilder) -> VertexId {
        Hybrid::build(self, set, parent, b)
    }
    fn regen_tasks(&mut self, words: &[u64], width: usize, parent: usize) -> Option<Vec<bool>> {
        if self.regen_limit == 0 {
            return None;
        }
        let key = (FaultSet::from_words(width, words), parent as u32);
        if let Some(m) = self.masks.get(&key) {
            return Some(m.clone());
        }
        let mut mask = vec![false; self.inst.n_tasks()];
        let ranked = self
            .ranking
            .ranked(self.inst, &key.0, parent, self.regen_limit, |_| false);
        for i in ranked {
            mask[i] = true;
        }
        self.masks.insert(key, mask.clone());
        Some(mask)
    }
}

/// Insertion-with-regeneration by rollout (children built by rollout over
/// the base heuristic).
/// Sets of more than `.1` faults are regenerated by the base heuristic.
pub struct ByRollout<'h, 'a>(pub &'h mut Hybrid<'a>, pub usize);

impl Regenerate for ByRollout<'_, '_> {
    fn cost(&mut self, set: &FaultSet, parent: usize) -> f64 {
        if set.len() <= self.1 {
            self.0.rollout_entry(set, parent).0
        } else {
            self.0.entry(set, parent).0
        }
    }
    fn build(&mut self, set: &FaultSet, parent: usize, b: &mut TreeBuilder) -> VertexId {
        if set.len() <= self.1 {
            self.0.rollout_build(set, parent, b)
        } else {
            Hybrid::build(self.0, set, parent, b)
        }
    }
}
