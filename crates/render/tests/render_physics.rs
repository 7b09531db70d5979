//! Physics a person would check on the image, on the software Vulkan device
//! at small sizes: Snell's window at the critical angle, the floor darkening
//! as exp(−∫K_d) down and exp(−τ) up, water colour shifting blue → green with
//! chlorophyll, the shader's table look-ups equal to the optics crate's, and
//! determinism. Also the uniform layouts against naga.

mod common;
use common::{renderer, scene};
use undersea_optics::colour::{cie1931_cmf, SRGB_WHITE_XY};
use undersea_render::passes::water::{probe_source, shader_source, Probe};
use undersea_render::renderer::RenderOutput;

fn luminance(img: &RenderOutput, x: u32, y: u32) -> f64 {
    img.xyz[(y * img.width + x) as usize][1] as f64 * 683.0
}

#[test]
fn snell_window_edge_is_at_the_critical_angle() {
    let Some(r) = renderer() else { return };
    let n = 160u32;
    let vfov = 120.0f64;
    let s = scene(&[
        "camera.position_m=[0,-5,0]", "camera.pitch_deg=90", &format!("camera.vfov_deg={vfov}"),
        "water.surface.wind_mps=0", "terrain.kind=flat", "terrain.depth_m=60",
        "sky.model=uniform", "sky.radiance=1.0", "sun.irradiance=0", "water.optics.chl_mg_m3=0.1",
        &format!("render.width={n}"), &format!("render.height={n}"),
    ]);
    let img = r.render(&s).unwrap();
    // Angle from the zenith of the pixel centres along the image's middle row.
    let tan_half = (vfov.to_radians() / 2.0).tan();
    let row = n / 2;
    let prof: Vec<(f64, f64)> = (n / 2..n)
        .map(|x| {
            let ndc = ((x as f64 + 0.5) / n as f64) * 2.0 - 1.0;
            ((ndc * tan_half).atan().to_degrees(), luminance(&img, x, row))
        })
        .collect();
    let inside = prof.iter().filter(|(a, _)| *a < 40.0).map(|p| p.1).sum::<f64>() / prof.iter().filter(|(a, _)| *a < 40.0).count() as f64;
    let outside = prof.iter().filter(|(a, _)| *a > 55.0).map(|p| p.1).sum::<f64>() / prof.iter().filter(|(a, _)| *a > 55.0).count() as f64;
    // The window closes where the transmission 1 − R falls to zero like √(θc − θ):
    // the steepest drop between neighbouring pixels brackets the edge.
    let k = (0..prof.len() - 1).max_by(|&i, &j| (prof[i].1 - prof[i + 1].1).total_cmp(&(prof[j].1 - prof[j + 1].1))).expect("pixels");
    let edge = 0.5 * (prof[k].0 + prof[k + 1].0);
    let critical = (1.0f64 / s.water.ior).asin().to_degrees();
    eprintln!("window edge {edge:.2} deg (critical {critical:.2}); inside {inside:.1}, outside {outside:.1} cd/m2");
    assert!((edge - critical).abs() < 1.0, "edge at {edge} deg, critical angle {critical}");
    assert!(outside < 0.3 * inside, "outside the window the surface mirrors the dark water below");
    // What the mirror shows is water (and the sky light scattered on the way up to
    // it): far bluer than the white sky, and bluer than the window. (Its colour is
    // not that of the water seen straight down: under a white sky the nadir is far
    // more violet, (0.157, 0.127), as the reference agrees; the mirror against the
    // reference: crates/reference/tests/light_field.rs.)
    let xy = |p: [f32; 3]| {
        let s = (p[0] + p[1] + p[2]) as f64;
        (p[0] as f64 / s, p[1] as f64 / s)
    };
    let (xo, yo) = xy(img.xyz[(row * n + n - 3) as usize]);
    let (xi, yi) = xy(img.xyz[(row * n + n / 2) as usize]);
    // The sky here is D65-white: (x, y) = (0.3127, 0.3290).
    let to_sky = |x: f64, y: f64| ((x - SRGB_WHITE_XY[0]).powi(2) + (y - SRGB_WHITE_XY[1]).powi(2)).sqrt();
    eprintln!("mirror ({xo:.3},{yo:.3}), window ({xi:.3},{yi:.3})");
    assert!(to_sky(xo, yo) > 1.5 * to_sky(xi, yi), "the mirror must show water, not sky");
    assert!(xi > xo && yi > yo, "the window is whiter than the mirrored water");
}

