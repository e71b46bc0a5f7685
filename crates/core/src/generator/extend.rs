//! The generator's extensions: poses (`--poses P`, SPEC 7.1) and
//! stationary software tasks (`--stationary S`, SPEC 7.2).
//!
//! Both draw from their own random stream (stream `index + 2^32` of the
//! seed), after the base instance is complete: the base draws, and so the
//! default instances, are unchanged, and an extended instance's robotic
//! tasks, faults and priors are those of the plain instance with the same
//! seed.
//!
//! # Poses
//!
//! Each robotic task gets `m` poses, `m` uniform in `1..=P`. Its first pose
//! is the plain instance's approach (straight down onto the measurement
//! point: the same location, angle 0 and own time, so `--poses 1` gives the
//! plain instance's durations). Each further pose approaches the point
//! from a tilted direction: the tool stands `approach_mm` (uniform in
//! `[approach_min_mm, approach_max_mm]`, default 5 .. 25 mm) away from the
//! point at a random heading `angle` in `[0, 2 pi)`, and its own time is
//! the task's times a factor uniform in `[own_factor_min, own_factor_max]`
//! (default 0.8 .. 1.5: some approaches are quicker to make contact, others
//! slower). From position `p` to pose `q`:
//!
//! ```text
//! t[p][q] = travel(p, q) + changeover(p, q) + reorient(p, q) + own(q)
//! reorient = reorient_s (default 1 s) * angular distance of the headings / pi
//! ```
//!
//! with travel and changeover as in the base model (the pose's location
//! and its task's instrument; home and the first poses have heading 0).
//! The angular distance on the circle is a metric, so the sum still keeps
//! the triangle inequality (and the integer closure removes the rounding).
//! Poses are named `P{i}{a, b, c, ...}` (`P3b`: task T3's second pose).
//!
//! # Stationary tasks
//!
//! S software tasks follow the robotic ones, in this order (with the
//! duration each draws uniformly, in seconds): `POWER_CYCLE` 4 .. 8,
//! `BIST` (built-in self test) 2 .. 5, `BOOT_LOG` (read the boot log) 1 .. 3,
//! `FW_CHECKSUM` 1 .. 2, `JTAG_SCAN` 2 .. 4, `SUPPLY_CURRENT` 0.5 .. 1.5,
//! then `SW7`, `SW8`, ... at 1 .. 4. Their signature columns: the
//! fault-free fault passes, the dead board fails, any other signature fails
//! with the fail density; faults with the same signature (planted groups)
//! get the same bits, so groups stay groups.

use super::{ms, GeneratorConfig};
use crate::error::Error;
use crate::instance::InstanceData;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use serde_json::Value;
use std::collections::HashMap;

/// The pose model's parameters (module docs).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PoseModel {
    /// P: each robotic task gets 1..=P poses.
    pub poses: usize,
    pub approach_min_mm: f64,
    pub approach_max_mm: f64,
    pub reorient_s: f64,
    pub own_factor_min: f64,
    pub own_factor_max: f64,
}

impl PoseModel {
    /// The documented defaults with up to `poses` poses per task.
    pub fn new(poses: usize) -> Self {
        PoseModel {
            poses,
            approach_min_mm: 5.0,
            approach_max_mm: 25.0,
            reorient_s: 1.0,
            own_factor_min: 0.8,
            own_factor_max: 1.5,
        }
    }
}

/// The software tasks' names and duration ranges (s), in order.
const SOFTWARE: &[(&str, f64, f64)] = &[
    ("POWER_CYCLE", 4.0, 8.0),
    ("BIST", 2.0, 5.0),
    ("BOOT_LOG", 1.0, 3.0),
    ("FW_CHECKSUM", 1.0, 2.0),
    ("JTAG_SCAN", 2.0, 4.0),
    ("SUPPLY_CURRENT", 0.5, 1.5),
];

/// A robot position of the model: location, instrument kind (`usize::MAX`
/// at home), own time (ms) and approach heading (radians).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Point {
    pub xy: (f64, f64),
    pub kind: usize,
    pub own: i64,
    pub angle: f64,
}

/// The checks of the extension settings.
pub(crate) fn check(cfg: &GeneratorConfig) -> Result<(), Error> {
    let bad = |m: String| Err(Error::Generator(m));
    if let Some(p) = &cfg.pose_model {
        if p.poses == 0 {
            return bad("--poses must be at least 1".into());
        }
        if !(0.0..=p.approach_max_mm).contains(&p.approach_min_mm) || !p.approach_max_mm.is_finite()
        {
            return bad("pose approach distances need 0 <= min <= max".into());
        }
        if !(0.0..=p.own_factor_max).contains(&p.own_factor_min) || !p.own_factor_max.is_finite() {
            return bad("pose own-time factors need 0 <= min <= max".into());
        }
        if !(p.reorient_s >= 0.0 && p.reorient_s.is_finite()) {
            return bad(format!("reorientation time {} must be >= 0", p.reorient_s));
        }
    }
    if cfg.stationary > 1000 {
        return bad(format!("--stationary {}: at most 1000", cfg.stationary));
    }
    Ok(())
}

