//! Every method on instances with poses (SPEC 7.1) and stationary tasks
//! (7.2), against the brute force written from the SPEC on the user's
//! instance: the exact solver and the state-graph MILP equal it, the
//! heuristics are never below it, every tree is a valid pose tree of the
//! user's instance and its value is the evaluator's; one pose per task is
//! the instance without poses (SPEC 7.6).

use diagseq_core::generator::extend::PoseModel;
use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_core::oracle::brute_force;
use diagseq_core::{evaluate, Instance, ValidateOptions};
use diagseq_runner::{run, Method, RunOptions};

/// Every method but the scenario MILP: those that take stationary tasks
/// (and all take poses).
fn stationary_methods() -> Vec<&'static str> {
    Method::names()
        .filter(|m| Method::parse(m).is_ok_and(|m| m.takes_stationary()))
        .collect()
}

fn instance(n: usize, k: usize, seed: u64, poses: usize, stationary: usize) -> Instance {
    let mut cfg = GeneratorConfig::new(n, k, seed);
    cfg.pose_model = (poses > 0).then(|| PoseModel::new(poses));
    cfg.stationary = stationary;
    generate(&cfg, 1).unwrap()
}

/// Runs `methods` on `inst` and compares each with the brute force.
fn check(inst: &Instance, methods: &[&str]) {
    let (best, _) = brute_force(inst).unwrap();
    for m in methods {
        let method = Method::parse(m).unwrap();
        let o = run(inst, method, &RunOptions::default())
            .unwrap_or_else(|e| panic!("{} {m}: {e}", inst.name()));
        let v = o.value.unwrap();
        if let Some(t) = &o.tree {
            assert_eq!(t.has_poses(), inst.has_poses(), "{m}");
            let e = evaluate(inst, t).unwrap_or_else(|e| panic!("{m}: invalid tree: {e}"));
            assert!((e.expected_duration - v).abs() <= 1e-9 * v.max(1.0), "{m}");
        }
        assert!(
            v >= best * (1.0 - 1e-9),
            "{m}: {v} below the optimum {best}"
        );
        if matches!(*m, "exact" | "milp-sg") {
            assert!(
                (v - best).abs() <= 1e-6 * best.max(1.0),
                "{} {m}: {v} vs optimum {best}",
                inst.name()
            );
        }
    }
}

#[test]
fn every_method_matches_brute_force_on_small_pose_instances() {
    for seed in 0..12u64 {
        let (n, k) = (3 + (seed % 4) as usize, 3 + (seed % 4) as usize);
        let inst = instance(n, k, seed, 1 + (seed % 3) as usize, 0);
        assert!(inst.has_poses());
        check(&inst, &stationary_methods());
    }
}

#[test]
fn choosing_the_pose_matters_and_the_optimum_uses_it() {
    // Over a few instances with 3 poses, the optimum beats the instance
    // restricted to each task's first pose somewhere (the choice is real).
    let mut better = 0;
    for seed in 20..30u64 {
        let inst = instance(5, 6, seed, 3, 0);
        let first = first_pose_only(&inst);
        let (a, _) = brute_force(&inst).unwrap();
        let (b, _) = brute_force(&first).unwrap();
        assert!(a <= b + 1e-9, "more choice cannot cost more");
        let exact = run(&inst, Method::Exact, &RunOptions::default()).unwrap();
        assert!((exact.value.unwrap() - a).abs() <= 1e-9 * a);
        better += usize::from(a < b - 1e-9);
    }
    assert!(better > 0, "no instance where a second pose helps");
}

/// The same instance with every task's first pose only.
fn first_pose_only(inst: &Instance) -> Instance {
    let poses = inst.poses().unwrap();
    let keep: Vec<usize> = (0..inst.n_tasks())
        .filter_map(|i| poses.of_task(i).first().copied())
        .collect();
    let mut d = inst.to_data();
    let rows = std::iter::once(0).chain(keep.iter().map(|&j| j + 1));
    let rows: Vec<usize> = rows.collect();
    d.durations = rows
        .iter()
        .map(|&r| rows.iter().map(|&c| inst.t(r, c)).collect())
        .collect();
    d.poses = Some(
        keep.iter()
            .map(|&j| {
                (
                    poses.name(j).to_string(),
                    inst.tasks()[poses.task(j)].clone(),
                )
            })
            .collect(),
    );
    Instance::new(d, ValidateOptions::default()).unwrap().0
}

