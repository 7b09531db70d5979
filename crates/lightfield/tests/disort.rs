//! The light-field solver against DISORT (Stamnes et al. 1988), an independent
//! discrete-ordinates code: the `disortpp` Python package (a C++ port of DISORT,
//! GPL) run as a separate process by `tests/disort_check.py`, never linked.
//!
//! Beam problems without the air–water interface (ior = 1: no Snell cone, no
//! surface reflection, no sky) in a column of three homogeneous layers of
//! water-like optics over a Lambertian or black floor, the sun at 30°. DISORT gets
//! the same layers (our layers between nodes, the mean of their ends, consecutive
//! equal ones merged) and the same unscaled moments χ_l, and does its own δ-M.
//! Radiances are compared at every other one of our streams (8 zenith angles per
//! hemisphere) or, in the third test, halfway between our streams and 1.1° off the
//! horizon (where ours come from integrating the source function along the
//! direction), at φ = 0 and 90° and none within 5° of the beam; E_d and E_u of
//! the diffuse light too. Three comparisons:
//!
//! * at equal resolution (16 streams per hemisphere both, all of the 32 azimuthal
//!   modes that 32 streams carry, a fine depth step): the same discrete problem, so
//!   every value must agree within the bar, at every depth and direction;
//! * our default resolution ([`Settings::default`]: 32 streams per hemisphere, 32
//!   modes; 5 cm) against converged DISORT (128 streams and its Buras–Emde
//!   single-scattering correction on the tabulated phase function: within 0.23% of
//!   256 streams for Petzold, 0.001% for HG), our radiance with the sun's single
//!   scattering exact (`BandField::radiance`), at our streams and between them.
//!   Every irradiance, and every radiance more than 25° from the beam, within the bar
//!   (1%); within 25° of the beam (the sun's aureole, where the TMS correction is
//!   least exact for Petzold's peak) and at the surface within 2° of the horizon
//!   (the grazing up-welling radiance, where the layers' linear source is least
//!   exact) within 2.5%. Measured (2026-12-25): ≤ 0.80% beyond the aureole, ≤ 1.50%
//!   within it, ≤ 1.78% grazing. With fewer modes than streams per hemisphere
//!   (16 / 12, 32 / 24) the radiance 43° from the beam at 3 m in the Petzold case
//!   was 4.8% and 3.8% off: they ring in azimuth.

//! Needs `python3` with `disortpp` (`pip install disortpp`): without it the tests
//! are skipped, unless the environment variable CI is set (then they fail).

use std::io::Write;
use std::process::{Command, Stdio};

use undersea_lightfield::{phase_moments, solve_band, Boundary, Column, PhaseMoments, Settings};
use undersea_optics::phase::{einstein_smoluchowski, ParticlePhase};

/// The bar on the radiances and irradiances (relative).
const BAR: f64 = 0.01;
/// Directions closer than this to the beam [deg] are the sun's aureole, where the
/// TMS single-scattering correction is least exact (Petzold's peak): there the bar is [`AUREOLE_BAR`].
const AUREOLE_DEG: f64 = 25.0;
const AUREOLE_BAR: f64 = 0.025;
/// Directions within this of the horizon [deg] at the surface: the grazing
/// up-welling radiance, which the layers' linear source resolves worst (the
/// stream at 88.4° was already 0.95% off at 5 cm layers); bar [`AUREOLE_BAR`].
const GRAZING_DEG: f64 = 2.0;

/// A homogeneous layer down to `bottom_m`.
struct Region {
    bottom_m: f64,
    a: f64,
    bw: f64,
    bp: f64,
}

struct Case {
    name: &'static str,
    particle: ParticlePhase,
    regions: Vec<Region>,
    floor_albedo: f64,
    mu0: f64,
    /// Output depths [m] (nodes of the column, none at a layer interface).
    depths_m: Vec<f64>,
}

fn cases() -> Vec<Case> {
    let mu0 = 30f64.to_radians().cos();
    let depths_m = vec![0.0, 3.0, 8.5, 16.0, 25.0];
    vec![
        Case {
            name: "Henyey-Greenstein g = 0.9, floor albedo 0.1",
            particle: ParticlePhase::HenyeyGreenstein { g: 0.9 },
            // Pure HG (no water scattering): χ_l = g^l.
            regions: vec![
                Region { bottom_m: 5.0, a: 0.08, bw: 0.0, bp: 0.5 },
                Region { bottom_m: 12.0, a: 0.05, bw: 0.0, bp: 1.0 },
                Region { bottom_m: 25.0, a: 0.15, bw: 0.0, bp: 0.2 },
            ],
            floor_albedo: 0.1,
            mu0,
            depths_m: depths_m.clone(),
        },
        Case {
            name: "Petzold + Einstein-Smoluchowski water, black floor",
            particle: ParticlePhase::Petzold,
            regions: vec![
                Region { bottom_m: 5.0, a: 0.08, bw: 0.004, bp: 0.5 },
                Region { bottom_m: 12.0, a: 0.05, bw: 0.004, bp: 1.0 },
                Region { bottom_m: 25.0, a: 0.15, bw: 0.004, bp: 0.2 },
            ],
            floor_albedo: 0.0,
            mu0,
            depths_m,
        },
    ]
}

