//! The seeded random instance generator (SPEC section 5).
//!
//! # The model
//!
//! A PCB of `board_mm` (default 200 x 150 mm) carries N measurement points,
//! placed uniformly at random; the robot's home is off the board, at
//! `home_mm` (default (100, -60), in front of its middle). Each task needs one
//! of `instruments` (default: multimeter, oscilloscope, power supply), drawn
//! uniformly. The time to execute task j right after position i is
//!
//! ```text
//! t[i][j] = travel(i, j) + changeover(i, j) + own(j)        (i != j)
//! travel  = euclidean distance / speed_mm_per_s (default 250 mm/s)
//! changeover = 0 for the same instrument, changeover_s (default 2 s) between
//!              two instruments, changeover_s / 2 between home and any one
//! own(j)  = uniform in [own_min_s, own_max_s] (default 0.5 .. 2.5 s):
//!           approach, contact, measure, retract; own(home) = 0
//! ```
//!
//! Travel and changeover are metrics and own(j) >= 0, so t satisfies the
//! triangle inequality. Times are computed in whole milliseconds (integers,
//! so every machine computes the same numbers), and the 1 ms rounding
//! slack is removed by an exact integer shortest-path closure.
//!
//! **Fast mode**, for N or K above [`FAST_ABOVE`] (sizes the generator
//! refused before, so no earlier instance changes): travel times are rounded
//! *up* to whole milliseconds, which keeps the triangle inequality
//! (`ceil(a + b) <= ceil(a) + ceil(b)`), and the O(N^3) closure is skipped;
//! the rest is the same.
//!
//! Signatures: with `fault_free` (default on) F1 passes every task; with
//! `dead_board` (default on) FK fails every task; the others are drawn
//! bit by bit with P(fail) = `fail_density` (default 0.3), redrawn until all
//! signatures are distinct (sampled without replacement from all 2^N codes
//! when K is more than half of them). Priors are Dirichlet(`alpha`, default
//! 1), rounded to millionths (each at least 1e-6) and summing to exactly 1.
//!
//! Instance i of a batch (i = 1..count) draws from ChaCha8 seeded with
//! `seed` on stream i, so one instance does not depend on the count.

use crate::error::Error;
use crate::instance::{Instance, InstanceData, ValidateOptions};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Gamma};
use serde::Serialize;
use serde_json::{Map, Value};
use std::collections::HashSet;

/// The generator's parameters; see the module docs for the model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GeneratorConfig {
    pub tasks: usize,
    pub faults: usize,
    pub seed: u64,
    pub board_mm: (f64, f64),
    pub home_mm: (f64, f64),
    pub speed_mm_per_s: f64,
    pub instruments: Vec<String>,
    pub changeover_s: f64,
    pub own_min_s: f64,
    pub own_max_s: f64,
    pub fail_density: f64,
    pub alpha: f64,
    pub fault_free: bool,
    pub dead_board: bool,
    /// Ambiguity groups to plant: this many of the random faults copy the
    /// signature of another random fault (the instance then has
    /// `ambiguity_groups: true`). 0, the default, changes nothing.
    #[serde(skip_serializing_if = "is_zero")]
    pub groups: usize,
    /// Poses per task (SPEC 7.1, `--poses P`; `None`, the default, changes
    /// nothing): see [`extend`] for the model.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pose_model: Option<extend::PoseModel>,
    /// Stationary (software) tasks to add (SPEC 7.2, `--stationary S`; 0,
    /// the default, changes nothing): see [`extend`].
    #[serde(skip_serializing_if = "is_zero")]
    pub stationary: usize,
}

pub mod extend;

fn is_zero(x: &usize) -> bool {
    *x == 0
}

impl GeneratorConfig {
    /// The documented defaults for N tasks, K faults and a seed.
    pub fn new(tasks: usize, faults: usize, seed: u64) -> Self {
        GeneratorConfig {
            tasks,
            faults,
            seed,
            board_mm: (200.0, 150.0),
            home_mm: (100.0, -60.0),
            speed_mm_per_s: 250.0,
            instruments: vec!["multimeter".into(), "oscilloscope".into(), "power".into()],
            changeover_s: 2.0,
            own_min_s: 0.5,
            own_max_s: 2.5,
            fail_density: 0.3,
            alpha: 1.0,
            fault_free: true,
            dead_board: true,
            groups: 0,
            pose_model: None,
            stationary: 0,
        }
    }

