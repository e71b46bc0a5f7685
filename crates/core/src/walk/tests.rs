use super::*;
use crate::instance::build::instance;

/// pcb4: fault-free, two broken parts, a dead board.
fn pcb4() -> Instance {
    crate::instance::build::pcb4()
}

/// The optimal tree: T1? pass -> T2? (pass F1, fail T3? (pass F3, fail F2)); fail -> F4.
fn optimal() -> PolicyTree {
    let mut b = PolicyTree::builder();
    let (f1, f2, f3, f4) = (b.leaf(0), b.leaf(1), b.leaf(2), b.leaf(3));
    let t3 = b.test(2, f3, f2);
    let t2 = b.test(1, f1, t3);
    let root = b.test(0, t2, f4);
    b.finish(root)
}

fn next_task(w: &Walk<'_>) -> usize {
    match w.position() {
        Position::Next(n) => n.task,
        other => panic!("expected a next task, got {other:?}"),
    }
}

#[test]
fn every_signature_walks_to_its_fault_with_the_evaluated_duration() {
    let (inst, tree) = (pcb4(), optimal());
    let e = evaluate(&inst, &tree).unwrap();
    for (k, f) in inst.faults().iter().enumerate() {
        let mut w = Walk::new(&inst, &tree).unwrap();
        while let Position::Next(n) = w.position() {
            w.record(TaskOutcome::from_fails(f.signature[n.task]))
                .unwrap();
        }
        assert_eq!(
            w.position(),
            Position::Diagnosis(Diagnosis { faults: vec![k] })
        );
        assert_eq!(w.elapsed(), e.durations[k], "{}", f.name);
        assert_eq!(w.expected_remaining(), Some(0.0));
        assert_eq!(w.path().len(), e.depths[k]);
    }
}

#[test]
fn the_root_state_expects_the_trees_duration_and_the_priors() {
    let (inst, tree) = (pcb4(), optimal());
    let w = Walk::new(&inst, &tree).unwrap();
    let e = evaluate(&inst, &tree).unwrap();
    assert!((w.expected_remaining().unwrap() - e.expected_duration).abs() < 1e-12);
    let (pass, fail) = w.outcome_probabilities().unwrap();
    assert!((fail - 0.15).abs() < 1e-12 && (pass - 0.85).abs() < 1e-12);
    let post: Vec<usize> = w.posterior().iter().map(|p| p.0).collect();
    assert_eq!(post, vec![0, 1, 2, 3]);
    assert_eq!(next_task(&w), 0);
}

#[test]
fn outcomes_update_the_posterior_and_the_remaining_time() {
    let (inst, tree) = (pcb4(), optimal());
    let mut w = Walk::new(&inst, &tree).unwrap();
    w.record(TaskOutcome::Pass).unwrap(); // T1 pass: F1, F2, F3 left
    w.record(TaskOutcome::Fail).unwrap(); // T2 fail: F2, F3 left
    let post = w.posterior();
    assert_eq!(post.len(), 2);
    assert_eq!(post[0].0, 1);
    assert!((post[0].1.unwrap() - 0.25 / 0.45).abs() < 1e-12);
    assert_eq!(next_task(&w), 2);
    // elapsed home->T1 (2) + T1->T2 (1.5); T2->T3 (1) then T3 -> home (3).
    assert_eq!(w.elapsed(), 3.5);
    assert!((w.expected_remaining().unwrap() - 4.0).abs() < 1e-12);
    let (_, fail) = w.outcome_probabilities().unwrap();
    assert!((fail - 0.25 / 0.45).abs() < 1e-12);
}

#[test]
fn undo_returns_exactly_to_the_state_before() {
    let (inst, tree) = (pcb4(), optimal());
    let mut w = Walk::new(&inst, &tree).unwrap();
    w.record(TaskOutcome::Pass).unwrap();
    let before = (w.position(), w.posterior(), w.elapsed(), w.path().to_vec());
    w.record(TaskOutcome::Fail).unwrap();
    w.record(TaskOutcome::Pass).unwrap();
    assert!(matches!(w.position(), Position::Diagnosis(_)));
    assert!(w.undo() && w.undo());
    assert_eq!(
        before,
        (w.position(), w.posterior(), w.elapsed(), w.path().to_vec())
    );
    assert!(w.undo());
    assert!(!w.undo(), "the root cannot be undone");
    assert_eq!(w.n_recorded(), 0);
}

