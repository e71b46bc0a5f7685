//! The MILP chart of one size: per instance, the MILP's dual bound and
//! incumbent (joined by a bar, side by side so neither hides the other),
//! local search's value and the proven optimum.

use super::chart::{self, Chart, Marker, Point, Series, YAxis};
use super::common::color;
use crate::summary::{self, InstanceRuns};

/// Points of `f` per instance at offset `dx`, hollow where `limited`.
fn points(
    list: &[InstanceRuns<'_>],
    dx: f64,
    f: impl Fn(&InstanceRuns<'_>) -> Option<f64>,
    limited: impl Fn(&InstanceRuns<'_>) -> bool,
) -> Vec<Point> {
    list.iter()
        .enumerate()
        .filter_map(|(x, i)| Some((x as f64 + dx, f(i)?, limited(i))))
        .collect()
}

/// The MILP chart of the instances of size `n` x `k`.
pub(crate) fn chart(n: usize, k: usize, list: &[InstanceRuns<'_>]) -> Chart {
    let bound = |i: &InstanceRuns<'_>| {
        i.get("milp")
            .filter(|r| !summary::is_error(r))
            .and_then(|r| r.lower_bound)
    };
    let at_limit = |i: &InstanceRuns<'_>| i.get("milp").is_some_and(summary::hit_limit);
    let never = |_: &InstanceRuns<'_>| false;
    let (xb, xi, xl) = (-0.27, -0.05, 0.17);
    let bars = list
        .iter()
        .enumerate()
        .filter_map(|(x, i)| Some((x as f64 + xb, bound(i)?, i.value("milp")?, color(0))))
        .collect();
    // The optimum first, so the markers of the runs are drawn over it.
    let series = vec![
        Series {
            color: plotters::style::BLACK,
            ..Series::new(
                "proven optimum",
                0,
                Marker::Bar,
                points(list, 0.0, |i| i.optimum(), never),
            )
        },
        Series::new(
            "MILP dual bound",
            0,
            Marker::Bound,
            points(list, xb, bound, never),
        ),
        Series::new(
            "MILP incumbent",
            3,
            Marker::Dot,
            points(list, xi, |i| i.value("milp"), at_limit),
        ),
        Series::new(
            "local search",
            2,
            Marker::Dot,
            points(list, xl, |i| i.value("ls"), never),
        ),
    ];
    Chart {
        title: format!("MILP incumbent and bound against local search, {n}x{k}"),
        x_desc: "instance".into(),
        y_desc: "expected duration (s)".into(),
        x_labels: list.iter().map(|i| i.name.to_string()).collect(),
        y: YAxis::Linear,
        y_fmt: chart::number_tick,
        series,
        bars,
        hollow: "MILP stopped at its time limit\n(limit): an unproven incumbent",
    }
}
