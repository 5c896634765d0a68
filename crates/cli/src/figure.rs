//! Text in the CLI's pictures (`regrasp show`, the plan strip): the embedded font, a plotters
//! backend that draws text with it, and small helpers that write labels onto an RGB canvas.
//!
//! The font is DejaVu Sans (`assets/fonts/DejaVuSans.ttf`, Bitstream Vera licence, beside it in
//! `LICENSE-DejaVu.txt`), compiled into the binary and rasterised by `ab_glyph`, so the pictures
//! need neither a system font nor Python. [`Canvas`] wraps plotters' bitmap backend and lays the
//! text out itself (advance widths, kerning, each glyph's bearing, anti-aliased coverage), so
//! that the charts' tick labels, axis titles and legends are drawn in that font too.

use std::sync::OnceLock;

use ab_glyph::{Font, FontRef, PxScale, ScaleFont};
use anyhow::{anyhow, Result};
use image::RgbImage;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind,
};

/// DejaVu Sans 2.37 (see `assets/fonts/README.md`).
const FONT_TTF: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

/// The family name of every text style here (the backend draws all text in the embedded font).
pub const FAMILY: &str = "sans-serif";

fn font() -> Result<&'static FontRef<'static>> {
    static FONT: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(FONT_TTF).ok())
        .as_ref()
        .ok_or_else(|| anyhow!("the embedded font (assets/fonts/DejaVuSans.ttf) cannot be read"))
}

/// The size `(width, height)` in pixels of `text` set in the embedded font `size_px` high.
///
/// # Errors
/// If the embedded font cannot be read (a corrupt build).
pub fn text_size(text: &str, size_px: f64) -> Result<(u32, u32)> {
    let font = font()?.as_scaled(PxScale::from(size_px as f32));
    let mut width = 0f32;
    let mut prev = None;
    for c in text.chars() {
        let id = font.glyph_id(c);
        if let Some(p) = prev {
            width += font.kern(p, id);
        }
        width += font.h_advance(id);
        prev = Some(id);
    }
    let height = font.ascent() - font.descent();
    Ok((width.ceil() as u32, height.ceil() as u32))
}

/// Rasterises `text` with its layout box's top-left corner at `(0, 0)`: calls `put(x, y, c)`
/// for every covered pixel, `c` the coverage in `(0, 1]`.
fn rasterise(text: &str, size_px: f64, mut put: impl FnMut(i32, i32, f32)) -> Result<()> {
    let font = font()?.as_scaled(PxScale::from(size_px as f32));
    let mut pen = 0f32;
    let mut prev = None;
    for c in text.chars() {
        let id = font.glyph_id(c);
        if let Some(p) = prev {
            pen += font.kern(p, id);
        }
        let glyph = id.with_scale_and_position(font.scale(), ab_glyph::point(pen, font.ascent()));
        if let Some(outline) = font.outline_glyph(glyph) {
            let min = outline.px_bounds().min;
            outline.draw(|x, y, c| {
                if c > 0.0 {
                    put(min.x as i32 + x as i32, min.y as i32 + y as i32, c.min(1.0));
                }
            });
        }
        pen += font.h_advance(id);
        prev = Some(id);
    }
    Ok(())
}

/// plotters' bitmap backend with the text drawn in the embedded font.
pub struct Canvas<'a> {
    inner: BitMapBackend<'a>,
}

impl<'a> Canvas<'a> {
    /// A backend drawing into `buf`, an RGB buffer of `size` pixels (what it holds stays).
    pub fn with_buffer(buf: &'a mut [u8], size: (u32, u32)) -> Self {
        Self {
            inner: BitMapBackend::with_buffer(buf, size),
        }
    }
}

type BackendResult<E> = std::result::Result<(), DrawingErrorKind<E>>;

fn font_error<E: std::error::Error + Send + Sync>(e: anyhow::Error) -> DrawingErrorKind<E> {
    DrawingErrorKind::FontError(e.into())
}

