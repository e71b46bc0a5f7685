//! Admissible lower bounds on a subtree's cost for the exact part of the
//! hybrid base heuristic ([`crate::hybrid`]), priced through the position
//! API (poses and stationary tasks included).
//!
//! A subtree for a set F of two or more faults below position j makes a
//! first move from j (at least `min_move[j]`: any task but the one at j,
//! which is on the path), then each fault k takes `len_k - 1` more moves of
//! at least `c_min` (the least move between any position and a task not
//! at it) and returns home (at least `min_return`, or 0 when a robot at
//! home may run only stationary tasks). The leaf depths of a binary tree
//! satisfy `sum p_k len_k >= L(F)`, the Huffman cost of F's priors, so
//!
//! `cost >= P(F) (min_move[j] + min_return) + c_min (L(F) - P(F))`.

use diagseq_core::{FaultSet, Instance};

/// The bounds' constants for one instance.
pub struct Bounds {
    /// The least return home from a robot position.
    min_return: f64,
    /// Whether some task is stationary.
    stationary: bool,
    /// The least move from each position to a task not at it (NaN until
    /// first needed).
    min_move: Vec<f64>,
    /// The least move between any position and a task not at it (NaN
    /// until first needed).
    c_min: f64,
    /// Scratch for the Huffman cost.
    buf: Vec<f64>,
}

impl Bounds {
    /// The constants of `inst` (the per-position ones are made on use).
    pub fn new(inst: &Instance) -> Bounds {
        let min_return = (1..inst.n_positions())
            .map(|p| inst.return_cost(p))
            .fold(f64::INFINITY, f64::min);
        Bounds {
            min_return: if min_return.is_finite() {
                min_return
            } else {
                0.0
            },
            stationary: (0..inst.n_tasks()).any(|i| inst.position_of(i).is_none()),
            min_move: vec![f64::NAN; inst.n_positions()],
            c_min: f64::NAN,
            buf: Vec::new(),
        }
    }

    /// The least return home of any fault below a vertex whose parent is at
    /// `parent`: from home only stationary tasks keep the robot there.
    #[inline]
    pub fn min_return_from(&self, parent: usize) -> f64 {
        if parent == 0 && self.stationary {
            0.0
        } else {
            self.min_return
        }
    }

    /// The least move from `parent` to a task not at it.
    pub fn min_move(&mut self, inst: &Instance, parent: usize) -> f64 {
        if self.min_move[parent].is_nan() {
            self.min_move[parent] = (0..inst.n_tasks())
                .filter(|&i| inst.position_of(i) != Some(parent))
                .map(|i| inst.cost(parent, i))
                .fold(f64::INFINITY, f64::min);
        }
        self.min_move[parent]
    }

    /// The least move between any position and a task not at it.
    pub fn c_min(&mut self, inst: &Instance) -> f64 {
        if self.c_min.is_nan() {
            let m = (0..inst.n_positions())
                .map(|p| self.min_move(inst, p))
                .fold(f64::INFINITY, f64::min);
            self.c_min = if m.is_finite() { m.max(0.0) } else { 0.0 };
        }
        self.c_min
    }

    /// `c_min (L(F) - P(F))`: what the moves after the first add at least,
    /// for a set of two or more faults of mass `mass`.
    pub fn extra_moves(&mut self, inst: &Instance, set: &FaultSet, mass: f64) -> f64 {
        let c = self.c_min(inst);
        // Two faults: one move each, nothing beyond the first.
        if c <= 0.0 || set.len() <= 2 {
            return 0.0;
        }
        let p = inst.probabilities();
        self.buf.clear();
        self.buf.extend(set.iter().map(|k| p[k]));
        c * (huffman(&mut self.buf) - mass).max(0.0)
    }

    /// A lower bound on any subtree for (set, parent) of two or more faults
    /// (see the module docs).
    pub fn lower(&mut self, inst: &Instance, set: &FaultSet, parent: usize) -> f64 {
        let mass = inst.probability(set);
        mass * (self.min_move(inst, parent) + self.min_return_from(parent))
            + self.extra_moves(inst, set, mass)
    }
}

/// The Huffman cost `min sum p_k len_k` over binary trees with these leaf
/// weights (the sum of the merged weights); `w` is used as scratch.
pub fn huffman(w: &mut [f64]) -> f64 {
    if w.len() < 2 {
        return 0.0;
    }
    w.sort_by(f64::total_cmp);
    // Two queues: the sorted leaves and the merged nodes (made in
    // ascending order).
    let mut merged: Vec<f64> = Vec::with_capacity(w.len());
    let (mut i, mut j, mut total) = (0, 0, 0.0);
    let take = |i: &mut usize, j: &mut usize, merged: &Vec<f64>| -> f64 {
        if *i < w.len() && (*j >= merged.len() || w[*i] <= merged[*j]) {
            *i += 1;
            w[*i - 1]
        } else {
            *j += 1;
            merged[*j - 1]
        }
    };
    for _ in 1..w.len() {
        let a = take(&mut i, &mut j, &merged);
        let b = take(&mut i, &mut j, &merged);
        total += a + b;
        merged.push(a + b);
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn huffman_cost_of_known_codes() {
        // Dyadic weights: lengths 1, 2, 3, 3.
        let mut w = vec![0.125, 0.5, 0.25, 0.125];
        assert!((huffman(&mut w) - 1.75).abs() < 1e-15);
        // Four equal weights: every length 2.
        let mut w = vec![0.25; 4];
        assert!((huffman(&mut w) - 2.0).abs() < 1e-15);
        assert_eq!(huffman(&mut [0.7]), 0.0);
    }
}
