//! Uncertain outcomes in the core (SPEC 7.5): the fields' validation, the
//! tree rules of the model and the evaluator on a hand-computed tree.

use diagseq_core::json::{instance_from_str, instance_to_string, tree_file_from_str};
use diagseq_core::{evaluate, Instance, ValidateOptions};
use std::path::Path;

const UN: &str = r#"{"name": "un", "tasks": ["A", "B"], "misdiagnosis_cost": 10,
 "false_alarm": {"B": 0.1},
 "faults": [{"name": "ok", "probability": 0.5, "signature": "00"},
            {"name": "x", "probability": 0.3, "signature": "01"},
            {"name": "dead", "probability": 0.2, "signature": "1x"}],
 "durations": [[0, 1, 2], [1, 0, 1.5], [2, 1.5, 0]]}"#;

fn load(text: &str) -> Result<Instance, String> {
    instance_from_str(text, Path::new("u.json"), ValidateOptions::default())
        .map(|x| x.0)
        .map_err(|e| e.to_string())
}

fn eval(inst: &Instance, tree: &str) -> Result<diagseq_core::Evaluation, String> {
    let text = format!(r#"{{"instance": "un", "tree": {tree}}}"#);
    let tf = tree_file_from_str(inst, &text, Path::new("t.json")).map_err(|e| e.to_string())?;
    evaluate(inst, &tf.tree).map_err(|e| e.to_string())
}

const TREE: &str = r#"{"task": "B", "pass": {"fault": "ok"},
  "fail": {"task": "A", "pass": {"fault": "x"}, "fail": {"fault": "dead"}}}"#;

