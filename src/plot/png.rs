//! PNG output: the SVG rendered by resvg with only the embedded font, so that a PNG is the same
//! on every machine (no system fonts are looked up).

use std::sync::Arc;

use resvg::{tiny_skia, usvg};

use super::font;
use crate::error::{Error, Result};

/// PNG pixels per drawing unit: a one-column figure (2400 units) is 1200 pixels wide.
pub(crate) const PIXELS_PER_UNIT: f32 = 0.5;

/// Renders `svg` (as the figures write it) to PNG bytes at [`PIXELS_PER_UNIT`].
pub(crate) fn render(svg: &str) -> Result<Vec<u8>> {
    let mut db = usvg::fontdb::Database::new();
    db.load_font_data(font::TTF.to_vec());
    let opt = usvg::Options {
        font_family: font::FAMILY.to_string(),
        fontdb: Arc::new(db),
        ..usvg::Options::default()
    };
    let bad = |m: String| Error::Render(format!("rendering a figure as PNG failed: {m}"));
    let tree = usvg::Tree::from_str(svg, &opt).map_err(|e| bad(e.to_string()))?;
    // The SVG's display size is its print size (see `layout::render`); the pixels follow its
    // drawing units, as its `viewBox` gives them.
    let units = svg
        .split("viewBox=\"")
        .nth(1)
        .and_then(|v| v.split_whitespace().nth(2))
        .and_then(|w| w.parse::<f32>().ok())
        .ok_or_else(|| bad("the figure has no viewBox".to_string()))?;
    let size = tree.size();
    let scale = units * PIXELS_PER_UNIT / size.width();
    let (w, h) = (
        (size.width() * scale).ceil() as u32,
        (size.height() * scale).ceil() as u32,
    );
    let mut pixmap =
        tiny_skia::Pixmap::new(w, h).ok_or_else(|| bad(format!("empty canvas {w}×{h}")))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(scale, scale),
        &mut pixmap.as_mut(),
    );
    pixmap.encode_png().map_err(|e| bad(e.to_string()))
}
