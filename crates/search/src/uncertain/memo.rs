//! The EPC builder's store: state key ([`super::posterior::State::key`])
//! -> (value, first task). Keys of instances with at most 64 tasks (three
//! words: used, fails, position) are stored inline, longer ones boxed.

use rustc_hash::FxHashMap;

/// A store of (value, first task) by state key.
pub enum Memo {
    /// Keys of three words.
    Small(FxHashMap<[u64; 3], (f64, usize)>),
    /// Keys of any length.
    Big(FxHashMap<Box<[u64]>, (f64, usize)>),
}

impl Memo {
    /// An empty store for keys of `len` words.
    pub fn new(len: usize) -> Self {
        let room = 1 << 12;
        if len == 3 {
            Memo::Small(FxHashMap::with_capacity_and_hasher(
                room,
                Default::default(),
            ))
        } else {
            Memo::Big(FxHashMap::with_capacity_and_hasher(
                room,
                Default::default(),
            ))
        }
    }

    /// The number of keys stored.
    pub fn len(&self) -> usize {
        match self {
            Memo::Small(m) => m.len(),
            Memo::Big(m) => m.len(),
        }
    }

    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The entry of `key`.
    #[inline]
    pub fn get(&self, key: &[u64]) -> Option<&(f64, usize)> {
        match self {
            Memo::Small(m) => m.get(&small(key)),
            Memo::Big(m) => m.get(key),
        }
    }

    /// Stores `entry` under `key` (replacing an earlier one).
    #[inline]
    pub fn insert(&mut self, key: &[u64], entry: (f64, usize)) {
        match self {
            Memo::Small(m) => {
                m.insert(small(key), entry);
            }
            Memo::Big(m) => {
                m.insert(key.into(), entry);
            }
        }
    }
}

/// A three-word key as an array (the store's inline key).
#[inline]
fn small(key: &[u64]) -> [u64; 3] {
    let mut k = [0; 3];
    k.copy_from_slice(&key[..3]);
    k
}
