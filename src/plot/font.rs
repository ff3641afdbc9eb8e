//! The figures' one font, embedded in the binary (DejaVu Sans, cut down to the characters the
//! figures use; `assets/fonts/README.md` says how). The SVG names it, the PNG renderer loads it
//! from here, and the layout measures text with its glyph advances, so what is measured is what
//! is drawn on every machine.

use std::sync::OnceLock;

/// The family name the SVG files give (`font-family`).
pub(crate) const FAMILY: &str = "DejaVu Sans";

/// The TrueType file.
pub(crate) static TTF: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans-subset.ttf");

fn face() -> &'static ttf_parser::Face<'static> {
    static FACE: OnceLock<ttf_parser::Face<'static>> = OnceLock::new();
    FACE.get_or_init(|| ttf_parser::Face::parse(TTF, 0).expect("the embedded font parses"))
}

/// The advance width of `text` set at `size` (the SVG `font-size`), in the same units.
pub(crate) fn width(text: &str, size: f64) -> f64 {
    let f = face();
    let em = f64::from(f.units_per_em());
    let advance: u32 = text
        .chars()
        .map(|c| {
            // A no-break space is drawn as a space.
            let c = if c == '\u{a0}' { ' ' } else { c };
            let g = f.glyph_index(c).unwrap_or(ttf_parser::GlyphId(0));
            u32::from(f.glyph_hor_advance(g).unwrap_or(0))
        })
        .sum();
    f64::from(advance) * size / em
}

/// The longest prefix-by-words of `text` lines that fit in `max` at `size`: `text` wrapped at
/// spaces and line breaks (never at a no-break space, U+00A0).
pub(crate) fn wrap(text: &str, size: f64, max: f64) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    let words = text
        .split([' ', '\n', '\t', '\r'])
        .filter(|w| !w.is_empty());
    for word in words {
        let candidate = if line.is_empty() {
            word.to_string()
        } else {
            format!("{line} {word}")
        };
        if width(&candidate, size) > max && !line.is_empty() {
            lines.push(std::mem::replace(&mut line, word.to_string()));
        } else {
            line = candidate;
        }
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn widths_grow_with_text_and_size() {
        assert!(width("WW", 10.0) > width("ii", 10.0));
        assert!((width("abc", 20.0) - 2.0 * width("abc", 10.0)).abs() < 1e-9);
        // Every character the figures use is in the subset (no .notdef boxes).
        for c in "Δβ−·≤≥×–’■▲●→≈ (m/s)₀".chars() {
            assert!(face().glyph_index(c).is_some(), "{c} is in the font");
        }
    }

    #[test]
    fn wrap_keeps_lines_within_the_width() {
        let text = "the quick brown fox jumps over the lazy dog again and again";
        let lines = wrap(text, 10.0, 80.0);
        assert!(lines.len() > 1);
        assert!(lines.iter().all(|l| width(l, 10.0) <= 80.0));
        assert_eq!(lines.join(" "), text);
        // A no-break space holds its words together and measures as a space.
        let held = wrap("enforces H1@0.25 (q_t\u{a0}=\u{a0}3.00).", 10.0, 60.0);
        assert!(
            held.iter().any(|l| l.contains("(q_t\u{a0}=\u{a0}3.00).")),
            "{held:?}"
        );
        assert_eq!(width("a\u{a0}b", 10.0), width("a b", 10.0));
    }
}