#[test]
fn a_tree_with_one_false_alarm_is_evaluated_as_computed_by_hand() {
    let inst = load(UN).unwrap();
    let e = eval(&inst, TREE).unwrap();
    let u = e.uncertain.as_ref().unwrap();
    // ok: B passes w.p. 0.9 (4 s, right), fails w.p. 0.1 -> A passes -> "x"
    // (4.5 s, wrong); x: B fails, A passes (4.5 s, right); dead: B is a
    // don't-care (0.5): pass -> "ok" (4 s, wrong), fail -> A fails (4.5 s).
    let dur = 0.5 * (0.9 * 4.0 + 0.1 * 4.5) + 0.3 * 4.5 + 0.2 * (0.5 * 4.0 + 0.5 * 4.5);
    let wrong = 0.5 * 0.1 + 0.2 * 0.5;
    assert!((u.expected_duration - dur).abs() < 1e-12);
    assert!((u.misdiagnosis_probability - wrong).abs() < 1e-12);
    assert!((u.objective - (dur + 10.0 * wrong)).abs() < 1e-12);
    assert!((e.objective() - 5.725).abs() < 1e-12);
    assert!((u.confusion[2][0] - 0.5).abs() < 1e-12);
    // A leaf may stand anywhere: diagnose "ok" at once, no task.
    let e = eval(&inst, r#"{"fault": "ok"}"#).unwrap();
    assert!((e.objective() - 10.0 * 0.5).abs() < 1e-12);
    // The file is written back with its don't-care entries and fields.
    let text = instance_to_string(&inst);
    assert!(
        text.contains("\"1x\"") && text.contains("\"false_alarm\""),
        "{text}"
    );
    let again = load(&text).unwrap();
    assert_eq!(eval(&again, TREE).unwrap(), eval(&inst, TREE).unwrap());
}

#[test]
fn the_model_s_tree_rules_are_enforced() {
    let inst = load(UN).unwrap();
    // A repeated task.
    let e = eval(
        &inst,
        r#"{"task": "B", "pass": {"fault": "ok"}, "fail": {"task": "B", "pass": {"fault": "x"}, "fail": {"fault": "dead"}}}"#,
    )
    .unwrap_err();
    assert!(e.contains("repeats"), "{e}");
    // An impossible branch: after B fails and A fails, only dead remains;
    // A again is not allowed, and asking A where all pass is impossible:
    // under "x" alone (B failed... and A passed) A cannot fail again.
    let e = eval(
        &inst,
        r#"{"task": "A", "pass": {"task": "B", "pass": {"fault": "ok"}, "fail": {"fault": "x"}}, "fail": {"task": "B", "pass": {"fault": "dead"}, "fail": {"fault": "dead"}}}"#,
    );
    assert!(e.is_ok(), "{e:?}");
    let one = load(
        &UN.replace("\"1x\"", "\"11\"")
            .replace(", \"false_alarm\": {\"B\": 0.1}", "")
            .replace("\"false_alarm\": {\"B\": 0.1},", ""),
    )
    .unwrap();
    let e = eval(
        &one,
        r#"{"task": "A", "pass": {"task": "A", "pass": {"fault": "ok"}, "fail": {"fault": "x"}}, "fail": {"fault": "dead"}}"#,
    )
    .unwrap_err();
    assert!(e.contains("repeats"), "{e}");
    let e = eval(
        &one,
        r#"{"task": "A", "pass": {"fault": "ok"}, "fail": {"task": "B", "pass": {"fault": "ok"}, "fail": {"fault": "dead"}}}"#,
    )
    .unwrap_err();
    assert!(e.contains("tree.fail") && e.contains("cannot pass"), "{e}");
}

#[test]
fn bad_uncertain_fields_are_refused_naming_the_field() {
    let cases = [
        (
            UN.replace("\"misdiagnosis_cost\": 10,", ""),
            "misdiagnosis_cost: missing",
        ),
        (UN.replace("0.1}", "1.5}"), "false_alarm.B"),
        (
            UN.replace(
                "\"false_alarm\": {\"B\": 0.1}",
                "\"false_alarm\": {\"A\": 0.1}",
            )
            .replace("\"00\"", "\"10\"")
            .replace("\"01\"", "\"11\""),
            "no fault passes A",
        ),
        (
            UN.replace(
                "\"false_alarm\": {\"B\": 0.1}",
                "\"fail_probability\": {\"x\": {\"A\": 0.2, \"A\": 0.3}}",
            ),
            "given twice",
        ),
        (
            UN.replace(
                "\"false_alarm\": {\"B\": 0.1}",
                "\"missed_detection\": {\"Z\": 0.1}",
            ),
            "unknown task \"Z\"",
        ),
        (
            UN.replace("\"misdiagnosis_cost\": 10", "\"misdiagnosis_cost\": -1"),
            "misdiagnosis_cost",
        ),
        (UN.replace("\"1x\"", "\"1y\""), "faults[2].signature"),
    ];
    for (text, expect) in cases {
        let e = load(&text).unwrap_err();
        assert!(e.contains(expect), "{expect}: {e}");
    }
    // An x without the cost: the model does not apply, and that is an error.
    let plain = UN
        .replace("\"misdiagnosis_cost\": 10,", "")
        .replace("\"false_alarm\": {\"B\": 0.1},", "");
    assert!(load(&plain).unwrap_err().contains("misdiagnosis_cost"));
}

#[test]
fn uncertain_faults_may_outnumber_the_binary_signatures() {
    // Over one task, three faults with fail probabilities 0, 1 and 0.5 are
    // told apart by their vectors (SPEC 7.5), though 2^N = 2.
    let text = r#"{"name": "un", "tasks": ["A"], "misdiagnosis_cost": 10,
     "faults": [{"name": "ok", "probability": 0.5, "signature": "0"},
                {"name": "x", "probability": 0.3, "signature": "1"},
                {"name": "y", "probability": 0.2, "signature": "x"}],
     "durations": [[0, 1], [1, 0]]}"#;
    let inst = load(text).unwrap();
    assert_eq!(inst.n_faults(), 3);
    // Without the model, two of them would need one signature: an error.
    let plain = text
        .replace(r#""misdiagnosis_cost": 10,"#, "")
        .replace(r#""signature": "x""#, r#""signature": "1""#);
    assert!(load(&plain).unwrap_err().contains("2^N"));
}
