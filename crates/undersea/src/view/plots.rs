//! The water column at a glance: the chlorophyll profile C(z) and the a, b,
//! K_d spectra at the surface, from the optics crate (the same model the
//! renderer's tables are built from), and the solved light field's E_u and
//! diffuse E_d over depth, drawn with egui's painter.

use undersea_scene::Scene;

/// A polyline plot of the series `(x, y)` pairs in a w × h box, with axis labels.
fn plot(ui: &mut egui::Ui, title: &str, x_label: &str, series: &[(&str, egui::Color32, Vec<[f64; 2]>)], invert_y: bool) {
    ui.label(title);
    let (rect, _) = ui.allocate_exact_size(egui::vec2(ui.available_width().min(300.0), 140.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    painter.rect_stroke(rect, 0.0, egui::Stroke::new(1.0, egui::Color32::GRAY), egui::StrokeKind::Inside);
    let all: Vec<[f64; 2]> = series.iter().flat_map(|s| s.2.iter().copied()).filter(|p| p[0].is_finite() && p[1].is_finite()).collect();
    if all.is_empty() {
        return;
    }
    let (x0, x1) = all.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p[0]), b.max(p[0])));
    let (y0, y1) = all.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p[1]), b.max(p[1])));
    let (y0, y1) = if y1 > y0 { (y0.min(0.0), y1) } else { (0.0, y0.max(1e-9)) };
    let to_screen = |p: [f64; 2]| {
        let u = ((p[0] - x0) / (x1 - x0).max(1e-12)) as f32;
        let v = ((p[1] - y0) / (y1 - y0)) as f32;
        let v = if invert_y { v } else { 1.0 - v };
        egui::pos2(rect.left() + u * rect.width(), rect.top() + v * rect.height())
    };
    for (name, colour, points) in series {
        let pts: Vec<egui::Pos2> = points.iter().map(|p| to_screen(*p)).collect();
        painter.add(egui::Shape::line(pts, egui::Stroke::new(1.5, *colour)));
        let _ = name;
    }
    let font = egui::FontId::monospace(10.0);
    painter.text(rect.left_bottom() + egui::vec2(2.0, -2.0), egui::Align2::LEFT_BOTTOM, format!("{x0:.0}"), font.clone(), egui::Color32::GRAY);
    painter.text(rect.right_bottom() + egui::vec2(-2.0, -2.0), egui::Align2::RIGHT_BOTTOM, format!("{x1:.0} {x_label}"), font.clone(), egui::Color32::GRAY);
    painter.text(rect.left_top() + egui::vec2(2.0, 2.0), egui::Align2::LEFT_TOP, format!("{:.3}", if invert_y { y0 } else { y1 }), font, egui::Color32::GRAY);
    ui.horizontal(|ui| {
        for (name, colour, _) in series {
            ui.colored_label(*colour, *name);
        }
    });
}

/// The two plots for the scene's `[water.optics]`; an invalid model shows its error.
pub fn water_column(ui: &mut egui::Ui, scene: &Scene) {
    let water = match scene.water.optics.water() {
        Ok(w) => w,
        Err(e) => {
            ui.colored_label(egui::Color32::RED, e.to_string());
            return;
        }
    };
    let depth: Vec<[f64; 2]> = (0..=60).map(|z| [z as f64, water.profile.concentration_mg_m3(z as f64)]).collect();
    // C(z) with depth down the plot's horizontal axis [m] and C up [mg/m³].
    plot(ui, "chlorophyll C(z) [mg/m³] over depth", "m", &[("C", egui::Color32::from_rgb(90, 200, 90), depth)], false);
    let zenith = scene.sun.zenith_deg;
    let mut a = Vec::new();
    let mut b = Vec::new();
    let mut kd = Vec::new();
    for l in (400..=700).step_by(10) {
        let l = l as f64;
        if let Ok(i) = water.iops(l, 0.0) {
            a.push([l, i.a_per_m()]);
            b.push([l, i.b_per_m()]);
            kd.push([l, i.kd_per_m(zenith)]);
        }
    }
    plot(ui, "surface a, b, K_d [1/m]", "nm", &[("a", egui::Color32::from_rgb(230, 120, 60), a), ("b", egui::Color32::from_rgb(80, 160, 255), b), ("K_d", egui::Color32::from_rgb(230, 230, 90), kd)], false);
}

/// The session's solved light field, live: per depth, the up-welling E_u and the diffuse E_d
/// relative to the optics tables' E_d = E₀ e^{−∫K_d} (the table's normalisation, ≈ the total
/// E_d), in a blue, a green and a red band. E_u / E_d is the irradiance reflectance R.
/// For the viewer's panel, with `session.light_field()`.
pub fn light_field_column(ui: &mut egui::Ui, table: &undersea_render::light_field::LightFieldTable) {
    let nb = table.band_count;
    if nb == 0 || table.depth_count == 0 {
        return;
    }
    let band = |nm: f64| (((nm - 400.0) / 300.0 * nb as f64) as usize).min(nb - 1);
    let colours = [(450.0, "450 nm", egui::Color32::from_rgb(80, 160, 255)), (550.0, "550 nm", egui::Color32::from_rgb(90, 200, 90)), (620.0, "620 nm", egui::Color32::from_rgb(230, 90, 60))];
    // k = 0: diffuse E_d, 1: E_u (each / E₀ e^{−∫K_d}).
    let series = |k: usize| -> Vec<(&str, egui::Color32, Vec<[f64; 2]>)> {
        let at = |b: usize| (0..table.depth_count).map(|t| [t as f64 * table.depth_step_m, table.irradiance[t * nb + b][k] as f64]).collect();
        colours.iter().map(|&(nm, name, c)| (name, c, at(band(nm)))).collect()
    };
    let (up, down) = (series(1), series(0));
    plot(ui, "light field: E_u / E_d (≈ R) over depth", "m", &up, false);
    plot(ui, "light field: diffuse / total E_d over depth", "m", &down, false);
}