/// The integer matrix (ms) over `points` (point 0 is home), with the exact
/// closure unless `fast` (module docs of [`super`]).
pub(crate) fn matrix(cfg: &GeneratorConfig, points: &[Point], fast: bool) -> Vec<i64> {
    let n1 = points.len();
    let reorient = cfg.pose_model.as_ref().map_or(0.0, |p| p.reorient_s);
    let mut t = vec![0i64; n1 * n1];
    for (i, a) in points.iter().enumerate() {
        for (j, b) in points.iter().enumerate() {
            if i == j {
                continue;
            }
            let (dx, dy) = (a.xy.0 - b.xy.0, a.xy.1 - b.xy.1);
            let secs = (dx * dx + dy * dy).sqrt() / cfg.speed_mm_per_s;
            let travel = if fast {
                (secs * 1000.0).ceil() as i64
            } else {
                ms(secs)
            };
            let change = match (a.kind, b.kind) {
                (x, y) if x == y => 0,
                (usize::MAX, _) | (_, usize::MAX) => ms(cfg.changeover_s / 2.0),
                _ => ms(cfg.changeover_s),
            };
            let turn = if a.angle == b.angle {
                0
            } else {
                let d = (a.angle - b.angle).abs() % std::f64::consts::TAU;
                let d = d.min(std::f64::consts::TAU - d);
                if fast {
                    (reorient * d / std::f64::consts::PI * 1000.0).ceil() as i64
                } else {
                    ms(reorient * d / std::f64::consts::PI)
                }
            };
            t[i * n1 + j] = travel + change + turn + b.own;
        }
    }
    for m in (0..n1).filter(|_| !fast) {
        for i in 0..n1 {
            for j in 0..n1 {
                let via = t[i * n1 + m] + t[m * n1 + j];
                if i != j && via < t[i * n1 + j] {
                    t[i * n1 + j] = via;
                }
            }
        }
    }
    t
}

