//! A small, dependency-light figure renderer for `undersea optics --plot`:
//! lines, axes with ticks and labels (8×8 bitmap font, scaled), legends.

use image::{Rgb, RgbImage};
use undersea_optics::Case1Water;

use crate::optics_cmd::{LightFieldReport, OpticsReport};

const WHITE: Rgb<u8> = Rgb([255, 255, 255]);
const BLACK: Rgb<u8> = Rgb([20, 20, 20]);
const GREY: Rgb<u8> = Rgb([215, 215, 215]);
const BLUE: Rgb<u8> = Rgb([31, 119, 180]);
const ORANGE: Rgb<u8> = Rgb([230, 120, 20]);
const GREEN: Rgb<u8> = Rgb([30, 150, 60]);
const RED: Rgb<u8> = Rgb([200, 40, 40]);

/// An image with drawing primitives.
pub struct Canvas {
    pub img: RgbImage,
}

impl Canvas {
    pub fn new(w: u32, h: u32) -> Self {
        Self { img: RgbImage::from_pixel(w, h, WHITE) }
    }

    fn put(&mut self, x: i64, y: i64, c: Rgb<u8>) {
        if x >= 0 && y >= 0 && (x as u32) < self.img.width() && (y as u32) < self.img.height() {
            self.img.put_pixel(x as u32, y as u32, c);
        }
    }

    /// A line of the given width (pixels), by stepping along its longer axis.
    pub fn line(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, c: Rgb<u8>, width: i64) {
        if !(x0.is_finite() && y0.is_finite() && x1.is_finite() && y1.is_finite()) {
            return;
        }
        let n = ((x1 - x0).abs().max((y1 - y0).abs()).ceil() as i64).clamp(1, 100_000);
        for i in 0..=n {
            let t = i as f64 / n as f64;
            let (x, y) = ((x0 + t * (x1 - x0)).round() as i64, (y0 + t * (y1 - y0)).round() as i64);
            for dx in 0..width {
                for dy in 0..width {
                    self.put(x + dx - width / 2, y + dy - width / 2, c);
                }
            }
        }
    }

    /// Text with its top-left corner at (x, y); `scale` multiplies the 8×8 glyphs.
    pub fn text(&mut self, x: i64, y: i64, s: &str, c: Rgb<u8>, scale: i64) {
        self.glyphs(s, c, scale, |u, v| (x + u, y + v));
    }

    /// Text rotated 90° counter-clockwise, reading bottom to top, starting at (x, y).
    pub fn text_up(&mut self, x: i64, y: i64, s: &str, c: Rgb<u8>, scale: i64) {
        self.glyphs(s, c, scale, |u, v| (x + v, y - u));
    }

    /// Draws the 8×8 glyphs of `s`; `place` maps (along-text, across-text) pixel
    /// offsets to image coordinates.
    fn glyphs(&mut self, s: &str, c: Rgb<u8>, scale: i64, place: impl Fn(i64, i64) -> (i64, i64)) {
        use font8x8::UnicodeFonts;
        for (k, ch) in s.chars().enumerate() {
            let glyph = font8x8::BASIC_FONTS.get(ch).unwrap_or([0; 8]);
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..8 {
                    if bits & (1 << col) != 0 {
                        for sx in 0..scale {
                            for sy in 0..scale {
                                let (px, py) = place((k as i64 * 8 + col) * scale + sx, row as i64 * scale + sy);
                                self.put(px, py, c);
                            }
                        }
                    }
                }
            }
        }
    }
}

/// Pixel width of `s` at `scale`.
fn text_width(s: &str, scale: i64) -> i64 {
    s.chars().count() as i64 * 8 * scale
}

/// A plotting frame: a pixel rectangle and the data ranges it shows.
struct Panel {
    left: f64,
    top: f64,
    width: f64,
    height: f64,
    x_range: (f64, f64),
    y_range: (f64, f64),
    log_y: bool,
    /// y grows downward in data (depth axes).
    y_down: bool,
}

