//! Uncertain outcomes for generated instances (`generate --uncertain`).
//!
//! Applied to an instance the deterministic generator made, from its own
//! random stream (ChaCha8 seeded with `seed` on stream `1000 + index`), so
//! the deterministic instance is the same with or without it:
//!
//! - each (fault, task) entry becomes `x` (a don't-care: P(fail) = 0.5)
//!   with probability `dont_care`, drawn fault by fault, task by task; a
//!   fault whose fail probabilities come out equal to an earlier fault's
//!   gets its original row back (rows without `x` are the original,
//!   pairwise distinct signatures, so this ends distinct);
//! - `false_alarm` (a rate > 0) is given for every task whose column (after the
//!   `x`s) has a 0, `missed_detection` for every task whose column has a 1;
//! - `misdiagnosis_cost` is set to the given cost.
//!
//! The parameters are recorded under `generator.uncertain` in the file.

use crate::error::Error;
use crate::instance::{Instance, ValidateOptions};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};

/// The parameters of the uncertain outcomes added to a generated instance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UncertainGenerator {
    /// Fraction of the (fault, task) entries made don't-care (`x`).
    pub dont_care: f64,
    /// Per-task false-alarm rate (0: none given).
    pub false_alarm: f64,
    /// Per-task missed-detection rate (0: none given).
    pub missed_detection: f64,
    /// The cost of a wrong diagnosis.
    pub misdiagnosis_cost: f64,
}

impl UncertainGenerator {
    /// Checks the parameters: rates in [0, 1] with false alarm + missed
    /// detection below 1, the cost from 0 to 1e12.
    pub fn check(&self) -> Result<(), Error> {
        for (name, v) in [
            ("--uncertain", self.dont_care),
            ("--false-alarm", self.false_alarm),
            ("--missed-detection", self.missed_detection),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return Err(Error::Generator(format!(
                    "{name}: {v} is not a fraction in [0, 1]"
                )));
            }
        }
        if !(0.0..=crate::instance::MAX_DURATION).contains(&self.misdiagnosis_cost) {
            return Err(Error::Generator(format!(
                "--misdiagnosis-cost: {} must be a number from 0 to 1e12 (seconds)",
                self.misdiagnosis_cost
            )));
        }
        // A probe fails with probability 1 - md on a '1' and fa on a '0':
        // at fa + md = 1 the two are equal and no outcome says anything.
        if self.false_alarm + self.missed_detection >= 1.0 {
            return Err(Error::Generator(format!(
                "--false-alarm {} plus --missed-detection {} must be below 1 (at 1 a probe's outcome no longer depends on the fault)",
                self.false_alarm, self.missed_detection
            )));
        }
        Ok(())
    }
}

/// `inst` (from the deterministic generator, instance `index` of a batch
/// drawn with `seed`) with the uncertain outcomes of `g`.
pub fn make_uncertain(
    inst: &Instance,
    g: &UncertainGenerator,
    seed: u64,
    index: usize,
) -> Result<Instance, Error> {
    g.check()?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(1000 + index as u64);
    let mut data = inst.to_data();
    let original: Vec<String> = data.faults.iter().map(|f| f.2.clone()).collect();
    let mut rows: Vec<String> = Vec::with_capacity(original.len());
    for sig in &original {
        let row: String = sig
            .chars()
            .map(|ch| {
                if rng.gen::<f64>() < g.dont_care {
                    'x'
                } else {
                    ch
                }
            })
            .collect();
        // An all-x row equals any other all-x row; a row equal to an
        // earlier one (x for x) would make two faults indistinguishable.
        let row = if rows.contains(&row) {
            sig.clone()
        } else {
            row
        };
        rows.push(row);
    }
    let column_has = |i: usize, ch: char| rows.iter().any(|s| s.chars().nth(i) == Some(ch));
    let n = data.tasks.len();
    if g.false_alarm > 0.0 {
        data.uncertain.false_alarm = (0..n)
            .filter(|&i| column_has(i, '0'))
            .map(|i| (data.tasks[i].clone(), g.false_alarm))
            .collect();
    }
    if g.missed_detection > 0.0 {
        data.uncertain.missed_detection = (0..n)
            .filter(|&i| column_has(i, '1'))
            .map(|i| (data.tasks[i].clone(), g.missed_detection))
            .collect();
    }
    for (f, row) in data.faults.iter_mut().zip(rows) {
        f.2 = row;
    }
    data.uncertain.misdiagnosis_cost = Some(g.misdiagnosis_cost);
    if let Some(Value::Object(m)) = data.extra.get_mut("generator") {
        m.insert(
            "uncertain".into(),
            json!({
                "dont_care": g.dont_care,
                "false_alarm": g.false_alarm,
                "missed_detection": g.missed_detection,
                "misdiagnosis_cost": g.misdiagnosis_cost,
            }),
        );
    }
    Instance::new(data, ValidateOptions::default())
        .map(|(i, _)| i)
        .map_err(Error::Validation)
}