#[test]
fn floor_darkens_as_the_optics_crate_predicts() {
    let Some(r) = renderer() else { return };
    let mut measured = Vec::new();
    for depth in [5.0, 10.0, 20.0, 35.0] {
        let s = scene(&[
            &format!("camera.position_m=[0,{},0]", -(depth - 1.0)), "camera.pitch_deg=-90", "camera.vfov_deg=5",
            "water.surface.wind_mps=0", "terrain.kind=flat", &format!("terrain.depth_m={depth}"), "terrain.albedo=white",
            "water.optics.chl_mg_m3=0.2", "render.width=8", "render.height=8", "render.march_steps=32",
        ]);
        let (probe, frame) = r.probe(&s, &[]).unwrap();
        assert!(probe.is_empty());
        let img = r.render(&s).unwrap();
        let y_img = img.xyz[4 * 8 + 4][1] as f64;
        // Prediction from the CPU tables: (ρ/π)(E_beam μ₀ + E_d) at the floor from the
        // light field (the δ-M beam and the diffuse down-welling irradiance, which
        // holds the interreflection with the surface), e^{−τ̃} up 1 m (τ̃ = τ′ − ∫ f b′,
        // the δ-M share; with Petzold beyond the 3° cut f = χ_32 is ≈ 0).
        let t = &frame.world.tables;
        let lf = undersea_render::light_field::LightFieldTable::build(&s, &frame).unwrap();
        let top = lf.depth_count - 1;
        assert!((top as f64 * lf.depth_step_m - depth).abs() < 1e-9, "the column ends at the floor");
        let forward = frame.world.forward_share;
        let cos_w = frame.world.sun.cos_water;
        let y_pred: f64 = (0..frame.world.bands.count())
            .map(|b| {
                let bc = &frame.band_consts[b];
                let irr = lf.irradiance[top * lf.band_count + b];
                let norm = (bc.ed_sun_below + bc.ed_sky_below) as f64 * (-t.kd_integral(b, depth)).exp();
                let beam = bc.ed_sun_below as f64 * (-(t.view_optical_depth(b, depth, forward) - irr[3] as f64) / cos_w).exp();
                let e = beam + irr[0] as f64 * norm;
                let above = lf.irradiance[(top - (1.0 / lf.depth_step_m).round() as usize) * lf.band_count + b][3] as f64;
                let up = (-(t.view_optical_depth(b, depth, forward) - t.view_optical_depth(b, depth - 1.0, forward) - (irr[3] as f64 - above))).exp();
                bc.xyz_y as f64 / std::f64::consts::PI * e * up
            })
            .sum();
        // Independent of the light field: the empirical K_d of the optics tables
        // (Lee et al. 2005) with the surface's diffuse interreflection.
        let r_under = undersea_optics::fresnel::diffuse_reflectance(1.34, 1.0);
        let y_kd: f64 = (0..frame.world.bands.count())
            .map(|b| {
                let bc = &frame.band_consts[b];
                let kd = t.kd_integral(b, depth);
                let e = (bc.ed_sun_below + bc.ed_sky_below) as f64 * (-kd).exp() / (1.0 - r_under * (-2.0 * kd).exp());
                let up = (-(t.view_optical_depth(b, depth, forward) - t.view_optical_depth(b, depth - 1.0, forward))).exp();
                bc.xyz_y as f64 / std::f64::consts::PI * e * up
            })
            .sum();
        eprintln!("floor at {depth} m: K_d model {y_kd:.4} vs light field {y_pred:.4} (ratio {:.3})", y_kd / y_pred);
        assert!((y_kd / y_pred - 1.0).abs() < 0.15, "depth {depth}: the light field's floor irradiance {y_pred} vs the K_d model's {y_kd}");
        eprintln!("floor at {depth} m: rendered Y {y_img:.4}, predicted floor term {y_pred:.4} (ratio {:.3})", y_img / y_pred);
        // The rest is the path radiance of the 1 m of water under the camera: mostly the
        // floor's own up-welling light scattered forward into the view again (the
        // light field's in-scattering, ≈ b′ × its forward share × L ≈ 7% here), so
        // that the radiance of a wide floor decays slower than e^{−c′ Δz}.
        assert!(y_img / y_pred > 1.0 && y_img / y_pred < 1.10, "depth {depth}: {y_img} vs {y_pred}");
        measured.push(y_img);
    }
    assert!(measured.windows(2).all(|w| w[1] < w[0]), "deeper floors are darker");
}