    /// Whether these settings can generate an instance (the error says why).
    pub fn check(&self) -> Result<(), Error> {
        let bad = |m: String| Err(Error::Generator(m));
        if self.tasks == 0 {
            return bad("--tasks must be at least 1".into());
        }
        if self.faults == 0 {
            return bad("--faults must be at least 1".into());
        }
        let reserved = (self.fault_free && self.faults >= 1) as usize
            + (self.dead_board && self.faults >= 2) as usize;
        if self.groups > 0 && 2 * self.groups + reserved > self.faults {
            return bad(format!(
                "--groups {}: needs at least {} faults (each group is a random fault and its copy)",
                self.groups,
                2 * self.groups + reserved
            ));
        }
        let distinct = self.faults - self.groups;
        if self.tasks < 63 && distinct as u64 > (1u64 << self.tasks) {
            return bad(format!(
                "--faults {} > 2^{} = {}: that many faults cannot have distinct signatures over {} tasks",
                self.faults,
                self.tasks,
                1u64 << self.tasks,
                self.tasks
            ));
        }
        if self.faults > crate::MAX_FAULTS || self.tasks > crate::MAX_TASKS {
            return bad(format!(
                "at most {} tasks and {} faults are supported",
                crate::MAX_TASKS,
                crate::MAX_FAULTS
            ));
        }
        if !(self.fail_density > 0.0 && self.fail_density < 1.0) {
            return bad(format!(
                "fail density {} must be in (0, 1)",
                self.fail_density
            ));
        }
        if !(self.alpha > 0.0 && self.alpha.is_finite()) {
            return bad(format!("Dirichlet alpha {} must be > 0", self.alpha));
        }
        if !(self.speed_mm_per_s > 0.0 && self.speed_mm_per_s.is_finite()) {
            return bad(format!("speed {} must be > 0", self.speed_mm_per_s));
        }
        if !(0.0..=self.own_max_s).contains(&self.own_min_s) || !self.own_max_s.is_finite() {
            return bad("own durations need 0 <= min <= max".into());
        }
        if self.instruments.is_empty() || self.changeover_s.is_nan() || self.changeover_s < 0.0 {
            return bad("at least one instrument and a changeover >= 0 are needed".into());
        }
        extend::check(self)
    }
}

/// Sizes beyond this many tasks or faults use the fast mode (module docs);
/// no instance up to it changes.
pub const FAST_ABOVE: usize = 1024;

/// The name of instance `index` (1-based) of a batch: `diag{N}x{K}_{index}`.
pub fn instance_name(tasks: usize, faults: usize, index: usize) -> String {
    format!("diag{tasks}x{faults}_{index}")
}

fn ms(seconds: f64) -> i64 {
    (seconds * 1000.0).round() as i64
}

/// Generates instance `index` (1-based) for `cfg`.
pub fn generate(cfg: &GeneratorConfig, index: usize) -> Result<Instance, Error> {
    cfg.check()?;
    let (n, k) = (cfg.tasks, cfg.faults);
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    rng.set_stream(index as u64);
    // The draws in this order: locations, signatures, priors.
    let points = draw_points(cfg, &mut rng);
    let n1 = n + 1;
    let fast = n > FAST_ABOVE || k > FAST_ABOVE;
    let t = extend::matrix(cfg, &points, fast);
    let sigs = draw_signatures(cfg, &mut rng);
    let units = draw_priors(cfg, &mut rng)?;
    let mut data = InstanceData {
        name: extend::name(cfg, index),
        tasks: (1..=n).map(|i| format!("T{i}")).collect(),
        faults: sigs
            .iter()
            .enumerate()
            .map(|(i, s)| {
                (
                    format!("F{}", i + 1),
                    units[i] as f64 / 1e6,
                    s.iter().map(|&b| if b { '1' } else { '0' }).collect(),
                )
            })
            .collect(),
        durations: (0..n1)
            .map(|i| (0..n1).map(|j| t[i * n1 + j] as f64 / 1000.0).collect())
            .collect(),
        extra: provenance(cfg, index, &points),
        ambiguity_groups: cfg.groups > 0,
        ..InstanceData::default()
    };
    extend::apply(cfg, index, &points, fast, &mut data);
    Instance::new(data, ValidateOptions::default())
        .map(|(i, _)| i)
        .map_err(|e| Error::Generator(format!("generated an invalid instance: {e}")))
}

