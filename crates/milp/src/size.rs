//! What a model will cost before it is built: its size, and from it the
//! estimated peak memory, building time, HiGHS's setup time and the margin
//! kept back from HiGHS's time limit. The constants were measured on the
//! project's shared 2-core machine with `diagseq solve --method milp
//! --time-limit T --json` on generated 10x10 to 30x60 instances.

/// The size of a model, known before it is built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelSize {
    pub columns: u64,
    pub rows: u64,
    pub nonzeros: u64,
}

/// Peak bytes per constraint nonzero while good_lp builds the model and
/// HiGHS copies and presolves it (measured: see [`ModelSize::bytes`]).
pub const BYTES_PER_NONZERO: f64 = 175.0;
/// Peak bytes per column and per row besides the nonzeros.
pub const BYTES_PER_LINE: f64 = 50.0;
/// Seconds of model building per nonzero (measured as for the bytes: 0.2 to
/// 0.45 microseconds on the project's shared 2-core machine).
pub const BUILD_SECONDS_PER_NONZERO: f64 = 3e-7;
/// The share of HiGHS's time that its own time checks may overrun, as a
/// fixed part and a part per nonzero (0.8-1.5 s seen at 4 M nonzeros): HiGHS is
/// given the time left less this margin (at most a quarter of it).
pub const HIGHS_MARGIN_S: f64 = 0.1;
/// See [`HIGHS_MARGIN_S`].
pub const HIGHS_MARGIN_S_PER_NONZERO: f64 = 4e-7;
/// Seconds per nonzero that HiGHS spends in its MIP setup and presolve
/// before its first time check (16-21 s at 30x60's 20 M nonzeros, with or
/// without presolve, whatever its time limit).
pub const SETUP_SECONDS_PER_NONZERO: f64 = 1e-6;

impl ModelSize {
    /// The estimated peak memory of building and solving the model. The
    /// constants were fitted to the peak resident memory of `diagseq solve
    /// --method milp` on generated 15x30 to 30x60 instances (170-190 bytes
    /// per nonzero; 3.5 GB at 30x60, 20.5 M nonzeros), so the estimate errs
    /// on the high side by about a tenth.
    pub fn bytes(&self) -> f64 {
        self.nonzeros as f64 * BYTES_PER_NONZERO
            + (self.columns + self.rows) as f64 * BYTES_PER_LINE
    }
    /// The estimated seconds to build the model.
    pub fn build_seconds(&self) -> f64 {
        self.nonzeros as f64 * BUILD_SECONDS_PER_NONZERO
    }
    /// The estimated seconds before HiGHS first looks at the clock.
    pub fn setup_seconds(&self) -> f64 {
        self.nonzeros as f64 * SETUP_SECONDS_PER_NONZERO
    }
    /// The time HiGHS is not given of what is left, for its overrun.
    pub fn highs_margin_seconds(&self) -> f64 {
        HIGHS_MARGIN_S + self.nonzeros as f64 * HIGHS_MARGIN_S_PER_NONZERO
    }
}