/// Dominant wavelength [nm] of an XYZ colour against the sRGB white.
fn dominant_wavelength(xyz: [f32; 3]) -> f64 {
    let s = (xyz[0] + xyz[1] + xyz[2]) as f64;
    let (x, y) = (xyz[0] as f64 / s - SRGB_WHITE_XY[0], xyz[1] as f64 / s - SRGB_WHITE_XY[1]);
    let angle = y.atan2(x);
    let mut best = (f64::INFINITY, 0.0);
    for l in 450..=620 {
        let c = cie1931_cmf(l as f64);
        let t = c[0] + c[1] + c[2];
        let a = (c[1] / t - SRGB_WHITE_XY[1]).atan2(c[0] / t - SRGB_WHITE_XY[0]);
        let mut diff = (a - angle).abs();
        if diff > std::f64::consts::PI {
            diff = std::f64::consts::TAU - diff;
        }
        if diff < best.0 {
            best = (diff, l as f64);
        }
    }
    best.1
}

#[test]
fn far_water_turns_from_blue_to_green_with_chlorophyll() {
    let Some(r) = renderer() else { return };
    let mut lambdas = Vec::new();
    for chl in [0.03, 0.1, 0.3, 1.0, 3.0] {
        let s = scene(&[
            "camera.position_m=[0,-10,0]", "camera.pitch_deg=0", "camera.vfov_deg=5",
            "water.surface.wind_mps=0", "terrain.kind=flat", "terrain.depth_m=400",
            &format!("water.optics.chl_mg_m3={chl}"), "render.width=8", "render.height=8",
        ]);
        let img = r.render(&s).unwrap();
        let l = dominant_wavelength(img.xyz[4 * 8 + 4]);
        eprintln!("chl {chl} mg/m3: dominant wavelength {l} nm");
        lambdas.push(l);
    }
    assert!(lambdas.windows(2).all(|w| w[1] > w[0]), "dominant wavelength must rise with chlorophyll: {lambdas:?}");
    assert!(lambdas[0] < 495.0 && *lambdas.last().unwrap() > 500.0, "blue at 0.03, green at 3 mg/m3: {lambdas:?}");
}

#[test]
fn shader_lookups_equal_the_optics_tables() {
    let Some(r) = renderer() else { return };
    let s = scene(&["render.width=8", "render.height=8"]); // default: deep chlorophyll maximum
    // Random depths, bands and segment lengths (fixed seed).
    let mut x = 0x1234_5678_9abc_def0u64;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let probes: Vec<Probe> = (0..400)
        .map(|_| {
            let a = 55.0 * next();
            let b = if next() < 0.2 { a } else { 55.0 * next() };
            Probe { depth_a_m: a as f32, depth_b_m: b as f32, length_m: ((b - a).abs() + 0.5 + 40.0 * next()) as f32, band: (next() * 16.0) as u32 % 16 }
        })
        .collect();
    let (out, frame) = r.probe(&s, &probes).unwrap();
    let t = &frame.world.tables;
    let mut worst = 0.0f64;
    for (p, o) in probes.iter().zip(&out) {
        let b = p.band as usize;
        let (a, z2, len) = (p.depth_a_m as f64, p.depth_b_m as f64, p.length_m as f64);
        let f = frame.world.forward_share;
        let sigma_p = |d: f64| {
            let i = t.iop_at(b, d);
            i.sigma_s_per_m as f64 * (1.0 - i.water_scattering_fraction as f64)
        };
        // The shader's view quantities: τ − F ∫b_p, σ_t − F σ_p (F = 0 gives the plain tables).
        let cpu = [t.view_optical_depth(b, a, f), t.kd_integral(b, a), sigma_t(t, b, a) - f * sigma_p(a), t.view_segment_transmittance(b, a, z2, len, f)];
        for k in 0..4 {
            let rel = (o[k] as f64 - cpu[k]).abs() / cpu[k].abs().max(1e-6);
            worst = worst.max(rel);
            assert!(rel < 1e-3, "probe {p:?} quantity {k}: GPU {} CPU {}", o[k], cpu[k]);
        }
    }
    eprintln!("worst relative difference GPU vs CPU look-ups: {worst:.2e}");
}

fn sigma_t(t: &undersea_optics::gpu_tables::OpticsTables, b: usize, depth: f64) -> f64 {
    let h = &t.header;
    let x = (depth / h.depth_step_m as f64).clamp(0.0, (h.depth_count - 1) as f64);
    let i = (x.floor() as usize).min(h.depth_count as usize - 2);
    let f = x - i as f64;
    (1.0 - f) * t.iop(b, i).sigma_t_per_m as f64 + f * t.iop(b, i + 1).sigma_t_per_m as f64
}

