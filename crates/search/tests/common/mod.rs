//! Small random instances with poses and stationary tasks (SPEC 7.1-7.2),
//! and their compiled form (each (task, pose) pair a task of its own, its
//! class the user's task: core's compile step), the form every method sees.

#![allow(dead_code)]

use diagseq_core::{Instance, InstanceData, ValidateOptions};

/// A deterministic xorshift stream.
pub struct Rng(u64);

impl Rng {
    /// Seeded through splitmix64, so that nearby seeds give unrelated
    /// streams.
    pub fn new(seed: u64) -> Rng {
        let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        Rng((z ^ (z >> 31)) | 1)
    }
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    /// Uniform in lo..=hi.
    pub fn range(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.next() % (hi - lo + 1) as u64) as usize
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A user instance: `n` tasks of which `stationary` are software tasks
/// (the last ones), each robotic task with 1..=`max_poses` poses (listed
/// interleaved, not grouped by task), `k` faults with distinct signatures.
/// Poses lie on a board: a move costs the distance plus a changeover, so the
/// triangle inequality holds.
pub fn user_data(
    n: usize,
    stationary: usize,
    max_poses: usize,
    k: usize,
    seed: u64,
) -> InstanceData {
    let mut r = Rng::new(seed);
    let tasks: Vec<String> = (0..n).map(|i| format!("T{}", i + 1)).collect();
    let robotic = n - stationary;
    let mut poses: Vec<(String, String)> = Vec::new();
    for (i, task) in tasks.iter().enumerate().take(robotic) {
        for p in 0..r.range(1, max_poses) {
            let name = format!("P{}{}", i + 1, (b'a' + p as u8) as char);
            poses.push((name, task.clone()));
        }
    }
    // Interleave: rotate by a random amount, keeping each task's own order.
    let shift = r.range(0, poses.len().saturating_sub(1));
    poses.rotate_left(shift);
    let pts: Vec<(f64, f64)> = std::iter::once((0.0, 0.0))
        .chain((0..poses.len()).map(|_| (r.unit() * 10.0, r.unit() * 10.0)))
        .collect();
    let m = pts.len();
    let durations: Vec<Vec<f64>> = (0..m)
        .map(|a| {
            (0..m)
                .map(|b| {
                    let (dx, dy) = (pts[a].0 - pts[b].0, pts[a].1 - pts[b].1);
                    if a == b {
                        0.0
                    } else {
                        0.5 + (dx * dx + dy * dy).sqrt()
                    }
                })
                .collect()
        })
        .collect();
    let mut sigs: Vec<String> = Vec::new();
    while sigs.len() < k {
        let s: String = (0..n)
            .map(|_| if r.unit() < 0.4 { '1' } else { '0' })
            .collect();
        if !sigs.contains(&s) {
            sigs.push(s);
        }
    }
    let w: Vec<f64> = (0..k).map(|_| 0.05 + r.unit()).collect();
    let total: f64 = w.iter().sum();
    let faults = sigs
        .into_iter()
        .enumerate()
        .map(|(j, s)| (format!("F{}", j + 1), w[j] / total, s))
        .collect();
    InstanceData {
        name: format!("posed{n}x{k}_{seed}"),
        tasks: tasks.clone(),
        faults,
        durations,
        poses: Some(poses),
        stationary: (robotic..n)
            .map(|i| (tasks[i].clone(), 0.5 + 3.0 * r.unit()))
            .collect(),
        ..Default::default()
    }
}

/// The user's instance (validated, with `normalise` for rounding).
pub fn user(data: &InstanceData) -> Instance {
    Instance::new(data.clone(), ValidateOptions { normalise: true })
        .expect("a valid instance")
        .0
}

/// The compiled instance, as the runner solves it
/// ([`Instance::compile_poses`]: one task per pose, in pose order, then the
/// stationary tasks; each with its user task's signature column and class).
pub fn compiled(data: &InstanceData) -> Instance {
    user(data)
        .compile_poses()
        .expect("a valid compiled instance")
        .0
}

/// A mix of small cases: (tasks, stationary, most poses, faults, seed).
pub fn cases(count: u64) -> Vec<(usize, usize, usize, usize, u64)> {
    let mut r = Rng::new(4242);
    (0..count)
        .map(|seed| {
            let n = r.range(2, 5);
            let st = r.range(0, (n - 1).min(2));
            let poses = r.range(1, 3);
            let k = r.range(2, 6.min(1 << n));
            (n, st, poses, k, seed)
        })
        .collect()
}
