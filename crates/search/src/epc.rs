//! The entropy-per-cost (EPC) construction (SPEC section 2; the paper's
//! "initial solution").
//!
//! At a vertex with ambiguity set F and parent position j (0 = home at the
//! root), EPC executes the splitting task i with the largest
//! `H(p0, p1) / t[j][i]`, where p_alpha is the conditional probability within F
//! of outcome alpha and H the Shannon entropy in bits; ties go to the lowest
//! task index. It recurses on both children until every set is a single fault.
//! `t[j][i]` is [`Instance::cost`]`(j, i)` and the children's position is
//! [`Instance::after`]`(j, i)`, so on an instance compiled from poses the
//! choice is over (task, pose) pairs (SPEC 7.1) and a stationary task costs
//! its duration and leaves the robot where it was (SPEC 7.2).
//!
//! Two rules keep the ratio defined:
//! - **zero cost**: a splitting task with `t[j][i] = 0` ranks above every task
//!   of positive cost (its ratio is +infinity); among zero-cost tasks the
//!   larger entropy wins, then the lower index. No division by zero happens.
//! - **zero mass**: when P(F) = 0 (all faults of F have prior 0), the
//!   entropy is computed with equal weights on the faults of F, so the choice
//!   still prefers balanced splits instead of comparing NaNs.
//!
//! [`Epc`] memoises subtrees by (ambiguity set, parent position): local
//! search's insertion-with-regeneration asks for the same subtrees again and
//! again, and a subtree's EPC cost depends on nothing else.

use crate::flat::{mass_of, FailWords};
use crate::stop::Stop;
use diagseq_core::{FaultSet, Instance, Outcome, PolicyTree, Status, TreeBuilder, VertexId};
use rustc_hash::FxHashMap;
use std::time::Instant;

const LEAF: u32 = u32::MAX;

/// Shannon entropy in bits of a binary distribution (q, 1 - q).
pub fn binary_entropy(q: f64) -> f64 {
    let h = |x: f64| if x > 0.0 { -x * x.log2() } else { 0.0 };
    h(q) + h(1.0 - q)
}

/// The memo entries of one set: (parent, cost, task) per parent position.
struct Slot {
    first: (u32, f64, u32),
    more: Vec<(u32, f64, u32)>,
}

/// A memo key made for a look-up, kept for the insertion that follows a miss
/// (a large set's words with their hash).
enum Key {
    Small(u128),
    Large(Vec<u64>, u64),
}

impl Slot {
    fn new(first: (u32, f64, u32)) -> Slot {
        Slot {
            first,
            more: Vec::new(),
        }
    }

    fn get(&self, parent: u32) -> Option<(f64, u32)> {
        std::iter::once(&self.first)
            .chain(&self.more)
            .find(|e| e.0 == parent)
            .map(|e| (e.1, e.2))
    }
}

/// The memo's map, keyed by a set's words (see [`FailWords`]) so that a
/// look-up can be made from words without building a set: up to 128 faults
/// (one or two words) the key is the words as one `u128`, stored inline (no
/// allocation per entry, which dominated small instances); beyond, the words
/// are boxed ([`LargeMemo`]).
enum Memo {
    Small(FxHashMap<u128, Slot>),
    Large(LargeMemo),
}

/// The sets of more than 128 faults, by the hash of their words, computed
/// once: growing the table moves the stored hashes instead of reading every
/// stored set's words again. (Keyed by the words themselves, the rehash at
/// 917,505 sets of 64 words took 0.61 s in one step, which ran a 60x4096
/// local search that far past its time limit; now 0.10 s.) A set whose
/// hash another stored set has (64-bit hashes: never seen) goes to `clash`.
struct LargeMemo {
    by_hash: FxHashMap<u64, (Box<[u64]>, Slot)>,
    clash: FxHashMap<Box<[u64]>, Slot>,
}

impl LargeMemo {
    fn with_capacity(n: usize) -> Self {
        LargeMemo {
            by_hash: FxHashMap::with_capacity_and_hasher(n, Default::default()),
            clash: FxHashMap::default(),
        }
    }

    #[inline]
    fn hash(words: &[u64]) -> u64 {
        use std::hash::BuildHasher;
        rustc_hash::FxBuildHasher.hash_one(words)
    }