impl DrawingBackend for Canvas<'_> {
    type ErrorType = <BitMapBackend<'static> as DrawingBackend>::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }

    fn ensure_prepared(&mut self) -> BackendResult<Self::ErrorType> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> BackendResult<Self::ErrorType> {
        self.inner.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> BackendResult<Self::ErrorType> {
        self.inner.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> BackendResult<Self::ErrorType> {
        self.inner.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> BackendResult<Self::ErrorType> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> BackendResult<Self::ErrorType> {
        self.inner.draw_path(path, style)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> BackendResult<Self::ErrorType> {
        self.inner.fill_polygon(vert, style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> BackendResult<Self::ErrorType> {
        self.inner.blit_bitmap(pos, size, src)
    }

    fn estimate_text_size<TStyle: BackendTextStyle>(
        &self,
        text: &str,
        style: &TStyle,
    ) -> std::result::Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        text_size(text, style.size()).map_err(font_error)
    }

    fn draw_text<TStyle: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &TStyle,
        pos: BackendCoord,
    ) -> BackendResult<Self::ErrorType> {
        let colour = style.color();
        if colour.alpha == 0.0 {
            return Ok(());
        }
        let (tw, th) = text_size(text, style.size()).map_err(font_error)?;
        let (tw, th) = (tw as i32, th as i32);
        let anchor = style.anchor();
        let dx = match anchor.h_pos {
            HPos::Left => 0,
            HPos::Center => -tw / 2,
            HPos::Right => -tw,
        };
        let dy = match anchor.v_pos {
            VPos::Top => 0,
            VPos::Center => -th / 2,
            VPos::Bottom => -th,
        };
        let transform = style.transform();
        let (w, h) = self.get_size();
        let mut pixels = Vec::new();
        rasterise(text, style.size(), |x, y, c| {
            let (x, y) = transform.transform(x + dx, y + dy);
            pixels.push(((pos.0 + x, pos.1 + y), c));
        })
        .map_err(font_error)?;
        for ((x, y), c) in pixels {
            if x >= 0 && y >= 0 && x < w as i32 && y < h as i32 {
                self.inner.draw_pixel(
                    (x, y),
                    BackendColor {
                        alpha: colour.alpha * f64::from(c),
                        rgb: colour.rgb,
                    },
                )?;
            }
        }
        Ok(())
    }
}

/// A text style `size_px` high, in `colour` (drawn by [`Canvas`] in the embedded font).
pub fn style(size_px: u32, colour: RGBColor) -> TextStyle<'static> {
    (FAMILY, f64::from(size_px)).into_font().color(&colour)
}

/// Where a label's anchor point sits on the label.
#[derive(Clone, Copy, Debug)]
pub enum Anchor {
    /// The anchor is the label's top-left corner.
    TopLeft,
    /// The anchor is the middle of the label's top edge.
    TopCentre,
}

/// Writes `lines` onto `canvas`, one under the other (`line_px` apart), the first line's
/// anchor at `(x, y)` pixels.
///
/// # Errors
/// If the font is missing or the text cannot be drawn.
pub fn write_lines(
    canvas: &mut RgbImage,
    lines: &[(String, TextStyle<'_>)],
    (x, y): (i32, i32),
    line_px: i32,
    anchor: Anchor,
) -> Result<()> {
    let (w, h) = canvas.dimensions();
    let root = Canvas::with_buffer(canvas.as_mut(), (w, h)).into_drawing_area();
    let h_pos = match anchor {
        Anchor::TopLeft => HPos::Left,
        Anchor::TopCentre => HPos::Center,
    };
    for (k, (text, style)) in lines.iter().enumerate() {
        let style = style.pos(Pos::new(h_pos, VPos::Top));
        root.draw(&Text::new(
            text.as_str(),
            (x, y + k as i32 * line_px),
            style,
        ))
        .map_err(|e| anyhow!("text: {e}"))?;
    }
    root.present().map_err(|e| anyhow!("text: {e}"))?;
    Ok(())
}

/// Draws a `colour` frame `width_px` wide just outside the box `(x, y, w, h)` pixels (clipped
/// to the canvas).
pub fn outline(
    canvas: &mut RgbImage,
    (x, y, w, h): (i64, i64, i64, i64),
    width_px: i64,
    colour: [u8; 3],
) {
    let (cw, ch) = (i64::from(canvas.width()), i64::from(canvas.height()));
    for py in (y - width_px)..(y + h + width_px) {
        for px in (x - width_px)..(x + w + width_px) {
            let inside = px >= x && px < x + w && py >= y && py < y + h;
            if inside || px < 0 || py < 0 || px >= cw || py >= ch {
                continue;
            }
            canvas.put_pixel(px as u32, py as u32, image::Rgb(colour));
        }
    }
}

/// `m` metres in millimetres with a sign, one decimal, a zero (or −0.0) printed as `+0.0`.
pub fn signed_mm(m: f64) -> String {
    let v = m * 1e3;
    if v.abs() < 0.05 {
        "+0.0".into()
    } else {
        format!("{v:+.1}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_drawn_in_the_embedded_font() {
        let mut canvas = RgbImage::from_pixel(120, 30, image::Rgb([255, 255, 255]));
        write_lines(
            &mut canvas,
            &[("left pad".into(), style(16, BLACK))],
            (4, 4),
            18,
            Anchor::TopLeft,
        )
        .unwrap();
        let dark: Vec<(u32, u32)> = canvas
            .enumerate_pixels()
            .filter(|(_, _, p)| p.0[0] < 128)
            .map(|(x, y, _)| (x, y))
            .collect();
        assert!(dark.len() > 50, "{} dark pixels", dark.len());
        // Inside the layout box the text measures.
        let (tw, th) = text_size("left pad", 16.0).unwrap();
        assert!(dark
            .iter()
            .all(|&(x, y)| (4..4 + tw).contains(&x) && (4..4 + th).contains(&y)));
    }

    #[test]
    fn wider_text_measures_wider() {
        let (a, h) = text_size("ti", 15.0).unwrap();
        let (b, _) = text_size("detected impact", 15.0).unwrap();
        assert!(b > 4 * a && (14..=20).contains(&h), "{a} {b} {h}");
    }

    #[test]
    fn signed_mm_prints_zero_without_a_minus() {
        assert_eq!(signed_mm(-0.0), "+0.0");
        assert_eq!(signed_mm(-1e-9), "+0.0");
        assert_eq!(signed_mm(0.005), "+5.0");
        assert_eq!(signed_mm(-0.0025), "-2.5");
    }
}
