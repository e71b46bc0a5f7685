//! Pictures of a policy tree, in two layouts ([`TreeLayout`]): `tidy`
//! (top-down, leaves side by side) and `compact` (left to right, one leaf
//! per row, so a 60-leaf tree fits a page). The labels are
//! [`diagseq_core::dot`]'s, so DOT and pictures agree. A leaf shows every
//! fault name whole (a group's several): measured with the picture's font
//! and wrapped under the circle (tidy) or written along the leaf's row
//! (compact), the picture grown to hold them.

use super::common::{px, render, text_width, Area, DrawResult, PlotError, FONT};
use diagseq_core::dot::{prob_label, reach_probabilities, seconds_label, title, LEGEND};
use diagseq_core::{evaluate, Evaluation, Instance, PolicyTree, Vertex};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// How a tree picture is laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TreeLayout {
    /// Top-down: leaves side by side in order, each task centred over its
    /// two subtrees (about 110 px per leaf).
    Tidy,
    /// Left to right: one leaf per row (30 px), one column per depth.
    Compact,
    /// Tidy unless that would be wider than [`AUTO_WIDTH`] pixels.
    #[default]
    Auto,
}

/// The widest tidy picture [`TreeLayout::Auto`] draws (about 20 leaves).
pub const AUTO_WIDTH: f64 = 2400.0;

impl std::str::FromStr for TreeLayout {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "tidy" => Ok(TreeLayout::Tidy),
            "compact" => Ok(TreeLayout::Compact),
            "auto" => Ok(TreeLayout::Auto),
            other => Err(format!(
                "unknown layout {other:?}: expected auto, tidy or compact"
            )),
        }
    }
}

/// Per vertex its leaf slot (in-order leaves 0, 1, ...; a task midway
/// between its children's) and depth.
struct Slots {
    pos: Vec<(f64, usize)>,
    leaves: usize,
    depth: usize,
    /// Vertices reachable from the root, parents first.
    preorder: Vec<usize>,
}

fn slots(tree: &PolicyTree) -> Slots {
    let n = tree.vertices().len();
    let mut pos = vec![(0.0, 0); n];
    let (mut next, mut depth) = (0usize, 0usize);
    let mut preorder = Vec::with_capacity(n);
    // Iterative post-order: (vertex, depth, children done).
    let mut stack = vec![(tree.root(), 0usize, false)];
    while let Some((id, d, done)) = stack.pop() {
        depth = depth.max(d);
        match tree.get(id) {
            Some(Vertex::Test { pass, fail, .. }) if done => {
                pos[id] = ((pos[*pass].0 + pos[*fail].0) / 2.0, d);
            }
            Some(Vertex::Test { pass, fail, .. }) => {
                preorder.push(id);
                stack.push((id, d, true));
                stack.push((*fail, d + 1, false));
                stack.push((*pass, d + 1, false));
            }
            Some(Vertex::Leaf { .. }) => {
                preorder.push(id);
                pos[id] = (next as f64, d);
                next += 1;
            }
            None => {}
        }
    }
    Slots {
        pos,
        leaves: next,
        depth,
        preorder,
    }
}

/// A leaf's names in a tidy picture: inside the circle when it is one
/// name that fits there, else wrapped into lines under the circle (above
/// its p and t), a group's names separated by commas and a name too wide
/// for a line split across lines, so every fault name is shown whole.
#[derive(Debug, Clone, PartialEq, Default)]
struct LeafLabel {
    inside: Option<String>,
    below: Vec<String>,
}

/// The font size of a name inside a leaf's circle, and of the lines under it.
const INSIDE_SIZE: f64 = 13.5;
const BELOW_SIZE: f64 = 13.0;
/// The widest name inside a circle, and the widest line under a leaf (a
/// leaf's column is one slot wide: nothing is drawn under a leaf within a
/// slot of it but the labels of its neighbours).
const INSIDE_W: f64 = (2 * RADIUS - 6) as f64;
const BELOW_W: f64 = SLOT - 10.0;
/// The distance between the lines under a leaf.
const BELOW_LINE: i32 = 17;

fn leaf_label(names: &[String]) -> LeafLabel {
    if let [one] = names {
        if text_width(px(INSIDE_SIZE), one) <= INSIDE_W {
            return LeafLabel {
                inside: Some(one.clone()),
                below: Vec::new(),
            };
        }
    }
    LeafLabel {
        inside: None,
        below: wrap(names, BELOW_W, px(BELOW_SIZE)),
    }
}

