//! Ambiguity groups and multiple faults in the core (SPEC 7.3, 7.4, 7.6):
//! validation, the tree format's group leaves, the evaluator, and the
//! expansion checked against brute force.

use diagseq_core::json::{
    instance_from_str, instance_to_string, tree_file_from_str, tree_to_value,
};
use diagseq_core::oracle::brute_force;
use diagseq_core::{evaluate, Instance, ValidateOptions};
use std::path::Path;

const GROUPS: &str = r#"{"name": "g", "tasks": ["A", "B"], "ambiguity_groups": true,
 "faults": [{"name": "ok", "probability": 0.4, "signature": "00"},
            {"name": "x", "probability": 0.3, "signature": "01"},
            {"name": "y", "probability": 0.2, "signature": "01"},
            {"name": "dead", "probability": 0.1, "signature": "11"}],
 "durations": [[0, 1, 2], [1, 0, 1.5], [2, 1.5, 0]]}"#;

fn load(text: &str) -> Instance {
    instance_from_str(text, Path::new("g.json"), ValidateOptions::default())
        .unwrap()
        .0
}

/// The evaluator's value of a tree given as JSON, or the error's message.
fn value(inst: &Instance, tree: &str) -> Result<f64, String> {
    let text = format!(r#"{{"instance": "{}", "tree": {tree}}}"#, inst.name());
    let tf = tree_file_from_str(inst, &text, Path::new("t.json")).map_err(|e| e.to_string())?;
    evaluate(inst, &tf.tree)
        .map(|e| e.expected_duration)
        .map_err(|e| e.to_string())
}

#[test]
fn identical_signatures_need_ambiguity_groups_and_the_error_says_so() {
    let text = GROUPS.replace("\"ambiguity_groups\": true,", "");
    let e = instance_from_str(&text, Path::new("g.json"), ValidateOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("\"x\" and \"y\"") && e.contains("\"ambiguity_groups\": true"),
        "{e}"
    );
}

#[test]
fn a_group_leaf_is_evaluated_for_each_member_and_round_trips() {
    let inst = load(GROUPS);
    assert!(inst.has_groups());
    // B first: pass -> ok alone; fail -> A splits {x, y} from dead.
    let t = r#"{"task": "B", "pass": {"fault": "ok"},
               "fail": {"task": "A", "pass": {"faults": ["y", "x"]}, "fail": {"fault": "dead"}}}"#;
    let v = value(&inst, t).unwrap();
    // ok: 2 + 2 = 4; x, y: 2 + 1.5 + 1 = 4.5; dead: 4.5.
    assert!(
        (v - (0.4 * 4.0 + 0.5 * 4.5 + 0.1 * 4.5)).abs() < 1e-12,
        "{v}"
    );
    let (best, bt) = brute_force(&inst).unwrap();
    assert!(best <= v + 1e-12);
    assert!((evaluate(&inst, &bt).unwrap().expected_duration - best).abs() < 1e-12);
    // Written back, the group leaf lists its members in file order.
    let text = format!(r#"{{"instance": "g", "tree": {t}}}"#);
    let tf = tree_file_from_str(&inst, &text, Path::new("t.json")).unwrap();
    let out = tree_to_value(&inst, &tf.tree).to_string();
    assert!(out.contains(r#"{"faults":["x","y"]}"#), "{out}");
    // The instance file keeps the flag.
    assert!(instance_to_string(&inst).contains("\"ambiguity_groups\": true"));
}

#[test]
fn bad_group_leaves_are_refused_naming_the_leaf() {
    let inst = load(GROUPS);
    // A group split across leaves: x without y.
    let e = value(
        &inst,
        r#"{"task": "B", "pass": {"fault": "ok"},
            "fail": {"task": "A", "pass": {"fault": "x"}, "fail": {"fault": "dead"}}}"#,
    )
    .unwrap_err();
    assert!(
        e.contains("tree.fail.pass") && e.contains("\"y\" has the same signature"),
        "{e}"
    );
    // A leaf mixing faults of different signatures.
    let e = value(
        &inst,
        r#"{"task": "B", "pass": {"fault": "ok"}, "fail": {"faults": ["x", "y", "dead"]}}"#,
    )
    .unwrap_err();
    assert!(e.contains("different signatures"), "{e}");
    // A group leaf where a task still splits the faults that reach it.
    let e = value(&inst, r#"{"faults": ["x", "y"]}"#).unwrap_err();
    assert!(e.contains("a leaf is missing"), "{e}");
    // A group named twice.
    let e = value(
        &inst,
        r#"{"task": "B", "pass": {"faults": ["x", "y"]},
            "fail": {"task": "A", "pass": {"faults": ["x", "y"]}, "fail": {"fault": "dead"}}}"#,
    )
    .unwrap_err();
    assert!(e.contains("tree.pass"), "{e}");
}

#[test]
fn max_faults_one_equals_the_single_fault_instance_with_odds_priors() {
    let p = [0.1, 0.25, 0.05, 0.4];
    let sigs = ["000", "011", "101", "111"];
    let faults = |probs: &[f64]| {
        sigs.iter()
            .zip(probs)
            .enumerate()
            .map(|(k, (s, q))| {
                format!(r#"{{"name": "F{k}", "probability": {q}, "signature": "{s}"}}"#)
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    let dur = "[[0, 1, 2, 3], [1.5, 0, 1, 2], [2, 1, 0, 1.2], [3, 2, 1, 0]]";
    let multi = load(&format!(
        r#"{{"name": "m", "tasks": ["A", "B", "C"], "max_faults": 1, "faults": [{}], "durations": {dur}}}"#,
        faults(&p)
    ));
    let odds: Vec<f64> = p.iter().map(|q| q / (1.0 - q)).collect();
    let total: f64 = odds.iter().sum();
    let single = load(&format!(
        r#"{{"name": "m", "tasks": ["A", "B", "C"], "faults": [{}], "durations": {dur}}}"#,
        faults(&odds.iter().map(|o| o / total).collect::<Vec<_>>())
    ));
    let (a, _) = brute_force(&multi).unwrap();
    let (b, _) = brute_force(&single).unwrap();
    assert!((a - b).abs() < 1e-12, "{a} vs {b}");
}

#[test]
fn a_multi_fault_instance_is_its_expansion_and_masking_makes_groups() {
    // F2+F3 has the OR signature 11, as F1+F2+F3 would: with m = 2 and the
    // dead board F4 = 11 a group appears.
    let text = r#"{"name": "mf", "tasks": ["A", "B"], "max_faults": 2,
      "faults": [{"name": "F1", "probability": 0.1, "signature": "00"},
                 {"name": "F2", "probability": 0.2, "signature": "01"},
                 {"name": "F3", "probability": 0.3, "signature": "10"},
                 {"name": "F4", "probability": 0.05, "signature": "11"}],
      "durations": [[0, 1, 2], [1, 0, 1.5], [2, 1.5, 0]]}"#;
    let inst = load(text);
    assert_eq!(inst.n_faults(), 10);
    assert_eq!(inst.faults()[4].name, "F1+F2");
    assert_eq!(inst.faults()[9].name, "F3+F4");
    assert!(inst.ambiguity_groups() && inst.has_groups());
    let total: f64 = inst.probabilities().iter().sum();
    assert!((total - 1.0).abs() < 1e-12);
    // Written out and read back as a plain single-fault instance: the same
    // hypotheses and the same optimum.
    let again = load(&instance_to_string(&inst));
    assert_eq!(again.n_faults(), 10);
    for (a, b) in inst.faults().iter().zip(again.faults()) {
        assert_eq!(a.name, b.name);
        assert_eq!(a.signature, b.signature);
        assert!((a.probability - b.probability).abs() < 1e-15);
    }
    let (a, _) = brute_force(&inst).unwrap();
    let (b, _) = brute_force(&again).unwrap();
    assert!((a - b).abs() < 1e-12);
}

const MASKED: &str = r#"{"name": "mf", "tasks": ["A", "B"], "max_faults": 2,
  "faults": [{"name": "F1", "probability": 0.1, "signature": "00"},
             {"name": "F2", "probability": 0.2, "signature": "01"},
             {"name": "F3", "probability": 0.3, "signature": "10"},
             {"name": "F4", "probability": 0.05, "signature": "11"}],
  "durations": [[0, 1, 2], [1, 0, 1.5], [2, 1.5, 0]]}"#;

#[test]
fn a_group_leaf_naming_a_fault_twice_is_refused_naming_the_leaf_and_the_fault() {
    let inst = load(GROUPS);
    // A singleton written as a list with a repeat: it used to read as {"fault": "dead"}.
    let e = value(
        &inst,
        r#"{"task": "B", "pass": {"fault": "ok"},
            "fail": {"task": "A", "pass": {"faults": ["x", "y"]}, "fail": {"faults": ["dead", "dead"]}}}"#,
    )
    .unwrap_err();
    assert!(
        e.contains("tree.fail.fail") && e.contains("lists \"dead\" twice"),
        "{e}"
    );
    // The whole group, with one member again.
    let e = value(
        &inst,
        r#"{"task": "B", "pass": {"fault": "ok"},
            "fail": {"task": "A", "pass": {"faults": ["x", "y", "x"]}, "fail": {"fault": "dead"}}}"#,
    )
    .unwrap_err();
    assert!(
        e.contains("tree.fail.pass") && e.contains("lists \"x\" twice"),
        "{e}"
    );
    // Hypothesis names of a max_faults instance: F2 and F1+F2 (F1 is 00)
    // form a group, and a repeat in its leaf is refused as well.
    let mf = load(MASKED);
    let e = value(&mf, r#"{"faults": ["F2", "F1+F2", "F2"]}"#).unwrap_err();
    assert!(e.contains("tree: the leaf lists \"F2\" twice"), "{e}");
}

#[test]
fn a_hypothesis_named_out_of_file_order_is_refused_with_the_name_it_has() {
    let inst = load(MASKED);
    // F2 and F1+F2 share the signature 01 (F1 is 00): a leaf naming the
    // group with "F2+F1" is refused, with the hint.
    let e = value(&inst, r#"{"faults": ["F2", "F2+F1"]}"#).unwrap_err();
    assert!(
        e.contains("unknown fault \"F2+F1\"; did you mean \"F1+F2\"?"),
        "{e}"
    );
    let e = value(&inst, r#"{"fault": "F4+F3"}"#).unwrap_err();
    assert!(e.contains("did you mean \"F3+F4\"?"), "{e}");
    // No hint where the members are no hypothesis: a repeat, an unknown
    // member, three faults with max_faults 2.
    for bad in ["F2+F2", "F2+F9", "F3+F2+F1"] {
        let e = value(&inst, &format!(r#"{{"fault": "{bad}"}}"#)).unwrap_err();
        assert!(
            e.contains(&format!("unknown fault \"{bad}\"")) && !e.contains("did you mean"),
            "{e}"
        );
    }
}

#[test]
fn an_uncertain_field_with_max_faults_names_what_is_wrong() {
    let text = |extra: &str| {
        format!(
            r#"{{"name": "m", "tasks": ["A", "B"], "max_faults": 2{extra},
             "faults": [{{"name": "F1", "probability": 0.1, "signature": "1x"}},
                        {{"name": "F2", "probability": 0.2, "signature": "01"}}],
             "durations": [[0, 1, 2], [1, 0, 1], [2, 1, 0]]}}"#
        )
    };
    let err = |t: String| {
        instance_from_str(&t, Path::new("m.json"), ValidateOptions::default())
            .unwrap_err()
            .to_string()
    };
    // Without misdiagnosis_cost the `x` is the error (SPEC 7.5), as it is
    // without max_faults; with it, the combination is refused by name.
    let missing = err(text(""));
    assert!(
        missing.contains("m.json") && missing.contains("misdiagnosis_cost: missing"),
        "{missing}"
    );
    let combined = err(text(r#", "misdiagnosis_cost": 10"#));
    assert!(
        combined.contains("max_faults") && combined.contains("uncertain outcomes"),
        "{combined}"
    );
}

#[test]
fn a_misspelt_model_field_is_ignored_with_a_note_naming_the_field_meant() {
    let text = GROUPS.replacen(
        r#""name": "g","#,
        r#""name": "g", "Ambiguity-Groups": false, "false_alarms": {"A": 0.1},
           "max_fault": 2, "description": "kept", "notes": "no note for this",
           "misdiagnosis": 50, "stationary_tasks": {}, "generator": {}, "home": {},
           "locations": [], "tasks_order": [], "durations_unit": "s","#,
        1,
    );
    let (inst, notes) =
        instance_from_str(&text, Path::new("g.json"), ValidateOptions::default()).unwrap();
    // Ignored (SPEC 3: readers ignore unknown fields), but said.
    assert!(inst.uncertain().is_none() && inst.has_groups());
    let said = |key: &str, meant: &str| {
        notes.iter().any(|n| {
            n.contains(&format!("{key:?}")) && n.contains(&format!("did you mean {meant:?}"))
        })
    };
    assert!(said("false_alarms", "false_alarm"), "{notes:?}");
    assert!(said("max_fault", "max_faults"), "{notes:?}");
    assert!(said("Ambiguity-Groups", "ambiguity_groups"), "{notes:?}");
    assert!(said("misdiagnosis", "misdiagnosis_cost"), "{notes:?}");
    assert!(said("stationary_tasks", "stationary"), "{notes:?}");
    assert_eq!(notes.len(), 5, "{notes:?}");
}