impl Panel {
    fn px(&self, x: f64) -> f64 {
        self.left + (x - self.x_range.0) / (self.x_range.1 - self.x_range.0) * self.width
    }
    fn py(&self, y: f64) -> f64 {
        let (lo, hi, v) = if self.log_y {
            (self.y_range.0.log10(), self.y_range.1.log10(), y.max(1e-30).log10())
        } else {
            (self.y_range.0, self.y_range.1, y)
        };
        let t = (v - lo) / (hi - lo);
        if self.y_down { self.top + t * self.height } else { self.top + (1.0 - t) * self.height }
    }

    fn frame(&self, cv: &mut Canvas, x_ticks: &[f64], y_ticks: &[f64], x_label: &str, y_label: &str, title: &str) {
        for &t in x_ticks {
            let x = self.px(t);
            cv.line(x, self.top, x, self.top + self.height, GREY, 1);
            let s = fmt_tick(t);
            cv.text(x as i64 - text_width(&s, 2) / 2, (self.top + self.height) as i64 + 8, &s, BLACK, 2);
        }
        for &t in y_ticks {
            let y = self.py(t);
            cv.line(self.left, y, self.left + self.width, y, GREY, 1);
            let s = fmt_tick(t);
            cv.text(self.left as i64 - text_width(&s, 2) - 8, y as i64 - 8, &s, BLACK, 2);
        }
        let (l, t, r, b) = (self.left, self.top, self.left + self.width, self.top + self.height);
        for (x0, y0, x1, y1) in [(l, t, r, t), (r, t, r, b), (r, b, l, b), (l, b, l, t)] {
            cv.line(x0, y0, x1, y1, BLACK, 2);
        }
        cv.text((l + self.width / 2.0) as i64 - text_width(x_label, 2) / 2, b as i64 + 34, x_label, BLACK, 2);
        cv.text_up(l as i64 - 100, (t + self.height / 2.0) as i64 + text_width(y_label, 2) / 2, y_label, BLACK, 2);
        cv.text(l as i64, t as i64 - 28, title, BLACK, 2);
    }

    fn series(&self, cv: &mut Canvas, xs: &[f64], ys: &[f64], c: Rgb<u8>) {
        for k in 1..xs.len().min(ys.len()) {
            cv.line(self.px(xs[k - 1]), self.py(ys[k - 1]), self.px(xs[k]), self.py(ys[k]), c, 3);
        }
        if xs.len() == 1 {
            let (x, y) = (self.px(xs[0]), self.py(ys[0]));
            cv.line(x - 4.0, y, x + 4.0, y, c, 5);
        }
    }
}

fn fmt_tick(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 100.0 || (v.fract() == 0.0 && v.abs() >= 1.0) {
        format!("{v:.0}")
    } else if v.abs() >= 0.1 {
        format!("{v:.1}")
    } else {
        let d = (-v.abs().log10().floor()) as usize;
        format!("{v:.d$}")
    }
}

/// "Nice" linear ticks covering [lo, hi].
fn linear_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    let span = (hi - lo).max(1e-12);
    let raw = span / target as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * mag).find(|s| *s >= raw).unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() * step;
    (0..=target * 3).map(|i| first + step * i as f64).take_while(|v| *v <= hi + 1e-9 * span).collect()
}

/// Decade ticks (and 2, 5 between them when few decades) covering [lo, hi].
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let (a, b) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let mults: &[f64] = if b - a <= 3 { &[1.0, 2.0, 5.0] } else { &[1.0] };
    let mut v = Vec::new();
    for e in a..=b {
        for m in mults {
            let t = m * 10f64.powi(e);
            if t >= lo * 0.999 && t <= hi * 1.001 {
                v.push(t);
            }
        }
    }
    v
}