#[test]
fn named_outcomes_in_any_order_follow_the_tree() {
    let (inst, tree) = (pcb4(), optimal());
    let e = evaluate(&inst, &tree).unwrap();
    // F2's outcomes, the off-path T4 first and the tree's T1 last.
    let o = Outcomes::parse(&inst, "T4=pass, T3=fail,T2=1,T1=p").unwrap();
    let mut w = Walk::new(&inst, &tree).unwrap();
    o.apply(&mut w).unwrap();
    assert_eq!(
        w.position(),
        Position::Diagnosis(Diagnosis { faults: vec![1] })
    );
    assert_eq!(w.elapsed(), e.durations[1]);
    assert_eq!(outcomes_key(&inst, w.path()), "T1=pass,T2=fail,T3=fail");
    assert_eq!(outcomes_key(&inst, w.extra()), "T4=pass");
}

#[test]
fn an_off_path_outcome_narrows_the_possible_faults() {
    let (inst, tree) = (pcb4(), optimal());
    let mut w = Walk::new(&inst, &tree).unwrap();
    w.record_task(2, TaskOutcome::Fail).unwrap(); // T3 fails: F2 or F4
    assert_eq!(next_task(&w), 0, "the tree still asks T1");
    let names: Vec<usize> = w.posterior().iter().map(|p| p.0).collect();
    assert_eq!(names, vec![1, 3]);
    w.record(TaskOutcome::Pass).unwrap(); // T1 pass: F2; the tree asks T2 next
    assert_eq!(next_task(&w), 1);
    assert_eq!(w.posterior(), vec![(1, Some(1.0))]);
}

#[test]
fn outcomes_no_fault_explains_are_a_contradiction_naming_each_outcome() {
    let (inst, tree) = (pcb4(), optimal());
    let mut w = Walk::new(&inst, &tree).unwrap();
    w.record(TaskOutcome::Fail).unwrap(); // T1 fail: F4
    w.record_task(3, TaskOutcome::Pass).unwrap(); // but T4 passes: F4 fails it
    let Position::Contradiction(c) = w.position() else {
        panic!("expected a contradiction, got {:?}", w.position());
    };
    assert_eq!(inst.fault_names(&c.before_last), vec!["F4"]);
    let msg = c.message(&inst);
    assert!(msg.contains("T1=fail,T4=pass"), "{msg}");
    assert!(msg.contains("T1=fail rules out F1 F2 F3"), "{msg}");
    assert!(msg.contains("T4=pass rules out F4"), "{msg}");
    assert_eq!(w.record(TaskOutcome::Pass), Err(WalkError::Contradicted));
    // Given in one piece, the outcomes stop at the contradiction.
    let mut v = Walk::new(&inst, &tree).unwrap();
    let o = Outcomes::parse(&inst, "T1=fail,T4=pass,T2=fail").unwrap();
    assert_eq!(o.apply(&mut v), Ok(2));
    assert_eq!(v.position(), w.position());
    assert_eq!(w.expected_remaining(), None);
    assert!(w.undo());
    assert_eq!(
        w.position(),
        Position::Diagnosis(Diagnosis { faults: vec![3] })
    );
}

#[test]
fn repeated_and_surplus_outcomes_are_errors() {
    let (inst, tree) = (pcb4(), optimal());
    let mut w = Walk::new(&inst, &tree).unwrap();
    w.record_task(3, TaskOutcome::Pass).unwrap();
    let e = w.record_task(3, TaskOutcome::Fail).unwrap_err();
    assert!(
        e.to_string()
            .contains("\"T4\" already has the outcome pass"),
        "{e}"
    );
    // T1 fail leaves F4 only, which T4=pass has ruled out.
    w.record(TaskOutcome::Fail).unwrap();
    assert!(matches!(w.position(), Position::Contradiction(_)));
    let mut w = Walk::new(&inst, &tree).unwrap();
    let o = Outcomes::parse(&inst, "fp").unwrap();
    let e = o.apply(&mut w).unwrap_err();
    assert_eq!(e, WalkError::Finished { fault: "F4".into() });
    assert!(matches!(
        Outcomes::parse(&inst, "T9=pass"),
        Err(WalkError::UnknownTask { .. })
    ));
    assert!(matches!(
        Outcomes::parse(&inst, "T1=maybe"),
        Err(WalkError::BadOutcome { .. })
    ));
    assert!(matches!(
        Outcomes::parse(&inst, "px"),
        Err(WalkError::NotOutcomes { .. })
    ));
    assert!(matches!(
        Outcomes::parse(&inst, "T1"),
        Err(WalkError::NotOutcomes { .. })
    ));
    assert!(matches!(
        Outcomes::parse(&inst, "T1=pass,T2"),
        Err(WalkError::MissingOutcome { .. })
    ));
}

