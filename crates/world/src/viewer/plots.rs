//! The water column at a glance, as data for the viewers' plots: the
//! chlorophyll profile C(z) and the a, b, K_d spectra at the surface from the
//! optics crate (the model the renderer's tables are built from), and the
//! solved light field's E_u and diffuse E_d over depth. The native viewer draws
//! them with egui, the web page on 2-D canvases ([`Plot::to_json`]).

use undersea_scene::Scene;

/// One line of a plot: its legend, colour (sRGB) and (x, y) points.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub name: &'static str,
    pub rgb: [u8; 3],
    pub points: Vec<[f64; 2]>,
}

/// A plot: title, the unit of its horizontal axis, its lines.
#[derive(Debug, Clone, PartialEq)]
pub struct Plot {
    pub title: &'static str,
    pub x_label: &'static str,
    pub series: Vec<Series>,
}

const BLUE: [u8; 3] = [80, 160, 255];
const GREEN: [u8; 3] = [90, 200, 90];
const RED: [u8; 3] = [230, 90, 60];

impl Plot {
    /// `{"title": …, "x_label": …, "series": [{"name", "rgb", "points": [[x, y], …]}]}`
    /// (a non-finite value is `null`).
    pub fn to_json(&self) -> String {
        let num = |v: f64| if v.is_finite() { format!("{v}") } else { "null".into() };
        let series: Vec<String> = self
            .series
            .iter()
            .map(|s| {
                let pts: Vec<String> = s.points.iter().map(|p| format!("[{},{}]", num(p[0]), num(p[1]))).collect();
                format!("{{\"name\":{:?},\"rgb\":[{},{},{}],\"points\":[{}]}}", s.name, s.rgb[0], s.rgb[1], s.rgb[2], pts.join(","))
            })
            .collect();
        format!("{{\"title\":{:?},\"x_label\":{:?},\"series\":[{}]}}", self.title, self.x_label, series.join(","))
    }
}

/// The scene's `[water.optics]`: C(z) over the top 60 m, and a, b, K_d (sun at
/// the scene's zenith) at the surface over 400–700 nm; the model's error message if it is invalid.
pub fn water_column(scene: &Scene) -> Result<Vec<Plot>, String> {
    let water = scene.water.optics.water().map_err(|e| e.to_string())?;
    let depth: Vec<[f64; 2]> = (0..=60).map(|z| [z as f64, water.profile.concentration_mg_m3(z as f64)]).collect();
    let zenith = scene.sun.zenith_deg;
    let (mut a, mut b, mut kd) = (Vec::new(), Vec::new(), Vec::new());
    for l in (400..=700).step_by(10) {
        let l = l as f64;
        if let Ok(i) = water.iops(l, 0.0) {
            a.push([l, i.a_per_m()]);
            b.push([l, i.b_per_m()]);
            kd.push([l, i.kd_per_m(zenith)]);
        }
    }
    Ok(vec![
        Plot { title: "chlorophyll C(z) [mg/m³] over depth", x_label: "m", series: vec![Series { name: "C", rgb: GREEN, points: depth }] },
        Plot {
            title: "surface a, b, K_d [1/m]",
            x_label: "nm",
            series: vec![Series { name: "a", rgb: [230, 120, 60], points: a }, Series { name: "b", rgb: BLUE, points: b }, Series { name: "K_d", rgb: [230, 230, 90], points: kd }],
        },
    ])
}

/// A solved light field (`irradiance[t * band_count + b]` = [diffuse E_d, E_u, …] relative
/// to the optics tables' E_d = E₀ e^{−∫K_d}, at depth t · `depth_step_m`): per depth, E_u / E_d
/// (≈ the irradiance reflectance R) and the diffuse share of E_d, in a blue, a green and a red band.
pub fn light_field(irradiance: &[[f32; 4]], band_count: usize, depth_count: usize, depth_step_m: f64) -> Vec<Plot> {
    if band_count == 0 || depth_count == 0 || irradiance.len() < band_count * depth_count {
        return Vec::new();
    }
    let band = |nm: f64| (((nm - 400.0) / 300.0 * band_count as f64) as usize).min(band_count - 1);
    let lines = [(450.0, "450 nm", BLUE), (550.0, "550 nm", GREEN), (620.0, "620 nm", RED)];
    // k = 0: diffuse E_d, 1: E_u.
    let series = |k: usize| -> Vec<Series> {
        lines.iter().map(|&(nm, name, rgb)| Series { name, rgb, points: (0..depth_count).map(|t| [t as f64 * depth_step_m, irradiance[t * band_count + band(nm)][k] as f64]).collect() }).collect()
    };
    vec![
        Plot { title: "light field: E_u / E_d (≈ R) over depth", x_label: "m", series: series(1) },
        Plot { title: "light field: diffuse / total E_d over depth", x_label: "m", series: series(0) },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn more_chlorophyll_raises_absorption_and_kd_in_the_blue() {
        let clear = water_column(&Scene::default().with_sets(&["water.optics.chl_mg_m3=0.05".into()]).unwrap()).unwrap();
        let green = water_column(&Scene::default().with_sets(&["water.optics.chl_mg_m3=5".into()]).unwrap()).unwrap();
        let at = |p: &[Plot], s: usize, nm: f64| p[1].series[s].points.iter().find(|q| q[0] == nm).unwrap()[1];
        for s in [0, 2] {
            assert!(at(&green, s, 440.0) > 3.0 * at(&clear, s, 440.0), "series {s} at 440 nm");
        }
        // Pure water dominates the red: chlorophyll changes a at 700 nm by little.
        assert!(at(&green, 0, 700.0) < 1.5 * at(&clear, 0, 700.0));
        // A uniform profile is flat.
        let c = &clear[0].series[0].points;
        assert!(c.iter().all(|p| (p[1] - 0.05).abs() < 1e-9), "{c:?}");
    }

    #[test]
    fn light_field_plots_pick_the_bands_and_json_is_well_formed() {
        let (nb, nd) = (16, 3);
        let irr: Vec<[f32; 4]> = (0..nb * nd).map(|i| [(i % nb) as f32, (i / nb) as f32, 0.0, 0.0]).collect();
        let p = light_field(&irr, nb, nd, 2.0);
        // 450 nm is band 2 of 16 over 400–700 nm; E_u here is the depth index.
        assert_eq!(p[1].series[0].points, vec![[0.0, 2.0], [2.0, 2.0], [4.0, 2.0]]);
        assert_eq!(p[0].series[2].points[1], [2.0, 1.0]);
        let j = Plot { title: "t", x_label: "m", series: vec![Series { name: "a", rgb: [1, 2, 3], points: vec![[0.0, f64::NAN], [1.5, 2.0]] }] }.to_json();
        assert_eq!(j, r#"{"title":"t","x_label":"m","series":[{"name":"a","rgb":[1,2,3],"points":[[0,null],[1.5,2]]}]}"#);
        assert!(light_field(&irr[..5], nb, nd, 2.0).is_empty());
    }
}