/// Two panels: a, b, K_d [1/m] vs wavelength (log y), and C(z) vs depth.
pub fn optics_figure(r: &OpticsReport, water: &Case1Water) -> RgbImage {
    let mut cv = Canvas::new(1400, 620);
    let title = match &r.preset {
        Some(p) => format!("Case-1 water, preset {p}, {} phytoplankton", r.phytoplankton),
        None => format!("Case-1 water, {} phytoplankton", r.phytoplankton),
    };
    cv.text(40, 14, &title, BLACK, 2);

    // Left: spectra.
    let all: Vec<f64> = r.a.iter().chain(&r.b).chain(&r.kd).copied().filter(|v| *v > 0.0).collect();
    let ymin = all.iter().copied().fold(f64::INFINITY, f64::min).max(1e-4);
    let ymax = all.iter().copied().fold(0.0, f64::max).max(ymin * 10.0);
    let y_range = (10f64.powf(ymin.log10().floor()), 10f64.powf(ymax.log10().ceil()));
    let (x0, x1) = match (r.wavelength_nm.first(), r.wavelength_nm.last()) {
        (Some(&a), Some(&b)) if b > a => (a, b),
        (Some(&a), _) => (a - 10.0, a + 10.0),
        _ => (400.0, 700.0),
    };
    let spec = Panel { left: 140.0, top: 90.0, width: 620.0, height: 430.0, x_range: (x0, x1), y_range, log_y: true, y_down: false };
    spec.frame(
        &mut cv,
        &linear_ticks(x0, x1, 6),
        &log_ticks(y_range.0, y_range.1),
        "wavelength [nm]",
        "coefficient [1/m]",
        &format!("at depth {} m, C = {:.3} mg/m^3", r.depth_m, r.chl_mg_m3),
    );
    spec.series(&mut cv, &r.wavelength_nm, &r.a, BLUE);
    spec.series(&mut cv, &r.wavelength_nm, &r.b, ORANGE);
    spec.series(&mut cv, &r.wavelength_nm, &r.kd, GREEN);
    for (k, (name, c)) in [("a  absorption", BLUE), ("b  scattering", ORANGE), ("Kd diffuse atten.", GREEN)].iter().enumerate() {
        let y = 100.0 + 22.0 * k as f64;
        cv.line(spec.left + 16.0, y + 7.0, spec.left + 46.0, y + 7.0, *c, 3);
        cv.text(spec.left as i64 + 54, y as i64, name, BLACK, 2);
    }

    // Right: chlorophyll profile, depth down.
    let p = &water.profile;
    let z_max = [60.0, p.peak_depth_m() + 4.0 * p.peak_width_m(), r.depth_m * 1.25].into_iter().fold(0.0, f64::max).min(11000.0);
    let zs: Vec<f64> = (0..=400).map(|i| z_max * i as f64 / 400.0).collect();
    let cs: Vec<f64> = zs.iter().map(|&z| p.concentration_mg_m3(z)).collect();
    let c_hi = cs.iter().copied().fold(0.0, f64::max).max(1e-3) * 1.15;
    let prof = Panel { left: 980.0, top: 90.0, width: 380.0, height: 430.0, x_range: (0.0, c_hi), y_range: (0.0, z_max), log_y: false, y_down: true };
    prof.frame(&mut cv, &linear_ticks(0.0, c_hi, 4), &linear_ticks(0.0, z_max, 6), "C [mg/m^3]", "depth [m]", "chlorophyll C(z)");
    prof.series(&mut cv, &cs, &zs, GREEN);
    let yd = prof.py(r.depth_m);
    let mut x = prof.left;
    while x < prof.left + prof.width {
        cv.line(x, yd, (x + 8.0).min(prof.left + prof.width), yd, RED, 2);
        x += 16.0;
    }
    cv.text(prof.left as i64 + 8, yd as i64 - 20, &format!("z = {} m", r.depth_m), RED, 2);
    cv.img
}

/// Colours of successive depths in the light-field figure.
const DEPTH_COLOURS: [Rgb<u8>; 8] = [
    Rgb([230, 120, 20]),
    Rgb([30, 150, 60]),
    Rgb([31, 119, 180]),
    Rgb([120, 60, 170]),
    Rgb([20, 20, 20]),
    Rgb([200, 40, 40]),
    Rgb([140, 100, 40]),
    Rgb([0, 160, 170]),
];

/// A dashed line.
fn dashed(cv: &mut Canvas, x0: f64, y0: f64, x1: f64, y1: f64, c: Rgb<u8>) {
    let len = ((x1 - x0).powi(2) + (y1 - y0).powi(2)).sqrt().max(1e-9);
    let mut s = 0.0;
    while s < len {
        let e = (s + 8.0).min(len);
        cv.line(x0 + (x1 - x0) * s / len, y0 + (y1 - y0) * s / len, x0 + (x1 - x0) * e / len, y0 + (y1 - y0) * e / len, c, 2);
        s += 16.0;
    }
}

