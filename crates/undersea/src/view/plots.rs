//! The water-column plots of `undersea_world::viewer::plots`, drawn with egui's painter.

use undersea_scene::Scene;
use undersea_world::viewer::plots::{self, Plot};

/// A polyline plot in a 300 × 140 box, with its axis range and legend.
fn draw(ui: &mut egui::Ui, plot: &Plot) {
    ui.label(plot.title);
    let (rect, _) = ui.allocate_exact_size(egui::vec2(ui.available_width().min(300.0), 140.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    painter.rect_stroke(rect, 0.0, egui::Stroke::new(1.0, egui::Color32::GRAY), egui::StrokeKind::Inside);
    let all: Vec<[f64; 2]> = plot.series.iter().flat_map(|s| s.points.iter().copied()).filter(|p| p[0].is_finite() && p[1].is_finite()).collect();
    if all.is_empty() {
        return;
    }
    let (x0, x1) = all.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p[0]), b.max(p[0])));
    let (y0, y1) = all.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p[1]), b.max(p[1])));
    let (y0, y1) = if y1 > y0 { (y0.min(0.0), y1) } else { (0.0, y0.max(1e-9)) };
    let to_screen = |p: [f64; 2]| {
        let u = ((p[0] - x0) / (x1 - x0).max(1e-12)) as f32;
        let v = 1.0 - ((p[1] - y0) / (y1 - y0)) as f32;
        egui::pos2(rect.left() + u * rect.width(), rect.top() + v * rect.height())
    };
    let colour = |c: [u8; 3]| egui::Color32::from_rgb(c[0], c[1], c[2]);
    for s in &plot.series {
        painter.add(egui::Shape::line(s.points.iter().map(|p| to_screen(*p)).collect(), egui::Stroke::new(1.5, colour(s.rgb))));
    }
    let font = egui::FontId::monospace(10.0);
    painter.text(rect.left_bottom() + egui::vec2(2.0, -2.0), egui::Align2::LEFT_BOTTOM, format!("{x0:.0}"), font.clone(), egui::Color32::GRAY);
    painter.text(rect.right_bottom() + egui::vec2(-2.0, -2.0), egui::Align2::RIGHT_BOTTOM, format!("{x1:.0} {}", plot.x_label), font.clone(), egui::Color32::GRAY);
    painter.text(rect.left_top() + egui::vec2(2.0, 2.0), egui::Align2::LEFT_TOP, format!("{y1:.3}"), font, egui::Color32::GRAY);
    ui.horizontal(|ui| {
        for s in &plot.series {
            ui.colored_label(colour(s.rgb), s.name);
        }
    });
}

/// The plots of the scene's `[water.optics]`; an invalid model shows its error.
pub fn water_column(ui: &mut egui::Ui, scene: &Scene) {
    match plots::water_column(scene) {
        Ok(ps) => ps.iter().for_each(|p| draw(ui, p)),
        Err(e) => {
            ui.colored_label(egui::Color32::RED, e);
        }
    }
}

/// The session's solved light field, live (`session.light_field()`).
pub fn light_field_column(ui: &mut egui::Ui, table: &undersea_render::light_field::LightFieldTable) {
    for p in plots::light_field(&table.irradiance, table.band_count, table.depth_count, table.depth_step_m) {
        draw(ui, &p);
    }
}