/// Home and the N task locations (0.1 mm grid), their instruments and own
/// times (ms; home's is 0).
fn draw_points(cfg: &GeneratorConfig, rng: &mut ChaCha8Rng) -> Vec<extend::Point> {
    let n = cfg.tasks;
    let mut xy = Vec::with_capacity(n + 1);
    xy.push(cfg.home_mm);
    let mut kind = vec![usize::MAX];
    for _ in 0..n {
        let x = (rng.gen_range(0.0..cfg.board_mm.0) * 10.0f64).round() / 10.0;
        let y = (rng.gen_range(0.0..cfg.board_mm.1) * 10.0f64).round() / 10.0;
        xy.push((x, y));
        kind.push(rng.gen_range(0..cfg.instruments.len()));
    }
    let own: Vec<i64> = std::iter::once(0)
        .chain((0..n).map(|_| rng.gen_range(ms(cfg.own_min_s)..=ms(cfg.own_max_s))))
        .collect();
    (0..=n)
        .map(|i| extend::Point {
            xy: xy[i],
            kind: kind[i],
            own: own[i],
            angle: 0.0,
        })
        .collect()
}

/// The K distinct signatures (the planted groups' copies aside): the
/// fault-free one first and the dead board last when reserved.
fn draw_signatures(cfg: &GeneratorConfig, rng: &mut ChaCha8Rng) -> Vec<Vec<bool>> {
    let (n, k) = (cfg.tasks, cfg.faults);
    let mut sigs: Vec<Vec<bool>> = Vec::with_capacity(k);
    let mut seen: HashSet<Vec<bool>> = HashSet::new();
    let reserved_ff = cfg.fault_free && k >= 1;
    let reserved_db = cfg.dead_board && k >= 2;
    if reserved_ff {
        seen.insert(vec![false; n]);
    }
    if reserved_db {
        seen.insert(vec![true; n]);
    }
    let random = k - reserved_ff as usize - reserved_db as usize - cfg.groups;
    let space = if n < 63 { 1u64 << n } else { u64::MAX };
    if n < 63 && (k as u64) * 2 > space {
        let mut codes: Vec<u64> = (0..space)
            .filter(|&c| {
                let v: Vec<bool> = (0..n).map(|b| (c >> b) & 1 == 1).collect();
                !seen.contains(&v)
            })
            .collect();
        codes.shuffle(rng);
        for &c in codes.iter().take(random) {
            sigs.push((0..n).map(|b| (c >> b) & 1 == 1).collect());
        }
    } else {
        while sigs.len() < random {
            let s: Vec<bool> = (0..n).map(|_| rng.gen_bool(cfg.fail_density)).collect();
            if seen.insert(s.clone()) {
                sigs.push(s);
            }
        }
    }
    // Planted groups: copies of random faults' signatures (no draw at all
    // when there are none, so the default instances stay byte-identical).
    if cfg.groups > 0 {
        // G distinct random faults are copied: G groups of two.
        for of in rand::seq::index::sample(rng, random, cfg.groups).into_vec() {
            sigs.push(sigs[of].clone());
        }
    }
    if reserved_ff {
        sigs.insert(0, vec![false; n]);
    }
    if reserved_db {
        sigs.push(vec![true; n]);
    }
    sigs
}

