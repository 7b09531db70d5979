//! XYZ → display: the exposure (EV100, manual or metered), a display
//! transform (`render.tonemap`), the sRGB encoding. docs/display.md.
//!
//! Luminance is 683 lm/W · Y; the exposure maps it as L / (1.2 · 2^EV) (the
//! saturation-based EV100 of Lagarde & de Rousiers 2014, "Moving Frostbite to
//! PBR", §5.1). An automatic exposure meters the image as a reflected-light
//! meter does: EV100 = log2(L_avg · S / K) with S = 100 and the calibration
//! constant K = 12.5 cd·s/m² (ISO 2720:1974), L_avg the log-average luminance.
//!
//! The transforms take exposed linear-sRGB (Rec. 709) light:
//! - `agx` (Sobotka's AgX, as the minimal implementation of Wrensch 2024,
//!   iolite-engine.com/blog_posts/minimal_agx_implementation, derives it from
//!   Sobotka's OCIO configuration): an inset of the primaries toward white, a
//!   log2 encoding over [−12.47, +4.03] stops around 0.18, a sigmoid (a
//!   6th-order polynomial fit, mean squared error 3.7e-6), the outset back
//!   and a 2.2 display decoding. Channels reach the shoulder one after the
//!   other, so bright colours move toward white instead of to the gamut's edge.
//! - `pbr-neutral` (Khronos PBR Neutral, KhronosGroup/ToneMapping, 2024):
//!   identity below 0.76 (less a small toe offset), a shoulder above it that
//!   compresses the peak channel and mixes toward white.
//! - `aces-fitted`: Narkowicz's (2015) per-channel fit of the ACES filmic
//!   curve (the transform before AgX; bright saturated colours stay saturated).
//!
//! Scene colours outside the sRGB gamut (a negative channel: the saturated
//! cyan of water light) have that channel clipped to zero first (as the
//! per-channel ACES curve always did, so dim water keeps today's hue; a
//! luminance-keeping desaturation instead turned the default scene's water
//! 6° toward grey-violet under AgX, docs/display.md).

use undersea_optics::colour::{linear_srgb_from_xyz_matrix, mul3, srgb_encode};
use undersea_optics::sky::LUMINOUS_EFFICACY_LM_W;
use undersea_scene::scene::{Render, Tonemap, EXPOSURE_EV};

/// ISO 2720 reflected-light meter calibration constant K [cd·s/m²] and the film speed S it meters for.
pub const METER_K: f64 = 12.5;
pub const METER_ISO: f64 = 100.0;
/// Darker pixels count as this luminance in the meter's log-average [cd/m²]
/// (about starlight: a black pixel must not drag the average to zero).
pub const METER_FLOOR_CD_M2: f64 = 1e-4;

/// AgX's inset matrix (rows; applied to linear Rec. 709).
pub const AGX_INSET: [[f64; 3]; 3] = [
    [0.842479062253094, 0.0784335999999992, 0.0792237451477643],
    [0.0423282422610123, 0.878468636469772, 0.0791661274605434],
    [0.0423756549057051, 0.0784336, 0.879142973793104],
];
/// AgX's log2 range around 0.18 [stops].
pub const AGX_MIN_EV: f64 = -12.47393;
pub const AGX_MAX_EV: f64 = 4.026069;
/// AgX's sigmoid, a polynomial in the encoded value (coefficients of x⁰ … x⁶).
pub const AGX_SIGMOID: [f64; 7] = [-0.00232, 0.1191, 0.4298, -6.868, 31.96, -40.14, 15.5];
/// Khronos PBR Neutral: where the shoulder starts and how strongly it desaturates.
pub const NEUTRAL_START: f64 = 0.8 - 0.04;
pub const NEUTRAL_DESATURATION: f64 = 0.15;

/// AgX's outset: the inverse of the inset.
pub fn agx_outset() -> [[f64; 3]; 3] {
    undersea_optics::colour::invert3(&AGX_INSET)
}

/// How one image goes to the screen: the transform and the luminance scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Display {
    pub tonemap: Tonemap,
    /// The exposure used (EV100).
    pub exposure_ev: f64,
}

