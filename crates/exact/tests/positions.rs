//! The exact solver on the position API (SPEC 7.1-7.2): instances with
//! stationary tasks and compiled poses (each (task, pose) pair a task with
//! its own position and its task's signature column) against core's brute
//! force, with every switch combination.

use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_core::oracle::brute_force;
use diagseq_core::{Instance, InstanceData, Status, ValidateOptions};
use diagseq_exact::{solve, ExactConfig, Switches};
use proptest::prelude::*;

/// A small deterministic generator for the instance edits.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn below(&mut self, n: usize) -> usize {
        ((self.next() * n as f64) as usize).min(n - 1)
    }
}

/// A generated instance whose first `stationary` tasks become software
/// tasks (fixed durations), the others robotic with 1..=`max_poses` poses
/// each (as the runner compiles them: one task per pose, the signature
/// column repeated, classes naming the user's task). Durations between the
/// new positions are random in [0.5, 4.5).
fn instance(n: usize, k: usize, seed: u64, stationary: usize, max_poses: usize) -> Instance {
    let base = generate(&GeneratorConfig::new(n, k, seed), 1).unwrap();
    let mut rng = Lcg(seed ^ 0x9e37_79b9_7f4a_7c15);
    let mut tasks = Vec::new();
    let mut columns = Vec::new();
    let mut classes = Vec::new();
    for i in stationary.min(n)..n {
        for q in 0..1 + rng.below(max_poses) {
            tasks.push(format!("{}@{q}", base.tasks()[i]));
            columns.push(i);
            classes.push(i);
        }
    }
    let mut stat = Vec::new();
    for i in 0..stationary.min(n) {
        let name = base.tasks()[i].clone();
        stat.push((name.clone(), 0.5 + 3.0 * rng.next()));
        tasks.push(name);
        columns.push(i);
        classes.push(i);
    }
    let m = tasks.len() - stat.len();
    let durations = (0..=m)
        .map(|a| {
            (0..=m)
                .map(|b| if a == b { 0.0 } else { 0.5 + 4.0 * rng.next() })
                .collect()
        })
        .collect();
    let faults = base
        .faults()
        .iter()
        .map(|f| {
            let sig = columns
                .iter()
                .map(|&c| if f.signature[c] { '1' } else { '0' })
                .collect();
            (f.name.clone(), f.probability, sig)
        })
        .collect();
    let data = InstanceData {
        name: format!("pos{n}x{k}_{seed}"),
        tasks,
        faults,
        durations,
        stationary: stat,
        classes,
        ..base.to_data()
    };
    Instance::new(data, ValidateOptions::default()).unwrap().0
}

fn exact(inst: &Instance, sw: Switches) -> f64 {
    let mut out = solve(
        inst,
        &ExactConfig {
            switches: sw,
            raise_after: sw.bound_raising.then_some(std::time::Duration::ZERO),
            ..Default::default()
        },
    );
    assert_eq!(out.status, Status::Optimal);
    if let Err(e) = out.verify(inst, 1e-9) {
        panic!("{}: {sw:?}: {e}", inst.name());
    }
    out.value.unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(120))]
    #[test]
    fn with_stationary_tasks_and_poses_the_optimum_equals_brute_force(
        n in 2usize..=5, k in 2usize..=6, s in 0usize..=2, poses in 1usize..=3, seed in 0u64..10_000
    ) {
        prop_assume!(k <= 1 << n);
        let inst = instance(n, k, seed, s, poses);
        prop_assume!(inst.n_tasks() <= diagseq_core::oracle::BRUTE_FORCE_MAX_TASKS);
        let (bf, _) = brute_force(&inst).unwrap();
        let v = exact(&inst, Switches::default());
        prop_assert!((v - bf).abs() <= 1e-9 * bf.max(1.0), "exact {v} vs brute force {bf}");
        let cover = Switches { cover_bound: true, ..Default::default() };
        let v = exact(&inst, cover);
        prop_assert!((v - bf).abs() <= 1e-9 * bf.max(1.0), "cover: exact {v} vs brute force {bf}");
    }
}

