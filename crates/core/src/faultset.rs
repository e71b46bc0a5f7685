//! Sets of faults (or of tasks) as bitsets.
//!
//! A [`FaultSet`] stores up to 128 members inline in one `u128`, so the sets
//! of the sizes real repair shops have (K <= 128) are `Copy`-cheap to clone
//! and every operation is a couple of instructions. Wider universes spill to
//! a boxed slice of `u64` words: slower, but correct for any K (the core
//! sizes sets at run time for each instance's K, see [`crate::MAX_FAULTS`]).
//!
//! All sets of one instance have the same width, so the variant is the same
//! for every operand; the mixed case is still handled (word by word) so that
//! a caller mixing widths gets a correct answer rather than a panic.

use std::fmt;

/// A set of small integers `0..width` (fault or task indices).
#[derive(Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FaultSet {
    /// Inline storage for universes of at most 128 elements.
    Small(u128),
    /// Word storage for wider universes; bit `i` is bit `i % 64` of word `i / 64`.
    Large(Box<[u64]>),
}

impl FaultSet {
    /// The empty set for a universe of `width` elements.
    pub fn empty(width: usize) -> Self {
        if width <= 128 {
            FaultSet::Small(0)
        } else {
            FaultSet::Large(vec![0u64; width.div_ceil(64)].into_boxed_slice())
        }
    }

    /// The set `{0, .., width-1}`.
    pub fn full(width: usize) -> Self {
        let mut s = Self::empty(width);
        match &mut s {
            FaultSet::Small(b) => {
                *b = if width == 128 {
                    u128::MAX
                } else {
                    (1u128 << width) - 1
                }
            }
            FaultSet::Large(w) => {
                for i in 0..width {
                    w[i / 64] |= 1u64 << (i % 64);
                }
            }
        }
        s
    }

    /// The set `{i}` in a universe of `width` elements.
    pub fn singleton(width: usize, i: usize) -> Self {
        let mut s = Self::empty(width);
        s.insert(i);
        s
    }

    /// Builds a set from members.
    pub fn from_iter_width(width: usize, members: impl IntoIterator<Item = usize>) -> Self {
        let mut s = Self::empty(width);
        for i in members {
            s.insert(i);
        }
        s
    }

    /// Word `i` of the set: bit `b` is member `64 * i + b` (zero beyond the
    /// stored words).
    #[inline]
    pub fn word(&self, i: usize) -> u64 {
        match self {
            FaultSet::Small(b) => match i {
                0 => *b as u64,
                1 => (*b >> 64) as u64,
                _ => 0,
            },
            FaultSet::Large(w) => w.get(i).copied().unwrap_or(0),
        }
    }

    fn n_words(&self) -> usize {
        match self {
            FaultSet::Small(_) => 2,
            FaultSet::Large(w) => w.len(),
        }
    }

    /// Adds `i` to the set.
    #[inline]
    pub fn insert(&mut self, i: usize) {
        match self {
            FaultSet::Small(b) => {
                if i < 128 {
                    *b |= 1u128 << i
                } else {
                    // Grow: correctness over speed for a caller that mixes widths.
                    let mut w = vec![*b as u64, (*b >> 64) as u64];
                    w.resize(i / 64 + 1, 0);
                    w[i / 64] |= 1u64 << (i % 64);
                    *self = FaultSet::Large(w.into_boxed_slice());
                }
            }
            FaultSet::Large(w) => {
                if i / 64 >= w.len() {
                    let mut v = w.to_vec();
                    v.resize(i / 64 + 1, 0);
                    *w = v.into_boxed_slice();
                }
                w[i / 64] |= 1u64 << (i % 64)
            }
        }
    }

    /// Removes `i` from the set.
    #[inline]
    pub fn remove(&mut self, i: usize) {
        match self {
            FaultSet::Small(b) => {
                if i < 128 {
                    *b &= !(1u128 << i)
                }
            }
            FaultSet::Large(w) => {
                if let Some(x) = w.get_mut(i / 64) {
                    *x &= !(1u64 << (i % 64))
                }
            }
        }
    }

