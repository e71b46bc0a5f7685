//! JSON reading and writing of instances and policy trees (SPEC section 3).
//!
//! Errors name the file, the field (as a path such as `faults[2].probability`)
//! and the value. Tasks and faults are named in tree files, never indexed.

use crate::error::Error;
use crate::instance::{Instance, InstanceData, ValidateOptions};
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};
use std::path::Path;

/// Deepest JSON nesting read: a tree is at most N deep, N <= MAX_TASKS.
const MAX_JSON_DEPTH: usize = crate::instance::MAX_TASKS + 16;

#[derive(Deserialize)]
struct RawFault {
    name: String,
    probability: f64,
    signature: String,
}

#[derive(Deserialize)]
struct RawPose {
    name: String,
    task: String,
}

#[derive(Deserialize)]
#[serde(expecting = "an instance object with name, tasks, faults and durations")]
struct RawInstance {
    name: String,
    tasks: Vec<String>,
    faults: Vec<RawFault>,
    durations: Vec<Vec<f64>>,
    #[serde(default)]
    ambiguity_groups: bool,
    #[serde(default)]
    max_faults: Option<usize>,
    #[serde(default)]
    misdiagnosis_cost: Option<f64>,
    #[serde(default)]
    fail_probability: Pairs<Pairs<f64>>,
    #[serde(default)]
    false_alarm: Pairs<f64>,
    #[serde(default)]
    missed_detection: Pairs<f64>,
    #[serde(default)]
    poses: Option<Vec<RawPose>>,
    #[serde(default)]
    stationary: Pairs<f64>,
    #[serde(flatten)]
    extra: Map<String, Value>,
}

/// A JSON object read as its (key, value) pairs in file order, duplicates
/// kept (so that a pair given twice can be reported, not silently dropped).
#[derive(Debug, Default)]
struct Pairs<V>(Vec<(String, V)>);

impl<'de, V: Deserialize<'de>> Deserialize<'de> for Pairs<V> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visit<V>(std::marker::PhantomData<V>);
        impl<'de, V: Deserialize<'de>> serde::de::Visitor<'de> for Visit<V> {
            type Value = Pairs<V>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an object")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut m: A,
            ) -> Result<Pairs<V>, A::Error> {
                let mut out = Vec::new();
                while let Some((k, v)) = m.next_entry::<String, V>()? {
                    out.push((k, v));
                }
                Ok(Pairs(out))
            }
        }
        d.deserialize_map(Visit(std::marker::PhantomData))
    }
}

#[derive(Serialize)]
struct OutFault<'a> {
    name: &'a str,
    probability: f64,
    signature: String,
}

fn nesting_depth(text: &str) -> usize {
    let (mut depth, mut max, mut in_str, mut esc) = (0usize, 0usize, false, false);
    for b in text.bytes() {
        if in_str {
            match (esc, b) {
                (true, _) => esc = false,
                (false, b'\\') => esc = true,
                (false, b'"') => in_str = false,
                _ => {}
            }
            continue;
        }
        match b {
            b'"' => in_str = true,
            b'{' | b'[' => {
                depth += 1;
                max = max.max(depth);
            }
            b'}' | b']' => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    max
}

fn parse<T: serde::de::DeserializeOwned>(text: &str, path: &Path) -> Result<T, Error> {
    let depth = nesting_depth(text);
    if depth > MAX_JSON_DEPTH {
        return Err(Error::Format {
            path: path.to_path_buf(),
            message: format!("JSON nested {depth} levels deep; at most {MAX_JSON_DEPTH} are read"),
        });
    }
    let mut de = serde_json::Deserializer::from_str(text);
    de.disable_recursion_limit();
    let value = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let field = e.path().to_string();
        let inner = e.into_inner();
        if field.is_empty() || field == "." || field == "?" {
            Error::Json {
                path: path.to_path_buf(),
                error: inner,
            }
        } else {
            Error::Format {
                path: path.to_path_buf(),
                message: format!("{field}: {inner}"),
            }
        }
    })?;
    de.end().map_err(|source| Error::Json {
        path: path.to_path_buf(),
        error: source,
    })?;
    Ok(value)
}

/// Reads a file to a string, naming the file on error.
pub fn read_text(path: &Path) -> Result<String, Error> {
    std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        error: source,
    })
}