/// Both sides' resolution.
struct Resolution {
    ours: Settings,
    /// Our depth step [m].
    dz: f64,
    /// DISORT's streams (both hemispheres).
    disort_streams: usize,
    /// DISORT's Buras–Emde correction of the once-scattered sunlight (TMS/IMS) on the tabulated phase function.
    disort_correction: bool,
    /// The directions: every other stream of ours, or halfway (in μ) between
    /// our adjacent streams and 1.1° off the horizon, where our radiance comes from
    /// integrating the source function along the direction.
    between_streams: bool,
}

/// Whether python3 can import disortpp; if not, panics under CI and returns false otherwise.
fn disortpp_available() -> bool {
    let ok = Command::new("python3").args(["-c", "import disortpp"]).stdout(Stdio::null()).stderr(Stdio::null()).status().map(|s| s.success()).unwrap_or(false);
    if !ok {
        if std::env::var_os("CI").is_some() {
            panic!("CI is set but `python3 -c 'import disortpp'` fails: the DISORT cross-check needs python3 with disortpp (`pip install disortpp`, see .ci/run)");
        }
        eprintln!("SKIPPED: the DISORT cross-check needs python3 with disortpp (`pip install disortpp`)");
    }
    ok
}

/// Runs tests/disort_check.py on a JSON problem and returns its JSON answer.
fn run_disort(problem: &str) -> String {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/disort_check.py");
    let mut child = Command::new("python3").arg(script).stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("spawn python3");
    child.stdin.take().unwrap().write_all(problem.as_bytes()).expect("write the problem");
    let out = child.wait_with_output().expect("run disort_check.py");
    assert!(out.status.success(), "disort_check.py failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).expect("utf-8")
}

/// The numbers of the JSON value under `"key"`, nested arrays flattened in order.
fn json_numbers(json: &str, key: &str) -> Vec<f64> {
    let start = json.find(&format!("\"{key}\"")).unwrap_or_else(|| panic!("no {key} in {json}")) + key.len() + 2;
    let rest = json[start..].trim_start().strip_prefix(':').expect("a colon").trim_start();
    let mut depth = 0i32;
    let mut end = rest.len();
    for (i, ch) in rest.char_indices() {
        match ch {
            '[' => depth += 1,
            ']' => {
                depth -= 1;
                if depth == 0 {
                    end = i + 1;
                    break;
                }
            }
            _ => {}
        }
    }
    rest[..end].split(|c: char| c == '[' || c == ']' || c == ',' || c.is_whitespace()).filter(|s| !s.is_empty()).map(|s| s.parse::<f64>().unwrap_or_else(|_| panic!("not a number: {s}"))).collect()
}

fn num_list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:e}")).collect();
    format!("[{}]", items.join(","))
}

/// The column's nodes every `dz`: each node takes the region it lies in (an interface node the upper one).
fn column(case: &Case, dz: f64) -> Column {
    let total = case.regions.last().unwrap().bottom_m;
    let n = (total / dz).round() as usize;
    let depth_m: Vec<f64> = (0..=n).map(|k| k as f64 * dz).collect();
    let region = |z: f64| case.regions.iter().find(|r| z <= r.bottom_m + 1e-9).unwrap();
    Column {
        a_per_m: depth_m.iter().map(|&z| region(z).a).collect(),
        b_water_per_m: depth_m.iter().map(|&z| region(z).bw).collect(),
        b_particle_per_m: depth_m.iter().map(|&z| region(z).bp).collect(),
        depth_m,
    }
}

/// One of DISORT's layers.
struct Layer {
    dtau: f64,
    ssa: f64,
    chi: Vec<f64>,
    /// b_w / b: the mixture of the two phase functions.
    water_share: f64,
}