    /// Whether `i` is a member.
    #[inline]
    pub fn contains(&self, i: usize) -> bool {
        match self {
            FaultSet::Small(b) => i < 128 && (b >> i) & 1 == 1,
            FaultSet::Large(_) => (self.word(i / 64) >> (i % 64)) & 1 == 1,
        }
    }

    /// Whether the set has no member.
    #[inline]
    pub fn is_empty(&self) -> bool {
        match self {
            FaultSet::Small(b) => *b == 0,
            FaultSet::Large(w) => w.iter().all(|&x| x == 0),
        }
    }

    /// The number of members.
    #[inline]
    pub fn len(&self) -> usize {
        match self {
            FaultSet::Small(b) => b.count_ones() as usize,
            FaultSet::Large(w) => w.iter().map(|x| x.count_ones() as usize).sum(),
        }
    }

    /// The smallest member, if any.
    #[inline]
    pub fn first(&self) -> Option<usize> {
        match self {
            FaultSet::Small(b) => (*b != 0).then(|| b.trailing_zeros() as usize),
            FaultSet::Large(w) => w
                .iter()
                .enumerate()
                .find(|(_, &x)| x != 0)
                .map(|(i, x)| i * 64 + x.trailing_zeros() as usize),
        }
    }

    fn zip_with(&self, other: &Self, f: impl Fn(u64, u64) -> u64) -> Self {
        let n = self.n_words().max(other.n_words());
        let w: Vec<u64> = (0..n).map(|i| f(self.word(i), other.word(i))).collect();
        FaultSet::Large(w.into_boxed_slice())
    }

    /// `self ∩ other`.
    #[inline]
    pub fn intersection(&self, other: &Self) -> Self {
        match (self, other) {
            (FaultSet::Small(a), FaultSet::Small(b)) => FaultSet::Small(a & b),
            _ => self.zip_with(other, |a, b| a & b),
        }
    }

    /// `self \ other`.
    #[inline]
    pub fn difference(&self, other: &Self) -> Self {
        match (self, other) {
            (FaultSet::Small(a), FaultSet::Small(b)) => FaultSet::Small(a & !b),
            _ => self.zip_with(other, |a, b| a & !b),
        }
    }

    /// `self ∪ other`.
    #[inline]
    pub fn union(&self, other: &Self) -> Self {
        match (self, other) {
            (FaultSet::Small(a), FaultSet::Small(b)) => FaultSet::Small(a | b),
            _ => self.zip_with(other, |a, b| a | b),
        }
    }

    /// Whether the two sets share a member.
    #[inline]
    pub fn intersects(&self, other: &Self) -> bool {
        match (self, other) {
            (FaultSet::Small(a), FaultSet::Small(b)) => a & b != 0,
            _ => {
                (0..self.n_words().max(other.n_words())).any(|i| self.word(i) & other.word(i) != 0)
            }
        }
    }

    /// Whether every member of `self` is in `other`.
    #[inline]
    pub fn is_subset(&self, other: &Self) -> bool {
        match (self, other) {
            (FaultSet::Small(a), FaultSet::Small(b)) => a & !b == 0,
            _ => {
                (0..self.n_words().max(other.n_words())).all(|i| self.word(i) & !other.word(i) == 0)
            }
        }
    }