/// Parses instance JSON text (without validating it).
pub fn instance_data_from_str(text: &str, path: &Path) -> Result<InstanceData, Error> {
    let raw: RawInstance = parse(text, path)?;
    Ok(InstanceData {
        name: raw.name,
        tasks: raw.tasks,
        faults: raw
            .faults
            .into_iter()
            .map(|f| (f.name, f.probability, f.signature))
            .collect(),
        durations: raw.durations,
        ambiguity_groups: raw.ambiguity_groups,
        max_faults: raw.max_faults,
        uncertain: crate::uncertain::UncertainData {
            misdiagnosis_cost: raw.misdiagnosis_cost,
            fail_probability: raw
                .fail_probability
                .0
                .into_iter()
                .map(|(f, row)| (f, row.0))
                .collect(),
            false_alarm: raw.false_alarm.0,
            missed_detection: raw.missed_detection.0,
        },
        poses: raw
            .poses
            .map(|list| list.into_iter().map(|p| (p.name, p.task)).collect()),
        stationary: raw.stationary.0,
        classes: Vec::new(),
        extra: raw.extra,
    })
}

/// Parses and validates instance JSON text; `path` only names it in errors.
pub fn instance_from_str(
    text: &str,
    path: &Path,
    opts: ValidateOptions,
) -> Result<(Instance, Vec<String>), Error> {
    let data = instance_data_from_str(text, path)?;
    Instance::new(data, opts).map_err(|source| Error::Instance {
        path: path.to_path_buf(),
        error: source,
    })
}

/// Reads and validates an instance file (JSON).
pub fn read_instance(path: &Path, opts: ValidateOptions) -> Result<(Instance, Vec<String>), Error> {
    instance_from_str(&read_text(path)?, path, opts)
}

/// The instance as pretty JSON in the SPEC's layout (extra fields last).
pub fn instance_to_string(instance: &Instance) -> String {
    let mut m = Map::new();
    m.insert("name".into(), Value::from(instance.name()));
    m.insert("tasks".into(), Value::from(instance.tasks().to_vec()));
    let faults: Vec<Value> = instance
        .faults()
        .iter()
        .map(|f| {
            serde_json::to_value(OutFault {
                name: &f.name,
                probability: f.probability,
                signature: f.signature_string(),
            })
            .unwrap_or(Value::Null)
        })
        .collect();
    let mut faults = faults;
    if let Some(u) = instance.uncertain() {
        // The signatures as given, with their don't-care entries.
        for (f, sig) in faults.iter_mut().zip(&u.signatures) {
            if let Some(obj) = f.as_object_mut() {
                obj.insert("signature".into(), Value::from(sig.clone()));
            }
        }
    }
    if instance.has_stationary() {
        let s = instance
            .stationary()
            .iter()
            .map(|(t, d)| (t.clone(), json_f64(*d)))
            .collect();
        m.insert("stationary".into(), Value::Object(s));
    }
    m.insert("faults".into(), Value::Array(faults));
    if let Some(p) = instance.poses() {
        let list = (0..p.len())
            .map(|j| {
                let mut o = Map::new();
                o.insert("name".into(), Value::from(p.name(j)));
                o.insert(
                    "task".into(),
                    Value::from(instance.tasks()[p.task(j)].clone()),
                );
                Value::Object(o)
            })
            .collect();
        m.insert("poses".into(), Value::Array(list));
    }
    let n1 = instance.n_positions();
    let rows: Vec<Value> = (0..n1)
        .map(|i| Value::from((0..n1).map(|j| instance.t(i, j)).collect::<Vec<f64>>()))
        .collect();
    m.insert("durations".into(), Value::Array(rows));
    if instance.ambiguity_groups() {
        m.insert("ambiguity_groups".into(), Value::Bool(true));
    }
    if let Some(u) = instance.uncertain() {
        uncertain_fields(&u.data, &mut m);
    }
    for (k, v) in instance.extra() {
        if !m.contains_key(k) {
            m.insert(k.clone(), v.clone());
        }
    }
    let mut s = compact_rows(&Value::Object(m));
    s.push('\n');
    s
}

/// serde_json's pretty layout for the outer two levels of containers and
/// the compact one inside them: an instance file shows one fault, one
/// matrix row or one location per line.
struct OuterPretty {
    depth: usize,
    /// Whether the container at each open depth has had a value yet.
    pretty_open: Vec<bool>,
}

