//! The generator's model flags, shared by `generate` and `bench` so both
//! describe an instance the same way (and a bench line names exactly the
//! instances `generate` would write).

use crate::args;
use anyhow::Result;
use clap::Args;
use diagseq_core::generator::extend::PoseModel;
use diagseq_core::generator::{generate, GeneratorConfig};
use diagseq_core::uncertain::generate::{make_uncertain, UncertainGenerator};
use diagseq_core::{multifault, Instance, InstanceData};

/// How generated instances are drawn (beside their size and seed).
#[derive(Args, Debug, Clone)]
pub(crate) struct ModelArgs {
    /// Probability that a task fails under a random fault (signature density).
    #[arg(long, default_value_t = 0.3, value_parser = args::open_fraction, value_name = "P")]
    pub fail_density: f64,
    /// Dirichlet concentration of the priors (1 = uniform over the simplex).
    #[arg(long, default_value_t = 1.0, value_parser = args::positive_f64, value_name = "A")]
    pub alpha: f64,
    /// Do not include the fault-free (all pass) fault F1.
    #[arg(long)]
    pub no_fault_free: bool,
    /// Do not include the dead-board (all fail) fault FK.
    #[arg(long)]
    pub no_dead_board: bool,
    /// Plant G ambiguity groups: G random faults copy another random fault's
    /// signature (the instance gets "ambiguity_groups": true).
    #[arg(long, value_name = "G", default_value_t = 0)]
    pub groups: usize,
    /// Poses: each robotic task gets 1..P approach poses around its
    /// measurement point, each with its own travel, reorientation and own
    /// time (the first is the plain instance's); 0 = no poses.
    #[arg(long, value_name = "P", default_value_t = 0)]
    pub poses: usize,
    /// Add S stationary software tasks (POWER_CYCLE, BIST, BOOT_LOG, ...)
    /// with their own durations and signature columns.
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub stationary: usize,
    /// Multi-fault instances (`"max_faults": M`): faults occur
    /// independently, fault k with marginal probability RATE x prior_k (the
    /// single-fault prior the generator draws), and up to M at once. F1 (the
    /// fault-free board) is left out: a hypothesis has 1..M faults. M is at
    /// most K.
    #[arg(long, value_name = "M", value_parser = args::positive)]
    pub max_faults: Option<usize>,
    /// With --max-faults: the expected number of faults present on a board,
    /// in (0, 1].
    #[arg(long, value_name = "RATE", default_value_t = 0.3, value_parser = args::rate, requires = "max_faults")]
    pub fault_rate: f64,
    /// Uncertain outcomes (SPEC 7.5): make this fraction of the (fault, task)
    /// entries don't-care (`x`, fail probability 0.5) and add a
    /// misdiagnosis cost; without it the instance is deterministic.
    #[arg(long, value_name = "FRACTION", value_parser = args::fraction, conflicts_with = "max_faults")]
    pub uncertain: Option<f64>,
    /// Per-task false-alarm rate (with --uncertain).
    #[arg(long, value_name = "P", value_parser = args::fraction, requires = "uncertain")]
    pub false_alarm: Option<f64>,
    /// Per-task missed-detection rate (with --uncertain).
    #[arg(long, value_name = "P", value_parser = args::fraction, requires = "uncertain")]
    pub missed_detection: Option<f64>,
    /// The cost of a wrong diagnosis, in seconds (with --uncertain; default 100).
    #[arg(long, value_name = "C", requires = "uncertain")]
    pub misdiagnosis_cost: Option<f64>,
}

/// One generated instance: a plain (or pose, group, uncertain) instance, or
/// the data of a multi-fault one (which the caller writes or expands).
pub(crate) enum Generated {
    /// A validated single-fault instance.
    Instance(Box<Instance>),
    /// A multi-fault instance's data (`max_faults` set).
    MultiFault(Box<InstanceData>),
}