/// `names` as `a, b, c` in lines at most `width` pixels wide at font size
/// `size`, greedily; a name wider than a line continues on the next.
fn wrap(names: &[String], width: f64, size: f64) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for (i, name) in names.iter().enumerate() {
        let piece = if i + 1 < names.len() {
            format!("{name},")
        } else {
            name.clone()
        };
        let joined = if line.is_empty() {
            piece.clone()
        } else {
            format!("{line} {piece}")
        };
        if text_width(size, &joined) <= width {
            line = joined;
            continue;
        }
        if !line.is_empty() {
            lines.push(std::mem::take(&mut line));
        }
        for c in piece.chars() {
            let mut longer = line.clone();
            longer.push(c);
            if !line.is_empty() && text_width(size, &longer) > width {
                lines.push(std::mem::take(&mut line));
            }
            line.push(c);
        }
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

/// The one-line text of a compact leaf: every name, its p and t.
fn compact_label(names: &[String], p: f64, t: f64) -> String {
    format!(
        "{}  p={}  t={}",
        names.join(", "),
        prob_label(p),
        seconds_label(t)
    )
}

/// Per vertex (by id) the label of a leaf in each layout (empty for tasks).
struct Labels {
    tidy: Vec<LeafLabel>,
    compact: Vec<String>,
}

impl Labels {
    fn new(inst: &Instance, tree: &PolicyTree, eval: &Evaluation) -> Labels {
        let n = tree.vertices().len();
        let mut l = Labels {
            tidy: vec![LeafLabel::default(); n],
            compact: vec![String::new(); n],
        };
        for (id, v) in tree.vertices().iter().enumerate() {
            if let Vertex::Leaf { fault } = v {
                let names = inst.fault_names(&inst.group(*fault));
                l.tidy[id] = leaf_label(&names);
                l.compact[id] = compact_label(
                    &names,
                    inst.leaf_probability(*fault),
                    eval.durations[*fault],
                );
            }
        }
        l
    }
}

/// Pixel geometry of one layout.
struct Geometry {
    compact: bool,
    /// Centre of each vertex (tidy) or its left edge's middle (compact).
    xy: Vec<(i32, i32)>,
    size: (u32, u32),
    /// Each leaf's label, which the size leaves room for.
    labels: Labels,
}

const TOP: f64 = 96.0;
const MARGIN: f64 = 40.0;
const SLOT: f64 = 112.0;
const ROW: f64 = 124.0;
const COL: f64 = 178.0;
const LINE: f64 = 30.0;
/// Half the size of a task box: tidy (two lines), compact (one line).
const BOX: (i32, i32) = (54, 21);
const CBOX: (i32, i32) = (64, 12);
const RADIUS: i32 = 22;

fn tidy_width(s: &Slots) -> f64 {
    (MARGIN * 2.0 + SLOT * s.leaves.max(1) as f64).max(1000.0)
}

/// Pixel position of a (leaf slot, depth).
type Place = dyn Fn(f64, usize) -> (f64, f64);

fn geometry(s: &Slots, layout: TreeLayout, labels: Labels) -> Geometry {
    let compact = match layout {
        TreeLayout::Tidy => false,
        TreeLayout::Compact => true,
        TreeLayout::Auto => tidy_width(s) > AUTO_WIDTH,
    };
    // A tidy tree narrower than the picture's minimum width is centred.
    let shift = (tidy_width(s) - (MARGIN * 2.0 + SLOT * s.leaves.max(1) as f64)) / 2.0;
    let (w, h, f): (f64, f64, Box<Place>) = if compact {
        (
            (MARGIN * 2.0 + COL * s.depth as f64 + 260.0).max(1000.0),
            TOP + 20.0 + LINE * s.leaves.max(1) as f64 + MARGIN,
            Box::new(|slot, d| (MARGIN + COL * d as f64, TOP + 20.0 + LINE * (slot + 0.5))),
        )
    } else {
        (
            tidy_width(s),
            TOP + 40.0 + ROW * s.depth as f64 + 70.0,
            Box::new(move |slot, d| {
                (
                    shift + MARGIN + SLOT * (slot + 0.5),
                    TOP + 40.0 + ROW * d as f64,
                )
            }),
        )
    };
    let xy: Vec<(i32, i32)> = s
        .pos
        .iter()
        .map(|&(slot, d)| {
            let (x, y) = f(slot, d);
            (x.round() as i32, y.round() as i32)
        })
        .collect();
    // Room for every leaf's whole label: to the right of a compact leaf,
    // under a tidy one.
    let (mut w, mut h) = (w, h);
    for &id in &s.preorder {
        let (x, y) = (f64::from(xy[id].0), f64::from(xy[id].1));
        if compact && !labels.compact[id].is_empty() {
            let end = x + 22.0 + text_width(px(13.0), &labels.compact[id]);
            w = w.max(end + MARGIN);
        } else if !compact {
            let lines = labels.tidy[id].below.len() as i32 + 2;
            let bottom = y + f64::from(RADIUS + 4 + BELOW_LINE * lines);
            h = h.max(bottom + 12.0);
        }
    }
    Geometry {
        compact,
        xy,
        size: (w.ceil() as u32, h.ceil() as u32),
        labels,
    }
}

const PASS: RGBColor = RGBColor(0, 140, 60);
const FAIL: RGBColor = RGBColor(200, 30, 30);

fn style(em: f64, h: HPos, v: VPos) -> TextStyle<'static> {
    TextStyle::from((FONT, px(em)).into_font()).pos(Pos::new(h, v))
}