    #[inline]
    fn get(&self, words: &[u64], hash: u64) -> Option<&Slot> {
        match self.by_hash.get(&hash) {
            Some((w, slot)) if w[..] == *words => Some(slot),
            Some(_) => self.clash.get(words),
            None => None,
        }
    }

    /// Adds `entry` to the slot of `words` (made if missing).
    fn push(&mut self, words: Vec<u64>, hash: u64, entry: (u32, f64, u32)) {
        use std::collections::hash_map::Entry;
        match self.by_hash.entry(hash) {
            Entry::Vacant(e) => {
                e.insert((words.into_boxed_slice(), Slot::new(entry)));
            }
            Entry::Occupied(mut e) if e.get().0[..] == words[..] => e.get_mut().1.more.push(entry),
            Entry::Occupied(_) => match self.clash.get_mut(&words[..]) {
                Some(slot) => slot.more.push(entry),
                None => {
                    self.clash
                        .insert(words.into_boxed_slice(), Slot::new(entry));
                }
            },
        }
    }

    fn len(&self) -> usize {
        self.by_hash.len() + self.clash.len()
    }
}

/// The inline key of at most two words.
#[inline]
fn small_key(w0: u64, w1: u64) -> u128 {
    w0 as u128 | (w1 as u128) << 64
}

impl Memo {
    fn new(w: usize) -> Memo {
        // Room for the sets of a small instance's whole search (growing
        // from empty rehashed five times on 10x10).
        const START: usize = 64;
        if w <= 2 {
            Memo::Small(FxHashMap::with_capacity_and_hasher(
                START,
                Default::default(),
            ))
        } else {
            Memo::Large(LargeMemo::with_capacity(START))
        }
    }

    /// The slot of the set whose words are `words` (all `w` of them).
    #[inline]
    fn get(&self, words: &[u64]) -> Option<&Slot> {
        match self {
            Memo::Small(m) => m.get(&small_key(
                words.first().copied().unwrap_or(0),
                words.get(1).copied().unwrap_or(0),
            )),
            Memo::Large(m) => m.get(words, LargeMemo::hash(words)),
        }
    }
}

/// The EPC rule and a memo of EPC subtrees for one instance.
pub struct Epc<'a> {
    inst: &'a Instance,
    /// By set: the (parent, cost, task) of each parent seen with it (most
    /// sets are met below one parent only, so the first is inline).
    memo: Memo,
    keybuf: Vec<u64>,
    entries: usize,
    /// Memo look-ups that found a stored subtree.
    pub hits: u64,
    stop: Stop,
    late: bool,
    choices: u64,
    fw: FailWords,
    /// `order[j]`: the tasks by ascending `cost(j, i)` (then index), made
    /// when position j is first a parent.
    order: Vec<Vec<u32>>,
}

/// An EPC's memo, taken out of it ([`Epc::into_memo`]) to be dropped
/// elsewhere.
pub struct EpcMemo(Memo);

impl EpcMemo {
    /// Its number of sets.
    pub fn len(&self) -> usize {
        match &self.0 {
            Memo::Small(m) => m.len(),
            Memo::Large(m) => m.len(),
        }
    }

    /// Whether it holds no set.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Drops it, on a thread of its own when it holds more than
    /// [`crate::hybrid::RELEASE_AWAY`] sets (freeing them one by one took
    /// about a second at 4,096 faults, after the time limit); should no
    /// thread start, here.
    pub fn release(self) {
        if self.len() > crate::hybrid::RELEASE_AWAY {
            let _ = std::thread::Builder::new().spawn(move || drop(self));
        }
    }
}

impl<'a> Epc<'a> {
    /// Its memo, the rest dropped.
    pub fn into_memo(self) -> EpcMemo {
        EpcMemo(self.memo)
    }

    /// An empty memo for `inst`.
    pub fn new(inst: &'a Instance) -> Self {
        Self::with_deadline(inst, None)
    }

    /// An empty memo for `inst` whose construction honours `deadline`: once
    /// it has passed, every vertex still to be built gets the first (lowest
    /// index) task that splits its set instead of the EPC choice, so a valid
    /// tree is finished quickly. Without a deadline this is [`Epc::new`].
    pub fn with_deadline(inst: &'a Instance, deadline: Option<Instant>) -> Self {
        Self::with_stop(inst, deadline.into())
    }

