//! Pictures with plotters, as SVG or PNG (chosen by the file's extension):
//! the charts of a result CSV ([`charts`]) and a policy tree ([`tree`]).
//!
//! Text is set in DejaVu Sans, compiled into the binary (`assets/`, with its
//! licence), so a PNG has its labels on a machine without any font
//! installed. Every file is drawn under a temporary name beside the target
//! and renamed when complete: an error never leaves half a picture.

use crate::experiment::{method_rank, Row};
use diagseq_core::{evaluate, Instance, PolicyTree, Status, Vertex};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// A picture that could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("{}: unsupported picture format {ext:?}: use .svg or .png", path.display())]
    Format { path: PathBuf, ext: String },
    #[error("{}: cannot draw: {message}", path.display())]
    Draw { path: PathBuf, message: String },
    #[error("{}: {message}", path.display())]
    Io { path: PathBuf, message: String },
    #[error("invalid tree: {0}")]
    Tree(#[from] diagseq_core::TreeError),
}

const FONT: &str = "sans-serif";

fn fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType font compiled in; a failure here is
        // a build defect, and drawing then reports "font unavailable".
        let _ = plotters::style::register_font(
            FONT,
            FontStyle::Normal,
            include_bytes!("../assets/DejaVuSans.ttf"),
        );
    });
}

type DrawResult<E> = Result<(), DrawingAreaErrorKind<E>>;

/// Draws with `paint` into `path` (.svg or .png), through a temporary file.
macro_rules! render {
    ($path:expr, $size:expr, $paint:expr) => {{
        fonts();
        let path: &Path = $path;
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("picture");
        let tmp = path.with_file_name(format!(".{name}.{}.tmp.{ext}", std::process::id()));
        let drawn = match ext.as_str() {
            "svg" => {
                let area = SVGBackend::new(&tmp, $size).into_drawing_area();
                ($paint)(&area)
                    .and_then(|_| area.present())
                    .map_err(|e| e.to_string())
            }
            "png" => {
                let area = BitMapBackend::new(&tmp, $size).into_drawing_area();
                ($paint)(&area)
                    .and_then(|_| area.present())
                    .map_err(|e| e.to_string())
            }
            _ => {
                return Err(PlotError::Format {
                    path: path.to_path_buf(),
                    ext,
                })
            }
        };
        match drawn {
            Ok(()) => std::fs::rename(&tmp, path).map_err(|e| {
                let _ = std::fs::remove_file(&tmp);
                PlotError::Io {
                    path: path.to_path_buf(),
                    message: e.to_string(),
                }
            }),
            Err(e) => {
                let _ = std::fs::remove_file(&tmp);
                Err(PlotError::Draw {
                    path: path.to_path_buf(),
                    message: e,
                })
            }
        }
    }};
}

// ---------------------------------------------------------------- trees

/// Where each vertex of a tree is drawn: in-order leaf slots, internal
/// vertices centred over their children, one row per depth.
struct Layout {
    /// (x slot, depth) per vertex id.
    pos: Vec<(f64, usize)>,
    leaves: usize,
    depth: usize,
}

fn layout(tree: &PolicyTree) -> Layout {
    let n = tree.vertices().len();
    let mut pos = vec![(0.0, 0); n];
    let mut next = 0usize;
    let mut depth = 0usize;
    // Iterative post-order: (vertex, depth, children done).
    let mut stack = vec![(tree.root(), 0usize, false)];
    while let Some((id, d, done)) = stack.pop() {
        depth = depth.max(d);
        match tree.get(id) {
            Some(Vertex::Test { pass, fail, .. }) => {
                if done {
                    let x = (pos[*pass].0 + pos[*fail].0) / 2.0;
                    pos[id] = (x, d);
                } else {
                    stack.push((id, d, true));
                    stack.push((*fail, d + 1, false));
                    stack.push((*pass, d + 1, false));
                }
            }
            Some(Vertex::Leaf { .. }) => {
                pos[id] = (next as f64, d);
                next += 1;
            }
            None => {}
        }
    }
    Layout {
        pos,
        leaves: next,
        depth,
    }
}

/// A probability for a label: three decimals, or two significant digits
/// below 0.001 (so a rare fault does not read as 0.000).
fn prob(p: f64) -> String {
    if p >= 0.001 || p == 0.0 {
        format!("{p:.3}")
    } else {
        format!("{p:.1e}")
    }
}