/// The edges of test `id`: elbows, with "pass"/"fail" beside the last
/// segment into the child (never across a line).
fn edges(area: &Area<'_, '_>, g: &Geometry, id: usize, pass: usize, fail: usize) -> DrawResult {
    let (x, y) = g.xy[id];
    for (child, color, label, side) in [(pass, PASS, "pass", -1), (fail, FAIL, "fail", 1)] {
        let (cx, cy) = g.xy[child];
        let text = style(13.0, HPos::Left, VPos::Bottom).color(&color);
        let (points, at, text) = if g.compact {
            let (sx, sy) = (x + 2 * CBOX.0, y + side * 5);
            let bus = sx + 12;
            (
                vec![(sx, sy), (bus, sy), (bus, cy), (cx, cy)],
                (bus + 5, cy - 2),
                text,
            )
        } else {
            let (sx, sy) = (x + side * 16, y + BOX.1);
            let bus = (sy + cy - RADIUS) / 2;
            let (h, dx) = if side < 0 {
                (HPos::Right, -5)
            } else {
                (HPos::Left, 5)
            };
            let text = style(13.0, h, VPos::Center).color(&color);
            (
                vec![(sx, sy), (sx, bus), (cx, bus), (cx, cy - RADIUS)],
                (cx + dx, (bus + cy - RADIUS) / 2),
                text,
            )
        };
        area.draw(&PathElement::new(points, color.stroke_width(2)))?;
        area.draw(&Text::new(label, at, text))?;
    }
    Ok(())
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

/// A task box: its name and the probability of reaching it.
fn task(area: &Area<'_, '_>, g: &Geometry, id: usize, name: &str, mass: f64) -> DrawResult {
    let (x, y) = g.xy[id];
    let (rect, lines) = if g.compact {
        let r = [(x, y - CBOX.1), (x + 2 * CBOX.0, y + CBOX.1)];
        let t = format!("{}  P={}", shorten(name, 7), prob_label(mass));
        (r, vec![(t, (x + CBOX.0, y), 13.0)])
    } else {
        let r = [(x - BOX.0, y - BOX.1), (x + BOX.0, y + BOX.1)];
        let p = format!("P={}", prob_label(mass));
        (
            r,
            vec![
                (shorten(name, 12), (x, y - 9), 13.5),
                (p, (x, y + 10), 13.0),
            ],
        )
    };
    area.draw(&Rectangle::new(rect, RGBColor(225, 235, 250).filled()))?;
    area.draw(&Rectangle::new(rect, RGBColor(40, 70, 140).stroke_width(1)))?;
    for (t, at, em) in lines {
        area.draw(&Text::new(t, at, style(em, HPos::Center, VPos::Center)))?;
    }
    Ok(())
}

/// A fault leaf: a circle with its names (every one of a group), its prior
/// (a group's mass) and its duration.
fn leaf(area: &Area<'_, '_>, g: &Geometry, id: usize, p: f64, t: f64) -> DrawResult {
    let labels = &g.labels;
    let (x, y) = g.xy[id];
    let fill = RGBColor(250, 240, 215).filled();
    let line = RGBColor(150, 110, 30).stroke_width(1);
    if g.compact {
        let c = (x + 8, y);
        area.draw(&Circle::new(c, 8, fill))?;
        area.draw(&Circle::new(c, 8, line))?;
        area.draw(&Text::new(
            labels.compact[id].clone(),
            (x + 22, y),
            style(13.0, HPos::Left, VPos::Center),
        ))?;
    } else {
        area.draw(&Circle::new((x, y), RADIUS as u32, fill))?;
        area.draw(&Circle::new((x, y), RADIUS as u32, line))?;
        let label = &labels.tidy[id];
        if let Some(name) = &label.inside {
            let centre = style(INSIDE_SIZE, HPos::Center, VPos::Center);
            area.draw(&Text::new(name.clone(), (x, y), centre))?;
        }
        let below = style(BELOW_SIZE, HPos::Center, VPos::Top);
        let lines = label.below.iter().cloned().chain([
            format!("p={}", prob_label(p)),
            format!("t={}", seconds_label(t)),
        ]);
        for (i, text) in lines.enumerate() {
            let at = (x, y + RADIUS + 4 + BELOW_LINE * i as i32);
            area.draw(&Text::new(text, at, below.clone()))?;
        }
    }
    Ok(())
}

fn paint(
    area: &Area<'_, '_>,
    inst: &Instance,
    tree: &PolicyTree,
    eval: &Evaluation,
    s: &Slots,
    g: &Geometry,
    heading: &str,
) -> DrawResult {
    area.fill(&WHITE)?;
    area.draw(&Text::new(
        heading,
        (20, 16),
        style(17.0, HPos::Left, VPos::Top),
    ))?;
    let legend = style(13.0, HPos::Left, VPos::Top);
    let (a, b) = LEGEND.split_once("; green").unwrap_or((LEGEND, ""));
    area.draw(&Text::new(format!("{a};"), (20, 44), legend.clone()))?;
    area.draw(&Text::new(format!("green{b}"), (20, 64), legend))?;
    for &id in &s.preorder {
        if let Some(Vertex::Test { pass, fail, .. }) = tree.get(id) {
            edges(area, g, id, *pass, *fail)?;
        }
    }
    let mass = reach_probabilities(inst, tree);
    for &id in &s.preorder {
        match tree.get(id) {
            Some(Vertex::Test { task: t, .. }) => {
                let label = inst.task_label(*t, tree.pose(id));
                task(area, g, id, &label, mass[id])?
            }
            Some(Vertex::Leaf { fault }) => leaf(
                area,
                g,
                id,
                inst.leaf_probability(*fault),
                eval.durations[*fault],
            )?,
            None => {}
        }
    }
    Ok(())
}

/// Draws `tree` for `inst` into `path` (.svg or .png) in `layout`: tasks as
/// boxes with the probability of reaching them, faults as circles with their
/// prior and their duration, pass edges green, fail edges red, and a title
/// naming the instance, `method` (may be empty) and the expected duration.
pub fn tree(
    inst: &Instance,
    tree: &PolicyTree,
    method: &str,
    layout: TreeLayout,
    path: &std::path::Path,
) -> Result<(), PlotError> {
    let eval = evaluate(inst, tree)?;
    let s = slots(tree);
    let labels = Labels::new(inst, tree, &eval);
    let g = geometry(&s, layout, labels);
    let heading = title(inst, tree, method);
    // Compact already: only DOT has no size limit.
    let hint = if g.compact {
        "; write it as Graphviz DOT instead (an output file ending in .dot)"
    } else {
        "; try --layout compact"
    };
    render(path, g.size, hint, |area| {
        paint(area, inst, tree, &eval, &s, &g, &heading)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use diagseq_core::generator::{generate, GeneratorConfig};

    /// A picture too large even in the compact layout is refused with the
    /// advice to write DOT, not to use the layout it already has; a tidy
    /// one too wide is told to try compact.
    #[test]
    fn a_tree_too_large_to_draw_is_told_what_can_draw_it() {
        let inst = generate(&GeneratorConfig::new(12, 1500, 1), 1).unwrap();
        let t = diagseq_search::epc(&inst).tree.unwrap();
        let dir = std::env::temp_dir().join(format!("diagseq-draw-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("big.svg");
        for (layout, advice) in [
            (TreeLayout::Compact, "Graphviz DOT"),
            (TreeLayout::Auto, "Graphviz DOT"),
            (TreeLayout::Tidy, "try --layout compact"),
        ] {
            let err = tree(&inst, &t, "epc", layout, &path)
                .unwrap_err()
                .to_string();
            assert!(err.contains(advice), "{layout:?}: {err}");
            assert!(!path.exists(), "{layout:?}: a file was left");
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn leaves_take_slots_in_order_and_parents_centre() {
        let inst = generate(&GeneratorConfig::new(6, 8, 2), 1).unwrap();
        let t = diagseq_search::epc(&inst).tree.unwrap();
        let s = slots(&t);
        assert_eq!(s.leaves, 8);
        assert_eq!(s.preorder.len(), t.vertices().len());
        let mut xs: Vec<f64> = t
            .vertices()
            .iter()
            .enumerate()
            .filter(|(_, v)| matches!(v, Vertex::Leaf { .. }))
            .map(|(i, _)| s.pos[i].0)
            .collect();
        xs.sort_by(|a, b| a.total_cmp(b));
        assert_eq!(xs, (0..8).map(|i| i as f64).collect::<Vec<_>>());
        for (i, v) in t.vertices().iter().enumerate() {
            if let &Vertex::Test { pass, fail, .. } = v {
                assert!(s.pos[pass].0 < s.pos[i].0 && s.pos[i].0 < s.pos[fail].0);
                assert_eq!(s.pos[pass].1, s.pos[i].1 + 1);
            }
        }
    }

    #[test]
    fn auto_turns_compact_for_wide_trees_and_compact_is_one_row_per_leaf() {
        let inst = generate(&GeneratorConfig::new(30, 60, 1), 1).unwrap();
        let t = diagseq_search::epc(&inst).tree.unwrap();
        let s = slots(&t);
        assert_eq!(s.leaves, 60);
        let labels = || Labels::new(&inst, &t, &evaluate(&inst, &t).unwrap());
        let tidy = geometry(&s, TreeLayout::Tidy, labels());
        let auto = geometry(&s, TreeLayout::Auto, labels());
        assert!(!tidy.compact && auto.compact);
        assert!(f64::from(tidy.size.0) > AUTO_WIDTH);
        assert_eq!(
            auto.size.1 as f64,
            (TOP + 20.0 + LINE * 60.0 + MARGIN).ceil()
        );
        let mut ys: Vec<i32> = t
            .vertices()
            .iter()
            .enumerate()
            .filter(|(_, v)| matches!(v, Vertex::Leaf { .. }))
            .map(|(i, _)| auto.xy[i].1)
            .collect();
        ys.sort();
        ys.dedup();
        assert_eq!(ys.len(), 60, "one row per leaf");
    }

    /// T2 splits a group of three long names from F4 and a dead board,
    /// which T1 tells apart.
    fn group_tree() -> (Instance, PolicyTree) {
        let text = r#"{"name": "g", "tasks": ["T1", "T2"], "ambiguity_groups": true,
            "faults": [{"name": "Capacitor_C12", "probability": 0.3, "signature": "00"},
                       {"name": "Resistor_R7", "probability": 0.2, "signature": "00"},
                       {"name": "Solder_bridge_between_U3_pins_4_and_5", "probability": 0.1, "signature": "00"},
                       {"name": "F4", "probability": 0.3, "signature": "01"},
                       {"name": "Dead_board", "probability": 0.1, "signature": "11"}],
            "durations": [[0, 1, 1], [1, 0, 1], [1, 1, 0]]}"#;
        let (inst, _) = diagseq_core::json::instance_from_str(
            text,
            std::path::Path::new("g.json"),
            Default::default(),
        )
        .unwrap();
        let mut b = PolicyTree::builder();
        let (group, f4, dead) = (b.leaf(1), b.leaf(3), b.leaf(4));
        let t1 = b.test(0, f4, dead);
        let root = b.test(1, group, t1);
        (inst, b.finish(root))
    }

    #[test]
    fn a_group_leaf_shows_every_fault_name_whole_within_its_column() {
        let (inst, t) = group_tree();
        let eval = evaluate(&inst, &t).unwrap();
        let labels = Labels::new(&inst, &t, &eval);
        let group = t
            .vertices()
            .iter()
            .position(|v| matches!(v, Vertex::Leaf { fault: 1 }))
            .unwrap();
        let label = &labels.tidy[group];
        assert_eq!(label.inside, None, "{label:?}");
        assert!(label.below.len() >= 3, "{label:?}");
        for line in &label.below {
            assert!(text_width(px(BELOW_SIZE), line) <= BELOW_W, "{line:?}");
        }
        // Read back, the lines give every name of the group, whole, in order.
        let text: String = label.below.concat();
        let names: Vec<&str> = text.split(',').collect();
        assert_eq!(
            names,
            [
                "Capacitor_C12",
                "Resistor_R7",
                "Solder_bridge_between_U3_pins_4_and_5"
            ]
        );
        // A short single name stays in its circle.
        let f4 = t
            .vertices()
            .iter()
            .position(|v| matches!(v, Vertex::Leaf { fault: 3 }))
            .unwrap();
        assert_eq!(labels.tidy[f4].inside.as_deref(), Some("F4"));
        // The compact label lists every name on the leaf's row.
        for name in inst.fault_names(&inst.group(1)) {
            assert!(
                labels.compact[group].contains(&name),
                "{}",
                labels.compact[group]
            );
        }
        // The picture has room for them: under the tidy leaf, right of the compact one.
        let s = slots(&t);
        let tidy = geometry(&s, TreeLayout::Tidy, Labels::new(&inst, &t, &eval));
        let (_, y) = tidy.xy[group];
        let last = y + RADIUS + 4 + BELOW_LINE * (label.below.len() as i32 + 1);
        assert!(last + 17 <= tidy.size.1 as i32, "{last} vs {:?}", tidy.size);
        let compact = geometry(&s, TreeLayout::Compact, Labels::new(&inst, &t, &eval));
        let (x, _) = compact.xy[group];
        let end = f64::from(x) + 22.0 + text_width(px(13.0), &labels.compact[group]);
        assert!(
            end <= f64::from(compact.size.0),
            "{end} vs {:?}",
            compact.size
        );
        let dir = tempfile::tempdir().unwrap();
        for layout in [TreeLayout::Tidy, TreeLayout::Compact] {
            tree(&inst, &t, "exact", layout, &dir.path().join("g.png")).unwrap();
        }
    }

    #[test]
    fn wrapping_splits_a_name_wider_than_a_line_and_keeps_every_character() {
        let long = "X".repeat(60);
        let names = vec!["A1".to_string(), long.clone(), "B2".to_string()];
        let lines = wrap(&names, 60.0, px(13.0));
        assert!(lines.len() > 3, "{lines:?}");
        assert!(
            lines.iter().all(|l| text_width(px(13.0), l) <= 60.0),
            "{lines:?}"
        );
        assert_eq!(lines.concat(), format!("A1,{long},B2"));
    }

    #[test]
    fn pictures_are_written_whole_and_bad_extensions_refused() {
        let dir = tempfile::tempdir().unwrap();
        let inst = generate(&GeneratorConfig::new(8, 12, 4), 1).unwrap();
        let t = diagseq_search::epc(&inst).tree.unwrap();
        for ext in ["svg", "png"] {
            let p = dir.path().join(format!("t.{ext}"));
            tree(&inst, &t, "epc", TreeLayout::Auto, &p).unwrap();
            let bytes = std::fs::read(&p).unwrap();
            if ext == "svg" {
                let s = String::from_utf8(bytes).unwrap();
                assert!(s.contains("— epc: expected duration") && s.trim_end().ends_with("</svg>"));
            } else {
                assert_eq!(&bytes[1..4], b"PNG");
            }
        }
        let bad = dir.path().join("t.jpg");
        let e = tree(&inst, &t, "epc", TreeLayout::Auto, &bad).unwrap_err();
        assert!(e.to_string().contains("unsupported picture format"), "{e}");
        let missing = dir.path().join("no/such/dir/t.png");
        let e = tree(&inst, &t, "epc", TreeLayout::Auto, &missing).unwrap_err();
        assert!(
            e.to_string().starts_with(&missing.display().to_string()),
            "{e}"
        );
        let mut names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(names, ["t.png", "t.svg"], "no temporary left");
    }

    #[test]
    fn a_tidy_picture_too_wide_is_refused_with_the_compact_hint() {
        let inst = generate(&GeneratorConfig::new(60, 300, 1), 1).unwrap();
        let t = diagseq_search::epc(&inst).tree.unwrap();
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.png");
        let e = tree(&inst, &t, "epc", TreeLayout::Tidy, &p).unwrap_err();
        assert!(matches!(e, PlotError::TooLarge { .. }), "{e}");
        assert!(e.to_string().contains("--layout compact"), "{e}");
        assert!(!p.exists());
        tree(&inst, &t, "epc", TreeLayout::Auto, &p).unwrap();
        assert!(p.exists());
    }
}
