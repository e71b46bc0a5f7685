//! Argument types shared by several commands, and the validation of every
//! number a user gives, done once here at the edge (so no library ever sees
//! a negative, infinite or absurd limit).

use clap::{Args, ValueEnum};
use std::time::Duration;

/// A usage error found after clap's parsing (an option that does not apply
/// to the method, a malformed list): exit code 2, like clap's own.
#[derive(Debug)]
pub struct Usage(pub String);

impl std::fmt::Display for Usage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Usage {}

/// Refuses `flag` (a usage error naming it and the method) when it was
/// `given` but the method does not take it (`ok` false); `to` names the
/// methods it is for. `solve` and `bench` check every method option so.
pub fn applies(
    given: bool,
    flag: &str,
    ok: bool,
    method: diagseq_runner::Method,
    to: &str,
) -> anyhow::Result<()> {
    if given && !ok {
        return Err(Usage(format!(
            "{flag} does not apply to --method {method}: it is for {to}"
        ))
        .into());
    }
    Ok(())
}

/// The longest time limit accepted, in seconds (about 31 years: anything
/// longer is a typo, and would overflow a `Duration` deadline).
pub const MAX_SECONDS: f64 = 1e9;

/// Parses a positive, finite number of seconds of at most [`MAX_SECONDS`].
pub fn seconds(s: &str) -> Result<f64, String> {
    let t: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("{s:?} is not a number of seconds"))?;
    if !t.is_finite() || t <= 0.0 {
        return Err(format!("{s}: must be a positive number of seconds"));
    }
    if t > MAX_SECONDS {
        return Err(format!("{s}: at most {MAX_SECONDS:e} seconds"));
    }
    Ok(t)
}

/// [`seconds`] as a `Duration`.
pub fn duration(s: &str) -> Result<Duration, String> {
    seconds(s).map(Duration::from_secs_f64)
}

/// Parses a positive whole number of megabytes (at most 16 TiB).
pub fn megabytes(s: &str) -> Result<u64, String> {
    let mb: u64 = s
        .trim()
        .parse()
        .map_err(|_| format!("{s:?} is not a whole number of megabytes"))?;
    if mb == 0 || mb > 16 << 20 {
        return Err(format!("{s}: must be between 1 and {} MB", 16u64 << 20));
    }
    Ok(mb)
}

/// Parses a count of at least 1.
pub fn positive(s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(format!("{s}: must be a whole number of at least 1")),
    }
}

/// Parses a worker count: 0 means every core.
pub fn jobs(s: &str) -> Result<usize, String> {
    let n: usize = s
        .trim()
        .parse()
        .map_err(|_| format!("{s:?}: must be a whole number (0 = every core)"))?;
    Ok(if n == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        n
    })
}

/// Parses a probability-like fraction in [0, 1].
pub fn fraction(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if (0.0..=1.0).contains(&x) => Ok(x),
        _ => Err(format!("{s}: must be a number between 0 and 1")),
    }
}

/// Parses a probability strictly between 0 and 1.
pub fn open_fraction(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x > 0.0 && x < 1.0 => Ok(x),
        _ => Err(format!("{s}: must be a number strictly between 0 and 1")),
    }
}

/// Parses a rate in (0, 1].
pub fn rate(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x > 0.0 && x <= 1.0 => Ok(x),
        _ => Err(format!("{s}: must be a number in (0, 1]")),
    }
}

/// Parses a positive finite number.
pub fn positive_f64(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        _ => Err(format!("{s}: must be a positive number")),
    }
}

/// The exact solver's switches (each on by default).
#[derive(Args, Debug, Clone, Default)]
pub struct ExactArgs {
    /// Exact: do not start from the local-search incumbent.
    #[arg(long)]
    pub no_incumbent: bool,
    /// Exact: switch off the cheapest-move lower bound.
    #[arg(long)]
    pub no_move_bound: bool,
    /// Exact: switch off the Huffman-depth lower bound.
    #[arg(long)]
    pub no_huffman_bound: bool,
    /// Exact: try splitting tasks in the given order instead of by bound.
    #[arg(long)]
    pub no_child_ordering: bool,
    /// Exact: do not memoise states.
    #[arg(long)]
    pub no_cache: bool,
    /// Exact: do not solve two- and three-fault sets in closed form.
    #[arg(long)]
    pub no_terminal: bool,
    /// Exact: the cover bound (on by default; the flag is kept for old command lines).
    #[arg(long, conflicts_with = "no_cover_bound")]
    pub cover_bound: bool,
    /// Exact: switch off the cover bound (per fault, the priced tasks that tell
    /// it apart; at the top states once the bound raising runs).
    #[arg(long)]
    pub no_cover_bound: bool,
    /// Exact: switch off the iterative bound raising at the root (anytime bound).
    #[arg(long)]
    pub no_bound_raising: bool,
    /// Exact: switch off the split-size depth bound (few faults split off per task).
    #[arg(long)]
    pub no_split_bound: bool,
    /// Exact: switch off the similarity bound (a set priced from its stored subsets
    /// that lack a small side of one of its splits; sparse signatures only).
    #[arg(long)]
    pub no_similarity: bool,
    /// Exact: at the memory limit stop instead of evicting the sets that hold
    /// the least search work per byte (eviction needs a time limit).
    #[arg(long)]
    pub no_evict: bool,
    /// Exact: switch off the dominance between tasks that split a set alike.
    #[arg(long)]
    pub no_dominance: bool,
    /// Exact: switch off the zone bound (with the cover bound: the changeovers
    /// between groups of cheap moves, such as instruments, that a fault's path
    /// cannot avoid).
    #[arg(long)]
    pub no_zone_bound: bool,
    /// Exact: switch off the deferred candidate bounds (every candidate of a
    /// new set gets its full static bound at once).
    #[arg(long)]
    pub no_lazy_bounds: bool,
    /// Exact: switch off the information bound (what the splits below a
    /// candidate must learn, bought at the cheapest moves into the tasks
    /// that can teach it).
    #[arg(long)]
    pub no_info_bound: bool,
    /// Exact: switch off the walk bound (a fault's moves below a task
    /// priced as one walk through the positions).
    #[arg(long)]
    pub no_walk_bound: bool,
    /// Exact: switch off the Kraft relaxation of the walk bound (the
    /// walk's depth part priced over every depth profile Kraft's
    /// inequality allows, not only the Huffman profile's). It runs only
    /// where the smaller side of a task's split holds on average more than
    /// 18 % of the faults (not on sparse signatures), and without poses.
    #[arg(long)]
    pub no_kraft_bound: bool,
    /// Exact: under a time limit, do not ask the rollout (`best`) for a
    /// better incumbent when the plain search has not finished at half the
    /// limit.
    #[arg(long)]
    pub no_improver: bool,
}