#[test]
fn same_scene_same_image() {
    let Some(r) = renderer() else { return };
    let s = scene(&["render.width=48", "render.height=27"]);
    let a = r.render(&s).unwrap();
    let b = r.render(&s).unwrap();
    assert!(a.xyz.iter().zip(&b.xyz).all(|(p, q)| p.iter().zip(q).all(|(u, v)| u.to_bits() == v.to_bits())));
    assert!(a.xyz.iter().all(|p| p.iter().all(|v| v.is_finite() && *v >= 0.0)));
}

#[test]
fn every_gpu_struct_matches_its_wgsl_layout_member_by_member() {
    let module = naga::front::wgsl::parse_str(&shader_source().unwrap()).unwrap();
    // The module validates, uniform address-space layout rules included.
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all()).validate(&module).expect("the water shader validates");
    let wgsl = |name: &str| {
        let (_, ty) = module.types.iter().find(|(_, t)| t.name.as_deref() == Some(name)).unwrap_or_else(|| panic!("{name} in WGSL"));
        match &ty.inner {
            naga::TypeInner::Struct { members, span } => (*span as usize, members.iter().map(|m| (m.name.clone().unwrap_or_default(), m.offset as usize)).collect::<Vec<_>>()),
            _ => panic!("{name} is not a struct"),
        }
    };
    let layouts = undersea_render::gpu_types::layouts();
    assert!(layouts.len() >= 15, "{} structs", layouts.len());
    for (name, size, members) in layouts {
        let (wgsl_size, wgsl_members) = wgsl(name);
        assert_eq!(wgsl_size, size, "{name}: WGSL {wgsl_size} bytes, Rust {size}");
        let rust: Vec<(String, usize)> = members.iter().map(|(m, o)| (m.to_string(), *o)).collect();
        assert_eq!(wgsl_members, rust, "{name}: members (name, offset) differ");
    }
    // The probe's request struct, in its own shader (which must validate too).
    let probe = naga::front::wgsl::parse_str(&probe_source().unwrap()).unwrap();
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all()).validate(&probe).expect("the probe shader validates");
    let (_, ty) = probe.types.iter().find(|(_, t)| t.name.as_deref() == Some("Probe")).expect("Probe in probe.wgsl");
    match &ty.inner {
        naga::TypeInner::Struct { span, .. } => assert_eq!(*span as usize, std::mem::size_of::<Probe>()),
        _ => panic!("Probe is not a struct"),
    }
}

#[test]
fn gpu_sky_equals_the_cpu_preetham_reference() {
    let Some(r) = renderer() else { return };

    for (zenith, yaw, pitch) in [(35.0, 0.0, 45.0), (60.0, 120.0, 10.0), (20.0, 200.0, 80.0)] {
        let s = scene(&[
            "camera.position_m=[0,20,0]", &format!("camera.yaw_deg={yaw}"), &format!("camera.pitch_deg={pitch}"), "camera.vfov_deg=0.5",
            &format!("sun.zenith_deg={zenith}"), "render.width=4", "render.height=4", "water.surface.wind_mps=0",
        ]);
        let img = r.render(&s).unwrap();
        // The centre ray of the 4×4 image (between the middle pixels) ≈ the camera's forward direction.
        let gpu = img.xyz[(2 * 4 + 2) as usize];
        let (_, frame) = r.probe(&s, &[]).unwrap();
        let bands = &frame.world.bands;
        let [fwd, _, _] = undersea_world::camera_basis(yaw, pitch);
        let l = frame.world.sky.band_radiance(fwd);
        let cpu = bands.xyz_from_bands(&l);
        for c in 0..3 {
            let rel = (gpu[c] as f64 - cpu[c]).abs() / cpu[c];
            eprintln!("sun {zenith}°, view yaw {yaw}° pitch {pitch}°: channel {c} GPU {} CPU {:.5} ({rel:.1e})", gpu[c], cpu[c]);
            assert!(rel < 5e-3, "sky channel {c}: GPU {} vs CPU {}", gpu[c], cpu[c]);
        }
    }
}

