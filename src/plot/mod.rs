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

/// The line colours of the figures (red, blue, green, purple, orange, teal), in order of use.
pub(crate) const COLORS: [plotters::style::RGBColor; 6] = [
    plotters::style::RGBColor(200, 30, 30),
    plotters::style::RGBColor(30, 90, 200),
    plotters::style::RGBColor(20, 150, 60),
    plotters::style::RGBColor(150, 60, 170),
    plotters::style::RGBColor(230, 130, 0),
    plotters::style::RGBColor(0, 150, 160),
];

/// Draws the legend of `chart` in the figures' one style (white box at 85 %, black border,
/// `font_size` px sans-serif) at `position`.
pub(crate) fn draw_legend<'a, DB, CT>(
    chart: &mut plotters::chart::ChartContext<'a, DB, CT>,
    position: plotters::chart::SeriesLabelPosition,
    font_size: u32,
) -> Result<(), plotters::drawing::DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: plotters::backend::DrawingBackend + 'a,
    CT: plotters::coord::CoordTranslate,
{
    use plotters::style::{Color, BLACK, WHITE};
    chart
        .configure_series_labels()
        .position(position)
        .label_font(("sans-serif", font_size))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
}

/// A plotting failure as the I/O error of the figure's path.
pub(crate) fn plot_err(path: &std::path::Path, e: impl std::fmt::Display) -> crate::error::Error {
    crate::error::Error::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(format!("plotting failed: {e}")),
    }
}
