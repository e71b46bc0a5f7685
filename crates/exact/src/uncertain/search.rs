//! The memoised depth-first branch and bound over observation states.
//!
//! A state is the set of observed (task, outcome) pairs, as two bitmasks
//! (`used`: the tasks executed; `fails`: those of them that failed), and the
//! robot's position. The joint masses are a function of the observations
//! (outcomes are independent given the fault), so the store keys on
//! `(used, fails, pos)` and the masses travel down the recursion.
//!
//! `solve(s, budget)` answers "is V(s) < budget, and if so what is it?" with
//! either the exact value or a lower bound >= budget, as the deterministic
//! engine does. The store keeps, per state, what is known of Vc (the best
//! tree that executes a task first): its exact value and task, or a lower
//! bound. The stop-now value is computed, never stored: V = min(stop, Vc).

use super::model::{live, Model};
use crate::Switches;
use diagseq_core::{Control, Progress, PROGRESS_INTERVAL};
use rustc_hash::FxHashMap;
use std::time::Instant;

/// No task: Vc is a lower bound only.
pub(crate) const NONE: u16 = u16::MAX;

/// A state's key: executed tasks, failed tasks among them, position.
pub(crate) type Key = (u64, u64, u32);

/// What is known of a state's Vc.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Entry {
    /// Exact Vc when `task != NONE`, else a lower bound of it.
    pub vc: f64,
    pub task: u16,
}

/// Bytes of one stored state (key, entry, control byte, 8/7 load factor).
pub(crate) fn entry_bytes() -> f64 {
    (std::mem::size_of::<(Key, Entry)>() + 1) as f64 * 8.0 / 7.0
}

/// Why a search stopped early.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Abort {
    Time,
    Memory,
    Interrupt,
}

/// The search's counters.
#[derive(Debug, Clone, Default)]
pub(crate) struct Counters {
    pub expanded: u64,
    pub memo_hits: u64,
    pub bound_prunes: u64,
    pub candidate_prunes: u64,
    pub stops: u64,
}

/// One candidate of a state: its task, first-move cost and child bounds.
#[derive(Clone, Copy)]
struct Cand {
    lb: f64,
    task: usize,
    base: f64,
    lf: f64,
}

pub(crate) struct Search<'a> {
    pub m: &'a Model<'a>,
    pub sw: Switches,
    pub memo: FxHashMap<Key, Entry>,
    pub counters: Counters,
    pub abort: Option<Abort>,
    control: Control,
    max_bytes: f64,
    start: Instant,
    next_report: Instant,
    /// The incumbent's objective, for progress lines.
    pub incumbent_value: Option<f64>,
}

impl<'a> Search<'a> {
    pub fn new(m: &'a Model<'a>, sw: Switches, control: Control, max_bytes: Option<u64>) -> Self {
        Search {
            m,
            sw,
            memo: FxHashMap::default(),
            counters: Counters::default(),
            abort: None,
            control,
            max_bytes: max_bytes.map_or(f64::INFINITY, |b| b as f64),
            start: Instant::now(),
            next_report: Instant::now() + PROGRESS_INTERVAL,
            incumbent_value: None,
        }
    }

    /// Bytes held by the store (allocated capacity).
    pub fn store_bytes(&self) -> f64 {
        self.memo.capacity() as f64 * entry_bytes()
    }

    fn check_limits(&mut self) -> bool {
        if self.abort.is_some() {
            return true;
        }
        if self.counters.expanded.is_multiple_of(256) {
            if self.control.interrupted() {
                self.abort = Some(Abort::Interrupt);
            } else if self.control.past_deadline() {
                self.abort = Some(Abort::Time);
            } else if self.control.progress.is_some() && Instant::now() >= self.next_report {
                let now = Instant::now();
                self.next_report = now + PROGRESS_INTERVAL;
                self.control.report(&Progress {
                    elapsed: now - self.start,
                    incumbent: self.incumbent_value,
                    states: Some(self.memo.len() as u64),
                    store_bytes: Some(self.store_bytes() as u64),
                    ..Progress::default()
                });
            }
        }
        self.abort.is_some()
    }