const PRETTY_LEVELS: usize = 2;

impl OuterPretty {
    fn pretty(&self) -> bool {
        self.depth <= PRETTY_LEVELS
    }
    fn newline_indent<W: ?Sized + std::io::Write>(
        &self,
        w: &mut W,
        depth: usize,
    ) -> std::io::Result<()> {
        w.write_all(b"\n")?;
        for _ in 0..depth {
            w.write_all(b"  ")?;
        }
        Ok(())
    }
    fn begin<W: ?Sized + std::io::Write>(&mut self, w: &mut W, open: &[u8]) -> std::io::Result<()> {
        self.depth += 1;
        self.pretty_open.push(false);
        w.write_all(open)
    }
    fn end<W: ?Sized + std::io::Write>(&mut self, w: &mut W, close: &[u8]) -> std::io::Result<()> {
        let had_values = self.pretty_open.pop().unwrap_or(false);
        let pretty = self.pretty();
        self.depth -= 1;
        if pretty && had_values {
            self.newline_indent(w, self.depth)?;
        }
        w.write_all(close)
    }
    fn item<W: ?Sized + std::io::Write>(&mut self, w: &mut W, first: bool) -> std::io::Result<()> {
        if let Some(seen) = self.pretty_open.last_mut() {
            *seen = true;
        }
        if !first {
            w.write_all(b",")?;
        }
        if self.pretty() {
            self.newline_indent(w, self.depth)?;
        }
        Ok(())
    }
}

impl serde_json::ser::Formatter for OuterPretty {
    fn begin_array<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.begin(w, b"[")
    }
    fn end_array<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.end(w, b"]")
    }
    fn begin_array_value<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        self.item(w, first)
    }
    fn begin_object<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.begin(w, b"{")
    }
    fn end_object<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.end(w, b"}")
    }
    fn begin_object_key<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        self.item(w, first)
    }
    fn begin_object_value<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        w.write_all(if self.pretty() { b": " } else { b":" })
    }
}

/// A JSON value in the layout of instance files (pretty outer levels, one
/// fault or matrix row per line), with a final newline.
pub fn value_to_file_string(v: &Value) -> String {
    let mut s = compact_rows(v);
    s.push('\n');
    s
}

/// An instance's JSON text in the [`OuterPretty`] layout.
fn compact_rows(v: &Value) -> String {
    let mut out = Vec::new();
    let fmt = OuterPretty {
        depth: 0,
        pretty_open: Vec::new(),
    };
    let mut ser = serde_json::Serializer::with_formatter(&mut out, fmt);
    // Serialising a Value into memory cannot fail.
    let _ = serde::Serialize::serialize(v, &mut ser);
    String::from_utf8(out).unwrap_or_default()
}

/// The uncertain model's fields as given (SPEC 7.5).
fn uncertain_fields(d: &crate::uncertain::UncertainData, m: &mut Map<String, Value>) {
    let obj = |pairs: &[(String, f64)]| {
        Value::Object(
            pairs
                .iter()
                .map(|(k, v)| (k.clone(), json_f64(*v)))
                .collect(),
        )
    };
    if let Some(c) = d.misdiagnosis_cost {
        m.insert("misdiagnosis_cost".into(), json_f64(c));
    }
    if !d.fail_probability.is_empty() {
        let fp = d
            .fail_probability
            .iter()
            .map(|(f, row)| (f.clone(), obj(row)))
            .collect();
        m.insert("fail_probability".into(), Value::Object(fp));
    }
    if !d.false_alarm.is_empty() {
        m.insert("false_alarm".into(), obj(&d.false_alarm));
    }
    if !d.missed_detection.is_empty() {
        m.insert("missed_detection".into(), obj(&d.missed_detection));
    }
}

mod tree;
pub use tree::*;

