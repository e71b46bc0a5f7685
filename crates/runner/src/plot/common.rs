//! What every picture shares: the error type, the font, the canvas (SVG or
//! PNG, one backend type) with its own PNG text path, and `render`, which
//! draws a picture in memory and writes it atomically.
//!
//! Text sizes are plotters' font sizes; a size `s` is set at an em of
//! `s / 1.24` pixels in both formats (plotters' SVG convention). `px`
//! converts an em in pixels to such a size.

use ab_glyph::{point, Font, FontRef, Glyph, PxScale, ScaleFont};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind, FontTransform,
};
use std::path::{Path, PathBuf};
use std::sync::{Once, OnceLock};

/// A picture that could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The file name does not end in .svg or .png.
    #[error("{}: unsupported picture format {ext:?}: use .svg or .png", path.display())]
    Format { path: PathBuf, ext: String },
    /// Drawing failed (a font or backend error).
    #[error("{}: cannot draw: {message}", path.display())]
    Draw { path: PathBuf, message: String },
    /// The picture would be larger than [`MAX_SIDE`] pixels on a side.
    #[error("{}: the picture would be {w}x{h} pixels, above {MAX_SIDE} on a side{hint}", path.display())]
    TooLarge {
        path: PathBuf,
        w: u32,
        h: u32,
        hint: &'static str,
    },
    /// The file or its folder could not be written.
    #[error("{}: {message}", path.display())]
    Io { path: PathBuf, message: String },
    /// The tree does not fit the instance.
    #[error("invalid tree: {0}")]
    Tree(#[from] diagseq_core::TreeError),
}

/// The largest picture side, in pixels.
pub const MAX_SIDE: u32 = 30_000;

/// The font family every picture uses (DejaVu Sans, compiled in).
pub(crate) const FONT: &str = "sans-serif";

const FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// The plotters font size whose em is `em` pixels.
pub(crate) fn px(em: f64) -> f64 {
    em * 1.24
}

/// Registers the font with plotters (for its own text measurements).
fn register() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType font compiled in; a failure here is
        // a build defect, and drawing then reports "font unavailable".
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES);
    });
}

fn font() -> Option<&'static FontRef<'static>> {
    static F: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    F.get_or_init(|| FontRef::try_from_slice(FONT_BYTES).ok())
        .as_ref()
}

/// Glyphs of `text` at an em of `em` pixels, on a baseline at y = 0 from
/// x = 0, each advanced by its width and the pair's kerning; and the width.
fn layout(f: &FontRef<'static>, em: f32, text: &str) -> (Vec<Glyph>, f32) {
    let upem = f.units_per_em().unwrap_or(2048.0);
    let scale = PxScale::from(em * f.height_unscaled() / upem);
    let sf = f.as_scaled(scale);
    let mut caret = 0.0f32;
    let mut prev = None;
    let mut glyphs = Vec::with_capacity(text.len());
    for c in text.chars() {
        let id = sf.glyph_id(c);
        if let Some(p) = prev {
            caret += sf.kern(p, id);
        }
        glyphs.push(id.with_scale_and_position(scale, point(caret, 0.0)));
        caret += sf.h_advance(id);
        prev = Some(id);
    }
    (glyphs, caret)
}

/// The width in pixels of `text` set at plotters' font size `size` (as
/// [`px`] gives it), by the compiled-in font: what both formats draw, so
/// labels can be laid out before drawing. Without the font (a build defect)
/// an estimate of 0.62 em per character.
pub(crate) fn text_width(size: f64, text: &str) -> f64 {
    let em = size / 1.24;
    match font() {
        Some(f) => f64::from(layout(f, em as f32, text).1),
        None => 0.62 * em * text.chars().count() as f64,
    }
}

/// The error of a [`Canvas`].
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct CanvasError(String);

fn conv<E: std::error::Error + Send + Sync>(
    e: DrawingErrorKind<E>,
) -> DrawingErrorKind<CanvasError> {
    match e {
        DrawingErrorKind::DrawingError(e) => {
            DrawingErrorKind::DrawingError(CanvasError(e.to_string()))
        }
        DrawingErrorKind::FontError(f) => DrawingErrorKind::FontError(f),
    }
}

