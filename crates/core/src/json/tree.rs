//! Policy tree files (SPEC section 3): the nested `{"task", "pose",
//! "pass", "fail"}` / `{"fault"}` JSON of a tree, read against an
//! instance's names, and the file around it.

use super::{json_f64, parse, read_text};
use crate::error::{Error, TreeError};
use crate::faultset::FaultSet;
use crate::instance::Instance;
use crate::tree::{PolicyTree, TreeBuilder, Vertex, VertexId};
use serde_json::{Map, Value};
use std::path::Path;

/// A policy tree file: the tree plus what produced it.
#[derive(Debug, Clone, PartialEq)]
pub struct TreeFile {
    pub instance: String,
    pub method: String,
    pub expected_duration: Option<f64>,
    pub tree: PolicyTree,
    /// Other fields of the file (lower_bound, status, ...), as read.
    pub extra: Map<String, Value>,
}

/// The nested JSON of a tree: `{"task", "pass", "fail"}` or `{"fault"}`.
pub fn tree_to_value(instance: &Instance, tree: &PolicyTree) -> Value {
    fn go(instance: &Instance, tree: &PolicyTree, id: VertexId) -> Value {
        match tree.get(id) {
            Some(Vertex::Test { task, pass, fail }) => {
                let mut m = Map::new();
                m.insert(
                    "task".into(),
                    Value::from(instance.tasks().get(*task).cloned().unwrap_or_default()),
                );
                if let (Some(p), Some(ps)) = (tree.pose(id), instance.poses()) {
                    if p < ps.len() {
                        m.insert("pose".into(), Value::from(ps.name(p)));
                    }
                }
                m.insert("pass".into(), go(instance, tree, *pass));
                m.insert("fail".into(), go(instance, tree, *fail));
                Value::Object(m)
            }
            Some(Vertex::Leaf { fault }) if *fault < instance.n_faults() => {
                let mut m = Map::new();
                let group = instance.group(*fault);
                if group.len() > 1 {
                    m.insert("faults".into(), Value::from(instance.fault_names(&group)));
                } else {
                    m.insert(
                        "fault".into(),
                        Value::from(instance.faults()[*fault].name.clone()),
                    );
                }
                Value::Object(m)
            }
            Some(Vertex::Leaf { .. }) => Value::Null,
            None => Value::Null,
        }
    }
    go(instance, tree, tree.root())
}

/// The fault named `name`, or the error naming the vertex: a hypothesis
/// whose members are in another order than the file's gets the name it
/// has (SPEC 7.4 names them in file order) as a hint.
fn known_fault(instance: &Instance, name: &str, at: &str) -> Result<usize, TreeError> {
    instance.fault_index(name).ok_or_else(|| {
        match crate::multifault::file_order_name(instance, name) {
            Some(hypothesis) => TreeError::MisorderedHypothesis {
                at: at.to_string(),
                name: name.to_string(),
                hypothesis,
            },
            None => TreeError::UnknownFault {
                at: at.to_string(),
                name: name.to_string(),
            },
        }
    })
}

/// A group leaf's `faults` list: known faults, each once, one signature,
/// the whole group; the leaf is stored by the group's representative.
fn group_leaf(instance: &Instance, list: &Value, at: &str) -> Result<usize, TreeError> {
    let names: Vec<&str> = list
        .as_array()
        .filter(|a| !a.is_empty())
        .and_then(|a| a.iter().map(|x| x.as_str()).collect::<Option<Vec<_>>>())
        .ok_or_else(|| TreeError::Malformed {
            at: format!("{at}.faults"),
            what: format!("expected a non-empty list of fault names, found {list}"),
        })?;
    let mut members = Vec::with_capacity(names.len());
    let mut listed = FaultSet::empty(instance.n_faults());
    for name in &names {
        let k = known_fault(instance, name, at)?;
        // A repeat would be dropped silently (the leaf stores the group).
        if listed.contains(k) {
            return Err(TreeError::RepeatedFault {
                at: at.to_string(),
                name: name.to_string(),
            });
        }
        listed.insert(k);
        members.push(k);
    }
    let first = members[0];
    if let Some(&other) = members
        .iter()
        .find(|&&j| instance.representative(j) != instance.representative(first))
    {
        return Err(TreeError::MixedGroup {
            at: at.to_string(),
            first: names[0].to_string(),
            second: instance.faults()[other].name.clone(),
        });
    }
    if let Some(missing) = instance.group(first).iter().find(|&j| !listed.contains(j)) {
        return Err(TreeError::GroupIncomplete {
            at: at.to_string(),
            listed: names.iter().map(|s| s.to_string()).collect(),
            missing: instance.faults()[missing].name.clone(),
        });
    }
    Ok(instance.representative(first))
}

