//! Dominance between robotic tasks that split a set alike
//! ([`crate::Switches::dominance`], on).
//!
//! Let tasks a and b be robotic at positions q_a and q_b, and let J be the
//! positions the robot can be at when either is a candidate: home and the
//! positions of the robotic tasks of other split classes than theirs (a
//! task of their class splits every set as they do, so it was not run
//! before them and is not run below them). With
//!
//! ```text
//! gain(a, b) = min over j in J of cost(j, b) - cost(j, a)   (entering a is cheaper)
//! loss(a, b) = max over x in J of t[q_a][x] - t[q_b][x]      (leaving a is dearer)
//! ```
//!
//! (x = home: the return), a dominates b when gain(a, b) >= loss(a, b). If a
//! and b split F alike (the same two children), a tree of (F, j) that runs b
//! first costs no less than the same tree with a in b's place: the first
//! move saves P(F) (cost(j, b) - cost(j, a)) >= P(F) gain, and below it
//! every fault's path leaves q_a instead of q_b once (its first robotic move
//! or its return home; a stationary task leaves the robot where it is),
//! which costs at most P(F) loss more. So b need not be a candidate of F
//! while a is, and V is unchanged.
//!
//! The relation is transitive (gains add up at least, losses at most), and
//! ties (each dominating the other) are broken by the task index, so it is
//! a strict partial order: a task dropped from a record has a dominator
//! there that is kept (the end of its chain of dominators).
//!
//! Tasks at their own positions with own times (the generator's approach
//! poses around one measurement point, or a probe with a slow own time
//! next to a fast one) give a few such pairs: on `generate -n 40 -k 80`
//! about 110 of the 1,560 ordered pairs, on 25x40 with up to 3 poses 70
//! of about 2,200. They pay where sets are small and many tasks split
//! them alike.
//!
//! Without split classes (no two tasks with equal or complementary fail
//! sets, as on instances without poses) the check runs only on sets of at
//! most [`PLAIN_MAX_SET`] faults: tasks of other fail sets seldom split a
//! larger set alike, and checking every candidate of every new set cost
//! more than the few candidates it left out. Cachegrind, one `solve`
//! each, with the set-size limit L read from the environment in a trial
//! build (`results/bench/exact-dominance.txt`): L = 6 took the fewest
//! instructions of L = 0, 6, 10 and unlimited on six of seven seed-1
//! instances (40x80 at the default density: 11.23 G against 11.28 G with
//! L = 0 and 11.86 G unlimited); on the seventh, sparse 25x40 #7, L = 0
//! was best (1.513 G against 1.551 G, unlimited 1.562 G).

use crate::bounds::STATIONARY;

/// Without split classes, the largest set whose candidates are checked
/// (module docs).
pub(crate) const PLAIN_MAX_SET: usize = 6;

/// The most `n * n * positions` steps spent on the table; larger instances
/// get none (the search is unchanged, only without the pruning).
const MAX_WORK: usize = 1 << 26;

/// For each task, the tasks that dominate it (module docs), ascending; all
/// empty when the instance is too large for the table.
pub(crate) fn dominators(
    n: usize,
    np: usize,
    cost: impl Fn(usize, usize) -> f64,
    t: impl Fn(usize, usize) -> f64,
    pos_of: &[u32],
    class: &[u32],
) -> Vec<Vec<u16>> {
    let mut out = vec![Vec::new(); n];
    if n.saturating_mul(n).saturating_mul(np) > MAX_WORK {
        return out;
    }
    // The class of the task at each position (u32::MAX: home or no task).
    let mut pos_class = vec![u32::MAX; np];
    for (i, &q) in pos_of.iter().enumerate() {
        if q != STATIONARY {
            pos_class[q as usize] = class[i];
        }
    }
    let dominates = |a: usize, b: usize| {
        let (qa, qb) = (pos_of[a] as usize, pos_of[b] as usize);
        let (ca, cb) = (class[a], class[b]);
        let mut gain = f64::INFINITY;
        let mut loss = f64::NEG_INFINITY;
        for j in (0..np).filter(|&j| pos_class[j] != ca && pos_class[j] != cb) {
            gain = gain.min(cost(j, b) - cost(j, a));
            loss = loss.max(t(qa, j) - t(qb, j));
            // gain only falls and loss only rises: decided once below
            if gain < loss {
                return false;
            }
        }
        gain >= loss
    };
    let robotic: Vec<usize> = (0..n).filter(|&i| pos_of[i] != STATIONARY).collect();
    for &b in &robotic {
        for &a in &robotic {
            if a == b || !dominates(a, b) {
                continue;
            }
            // A tie (each dominates the other) goes to the lower index.
            if a > b && dominates(b, a) {
                continue;
            }
            out[b].push(a as u16);
        }
    }
    out
}