impl Display {
    pub fn manual(tonemap: Tonemap, exposure_ev: f64) -> Self {
        Self { tonemap, exposure_ev }
    }

    /// The scene's transform at its exposure: `render.exposure_ev`, or metered
    /// from `xyz` when `render.auto_exposure`.
    pub fn for_image(render: &Render, xyz: &[[f32; 3]]) -> Self {
        let ev = if render.auto_exposure { auto_ev(metered_ev(xyz.iter().map(|p| p[1] as f64)), render.exposure_compensation_ev) } else { render.exposure_ev };
        Self { tonemap: render.tonemap, exposure_ev: ev }
    }

    /// One frame of a moving picture (video, viewer): like [`Self::for_image`],
    /// but with `render.auto_exposure` the exposure moves from the previous
    /// frame's `previous_ev` toward the metered EV by [`adaptation_weight`]
    /// (`None`: the first frame, metered at once).
    pub fn for_frame(render: &Render, xyz: &[[f32; 3]], previous_ev: Option<f64>, dt_s: f64) -> Self {
        let mut d = Self::for_image(render, xyz);
        if let (true, Some(prev)) = (render.auto_exposure, previous_ev) {
            d.exposure_ev = prev + (d.exposure_ev - prev) * adaptation_weight(dt_s, render.exposure_adaptation_s);
        }
        d
    }

    /// Linear sRGB per unit XYZ [W/(m²·sr)]: 683 / (1.2 · 2^EV).
    pub fn scale(&self) -> f64 {
        exposure_scale(self.exposure_ev)
    }
}

/// The share 1 − e^(−Δt/τ) of the way to the metered EV an adapting exposure
/// moves in a frame of `dt_s` (τ = `render.exposure_adaptation_s`; 1 when
/// τ = 0). Exponential in EV (log luminance), as the eye and cameras adapt.
pub fn adaptation_weight(dt_s: f64, tau_s: f64) -> f64 {
    if tau_s <= 0.0 { 1.0 } else { 1.0 - (-dt_s.max(0.0) / tau_s).exp() }
}

/// 683 / (1.2 · 2^EV): exposed value per unit Y [W/(m²·sr)].
pub fn exposure_scale(ev: f64) -> f64 {
    LUMINOUS_EFFICACY_LM_W / (1.2 * 2f64.powf(ev))
}

/// The EV100 a reflected-light meter reads from these Y values [W/(m²·sr)]:
/// log2(L_avg · S / K), L_avg = exp(mean ln max(683·Y, floor)).
pub fn metered_ev(y: impl Iterator<Item = f64>) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for v in y {
        let l = (LUMINOUS_EFFICACY_LM_W * v).max(METER_FLOOR_CD_M2);
        sum += if l.is_finite() { l.ln() } else { METER_FLOOR_CD_M2.ln() };
        n += 1;
    }
    let l_avg = if n == 0 { METER_FLOOR_CD_M2 } else { (sum / n as f64).exp() };
    (l_avg * METER_ISO / METER_K).log2()
}

/// The metered EV less the compensation (+ = brighter), inside `render.exposure_ev`'s range.
pub fn auto_ev(metered: f64, compensation_ev: f64) -> f64 {
    (metered - compensation_ev).clamp(EXPOSURE_EV.min, EXPOSURE_EV.max)
}

/// Narkowicz (2015) ACES approximation (per channel).
pub fn aces(x: f64) -> f64 {
    let x = x.max(0.0);
    ((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)).clamp(0.0, 1.0)
}

/// `rgb` with negative channels (outside the sRGB gamut) at zero.
pub fn into_gamut(rgb: [f64; 3]) -> [f64; 3] {
    rgb.map(|c| c.max(0.0))
}

/// AgX base: exposed linear Rec. 709 (in gamut) → linear display values in [0, 1].
pub fn agx(rgb: [f64; 3]) -> [f64; 3] {
    let inset = mul3(&AGX_INSET, rgb);
    let encoded = inset.map(|v| {
        let x = ((v.max(1e-10).log2()).clamp(AGX_MIN_EV, AGX_MAX_EV) - AGX_MIN_EV) / (AGX_MAX_EV - AGX_MIN_EV);
        AGX_SIGMOID.iter().rev().fold(0.0, |acc, c| acc * x + c)
    });
    mul3(&agx_outset(), encoded).map(|v| v.clamp(0.0, 1.0).powf(2.2))
}

