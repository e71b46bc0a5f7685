//! Pictures with plotters, as SVG or PNG (chosen by the file's extension):
//! the charts of a result CSV ([`charts()`]) and a policy tree ([`tree()`]).
//!
//! Text is set in DejaVu Sans, compiled into the binary (`assets/`, with its
//! licence), so a PNG has its labels on a machine without any font
//! installed; the PNG text path is this module's own
//! ([`common::Canvas`]). Every file is drawn in memory and written under a
//! temporary name, then renamed: an error never leaves half a picture.
//!
//! - [`common`]: errors, the font, the canvas and the render helper;
//! - [`tree`](mod@tree): pictures of a policy tree, tidy or compact;
//! - `chart`: the one chart drawer (legend beside the plot, hollow markers
//!   for runs at a limit, one tick format per axis);
//! - [`charts`](mod@charts): the time, gap and savings charts; `milp`: the
//!   MILP chart per size; [`single_fault`](mod@single_fault): what the
//!   single-fault assumption costs; [`tradeoff`](mod@tradeoff): uncertain
//!   outcomes' misdiagnosis against time as the misdiagnosis cost grows;
//!   [`poses`](mod@poses): what choosing the pose saves.

mod chart;
pub mod charts;
pub mod common;
mod groups;
mod milp;
pub mod poses;
pub mod single_fault;
pub mod tradeoff;
pub mod tree;

pub use charts::charts;
pub use common::PlotError;
pub use tree::{tree, TreeLayout};
