use super::build::*;
use super::*;

fn data() -> InstanceData {
    InstanceData {
        name: "x".into(),
        tasks: vec!["A".into(), "B".into()],
        faults: vec![
            ("F1".into(), 0.5, "00".into()),
            ("F2".into(), 0.3, "01".into()),
            ("F3".into(), 0.2, "11".into()),
        ],
        durations: uniform_durations(2, 1.0),
        extra: Map::new(),
        ..InstanceData::default()
    }
}

fn err(d: InstanceData) -> ValidationError {
    Instance::new(d, ValidateOptions::default()).unwrap_err()
}

#[test]
fn a_valid_instance_is_accepted_and_splits_by_signature() {
    let (inst, notes) = Instance::new(data(), ValidateOptions::default()).unwrap();
    assert!(notes.is_empty());
    let all = inst.all_faults();
    let (pass, fail) = inst.split(&all, 1);
    assert_eq!(pass.iter().collect::<Vec<_>>(), vec![0]);
    assert_eq!(fail.iter().collect::<Vec<_>>(), vec![1, 2]);
    assert!(inst.splits(&all, 0));
    assert!(!inst.splits(&fail, 1));
    assert!((inst.probability(&fail) - 0.5).abs() < 1e-12);
}

#[test]
fn every_validation_error_kind_is_reported() {
    let mut d = data();
    d.tasks.clear();
    assert_eq!(err(d), ValidationError::NoTasks);
    let mut d = data();
    d.faults.clear();
    assert_eq!(err(d), ValidationError::NoFaults);
    let mut d = data();
    d.tasks[1] = "A".into();
    assert!(matches!(
        err(d),
        ValidationError::DuplicateName { field: "tasks", .. }
    ));
    let mut d = data();
    d.faults[2].0 = "F1".into();
    assert!(matches!(
        err(d),
        ValidationError::DuplicateName {
            field: "faults",
            ..
        }
    ));
    let mut d = data();
    d.tasks[0] = " ".into();
    assert!(matches!(err(d), ValidationError::EmptyName { .. }));
    let mut d = data();
    d.faults[1].2 = "011".into();
    assert!(matches!(
        err(d),
        ValidationError::SignatureLength {
            index: 1,
            len: 3,
            ..
        }
    ));
    let mut d = data();
    d.faults[1].2 = "0y".into();
    assert!(matches!(
        err(d),
        ValidationError::SignatureCharacter {
            found: 'y',
            position: 1,
            ..
        }
    ));
    // A don't-care signature of the wrong length is quoted as written.
    let mut d = data();
    d.faults[1].2 = "0x".into();
    d.faults[0].2 = "01x".into();
    let e = err(d);
    assert!(
        matches!(&e, ValidationError::SignatureLength { index: 0, value, .. } if value == "01x"),
        "{e}"
    );
    let mut d = data();
    d.faults[2].2 = "01".into();
    let e = err(d);
    assert!(e.to_string().contains("\"F2\"") && e.to_string().contains("\"F3\""));
    let mut d = data();
    d.faults[0].1 = f64::NAN;
    assert!(matches!(
        err(d),
        ValidationError::BadProbability { index: 0, .. }
    ));
    let mut d = data();
    d.faults[0].1 = -0.5;
    assert!(matches!(err(d), ValidationError::BadProbability { .. }));
    let mut d = data();
    d.faults[0].1 = 0.6;
    assert!(matches!(err(d), ValidationError::ProbabilitySum { .. }));
    let mut d = data();
    d.durations.pop();
    assert!(matches!(
        err(d),
        ValidationError::DurationRows { rows: 2, .. }
    ));
    let mut d = data();
    d.durations[1].pop();
    assert!(matches!(
        err(d),
        ValidationError::DurationRowLength { row: 1, .. }
    ));
    let mut d = data();
    d.durations[1][2] = -1.0;
    assert!(matches!(
        err(d),
        ValidationError::BadDuration { row: 1, col: 2, .. }
    ));
    let mut d = data();
    d.durations[0][1] = f64::INFINITY;
    assert!(matches!(err(d), ValidationError::BadDuration { .. }));
    let mut d = data();
    d.tasks.pop();
    d.durations = uniform_durations(1, 1.0);
    for f in &mut d.faults {
        f.2.pop();
    }
    assert!(matches!(
        err(d),
        ValidationError::TooManyFaults {
            faults: 3,
            tasks: 1
        }
    ));
}

#[test]
fn normalise_rescales_and_says_so() {
    let mut d = data();
    d.faults[0].1 = 1.5;
    let (inst, notes) = Instance::new(d, ValidateOptions { normalise: true }).unwrap();
    assert_eq!(notes.len(), 1);
    let s: f64 = inst.probabilities().iter().sum();
    assert!((s - 1.0).abs() < 1e-12);
    let mut d = data();
    for f in &mut d.faults {
        f.1 = 0.0;
    }
    assert!(matches!(
        Instance::new(d, ValidateOptions { normalise: true }).unwrap_err(),
        ValidationError::CannotNormalise { .. }
    ));
}

#[test]
fn triangle_violations_are_listed_and_closure_repairs_them_on_request() {
    let mut d = data();
    d.durations[0][2] = 5.0; // home->B 5 > home->A 1 + A->B 1
    let (inst, _) = Instance::new(d, ValidateOptions::default()).unwrap();
    let v = inst.triangle_violations();
    assert!(v
        .iter()
        .any(|v| v.from == 0 && v.to == 2 && v.direct == 5.0));
    assert_eq!(inst.t(0, 2), 5.0, "data is never changed silently");
    let fixed = inst.metric_closure();
    assert!(fixed.triangle_violations().is_empty());
    assert_eq!(fixed.t(0, 2), 2.0);
}

/// A group by its links is every fault of the same signature, in file
/// order, from any of its members (the links cost the group's size, the
/// definition K: tree files with thousands of group leaves took seconds).
#[test]
fn a_group_is_every_fault_of_its_signature() {
    for seed in 1..6u64 {
        let mut g = crate::generator::GeneratorConfig::new(6, 40, seed);
        g.groups = 12;
        let inst = crate::generator::generate(&g, 1).unwrap();
        assert!(inst.has_groups());
        for k in 0..inst.n_faults() {
            let sig = &inst.faults()[k].signature;
            let want: Vec<usize> = (0..inst.n_faults())
                .filter(|&j| &inst.faults()[j].signature == sig)
                .collect();
            let got: Vec<usize> = inst.group(k).iter().collect();
            assert_eq!(got, want, "seed {seed} fault {k}");
        }
    }
}