impl ExactArgs {
    /// The switches as the exact crate takes them.
    pub fn switches(&self) -> diagseq_exact::Switches {
        diagseq_exact::Switches {
            incumbent: !self.no_incumbent,
            move_bound: !self.no_move_bound,
            huffman_bound: !self.no_huffman_bound,
            child_ordering: !self.no_child_ordering,
            cache: !self.no_cache,
            terminal: !self.no_terminal,
            cover_bound: !self.no_cover_bound,
            bound_raising: !self.no_bound_raising,
            split_bound: !self.no_split_bound,
            similarity: !self.no_similarity,
            evict: !self.no_evict,
            dominance: !self.no_dominance,
            zone_bound: !self.no_zone_bound,
            lazy_bounds: !self.no_lazy_bounds,
            info_bound: !self.no_info_bound,
            walk_bound: !self.no_walk_bound,
            kraft_bound: !self.no_kraft_bound,
            improver: !self.no_improver,
        }
    }

    /// The flags given, as `--no-...` names (to refuse them for other methods).
    pub fn given(&self) -> Vec<&'static str> {
        [
            (self.no_incumbent, "--no-incumbent"),
            (self.no_move_bound, "--no-move-bound"),
            (self.no_huffman_bound, "--no-huffman-bound"),
            (self.no_child_ordering, "--no-child-ordering"),
            (self.no_cache, "--no-cache"),
            (self.no_terminal, "--no-terminal"),
            (self.cover_bound, "--cover-bound"),
            (self.no_cover_bound, "--no-cover-bound"),
            (self.no_bound_raising, "--no-bound-raising"),
            (self.no_split_bound, "--no-split-bound"),
            (self.no_similarity, "--no-similarity"),
            (self.no_evict, "--no-evict"),
            (self.no_dominance, "--no-dominance"),
            (self.no_zone_bound, "--no-zone-bound"),
            (self.no_lazy_bounds, "--no-lazy-bounds"),
            (self.no_info_bound, "--no-info-bound"),
            (self.no_walk_bound, "--no-walk-bound"),
            (self.no_kraft_bound, "--no-kraft-bound"),
            (self.no_improver, "--no-improver"),
        ]
        .into_iter()
        .filter_map(|(on, name)| on.then_some(name))
        .collect()
    }
}

/// The MILP model.
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelArg {
    /// The scenario model (a reconstruction of the paper's, SPEC section 4).
    Scenario,
    /// The state-graph model (states = ambiguity set and last task).
    StateGraph,
}

/// Where the MILP's MIP start comes from.
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum WarmStartArg {
    /// No MIP start.
    None,
    /// The EPC tree.
    Epc,
    /// The local-search tree.
    Ls,
}

impl WarmStartArg {
    /// The runner's value.
    pub fn to_runner(self) -> diagseq_runner::WarmStart {
        match self {
            WarmStartArg::None => diagseq_runner::WarmStart::None,
            WarmStartArg::Epc => diagseq_runner::WarmStart::Epc,
            WarmStartArg::Ls => diagseq_runner::WarmStart::Ls,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_are_refused_outside_their_range_with_the_value_named() {
        assert_eq!(seconds("2.5"), Ok(2.5));
        for bad in ["0", "-1", "nan", "inf", "1e20", "abc", ""] {
            let e = seconds(bad).unwrap_err();
            assert!(e.contains(bad), "{bad}: {e}");
        }
        assert!(megabytes("0").is_err());
        assert_eq!(megabytes("64"), Ok(64));
        assert!(jobs("0").unwrap() >= 1);
        assert_eq!(jobs("3"), Ok(3));
        assert!(positive("0").is_err());
        for bad in ["0", "1", "1.5", "-0.1", "nan"] {
            assert!(open_fraction(bad).is_err(), "{bad}");
        }
        assert_eq!(open_fraction("0.3"), Ok(0.3));
        assert!(rate("0").is_err() && rate("1.01").is_err());
        assert_eq!(rate("1"), Ok(1.0));
    }
}