#[test]
fn a_lens_on_the_waterline_splits_the_image_per_pixel() {
    let Some(r) = renderer() else { return };
    // A camera with its pinhole exactly on a flat water surface, looking level:
    // the lens (near plane) is half above and half below the water, so the
    // upper rows are the view from just above and the lower rows the view from
    // just below — no mirror seam between them.
    let at = |y: f64| {
        r.render(&scene(&[
            &format!("camera.position_m=[0,{y},0]"), "camera.pitch_deg=0", "camera.vfov_deg=40", "water.surface.wind_mps=0",
            "terrain.kind=flat", "terrain.depth_m=20", "render.width=16", "render.height=18", "caustics.volume=false",
        ]))
        .unwrap()
    };
    let (split, above, below) = (at(0.0), at(0.004), at(-0.004));
    let mut worst = 0.0f64;
    for y in 0..18u32 {
        let reference = if y < 9 { &above } else { &below };
        for x in 0..16u32 {
            let (a, b) = (luminance(&split, x, y), luminance(reference, x, y));
            worst = worst.max((a / b - 1.0).abs());
        }
    }
    let (sky_row, water_row) = (luminance(&split, 8, 8), luminance(&split, 8, 9));
    eprintln!("waterline split: rows 0–8 as from above, 9–17 as from below, worst deviation {worst:.4}; luminance either side of the line {sky_row:.1} / {water_row:.1} cd/m²");
    assert!(worst < 0.02, "{worst}");
    assert!(sky_row > 3.0 * water_row, "the upper half must see the sky, the lower half the water");
}

/// The light a pinhole image receives from a scene: Σ Y Ω over its pixels (Y in
/// cd/m², Ω each pixel's solid angle): lux, if the image held all of it.
fn image_illuminance(img: &RenderOutput, vfov_deg: f64) -> f64 {
    let (w, h) = (img.width as f64, img.height as f64);
    let tan_half = (vfov_deg.to_radians() / 2.0).tan();
    let (du, dv) = (2.0 * tan_half * w / h / w, 2.0 * tan_half / h);
    let mut sum = 0.0;
    for y in 0..img.height {
        for x in 0..img.width {
            let u = ((x as f64 + 0.5) / w * 2.0 - 1.0) * tan_half * w / h;
            let v = (1.0 - (y as f64 + 0.5) / h * 2.0) * tan_half;
            sum += luminance(img, x, y) * du * dv / (1.0 + u * u + v * v).powf(1.5);
        }
    }
    sum
}

#[test]
fn the_suns_image_carries_the_same_light_at_any_resolution_and_position_in_its_pixel() {
    let Some(r) = renderer() else { return };
    // Straight up at the sun through a flat sea from 4 m: the sun's refracted disk
    // (0.2° in radius) is smaller than a pixel of the wide view and spans several of
    // the narrow fine one. The sun's light in the image, Σ ΔY Ω (the image with the
    // sun less the one without), must not depend on where the disk falls in its
    // pixel or on the pixel's size: a pixel sees the mean over its footprint.
    let sun_light = |n: u32, vfov: f64, pitch: f64| {
        let at = |irradiance: f64| {
            let img = r
                .render(&scene(&[
                    "camera.position_m=[0,-4,0]", &format!("camera.pitch_deg={pitch}"), &format!("camera.vfov_deg={vfov}"),
                    "water.surface.wind_mps=0", "terrain.kind=flat", "terrain.depth_m=60", "sky.model=uniform", "sky.radiance=0.05",
                    &format!("sun.irradiance={irradiance}"), "sun.zenith_deg=0", &format!("render.width={n}"), &format!("render.height={n}"),
                ]))
                .unwrap();
            image_illuminance(&img, vfov)
        };
        at(1.0) - at(0.0)
    };
    // The wide view (33 px over 40°: 1.25° per pixel at the centre): the disk on the
    // centre pixel's centre, a quarter and half a pixel below it (on the edge between two).
    let pixel_deg = 2.0 * (20f64.to_radians().tan() / 33.0).atan().to_degrees();
    let wide: Vec<f64> = [0.0, 0.25, 0.5].iter().map(|k| sun_light(33, 40.0, 90.0 - k * pixel_deg)).collect();
    // The narrow view (4°): 17 px (0.24°, the disk about two pixels across) and 65 px
    // (0.06°: resolved, where a pixel's centre stands for its footprint).
    let narrow = [sun_light(17, 4.0, 90.0), sun_light(65, 4.0, 90.0)];
    eprintln!("the sun's light in the image: wide view, disk shifted 0, 1/4, 1/2 pixel: {wide:?}; narrow view 17 px, 65 px: {narrow:?}");
    for v in &wide {
        assert!((v / wide[0] - 1.0).abs() < 0.02, "the sun's light moves with the disk's place in its pixel: {wide:?}");
    }
    assert!((narrow[0] / narrow[1] - 1.0).abs() < 0.02, "the sun's light depends on the pixel size: {narrow:?}");
    // The wide view holds the narrow one plus the light scattered beyond 2° of the sun
    // (the aureole and the rest of the sunlit water): more, but mostly the disk.
    assert!(wide[0] > narrow[1] && wide[0] < 1.5 * narrow[1], "wide {wide:?}, narrow {narrow:?}");
}