/// The priors: Dirichlet(alpha) through normalised Gamma draws, in
/// millionths summing to 1,000,000 (the largest takes the rounding).
fn draw_priors(cfg: &GeneratorConfig, rng: &mut ChaCha8Rng) -> Result<Vec<i64>, Error> {
    let k = cfg.faults;
    let gamma = Gamma::new(cfg.alpha, 1.0).map_err(|e| Error::Generator(e.to_string()))?;
    let g: Vec<f64> = (0..k).map(|_| gamma.sample(rng)).collect();
    let total: f64 = g.iter().sum();
    let mut units: Vec<i64> = g
        .iter()
        .map(|x| ((x / total) * 1e6).round().max(1.0) as i64)
        .collect();
    let diff = 1_000_000 - units.iter().sum::<i64>();
    if let Some(big) = (0..k).max_by_key(|&i| (units[i], std::cmp::Reverse(i))) {
        units[big] += diff;
    }
    if units.iter().any(|&u| u < 1) {
        // The rounding up of the many priors below half a millionth (tens
        // of thousands of faults) left the largest below one: each fault
        // gets one millionth, and the rest is shared by the largest
        // remainders instead. (Only here, so that every instance the rule
        // above could draw stays byte-identical.)
        return apportioned(&g, total).ok_or_else(|| {
            Error::Generator(format!(
                "K = {k} faults cannot each get a prior of at least 1e-6"
            ))
        });
    }
    Ok(units)
}

/// Millionths summing to 1,000,000 with at least one each: one, plus the
/// share `g / total` of the rest rounded down, plus one more to the
/// largest remainders (ties to the lower index); None above a million
/// faults.
fn apportioned(g: &[f64], total: f64) -> Option<Vec<i64>> {
    let rest = 1_000_000i64
        .checked_sub(g.len() as i64)
        .filter(|&r| r >= 0)?;
    let exact: Vec<f64> = g.iter().map(|x| x / total * rest as f64).collect();
    let mut units: Vec<i64> = exact.iter().map(|e| 1 + e.floor() as i64).collect();
    let short = 1_000_000 - units.iter().sum::<i64>();
    let mut by_remainder: Vec<usize> = (0..g.len()).collect();
    by_remainder.sort_by(|&a, &b| {
        let (ra, rb) = (exact[a] - exact[a].floor(), exact[b] - exact[b].floor());
        rb.total_cmp(&ra).then(a.cmp(&b))
    });
    for &i in by_remainder.iter().take(short.max(0) as usize) {
        units[i] += 1;
    }
    (units.iter().sum::<i64>() == 1_000_000).then_some(units)
}

