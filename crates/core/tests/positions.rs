//! Stationary tasks and poses in core (SPEC 7.1-7.2): validation, the
//! position API, the evaluator and the brute force on hand-computed cases.

use diagseq_core::json::{instance_from_str, instance_to_string, tree_file_from_str};
use diagseq_core::oracle::brute_force;
use diagseq_core::{evaluate, Instance, TreeError, ValidationError};
use std::path::Path;

/// T1 and T2 robotic, PC a power cycle (4.0) that runs where the robot is.
const STATIONARY: &str = r#"{
  "name": "st",
  "tasks": ["T1", "PC", "T2"],
  "stationary": {"PC": 4.0},
  "faults": [
    {"name": "ok", "probability": 0.5, "signature": "000"},
    {"name": "soft", "probability": 0.2, "signature": "010"},
    {"name": "a", "probability": 0.2, "signature": "100"},
    {"name": "b", "probability": 0.1, "signature": "001"}
  ],
  "durations": [[0, 1, 2], [1, 0, 3], [2, 3, 0]]
}"#;

/// T1 with two poses (P1a far from home, P1b near), T2 with one.
const POSES: &str = r#"{
  "name": "ps",
  "tasks": ["T1", "T2"],
  "faults": [
    {"name": "ok", "probability": 0.6, "signature": "00"},
    {"name": "a", "probability": 0.3, "signature": "10"},
    {"name": "b", "probability": 0.1, "signature": "11"}
  ],
  "poses": [{"name": "P1a", "task": "T1"}, {"name": "P1b", "task": "T1"}, {"name": "P2", "task": "T2"}],
  "durations": [[0, 5, 1, 2], [5, 0, 1, 1], [1, 1, 0, 3], [2, 1, 3, 0]]
}"#;

fn p() -> &'static Path {
    Path::new("x.json")
}

fn load(text: &str) -> Instance {
    instance_from_str(text, p(), Default::default()).unwrap().0
}

fn err(text: &str) -> String {
    instance_from_str(text, p(), Default::default())
        .unwrap_err()
        .to_string()
}

#[test]
fn the_position_api_prices_a_stationary_task_in_place() {
    let inst = load(STATIONARY);
    assert_eq!(inst.n_positions(), 3);
    assert_eq!(inst.position_of(0), Some(1));
    assert_eq!(inst.position_of(1), None);
    assert_eq!(inst.position_of(2), Some(2));
    assert_eq!(inst.stationary_duration(1), Some(4.0));
    assert_eq!(inst.cost(2, 1), 4.0);
    assert_eq!(
        inst.after(2, 1),
        2,
        "a stationary task leaves the robot in place"
    );
    assert_eq!(inst.cost(1, 2), 3.0);
    assert_eq!(inst.after(0, 2), 2);
    assert_eq!(inst.return_cost(0), 0.0);
    assert_eq!(inst.position_name(2), "T2");
}

#[test]
fn the_evaluator_prices_stationary_tasks_from_the_last_position() {
    let inst = load(STATIONARY);
    // T1 first; on pass PC (at T1's position), then T2 from T1's position.
    let tree = r#"{"tree": {"task": "T1", "fail": {"fault": "a"},
        "pass": {"task": "PC", "fail": {"fault": "soft"},
                 "pass": {"task": "T2", "pass": {"fault": "ok"}, "fail": {"fault": "b"}}}}}"#;
    let tf = tree_file_from_str(&inst, tree, p()).unwrap();
    let e = evaluate(&inst, &tf.tree).unwrap();
    // a: 1 + 1 = 2; soft: 1 + 4 + back from T1 (1) = 6; ok, b: 1 + 4 + 3 + 2 = 10.
    assert_eq!(e.durations, vec![10.0, 6.0, 2.0, 10.0]);
    // PC first, from home: the robot never leaves for `soft`, which costs 4.
    let tree = r#"{"tree": {"task": "PC", "fail": {"fault": "soft"},
        "pass": {"task": "T1", "fail": {"fault": "a"},
                 "pass": {"task": "T2", "pass": {"fault": "ok"}, "fail": {"fault": "b"}}}}}"#;
    let tf = tree_file_from_str(&inst, tree, p()).unwrap();
    let e = evaluate(&inst, &tf.tree).unwrap();
    assert_eq!(e.durations, vec![10.0, 4.0, 6.0, 10.0]);
    let (v, t) = brute_force(&inst).unwrap();
    assert!((evaluate(&inst, &t).unwrap().expected_duration - v).abs() < 1e-12);
    assert!(v <= e.expected_duration + 1e-12);
}