fn shorten(s: &str, max: usize) -> String {
    if s.chars().count() <= max {
        s.to_string()
    } else {
        let mut t: String = s.chars().take(max.saturating_sub(1)).collect();
        t.push('…');
        t
    }
}

const SLOT: f64 = 96.0;
const ROW: f64 = 110.0;
const MARGIN: f64 = 60.0;
const TOP: f64 = 80.0;

/// Draws `tree` for `inst` into `path` (.svg or .png): tasks as boxes with
/// the probability of reaching them, faults as leaves with their prior and
/// duration, pass edges green to the left, fail edges red to the right, and
/// the expected duration in the title. A 40-leaf tree is about 3,900 pixels
/// wide, at 12-point text.
pub fn tree(inst: &Instance, tree: &PolicyTree, title: &str, path: &Path) -> Result<(), PlotError> {
    let eval = evaluate(inst, tree)?;
    let lay = layout(tree);
    let w = (MARGIN * 2.0 + SLOT * lay.leaves.max(1) as f64).max(640.0);
    let h = TOP + ROW * lay.depth as f64 + 90.0;
    let size = (w.ceil() as u32, h.ceil() as u32);
    let heading = format!(
        "{title} — expected duration {:.6}, {} tasks in the tree, {} faults",
        eval.expected_duration,
        tree.n_tests(),
        inst.n_faults()
    );
    // Probability of reaching each vertex: the mass of the faults below.
    let mut mass = vec![0.0; tree.vertices().len()];
    let order = preorder(tree);
    for &id in order.iter().rev() {
        mass[id] = match tree.get(id) {
            Some(Vertex::Leaf { fault }) => inst.probabilities()[*fault],
            Some(Vertex::Test { pass, fail, .. }) => mass[*pass] + mass[*fail],
            None => 0.0,
        };
    }
    let xy = |id: usize| -> (i32, i32) {
        let (x, d) = lay.pos[id];
        let px = MARGIN + SLOT * (x + 0.5);
        let py = TOP + ROW * d as f64;
        (px.round() as i32, py.round() as i32)
    };
    render!(
        path,
        size,
        |area: &DrawingArea<_, Shift>| -> DrawResult<_> {
            area.fill(&WHITE)?;
            let head = TextStyle::from((FONT, 18).into_font()).pos(Pos::new(HPos::Left, VPos::Top));
            area.draw(&Text::new(heading.clone(), (20, 16), head))?;
            let legend =
                TextStyle::from((FONT, 13).into_font()).pos(Pos::new(HPos::Left, VPos::Top));
            area.draw(&Text::new(
            "boxes: tasks (P = probability the robot runs it); ovals: faults (p = prior, t = duration); green = pass, red = fail".to_string(),
            (20, 42),
            legend,
        ))?;
            let green = RGBColor(0, 140, 60);
            let red = RGBColor(200, 30, 30);
            let small =
                TextStyle::from((FONT, 11).into_font()).pos(Pos::new(HPos::Center, VPos::Center));
            for &id in &order {
                if let Some(Vertex::Test { pass, fail, .. }) = tree.get(id) {
                    let (x, y) = xy(id);
                    for (child, color, label) in [(*pass, green, "pass"), (*fail, red, "fail")] {
                        let (cx, cy) = xy(child);
                        area.draw(&PathElement::new(
                            vec![(x, y + 16), (cx, cy - 16)],
                            color.stroke_width(2),
                        ))?;
                        let mid = ((x + cx) / 2, (y + 16 + cy - 16) / 2);
                        area.draw(&Text::new(
                            label.to_string(),
                            mid,
                            small.clone().color(&color),
                        ))?;
                    }
                }
            }
            let text =
                TextStyle::from((FONT, 12).into_font()).pos(Pos::new(HPos::Center, VPos::Center));
            for &id in &order {
                let (x, y) = xy(id);
                match tree.get(id) {
                    Some(Vertex::Test { task, .. }) => {
                        let name = shorten(&inst.tasks()[*task], 13);
                        area.draw(&Rectangle::new(
                            [(x - 44, y - 16), (x + 44, y + 16)],
                            RGBColor(225, 235, 250).filled(),
                        ))?;
                        area.draw(&Rectangle::new(
                            [(x - 44, y - 16), (x + 44, y + 16)],
                            RGBColor(40, 70, 140).stroke_width(1),
                        ))?;
                        area.draw(&Text::new(name, (x, y - 6), text.clone()))?;
                        area.draw(&Text::new(
                            format!("P={}", prob(mass[id])),
                            (x, y + 8),
                            small.clone(),
                        ))?;
                    }
                    Some(Vertex::Leaf { fault }) => {
                        let f = &inst.faults()[*fault];
                        area.draw(&Circle::new((x, y), 17, RGBColor(250, 240, 215).filled()))?;
                        area.draw(&Circle::new(
                            (x, y),
                            17,
                            RGBColor(150, 110, 30).stroke_width(1),
                        ))?;
                        area.draw(&Text::new(shorten(&f.name, 13), (x, y - 4), text.clone()))?;
                        area.draw(&Text::new(
                            format!("p={}", prob(inst.probabilities()[*fault])),
                            (x, y + 26),
                            small.clone(),
                        ))?;
                        area.draw(&Text::new(
                            format!("t={:.2}", eval.durations[*fault]),
                            (x, y + 39),
                            small.clone(),
                        ))?;
                    }
                    None => {}
                }
            }
            Ok(())
        }
    )
}