    /// [`Epc::with_deadline`] that also stops on an interrupt.
    pub fn with_stop(inst: &'a Instance, stop: Stop) -> Self {
        Epc {
            inst,
            memo: Memo::new(inst.n_faults().div_ceil(64).max(1)),
            keybuf: Vec::new(),
            entries: 0,
            hits: 0,
            stop,
            late: false,
            choices: 0,
            fw: FailWords::new(inst),
            order: vec![Vec::new(); inst.n_positions()],
        }
    }

    /// Whether the deadline passed while subtrees were being chosen (the
    /// tree is then not EPC's everywhere).
    pub fn was_late(&self) -> bool {
        self.late
    }

    /// The EPC choice, or the first splitting task once the deadline passed.
    fn pick(&mut self, set: &FaultSet, parent: usize) -> Option<usize> {
        if self.stop.deadline.is_some() || self.stop.interrupt.is_some() {
            self.choices += 1;
            if !self.late && self.choices.is_multiple_of(32) && self.stop.now() {
                self.late = true;
            }
            if self.late {
                return (0..self.inst.n_tasks()).find(|&i| self.inst.splits(set, i));
            }
        }
        self.choose_fast(set, parent)
    }

    /// [`Epc::choose`] with the same result, faster: tasks are tried by
    /// ascending cost from `parent`, and the scan stops once even an entropy
    /// of 1 bit could not beat the best ratio found (entropy never exceeds
    /// 1). The ratios are computed with the same operations, ties still go
    /// to the lowest index.
    pub fn choose_fast(&mut self, set: &FaultSet, parent: usize) -> Option<usize> {
        if set.len() < 2 {
            return None;
        }
        let inst = self.inst;
        if self.order[parent].is_empty() {
            // The costs are read once; the stable sort keeps ties in index
            // order.
            let mut keyed: Vec<(f64, u32)> = (0..inst.n_tasks() as u32)
                .map(|i| (inst.cost(parent, i as usize), i))
                .collect();
            keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
            self.order[parent] = keyed.into_iter().map(|(_, i)| i).collect();
        }
        let p = inst.probabilities();
        let (mass, top) = set
            .iter()
            .fold((0.0, 0.0f64), |(m, t), k| (m + p[k], t.max(p[k])));
        let uniform = mass <= 0.0;
        let total = if uniform { set.len() as f64 } else { mass };
        // No split's entropy exceeds that of the largest fault alone on one
        // side (1 bit when it has at most half the mass); a small margin
        // covers rounding.
        let q = if uniform { 1.0 / total } else { top / total };
        let cap = if q > 0.5 { binary_entropy(q) } else { 1.0 } * (1.0 + 1e-9) + 1e-12;
        let w = self.fw.w;
        let mut best: Option<(bool, f64, usize)> = None;
        for &i in &self.order[parent] {
            let i = i as usize;
            let c = inst.cost(parent, i);
            if let Some((z, v, _)) = best {
                if c > 0.0 && (z || cap / c < v) {
                    break;
                }
            }
            let f = self.fw.of(i);
            if !self.fw.splits(i, set) {
                continue;
            }
            let wf: f64 = if uniform {
                (0..w)
                    .map(|j| (set.word(j) & f[j]).count_ones() as usize)
                    .sum::<usize>() as f64
            } else {
                mass_of(p, (0..w).map(|j| set.word(j) & f[j]))
            };
            let h = binary_entropy((wf / total).clamp(0.0, 1.0));
            let key = if c == 0.0 { (true, h) } else { (false, h / c) };
            let better = match best {
                None => true,
                Some((z, v, b)) => {
                    (key.0 && !z) || (key.0 == z && (key.1 > v || (key.1 == v && i < b)))
                }
            };
            if better {
                best = Some((key.0, key.1, i));
            }
        }
        best.map(|b| b.2)
    }

