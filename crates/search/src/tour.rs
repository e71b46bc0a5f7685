//! Tours for the fixed-sequence baselines, over task *classes*: a fixed
//! sequence runs each user task once, in one of its poses (a GTSP tour,
//! SPEC 7.1), and stationary tasks are priced through the position API
//! (their duration, the robot staying where it is; SPEC 7.2). On an
//! instance without poses every class is one task and these are the plain
//! tours (same orders, same values).

use diagseq_core::Instance;
use std::collections::HashMap;

/// The largest number of classes the exact tour ([`exact_tour`]) takes.
pub const EXACT_MAX_CLASSES: usize = 12;
/// The most DP transitions (2^C x positions x tasks) of [`exact_tour`].
const EXACT_MAX_WORK: usize = 50_000_000;

/// The tasks of each class: classes in order of their first task, tasks in
/// index order (one class per task on a plain instance).
pub fn classes(inst: &Instance) -> (Vec<Vec<usize>>, Vec<usize>) {
    let mut members: Vec<Vec<usize>> = Vec::new();
    let mut index: HashMap<usize, usize> = HashMap::new();
    let mut of_task = Vec::with_capacity(inst.n_tasks());
    for i in 0..inst.n_tasks() {
        let next = members.len();
        let id = *index.entry(inst.task_class(i)).or_insert(next);
        if id == next {
            members.push(Vec::new());
        }
        members[id].push(i);
        of_task.push(id);
    }
    (members, of_task)
}

/// Whether [`exact_tour`] is cheap enough for `inst`.
pub fn exact_fits(inst: &Instance, n_classes: usize) -> bool {
    n_classes <= EXACT_MAX_CLASSES
        && (1usize << n_classes)
            .saturating_mul(inst.n_positions())
            .saturating_mul(inst.n_tasks())
            <= EXACT_MAX_WORK
}

/// The shortest tour visiting each class once (Held-Karp over class
/// subsets x robot position, choosing the pose); the caller checks
/// [`exact_fits`].
pub fn exact_tour(inst: &Instance, members: &[Vec<usize>]) -> Vec<usize> {
    let c = members.len();
    let p = inst.n_positions();
    let states = (1usize << c) * p;
    let mut dp = vec![f64::INFINITY; states];
    // (previous position, task) of each state's best prefix.
    let mut from = vec![(usize::MAX, usize::MAX); states];
    dp[0] = 0.0;
    for mask in 0..(1usize << c) {
        for pos in 0..p {
            let cur = dp[mask * p + pos];
            if !cur.is_finite() {
                continue;
            }
            for (k, tasks) in members.iter().enumerate() {
                if mask & (1 << k) != 0 {
                    continue;
                }
                for &i in tasks {
                    let s = (mask | (1 << k)) * p + inst.after(pos, i);
                    let v = cur + inst.cost(pos, i);
                    if v < dp[s] {
                        dp[s] = v;
                        from[s] = (pos, i);
                    }
                }
            }
        }
    }
    let full = (1usize << c) - 1;
    let mut end = 0;
    let mut best = f64::INFINITY;
    for pos in 0..p {
        let v = dp[full * p + pos] + inst.return_cost(pos);
        if v < best {
            best = v;
            end = pos;
        }
    }
    let class_of = |i: usize| members.iter().position(|m| m.contains(&i)).unwrap_or(0);
    let mut order = Vec::with_capacity(c);
    let (mut mask, mut pos) = (full, end);
    while mask != 0 {
        let (prev, task) = from[mask * p + pos];
        if task == usize::MAX {
            break;
        }
        order.push(task);
        mask &= !(1 << class_of(task));
        pos = prev;
    }
    order.reverse();
    order
}

/// Nearest neighbour from home over the classes: at each step the cheapest
/// task (any pose) of a class not yet run; ties to the lowest index.
pub fn nearest_neighbour(inst: &Instance, of_task: &[usize], n_classes: usize) -> Vec<usize> {
    let mut order = Vec::with_capacity(n_classes);
    let mut used = vec![false; n_classes];
    let mut last = 0;
    for _ in 0..n_classes {
        let Some(next) = (0..inst.n_tasks())
            .filter(|&j| !used[of_task[j]])
            .min_by(|&a, &b| inst.cost(last, a).total_cmp(&inst.cost(last, b)))
        else {
            break;
        };
        used[of_task[next]] = true;
        order.push(next);
        last = inst.after(last, next);
    }
    order
}

/// The best poses for the class sequence of `order` (a shortest path over
/// the layers of the classes' tasks, by robot position): the tour and its
/// duration. With one task per class it is `order` and its duration.
pub fn best_poses(
    inst: &Instance,
    members: &[Vec<usize>],
    of_task: &[usize],
    order: &[usize],
) -> (Vec<usize>, f64) {
    // Per layer: (position, value, index of the previous entry, task).
    let mut layers: Vec<Vec<(usize, f64, usize, usize)>> = Vec::with_capacity(order.len() + 1);
    layers.push(vec![(0, 0.0, usize::MAX, usize::MAX)]);
    for &t in order {
        let prev = layers.last().map(Vec::as_slice).unwrap_or(&[]);
        let mut next: Vec<(usize, f64, usize, usize)> = Vec::new();
        for (e, &(pos, value, _, _)) in prev.iter().enumerate() {
            for &i in &members[of_task[t]] {
                let (q, v) = (inst.after(pos, i), value + inst.cost(pos, i));
                match next.iter_mut().find(|x| x.0 == q) {
                    Some(x) if v < x.1 => *x = (q, v, e, i),
                    Some(_) => {}
                    None => next.push((q, v, e, i)),
                }
            }
        }
        layers.push(next);
    }
    let last = layers.last().map(Vec::as_slice).unwrap_or(&[]);
    let mut end = 0;
    let mut best = f64::INFINITY;
    for (e, &(pos, value, _, _)) in last.iter().enumerate() {
        let v = value + inst.return_cost(pos);
        if v < best {
            (best, end) = (v, e);
        }
    }
    let mut tasks = vec![0; order.len()];
    for l in (1..layers.len()).rev() {
        let (_, _, prev, task) = layers[l][end];
        tasks[l - 1] = task;
        end = prev;
    }
    (tasks, best)
}