fn preorder(tree: &PolicyTree) -> Vec<usize> {
    let mut out = Vec::with_capacity(tree.vertices().len());
    let mut stack = vec![tree.root()];
    while let Some(id) = stack.pop() {
        out.push(id);
        if let Some(Vertex::Test { pass, fail, .. }) = tree.get(id) {
            stack.push(*fail);
            stack.push(*pass);
        }
    }
    out
}

// ---------------------------------------------------------------- charts

/// Per size (ordered by N then K): per instance, method -> row.
type BySize<'a> = Vec<((usize, usize), Vec<BTreeMap<&'a str, &'a Row>>)>;

fn by_size(rows: &[Row]) -> BySize<'_> {
    let mut inst: BTreeMap<(usize, usize, &str), BTreeMap<&str, &Row>> = BTreeMap::new();
    for r in rows {
        inst.entry((r.tasks, r.faults, r.instance.as_str()))
            .or_default()
            .insert(r.method.as_str(), r);
    }
    let mut sizes: BTreeMap<(usize, usize), Vec<BTreeMap<&str, &Row>>> = BTreeMap::new();
    for ((n, k, _), m) in inst {
        sizes.entry((n, k)).or_default().push(m);
    }
    sizes.into_iter().collect()
}

fn ok(r: &Row) -> Option<f64> {
    (r.status != Status::Error).then_some(r.value).flatten()
}

fn optimum(m: &BTreeMap<&str, &Row>) -> Option<f64> {
    m.get("exact")
        .filter(|e| e.status == Status::Optimal)
        .and_then(|e| e.value)
}

fn methods_of(sizes: &BySize<'_>, keep: impl Fn(&str) -> bool) -> Vec<String> {
    let mut v: Vec<String> = sizes
        .iter()
        .flat_map(|(_, l)| l.iter().flat_map(|m| m.keys().map(|k| k.to_string())))
        .filter(|k| keep(k))
        .collect();
    v.sort_by_key(|m| (method_rank(m), m.clone()));
    v.dedup();
    v
}

/// The median of a sample (the report's).
fn median(mut v: Vec<f64>) -> Option<f64> {
    crate::report::median(&mut v)
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// Per size, the mean of `metric` over the instances that have it.
fn per_size_mean(
    sizes: &BySize<'_>,
    metric: impl Fn(&BTreeMap<&str, &Row>) -> Option<f64>,
) -> Vec<Option<f64>> {
    sizes
        .iter()
        .map(|(_, l)| mean(&l.iter().filter_map(&metric).collect::<Vec<f64>>()))
        .collect()
}

fn color(i: usize) -> RGBColor {
    const C: [RGBColor; 10] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
    ];
    C[i % C.len()]
}

/// The legend box every chart uses.
fn legend<'a, DB: DrawingBackend + 'a, X: Ranged, Y: Ranged>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    at: SeriesLabelPosition,
) -> DrawResult<DB::ErrorType> {
    chart
        .configure_series_labels()
        .position(at)
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
}

