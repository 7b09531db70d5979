//! Exact unpolarised Fresnel reflectance (thesis eqs. 2.31–2.32; SPEC
//! correction 8: not Schlick) and Snell refraction, on both sides of the
//! surface. R = 1 beyond the critical angle (total internal reflection).

/// Reflectance for light arriving at `cos_i` (> 0, angle to the normal on the
/// incident side) going from index `n1` into `n2`.
pub fn reflectance(cos_i: f64, n1: f64, n2: f64) -> f64 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin_t = n1 / n2 * (1.0 - cos_i * cos_i).max(0.0).sqrt();
    if sin_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin_t * sin_t).sqrt();
    let rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    let rp = (n1 * cos_t - n2 * cos_i) / (n1 * cos_t + n2 * cos_i);
    0.5 * (rs * rs + rp * rp)
}

/// Cosine of the refracted angle, or `None` under total internal reflection.
/// Reflectance of a flat surface for cosine-distributed (Lambertian) light
/// arriving from the medium of index `n1` at one of `n2`: 2 ∫₀¹ R(μ) μ dμ.
/// From water (1.34) into air ≈ 0.48, most of it total internal reflection
/// beyond the critical angle (Mobley, *Light and Water*, 1994, §4.3: 0.485).
pub fn diffuse_reflectance(n1: f64, n2: f64) -> f64 {
    let steps = 4096;
    (0..steps)
        .map(|i| {
            let mu = (i as f64 + 0.5) / steps as f64;
            2.0 * reflectance(mu, n1, n2) * mu / steps as f64
        })
        .sum()
}

pub fn refracted_cos(cos_i: f64, n1: f64, n2: f64) -> Option<f64> {
    let sin_t = n1 / n2 * (1.0 - cos_i * cos_i).max(0.0).sqrt();
    (sin_t < 1.0).then(|| (1.0 - sin_t * sin_t).sqrt())
}

/// Critical angle [rad] from the denser side (n_dense > n_rare).
pub fn critical_angle_rad(n_rare: f64, n_dense: f64) -> f64 {
    (n_rare / n_dense).asin()
}

/// Refractive index of sea water used by default (Quan & Fry 1995 give
/// 1.339 at 550 nm, 20 °C, S = 35; the SPEC's window angle uses 1.34).
pub const SEAWATER_IOR: f64 = 1.34;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diffuse_reflectance_of_the_water_surface() {
        // From below: total internal reflection beyond 48.3° alone gives
        // 1 − 1/n² = 0.443; Fresnel inside the window adds the rest.
        let r = diffuse_reflectance(1.34, 1.0);
        assert!(r > 1.0 - 1.0 / (1.34 * 1.34) && (r - 0.48).abs() < 0.01, "{r}");
        // From above a few per cent (Mobley: 0.066).
        let above = diffuse_reflectance(1.0, 1.34);
        assert!((above - 0.066).abs() < 0.005, "{above}");
    }

    #[test]
    fn normal_incidence_critical_angle_and_reciprocity() {
        let n = SEAWATER_IOR;
        assert!((reflectance(1.0, 1.0, n) - ((n - 1.0) / (n + 1.0)).powi(2)).abs() < 1e-12);
        assert!((critical_angle_rad(1.0, n).to_degrees() - 48.27).abs() < 0.01);
        let c = critical_angle_rad(1.0, n).cos();
        assert_eq!(reflectance(c - 1e-9, n, 1.0), 1.0);
        assert!(reflectance(c + 1e-6, n, 1.0) < 1.0);
        // Reciprocity: T(air→water at θ1) = T(water→air at θ2).
        for deg in [0.0f64, 20.0, 45.0, 70.0, 85.0] {
            let c1 = deg.to_radians().cos();
            let c2 = refracted_cos(c1, 1.0, n).unwrap();
            assert!((reflectance(c1, 1.0, n) - reflectance(c2, n, 1.0)).abs() < 1e-12);
        }
        // Grazing incidence reflects everything.
        assert!((reflectance(0.0, 1.0, n) - 1.0).abs() < 1e-12);
    }
}