#[test]
fn the_evaluator_prices_a_pose_tree_from_the_chosen_pose() {
    let inst = load(POSES);
    assert!(inst.has_poses());
    let near = r#"{"tree": {"task": "T1", "pose": "P1b", "pass": {"fault": "ok"},
        "fail": {"task": "T2", "pose": "P2", "pass": {"fault": "a"}, "fail": {"fault": "b"}}}}"#;
    let tf = tree_file_from_str(&inst, near, p()).unwrap();
    let e = evaluate(&inst, &tf.tree).unwrap();
    // ok: home->P1b 1 + back 1 = 2; a, b: 1 + P1b->P2 3 + back 2 = 6.
    assert_eq!(e.durations, vec![2.0, 6.0, 6.0]);
    let far = near.replace("P1b", "P1a");
    let tf = tree_file_from_str(&inst, &far, p()).unwrap();
    let e = evaluate(&inst, &tf.tree).unwrap();
    // ok: 5 + 5; a, b: 5 + 1 + 2.
    assert_eq!(e.durations, vec![10.0, 8.0, 8.0]);
    let (v, t) = brute_force(&inst).unwrap();
    assert!((evaluate(&inst, &t).unwrap().expected_duration - v).abs() < 1e-12);
    assert!((v - (0.6 * 2.0 + 0.4 * 6.0)).abs() < 1e-12, "{v}");
}

fn tree_err(inst_text: &str, tree: &str) -> TreeError {
    let inst = load(inst_text);
    match tree_file_from_str(&inst, tree, p()) {
        Ok(tf) => evaluate(&inst, &tf.tree).unwrap_err(),
        Err(diagseq_core::Error::Tree { error, .. }) => error,
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn a_vertex_may_omit_the_pose_of_a_task_that_has_only_one() {
    let inst = load(POSES);
    let named = r#"{"tree": {"task": "T1", "pose": "P1b", "pass": {"fault": "ok"},
        "fail": {"task": "T2", "pose": "P2", "pass": {"fault": "a"}, "fail": {"fault": "b"}}}}"#;
    let omitted = r#"{"tree": {"task": "T1", "pose": "P1b", "pass": {"fault": "ok"},
        "fail": {"task": "T2", "pass": {"fault": "a"}, "fail": {"fault": "b"}}}}"#;
    let value = |t: &str| {
        let tf = tree_file_from_str(&inst, t, p()).unwrap();
        evaluate(&inst, &tf.tree).unwrap().durations
    };
    // T1 from P1b (1 from home), T2 from P2 (3 from P1b), home from P2 (2)
    // or from P1b (1).
    assert_eq!(value(omitted), vec![2.0, 6.0, 6.0]);
    assert_eq!(value(omitted), value(named));
}

