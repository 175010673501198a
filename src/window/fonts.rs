//! The window's fonts: the bundled DejaVu Sans of the print figures, so screen and print
//! draw the same glyphs.

/// DejaVu Sans as a fallback font: the default fonts lack the combining marks of the
/// chapter's notation (z̈, J̃c).
pub fn install_fonts(ctx: &egui::Context) {
    ctx.add_font(egui::epaint::text::FontInsert::new(
        "DejaVuSans",
        egui::FontData::from_static(suspension_print::figure::DEJAVU_SANS),
        vec![
            egui::epaint::text::InsertFontFamily {
                family: egui::FontFamily::Proportional,
                priority: egui::epaint::text::FontPriority::Highest,
            },
            egui::epaint::text::InsertFontFamily {
                family: egui::FontFamily::Monospace,
                priority: egui::epaint::text::FontPriority::Lowest,
            },
        ],
    ));
}