/// pcb4 with tasks named `a,b`, `x=y`, `back\` and ` sp ` (every one a
/// valid name: non-empty, unique).
fn odd_names() -> Instance {
    let mut data = crate::json::instance_data_from_str(
        &crate::json::instance_to_string(&pcb4()),
        std::path::Path::new("pcb4.json"),
    )
    .unwrap();
    data.tasks = ["a,b", "x=y", "back\\", " sp "].map(String::from).to_vec();
    Instance::new(data, crate::ValidateOptions::default())
        .unwrap()
        .0
}

#[test]
fn every_valid_task_name_can_be_written_in_the_outcomes_syntax() {
    let inst = odd_names();
    let obs = |task, outcome| Observation { task, outcome };
    let (p, f) = (TaskOutcome::Pass, TaskOutcome::Fail);
    let all = vec![obs(0, p), obs(1, f), obs(2, f), obs(3, p)];
    // Escaped commas; the last `=` splits; `\\` is one backslash.
    let o = Outcomes::parse(&inst, "a\\,b=pass,x=y=fail,back\\\\=1, sp =p").unwrap();
    assert_eq!(o, Outcomes::Named(all.clone()));
    // The key writes the names so that it reads back as the same outcomes.
    let key = outcomes_key(&inst, &all);
    assert_eq!(key, "a\\,b=pass,x\\=y=fail,back\\\\=fail, sp =pass");
    assert_eq!(
        Outcomes::parse(&inst, &key).unwrap(),
        Outcomes::Named(all.clone())
    );
    // One item per `--outcome`: verbatim up to the last `=`, no escapes.
    let each = ["a,b=pass", "x=y=fail", "back\\=fail", " sp =pass"];
    assert_eq!(
        Outcomes::parse_each(&inst, &each).unwrap(),
        Outcomes::Named(all)
    );
    // An unknown name is named, without the escapes.
    assert_eq!(
        Outcomes::parse(&inst, "a=pass").unwrap_err(),
        WalkError::UnknownTask { name: "a".into() }
    );
    assert_eq!(
        Outcomes::parse_each(&inst, &["a,c=pass"]).unwrap_err(),
        WalkError::UnknownTask { name: "a,c".into() }
    );
    assert!(matches!(
        Outcomes::parse_each(&inst, &["a,b"]),
        Err(WalkError::MissingOutcome { .. })
    ));
}

#[test]
fn a_diagnosis_of_prior_zero_expects_no_time_to_come() {
    let inst = instance(
        "z",
        &["00", "01", "11"],
        &[1.0, 0.0, 0.0],
        crate::instance::build::uniform_durations(2, 1.0),
    )
    .unwrap();
    let mut b = PolicyTree::builder();
    let (a, c, d) = (b.leaf(0), b.leaf(1), b.leaf(2));
    let t1 = b.test(0, c, d);
    let root = b.test(1, a, t1);
    let tree = b.finish(root);
    let mut w = Walk::new(&inst, &tree).unwrap();
    w.record(TaskOutcome::Fail).unwrap();
    w.record(TaskOutcome::Pass).unwrap();
    assert!(matches!(w.position(), Position::Diagnosis(_)));
    assert_eq!(w.expected_remaining(), Some(0.0));
    let mut w = Walk::new(&inst, &tree).unwrap();
    let rows = lookup_table(&mut w).unwrap();
    for r in &rows {
        if let Position::Diagnosis(_) = r.position {
            assert_eq!(r.expected_remaining, Some(0.0), "{r:?}");
        }
    }
}

