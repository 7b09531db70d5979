#!/usr/bin/env python3
"""The reference side of tests/disort.rs: one plane-parallel beam problem solved
by DISORT (the `disortpp` package, a C++ port of DISORT; GPL: it is only run
here, as an independent check, and never linked into or copied by Undersea).

Reads one JSON problem on stdin:

  {"streams": 128,                    DISORT's stream count (even, >= 4)
   "layers": [{"dtau": .., "ssa": .., "moments": [chi_0, chi_1, ...]}, ...],
                                      top to bottom; chi_l the unscaled Legendre
                                      moments (HG: g^l), at least streams + 1 of them
   "mu0": .., "beam": ..,             cos of the beam from straight down, and its
                                      beam-normal irradiance
   "albedo": ..,                      Lambertian floor under the last layer
   "tau": [..],                       output optical depths from the top (unscaled)
   "directions": [[mu, phi], ..],     output directions in Undersea's convention
   "intensity_correction": "none",    optional: DISORT's single-scattering correction of
                                      the delta-M radiances (TMS/IMS): "none", "nakajima"
                                      (Nakajima-Tanaka on the moments: useless for a Petzold
                                      peak, whose moment series has not converged at 512
                                      terms) or "buras" (Buras-Emde on the tabulated phase
                                      function below)
   "phase_mu": [..],                  for "buras": cosines of the scattering angle, increasing
                                      from -1 to 1, and per layer "phase": [..], 4 pi p at them
                                      (p in 1/sr, normalised to 1 over the sphere)

and prints {"radiance": [[L per direction] per tau], "e_down": [..],
"e_up": [..], "e_direct": [..]}: the diffuse radiance (not the direct beam) and
the diffuse planar irradiances down and up and the unscattered beam's planar
irradiance per output depth.

Conventions (Undersea -> DISORT):
  * Undersea's mu is the cosine of the PROPAGATION direction from straight down
    (mu > 0 travels down). DISORT's user cosine umu is measured from the upward
    vertical (+z up, tau increasing downward) and umu > 0 is radiance travelling
    UP, so umu = -mu.
  * Undersea's phi is the azimuth of the propagation direction from the sun
    beam's propagation azimuth. DISORT's output azimuth phi is in degrees and its
    radiance depends on phi - phi0, phi0 being the beam's azimuth (the forward
    direction of a downward radiance is umu = -mu0 at phi = phi0); with phi0 = 0
    DISORT's phi = degrees(Undersea's phi), wrapped to [0, 360]. (Checked on a
    thin HG layer: the peak of the transmitted radiance is at umu = -mu0, phi = 0,
    and the thin-layer limit omega FBEAM dtau / (4 pi |umu|) of isotropic
    scattering comes out.)
  * DISORT's direct_beam_flux (FBEAM) is the beam-normal irradiance of the beam
    (its planar irradiance at the top is mu0 * FBEAM), the same quantity as
    Undersea's Boundary::sun_beam; its intensities are then in the same units
    per steradian, the phase function normalised to 1 over 4 pi in both.
  * DISORT's moments are the chi_l of p = sum (2l + 1) chi_l P_l / (4 pi), as
    Undersea's PhaseMoments. DISORT applies its own delta-M (f = chi_streams).
  * DISORT's flux_down is the diffuse downward flux "total minus the UNSCALED
    direct beam": it contains the delta-M forward peak, which Undersea keeps in
    its (scaled) sun beam. The test compares like with like (see disort.rs).
"""

import json
import math
import sys

import disortpp


def main() -> None:
    prob = json.load(sys.stdin)
    nstr = int(prob["streams"])

    # Merge consecutive identical layers (exact: a homogeneous slab is one layer).
    layers = []
    for lay in prob["layers"]:
        mom = [float(x) for x in lay["moments"]]
        if layers and layers[-1]["ssa"] == lay["ssa"] and layers[-1]["moments"] == mom \
                and layers[-1]["phase"] == [float(x) for x in lay.get("phase", [])]:
            layers[-1]["dtau"] += float(lay["dtau"])
        else:
            layers.append({"dtau": float(lay["dtau"]), "ssa": float(lay["ssa"]), "moments": mom,
                           "phase": [float(x) for x in lay.get("phase", [])]})
    nmom = min(len(l["moments"]) for l in layers) - 1
    if nmom < nstr:
        sys.exit(f"disort_check.py: {nmom + 1} moments given, DISORT's delta-M needs streams + 1 = {nstr + 1}")

    # Output directions: DISORT wants increasing, distinct umu and phi in [0, 360].
    dirs = [(-float(mu), math.degrees(float(phi)) % 360.0) for mu, phi in prob["directions"]]
    umus = sorted({d[0] for d in dirs})
    phis = sorted({d[1] for d in dirs})
    taus = [float(t) for t in prob["tau"]]

    cfg = disortpp.DisortConfig(len(layers), nstr, nmom)
    cfg.flags.use_user_tau = True
    cfg.flags.use_user_mu = True
    cfg.flags.use_lambertian_surface = True
    cfg.flags.comp_only_fluxes = False
    # intensity_corr_buras switches DISORT's intensity correction on (TMS + IMS);
    # intensity_corr_nakajima picks the Nakajima-Tanaka algorithm on the moments, else
    # the Buras-Emde one on the tabulated phase function.
    corr = prob.get("intensity_correction", "none")
    if corr not in ("none", "nakajima", "buras"):
        sys.exit(f"disort_check.py: unknown intensity_correction {corr!r}")
    cfg.flags.intensity_corr_buras = corr != "none"
    cfg.flags.intensity_corr_nakajima = corr == "nakajima"
    if corr == "buras":
        cfg.num_phase_func_angles = len(prob["phase_mu"])
    cfg.num_user_tau = len(taus)
    cfg.num_user_mu = len(umus)
    cfg.num_phi = len(phis)
    cfg.allocate()
    cfg.delta_tau = [l["dtau"] for l in layers]
    cfg.single_scat_albedo = [l["ssa"] for l in layers]
    cfg.phase_function_moments = [l["moments"][: nmom + 1] for l in layers]
    if corr == "buras":
        cfg.mu_phase_function = [float(x) for x in prob["phase_mu"]]
        cfg.phase_function = [l["phase"] for l in layers]
    cfg.tau_user = taus
    cfg.mu_user = umus
    cfg.phi_user = phis
    cfg.bc.direct_beam_flux = float(prob["beam"])
    cfg.bc.direct_beam_mu = float(prob["mu0"])
    cfg.bc.direct_beam_phi = 0.0
    cfg.bc.isotropic_flux_top = 0.0
    cfg.bc.surface_albedo = float(prob["albedo"])
    # 0 disables the early exit of the azimuthal series: all nstr modes.
    cfg.accuracy_fourier_series = 0.0

    res = disortpp.DisortSolver().solve(cfg)
    inten = res.intensity  # [tau][umu][phi]
    radiance = [[inten[t][umus.index(u)][phis.index(p)] for (u, p) in dirs] for t in range(len(taus))]
    json.dump({
        "radiance": radiance,
        "e_down": list(res.flux_down),
        "e_up": list(res.flux_up),
        "e_direct": list(res.flux_direct_beam),
    }, sys.stdout)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