/// Decade range covering the positive finite values.
fn decades(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.filter(|v| v.is_finite() && *v > 0.0).fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    if hi <= 0.0 || !hi.is_finite() {
        return (1e-3, 1.0);
    }
    (10f64.powf(lo.log10().floor()), 10f64.powf(hi.log10().ceil()).max(10f64.powf(lo.log10().floor() + 1.0)))
}

/// `undersea optics --light-field --plot`: left, the broadband diffuse radiance in the sun's
/// plane / E_d at each listed depth against the viewing zenith angle; right, E_d, E_u, E_o
/// (log) and K_d against depth.
pub fn light_field_figure(r: &LightFieldReport) -> RgbImage {
    let mut cv = Canvas::new(1500, 760);
    let water = match &r.preset {
        Some(p) => format!("preset {p}"),
        None => format!("Case-1, C = {} mg/m^3", r.chl_surface_mg_m3),
    };
    let bottom = match r.floor_depth_m {
        Some(m) => format!("floor at {m} m"),
        None => "deep water".into(),
    };
    cv.text(40, 14, &format!("Light field: {water}, sun zenith {} deg, flat sea, {bottom} (photopic)", r.sun_zenith_deg), BLACK, 2);

    // Left: the sun's plane.
    let p = &r.plot;
    // The axis from the smallest positive value at 15-degree steps' resolution up (ringing dips are clipped).
    let y_range = decades(p.sun_plane_per_ed.iter().flatten().copied());
    let left = Panel { left: 140.0, top: 90.0, width: 640.0, height: 560.0, x_range: (-180.0, 180.0), y_range, log_y: true, y_down: false };
    left.frame(
        &mut cv,
        &[-180.0, -135.0, -90.0, -45.0, 0.0, 45.0, 90.0, 135.0, 180.0],
        &log_ticks(y_range.0, y_range.1),
        "viewing zenith angle [deg] (0 up, + toward sun)",
        "L / E_d [1/sr]",
        "diffuse radiance in the sun's plane",
    );
    // The refracted sun and the Snell cone's edges, dashed.
    let sun_x = left.px(r.sun_zenith_water_deg);
    dashed(&mut cv, sun_x, left.top, sun_x, left.top + left.height, RED);
    cv.text(sun_x as i64 + 6, left.top as i64 + left.height as i64 - 22, "sun", RED, 2);
    for edge in [-r.snell_window_deg, r.snell_window_deg] {
        let x = left.px(edge);
        dashed(&mut cv, x, left.top, x, left.top + left.height, GREY);
    }
    for (i, d) in r.depths.iter().enumerate() {
        let c = DEPTH_COLOURS[i % DEPTH_COLOURS.len()];
        // The truncated Fourier series can dip below the axis (or below zero): drawn at its bottom.
        let ys: Vec<f64> = p.sun_plane_per_ed[i].iter().map(|v| v.max(y_range.0)).collect();
        left.series(&mut cv, &p.view_zenith_deg, &ys, c);
        let y = left.top + 10.0 + 22.0 * i as f64;
        cv.line(left.left + 16.0, y + 7.0, left.left + 46.0, y + 7.0, c, 3);
        cv.text(left.left as i64 + 54, y as i64, &format!("{} m", d.depth_m), BLACK, 2);
    }

    // Right, top: irradiances against depth (depth along x).
    let z_max = p.depth_m.last().copied().unwrap_or(1.0).max(1e-3);
    // Relative to E_d just below the surface (the table prints lux).
    let e0 = p.ed.first().copied().filter(|e| *e > 0.0).unwrap_or(1.0);
    let rel = |v: &[f64]| -> Vec<f64> { v.iter().map(|e| e / e0).collect() };
    let (ed, eu, eo) = (rel(&p.ed), rel(&p.eu), rel(&p.eo));
    let e_range = decades(ed.iter().chain(&eu).chain(&eo).copied());
    let top = Panel { left: 1040.0, top: 90.0, width: 420.0, height: 300.0, x_range: (0.0, z_max), y_range: e_range, log_y: true, y_down: false };
    top.frame(&mut cv, &linear_ticks(0.0, z_max, 5), &log_ticks(e_range.0, e_range.1), "", "E / E_d(0)", &format!("E_d(0) = {e0:.3e} lux"));
    top.series(&mut cv, &p.depth_m, &ed, BLUE);
    top.series(&mut cv, &p.depth_m, &eo, GREEN);
    top.series(&mut cv, &p.depth_m, &eu, ORANGE);
    for (k, (name, c)) in [("E_d", BLUE), ("E_o", GREEN), ("E_u", ORANGE)].iter().enumerate() {
        let x = top.left + top.width - 110.0;
        let y = top.top + 10.0 + 22.0 * k as f64;
        cv.line(x, y + 7.0, x + 30.0, y + 7.0, *c, 3);
        cv.text(x as i64 + 38, y as i64, name, BLACK, 2);
    }
    // Right, bottom: K_d, the solver's and the optics tables'.
    let kd_hi = p.kd.iter().chain(&p.kd_tables).copied().filter(|v| v.is_finite()).fold(0.0, f64::max).max(1e-3) * 1.15;
    let kd_lo = p.kd.iter().chain(&p.kd_tables).copied().filter(|v| v.is_finite()).fold(f64::INFINITY, f64::min).min(kd_hi / 1.15) * 0.85;
    let kd_lo = (kd_lo - 0.25 * (kd_hi - kd_lo)).max(0.0);
    let bot = Panel { left: 1040.0, top: 450.0, width: 420.0, height: 200.0, x_range: (0.0, z_max), y_range: (kd_lo, kd_hi), log_y: false, y_down: false };
    bot.frame(&mut cv, &linear_ticks(0.0, z_max, 5), &linear_ticks(kd_lo, kd_hi, 4), "depth [m]", "K_d [1/m]", "");
    bot.series(&mut cv, &p.depth_m, &p.kd_tables, GREY);
    bot.series(&mut cv, &p.depth_m, &p.kd, BLUE);
    for (k, (name, c)) in [("K_d solver", BLUE), ("K_d tables", GREY)].iter().enumerate() {
        let x = bot.left + bot.width - 200.0;
        let y = bot.top + 8.0 + 22.0 * k as f64;
        cv.line(x, y + 7.0, x + 30.0, y + 7.0, *c, 3);
        cv.text(x as i64 + 38, y as i64, name, BLACK, 2);
    }
    // The listed depths, marked on both depth axes in their colours.
    for (i, d) in r.depths.iter().enumerate() {
        let c = DEPTH_COLOURS[i % DEPTH_COLOURS.len()];
        for panel in [&top, &bot] {
            let x = panel.px(d.depth_m);
            cv.line(x, panel.top + panel.height - 10.0, x, panel.top + panel.height, c, 3);
        }
    }
    cv.img
}