#[test]
fn every_pose_tree_error_is_one_line_naming_the_vertex() {
    let other = r#"{"tree": {"task": "T1", "pose": "P2", "pass": {"fault": "ok"},
        "fail": {"task": "T2", "pose": "P2", "pass": {"fault": "a"}, "fail": {"fault": "b"}}}}"#;
    let e = tree_err(POSES, other);
    assert!(
        matches!(e, TreeError::PoseOfOtherTask { ref at, .. } if at == "tree"),
        "{e}"
    );
    // T1 has two poses: its vertex must name one.
    let missing = r#"{"tree": {"task": "T1", "pass": {"fault": "ok"},
        "fail": {"task": "T2", "pose": "P2", "pass": {"fault": "a"}, "fail": {"fault": "b"}}}}"#;
    let e = tree_err(POSES, missing);
    assert!(
        matches!(e, TreeError::MissingPose { ref at, .. } if at == "tree"),
        "{e}"
    );
    let unknown = missing.replace(r#""task": "T1","#, r#""task": "T1", "pose": "P9","#);
    assert!(matches!(
        tree_err(POSES, &unknown),
        TreeError::UnknownPose { .. }
    ));
    let on_plain = r#"{"tree": {"task": "T1", "pose": "P1a", "pass": {"task": "PC",
        "pass": {"task": "T2", "pass": {"fault": "ok"}, "fail": {"fault": "b"}},
        "fail": {"fault": "soft"}}, "fail": {"fault": "a"}}}"#;
    let e = tree_err(STATIONARY, on_plain);
    assert!(matches!(e, TreeError::PoseWithoutPoses { .. }), "{e}");
    let stationary_poses = r#"{"name": "sp", "tasks": ["T1", "PC"], "stationary": {"PC": 2},
        "faults": [{"name": "ok", "probability": 0.5, "signature": "00"},
                   {"name": "s", "probability": 0.25, "signature": "01"},
                   {"name": "a", "probability": 0.25, "signature": "10"}],
        "poses": [{"name": "P1", "task": "T1"}], "durations": [[0, 1], [1, 0]]}"#;
    let posed = r#"{"tree": {"task": "PC", "pose": "P1", "fail": {"fault": "s"},
        "pass": {"task": "T1", "pose": "P1", "pass": {"fault": "ok"}, "fail": {"fault": "a"}}}}"#;
    let e = tree_err(stationary_poses, posed);
    assert!(
        matches!(e, TreeError::PoseOnStationary { ref at, .. } if at == "tree"),
        "{e}"
    );
    for e in [e.to_string(), tree_err(POSES, other).to_string()] {
        assert!(!e.contains('\n'), "{e}");
    }
    // Without the pose on PC the same tree is valid: PC costs 2 at home.
    let inst = load(stationary_poses);
    let tf = tree_file_from_str(&inst, &posed.replacen(", \"pose\": \"P1\"", "", 1), p()).unwrap();
    let e = evaluate(&inst, &tf.tree).unwrap();
    assert_eq!(e.durations, vec![4.0, 2.0, 4.0]);
}

#[test]
fn every_new_validation_error_names_the_field_and_value() {
    let cases: Vec<(String, &str)> = vec![
        (
            STATIONARY.replace("{\"PC\": 4.0}", "{\"PZ\": 4.0}"),
            "stationary.PZ: unknown task",
        ),
        (
            STATIONARY.replace("{\"PC\": 4.0}", "{\"PC\": -1}"),
            "stationary.PC = -1",
        ),
        (
            STATIONARY.replace("{\"PC\": 4.0}", "{\"PC\": 1, \"PC\": 2}"),
            "stationary: name \"PC\" is used twice",
        ),
        (
            STATIONARY.replace(
                "[[0, 1, 2], [1, 0, 3], [2, 3, 0]]",
                "[[0, 1, 2, 3], [1, 0, 3, 3], [2, 3, 0, 3], [3, 3, 3, 0]]",
            ),
            "stationary tasks [\"PC\"] have no row or column: expected 3",
        ),
        (
            STATIONARY.replace("[[0, 1, 2], [1, 0, 3], [2, 3, 0]]", "[[0, 1], [1, 0]]"),
            "durations: has 2 rows, expected 3 (home + the 2 robotic tasks",
        ),
        (
            POSES.replace("\"P2\", \"task\": \"T2\"", "\"P2\", \"task\": \"T9\""),
            "poses[2].task = \"T9\": unknown task",
        ),
        (
            POSES.replace(
                "{\"name\": \"P2\", \"task\": \"T2\"}",
                "{\"name\": \"P2\", \"task\": \"T1\"}",
            ),
            "poses: task \"T2\" has no pose",
        ),
        (
            POSES.replace("\"P1b\"", "\"P1a\""),
            "poses: name \"P1a\" is used twice",
        ),
        (
            POSES.replace(
                "[[0, 5, 1, 2], [5, 0, 1, 1], [1, 1, 0, 3], [2, 1, 3, 0]]",
                "[[0, 1, 2], [1, 0, 3], [2, 3, 0]]",
            ),
            "durations: has 3 rows, expected 4 (home + the 3 poses in file order)",
        ),
        (
            POSES.replace("[5, 0, 1, 1]", "[5, 0, -1, 1]"),
            "durations[1][2] = -1",
        ),
        (
            STATIONARY.replace(
                "\"tasks\"",
                "\"poses\": [{\"name\": \"Q\", \"task\": \"PC\"}], \"tasks\"",
            ),
            "poses[0].task = \"PC\": \"PC\" is a stationary task",
        ),
    ];
    for (text, want) in cases {
        let e = err(&text);
        assert!(e.contains(want), "{e}\n  expected: {want}");
        assert!(!e.contains('\n'), "{e}");
    }
    let bad = STATIONARY.replace("{\"PC\": 4.0}", "{\"PC\": -1}");
    let data = diagseq_core::json::instance_data_from_str(&bad, p()).unwrap();
    assert!(matches!(
        Instance::new(data, Default::default()).unwrap_err(),
        ValidationError::BadStationaryDuration { .. }
    ));
}