/// Per layer between nodes (the solver's optics: the mean of its ends), the
/// optical thickness, the single-scattering albedo and the unscaled moments
/// χ_l = (b_w χ_w + b_p χ_p)/b of the mixture, consecutive equal layers merged;
/// and the (unscaled) optical depth of every node.
fn disort_layers(col: &Column, mom: &PhaseMoments) -> (Vec<Layer>, Vec<f64>) {
    let mut layers: Vec<Layer> = Vec::new();
    let mut tau_nodes = vec![0.0];
    for k in 0..col.depth_m.len() - 1 {
        let d = col.depth_m[k + 1] - col.depth_m[k];
        let a = 0.5 * (col.a_per_m[k] + col.a_per_m[k + 1]);
        let bw = 0.5 * (col.b_water_per_m[k] + col.b_water_per_m[k + 1]);
        let bp = 0.5 * (col.b_particle_per_m[k] + col.b_particle_per_m[k + 1]);
        let (b, c) = (bw + bp, a + bw + bp);
        let chi: Vec<f64> = (0..mom.particle.len()).map(|l| (bw * mom.water[l] + bp * mom.particle[l]) / b).collect();
        let (dtau, ssa) = (c * d, b / c);
        tau_nodes.push(tau_nodes[k] + dtau);
        match layers.last_mut() {
            Some(last) if last.ssa == ssa && last.chi == chi => last.dtau += dtau,
            _ => layers.push(Layer { dtau, ssa, chi, water_share: bw / b }),
        }
    }
    (layers, tau_nodes)
}

/// Cosines of the scattering angle for DISORT's tabulated phase function, increasing
/// from −1 to 1 (it interpolates linearly in them): Θ log-spaced from 0.001° to 10°,
/// then every 0.25° to 180°.
fn phase_grid() -> Vec<f64> {
    let mut theta_deg = vec![0.0];
    theta_deg.extend((0..=800).map(|i| 0.001 * 10f64.powf(4.0 * i as f64 / 800.0)));
    theta_deg.extend((1..=680).map(|i| 10.0 + 0.25 * i as f64));
    let mut mu: Vec<f64> = theta_deg.iter().map(|t| t.to_radians().cos()).collect();
    mu.reverse();
    mu[0] = -1.0;
    mu
}

/// One compared value.
struct Row {
    /// Angle from the beam's direction [deg].
    from_beam_deg: f64,
    /// A radiance at the surface within [`GRAZING_DEG`] of the horizon.
    grazing: bool,
    label: String,
    ours: f64,
    reference: f64,
}

impl Row {
    fn rel(&self) -> f64 {
        (self.ours - self.reference).abs() / self.reference.abs()
    }
    fn line(&self) -> String {
        format!("{}: ours {:.6e} DISORT {:.6e} ({:+.3}%)", self.label, self.ours, self.reference, 100.0 * (self.ours / self.reference - 1.0))
    }
}

struct Comparison {
    radiance: Vec<Row>,
    irradiance: Vec<Row>,
}