impl ModelArgs {
    /// The generator's configuration for `n` tasks and `k` faults, checked
    /// (a parameter out of range is an [`crate::args::Usage`] error).
    pub fn config(&self, n: usize, k: usize, seed: u64) -> Result<GeneratorConfig> {
        let mut cfg = GeneratorConfig::new(n, k, seed);
        cfg.fail_density = self.fail_density;
        cfg.alpha = self.alpha;
        cfg.fault_free = !self.no_fault_free;
        cfg.dead_board = !self.no_dead_board;
        cfg.groups = self.groups;
        cfg.pose_model = (self.poses > 0).then(|| PoseModel::new(self.poses));
        cfg.stationary = self.stationary;
        // A parameter out of range is a usage error (exit 2).
        let usage = |e: diagseq_core::Error| crate::args::Usage(e.to_string());
        cfg.check().map_err(usage)?;
        // The file says "max_faults": M as given, so an M that could only
        // mean K (SPEC 7.4: m > K means m = K) is refused, not rewritten.
        if let Some(m) = self.max_faults.filter(|&m| m > k) {
            return Err(crate::args::Usage(format!(
                "--max-faults {m}: above the {k} faults of each instance (at most {k} can be present at once); give --max-faults {k} or less"
            ))
            .into());
        }
        if let Some(g) = self.uncertain_model() {
            g.check().map_err(usage)?;
        }
        Ok(cfg)
    }

    /// The uncertain-outcome model, when `--uncertain` is given.
    fn uncertain_model(&self) -> Option<UncertainGenerator> {
        self.uncertain.map(|dont_care| UncertainGenerator {
            dont_care,
            false_alarm: self.false_alarm.unwrap_or(0.0),
            missed_detection: self.missed_detection.unwrap_or(0.0),
            misdiagnosis_cost: self.misdiagnosis_cost.unwrap_or(100.0),
        })
    }

    /// Instance `i` (1-based) of the configuration `cfg` (from
    /// [`ModelArgs::config`]).
    pub fn generate(&self, cfg: &GeneratorConfig, i: usize) -> Result<Generated> {
        if let Some(m) = self.max_faults {
            let data = multifault::generated(cfg, i, m, self.fault_rate)?;
            return Ok(Generated::MultiFault(Box::new(data)));
        }
        let mut inst = generate(cfg, i)?;
        if let Some(g) = self.uncertain_model() {
            inst = make_uncertain(&inst, &g, cfg.seed, i)?;
        }
        Ok(Generated::Instance(Box::new(inst)))
    }

    /// Instance `i` as one to solve: a multi-fault instance is expanded
    /// into its hypotheses.
    pub fn instance(&self, cfg: &GeneratorConfig, i: usize) -> Result<Instance> {
        Ok(match self.generate(cfg, i)? {
            Generated::Instance(inst) => *inst,
            Generated::MultiFault(data) => Instance::new(*data, Default::default())?.0,
        })
    }

    /// The model's settings that differ from the defaults, as ` key value`
    /// pairs for a report's header line.
    pub fn describe(&self) -> String {
        let mut s = format!(" fail_density {}", self.fail_density);
        if self.alpha != 1.0 {
            s += &format!(" alpha {}", self.alpha);
        }
        if self.no_fault_free {
            s += " no_fault_free";
        }
        if self.no_dead_board {
            s += " no_dead_board";
        }
        for (name, v) in [
            ("groups", self.groups),
            ("poses", self.poses),
            ("stationary", self.stationary),
        ] {
            if v > 0 {
                s += &format!(" {name} {v}");
            }
        }
        if let Some(m) = self.max_faults {
            s += &format!(" max_faults {m} fault_rate {}", self.fault_rate);
        }
        if let Some(g) = self.uncertain_model() {
            s += &format!(
                " uncertain {} false_alarm {} missed_detection {} misdiagnosis_cost {}",
                g.dont_care, g.false_alarm, g.missed_detection, g.misdiagnosis_cost
            );
        }
        s
    }
}
