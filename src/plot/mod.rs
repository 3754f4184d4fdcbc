//! Figures (PNG and SVG) with plotters and an embedded font.
//!
//! plotters is built without system fonts (`ab_glyph`), so a font must be registered once
//! before any text is drawn: call [`register_fonts`] at the start of every plotting function.

pub mod catalog;
pub mod faces;
pub mod histogram;
pub mod lattice;
pub mod nz;
pub mod xi;

use std::sync::Once;

static FONTS: Once = Once::new();

/// Registers the embedded DejaVu Sans font as plotters' "sans-serif" family (idempotent).
pub fn register_fonts() {
    FONTS.call_once(|| {
        use plotters::style::{register_font, FontStyle};
        // Registration only fails for an unparsable font; the bundled one parses.
        let _ = register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
        let _ = register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
        let _ = register_font("sans-serif", FontStyle::Italic, dejavu::sans::oblique());
    });
}