#[test]
fn one_pose_per_task_equals_the_instance_without_poses_for_every_method() {
    for seed in 40..44u64 {
        let plain = instance(5, 6, seed, 0, 0);
        let mut d = plain.to_data();
        d.poses = Some(
            plain
                .tasks()
                .iter()
                .map(|t| (format!("{t}-only"), t.clone()))
                .collect(),
        );
        let posed = Instance::new(d, ValidateOptions::default()).unwrap().0;
        // The generator's --poses 1 is the same instance too.
        let generated = instance(5, 6, seed, 1, 0);
        assert_eq!(generated.to_data().durations, plain.to_data().durations);
        for m in &stationary_methods() {
            let method = Method::parse(m).unwrap();
            let a = run(&plain, method, &RunOptions::default()).unwrap();
            let b = run(&posed, method, &RunOptions::default()).unwrap();
            let c = run(&generated, method, &RunOptions::default()).unwrap();
            let (a, b, c) = (a.value.unwrap(), b.value.unwrap(), c.value.unwrap());
            let tol = if *m == "milp-sg" { 1e-6 } else { 1e-12 };
            assert!(
                (a - b).abs() <= tol * a && (a - c).abs() <= tol * a,
                "{m}: {a} {b} {c}"
            );
        }
    }
}

#[test]
fn poses_compose_with_ambiguity_groups_and_multiple_faults() {
    for seed in 50..56u64 {
        let mut cfg = GeneratorConfig::new(4, 6, seed);
        cfg.pose_model = Some(PoseModel::new(2));
        cfg.groups = 1;
        let grouped = generate(&cfg, 1).unwrap();
        assert!(grouped.has_groups() && grouped.has_poses());
        check(
            &grouped,
            &["epc", "ls", "best", "exact", "fixed-stop", "milp-sg"],
        );
        let mut d = instance(4, 3, seed, 2, 0).to_data();
        d.max_faults = Some(2);
        let multi = Instance::new(d, ValidateOptions::default()).unwrap().0;
        assert!(multi.has_poses() && multi.n_faults() == 6);
        check(&multi, &["epc", "ls", "exact", "milp-sg"]);
    }
}

#[test]
fn the_scenario_milp_solves_poses_and_refuses_stationary_tasks_naming_the_field() {
    // Poses: the compiled instance's model, at the brute-force optimum.
    for seed in 1..4u64 {
        let inst = instance(4, 4, seed, 2, 0);
        assert!(inst.has_poses());
        check(&inst, &["milp"]);
        let (best, _) = brute_force(&inst).unwrap();
        let o = run(
            &inst,
            Method::parse("milp").unwrap(),
            &RunOptions::default(),
        )
        .unwrap();
        assert!((o.value.unwrap() - best).abs() <= 1e-6 * best.max(1.0));
    }
    let e = run(
        &instance(4, 4, 1, 0, 1),
        Method::parse("milp").unwrap(),
        &RunOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("milp") && e.contains("stationary"), "{e}");
    assert!(!e.contains('\n'));
}

/// Stationary tasks reach every method that takes them (all but the
/// scenario MILP): each matches the brute force, with and without poses;
/// the scenario MILP refuses them in one line naming the field.
#[test]
fn stationary_tasks_are_solved_by_every_listed_method_and_refused_by_the_rest() {
    for seed in 60..66u64 {
        let poses = (seed % 3) as usize;
        let inst = instance(
            3 + (seed % 2) as usize,
            5,
            seed,
            poses,
            1 + (seed % 2) as usize,
        );
        assert!(inst.has_stationary());
        let (ready, rest): (Vec<&str>, Vec<&str>) =
            Method::names().partition(|m| stationary_methods().contains(m));
        assert_eq!(rest, ["milp"], "only the scenario MILP refuses them");
        check(&inst, &ready);
        for m in rest {
            let e = run(&inst, Method::parse(m).unwrap(), &RunOptions::default())
                .unwrap_err()
                .to_string();
            assert!(e.contains("stationary") && !e.contains('\n'), "{m}: {e}");
        }
    }
}