/// A task vertex's `pose` (SPEC 7.1): a pose name of the instance, which
/// must have poses; whether it belongs to the vertex's task is the
/// evaluator's check. An omitted pose of a task that has exactly one
/// means that one (so an instance with one pose per task takes the trees
/// of the same instance without poses); otherwise it stays missing, for
/// the evaluator to refuse.
fn read_pose(
    instance: &Instance,
    task: usize,
    v: Option<&Value>,
    at: &str,
) -> Result<Option<usize>, TreeError> {
    let Some(v) = v else {
        return Ok(instance
            .poses()
            .map(|ps| ps.of_task(task))
            .and_then(|only| match only {
                [p] => Some(*p),
                _ => None,
            }));
    };
    let name = v.as_str().ok_or_else(|| TreeError::Malformed {
        at: format!("{at}.pose"),
        what: format!("expected a pose name (string), found {v}"),
    })?;
    let poses = instance
        .poses()
        .ok_or_else(|| TreeError::PoseWithoutPoses {
            at: at.to_string(),
            pose: name.to_string(),
        })?;
    poses
        .index(name)
        .map(Some)
        .ok_or_else(|| TreeError::UnknownPose {
            at: at.to_string(),
            name: name.to_string(),
        })
}

/// Reads the nested tree JSON against an instance's names.
pub fn tree_from_value(instance: &Instance, v: &Value) -> Result<PolicyTree, TreeError> {
    fn go(
        instance: &Instance,
        v: &Value,
        at: String,
        b: &mut TreeBuilder,
    ) -> Result<VertexId, TreeError> {
        let obj = v.as_object().ok_or_else(|| TreeError::Malformed {
            at: at.clone(),
            what: format!("expected an object with \"task\" or \"fault\", found {v}"),
        })?;
        if let Some(list) = obj.get("faults") {
            if obj.contains_key("task") || obj.contains_key("fault") {
                return Err(TreeError::Malformed {
                    at,
                    what: "has \"faults\" beside \"task\" or \"fault\"".into(),
                });
            }
            return Ok(b.leaf(group_leaf(instance, list, &at)?));
        }
        match (obj.get("task"), obj.get("fault")) {
            (Some(_), Some(_)) => Err(TreeError::Malformed {
                at,
                what: "has both \"task\" and \"fault\"".into(),
            }),
            (None, Some(_)) if obj.contains_key("pose") => Err(TreeError::Malformed {
                at,
                what: "a leaf has no \"pose\" (only task vertices do)".into(),
            }),
            (None, Some(f)) => {
                let name = f.as_str().ok_or_else(|| TreeError::Malformed {
                    at: format!("{at}.fault"),
                    what: format!("expected a fault name (string), found {f}"),
                })?;
                let k = known_fault(instance, name, &at)?;
                let group = instance.group(k);
                if let Some(missing) = group.iter().find(|&j| j != k) {
                    return Err(TreeError::GroupIncomplete {
                        at,
                        listed: vec![name.to_string()],
                        missing: instance.faults()[missing].name.clone(),
                    });
                }
                Ok(b.leaf(k))
            }
            (Some(t), None) => {
                let name = t.as_str().ok_or_else(|| TreeError::Malformed {
                    at: format!("{at}.task"),
                    what: format!("expected a task name (string), found {t}"),
                })?;
                let i = instance
                    .task_index(name)
                    .ok_or_else(|| TreeError::UnknownTask {
                        at: at.clone(),
                        name: name.to_string(),
                    })?;
                let child = |key: &str| {
                    obj.get(key).ok_or_else(|| TreeError::Malformed {
                        at: at.clone(),
                        what: format!("task {name:?} has no \"{key}\" child"),
                    })
                };
                let (pv, fv) = (child("pass")?, child("fail")?);
                let pose = read_pose(instance, i, obj.get("pose"), &at)?;
                let me = b.leaf(usize::MAX);
                b.set_pose(me, pose);
                let p = go(instance, pv, format!("{at}.pass"), b)?;
                let f = go(instance, fv, format!("{at}.fail"), b)?;
                b.set(
                    me,
                    Vertex::Test {
                        task: i,
                        pass: p,
                        fail: f,
                    },
                );
                Ok(me)
            }
            (None, None) => Err(TreeError::Malformed {
                at,
                what: "a vertex needs \"task\" (with \"pass\" and \"fail\") or \"fault\"".into(),
            }),
        }
    }
    let mut b = PolicyTree::builder();
    let root = go(instance, v, "tree".into(), &mut b)?;
    Ok(b.finish(root))
}