    /// The task EPC executes at a vertex with set `set` whose parent is at
    /// position `parent`; `None` when the set needs no task (|set| < 2).
    pub fn choose(&self, set: &FaultSet, parent: usize) -> Option<usize> {
        if set.len() < 2 {
            return None;
        }
        let inst = self.inst;
        let p = inst.probabilities();
        let mass = inst.probability(set);
        let uniform = mass <= 0.0;
        let total = if uniform { set.len() as f64 } else { mass };
        let mut best: Option<(bool, f64, usize)> = None;
        for i in 0..inst.n_tasks() {
            if !inst.splits(set, i) {
                continue;
            }
            let fails = set.intersection(inst.fail_set(i));
            let wf: f64 = if uniform {
                fails.len() as f64
            } else {
                fails.iter().map(|k| p[k]).sum()
            };
            let h = binary_entropy((wf / total).clamp(0.0, 1.0));
            let c = inst.cost(parent, i);
            let key = if c == 0.0 { (true, h) } else { (false, h / c) };
            let better = match best {
                None => true,
                Some((z, v, _)) => (key.0 && !z) || (key.0 == z && key.1 > v),
            };
            if better {
                best = Some((key.0, key.1, i));
            }
        }
        best.map(|b| b.2)
    }

    /// The expected-duration contribution of the EPC subtree for `set` below
    /// position `parent`: P(F) `t[parent][i]` + both children (a leaf for fault
    /// k contributes p_k `t[parent][0]`).
    pub fn cost(&mut self, set: &FaultSet, parent: usize) -> f64 {
        self.entry(set, parent).0
    }

    fn entry(&mut self, set: &FaultSet, parent: usize) -> (f64, u32) {
        if set.len() <= 1 {
            let c = match set.first() {
                Some(k) if parent != 0 => {
                    self.inst.probabilities()[k] * self.inst.return_cost(parent)
                }
                _ => 0.0,
            };
            return (c, LEAF);
        }
        let parent32 = parent as u32;
        let key = match &self.memo {
            Memo::Small(_) => Key::Small(small_key(set.word(0), set.word(1))),
            Memo::Large(_) => {
                let mut key = std::mem::take(&mut self.keybuf);
                key.clear();
                key.extend((0..self.fw.w).map(|j| set.word(j)));
                let hash = LargeMemo::hash(&key);
                Key::Large(key, hash)
            }
        };
        let found = match (&self.memo, &key) {
            (Memo::Small(m), Key::Small(k)) => m.get(k),
            (Memo::Large(m), Key::Large(k, hash)) => m.get(k, *hash),
            _ => None,
        };
        if let Some(e) = found.and_then(|s| s.get(parent32)) {
            self.hits += 1;
            if let Key::Large(k, _) = key {
                self.keybuf = k;
            }
            return e;
        }
        let e = match self.pick(set, parent) {
            Some(i) => {
                let (ps, fs) = self.inst.split(set, i);
                let q = self.inst.after(parent, i);
                let c = self.inst.probability(set) * self.inst.cost(parent, i)
                    + self.entry(&ps, q).0
                    + self.entry(&fs, q).0;
                (c, i as u32)
            }
            // Cannot happen on a validated instance (signatures are
            // distinct, so some task splits any set of two or more).
            None => (f64::INFINITY, LEAF),
        };
        self.entries += 1;
        let first = (parent32, e.0, e.1);
        match (&mut self.memo, key) {
            (Memo::Small(m), Key::Small(k)) => match m.get_mut(&k) {
                Some(slot) => slot.more.push(first),
                None => {
                    m.insert(k, Slot::new(first));
                }
            },
            (Memo::Large(m), Key::Large(k, hash)) => m.push(k, hash, first),
            // The key is made from the memo's own kind above.
            _ => {}
        }
        e
    }

    /// [`Epc::cost`] of the set whose words (as [`FailWords`] lays them
    /// out) are `words`: a stored subtree is found without building the set.
    pub fn cost_words(&mut self, words: &[u64], parent: usize) -> f64 {
        let n: u32 = words.iter().map(|w| w.count_ones()).sum();
        if n >= 2 && words.len() == self.fw.w {
            if let Some((c, _)) = self.memo.get(words).and_then(|s| s.get(parent as u32)) {
                self.hits += 1;
                return c;
            }
        }
        let set = FaultSet::from_words(self.inst.n_faults(), words);
        self.entry(&set, parent).0
    }

