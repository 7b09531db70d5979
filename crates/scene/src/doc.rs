//! Comments for every scene key, used by `undersea scene --print-default`.
//! A test checks that every key the default scene serialises has one.

use crate::scene::Scene;

pub const KEY_DOCS: &[(&str, &str)] = &[
    ("schema_version", "scene file format version"),
    ("camera.position_m", "[x, y, z] in metres, y up, mean sea surface at y = 0 (negative y is under water)"),
    ("camera.yaw_deg", "heading: 0 looks along +x, 90 along +z"),
    ("camera.pitch_deg", "+ looks up, 90 straight up, -90 straight down"),
    ("camera.vfov_deg", "vertical field of view"),
    ("camera.housing.port", "\"none\" (bare pinhole), \"flat\" (plane window: air, glass, water) or \"dome\" (spherical shell)"),
    ("camera.housing.port_distance_m", "flat port: pinhole to the glass's inner face along the view [m]"),
    ("camera.housing.glass_thickness_m", "port glass thickness [m]"),
    ("camera.housing.glass_ior", "port glass refractive index (BK7 1.517, acrylic 1.49)"),
    ("camera.housing.dome_radius_m", "dome port: inner radius of the shell [m]"),
    ("camera.housing.dome_offset_m", "dome port: the dome's centre from the pinhole, [right, up, forward] [m] (0 = centred: no refraction)"),
    ("camera.sensor.response", "\"cie-xyz\" (colorimetric) or a measured camera: \"canon-5d-mark-ii\", \"nikon-d5100\", \"point-grey-grasshopper2\" (Jiang et al. 2013)"),
    ("camera.sensor.vignetting", "share of the natural cos^4 falloff of the field angle applied to the image (0-1)"),
    ("camera.sensor.noise", "shot (Poisson) and read (Gaussian) noise on the exposed image: true or false"),
    ("camera.sensor.full_well_e", "electrons at the exposure's white (sets the shot noise)"),
    ("camera.sensor.read_noise_e", "read noise [electrons rms]"),
    ("camera.sensor.seed", "seed of the noise"),
    ("camera.path", "optional [[camera.path]] keys (time_s, position_m, yaw_deg, pitch_deg): video frames and stills at render.time_s put the camera on it"),
    ("sun.zenith_deg", "solar zenith angle above the surface (0 = overhead, up to 89)"),
    ("sun.azimuth_deg", "direction toward the sun: 0 = +x, 90 = +z"),
    ("sun.irradiance", "sky.model = \"uniform\" only: beam-normal sun irradiance above the surface (relative units)"),
    ("sky.model", "\"preetham\" (Preetham et al. 1999, spectral), \"uniform\" (constant sky for validation) or \"none\" (no daylight: lights only)"),
    ("sky.turbidity", "Preetham turbidity (1.7 very clear to 10 hazy)"),
    ("sky.spectrum", "sky.model = \"uniform\" only: \"d65\" or \"flat\" spectral shape of sun and sky"),
    ("sky.radiance", "sky.model = \"uniform\" only: constant sky radiance (same relative units as sun.irradiance)"),
    ("water.ior", "refractive index of sea water (critical angle asin(1/ior), 48.3 deg for 1.34)"),
    ("water.surface.resolution", "FFT grid N (power of two, 16-2048)"),
    ("water.surface.patch_m", "side of the periodic wave patch [m]"),
    ("water.surface.wind_mps", "wind speed 10 m above the sea [m/s]; 0 = flat surface"),
    ("water.surface.wind_dir_deg", "direction the wind blows toward: 0 = +x, 90 = +z"),
    ("water.surface.spectrum", "\"jonswap\" (Horvath 2015) or \"phillips\" (Tessendorf)"),
    ("water.surface.fetch_km", "JONSWAP fetch [km] (growth stops at full development)"),
    ("water.surface.depth_m", "water depth for finite-depth waves and TMA [m] (omit for deep water)"),
    ("water.surface.choppiness", "horizontal displacement scale u (0 = none)"),
    ("water.surface.swell", "0 = wind sea to 1 = long-crested swell"),
    ("water.surface.jonswap_alpha", "\"growth-law\" or \"hasselmann-regression\" (see docs/ocean.md)"),
    ("water.surface.seed", "seed of the random wave phases"),
    ("water.surface.cascades", "number of wave cascades, L, L/r, …: the real-time renderer draws 1 or 2 (the finest, default 8 m at 256², holds the decimetre waves that focus light in the top metres), the reference up to 4"),
    ("water.surface.cascade_ratio", "size ratio between cascades"),
    ("water.optics.preset", "named water type (undersea optics --list-presets); exclusive with chl_* (a --set of one clears the other)"),
    ("water.optics.chl_mg_m3", "background chlorophyll C0 [mg/m^3]"),
    ("water.optics.chl_peak_mg_m2", "column amount h of the chlorophyll peak [mg/m^2]"),
    ("water.optics.chl_peak_depth_m", "depth of the chlorophyll peak [m]"),
    ("water.optics.chl_peak_width_m", "standard deviation of the chlorophyll peak [m]"),
    ("water.optics.phytoplankton", "\"morel\" (default) or \"bricaud\" phytoplankton absorption"),
    ("water.optics.particle_phase", "\"petzold\" or \"henyey-greenstein\""),
    ("water.optics.particle_g", "Henyey-Greenstein asymmetry g (with particle_phase = \"henyey-greenstein\")"),
    ("water.optics.band_count", "spectral bands over 400-700 nm (3-128; 16 by default)"),
    ("terrain.kind", "\"flat\" (a floor at depth_m), \"sdf\" (fBM relief and rocks around depth_m) or \"heightmap\" (measured bathymetry from terrain.heightmap, relief and rocks on top, the sdf floor around it)"),
    ("terrain.depth_m", "floor depth, or the base depth of the SDF terrain [m]"),
    ("terrain.albedo", "Lambertian albedo: a number 0-1 or \"sand\", \"rock\", \"white\""),
    ("terrain.relief_m", "sdf, heightmap: amplitude of the fBM relief [m] (on top of a heightmap: its detail; 0 for none)"),
    ("terrain.feature_size_m", "sdf: horizontal size of the largest relief features [m]"),
    ("terrain.rock_density", "sdf, heightmap: fraction of grid cells holding a rock (0-1)"),
    ("terrain.rock_radius_m", "sdf: typical rock radius [m]"),
    ("terrain.seed", "sdf: seed of the relief and rocks"),
    ("terrain.heightmap", "heightmap: elevation file [m, negative below the sea surface]: .npy (2-D float32/float64), 16-bit grey .png (with heightmap_range_m) or float GeoTIFF .tif (its no-data cells filled from their neighbours); relative to the scene file"),
    ("terrain.heightmap_extent_m", "heightmap: [x, z] size of the grid [m] (first and last samples on its edges)"),
    ("terrain.heightmap_origin_m", "heightmap: [x, z] of its corner of smallest x and z [m] (row 0 at this z)"),
    ("terrain.heightmap_range_m", "heightmap (.png): [min, max] elevations [m] of grey 0 and 65535"),
    ("caustics.surface", "surface caustics on the floor: true or false"),
    ("caustics.photon_grid", "photons per side of the photon grid over one wave period (8-2048)"),
    ("caustics.near_map_m", "side of the camera-centred floor caustics map traced through every cascade [m] (0-256; 0 = none): map_resolution texels, the filaments a near camera resolves"),
    ("caustics.map_resolution", "texels per side of the caustics map over one floor period (16-4096)"),
    ("caustics.max_compression", "largest compression ratio a caustic triangle may carry (focal points)"),
    ("caustics.volume", "volumetric caustics (god rays) from the same photons: true or false"),
    ("caustics.volume_slices", "depth slices of the light beams (1-64)"),
    ("caustics.volume_depth_m", "depth down to which the beams are sliced [m]"),
    ("caustics.volume_map_resolution", "texels per side of each slice (16-4096)"),
    ("caustics.volume_photon_grid", "photons per side of the coarse beam grid of the god rays (8-2048)"),
    ("caustics.volume_tessellation", "most subdivisions per side of one beam, chosen by compression and on-screen size (1-8; 1 = none)"),
    ("caustics.volume_window_m", "side of the camera-centred window of the god-ray slices traced through every cascade [m] (0-256; 0 = none; unused with one cascade): the shafts of the longer waves; the periodic slices of the finest cascade beyond it"),
    ("caustics.denoise_radius_px", "radius of the edge-aware (depth/normal) screen filter of the floor caustics (0-8 px; 0 = off)"),
    ("render.width", "image width [pixels]"),
    ("render.height", "image height [pixels]"),
    ("render.march_steps", "steps of the view-ray integration of the water volume"),
    ("render.exposure_ev", "exposure EV100: pixel = luminance / (1.2 * 2^EV) before tone mapping (manual; see auto_exposure)"),
    ("render.auto_exposure", "meter the exposure from the image's log-average luminance (EV100 = log2(L_avg * 100 / 12.5), a reflected-light meter) instead of exposure_ev; true or false (default false: radiometric stills)"),
    ("render.exposure_compensation_ev", "with auto_exposure: stops brighter (+) or darker (-) than metered, -10 to 10"),
    ("render.exposure_adaptation_s", "with auto_exposure, in the viewer and videos: time constant of the exposure following the meter (0-60 s; 0 = at once)"),
    ("render.tonemap", "display transform: agx (default: log encoding and sigmoid, highlights desaturate to white), pbr-neutral (Khronos PBR Neutral), aces-fitted (Narkowicz's per-channel ACES fit, the curve before 2026-12)"),
    ("render.time_s", "time of the waves [s]"),
    ("render.temporal_frames", "history length of the temporal accumulation in the viewer and videos (1-256; 1 = off)"),
    ("render.still_frames", "frames a still image accumulates, jittered view-ray march (1-256)"),
    ("render.viewer_scale", "internal resolution of the interactive viewer relative to its image area (0.1-1)"),
    ("render.forward_scatter_deg", "particle scattering within this angle of a view ray stays on it: the view attenuates by c - F b_p (0 = beam attenuation c, the thesis; 0-20)"),
    ("render.multiple_scattering", "the diffuse (multiple-scattering) term of the water; false = single scattering only, for validation"),
    ("render.forward_scatter_blur", "blur the forward-scattered share of each pixel's direct signal by its small-angle spread (Jaffe-McGlamery forward component; uses forward_scatter_deg); true or false"),
    ("render.viewer_preview", "viewer: while the view changes on a device too slow for the full frame (> 100 ms), show a cheaper preview (half resolution, 8 bands, 4 steps, no god rays)"),
    ("lights.kind", "\"point\" or \"spot\""),
    ("lights.mount", "\"world\" or \"rig\" (on the camera: position [right, up, forward] from the pinhole, aim relative to the view)"),
    ("lights.position_m", "world [x, y, z] or rig [right, up, forward] [m]"),
    ("lights.yaw_deg", "aim heading (world as the camera's; rig: + to the right of the view)"),
    ("lights.pitch_deg", "aim elevation (+ up)"),
    ("lights.inner_cone_deg", "spot: half-angle of full intensity"),
    ("lights.outer_cone_deg", "spot: half-angle beyond which it is dark (smooth between)"),
    ("lights.luminous_flux_lm", "total luminous flux [lm]"),
    ("lights.spectrum", "\"blackbody\" (temperature_k) or a CIE LED illuminant: \"led-b1\" ... \"led-b5\", \"led-bh1\", \"led-rgb1\", \"led-v1\", \"led-v2\""),
    ("lights.temperature_k", "blackbody temperature [K]"),
    ("objects", "optional [[objects]] tables: glTF 2.0 meshes placed in the world (docs/scenes.md)"),
    ("objects.file", "a .gltf (with its buffers), .glb, .obj (with its .mtl) or .stl (binary or ASCII) file; relative to the scene file's folder"),
    ("objects.position_m", "where the asset's origin goes, world [x, y, z] [m]"),
    ("objects.rotation_deg", "[yaw, pitch, roll]: the asset's front (+z) looks as a camera with this yaw and pitch, then rolls about it"),
    ("objects.scale", "uniform scale of the asset (1 = its own metres)"),
    ("objects.label", "semantic class (free text): one id per distinct label in the semantic AOV"),
];