#[test]
fn the_brute_force_on_stationary_instances_is_what_the_evaluator_says() {
    for seed in 70..80u64 {
        let inst = instance(3, 5, seed, (seed % 3) as usize, 2);
        let (v, tree) = brute_force(&inst).unwrap();
        let e = evaluate(&inst, &tree).unwrap();
        assert!((e.expected_duration - v).abs() <= 1e-9 * v.max(1.0));
        // A stationary task costs the same from anywhere: the optimum is at
        // most the optimum without them plus nothing (they are optional).
        let mut d = inst.to_data();
        let keep: Vec<usize> = (0..inst.n_tasks())
            .filter(|&i| !inst.is_stationary(i))
            .collect();
        d.tasks = keep.iter().map(|&i| inst.tasks()[i].clone()).collect();
        d.stationary.clear();
        let mut seen = std::collections::HashSet::new();
        d.faults = inst
            .faults()
            .iter()
            .map(|f| {
                let sig: String = keep
                    .iter()
                    .map(|&i| if f.signature[i] { '1' } else { '0' })
                    .collect();
                (f.name.clone(), f.probability, sig)
            })
            .collect();
        if !d.faults.iter().all(|f| seen.insert(f.2.clone())) {
            continue; // the software columns were needed to tell faults apart
        }
        let robotic = Instance::new(d, ValidateOptions::default()).unwrap().0;
        let (w, _) = brute_force(&robotic).unwrap();
        assert!(v <= w + 1e-9, "{v} > {w}: extra tasks cannot cost more");
    }
}

#[test]
fn an_experiment_block_sets_poses_and_stationary_tasks_and_names_them_apart() {
    let text = r#"
        name = "poses"
        seed = 3
        methods = ["exact"]
        [[instances]]
        tasks = 4
        faults = 4
        count = 1
        [[instances]]
        tasks = 4
        faults = 4
        count = 1
        poses = 2
        stationary = 1
    "#;
    let cfg: diagseq_runner::experiment::Config = toml::from_str(text).unwrap();
    let plain = generate(&cfg.instances[0].generator(cfg.seed), 1).unwrap();
    let posed = generate(&cfg.instances[1].generator(cfg.seed), 1).unwrap();
    assert_eq!(plain.name(), "diag4x4_1");
    assert_eq!(posed.name(), "diag4x4p2s1_1");
    assert!(posed.has_poses() && posed.has_stationary() && !plain.has_poses());
}

/// Uncertain outcomes (SPEC 7.5) with poses and stationary tasks: the exact
/// solver equals the brute force (which runs a user task at most once,
/// whichever pose), the heuristics are never below it, and every tree is a
/// valid tree of the user's instance.
#[test]
fn uncertain_outcomes_compose_with_poses_and_stationary_tasks() {
    use diagseq_core::uncertain::generate::{make_uncertain, UncertainGenerator};
    let g = UncertainGenerator {
        dont_care: 0.3,
        false_alarm: 0.05,
        missed_detection: 0.05,
        misdiagnosis_cost: 20.0,
    };
    for seed in 1..9u64 {
        let base = instance(2 + (seed % 2) as usize, 4, seed, 2, (seed % 2) as usize);
        let inst = make_uncertain(&base, &g, seed, 1).unwrap();
        assert!(inst.has_poses() && inst.uncertain().is_some());
        let (best, tree) = diagseq_core::uncertain::brute::brute_force(&inst).unwrap();
        let e = evaluate(&inst, &tree).unwrap();
        assert!((e.objective() - best).abs() <= 1e-9 * best.max(1.0));
        for m in ["exact", "epc", "ls", "best", "fixed-full", "fixed-stop"] {
            let o = run(&inst, Method::parse(m).unwrap(), &RunOptions::default())
                .unwrap_or_else(|e| panic!("seed {seed} {m}: {e}"));
            let v = o.value.unwrap();
            assert!(
                v >= best * (1.0 - 1e-9),
                "seed {seed} {m}: {v} below {best}"
            );
            if m == "exact" {
                assert!(
                    (v - best).abs() <= 1e-9 * best.max(1.0),
                    "seed {seed}: {v} vs {best}"
                );
            }
            if let Some(t) = &o.tree {
                evaluate(&inst, t).unwrap_or_else(|e| panic!("seed {seed} {m}: {e}"));
            }
        }
    }
}