/// Solves the case on both sides and pairs the values. References that vanish by
/// the boundary conditions (down at the surface without sky, up on a black floor)
/// are checked to vanish here too, and left out of the rows.
fn compare(case: &Case, res: &Resolution) -> Comparison {
    let n = res.ours.streams_per_hemisphere;
    let col = column(case, res.dz);
    let mom = phase_moments(case.particle, 0.0, n);
    let sky = vec![vec![0.0; n]; res.ours.modes];
    let field = solve_band(&col, &mom, &Boundary { ior: 1.0, sun_cos: case.mu0, sun_beam: 1.0, sky, floor_albedo: Some(case.floor_albedo) }, &res.ours);

    // DISORT: the same layers, with the moments up to its own stream count.
    let mom_ref = phase_moments(case.particle, 0.0, (res.disort_streams / 2).max(n));
    assert_eq!(mom_ref.particle[..=2 * n], mom.particle[..], "the moments depend on their count");
    let (layers, tau_nodes) = disort_layers(&col, &mom_ref);
    let nodes: Vec<usize> = case.depths_m.iter().map(|z| (z / res.dz).round() as usize).collect();
    let mut dirs: Vec<(f64, f64)> = Vec::new();
    let cosines: Vec<f64> = if res.between_streams {
        let s = &field.streams.mu;
        std::iter::once(0.02).chain((1..n).map(|i| 0.5 * (s[i - 1] + s[i]))).collect()
    } else {
        (1..n).step_by(2).map(|i| field.streams.mu[i]).collect()
    };
    for sign in [1.0, -1.0] {
        for &c in &cosines {
            for phi in [0.0, 90f64.to_radians()] {
                let mu: f64 = sign * c;
                let cos_beam = mu * case.mu0 + ((1.0 - mu * mu) * (1.0 - case.mu0 * case.mu0)).sqrt() * phi.cos();
                // Within 5° of the beam the δ-M split of the forward peak between the beam
                // and the diffuse light differs from DISORT's own: left out.
                if cos_beam.min(1.0).acos() < 5f64.to_radians() {
                    continue;
                }
                dirs.push((mu, phi));
            }
        }
    }
    let grid = if res.disort_correction { phase_grid() } else { Vec::new() };
    let layer_json: Vec<String> = layers
        .iter()
        .map(|l| {
            let table: Vec<f64> = grid.iter().map(|&c| 4.0 * std::f64::consts::PI * (l.water_share * einstein_smoluchowski(c) + (1.0 - l.water_share) * case.particle.eval(c))).collect();
            format!("{{\"dtau\":{:e},\"ssa\":{:e},\"moments\":{},\"phase\":{}}}", l.dtau, l.ssa, num_list(&l.chi), num_list(&table))
        })
        .collect();
    let dir_json: Vec<String> = dirs.iter().map(|(mu, phi)| format!("[{mu:e},{phi:e}]")).collect();
    let problem = format!(
        "{{\"streams\":{},\"intensity_correction\":\"{}\",\"phase_mu\":{},\"layers\":[{}],\"mu0\":{:e},\"beam\":1.0,\"albedo\":{:e},\"tau\":{},\"directions\":[{}]}}",
        res.disort_streams,
        if res.disort_correction { "buras" } else { "none" },
        num_list(&grid),
        layer_json.join(","),
        case.mu0,
        case.floor_albedo,
        num_list(&nodes.iter().map(|&k| tau_nodes[k]).collect::<Vec<_>>()),
        dir_json.join(",")
    );
    let answer = run_disort(&problem);
    let radiance = json_numbers(&answer, "radiance");
    let (e_down, e_up, e_direct) = (json_numbers(&answer, "e_down"), json_numbers(&answer, "e_up"), json_numbers(&answer, "e_direct"));
    assert_eq!(radiance.len(), nodes.len() * dirs.len());
    assert_eq!(e_down.len(), nodes.len());

    let peak = radiance.iter().fold(0.0f64, |a, &b| a.max(b));
    let mut out = Comparison { radiance: Vec::new(), irradiance: Vec::new() };
    for (t, &k) in nodes.iter().enumerate() {
        let z = col.depth_m[k];
        for (d, &(mu, phi)) in dirs.iter().enumerate() {
            let reference = radiance[t * dirs.len() + d];
            // At equal resolution the same discrete problem (the solve's own radiance); at the
            // default resolution against converged DISORT, with the sun's single scattering exact.
            let ours = if res.disort_correction { field.radiance(k, mu, phi) } else { field.uncorrected_radiance(k, mu, phi) };
            let label = format!("z {z:>4} m, θ {:>5.2}° {}, φ {:>2.0}°", mu.abs().acos().to_degrees(), if mu > 0.0 { "down" } else { "up  " }, phi.to_degrees());
            if reference.abs() < 1e-10 * peak {
                assert!(ours.abs() < 1e-12 * peak, "{label}: DISORT {reference:e}, ours {ours:e}");
            } else {
                let cos_beam = mu * case.mu0 + ((1.0 - mu * mu) * (1.0 - case.mu0 * case.mu0)).sqrt() * phi.cos();
                let grazing = z == 0.0 && mu.abs() < GRAZING_DEG.to_radians().sin();
                out.radiance.push(Row { from_beam_deg: cos_beam.clamp(-1.0, 1.0).acos().to_degrees(), grazing, label, ours, reference });
            }
        }
        // Our E_d leaves the δ-M forward peak in the scaled beam (`sun_beam`); DISORT's
        // diffuse flux is everything but the unscaled direct beam: add the difference.
        let e = field.irradiance(k);
        let direct = case.mu0 * (-tau_nodes[k] / case.mu0).exp();
        assert!((e_direct[t] / direct - 1.0).abs() < 1e-9, "direct beam at {z} m: DISORT {} vs {direct}", e_direct[t]);
        let down = e.down + case.mu0 * field.sun_beam[k] - direct;
        for (what, ours, reference) in [("E_d", down, e_down[t]), ("E_u", e.up, e_up[t])] {
            let label = format!("{what} z {z:>4} m");
            if reference.abs() < 1e-10 {
                assert!(ours.abs() < 1e-9, "{label}: DISORT {reference:e}, ours {ours:e}");
            } else {
                out.irradiance.push(Row { from_beam_deg: 180.0, grazing: false, label, ours, reference });
            }
        }
    }
    out
}