/// Khronos PBR Neutral: exposed linear Rec. 709 (in gamut) → linear display values.
pub fn pbr_neutral(rgb: [f64; 3]) -> [f64; 3] {
    let x = rgb[0].min(rgb[1]).min(rgb[2]);
    let offset = if x < 0.08 { x - 6.25 * x * x } else { 0.04 };
    let c = rgb.map(|v| v - offset);
    let peak = c[0].max(c[1]).max(c[2]);
    if peak < NEUTRAL_START {
        return c.map(|v| v.clamp(0.0, 1.0));
    }
    let d = 1.0 - NEUTRAL_START;
    let new_peak = 1.0 - d * d / (peak + d - NEUTRAL_START);
    let g = 1.0 - 1.0 / (NEUTRAL_DESATURATION * (peak - new_peak) + 1.0);
    c.map(|v| (v * new_peak / peak * (1.0 - g) + new_peak * g).clamp(0.0, 1.0))
}

/// One exposed linear-sRGB colour through `tonemap` to linear display values in [0, 1].
pub fn map(tonemap: Tonemap, rgb: [f64; 3]) -> [f64; 3] {
    match tonemap {
        Tonemap::Agx => agx(into_gamut(rgb)),
        Tonemap::PbrNeutral => pbr_neutral(into_gamut(rgb)),
        Tonemap::AcesFitted => rgb.map(aces),
    }
}

/// 8-bit sRGB pixels from XYZ [W/(m²·sr)] through `display`.
pub fn xyz_to_srgb8(xyz: &[[f32; 3]], display: &Display) -> Vec<[u8; 3]> {
    let m = linear_srgb_from_xyz_matrix();
    let scale = display.scale();
    xyz.iter()
        .map(|p| {
            let rgb = mul3(&m, [p[0] as f64 * scale, p[1] as f64 * scale, p[2] as f64 * scale]);
            map(display.tonemap, rgb).map(|c| (srgb_encode(c) * 255.0 + 0.5).clamp(0.0, 255.0) as u8)
        })
        .collect()
}

