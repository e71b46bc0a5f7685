//! The scenario model and policy trees: a tree's full assignment (the MIP
//! start) and the tree merged from a solution's scenario paths.

use super::ScenarioModel;
use diagseq_core::{FaultSet, Instance, PolicyTree, TreeBuilder, VertexId};

impl ScenarioModel {
    /// The full assignment of every column for a tree.
    pub(crate) fn encode(&self, inst: &Instance, tree: &PolicyTree) -> Vec<f64> {
        let (k, rr) = (self.k, self.r);
        let paths = tree.paths(k);
        let mut s = vec![0.0; self.n_cols];
        for (a, path) in paths.iter().enumerate() {
            for (r, &i) in path.iter().enumerate().take(rr) {
                s[self.xi(a, i, r)] = 1.0;
                if r + 1 < path.len() && r + 1 < rr {
                    s[self.yi(a, i, path[r + 1], r)] = 1.0;
                } else {
                    s[self.ei(a, i, r)] = 1.0;
                }
            }
        }
        for (q, (a, b)) in self.pairs().enumerate() {
            let sa = &inst.faults()[a].signature;
            let sb = &inst.faults()[b].signature;
            // Position of the task that tells a and b apart on a's path.
            let split = paths[a].iter().position(|&i| sa[i] != sb[i]).unwrap_or(rr);
            for r in 1..rr {
                s[self.ui(q, r)] = if r <= split { 1.0 } else { 0.0 };
            }
        }
        s
    }

    /// Merges the scenario paths by common prefix into a tree; tasks that do
    /// not split the faults still possible are skipped.
    pub(crate) fn extract(
        &self,
        inst: &Instance,
        cols: &[f64],
    ) -> Result<PolicyTree, crate::MilpError> {
        let paths: Vec<Vec<usize>> = (0..self.k)
            .map(|a| {
                (0..self.r)
                    .map_while(|r| (0..self.n).find(|&i| cols[self.xi(a, i, r)] > 0.5))
                    .collect()
            })
            .collect();
        fn go(
            inst: &Instance,
            paths: &[Vec<usize>],
            set: &FaultSet,
            r: usize,
            b: &mut TreeBuilder,
        ) -> Result<VertexId, crate::MilpError> {
            if set.len() == 1 {
                return Ok(b.leaf(set.first().unwrap_or(0)));
            }
            let lead = set.first().unwrap_or(0);
            let Some(&i) = paths[lead].get(r) else {
                return Err(crate::MilpError::Extraction(format!(
                    "scenario {} ends with faults {:?} still possible",
                    inst.faults()[lead].name,
                    inst.fault_names(set)
                )));
            };
            if !inst.splits(set, i) {
                return go(inst, paths, set, r + 1, b);
            }
            let (ps, fs) = inst.split(set, i);
            let p = go(inst, paths, &ps, r + 1, b)?;
            let f = go(inst, paths, &fs, r + 1, b)?;
            Ok(b.test(i, p, f))
        }
        let mut b = PolicyTree::builder();
        let root = go(inst, &paths, &inst.all_faults(), 0, &mut b)?;
        Ok(b.finish(root))
    }
}