#[test]
fn faults_of_prior_zero_leave_the_posterior_undefined_not_nan() {
    let inst = instance(
        "z",
        &["00", "01", "11"],
        &[1.0, 0.0, 0.0],
        crate::instance::build::uniform_durations(2, 1.0),
    )
    .unwrap();
    let mut b = PolicyTree::builder();
    let (a, c, d) = (b.leaf(0), b.leaf(1), b.leaf(2));
    let t1 = b.test(0, c, d);
    let root = b.test(1, a, t1);
    let tree = b.finish(root);
    let mut w = Walk::new(&inst, &tree).unwrap();
    w.record(TaskOutcome::Fail).unwrap();
    assert_eq!(w.posterior(), vec![(1, None), (2, None)]);
    assert_eq!(w.outcome_probabilities(), None);
    assert_eq!(w.expected_remaining(), None);
}

#[test]
fn a_single_fault_is_diagnosed_at_once_in_no_time() {
    let inst = instance(
        "one",
        &["01"],
        &[1.0],
        crate::instance::build::uniform_durations(2, 3.0),
    )
    .unwrap();
    let tree = PolicyTree::leaf(0);
    let w = Walk::new(&inst, &tree).unwrap();
    assert_eq!(
        w.position(),
        Position::Diagnosis(Diagnosis { faults: vec![0] })
    );
    assert_eq!(w.elapsed(), 0.0);
}

#[test]
fn an_invalid_tree_is_refused() {
    let inst = pcb4();
    let tree = PolicyTree::leaf(0);
    assert!(matches!(
        Walk::new(&inst, &tree),
        Err(WalkError::Tree(TreeError::AmbiguousLeaf { .. }))
    ));
}

#[test]
fn the_lookup_table_lists_every_vertex_once_and_links_the_children() {
    let (inst, tree) = (pcb4(), optimal());
    let e = evaluate(&inst, &tree).unwrap();
    let mut w = Walk::new(&inst, &tree).unwrap();
    let rows = lookup_table(&mut w).unwrap();
    assert_eq!(w.n_recorded(), 0, "the walk is left at the root");
    assert_eq!(rows.len(), 2 * inst.n_faults() - 1);
    let mut leaves = 0;
    for r in &rows {
        match &r.position {
            Position::Next(n) => {
                let (p, f) = (r.pass.unwrap(), r.fail.unwrap());
                for (child, o) in [(p, TaskOutcome::Pass), (f, TaskOutcome::Fail)] {
                    let mut path = r.path.clone();
                    path.push(Observation {
                        task: n.task,
                        outcome: o,
                    });
                    assert_eq!(rows[child].path, path);
                }
            }
            Position::Diagnosis(d) => {
                leaves += 1;
                assert_eq!(r.elapsed, e.durations[d.faults[0]]);
                assert_eq!(r.probability, inst.probabilities()[d.faults[0]]);
            }
            Position::Contradiction(_) => panic!("a valid tree has no contradiction"),
        }
    }
    assert_eq!(leaves, inst.n_faults());
    assert!((rows[0].expected_remaining.unwrap() - e.expected_duration).abs() < 1e-12);
}

#[test]
fn a_diagnosis_key_keeps_groups_and_names_with_separators_apart() {
    let mut data = crate::json::instance_data_from_str(
        &crate::json::instance_to_string(&pcb4()),
        std::path::Path::new("pcb4.json"),
    )
    .unwrap();
    for (f, name) in data
        .faults
        .iter_mut()
        .zip(["A", "B or C", "A or B,C", "x=y\\"])
    {
        f.0 = name.into();
    }
    let inst = Instance::new(data, crate::ValidateOptions::default())
        .unwrap()
        .0;
    assert_eq!(diagnosis_key(&inst, &[0, 1]), "A,B or C");
    assert_eq!(diagnosis_key(&inst, &[2]), "A or B\\,C");
    assert_eq!(diagnosis_key(&inst, &[3]), "x\\=y\\\\");
    assert_ne!(diagnosis_key(&inst, &[0, 1]), diagnosis_key(&inst, &[2]));
}