/// The scene's display of `xyz` (its tone map; its exposure, metered when `render.auto_exposure`).
pub fn to_srgb8(xyz: &[[f32; 3]], render: &Render) -> Vec<[u8; 3]> {
    xyz_to_srgb8(xyz, &Display::for_image(render, xyz))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_curves_map_black_to_black_and_grow_to_white() {
        for t in Tonemap::ALL {
            let black = map(t, [0.0; 3]);
            assert!(black.iter().all(|&c| c < 2e-3), "{t:?}: {black:?}");
            let white = map(t, [1e4; 3]);
            assert!(white.iter().all(|&c| c > 0.98), "{t:?}: {white:?}");
            let mut last = 0.0;
            for k in 0..200 {
                let v = 1e-4 * 1.1f64.powi(k);
                let y = map(t, [v; 3])[1];
                assert!(y >= last - 1e-12, "{t:?} not monotonic at {v}");
                last = y;
            }
        }
    }

    #[test]
    fn agx_and_neutral_keep_grey_grey_and_move_bright_colour_toward_white() {
        for t in [Tonemap::Agx, Tonemap::PbrNeutral] {
            let g = map(t, [0.18; 3]);
            assert!((g[0] - g[1]).abs() < 1e-3 && (g[2] - g[1]).abs() < 1e-3, "{t:?}: {g:?}");
            // Water light's cyan (outside the sRGB gamut: red < 0), 16 and 64 times
            // brighter: the chroma (max − min)/max falls toward white.
            let chroma = |c: [f64; 3]| (c[0].max(c[1]).max(c[2]) - c[0].min(c[1]).min(c[2])) / c[0].max(c[1]).max(c[2]);
            let cyan = [-0.02, 0.2, 0.25];
            let dim = map(t, cyan);
            let bright = map(t, cyan.map(|c| 16.0 * c));
            let glare = map(t, cyan.map(|c| 64.0 * c));
            assert!(chroma(bright) < chroma(dim) && chroma(glare) < 0.5 * chroma(dim), "{t:?}: {dim:?} {bright:?} {glare:?}");
        }
        // The per-channel ACES fit keeps the glare at the gamut's edge (why it was replaced).
        let a = map(Tonemap::AcesFitted, [-1.28, 12.8, 16.0]);
        assert!(a[0] == 0.0 && a[1] > 0.99, "{a:?}");
    }

    #[test]
    fn the_gamut_map_zeroes_negative_channels_only() {
        assert_eq!(into_gamut([-0.2, 0.9, 1.1]), [0.0, 0.9, 1.1]);
        assert_eq!(into_gamut([0.1, 0.2, 0.3]), [0.1, 0.2, 0.3]);
    }

    #[test]
    fn the_meter_reads_ev100_of_a_uniform_field() {
        // A uniform 100 cd/m² field meters at log2(100 · 100 / 12.5) ≈ 9.64 EV (ISO 2720).
        let y = 100.0 / LUMINOUS_EFFICACY_LM_W;
        let ev = metered_ev(std::iter::repeat_n(y, 50));
        assert!((ev - (100.0f64 * 100.0 / 12.5).log2()).abs() < 1e-9, "{ev}");
        // Doubling the light adds one stop; black pixels count at the floor.
        assert!((metered_ev(std::iter::repeat_n(2.0 * y, 50)) - ev - 1.0).abs() < 1e-9);
        assert!(metered_ev([0.0, f64::NAN].into_iter()).is_finite());
        // Compensation +1 EV brightens (a lower EV), clamped to the manual range.
        assert_eq!(auto_ev(ev, 1.0), ev - 1.0);
        assert_eq!(auto_ev(100.0, 0.0), EXPOSURE_EV.max);
    }

    #[test]
    fn an_adapting_exposure_follows_a_step_with_its_time_constant() {
        // A scene 4 stops brighter from t = 0 (metered at once on the first frame).
        let dark = [[1e-3f32; 3]; 16];
        let bright = [[16e-3f32; 3]; 16];
        let render = Render { auto_exposure: true, exposure_adaptation_s: 0.5, ..Default::default() };
        let first = Display::for_frame(&render, &dark, None, 1.0 / 30.0).exposure_ev;
        assert_eq!(first, Display::for_image(&render, &dark).exposure_ev);
        let target = Display::for_image(&render, &bright).exposure_ev;
        assert!((target - first - 4.0).abs() < 1e-9);
        // Frame by frame at 30 fps: after τ, 1 − 1/e of the way; after 5τ, within 1%;
        // the same at 60 fps (the response depends on time, not on the frame count).
        for fps in [30.0, 60.0] {
            let mut ev = first;
            let at = |t_s: f64, ev: &mut f64| {
                for _ in 0..(t_s * fps) as usize {
                    *ev = Display::for_frame(&render, &bright, Some(*ev), 1.0 / fps).exposure_ev;
                }
            };
            at(0.5, &mut ev);
            assert!(((ev - first) / 4.0 - (1.0 - (-1.0f64).exp())).abs() < 1e-9, "{fps}: {ev}");
            at(2.0, &mut ev);
            assert!((target - ev) / 4.0 < 0.01 && ev < target, "{fps}: {ev}");
        }
        // τ = 0 and manual exposure do not adapt.
        let now = Render { exposure_adaptation_s: 0.0, ..render.clone() };
        assert_eq!(Display::for_frame(&now, &bright, Some(first), 1.0 / 30.0).exposure_ev, target);
        let manual = Render { auto_exposure: false, ..render };
        assert_eq!(Display::for_frame(&manual, &bright, Some(first), 1.0 / 30.0).exposure_ev, manual.exposure_ev);
    }

    #[test]
    fn the_outset_inverts_the_inset() {
        let o = agx_outset();
        // Wrensch's published outset's first entries.
        assert!((o[0][0] - 1.19687900512017).abs() < 1e-6 && (o[1][0] - (-0.0528968517574562)).abs() < 1e-6, "{o:?}");
    }
}