/// Height map (dark blue → white, scaled to ±max|h|) beside the foam mask
/// (J < 0 white, otherwise grey by J), one pixel per grid point.
pub fn ocean_preview(f: &undersea_ocean::PatchFields) -> RgbImage {
    let n = f.n as u32;
    let gap = 8;
    let mut img = RgbImage::from_pixel(2 * n + gap, n, WHITE);
    let hmax = f.height_m.iter().fold(1e-6f32, |m, h| m.max(h.abs()));
    for z in 0..n {
        for x in 0..n {
            let i = (z * n + x) as usize;
            let t = 0.5 + 0.5 * f.height_m[i] / hmax;
            let c = [10.0 + 245.0 * t * t, 40.0 + 215.0 * t, 90.0 + 165.0 * t.sqrt()];
            img.put_pixel(x, z, Rgb(c.map(|v| v.clamp(0.0, 255.0) as u8)));
            let j = f.jacobian[i];
            let g = if j < 0.0 { 255 } else { (40.0 + 120.0 * (1.0 - j).clamp(0.0, 1.0)) as u8 };
            img.put_pixel(n + gap + x, z, Rgb([g, g, g]));
        }
    }
    img
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_cover_their_ranges() {
        assert_eq!(linear_ticks(400.0, 700.0, 6), vec![400.0, 450.0, 500.0, 550.0, 600.0, 650.0, 700.0]);
        assert_eq!(log_ticks(0.001, 1.0), vec![0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0]);
        assert_eq!(fmt_tick(0.005), "0.005");
        assert_eq!(fmt_tick(50.0), "50");
    }
}
