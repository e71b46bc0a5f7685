//! Pricing a shape at a state without building its vertices' states: the
//! masses and used bitsets of the path live in two stacks ([`Scratch`]),
//! each vertex pushing its children's and popping them when done.
//!
//! [`value`] is a shape's objective; [`restricted_value`] the objective of
//! [`Model::restrict`]'s copy of a shape (the duplication move's subtree),
//! with an optional bound past which the walk gives up.

use super::posterior::{mass_of, Live, Model, Node, State};

/// The stacks of a walk, reusable from one walk to the next.
#[derive(Default)]
pub struct Scratch {
    live: Vec<Live>,
    used: Vec<u64>,
}

/// One walk: the model, the stacks, what the walk knows and its budget.
struct Walk<'s, 'm, 'a> {
    md: &'m Model<'a>,
    sc: &'s mut Scratch,
    /// The task seen above the walk's root and its outcome (fails), or
    /// `usize::MAX` for a plain [`value`].
    known: (usize, bool),
    /// The naive sum of the terms priced so far, and the bound past which
    /// the walk stops.
    spent: f64,
    limit: f64,
}

/// A vertex's frame: its faults `live[lo..hi]`, its used bitset at
/// `used[u..]`, the robot's position and the faults' total mass.
#[derive(Clone, Copy)]
struct Frame {
    lo: usize,
    hi: usize,
    u: usize,
    pos: usize,
    mass: f64,
}

impl Walk<'_, '_, '_> {
    /// Pushes the faults of `fr` with a positive mass after task `i` with
    /// outcome `fails` (the products [`Model::child`] forms).
    #[inline]
    /// Returns their total: the child's mass, and the parent's mass with
    /// that outcome ([`Model::split`]: the zero terms it adds change no sum).
    fn push_child(&mut self, fr: Frame, i: usize, fails: bool) -> f64 {
        let col = self.md.column(i);
        let mut total = 0.0;
        for t in fr.lo..fr.hi {
            let (j, mj) = self.sc.live[t];
            let q = col[j as usize];
            let x = if fails { mj * q } else { mj * (1.0 - q) };
            if x > 0.0 {
                total += x;
                self.sc.live.push((j, x));
            }
        }
        total
    }

    fn load(md: &Model, sc: &mut Scratch, s: &State) -> Frame {
        sc.live.clear();
        sc.used.clear();
        sc.live.extend_from_slice(&s.live);
        sc.used.extend_from_slice(&s.key()[..md.words]);
        Frame {
            lo: 0,
            hi: s.live.len(),
            u: 0,
            pos: s.pos,
            mass: mass_of(&s.live),
        }
    }

    /// The (restricted) value of `node` at `fr`; infinite when a plain
    /// walk meets a task that may not stand, or past the limit.
    fn go(&mut self, node: &Node, fr: Frame) -> f64 {
        let md = self.md;
        let (i, p, f) = match node {
            Node::Leaf => {
                let v = md.stop_at(&self.sc.live[fr.lo..fr.hi], fr.pos).0;
                self.spent += v;
                return v;
            }
            Node::Test(i, p, f) => (*i, p, f),
        };
        if i == self.known.0 {
            return self.go(if self.known.1 { f } else { p }, fr);
        }
        let (top, utop) = (self.sc.live.len(), self.sc.used.len());
        let pass = self.push_child(fr, i, false);
        let mid = self.sc.live.len();
        let fail = self.push_child(fr, i, true);
        let used = self.sc.used[fr.u + i / 64] >> (i % 64) & 1 == 1;
        if used || !(fail > 0.0 && pass > 0.0) {
            self.sc.live.truncate(top);
            if self.known.0 == usize::MAX {
                return f64::INFINITY;
            }
            return self.go(if fail > 0.0 { f } else { p }, fr);
        }
        let base = fr.mass * md.inst.cost(fr.pos, i);
        self.spent += base;
        if self.spent > self.limit {
            self.sc.live.truncate(top);
            return f64::INFINITY;
        }
        for w in 0..md.words {
            let x = self.sc.used[fr.u + w] | md.uses(i)[w];
            self.sc.used.push(x);
        }
        let pos = md.inst.after(fr.pos, i);
        let child = |lo, hi, mass| Frame {
            lo,
            hi,
            u: utop,
            pos,
            mass,
        };
        let end = self.sc.live.len();
        // The heavier child first: a walk past its limit stops sooner (the
        // value's sum keeps its order).
        let (vp, vf) = if fail > pass {
            let vf = self.go(f, child(mid, end, fail));
            let vp = if vf.is_finite() {
                self.go(p, child(top, mid, pass))
            } else {
                f64::INFINITY
            };
            (vp, vf)
        } else {
            let vp = self.go(p, child(top, mid, pass));
            let vf = if vp.is_finite() {
                self.go(f, child(mid, end, fail))
            } else {
                f64::INFINITY
            };
            (vp, vf)
        };
        self.sc.live.truncate(top);
        self.sc.used.truncate(utop);
        base + vp + vf
    }
}