/// Parses a tree file's text for `instance`. The tree's structure is read
/// here; its validity (splits, leaves) is checked by [`crate::evaluate`].
pub fn tree_file_from_str(instance: &Instance, text: &str, path: &Path) -> Result<TreeFile, Error> {
    tree_file_from_str_for(instance, text, path, true)
}

/// As [`tree_file_from_str`]; with `check_name`, a tree whose `instance`
/// field names another instance is refused before its vertices are read
/// (a tree of another instance would otherwise fail with a puzzling
/// "unknown task" or "a leaf is missing").
pub fn tree_file_from_str_for(
    instance: &Instance,
    text: &str,
    path: &Path,
    check_name: bool,
) -> Result<TreeFile, Error> {
    let v: Value = parse(text, path)?;
    let mut obj = match v {
        Value::Object(m) => m,
        other => {
            return Err(Error::Format {
                path: path.to_path_buf(),
                message: format!("expected a JSON object with a \"tree\" field, found {other}"),
            })
        }
    };
    let field_err = |field: &str, what: String| Error::Format {
        path: path.to_path_buf(),
        message: format!("{field}: {what}"),
    };
    // The SPEC's file wraps the root vertex in "tree"; a bare root vertex
    // (what other tools may write) is read as the tree itself.
    let tree_v = match obj.remove("tree") {
        Some(t) => t,
        None if ["task", "fault", "faults"]
            .iter()
            .any(|k| obj.contains_key(*k)) =>
        {
            Value::Object(std::mem::take(&mut obj))
        }
        None => return Err(field_err(
            "tree",
            "missing field (a tree file is {\"tree\": {\"task\": ...}}, or the root vertex alone)"
                .into(),
        )),
    };
    let instance_name = match obj.remove("instance") {
        Some(Value::String(s)) => s,
        None => instance.name().to_string(),
        Some(other) => {
            return Err(field_err(
                "instance",
                format!("expected a string, found {other}"),
            ))
        }
    };
    if check_name && instance_name != instance.name() {
        return Err(field_err(
            "instance",
            format!(
                "the tree is for instance {instance_name:?}, not {:?}; give that instance, or --ignore-name to read it anyway",
                instance.name()
            ),
        ));
    }
    let method = match obj.remove("method") {
        Some(Value::String(s)) => s,
        None => String::new(),
        Some(other) => {
            return Err(field_err(
                "method",
                format!("expected a string, found {other}"),
            ))
        }
    };
    let expected_duration = match obj.remove("expected_duration") {
        Some(Value::Number(n)) => n.as_f64(),
        None | Some(Value::Null) => None,
        Some(other) => {
            return Err(field_err(
                "expected_duration",
                format!("expected a number, found {other}"),
            ))
        }
    };
    let tree = tree_from_value(instance, &tree_v).map_err(|source| Error::Tree {
        path: path.to_path_buf(),
        error: source,
    })?;
    Ok(TreeFile {
        instance: instance_name,
        method,
        expected_duration,
        tree,
        extra: obj,
    })
}

/// Reads a tree file for `instance`.
pub fn read_tree(instance: &Instance, path: &Path) -> Result<TreeFile, Error> {
    tree_file_from_str(instance, &read_text(path)?, path)
}

/// Reads a tree file for `instance`; `check_name` as in [`tree_file_from_str_for`].
pub fn read_tree_for(
    instance: &Instance,
    path: &Path,
    check_name: bool,
) -> Result<TreeFile, Error> {
    tree_file_from_str_for(instance, &read_text(path)?, path, check_name)
}

/// A tree file's JSON text: instance, method, expected_duration, extras, tree.
pub fn tree_file_to_string(
    instance: &Instance,
    method: &str,
    expected_duration: f64,
    extra: &Map<String, Value>,
    tree: &PolicyTree,
) -> String {
    let mut m = Map::new();
    m.insert("instance".into(), Value::from(instance.name()));
    m.insert("method".into(), Value::from(method));
    m.insert("expected_duration".into(), json_f64(expected_duration));
    for (k, v) in extra {
        m.insert(k.clone(), v.clone());
    }
    m.insert("tree".into(), tree_to_value(instance, tree));
    let mut s = serde_json::to_string_pretty(&Value::Object(m)).unwrap_or_default();
    s.push('\n');
    s
}