/// "max, mean, worst" of some rows.
fn summary(rows: &[&Row]) -> String {
    let worst = rows.iter().max_by(|a, b| a.rel().total_cmp(&b.rel())).unwrap();
    let mean = rows.iter().map(|r| r.rel()).sum::<f64>() / rows.len() as f64;
    format!("{} values, max {:.3}%, mean {:.3}%; worst {}", rows.len(), 100.0 * worst.rel(), 100.0 * mean, worst.line())
}

#[test]
fn at_equal_resolution_the_solver_matches_disort() {
    if !disortpp_available() {
        return;
    }
    // The same 32 δ-M streams and all 32 modes on both sides; the depth step is ours only
    // (second order: 5 cm gives up to 1.1% on the grazing up-welling radiance at the surface, 2.5 cm 0.34%).
    let res = Resolution { ours: Settings { streams_per_hemisphere: 16, modes: 32, scattering: true }, dz: 0.025, disort_streams: 32, disort_correction: false, between_streams: false };
    let mut failures = Vec::new();
    for case in cases() {
        let c = compare(&case, &res);
        eprintln!("{}:\n  radiance: {}\n  irradiance: {}", case.name, summary(&c.radiance.iter().collect::<Vec<_>>()), summary(&c.irradiance.iter().collect::<Vec<_>>()));
        failures.extend(c.radiance.iter().chain(&c.irradiance).filter(|r| r.rel() > BAR).map(|r| format!("{}: {}", case.name, r.line())));
    }
    assert!(failures.is_empty(), "{} values off DISORT by more than {}%:\n{}", failures.len(), 100.0 * BAR, failures.join("\n"));
}

#[test]
fn at_the_default_resolution_the_solver_matches_converged_disort() {
    default_resolution_against_converged_disort(false);
}

/// Between our streams (and 1.1° off the horizon) our radiance is the source
/// function integrated along the direction; DISORT's user angles are its own
/// such integration at 128 streams.
#[test]
fn between_the_streams_the_radiance_matches_converged_disort() {
    default_resolution_against_converged_disort(true);
}

fn default_resolution_against_converged_disort(between_streams: bool) {
    if !disortpp_available() {
        return;
    }
    let res = Resolution { ours: Settings::default(), dz: 0.05, disort_streams: 128, disort_correction: true, between_streams };
    let mut failures = Vec::new();
    for case in cases() {
        let c = compare(&case, &res);
        // Within the sun's aureole the TMS correction's own approximation (the whole
        // phase function on the δ-M first order) is at its worst: a bar of its own.
        // The grazing up-welling radiance at the surface likewise: between the streams at
        // 16 / 16 it was 1.03–1.43% within 1.2° of the horizon at z = 0 (everything else ≤ 1%),
        // and at 32 / 32 the streams' own grazing values reach 1.78% (HG, 88.9°: the 5 cm
        // layers), between them 1.68%: both comparisons give those directions the 2.5% bar.
        let aureole = |r: &&Row| r.from_beam_deg < AUREOLE_DEG;
        let grazing = |r: &&Row| r.grazing && !aureole(r);
        let asserted: Vec<&Row> = c.radiance.iter().filter(|r| !aureole(r) && !grazing(r)).collect();
        let reported: Vec<&Row> = c.radiance.iter().filter(aureole).collect();
        let grazed: Vec<&Row> = c.radiance.iter().filter(grazing).collect();
        eprintln!("{}:\n  irradiance: {}\n  radiance beyond {AUREOLE_DEG}° of the beam: {}", case.name, summary(&c.irradiance.iter().collect::<Vec<_>>()), summary(&asserted));
        if !reported.is_empty() {
            eprintln!("  radiance within {AUREOLE_DEG}° of the beam (bar {:.1}%): {}", 100.0 * AUREOLE_BAR, summary(&reported));
        }
        if !grazed.is_empty() {
            eprintln!("  radiance at the surface within {GRAZING_DEG}° of the horizon (bar {:.1}%): {}", 100.0 * AUREOLE_BAR, summary(&grazed));
        }
        failures.extend(c.irradiance.iter().chain(asserted.iter().copied()).filter(|r| r.rel() > BAR).map(|r| format!("{}: {}", case.name, r.line())));
        failures.extend(reported.iter().chain(grazed.iter()).filter(|r| r.rel() > AUREOLE_BAR).map(|r| format!("{} (aureole or grazing): {}", case.name, r.line())));
    }
    assert!(failures.is_empty(), "{} values off DISORT by more than {}%:\n{}", failures.len(), 100.0 * BAR, failures.join("\n"));
}