/// One line per series over the sizes (x = size index); None = no point.
struct Lines {
    title: String,
    y_label: String,
    x_labels: Vec<String>,
    series: Vec<(String, Vec<Option<f64>>)>,
    log: bool,
}

fn draw_lines(l: &Lines, path: &Path) -> Result<(), PlotError> {
    let pts: Vec<f64> = l
        .series
        .iter()
        .flat_map(|s| s.1.iter().flatten().copied())
        .filter(|v| v.is_finite() && (!l.log || *v > 0.0))
        .collect();
    let (mut lo, mut hi) = pts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        (lo, hi) = (if l.log { 1e-6 } else { 0.0 }, 1.0);
    }
    let n = l.x_labels.len().max(1);
    let x_range = -0.3f64..(n as f64 - 0.7);
    let labels = l.x_labels.clone();
    let fmt_x = move |x: &f64| {
        let i = x.round();
        if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < labels.len() {
            labels[i as usize].clone()
        } else {
            String::new()
        }
    };
    macro_rules! body {
        ($chart:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .x_labels(n)
                .x_label_formatter(&fmt_x)
                .x_desc("instance size (tasks x faults)")
                .y_desc(l.y_label.as_str())
                .label_style((FONT, 15))
                .axis_desc_style((FONT, 17))
                .draw()?;
            for (si, (name, ys)) in l.series.iter().enumerate() {
                let c = color(si);
                let points: Vec<(f64, f64)> = ys
                    .iter()
                    .enumerate()
                    .filter_map(|(x, y)| y.map(|y| (x as f64, y)))
                    .filter(|(_, y)| y.is_finite() && (!l.log || *y > 0.0))
                    .collect();
                chart
                    .draw_series(LineSeries::new(points.clone(), c.stroke_width(2)))?
                    .label(name.as_str())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                    });
                chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, c.filled())))?;
            }
            legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
            Ok(())
        }};
    }
    render!(
        path,
        (1000, 640),
        |area: &DrawingArea<_, Shift>| -> DrawResult<_> {
            area.fill(&WHITE)?;
            let mut b = ChartBuilder::on(area);
            b.caption(l.title.as_str(), (FONT, 22))
                .margin(20)
                .x_label_area_size(55)
                .y_label_area_size(85);
            if l.log {
                let (lo, hi) = (lo / 2.0, hi * 2.0);
                body!(b.build_cartesian_2d(x_range.clone(), (lo..hi).log_scale())?)
            } else {
                let pad = ((hi - lo) * 0.08).max(1e-9);
                let lo = if lo >= 0.0 { 0.0 } else { lo - pad };
                body!(b.build_cartesian_2d(x_range.clone(), lo..hi + pad)?)
            }
        }
    )
}