/// Adds the poses and the stationary tasks of `cfg` to the base instance
/// `data` (no change, and no draw, without them).
pub(crate) fn apply(
    cfg: &GeneratorConfig,
    index: usize,
    base: &[Point],
    fast: bool,
    data: &mut InstanceData,
) {
    if cfg.pose_model.is_none() && cfg.stationary == 0 {
        return;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    rng.set_stream(index as u64 + (1u64 << 32));
    if let Some(model) = &cfg.pose_model {
        add_poses(cfg, model, base, fast, &mut rng, data);
    }
    if cfg.stationary > 0 {
        add_stationary(cfg, &mut rng, data);
    }
}

fn add_poses(
    cfg: &GeneratorConfig,
    model: &PoseModel,
    base: &[Point],
    fast: bool,
    rng: &mut ChaCha8Rng,
    data: &mut InstanceData,
) {
    let mut points = vec![base[0]];
    let mut poses = Vec::new();
    let mut listed = Vec::new();
    for (i, point) in base.iter().enumerate().skip(1) {
        let m = rng.gen_range(1..=model.poses);
        for r in 0..m {
            let p = if r == 0 {
                *point
            } else {
                let angle = rng.gen_range(0.0..std::f64::consts::TAU);
                let dist = rng.gen_range(model.approach_min_mm..=model.approach_max_mm);
                let factor = rng.gen_range(model.own_factor_min..=model.own_factor_max);
                let x = ((point.xy.0 + dist * angle.cos()) * 10.0).round() / 10.0;
                let y = ((point.xy.1 + dist * angle.sin()) * 10.0).round() / 10.0;
                Point {
                    xy: (x, y),
                    kind: point.kind,
                    own: (point.own as f64 * factor).round() as i64,
                    angle: (angle * 1000.0).round() / 1000.0,
                }
            };
            let name = format!("P{i}{}", pose_letter(r));
            listed.push(serde_json::json!({
                "pose": name, "task": format!("T{i}"), "x_mm": p.xy.0, "y_mm": p.xy.1,
                "heading_rad": p.angle,
            }));
            poses.push((name, format!("T{i}")));
            points.push(p);
        }
    }
    let n1 = points.len();
    let t = matrix(cfg, &points, fast);
    data.durations = (0..n1)
        .map(|i| (0..n1).map(|j| t[i * n1 + j] as f64 / 1000.0).collect())
        .collect();
    data.poses = Some(poses);
    data.extra
        .insert("pose_locations".into(), Value::Array(listed));
}

/// `a`, `b`, ..., `z`, `aa`, `ab`, ...
fn pose_letter(r: usize) -> String {
    let letters = b"abcdefghijklmnopqrstuvwxyz";
    if r < 26 {
        (letters[r] as char).to_string()
    } else {
        format!("{}{}", pose_letter(r / 26 - 1), letters[r % 26] as char)
    }
}

fn add_stationary(cfg: &GeneratorConfig, rng: &mut ChaCha8Rng, data: &mut InstanceData) {
    let n = data.tasks.len();
    for s in 0..cfg.stationary {
        let (name, lo, hi) = match SOFTWARE.get(s) {
            Some(&(name, lo, hi)) => (name.to_string(), lo, hi),
            None => (format!("SW{}", s + 1), 1.0, 4.0),
        };
        let d = rng.gen_range(ms(lo)..=ms(hi)) as f64 / 1000.0;
        data.tasks.push(name.clone());
        data.stationary.push((name, d));
    }
    let (all_pass, all_fail) = ("0".repeat(n), "1".repeat(n));
    let mut bits: HashMap<String, String> = HashMap::new();
    for f in data.faults.iter_mut() {
        let extra = match f.2.as_str() {
            s if s == all_pass && cfg.fault_free => "0".repeat(cfg.stationary),
            s if s == all_fail && cfg.dead_board => "1".repeat(cfg.stationary),
            s => bits
                .entry(s.to_string())
                .or_insert_with(|| {
                    (0..cfg.stationary)
                        .map(|_| {
                            if rng.gen_bool(cfg.fail_density) {
                                '1'
                            } else {
                                '0'
                            }
                        })
                        .collect()
                })
                .clone(),
        };
        f.2.push_str(&extra);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generator::generate;
    use crate::json::instance_to_string;

    fn cfg(n: usize, k: usize, poses: usize, stationary: usize) -> GeneratorConfig {
        let mut c = GeneratorConfig::new(n, k, 11);
        c.pose_model = (poses > 0).then(|| PoseModel::new(poses));
        c.stationary = stationary;
        c
    }

    #[test]
    fn pose_instances_are_metric_reproducible_and_extend_the_plain_one() {
        let plain = generate(&cfg(12, 20, 0, 0), 2).unwrap();
        let posed = generate(&cfg(12, 20, 3, 0), 2).unwrap();
        let poses = posed.poses().unwrap();
        assert!(poses.len() > 12 && poses.len() <= 36, "{}", poses.len());
        assert!((0..12).all(|i| (1..=3).contains(&poses.of_task(i).len())));
        assert!(posed.triangle_violations().is_empty());
        assert_eq!(plain.faults(), posed.faults(), "the same faults and priors");
        // Each task's first pose is the plain instance's position.
        let first: Vec<usize> = (0..12).map(|i| poses.of_task(i)[0] + 1).collect();
        for (a, &p) in first.iter().enumerate() {
            assert_eq!(posed.t(0, p), plain.t(0, a + 1));
        }
        let again = generate(&cfg(12, 20, 3, 0), 2).unwrap();
        assert_eq!(instance_to_string(&posed), instance_to_string(&again));
        let one = generate(&cfg(12, 20, 1, 0), 2).unwrap();
        assert_eq!(one.to_data().durations, plain.to_data().durations);
    }

    #[test]
    fn stationary_tasks_get_durations_and_columns_that_keep_groups() {
        let mut c = cfg(6, 10, 2, 3);
        c.groups = 2;
        let inst = generate(&c, 1).unwrap();
        assert_eq!(inst.n_tasks(), 9);
        assert_eq!(&inst.tasks()[6..], ["POWER_CYCLE", "BIST", "BOOT_LOG"]);
        let d = inst.stationary_duration(6).unwrap();
        assert!((4.0..=8.0).contains(&d), "{d}");
        assert!(inst.has_groups(), "planted groups survive the new columns");
        let groups = (0..10)
            .filter(|&k| inst.representative(k) == k && inst.group(k).len() == 2)
            .count();
        assert_eq!(groups, 2);
        assert_eq!(inst.faults()[0].signature_string(), "0".repeat(9));
        assert_eq!(inst.faults()[9].signature_string(), "1".repeat(9));
        assert!(inst.triangle_violations().is_empty());
    }

    #[test]
    fn bad_extension_settings_are_refused() {
        let mut c = cfg(4, 4, 0, 0);
        c.pose_model = Some(PoseModel::new(0));
        assert!(generate(&c, 1).unwrap_err().to_string().contains("--poses"));
        c.pose_model = Some(PoseModel {
            approach_min_mm: 9.0,
            approach_max_mm: 1.0,
            ..PoseModel::new(2)
        });
        assert!(generate(&c, 1).is_err());
    }
}