/// The file's provenance fields: the generator's settings, the task
/// locations and instruments, and home.
fn provenance(cfg: &GeneratorConfig, index: usize, points: &[extend::Point]) -> Map<String, Value> {
    let mut extra = Map::new();
    let mut gen = serde_json::to_value(cfg).unwrap_or(Value::Null);
    if let Value::Object(m) = &mut gen {
        m.insert("index".into(), Value::from(index));
        m.insert("model".into(), Value::from("pcb-travel+changeover+own"));
    }
    extra.insert("generator".into(), gen);
    extra.insert(
        "locations".into(),
        Value::Array(
            points
                .iter()
                .enumerate()
                .skip(1)
                .map(|(p, pt)| {
                    serde_json::json!({
                        "task": format!("T{p}"),
                        "x_mm": pt.xy.0,
                        "y_mm": pt.xy.1,
                        "instrument": cfg.instruments[pt.kind],
                    })
                })
                .collect(),
        ),
    );
    extra.insert(
        "home".into(),
        serde_json::json!({"x_mm": cfg.home_mm.0, "y_mm": cfg.home_mm.1}),
    );
    extra
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::json::instance_to_string;
    use sha2::{Digest, Sha256};

    /// Up to 100,000 faults (the instance limit) the priors are at least a
    /// millionth each and sum to one: past about 25,000 faults the rounding
    /// of the small priors up to a millionth used to drive the largest
    /// below zero, and generate refused.
    #[test]
    fn tens_of_thousands_of_faults_get_priors_of_at_least_a_millionth() {
        for (k, alpha) in [(30_000, 1.0), (100_000, 1.0), (60_000, 0.3)] {
            let mut g = GeneratorConfig::new(20, k, 1);
            g.alpha = alpha;
            let mut rng = ChaCha8Rng::seed_from_u64(3);
            let units = draw_priors(&g, &mut rng).unwrap();
            assert_eq!(units.len(), k);
            assert!(units.iter().all(|&u| u >= 1), "{k} faults");
            assert_eq!(units.iter().sum::<i64>(), 1_000_000, "{k} faults");
        }
        // Apportioned: proportional to the draws, within one millionth.
        let g = [5.0, 3.0, 2.0, 0.0];
        let units = apportioned(&g, 10.0).unwrap();
        // One each, then 999,996 shared: 499,998 + 299,998.8 + 199,999.2 + 0,
        // the one left over to the largest remainder (0.8).
        assert_eq!(units, vec![499_999, 300_000, 200_000, 1]);
        assert!(apportioned(&vec![1.0; 1_000_001], 1.0e6).is_none());
    }

    #[test]
    fn generated_instances_are_valid_and_metric() {
        for (n, k) in [(5, 5), (10, 10), (4, 16), (25, 40), (3, 1)] {
            let inst = generate(&GeneratorConfig::new(n, k, 7), 1).unwrap();
            assert_eq!((inst.n_tasks(), inst.n_faults()), (n, k));
            assert!(inst.triangle_violations().is_empty(), "{n}x{k}");
            assert_eq!(inst.name(), format!("diag{n}x{k}_1"));
        }
    }

    #[test]
    fn the_same_parameters_and_seed_give_the_same_bytes() {
        let cfg = GeneratorConfig::new(10, 10, 2024);
        let a = instance_to_string(&generate(&cfg, 3).unwrap());
        let b = instance_to_string(&generate(&cfg, 3).unwrap());
        assert_eq!(a, b);
        assert_ne!(a, instance_to_string(&generate(&cfg, 4).unwrap()));
        // Golden digest: a change here changes every committed result.
        let digest = format!("{:x}", Sha256::digest(a.as_bytes()));
        assert_eq!(digest, GOLDEN_10X10_SEED2024_3, "generator output changed");
    }

    /// The file is laid out by serde_json (keys in the SPEC's order: name, tasks,
    /// faults, durations, then the generator's fields) since the keys keep
    /// their insertion order; the parsed content equals the files of the
    /// earlier, alphabetical layout.
    const GOLDEN_10X10_SEED2024_3: &str =
        "14b1770cf530eee7f7fea0f7c626d9efef1078aa7f79e866eec3df7be00364d9";

    #[test]
    fn the_fast_mode_for_large_sizes_is_metric_and_beyond_the_old_limit() {
        let inst = generate(&GeneratorConfig::new(40, 1500, 3), 1).unwrap();
        assert_eq!(inst.n_faults(), 1500);
        assert!(inst.triangle_violations().is_empty());
        let t = std::time::Instant::now();
        let big = generate(&GeneratorConfig::new(1100, 2000, 3), 1).unwrap();
        assert_eq!((big.n_tasks(), big.n_faults()), (1100, 2000));
        assert!(t.elapsed().as_secs_f64() < 20.0, "{:?}", t.elapsed());
    }

    #[test]
    fn planted_groups_share_signatures_and_stay_reproducible() {
        let mut cfg = GeneratorConfig::new(8, 12, 5);
        cfg.groups = 3;
        let a = generate(&cfg, 1).unwrap();
        assert!(a.ambiguity_groups() && a.has_groups());
        let distinct: HashSet<String> = a.faults().iter().map(|f| f.signature_string()).collect();
        assert_eq!(distinct.len(), 9);
        let groups = (0..12)
            .filter(|&k| a.representative(k) == k && a.group(k).len() == 2)
            .count();
        assert_eq!(groups, 3, "three groups of two");
        assert_eq!(
            instance_to_string(&a),
            instance_to_string(&generate(&cfg, 1).unwrap())
        );
        assert!(instance_to_string(&a).contains("\"groups\": 3"));
        cfg.groups = 6;
        assert!(generate(&cfg, 1).is_err());
    }

    #[test]
    fn too_many_faults_for_the_tasks_is_an_error() {
        let e = generate(&GeneratorConfig::new(3, 9, 1), 1)
            .unwrap_err()
            .to_string();
        assert!(e.contains("2^3"), "{e}");
        assert!(generate(&GeneratorConfig::new(3, 8, 1), 1).is_ok());
    }
}