/// The charts of a result CSV, each as `DIR/NAME.svg` and `DIR/NAME.png`,
/// for the ones the rows have data for: `time` (median time per method and
/// size, log scale), `gap` (mean gap to the proven optimum), `milp` (MILP
/// incumbent and bound against local search and the optimum per instance,
/// sizes up to 10x10) and `savings` (the policy tree against the fixed
/// sequences). Returns the files written.
pub fn charts(rows: &[Row], dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|e| PlotError::Io {
        path: dir.to_path_buf(),
        message: e.to_string(),
    })?;
    let sizes = by_size(rows);
    let x_labels: Vec<String> = sizes.iter().map(|((n, k), _)| format!("{n}x{k}")).collect();
    let mut written = Vec::new();
    let emit = |name: &str, l: &Lines, written: &mut Vec<PathBuf>| -> Result<(), PlotError> {
        if l.series.iter().all(|s| s.1.iter().all(|v| v.is_none())) {
            return Ok(());
        }
        for ext in ["svg", "png"] {
            let p = dir.join(format!("{name}.{ext}"));
            draw_lines(l, &p)?;
            written.push(p);
        }
        Ok(())
    };

    let all = methods_of(&sizes, |_| true);
    let time = Lines {
        title: "Median run time per method".into(),
        y_label: "median time per instance (s, log scale)".into(),
        x_labels: x_labels.clone(),
        series: all
            .iter()
            .map(|m| {
                let ys = sizes
                    .iter()
                    .map(|(_, l)| {
                        median(
                            l.iter()
                                .filter_map(|i| i.get(m.as_str()))
                                .filter(|r| r.status != Status::Error)
                                .map(|r| r.time_s.max(1e-7))
                                .collect(),
                        )
                    })
                    .collect();
                (m.clone(), ys)
            })
            .collect(),
        log: true,
    };
    emit("time", &time, &mut written)?;

    let heur = methods_of(&sizes, |m| m != "exact" && !m.starts_with("fixed"));
    let gap = Lines {
        title: "Mean gap to the proven optimum".into(),
        y_label: "mean (value - optimum) / optimum (%)".into(),
        x_labels: x_labels.clone(),
        series: heur
            .iter()
            .map(|m| {
                let ys = per_size_mean(&sizes, |i| {
                    let o = optimum(i)?;
                    let v = ok(i.get(m.as_str())?)?;
                    Some(if o > 0.0 { 100.0 * (v - o) / o } else { 0.0 })
                });
                (m.clone(), ys)
            })
            .collect(),
        log: false,
    };
    emit("gap", &gap, &mut written)?;

    let savings = Lines {
        title: "Expected duration saved by the policy tree over a fixed sequence".into(),
        y_label: "mean (fixed - tree) / fixed (%)".into(),
        x_labels: x_labels.clone(),
        series: ["fixed-full", "fixed-stop"]
            .iter()
            .map(|base| {
                let ys = per_size_mean(&sizes, |i| {
                    let b = ok(i.get(base)?)?;
                    let t = optimum(i).or_else(|| ok(i.get("ls")?))?;
                    (b > 0.0).then(|| 100.0 * (b - t) / b)
                });
                (format!("vs {base}"), ys)
            })
            .collect(),
        log: false,
    };
    emit("savings", &savings, &mut written)?;

    for ((n, k), list) in &sizes {
        if *n > 10 || !list.iter().any(|m| m.contains_key("milp")) {
            continue;
        }
        for ext in ["svg", "png"] {
            let p = dir.join(format!("milp-{n}x{k}.{ext}"));
            milp_chart(*n, *k, list, &p)?;
            written.push(p);
        }
    }
    Ok(written)
}