#[test]
fn the_cpu_floor_is_the_shaders_floor() {
    let Some(r) = common::context() else { return };
    // Looking down at the SDF reef from 3 m under a flat sea: every floor point
    // the GPU's sphere tracing found lies on the CPU floor (terrain.rs) within
    // the shader's hit tolerance.
    let s = scene(&[
        "camera.position_m=[3,-3,-2]", "camera.pitch_deg=-60", "camera.vfov_deg=70", "water.surface.wind_mps=0", "terrain.kind=sdf",
        "terrain.depth_m=10", "terrain.rock_density=0.6", "render.width=48", "render.height=32", "caustics.volume=false",
    ]);
    let mut session = undersea_render::renderer::RenderSession::new(r.clone(), &s).unwrap();
    session.render().unwrap();
    let points = session.read_world_points().unwrap();
    let floor = undersea_world::Floor::new(&s.terrain).unwrap();
    let cam = s.camera.position_m;
    let (mut worst, mut n, mut rocks) = (0.0f64, 0, 0);
    for p in points.iter().filter(|p| p[3] > 0.5 && p[1] < -4.0) {
        let (h, w) = floor.surface(p[0] as f64, p[2] as f64);
        let t = ((p[0] as f64 - cam[0]).powi(2) + (p[1] as f64 - cam[1]).powi(2) + (p[2] as f64 - cam[2]).powi(2)).sqrt();
        worst = worst.max((p[1] as f64 - h).abs() / (1.0 + t));
        n += 1;
        rocks += (w > 0.5) as usize;
    }
    eprintln!("{n} floor points ({rocks} on rocks): worst |y_gpu − y_cpu| / (1 + t) = {worst:.2e} m");
    assert!(n > 1000 && rocks > 10, "the view must see the floor and rocks: {n}, {rocks}");
    // The shader stops at a bound-scaled distance of 2e-3 (1 + t); the bound here is √(1 + g²) ≈ 1.7.
    assert!(worst < 5e-3, "{worst}");
}

/// The march takes both spectral sources as exponentials along each step (what
/// they are in a uniform layer), so few steps integrate them as a fine march
/// does: the default 8 steps against 256, level, 45° down and 20° up, chlorophyll 0.5 and 5,
/// without the shafts (their sampling is tested in caustics_denoise.rs). With
/// the sources at the steps' middles instead, 8 steps were 0.3–1.3% off a
/// third of the image here (bench/march_steps.py); the bar is 0.5%.
#[test]
fn eight_march_steps_integrate_the_water_like_a_fine_march() {
    let Some(r) = renderer() else { return };
    for (pitch, chl) in [(0.0, 0.5), (0.0, 5.0), (-45.0, 0.5), (20.0, 5.0)] {
        let view = |steps: u32| {
            let sets = [
                format!("camera.pitch_deg={pitch}"), format!("water.optics.chl_mg_m3={chl}"), format!("render.march_steps={steps}"),
                "caustics.volume=false".into(), "render.width=32".into(), "render.height=18".into(), "water.optics.band_count=8".into(),
            ];
            r.render(&scene(&sets.iter().map(String::as_str).collect::<Vec<_>>())).unwrap()
        };
        let (coarse, fine) = (view(8), view(256));
        let third = |img: &RenderOutput, k: u32| (6 * k..6 * k + 6).flat_map(|y| (0..32).map(move |x| (x, y))).map(|(x, y)| luminance(img, x, y)).sum::<f64>();
        for k in 0..3 {
            let ratio = third(&coarse, k) / third(&fine, k);
            eprintln!("pitch {pitch} chl {chl} third {k}: 8 / 256 steps = {ratio:.4}");
            assert!((ratio - 1.0).abs() < 0.005, "pitch {pitch} chl {chl}, third {k}: 8 steps / 256 = {ratio}");
        }
    }
}