/// An SVG or PNG drawing in memory. The PNG text is set by `layout`
/// (plotters' bitmap text drops each glyph's side bearing, which spaces
/// digits apart and misplaces points); SVG text is left to the viewer.
pub enum Canvas<'a> {
    /// An SVG document.
    Svg(SVGBackend<'a>),
    /// An RGB bitmap.
    Png(BitMapBackend<'a>),
}

macro_rules! both {
    ($self:ident, $b:ident => $e:expr) => {
        match $self {
            Canvas::Svg($b) => $e.map_err(conv),
            Canvas::Png($b) => $e.map_err(conv),
        }
    };
}

impl Canvas<'_> {
    fn png_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        let Some(f) = font() else {
            return Err(DrawingErrorKind::DrawingError(CanvasError(
                "font unavailable".into(),
            )));
        };
        let em = (style.size() / 1.24) as f32;
        let (glyphs, width) = layout(f, em, text);
        let dx = match style.anchor().h_pos {
            HPos::Left => 0.0,
            HPos::Center => -width / 2.0,
            HPos::Right => -width,
        };
        // The baseline where an SVG viewer puts it for plotters' anchors.
        let dy = match style.anchor().v_pos {
            VPos::Top => 0.76 * em,
            VPos::Center => 0.27 * em,
            VPos::Bottom => -0.27 * em,
        };
        let trans: FontTransform = style.transform();
        let color = style.color();
        let mut pixels = Vec::new();
        for mut g in glyphs {
            g.position.x += dx;
            g.position.y += dy;
            if let Some(o) = f.outline_glyph(g) {
                let b = o.px_bounds();
                o.draw(|x, y, c| {
                    pixels.push((b.min.x as i32 + x as i32, b.min.y as i32 + y as i32, c))
                });
            }
        }
        for (x, y, c) in pixels {
            let (tx, ty) = trans.transform(x, y);
            let col = BackendColor {
                alpha: color.alpha * f64::from(c.min(1.0)),
                rgb: color.rgb,
            };
            if let Canvas::Png(b) = self {
                b.draw_pixel((pos.0 + tx, pos.1 + ty), col).map_err(conv)?;
            }
        }
        Ok(())
    }
}

impl DrawingBackend for Canvas<'_> {
    type ErrorType = CanvasError;

    fn get_size(&self) -> (u32, u32) {
        match self {
            Canvas::Svg(b) => b.get_size(),
            Canvas::Png(b) => b.get_size(),
        }
    }
    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<CanvasError>> {
        both!(self, b => b.ensure_prepared())
    }
    fn present(&mut self) -> Result<(), DrawingErrorKind<CanvasError>> {
        both!(self, b => b.present())
    }
    fn draw_pixel(
        &mut self,
        p: BackendCoord,
        c: BackendColor,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        both!(self, b => b.draw_pixel(p, c))
    }
    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        s: &S,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        both!(self, b => b.draw_line(from, to, s))
    }
    fn draw_rect<S: BackendStyle>(
        &mut self,
        ul: BackendCoord,
        br: BackendCoord,
        s: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        both!(self, b => b.draw_rect(ul, br, s, fill))
    }
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        s: &S,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        both!(self, b => b.draw_path(path, s))
    }
    fn draw_circle<S: BackendStyle>(
        &mut self,
        c: BackendCoord,
        r: u32,
        s: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        both!(self, b => b.draw_circle(c, r, s, fill))
    }
    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        v: I,
        s: &S,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        both!(self, b => b.fill_polygon(v, s))
    }
    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        match self {
            Canvas::Svg(b) => b.draw_text(text, style, pos).map_err(conv),
            Canvas::Png(_) => self.png_text(text, style, pos),
        }
    }
    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<CanvasError>> {
        let em = (style.size() / 1.24) as f32;
        let w = font()
            .map(|f| layout(f, em, text).1)
            .unwrap_or(0.6 * em * text.chars().count() as f32);
        Ok((w.ceil() as u32, em.ceil() as u32))
    }
    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        both!(self, b => b.blit_bitmap(pos, size, src))
    }
}

