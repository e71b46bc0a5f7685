use super::*;

/// Tasks A (poses A1, A2), B (pose B1) and the stationary task S.
fn data(f3: &str) -> InstanceData {
    InstanceData {
        name: "hand".into(),
        tasks: vec!["A".into(), "B".into(), "S".into()],
        faults: vec![
            ("F1".into(), 0.3, "100".into()),
            ("F2".into(), 0.3, "010".into()),
            ("F3".into(), 0.2, f3.into()),
            ("F4".into(), 0.2, "000".into()),
        ],
        durations: vec![
            vec![0.0, 5.0, 1.0, 2.0],
            vec![5.0, 0.0, 3.0, 2.0],
            vec![1.0, 3.0, 0.0, 2.0],
            vec![2.0, 2.0, 2.0, 0.0],
        ],
        poses: Some(vec![
            ("A1".into(), "A".into()),
            ("A2".into(), "A".into()),
            ("B1".into(), "B".into()),
        ]),
        stationary: vec![("S".into(), 1.0)],
        ..InstanceData::default()
    }
}

#[test]
fn restricting_keeps_the_chosen_poses_and_their_submatrix() {
    let r = restrict(&data("011"), &[2, 1]).unwrap();
    assert_eq!(
        r.poses,
        Some(vec![("A2".into(), "A".into()), ("B1".into(), "B".into())])
    );
    assert_eq!(
        r.durations,
        vec![
            vec![0.0, 1.0, 2.0],
            vec![1.0, 0.0, 2.0],
            vec![2.0, 2.0, 0.0]
        ]
    );
    assert!(Instance::new(r, ValidateOptions::default()).is_ok());
    // Task A left without a pose: the restricted instance is refused.
    let bad = restrict(&data("011"), &[2]).unwrap();
    let err = Instance::new(bad, ValidateOptions::default()).unwrap_err();
    assert!(err.to_string().contains('A'), "{err}");
    // An instance without poses cannot be restricted.
    let plain = InstanceData {
        poses: None,
        ..data("011")
    };
    assert!(matches!(
        restrict(&plain, &[0]),
        Err(PoseStudyError::NoPoses)
    ));
}

#[test]
fn dropping_the_stationary_task_groups_the_faults_only_it_told_apart() {
    let (d, grouped) = drop_stationary(&data("011"));
    assert!(grouped && d.ambiguity_groups);
    assert_eq!(d.tasks, vec!["A".to_string(), "B".to_string()]);
    assert_eq!(d.faults[2].2, "01");
    assert!(d.stationary.is_empty());
    let (d, grouped) = drop_stationary(&data("111"));
    assert!(!grouped && !d.ambiguity_groups);
    assert!(Instance::new(d, ValidateOptions::default()).is_ok());
}

#[test]
fn choosing_is_never_worse_than_fixing_and_fixing_well_never_worse_than_the_first_pose() {
    for f3 in ["011", "111", "001"] {
        let row = compare(&data(f3), Method::Exact, &RunOptions::default()).unwrap();
        assert_eq!(row.status_choose, Status::Optimal);
        assert!(row.value_choose <= row.value_fixed + 1e-9, "{row:?}");
        assert!(row.value_fixed <= row.value_first + 1e-9, "{row:?}");
        // A1 is 5 from home, A2 is 1: the first pose costs time.
        assert!(row.saving_first > 0.0, "{row:?}");
        assert!((0.0..=1.0).contains(&row.p_stationary));
        assert!(row.mean_stationary >= row.p_stationary - 1e-12);
        if row.grouped_faults == 0 {
            // Every tree without S is a tree of the instance.
            assert!(
                row.value_choose <= row.value_no_stationary + 1e-9,
                "{row:?}"
            );
        }
    }
    // F3 = 011 is told from F2 only by S: the optimal tree must run it.
    let row = compare(&data("011"), Method::Exact, &RunOptions::default()).unwrap();
    assert_eq!(row.grouped_faults, 2);
    assert!(row.p_stationary >= 0.5 - 1e-12, "{row:?}");
}

#[test]
fn an_instance_without_poses_is_refused() {
    let plain = InstanceData {
        poses: None,
        durations: vec![
            vec![0.0, 1.0, 2.0],
            vec![1.0, 0.0, 2.0],
            vec![2.0, 2.0, 0.0],
        ],
        ..data("011")
    };
    let err = compare(&plain, Method::Exact, &RunOptions::default()).unwrap_err();
    assert!(err.to_string().contains("no poses field"), "{err}");
}
