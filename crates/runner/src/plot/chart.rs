//! The one chart drawer: categorical x (sizes or instances), a linear or
//! log y axis with one tick format, series whose marker is a field, hollow
//! markers for runs stopped at a limit, and the legend beside the plot area
//! (never over the data).

use super::common::{color, px, render, Area, DrawResult, PlotError, FONT};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// How a series draws its points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Marker {
    /// A dot (hollow for a point at a limit), points joined by a line.
    Line,
    /// A dot, no line.
    Dot,
    /// A short horizontal bar across the category, no line.
    Bar,
    /// A downward triangle (a lower bound), no line.
    Bound,
}

/// One point: x (category index, may be offset), y, and whether a run
/// behind it stopped at its limit (drawn hollow).
pub(crate) type Point = (f64, f64, bool);

/// A named series with its style.
pub(crate) struct Series {
    pub name: String,
    pub color: RGBColor,
    pub marker: Marker,
    pub points: Vec<Point>,
}

impl Series {
    /// A series in the `i`-th palette colour.
    pub fn new(name: impl Into<String>, i: usize, marker: Marker, points: Vec<Point>) -> Series {
        Series {
            name: name.into(),
            color: color(i),
            marker,
            points,
        }
    }
}

/// The y axis.
#[derive(Debug, Clone, Copy)]
pub(crate) enum YAxis {
    /// Linear from 0 (or below, for negative data).
    Linear,
    /// Decades; values at or below `floor` are drawn at the floor, whose
    /// tick reads "0".
    Log { floor: Option<f64> },
}

/// A chart to draw.
pub(crate) struct Chart {
    pub title: String,
    pub x_desc: String,
    pub y_desc: String,
    pub x_labels: Vec<String>,
    pub y: YAxis,
    /// Formats a tick value (with the axis's decimals for a linear axis).
    pub y_fmt: fn(f64, usize) -> String,
    pub series: Vec<Series>,
    /// Vertical segments (x, from, to, colour), drawn under the markers.
    pub bars: Vec<(f64, f64, f64, RGBColor)>,
    /// What a hollow marker means, in the legend (when one is drawn).
    pub hollow: &'static str,
}

const SIZE: (u32, u32) = (1200, 640);
const LEGEND_W: u32 = 290;

impl Chart {
    /// True when there is nothing to draw.
    pub fn is_empty(&self) -> bool {
        self.series.iter().all(|s| s.points.is_empty())
    }

    /// The y value as drawn (log10 on a log axis, clamped at the floor).
    fn map(&self, y: f64) -> Option<f64> {
        match self.y {
            YAxis::Linear => y.is_finite().then_some(y),
            YAxis::Log { floor: Some(f) } => y.is_finite().then(|| y.max(f).log10()),
            YAxis::Log { floor: None } => (y.is_finite() && y > 0.0).then(|| y.log10()),
        }
    }

    fn y_range(&self) -> (f64, f64) {
        let ys = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().filter_map(|p| self.map(p.1)));
        let ys = ys.chain(
            self.bars
                .iter()
                .flat_map(|b| [self.map(b.1), self.map(b.2)])
                .flatten(),
        );
        let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
        match self.y {
            _ if !lo.is_finite() => (0.0, 1.0),
            YAxis::Log { floor: Some(f) } => (f.log10() - 0.25, (hi + 0.1).ceil()),
            YAxis::Log { floor: None } => ((lo - 0.1).floor(), (hi + 0.1).ceil()),
            YAxis::Linear => {
                let pad = ((hi - lo.min(0.0)) * 0.08).max(1e-9);
                (if lo >= 0.0 { 0.0 } else { lo - pad }, hi + pad)
            }
        }
    }
}

/// Decimals of a linear axis's tick labels for a span (about ten ticks).
fn decimals(span: f64) -> usize {
    let step = span / 10.0;
    if step >= 1.0 || step <= 0.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    }
}

fn marker_at(
    area: &Area<'_, '_>,
    m: Marker,
    c: RGBColor,
    at: (i32, i32),
    hollow: bool,
) -> DrawResult {
    let style = if hollow {
        c.stroke_width(2)
    } else {
        c.filled()
    };
    match m {
        Marker::Line | Marker::Dot => area.draw(&Circle::new(at, 6, style)),
        Marker::Bar => area.draw(&PathElement::new(
            vec![(at.0 - 16, at.1), (at.0 + 16, at.1)],
            c.stroke_width(3),
        )),
        Marker::Bound => {
            let (x, y) = at;
            area.draw(&Polygon::new(
                vec![(x - 7, y - 6), (x + 7, y - 6), (x, y + 6)],
                style,
            ))
        }
    }
}