#[test]
fn instances_with_poses_and_stationary_tasks_round_trip_in_json_and_csv() {
    for text in [STATIONARY, POSES] {
        let a = load(text);
        let out = instance_to_string(&a);
        let b = load(&out);
        assert_eq!(out, instance_to_string(&b));
        assert_eq!(a.to_data().poses, b.to_data().poses);
        assert_eq!(a.stationary(), b.stationary());
        let (s, d) = diagseq_core::csvform::instance_to_csv(&a);
        let data = diagseq_core::csvform::instance_data_from_csv(
            a.name(),
            Path::new("s.csv"),
            &s,
            Path::new("d.csv"),
            &d,
        )
        .unwrap();
        let c = Instance::new(data, Default::default()).unwrap().0;
        assert_eq!(instance_to_string(&c), out, "{d}");
    }
}

#[test]
fn the_pose_example_tree_is_optimal_by_brute_force() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let (inst, _) =
        diagseq_core::json::read_instance(&root.join("pcb-poses.json"), Default::default())
            .unwrap();
    let (v, tree) = brute_force(&inst).unwrap();
    if std::env::var("WRITE_POSE_EXAMPLE").is_ok() {
        let text =
            diagseq_core::json::tree_file_to_string(&inst, "exact", v, &Default::default(), &tree);
        std::fs::write(root.join("pcb-poses.tree.json"), text).unwrap();
    }
    let tf = diagseq_core::json::read_tree(&inst, &root.join("pcb-poses.tree.json")).unwrap();
    let e = evaluate(&inst, &tf.tree).unwrap();
    assert!(
        (e.expected_duration - v).abs() <= 1e-12,
        "{} vs {v}",
        e.expected_duration
    );
    assert_eq!(tf.expected_duration, Some(e.expected_duration));
    assert!(tf.tree.has_poses());
}

#[test]
fn a_walk_tells_the_robot_the_pose_and_prices_each_step_from_the_last_one() {
    use diagseq_core::walk::{Position, TaskOutcome, Walk};
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let (inst, _) =
        diagseq_core::json::read_instance(&root.join("pcb-poses.json"), Default::default())
            .unwrap();
    let tf = diagseq_core::json::read_tree(&inst, &root.join("pcb-poses.tree.json")).unwrap();
    let mut walk = Walk::new(&inst, &tf.tree).unwrap();
    let Position::Next(n) = walk.position() else {
        panic!("a task first")
    };
    assert_eq!(n.pose.and_then(|p| inst.pose_name(p)), Some("P1"));
    walk.record(TaskOutcome::Pass).unwrap();
    let Position::Next(n) = walk.position() else {
        panic!("T2 next")
    };
    assert_eq!(n.pose.and_then(|p| inst.pose_name(p)), Some("P2b"));
    assert_eq!((inst.position_name(n.from), n.step_time), ("P1", 1.5));
    walk.record(TaskOutcome::Pass).unwrap();
    let Position::Next(n) = walk.position() else {
        panic!("the power cycle next")
    };
    assert_eq!(
        (n.pose, inst.position_name(n.from), n.step_time),
        (None, "P2b", 4.0)
    );
    walk.record(TaskOutcome::Fail).unwrap();
    // F5: home -> P1 (2) -> P2b (1.5) -> power cycle (4) -> home from P2b (2.5).
    assert_eq!(walk.elapsed(), 10.0);
}
