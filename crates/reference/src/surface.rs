//! The sea surface as the path tracer sees it: the plane y = 0, or the first
//! FFT cascade at the scene's time as a height field (the patch the renderer
//! draws), intersected by marching with bisection.

use undersea_ocean::cascade::OceanState;

pub enum Surface {
    Flat,
    /// The height field and the band [y_min, y_max] its heights lie in.
    Waves { state: OceanState, y_range_m: [f64; 2] },
    /// One long-crested wave y = A cos(k x), k = 2π/λ: a lens of known focus
    /// (the crest's curvature κ = A k² focuses the sun at n/((n − 1) κ) below it),
    /// for the tests.
    Sine { amplitude_m: f64, wavelength_m: f64 },
}

impl Surface {
    /// The waves of `state` (its height range found from its grid, with a margin).
    pub fn waves(state: OceanState) -> Self {
        let (mut lo, mut hi) = (0.0f64, 0.0f64);
        for f in &state.fields {
            let (a, b) = f.height_m.iter().fold((f64::MAX, f64::MIN), |(a, b), h| (a.min(*h as f64), b.max(*h as f64)));
            lo += a;
            hi += b;
        }
        Self::Waves { state, y_range_m: [lo - 0.01, hi + 0.01] }
    }

    /// Height y of the surface above world (x, z) [m].
    pub fn height(&self, x: f64, z: f64) -> f64 {
        match self {
            Self::Flat => 0.0,
            Self::Waves { state, .. } => state.height_world(x, z),
            Self::Sine { amplitude_m, wavelength_m } => amplitude_m * (std::f64::consts::TAU * x / wavelength_m).cos(),
        }
    }

    /// Unit normal (upward) at world (x, z).
    pub fn normal(&self, x: f64, z: f64) -> [f64; 3] {
        match self {
            Self::Flat => [0.0, 1.0, 0.0],
            Self::Waves { state, .. } => state.sample_world(x, z).normal,
            Self::Sine { amplitude_m, wavelength_m } => {
                let k = std::f64::consts::TAU / wavelength_m;
                let slope = -amplitude_m * k * (k * x).sin();
                let l = (1.0 + slope * slope).sqrt();
                [-slope / l, 1.0 / l, 0.0]
            }
        }
    }

    /// The band [y_min, y_max] [m] the surface's heights lie in.
    pub fn y_range_m(&self) -> [f64; 2] {
        match self {
            Self::Flat => [0.0, 0.0],
            Self::Waves { y_range_m, .. } => *y_range_m,
            Self::Sine { amplitude_m, .. } => [-amplitude_m.abs() - 1e-4, amplitude_m.abs() + 1e-4],
        }
    }

    /// Whether the point is below the surface.
    pub fn below(&self, p: [f64; 3]) -> bool {
        p[1] < self.height(p[0], p[2])
    }

    /// First crossing of the surface along o + t d for t in (0, t_max].
    pub fn intersect(&self, o: [f64; 3], d: [f64; 3], t_max: f64) -> Option<f64> {
        match self {
            Self::Flat => {
                if d[1].abs() < 1e-12 || o[1] * d[1] >= 0.0 {
                    return None;
                }
                let t = -o[1] / d[1];
                (t > 0.0 && t <= t_max).then_some(t)
            }
            Self::Waves { .. } | Self::Sine { .. } => {
                let [y0, y1] = self.y_range_m();
                // Only the part of the ray inside the band of heights can cross.
                let (ta, tb) = if d[1].abs() < 1e-12 {
                    if o[1] < y0 || o[1] > y1 {
                        return None;
                    }
                    (0.0, t_max)
                } else {
                    let (a, b) = ((y0 - o[1]) / d[1], (y1 - o[1]) / d[1]);
                    (a.min(b).max(0.0), a.max(b).min(t_max))
                };
                if ta >= tb {
                    return None;
                }
                let t_max = tb;
                // Along the ray the displacement inversion starts from the previous point's offset.
                let offset = std::cell::Cell::new((0.0, 0.0));
                let f = |t: f64| {
                    let p = [o[0] + d[0] * t, o[1] + d[1] * t, o[2] + d[2] * t];
                    let h = match self {
                        Self::Waves { state, .. } => {
                            let (dx, dz) = offset.get();
                            let (x0, z0) = state.undisplaced_from(p[0], p[2], (p[0] + dx, p[2] + dz));
                            offset.set((x0 - p[0], z0 - p[2]));
                            state.displacement(x0, z0)[1]
                        }
                        _ => self.height(p[0], p[2]),
                    };
                    p[1] - h
                };
                let start = ta.max(1e-6);
                let (mut t0, mut f0) = (start, f(start));
                let mut i = 0;
                while t0 < t_max && i < 4000 {
                    i += 1;
                    let step = (f0.abs() / d[1].abs().max(0.15) * 0.5).clamp(0.01, 4.0);
                    let t1 = (t0 + step).min(t_max);
                    let f1 = f(t1);
                    if f0 * f1 <= 0.0 {
                        let (mut lo, mut hi) = (t0, t1);
                        // To a micrometre along the ray (at most 22 halvings of a 4 m step).
                        while hi - lo > 1e-6 {
                            let mid = 0.5 * (lo + hi);
                            if f(mid) * f0 <= 0.0 {
                                hi = mid;
                            } else {
                                lo = mid;
                            }
                        }
                        return Some(0.5 * (lo + hi));
                    }
                    if t1 >= t_max {
                        return None;
                    }
                    t0 = t1;
                    f0 = f1;
                }
                None
            }
        }
    }
}
