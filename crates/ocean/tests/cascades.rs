//! Cascades: contiguous non-overlapping bands, each patch only in its band,
//! the sum carries the sea's energy, and world sampling is consistent.

use undersea_ocean::patch::wavenumber;
use undersea_ocean::OceanSettings;

fn sea() -> OceanSettings {
    OceanSettings { resolution: 128, patch_m: 400.0, wind_mps: 10.0, cascades: 3, cascade_ratio: 7.3, choppiness: 1.0, seed: 5, ..Default::default() }
}

#[test]
fn bands_partition_the_wavenumbers() {
    let ocean = sea().ocean().unwrap();
    assert_eq!(ocean.patches.len(), 3);
    assert_eq!(ocean.bands[0].k_min, 0.0);
    assert!(ocean.bands[2].k_max.is_infinite());
    for w in ocean.bands.windows(2) {
        assert_eq!(w[0].k_max, w[1].k_min, "bands must touch without overlapping");
    }
    for (p, b) in ocean.patches.iter().zip(&ocean.bands) {
        let n = p.n;
        for iz in 0..n {
            for ix in 0..n {
                if p.h0[iz * n + ix].norm_sqr() > 0.0 {
                    let (kx, kz) = (wavenumber(ix, n, p.patch_m), wavenumber(iz, n, p.patch_m));
                    assert!(b.contains((kx * kx + kz * kz).sqrt()));
                }
            }
        }
    }
    // Each cascade's band lies inside what its grid can represent.
    for (p, b) in ocean.patches.iter().zip(&ocean.bands) {
        let nyquist = std::f64::consts::PI * p.n as f64 / p.patch_m;
        assert!(b.k_min < nyquist);
    }
}

#[test]
fn cascades_add_energy_above_the_single_patch_band() {
    // The single 400 m patch at N = 128 resolves k < 1.0 rad/m; the cascades add the
    // short waves it cannot hold, so the summed energy is larger, and the largest
    // cascade alone equals the single patch below the first boundary.
    let s = sea();
    let single = OceanSettings { cascades: 1, ..s.clone() }.single_patch().unwrap().spectral_energy_m2();
    let ocean = s.ocean().unwrap();
    let total: f64 = ocean.patches.iter().map(|p| p.spectral_energy_m2()).sum();
    assert!(total > single);
    assert!(total < 1.2 * single, "{total} vs {single}: short waves hold little of the height variance");
}

#[test]
fn world_sampling_inverts_the_displacement_and_is_periodic() {
    let ocean = sea().ocean().unwrap();
    let state = ocean.update(2.0);
    for (x, z) in [(0.0, 0.0), (13.7, -250.2), (1234.5, 77.7)] {
        let s = state.sample_world(x, z);
        // The returned sample is of the grid point that moves to (x, z).
        let x0 = x - s.displacement_m[0];
        let z0 = z - s.displacement_m[2];
        let back = state.sample(x0, z0);
        assert!((x0 + back.displacement_m[0] - x).abs() < 1e-3 && (z0 + back.displacement_m[2] - z).abs() < 1e-3);
        let n = s.normal;
        assert!(((n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt() - 1.0).abs() < 1e-5 && n[1] > 0.0);
        // The height alone is the sample's; an iteration started elsewhere near finds the same point.
        assert_eq!(state.height_world(x, z), s.displacement_m[1]);
        let (u, v) = state.undisplaced_from(x, z, (x0 + 0.3, z0 - 0.2));
        assert!((u - x0).abs() < 1e-5 && (v - z0).abs() < 1e-5, "({u}, {v}) vs ({x0}, {z0})");
    }
    // Period of the whole sea: the smallest common period of the cascades is not
    // a multiple of the largest patch (ratio 7.3), so the sum does not repeat at L.
    let a = state.sample(10.0, 20.0);
    let b = state.sample(10.0 + 400.0, 20.0);
    assert!((a.displacement_m[1] - b.displacement_m[1]).abs() > 1e-6, "cascades repeat with the largest patch");
    // Each cascade alone is periodic over its own side.
    let f = &state.fields[0];
    let one = |x: f64| undersea_ocean::cascade::OceanState { fields: vec![f.clone()] }.sample(x, 5.0).displacement_m[1];
    assert!((one(3.0) - one(3.0 + 400.0)).abs() < 1e-6);
}
