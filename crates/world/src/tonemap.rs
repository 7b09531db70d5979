//! XYZ → display: exposure (EV100), ACES-fitted tone curve, sRGB encoding.
//!
//! Luminance is 683 lm/W · Y; the exposure maps it as
//! L / (1.2 · 2^EV) (the saturation-based EV100 of Lagarde & de Rousiers 2014,
//! "Moving Frostbite to PBR", §5.1); the tone curve is Narkowicz's (2015) fit
//! of the ACES filmic curve, per linear-sRGB channel; then the sRGB transfer.

use undersea_optics::colour::{linear_srgb_from_xyz_matrix, mul3, srgb_encode};
use undersea_optics::sky::LUMINOUS_EFFICACY_LM_W;

/// Narkowicz (2015) ACES approximation.
pub fn aces(x: f64) -> f64 {
    let x = x.max(0.0);
    ((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)).clamp(0.0, 1.0)
}

/// 8-bit sRGB pixels from XYZ [W/(m²·sr)] at `exposure_ev`.
pub fn xyz_to_srgb8(xyz: &[[f32; 3]], exposure_ev: f64) -> Vec<[u8; 3]> {
    let m = linear_srgb_from_xyz_matrix();
    let scale = LUMINOUS_EFFICACY_LM_W / (1.2 * 2f64.powf(exposure_ev));
    xyz.iter()
        .map(|p| {
            let rgb = mul3(&m, [p[0] as f64 * scale, p[1] as f64 * scale, p[2] as f64 * scale]);
            rgb.map(|c| (srgb_encode(aces(c)) * 255.0 + 0.5).clamp(0.0, 255.0) as u8)
        })
        .collect()
}