    /// Stores `e` for `key`, unless the memory limit forbids the growth.
    fn store(&mut self, key: Key, e: Entry) {
        if !self.sw.cache && e.task == NONE {
            return;
        }
        if self.memo.len() >= self.memo.capacity() && !self.memo.contains_key(&key) {
            let grown = (self.memo.capacity().max(3) * 3) as f64 * entry_bytes();
            if grown > self.max_bytes {
                self.abort = Some(Abort::Memory);
                return;
            }
        }
        self.memo.insert(key, e);
    }

    /// A lower bound of V at a child state given only its mass, largest
    /// mass and position (the child bound of the model docs).
    fn child_bound(&self, mass: f64, max: f64, pos: usize, used: u64) -> f64 {
        let stop = mass * self.m.inst.return_cost(pos) + self.m.c * (mass - max);
        if !self.sw.move_bound {
            return 0.0;
        }
        stop.min(mass * self.m.cheapest_move(pos, used))
    }

    /// The candidates of a state (unused tasks with both outcomes possible,
    /// informative ones under the triangle inequality), with their bounds.
    fn candidates(&self, m: &[f64], mass: f64, used: u64, pos: usize, floor: f64) -> Vec<Cand> {
        let mut out = Vec::new();
        for i in 0..self.m.n {
            if used & (1 << i) != 0 {
                continue;
            }
            let s = self.m.split(m, i);
            if s.fail_mass <= 0.0 || s.pass_mass <= 0.0 {
                continue;
            }
            if self.sw.terminal && self.m.metric && !s.informative {
                continue;
            }
            let base = mass * self.m.inst.cost(pos, i);
            let to = self.m.inst.after(pos, i);
            let u2 = self.m.use_task(used, i);
            let lp = self.child_bound(s.pass_mass, s.pass_max, to, u2);
            let lf = self.child_bound(s.fail_mass, s.fail_max, to, u2);
            let mut lb = base + lp + lf;
            if self.sw.move_bound {
                lb = lb.max(mass * self.m.move_of(pos, i) + floor);
            }
            out.push(Cand {
                lb,
                task: i,
                base,
                lf,
            });
        }
        out
    }

    /// V(s) if below `budget` (exact, true), else a lower bound >= budget.
    pub fn solve(
        &mut self,
        m: &[f64],
        used: u64,
        fails: u64,
        pos: usize,
        budget: f64,
    ) -> (f64, bool) {
        let (stop, _) = self.m.stop(m, pos);
        if live(m) <= 1 && self.m.metric {
            // One fault left: nothing to learn, and under the triangle
            // inequality every task only costs (without it a task may be a
            // shortcut home, so the search goes on).
            self.counters.stops += 1;
            return (stop, stop < budget);
        }
        let key = (used, fails, pos as u32);
        let ub = budget.min(stop);
        let known = if self.sw.cache {
            self.memo.get(&key).copied()
        } else {
            None
        };
        if let Some(e) = known {
            self.counters.memo_hits += 1;
            if e.task != NONE || e.vc >= ub {
                let v = stop.min(e.vc);
                return (v, v < budget);
            }
        }
        let mass: f64 = m.iter().sum();
        let floor = if self.sw.huffman_bound {
            self.m.class_bound(m, used)
        } else {
            0.0
        };
        let mut cands = self.candidates(m, mass, used, pos, floor);
        let stat = cands.iter().map(|c| c.lb).fold(f64::INFINITY, f64::min);
        let lb0 = known.map_or(stat, |e| stat.max(e.vc));
        if lb0 >= ub {
            self.counters.bound_prunes += 1;
            let v = stop.min(lb0);
            return (v, v < budget);
        }
        self.counters.expanded += 1;
        if self.check_limits() {
            return (stop.min(lb0), false);
        }
        if self.sw.child_ordering {
            cands.sort_by(|a, b| a.lb.total_cmp(&b.lb).then(a.task.cmp(&b.task)));
        }
        let (best, rest) = self.search_candidates(m, &cands, used, fails, pos, ub);
        if self.abort.is_some() {
            return (stop.min(lb0), false);
        }
        match best {
            Some((v, task)) => {
                self.store(
                    key,
                    Entry {
                        vc: v,
                        task: task as u16,
                    },
                );
                (v, true)
            }
            None => {
                self.store(
                    key,
                    Entry {
                        vc: rest,
                        task: NONE,
                    },
                );
                let v = stop.min(rest);
                (v, v < budget)
            }
        }
    }