/// The default scene as TOML with a comment above every key.
pub fn commented_default() -> String {
    let text = Scene::default().to_toml();
    let mut section = String::new();
    let mut out = String::from("# Undersea scene file: every field with its default. Units are in the names.\n# Load with `undersea render --scene FILE`; override with `--set KEY=VALUE`.\n\n");
    for line in text.lines() {
        let t = line.trim();
        if t.starts_with('[') {
            section = t.trim_matches(|c| c == '[' || c == ']').to_string();
        } else if let Some((k, _)) = t.split_once(" = ") {
            let key = if section.is_empty() { k.to_string() } else { format!("{section}.{k}") };
            if let Some((_, doc)) = KEY_DOCS.iter().find(|(p, _)| *p == key) {
                out.push_str(&format!("# {doc}\n"));
            }
        }
        out.push_str(line);
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_default_key_is_documented_and_the_output_parses() {
        let text = super::commented_default();
        let lines: Vec<&str> = text.lines().collect();
        for (i, l) in lines.iter().enumerate() {
            if l.contains(" = ") && !l.starts_with('#') {
                assert!(i > 0 && lines[i - 1].starts_with('#'), "undocumented key: {l}");
            }
        }
        let back: crate::Scene = toml::from_str(&text).unwrap();
        assert_eq!(back, crate::Scene::default());
    }
}