    /// The members, ascending.
    pub fn iter(&self) -> Iter<'_> {
        Iter {
            set: self,
            word: 0,
            bits: self.word(0),
        }
    }

    /// The set of `width` elements whose bit `i` is bit `i % 64` of
    /// `words[i / 64]` (missing words are zero, bits at or beyond `width`
    /// are ignored): the inverse of [`FaultSet::to_words`]. The result has
    /// the same representation as every other set of that width, so it
    /// compares and hashes equal to them.
    pub fn from_words(width: usize, words: &[u64]) -> Self {
        let word = |i: usize| -> u64 {
            let w = words.get(i).copied().unwrap_or(0);
            let live = width.saturating_sub(i * 64);
            if live >= 64 {
                w
            } else {
                w & ((1u64 << live) - 1)
            }
        };
        if width <= 128 {
            FaultSet::Small(word(0) as u128 | (word(1) as u128) << 64)
        } else {
            FaultSet::Large((0..width.div_ceil(64)).map(word).collect())
        }
    }

    /// The set as `u64` words, least significant first (at least one word).
    pub fn to_words(&self, n_words: usize) -> Vec<u64> {
        (0..n_words).map(|i| self.word(i)).collect()
    }
}

/// Ascending iterator over the members of a [`FaultSet`].
pub struct Iter<'a> {
    set: &'a FaultSet,
    word: usize,
    bits: u64,
}

impl Iterator for Iter<'_> {
    type Item = usize;
    #[inline]
    fn next(&mut self) -> Option<usize> {
        loop {
            if self.bits != 0 {
                let b = self.bits.trailing_zeros() as usize;
                self.bits &= self.bits - 1;
                return Some(self.word * 64 + b);
            }
            self.word += 1;
            if self.word >= self.set.n_words() {
                return None;
            }
            self.bits = self.set.word(self.word);
        }
    }
}

impl fmt::Debug for FaultSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_set().entries(self.iter()).finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn full_set_of_128_and_of_1024_has_every_member() {
        assert_eq!(FaultSet::full(128).len(), 128);
        let big = FaultSet::full(1024);
        assert_eq!(big.len(), 1024);
        assert!(big.contains(1023));
        assert!(!big.contains(1024));
    }

    #[test]
    fn small_and_large_sets_agree_on_operations() {
        let a = FaultSet::from_iter_width(100, [1, 5, 64, 99]);
        let b = FaultSet::from_iter_width(100, [5, 99, 3]);
        let la = FaultSet::from_iter_width(1000, [1, 5, 64, 99]);
        let lb = FaultSet::from_iter_width(1000, [5, 99, 3]);
        let v = |s: FaultSet| s.iter().collect::<Vec<_>>();
        assert_eq!(v(a.intersection(&b)), v(la.intersection(&lb)));
        assert_eq!(v(a.difference(&b)), vec![1, 64]);
        assert_eq!(v(la.difference(&lb)), vec![1, 64]);
        assert_eq!(v(a.union(&b)), v(la.union(&lb)));
        assert_eq!(a.first(), Some(1));
        assert_eq!(lb.first(), Some(3));
    }

    #[test]
    fn sets_rebuilt_from_their_words_are_equal_to_the_originals() {
        for width in [1, 63, 64, 100, 128, 129, 400, 1500] {
            let s = FaultSet::from_iter_width(width, (0..width).filter(|i| i % 3 != 1));
            let back = FaultSet::from_words(width, &s.to_words(width.div_ceil(64)));
            assert_eq!(back, s, "width {width}");
            // Bits beyond the width are dropped.
            let over = FaultSet::from_words(width, &vec![u64::MAX; width.div_ceil(64) + 1]);
            assert_eq!(over, FaultSet::full(width), "width {width}");
        }
    }

    proptest! {
        #[test]
        fn iteration_returns_exactly_the_inserted_members(
            width in 1usize..1100,
            members in proptest::collection::btree_set(0usize..1100, 0..40)
        ) {
            let members: Vec<usize> = members.into_iter().filter(|&m| m < width).collect();
            let s = FaultSet::from_iter_width(width, members.iter().copied());
            prop_assert_eq!(s.iter().collect::<Vec<_>>(), members.clone());
            prop_assert_eq!(s.len(), members.len());
            for &m in &members { prop_assert!(s.contains(m)); }
        }
    }
}
