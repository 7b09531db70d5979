//! The model on random finite and non-finite inputs: validated entry points
//! return an error or finite, non-negative values; nothing panics.

use std::panic::{catch_unwind, AssertUnwindSafe};

use undersea_optics::gpu_tables::{OpticsTables, TableConfig};
use undersea_optics::phase::{henyey_greenstein, sample_henyey_greenstein, ParticlePhase, PetzoldPhase};
use undersea_optics::settings::WaterOpticsSettings;
use undersea_optics::{colour, water, Case1Water, ChlorophyllProfile, PhytoplanktonModel};

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Mostly plausible numbers, sometimes extreme or non-finite ones.
    fn value(&mut self, scale: f64) -> f64 {
        match self.next() % 10 {
            0 => f64::NAN,
            1 => [f64::INFINITY, f64::NEG_INFINITY, f64::MAX, f64::MIN_POSITIVE, -0.0][(self.next() % 5) as usize],
            2 => -scale * self.unit(),
            3 => scale * 1e3 * self.unit(),
            _ => scale * self.unit(),
        }
    }
}

fn finite_nonneg(v: f64) -> bool {
    v.is_finite() && v >= 0.0
}

#[test]
fn model_entry_points_never_panic_and_stay_finite() {
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    for _ in 0..20_000 {
        let (c0, h, zm, s, z, l, sun) = (rng.value(3.0), rng.value(20.0), rng.value(50.0), rng.value(10.0), rng.value(100.0), 400.0 + rng.value(300.0), rng.value(90.0));
        let r = catch_unwind(AssertUnwindSafe(|| {
            if let Ok(p) = ChlorophyllProfile::new(c0, h, zm, s) {
                for model in [PhytoplanktonModel::Morel, PhytoplanktonModel::Bricaud] {
                    let w = Case1Water::new(p, model);
                    if let Ok(i) = w.iops(l, z) {
                        for v in [i.a_per_m(), i.b_per_m(), i.bb_per_m(), i.c_per_m(), i.water_scattering_fraction()] {
                            assert!(finite_nonneg(v), "{c0} {h} {zm} {s} {z} {l}: {i:?}");
                        }
                    }
                    if let Ok(k) = w.kd_per_m(l, z, sun) {
                        assert!(finite_nonneg(k));
                    }
                }
            }
            if let Ok(a) = water::absorption_per_m(l * 3.0) {
                assert!(finite_nonneg(a));
            }
            let g = rng_free_g(c0);
            // The raw phase functions are unchecked primitives: feed them their domain.
            let mu = (2.0 * (s / 10.0).fract() - 1.0).clamp(-1.0, 1.0);
            if mu.is_finite() {
                assert!(finite_nonneg(henyey_greenstein(mu, g)));
            }
            let u = (z / 100.0).fract();
            if u.is_finite() {
                let mu = sample_henyey_greenstein(g.clamp(-0.99, 0.99), u.abs());
                assert!((-1.0..=1.0).contains(&mu));
                let t = PetzoldPhase::get().sample_angle(u);
                assert!((0.0..=std::f64::consts::PI).contains(&t));
            }
            let p = PetzoldPhase::get().eval(l.cos());
            assert!(p.is_finite() || !l.is_finite());
        }));
        assert!(r.is_ok(), "panic for C0={c0} h={h} zmax={zm} sigma={s} z={z} lambda={l} sun={sun}");
    }
}

fn rng_free_g(x: f64) -> f64 {
    if x.is_finite() { (x / 3.0).fract() * 0.98 } else { 0.0 }
}

#[test]
fn settings_and_tables_never_panic() {
    let mut rng = Rng(0xdead_beef_cafe_f00d);
    for _ in 0..300 {
        let s = WaterOpticsSettings {
            chl_mg_m3: Some(rng.value(3.0)),
            chl_peak_mg_m2: if rng.next().is_multiple_of(2) { Some(rng.value(20.0)) } else { None },
            chl_peak_depth_m: Some(rng.value(40.0)),
            chl_peak_width_m: Some(rng.value(10.0)),
            particle_g: rng.value(1.0),
            band_count: (rng.next() % 40) as usize,
            ..Default::default()
        };
        let cfg = TableConfig { depth_step_m: 1.0 + rng.value(2.0).abs().min(5.0), max_depth_m: rng.value(60.0), sun_zenith_deg: rng.value(90.0), phase_count: 16 + (rng.next() % 64) as usize, ..Default::default() };
        let r = catch_unwind(AssertUnwindSafe(|| {
            if s.validate().is_ok() {
                let (w, b) = (s.water().unwrap(), s.bands().unwrap());
                let particle = s.particle_phase().unwrap_or(ParticlePhase::Petzold);
                if let Ok(t) = OpticsTables::build(&w, &b, particle, &cfg) {
                    assert!(t.iops.iter().all(|i| finite_nonneg(i.sigma_t_per_m as f64)));
                    assert!(t.integrals.iter().all(|i| finite_nonneg(i.optical_depth as f64) && finite_nonneg(i.kd_integral as f64)));
                    assert!(t.phase.iter().all(|p| finite_nonneg(p.particle_per_sr as f64)));
                    let tr = t.segment_transmittance(0, cfg.max_depth_m.abs().min(1e6), 3.0, 10.0);
                    assert!((0.0..=1.0).contains(&tr) || cfg.max_depth_m.is_nan());
                }
                let de = colour::band_white_delta_e_2000(&b);
                assert!(de.is_finite());
            }
        }));
        assert!(r.is_ok(), "panic for {s:?} {cfg:?}");
    }
}
