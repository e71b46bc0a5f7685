//! # diagseq-search
//!
//! The paper's heuristics and the baselines they are compared with:
//!
//! - [`epc()`]: the entropy-per-cost top-down construction;
//! - [`local`]: best-improvement hill climbing over the insertion
//!   neighbourhood, with the operators of [`insertion`];
//! - [`rollout()`]: rollout over EPC with exact small subtrees, polished by
//!   local search, with [`kick`]s (the strongest heuristic here,
//!   `--method best`);
//! - [`climb`], [`flat`]: the local search's incremental engine;
//!   [`reference`](mod@reference): the straightforward one, kept as its test oracle;
//! - [`sequence`]: the `fixed-full` and `fixed-stop` baselines, with
//!   [`tour`]: their tours over task classes (one pose per task).
//!
//! Every method prices moves through the instance's position API
//! ([`diagseq_core::Instance::cost`], `after`, `return_cost`), so it is
//! right on instances compiled from poses and with stationary tasks (SPEC
//! 7.1-7.2) as well as on plain ones.
//!
//! Every function returns a [`diagseq_core::Outcome`]; callers re-check it with
//! [`diagseq_core::Outcome::verify`].
//!
//! ```
//! use diagseq_core::generator::{generate, GeneratorConfig};
//! use diagseq_search::{epc::epc, local::{ls, Operators}};
//! let inst = generate(&GeneratorConfig::new(10, 10, 1), 1).unwrap();
//! let start = epc(&inst);
//! let mut best = ls(&inst, Operators::default());
//! best.verify(&inst, 1e-9).unwrap();
//! assert!(best.value.unwrap() <= start.value.unwrap());
//! ```

pub mod bounds;
pub mod candidates;
pub mod climb;
pub mod epc;
pub mod flat;
pub mod hybrid;
pub mod insertion;
pub mod kick;
pub mod local;
pub mod reference;
pub mod rollout;
pub mod sequence;
pub mod stop;
pub mod tour;
pub mod uncertain;

pub use epc::{epc, epc_until, Epc};
pub use local::{local_search, ls, ls_stopped, ls_until, Operators, SearchStats};
pub use rollout::{rollout, rollout_until, RolloutConfig};
pub use sequence::{fixed_full, fixed_stop};
pub use stop::Stop;
pub use uncertain::{epc_uncertain, fixed_full_uncertain, fixed_stop_uncertain, ls_uncertain};