/// A named, coloured set of points.
type Series = (&'static str, RGBColor, Vec<(f64, f64)>);

/// Per instance of one size: the MILP's incumbent and dual bound (joined by
/// a bar), local search's value and the proven optimum.
fn milp_chart(
    n: usize,
    k: usize,
    list: &[BTreeMap<&str, &Row>],
    path: &Path,
) -> Result<(), PlotError> {
    let names: Vec<String> = list
        .iter()
        .map(|m| {
            m.values()
                .next()
                .map(|r| r.instance.clone())
                .unwrap_or_default()
        })
        .collect();
    let get = |m: &BTreeMap<&str, &Row>, key: &str| m.get(key).and_then(|r| ok(r));
    let bound = |m: &BTreeMap<&str, &Row>| m.get("milp").and_then(|r| r.lower_bound);
    let mut hi: f64 = 0.0;
    for m in list {
        for v in [get(m, "milp"), get(m, "ls"), optimum(m), bound(m)]
            .into_iter()
            .flatten()
        {
            hi = hi.max(v);
        }
    }
    let hi = if hi > 0.0 { hi * 1.12 } else { 1.0 };
    let count = list.len().max(1);
    let labels = names.clone();
    let fmt_x = move |x: &f64| {
        let i = x.round();
        if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < labels.len() {
            labels[i as usize].clone()
        } else {
            String::new()
        }
    };
    render!(
        path,
        (1000, 640),
        |area: &DrawingArea<_, Shift>| -> DrawResult<_> {
            area.fill(&WHITE)?;
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!("MILP incumbent and bound against local search, {n}x{k}"),
                    (FONT, 22),
                )
                .margin(20)
                .x_label_area_size(55)
                .y_label_area_size(85)
                .build_cartesian_2d(-0.5f64..(count as f64 - 0.5), 0.0..hi)?;
            chart
                .configure_mesh()
                .x_labels(count)
                .x_label_formatter(&fmt_x)
                .x_desc("instance")
                .y_desc("expected duration")
                .label_style((FONT, 15))
                .axis_desc_style((FONT, 17))
                .draw()?;
            let (cb, ci, cl, co) = (color(0), color(3), color(2), BLACK);
            let bars: Vec<(f64, f64, f64)> = list
                .iter()
                .enumerate()
                .filter_map(|(x, m)| Some((x as f64, bound(m)?, get(m, "milp")?)))
                .collect();
            chart.draw_series(bars.iter().map(|&(x, lo, hi)| {
                PathElement::new(vec![(x - 0.12, lo), (x - 0.12, hi)], cb.stroke_width(3))
            }))?;
            let series: [Series; 4] = [
                (
                    "MILP dual bound",
                    cb,
                    list.iter()
                        .enumerate()
                        .filter_map(|(x, m)| Some((x as f64 - 0.12, bound(m)?)))
                        .collect(),
                ),
                (
                    "MILP incumbent",
                    ci,
                    list.iter()
                        .enumerate()
                        .filter_map(|(x, m)| Some((x as f64 - 0.12, get(m, "milp")?)))
                        .collect(),
                ),
                (
                    "local search",
                    cl,
                    list.iter()
                        .enumerate()
                        .filter_map(|(x, m)| Some((x as f64 + 0.12, get(m, "ls")?)))
                        .collect(),
                ),
                (
                    "proven optimum",
                    co,
                    list.iter()
                        .enumerate()
                        .filter_map(|(x, m)| Some((x as f64, optimum(m)?)))
                        .collect(),
                ),
            ];
            for (si, (name, c, pts)) in series.iter().enumerate() {
                let c = *c;
                if si == 3 {
                    chart
                        .draw_series(pts.iter().map(|&(x, y)| {
                            PathElement::new(vec![(x - 0.3, y), (x + 0.3, y)], c.stroke_width(2))
                        }))?
                        .label(*name)
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                        });
                } else {
                    chart
                        .draw_series(pts.iter().map(|&p| Circle::new(p, 6, c.filled())))?
                        .label(*name)
                        .legend(move |(x, y)| Circle::new((x + 10, y), 6, c.filled()));
                }
            }
            legend(&mut chart, SeriesLabelPosition::LowerRight)?;
            Ok(())
        }
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use diagseq_core::generator::{generate, GeneratorConfig};

    #[test]
    fn leaves_take_slots_in_order_and_parents_centre() {
        let inst = generate(&GeneratorConfig::new(6, 8, 2), 1).unwrap();
        let out = diagseq_search::epc(&inst);
        let t = out.tree.unwrap();
        let lay = layout(&t);
        assert_eq!(lay.leaves, 8);
        let mut xs: Vec<f64> = t
            .vertices()
            .iter()
            .enumerate()
            .filter(|(_, v)| matches!(v, Vertex::Leaf { .. }))
            .map(|(i, _)| lay.pos[i].0)
            .collect();
        xs.sort_by(|a, b| a.total_cmp(b));
        assert_eq!(xs, (0..8).map(|i| i as f64).collect::<Vec<_>>());
        for (i, v) in t.vertices().iter().enumerate() {
            if let &Vertex::Test { pass, fail, .. } = v {
                assert!(lay.pos[pass].0 < lay.pos[i].0 && lay.pos[i].0 < lay.pos[fail].0);
                assert_eq!(lay.pos[pass].1, lay.pos[i].1 + 1);
            }
        }
    }

    #[test]
    fn pictures_are_written_whole_and_bad_extensions_refused() {
        let dir = tempfile::tempdir().unwrap();
        let inst = generate(&GeneratorConfig::new(8, 12, 4), 1).unwrap();
        let t = diagseq_search::epc(&inst).tree.unwrap();
        for ext in ["svg", "png"] {
            let p = dir.path().join(format!("t.{ext}"));
            tree(&inst, &t, "test", &p).unwrap();
            let bytes = std::fs::read(&p).unwrap();
            assert!(bytes.len() > 1000, "{ext}: {} bytes", bytes.len());
            if ext == "svg" {
                let s = String::from_utf8(bytes).unwrap();
                assert!(s.contains("expected duration") && s.trim_end().ends_with("</svg>"));
            } else {
                assert_eq!(&bytes[1..4], b"PNG");
            }
        }
        let bad = dir.path().join("t.jpg");
        let e = tree(&inst, &t, "test", &bad).unwrap_err();
        assert!(e.to_string().contains("unsupported picture format"), "{e}");
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        assert_eq!(
            names.len(),
            2,
            "only the two pictures, no temporary: {names:?}"
        );
    }
}