    /// Searches the candidates below `ub`: the best (value, task) found
    /// below it, or the least lower bound over them (>= ub) when none is.
    fn search_candidates(
        &mut self,
        m: &[f64],
        cands: &[Cand],
        used: u64,
        fails: u64,
        pos: usize,
        mut ub: f64,
    ) -> (Option<(f64, usize)>, f64) {
        let mut best = None;
        let mut rest = f64::INFINITY;
        let (mut pm, mut fm) = (Vec::new(), Vec::new());
        for (ci, c) in cands.iter().enumerate() {
            if c.lb >= ub {
                self.counters.candidate_prunes += 1;
                rest = rest.min(c.lb);
                if self.sw.child_ordering {
                    self.counters.candidate_prunes += (cands.len() - ci - 1) as u64;
                    break;
                }
                continue;
            }
            let i = c.task;
            let to = self.m.inst.after(pos, i);
            let u2 = self.m.use_task(used, i);
            self.m.child(m, i, false, &mut pm);
            self.m.child(m, i, true, &mut fm);
            let (vp, ep) = self.solve(&pm, u2, fails, to, ub - c.base - c.lf);
            if self.abort.is_some() {
                return (None, rest);
            }
            // A child's bound that is not exact is >= its budget, so the
            // candidate's bound is >= ub; the sums are clamped to ub, as
            // rounding can put them an ulp below it (and a state would
            // then pass a bound for its exact value: seen on a tie, where
            // a tree without the subtree was rebuilt).
            if !ep {
                rest = rest.min((c.base + vp + c.lf).max(ub));
                continue;
            }
            let (vf, ef) = self.solve(&fm, u2, fails | (1 << i), to, ub - c.base - vp);
            if self.abort.is_some() {
                return (None, rest);
            }
            let v = c.base + vp + vf;
            if ef && v < ub {
                ub = v;
                best = Some((v, i));
            } else {
                rest = rest.min(v.max(ub));
            }
        }
        (best, rest)
    }

    /// Whether the store says the state executes a task, and which.
    pub fn task_at(&self, m: &[f64], used: u64, fails: u64, pos: usize) -> Option<usize> {
        if live(m) <= 1 && self.m.metric {
            return None;
        }
        let e = self.memo.get(&(used, fails, pos as u32))?;
        let (stop, _) = self.m.stop(m, pos);
        (e.task != NONE && e.vc < stop).then_some(e.task as usize)
    }

    /// A lower bound of V at a state from the store or the static bounds
    /// (valid after an early stop: nothing unproven is ever stored).
    pub fn known_bound(&self, m: &[f64], used: u64, fails: u64, pos: usize) -> f64 {
        let (stop, _) = self.m.stop(m, pos);
        if live(m) <= 1 && self.m.metric {
            return stop;
        }
        let mass: f64 = m.iter().sum();
        let floor = if self.sw.huffman_bound {
            self.m.class_bound(m, used)
        } else {
            0.0
        };
        let stat = self
            .candidates(m, mass, used, pos, floor)
            .iter()
            .map(|c| c.lb)
            .fold(f64::INFINITY, f64::min);
        let stored = self
            .memo
            .get(&(used, fails, pos as u32))
            .map_or(f64::NEG_INFINITY, |e| e.vc);
        stop.min(stat.max(stored))
    }
}