fn legend(area: &Area<'_, '_>, c: &Chart) -> DrawResult {
    let text =
        TextStyle::from((FONT, px(13.5)).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    let mut y = 70;
    for s in &c.series {
        if s.marker == Marker::Line {
            area.draw(&PathElement::new(
                vec![(10, y), (42, y)],
                s.color.stroke_width(2),
            ))?;
        }
        marker_at(area, s.marker, s.color, (26, y), false)?;
        area.draw(&Text::new(s.name.clone(), (52, y), text.clone()))?;
        y += 26;
    }
    if c.series.iter().any(|s| s.points.iter().any(|p| p.2)) {
        y += 8;
        marker_at(area, Marker::Dot, BLACK, (26, y), true)?;
        for (i, line) in c.hollow.split('\n').enumerate() {
            area.draw(&Text::new(
                line.to_string(),
                (52, y + 20 * i as i32),
                text.clone(),
            ))?;
        }
    }
    Ok(())
}

fn paint(area: &Area<'_, '_>, c: &Chart) -> DrawResult {
    area.fill(&WHITE)?;
    let (plot, side) = area.split_horizontally(SIZE.0 - LEGEND_W);
    let (lo, hi) = c.y_range();
    let n = c.x_labels.len().max(1);
    let mut chart = ChartBuilder::on(&plot)
        .caption(c.title.as_str(), (FONT, px(17.0)))
        .margin(20)
        .x_label_area_size(60)
        .y_label_area_size(100)
        .build_cartesian_2d(-0.5f64..(n as f64 - 0.5), lo..hi)?;
    let fmt_x = |x: &f64| {
        let i = x.round();
        let ok = (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < c.x_labels.len();
        if ok {
            c.x_labels[i as usize].clone()
        } else {
            String::new()
        }
    };
    let d = decimals(hi - lo);
    let fmt_y = |v: &f64| match c.y {
        YAxis::Linear => (c.y_fmt)(*v, d),
        YAxis::Log { floor } => {
            let e = v.round();
            if (v - e).abs() > 1e-6 {
                String::new()
            } else if floor.is_some_and(|f| (f.log10() - e).abs() < 1e-6) {
                "0".into()
            } else {
                (c.y_fmt)(10f64.powf(e), 0)
            }
        }
    };
    let y_ticks = match c.y {
        YAxis::Log { .. } => ((hi - lo) as usize + 1).min(11),
        YAxis::Linear => 10,
    };
    chart
        .configure_mesh()
        .x_labels(n)
        .x_label_formatter(&fmt_x)
        .y_labels(y_ticks)
        .y_label_formatter(&fmt_y)
        .disable_x_mesh()
        .light_line_style(RGBColor(245, 245, 245))
        .x_desc(c.x_desc.as_str())
        .y_desc(c.y_desc.as_str())
        .label_style((FONT, px(13.0)))
        .axis_desc_style((FONT, px(14.0)))
        .draw()?;
    let plotting = chart.plotting_area();
    for &(x, a, b, col) in &c.bars {
        if let (Some(a), Some(b)) = (c.map(a), c.map(b)) {
            plotting.draw(&PathElement::new(vec![(x, a), (x, b)], col.stroke_width(3)))?;
        }
    }
    for s in &c.series {
        let pts: Vec<(f64, f64, bool)> = s
            .points
            .iter()
            .filter_map(|p| Some((p.0, c.map(p.1)?, p.2)))
            .collect();
        if s.marker == Marker::Line {
            let line: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.1)).collect();
            plotting.draw(&PathElement::new(line, s.color.stroke_width(2)))?;
        }
        for &(x, y, hollow) in &pts {
            let at = plotting.map_coordinate(&(x, y));
            let at = (
                at.0 - plotting.get_base_pixel().0,
                at.1 - plotting.get_base_pixel().1,
            );
            if hollow {
                // Clear the line under a hollow marker so it reads as hollow.
                plotting
                    .strip_coord_spec()
                    .draw(&Circle::new(at, 6, WHITE.filled()))?;
            }
            marker_at(&plotting.strip_coord_spec(), s.marker, s.color, at, hollow)?;
        }
    }
    legend(&side, c)
}

/// Draws `c` into `path` (.svg or .png).
pub(crate) fn draw(c: &Chart, path: &std::path::Path) -> Result<(), PlotError> {
    render(path, SIZE, "", |area| paint(area, c))
}

/// A duration tick in engineering units: "10 µs", "1 ms", "100 s".
pub(crate) fn seconds_tick(t: f64, _: usize) -> String {
    let (v, u) = crate::report::engineering(t);
    let v = format!("{v:.3}");
    let v = v.trim_end_matches('0').trim_end_matches('.');
    format!("{v} {u}")
}

/// A percentage tick (the value is already in %).
pub(crate) fn percent_tick(v: f64, d: usize) -> String {
    if d == 0 && v.abs() < 1.0 && v != 0.0 {
        // A decade below 1 %.
        let s = format!("{v:.4}");
        return format!("{} %", s.trim_end_matches('0'));
    }
    format!("{v:.d$} %")
}

/// A plain number tick with the axis's decimals.
pub(crate) fn number_tick(v: f64, d: usize) -> String {
    format!("{v:.d$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_have_one_format_per_axis() {
        let t: Vec<String> = [1e-5, 1e-4, 1e-3, 1e-2, 1.0, 100.0]
            .iter()
            .map(|&v| seconds_tick(v, 0))
            .collect();
        assert_eq!(t, ["10 µs", "100 µs", "1 ms", "10 ms", "1 s", "100 s"]);
        assert_eq!(percent_tick(0.01, 0), "0.01 %");
        assert_eq!(percent_tick(10.0, 0), "10 %");
        assert_eq!(percent_tick(2.5, 1), "2.5 %");
        assert_eq!(decimals(12.0), 0);
        assert_eq!(decimals(0.5), 2);
    }
}