#[test]
fn stationary_tasks_are_priced_in_place_in_the_optimal_tree() {
    // Every task stationary: no move at all, the optimum is the expected
    // sum of durations along the paths (brute force agrees).
    for seed in 0..20 {
        let inst = instance(4, 5, seed, 4, 1);
        assert_eq!(inst.n_positions(), 1);
        let (bf, _) = brute_force(&inst).unwrap();
        let v = exact(&inst, Switches::default());
        assert!((v - bf).abs() <= 1e-9 * bf, "seed {seed}: {v} vs {bf}");
    }
}

#[test]
fn every_switch_combination_gives_the_same_optimum_with_stationary_tasks() {
    for (n, k, s, poses, seed) in [(4, 6, 2, 2, 1), (3, 6, 1, 3, 2), (6, 8, 3, 1, 3)] {
        let inst = instance(n, k, seed, s, poses);
        let (bf, _) = brute_force(&inst).unwrap();
        for m in 0..1 << Switches::TOGGLES {
            let sw = Switches::combination(m);
            let v = exact(&inst, sw);
            assert!((v - bf).abs() <= 1e-9 * bf, "{sw:?}: {v} vs {bf}");
        }
    }
}

/// The generator's pose and software-task model (metric durations, so the
/// similarity bound is on): the exact optimum of the compiled instance is
/// the brute-force optimum of the user's instance, which picks poses itself.
#[test]
fn generated_pose_and_stationary_instances_compile_to_the_brute_force_optimum() {
    let mut checked = 0;
    for seed in 0..60u64 {
        let n = 2 + (seed % 3) as usize;
        let k = 3 + (seed / 3 % 4) as usize;
        let mut g = GeneratorConfig::new(n, k, seed);
        g.pose_model = Some(diagseq_core::generator::extend::PoseModel::new(
            1 + (seed % 3) as usize,
        ));
        g.stationary = (seed / 2 % 3) as usize;
        let Ok(user) = generate(&g, 1) else { continue };
        let Ok((compiled, _)) = user.compile_poses() else {
            continue;
        };
        if compiled.n_tasks() > diagseq_core::oracle::BRUTE_FORCE_MAX_TASKS {
            continue;
        }
        let (bf, _) = brute_force(&user).unwrap();
        for sw in [
            Switches::default(),
            Switches {
                similarity: false,
                split_bound: false,
                ..Default::default()
            },
        ] {
            let v = exact(&compiled, sw);
            assert!(
                (v - bf).abs() <= 1e-9 * bf.max(1.0),
                "seed {seed}: {v} vs {bf}"
            );
        }
        checked += 1;
    }
    assert!(checked >= 30, "{checked} instances");
}

/// The generator's approach poses at a size past brute force: the class-
/// aware bounds and the dominance between tasks that split a set alike
/// leave the optimum as it is with the extensions off, and the dominance
/// does leave candidates out (so the equality is a test of it).
#[test]
fn on_generated_pose_instances_dominance_drops_candidates_and_keeps_the_optimum() {
    let mut dropped = 0.0;
    for seed in 1..=6u64 {
        let mut g = GeneratorConfig::new(10, 14, seed);
        g.pose_model = Some(diagseq_core::generator::extend::PoseModel::new(3));
        g.stationary = (seed % 2) as usize;
        let (compiled, _) = generate(&g, 1).unwrap().compile_poses().unwrap();
        let mut out = solve(&compiled, &ExactConfig::default());
        assert_eq!(out.status, Status::Optimal);
        out.verify(&compiled, 1e-9).unwrap();
        dropped += out.stats["dominated_candidates"];
        let plain = Switches {
            dominance: false,
            similarity: false,
            split_bound: false,
            ..Default::default()
        };
        let v = exact(&compiled, plain);
        let d = out.value.unwrap();
        assert!((v - d).abs() <= 1e-9 * v, "seed {seed}: {d} vs {v}");
    }
    assert!(dropped > 0.0, "no candidate was dominated");
}