/// The result of painting on a canvas.
pub(crate) type DrawResult = Result<(), DrawingAreaErrorKind<CanvasError>>;

/// A drawing area of a [`Canvas`].
pub(crate) type Area<'a, 'b> = DrawingArea<Canvas<'b>, Shift>;

/// Draws with `paint` a picture of `size` pixels into `path` (.svg or .png,
/// by the extension), in memory, then writes it atomically: an error never
/// leaves half a picture. `hint` ends the message of a picture too large.
pub(crate) fn render(
    path: &Path,
    size: (u32, u32),
    hint: &'static str,
    paint: impl FnOnce(&Area<'_, '_>) -> DrawResult,
) -> Result<(), PlotError> {
    register();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    if ext != "svg" && ext != "png" {
        return Err(PlotError::Format {
            path: path.to_path_buf(),
            ext,
        });
    }
    if size.0 > MAX_SIDE || size.1 > MAX_SIDE {
        return Err(PlotError::TooLarge {
            path: path.to_path_buf(),
            w: size.0,
            h: size.1,
            hint,
        });
    }
    let draw_err = |e: String| PlotError::Draw {
        path: path.to_path_buf(),
        message: e,
    };
    let bytes = if ext == "svg" {
        let mut s = String::new();
        {
            let area = Canvas::Svg(SVGBackend::with_string(&mut s, size)).into_drawing_area();
            paint(&area)
                .and_then(|_| area.present())
                .map_err(|e| draw_err(e.to_string()))?;
        }
        s.into_bytes()
    } else {
        let mut buf = vec![0u8; size.0 as usize * size.1 as usize * 3];
        {
            let b = BitMapBackend::with_buffer_and_format(&mut buf, size)
                .map_err(|e| draw_err(e.to_string()))?;
            let area = Canvas::Png(b).into_drawing_area();
            paint(&area)
                .and_then(|_| area.present())
                .map_err(|e| draw_err(e.to_string()))?;
        }
        encode_png(&buf, size).map_err(draw_err)?
    };
    diagseq_core::write::write_atomic(path, &bytes).map_err(|e| PlotError::Io {
        path: path.to_path_buf(),
        message: match e {
            diagseq_core::Error::Io { error, .. } => error.to_string(),
            other => other.to_string(),
        },
    })
}

fn encode_png(rgb: &[u8], (w, h): (u32, u32)) -> Result<Vec<u8>, String> {
    use image::ImageEncoder;
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(rgb, w, h, image::ColorType::Rgb8)
        .map_err(|e| e.to_string())?;
    Ok(out)
}

/// Ten distinguishable colours (matplotlib's tab10), by index.
pub(crate) fn color(i: usize) -> RGBColor {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glyphs_advance_by_their_width_so_digits_are_evenly_spaced() {
        let f = font().expect("the compiled-in font parses");
        let (g, w) = layout(f, 14.0, "1010");
        // DejaVu Sans digits are tabular: every advance is the same.
        let steps: Vec<f32> = g
            .windows(2)
            .map(|p| p[1].position.x - p[0].position.x)
            .collect();
        assert!(
            steps.iter().all(|s| (s - steps[0]).abs() < 1e-3),
            "{steps:?}"
        );
        assert!((w - 4.0 * steps[0]).abs() < 1e-3);
        // And the point sits on the baseline: its outline is below the
        // digits' top and reaches the baseline.
        let (g, _) = layout(f, 14.0, "1.0");
        let b1 = f.outline_glyph(g[0].clone()).unwrap().px_bounds();
        let bp = f.outline_glyph(g[1].clone()).unwrap().px_bounds();
        assert!(
            bp.min.y > b1.min.y + 5.0 && (bp.max.y - b1.max.y).abs() <= 1.0,
            "{b1:?} {bp:?}"
        );
    }
}