/// The objective of the subtree `node` at `s` (infinite when a task may
/// not stand where it is).
pub fn value(md: &Model, node: &Node, s: &State) -> f64 {
    let mut sc = Scratch::default();
    let fr = Walk::load(md, &mut sc, s);
    Walk {
        md,
        sc: &mut sc,
        known: (usize::MAX, false),
        spent: 0.0,
        limit: f64::INFINITY,
    }
    .go(node, fr)
}

/// The value of [`Model::restrict`]'s copy of `node` at `s` (task
/// `known.0` seen with outcome `known.1`), or infinity once the terms
/// priced add up to more than `limit` (their naive sum: the value is then
/// at least `limit` up to rounding).
pub fn restricted_value(
    md: &Model,
    node: &Node,
    s: &State,
    known: (usize, bool),
    limit: f64,
) -> f64 {
    let mut sc = Scratch::default();
    restricted_value_in(md, &mut sc, node, s, known, limit)
}

/// The duplication move's value: task `i` (costing `base`) above `node`
/// at `s`, its children each a restricted copy of `node`; `base +
/// restricted(pass) + restricted(fail)` in that order. Infinity once the
/// terms priced (all non-negative) add up to more than `limit`: the value
/// then exceeds `limit` / (1 + 2 n u) for a tree of n terms and unit
/// roundoff u, whatever order the sums take.
pub fn duplicate_value(
    md: &Model,
    sc: &mut Scratch,
    node: &Node,
    s: &State,
    i: usize,
    base: f64,
    limit: f64,
) -> f64 {
    let root = Walk::load(md, sc, s);
    let mut w = Walk {
        md,
        sc,
        known: (i, false),
        spent: base,
        limit,
    };
    let pass = w.push_child(root, i, false);
    let mid = w.sc.live.len();
    let fail = w.push_child(root, i, true);
    let end = w.sc.live.len();
    for k in 0..md.words {
        let x = w.sc.used[k] | md.uses(i)[k];
        w.sc.used.push(x);
    }
    let pos = md.inst.after(s.pos, i);
    let child = |lo, hi, mass| Frame {
        lo,
        hi,
        u: md.words,
        pos,
        mass,
    };
    let vp = w.go(node, child(root.hi, mid, pass));
    if !vp.is_finite() {
        return f64::INFINITY;
    }
    w.known = (i, true);
    let vf = w.go(node, child(mid, end, fail));
    base + vp + vf
}

/// [`restricted_value`] with the caller's stacks.
pub fn restricted_value_in(
    md: &Model,
    sc: &mut Scratch,
    node: &Node,
    s: &State,
    known: (usize, bool),
    limit: f64,
) -> f64 {
    let fr = Walk::load(md, sc, s);
    Walk {
        md,
        sc,
        known,
        spent: 0.0,
        limit,
    }
    .go(node, fr)
}