/// A finite f64 as a JSON number, anything else as null (JSON has no NaN).
pub fn json_f64(x: f64) -> Value {
    serde_json::Number::from_f64(x)
        .map(Value::Number)
        .unwrap_or(Value::Null)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tree::evaluate;

    const SAMPLE: &str = r#"{
      "name": "s", "description": "kept",
      "tasks": ["A", "B"],
      "faults": [
        {"name": "ok", "probability": 0.5, "signature": "00"},
        {"name": "x", "probability": 0.3, "signature": "01"},
        {"name": "dead", "probability": 0.2, "signature": "11"}
      ],
      "durations": [[0, 1, 2], [1, 0, 1.5], [2, 1.5, 0]]
    }"#;

    fn p() -> &'static Path {
        Path::new("s.json")
    }

    #[test]
    fn instance_json_round_trips_with_extra_fields() {
        let (a, _) = instance_from_str(SAMPLE, p(), Default::default()).unwrap();
        let text = instance_to_string(&a);
        let (b, _) = instance_from_str(&text, p(), Default::default()).unwrap();
        assert_eq!(a.to_data().faults, b.to_data().faults);
        assert_eq!(a.to_data().durations, b.to_data().durations);
        assert_eq!(b.extra().get("description"), Some(&Value::from("kept")));
        assert_eq!(text, instance_to_string(&b));
    }

    #[test]
    fn a_bare_root_vertex_reads_as_the_tree_file() {
        let (inst, _) = instance_from_str(SAMPLE, p(), Default::default()).unwrap();
        let wrapped = r#"{"tree": {"task": "B", "pass": {"fault": "ok"},
            "fail": {"task": "A", "pass": {"fault": "x"}, "fail": {"fault": "dead"}}}}"#;
        let bare = r#"{"task": "B", "pass": {"fault": "ok"},
            "fail": {"task": "A", "pass": {"fault": "x"}, "fail": {"fault": "dead"}}}"#;
        let a = tree_file_from_str(&inst, wrapped, p()).unwrap();
        let b = tree_file_from_str(&inst, bare, p()).unwrap();
        assert_eq!(a.tree.canonical(), b.tree.canonical());
        // Neither form: the message says what a tree file holds.
        let e = tree_file_from_str(&inst, r#"{"root": {}}"#, p())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("tree: missing field") && e.contains("root vertex alone"),
            "{e}"
        );
    }

    #[test]
    fn tree_json_round_trips_and_evaluates() {
        let (inst, _) = instance_from_str(SAMPLE, p(), Default::default()).unwrap();
        let text = r#"{"instance": "s", "method": "hand",
            "tree": {"task": "B", "pass": {"fault": "ok"},
                     "fail": {"task": "A", "pass": {"fault": "x"}, "fail": {"fault": "dead"}}}}"#;
        let tf = tree_file_from_str(&inst, text, p()).unwrap();
        let e = evaluate(&inst, &tf.tree).unwrap();
        let out = tree_file_to_string(&inst, "hand", e.expected_duration, &Map::new(), &tf.tree);
        let back = tree_file_from_str(&inst, &out, p()).unwrap();
        assert_eq!(back.tree.canonical(), tf.tree.canonical());
        assert_eq!(back.expected_duration, Some(e.expected_duration));
        // ok: 2 + 2 = 4; x: 2 + 1.5 + 1 = 4.5; dead: 4.5
        assert!((e.expected_duration - (0.5 * 4.0 + 0.5 * 4.5)).abs() < 1e-12);
    }

    #[test]
    fn errors_name_the_file_and_the_field() {
        let bad = SAMPLE.replace("\"probability\": 0.3", "\"probability\": \"0.3\"");
        let e = instance_from_str(&bad, p(), Default::default())
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("s.json: faults[1].probability"), "{e}");
        let missing = SAMPLE.replace("\"durations\"", "\"durationz\"");
        let e = instance_from_str(&missing, p(), Default::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("durations"), "{e}");
        // Well-formed JSON of the wrong shape is not called invalid JSON.
        assert!(e.starts_with("s.json: missing field `durations`"), "{e}");
        let e = instance_from_str("{", p(), Default::default())
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("s.json: invalid JSON"), "{e}");
        let (inst, _) = instance_from_str(SAMPLE, p(), Default::default()).unwrap();
        let e = tree_file_from_str(
            &inst,
            r#"{"tree": {"task": "Z", "pass": {}, "fail": {}}}"#,
            p(),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("unknown task \"Z\""), "{e}");
    }

    #[test]
    fn absurdly_deep_json_is_refused_without_overflowing_the_stack() {
        let deep = "[".repeat(100_000);
        let e = instance_from_str(&deep, p(), Default::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("nested"), "{e}");
    }
}
