//! Fixed-width fault sets for the solver's state store: `[u64; W]` keys are
//! `Copy`, hash fast and need no heap allocation per state.

/// A set of faults in W words.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub struct Bits<const W: usize>(pub [u64; W]);

impl<const W: usize> Bits<W> {
    pub const EMPTY: Self = Bits([0; W]);

    pub fn full(k: usize) -> Self {
        let mut b = Self::EMPTY;
        for i in 0..k {
            b.0[i / 64] |= 1 << (i % 64);
        }
        b
    }
    #[inline(always)]
    pub fn insert(&mut self, i: usize) {
        self.0[i / 64] |= 1 << (i % 64);
    }
    #[inline(always)]
    pub fn and(&self, o: &Self) -> Self {
        let mut r = *self;
        for w in 0..W {
            r.0[w] &= o.0[w];
        }
        r
    }
    #[inline(always)]
    pub fn and_not(&self, o: &Self) -> Self {
        let mut r = *self;
        for w in 0..W {
            r.0[w] &= !o.0[w];
        }
        r
    }
    #[inline(always)]
    pub fn len(&self) -> u32 {
        self.0.iter().map(|w| w.count_ones()).sum()
    }
    /// Whether the set has exactly one member (no count of the members).
    #[inline(always)]
    pub fn is_single(&self) -> bool {
        let mut seen = false;
        for w in 0..W {
            let x = self.0[w];
            if x != 0 {
                if seen || x & (x - 1) != 0 {
                    return false;
                }
                seen = true;
            }
        }
        seen
    }
    #[inline(always)]
    pub fn first(&self) -> usize {
        for w in 0..W {
            if self.0[w] != 0 {
                return w * 64 + self.0[w].trailing_zeros() as usize;
            }
        }
        usize::MAX
    }
    #[inline(always)]
    pub fn last(&self) -> usize {
        for w in (0..W).rev() {
            if self.0[w] != 0 {
                return w * 64 + 63 - self.0[w].leading_zeros() as usize;
            }
        }
        usize::MAX
    }
    #[inline(always)]
    pub fn contains(&self, i: usize) -> bool {
        (self.0[i / 64] >> (i % 64)) & 1 == 1
    }
    /// Members ascending.
    #[inline(always)]
    pub fn for_each(&self, mut f: impl FnMut(usize)) {
        for w in 0..W {
            let mut x = self.0[w];
            while x != 0 {
                f(w * 64 + x.trailing_zeros() as usize);
                x &= x - 1;
            }
        }
    }
}