    /// Builds the EPC subtree for `set` below `parent` into `b`.
    pub fn build(&mut self, set: &FaultSet, parent: usize, b: &mut TreeBuilder) -> VertexId {
        let (_, task) = self.entry(set, parent);
        if task == LEAF {
            return b.leaf(set.first().unwrap_or(0));
        }
        let i = task as usize;
        let (ps, fs) = self.inst.split(set, i);
        let q = self.inst.after(parent, i);
        let p = self.build(&ps, q, b);
        let f = self.build(&fs, q, b);
        b.test(i, p, f)
    }

    /// The whole EPC tree and its expected duration.
    pub fn tree(&mut self) -> (PolicyTree, f64) {
        let all = self.inst.all_faults();
        let mut b = PolicyTree::builder();
        let root = self.build(&all, 0, &mut b);
        (b.finish(root), self.cost(&all, 0))
    }

    /// The number of stored subtrees.
    pub fn memo_len(&self) -> usize {
        self.entries
    }
}

/// Runs EPC on `inst`: status heuristic.
pub fn epc(inst: &Instance) -> Outcome {
    epc_until(inst, None)
}

/// Runs EPC on `inst` under `deadline`: status heuristic, or time_limit when
/// the deadline passed and the tree was finished by the first splitting task
/// (see [`Epc::with_deadline`]).
pub fn epc_until(inst: &Instance, deadline: Option<Instant>) -> Outcome {
    let start = Instant::now();
    let mut e = Epc::with_deadline(inst, deadline);
    let (tree, value) = e.tree();
    let status = if e.was_late() {
        Status::TimeLimit
    } else {
        Status::Heuristic
    };
    let mut out = Outcome::with_tree("epc", tree, value, status);
    out.time_s = start.elapsed().as_secs_f64();
    e.into_memo().release();
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use diagseq_core::instance::build;
    use diagseq_core::{evaluate, Vertex};

    #[test]
    fn two_large_sets_of_one_hash_keep_their_own_slots() {
        // Hashes are passed in, so a clash can be made: the second set of
        // hash 7 goes to `clash`, and each set finds its own entries.
        let mut m = LargeMemo::with_capacity(4);
        let (a, b) = (vec![1u64, 2, 3], vec![4u64, 5, 6]);
        m.push(a.clone(), 7, (0, 1.5, 2));
        m.push(b.clone(), 7, (0, 2.5, 3));
        m.push(b.clone(), 7, (4, 3.5, 1));
        m.push(a.clone(), 7, (9, 4.5, 0));
        assert_eq!(m.len(), 2);
        let sa = m.get(&a, 7).expect("a is stored");
        let sb = m.get(&b, 7).expect("b is stored");
        assert_eq!(
            (sa.get(0), sa.get(9), sa.get(4)),
            (Some((1.5, 2)), Some((4.5, 0)), None)
        );
        assert_eq!(
            (sb.get(0), sb.get(4), sb.get(9)),
            (Some((2.5, 3)), Some((3.5, 1)), None)
        );
        assert!(
            m.get(&[7, 8, 9], 7).is_none(),
            "a third set of that hash is not stored"
        );
        assert!(
            m.get(&a, LargeMemo::hash(&a)).is_none(),
            "stored under 7, not its own hash"
        );
    }

    #[test]
    fn epc_picks_the_largest_entropy_per_cost_computed_by_hand() {
        // Faults: F1 0.5 "000", F2 0.25 "110", F3 0.25 "011".
        // At the root: T1 splits {F1,F3}|{F2}: q = .25, H = 0.8113; cost 1 -> 0.811
        //              T2 splits {F1}|{F2,F3}: q = .5,  H = 1.0;    cost 2 -> 0.5
        //              T3 splits {F1,F2}|{F3}: H = 0.8113, cost 0.9 -> 0.901
        let inst = build::instance(
            "h",
            &["000", "110", "011"],
            &[0.5, 0.25, 0.25],
            vec![
                vec![0.0, 1.0, 2.0, 0.9],
                vec![1.0, 0.0, 1.0, 1.0],
                vec![2.0, 1.0, 0.0, 1.0],
                vec![0.9, 1.0, 1.0, 0.0],
            ],
        )
        .unwrap();
        let e = Epc::new(&inst);
        assert!((binary_entropy(0.25) - 0.811_278_124_459_132_9).abs() < 1e-12);
        assert_eq!(e.choose(&inst.all_faults(), 0), Some(2));
        // Below T3 (position 3), {F1,F2}: T1 and T2 both split with H = 0.918,
        // both cost 1.0: the tie goes to the lower index, T1.
        let s = FaultSet::from_iter_width(3, [0, 1]);
        assert_eq!(e.choose(&s, 3), Some(0));
    }

    #[test]
    fn the_fast_choice_is_the_plain_rules_choice_on_random_sets() {
        use diagseq_core::generator::{generate, GeneratorConfig};
        for (n, k, seed) in [(8, 20, 1), (30, 60, 2), (40, 200, 3)] {
            let mut inst = generate(&GeneratorConfig::new(n, k, seed), 1).unwrap();
            if seed == 3 {
                // Zero-cost moves and equal costs: the tie and zero rules.
                inst = inst.scaled(0.0);
            }
            let mut e = Epc::new(&inst);
            let mut r: u64 = 0x2545_F491_4F6C_DD1D ^ seed;
            for _ in 0..300 {
                r ^= r << 13;
                r ^= r >> 7;
                r ^= r << 17;
                let set = FaultSet::from_iter_width(
                    k,
                    (0..k).filter(|&f| (r >> (f % 61)) & 1 == 1 || f % 7 == (r % 7) as usize),
                );
                let parent = (r % inst.n_positions() as u64) as usize;
                assert_eq!(
                    e.choose_fast(&set, parent),
                    e.choose(&set, parent),
                    "{n}x{k}"
                );
            }
        }
    }

    /// EPC's cost computed with the plain rule at every vertex, no memo.
    fn plain_cost(inst: &Instance, e: &Epc<'_>, set: &FaultSet, parent: usize) -> f64 {
        match e.choose(set, parent) {
            None => match set.first() {
                Some(k) if parent != 0 => inst.probabilities()[k] * inst.return_cost(parent),
                _ => 0.0,
            },
            Some(i) => {
                let (ps, fs) = inst.split(set, i);
                let q = inst.after(parent, i);
                inst.probability(set) * inst.cost(parent, i)
                    + plain_cost(inst, e, &ps, q)
                    + plain_cost(inst, e, &fs, q)
            }
        }
    }

    #[test]
    fn the_fast_epc_tree_is_the_plain_rules_tree_on_small_and_large_instances() {
        use diagseq_core::generator::{generate, GeneratorConfig};
        for (n, k, seed) in [(10, 10, 1), (40, 150, 2), (120, 400, 3), (30, 1500, 4)] {
            let inst = generate(&GeneratorConfig::new(n, k, seed), 1).unwrap();
            let mut e = Epc::new(&inst);
            let all = inst.all_faults();
            let fast = e.cost(&all, 0);
            assert_eq!(
                fast.to_bits(),
                plain_cost(&inst, &e, &all, 0).to_bits(),
                "{n}x{k}"
            );
        }
    }

    #[test]
    fn a_zero_cost_task_wins_without_producing_nan() {
        let inst = build::instance(
            "z",
            &["00", "10", "01"],
            &[0.8, 0.1, 0.1],
            vec![
                vec![0.0, 0.0, 5.0],
                vec![1.0, 0.0, 1.0],
                vec![1.0, 1.0, 0.0],
            ],
        )
        .unwrap();
        let out = epc(&inst);
        let t = out.tree.unwrap();
        match t.get(t.root()) {
            Some(Vertex::Test { task, .. }) => assert_eq!(*task, 0),
            other => panic!("{other:?}"),
        }
        assert!(out.value.unwrap().is_finite());
        let e = evaluate(&inst, &t).unwrap();
        assert!((e.expected_duration - out.value.unwrap()).abs() < 1e-12);
    }

    #[test]
    fn zero_probability_faults_still_get_a_valid_tree() {
        let inst = build::instance(
            "p0",
            &["00", "10", "01", "11"],
            &[1.0, 0.0, 0.0, 0.0],
            build::uniform_durations(2, 1.0),
        )
        .unwrap();
        let out = epc(&inst);
        let e = evaluate(&inst, out.tree.as_ref().unwrap()).unwrap();
        assert!(e.expected_duration.is_finite());
    }
}
