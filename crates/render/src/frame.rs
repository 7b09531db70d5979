//! The GPU packing of a scene's [`World`]: the frame uniforms, per-band
//! constants and lights the shaders read.

use bytemuck::{Pod, Zeroable};
use undersea_scene::devices::PortKind;
use undersea_scene::scene::{SkyModel, TerrainKind};
use undersea_scene::Scene;
use undersea_world::geometry::{camera_basis, rig_to_world};
use undersea_world::World;

use crate::context::GpuError;

/// Most spectral bands the shaders carry.
pub const MAX_BANDS: usize = 32;

/// The frame uniforms (WGSL `FrameParams`; layout checked with naga in tests).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct FrameParams {
    /// Camera position [m] and tan(vfov/2).
    pub camera_pos: [f32; 4],
    /// Camera forward (w: the multiple-scattering term on, 1, or off, 0), right
    /// (w: the surface's diffuse reflectance from below, `fresnel::diffuse_reflectance`), up
    /// (w: the particle phase function's backscatter share B = P(Θ > 90°)).
    pub camera_fwd: [f32; 4],
    pub camera_right: [f32; 4],
    pub camera_up: [f32; 4],
    /// Unit vector toward the sun (above water); w = cos of the sun's angular radius.
    pub sun_dir: [f32; 4],
    /// Propagation direction of the refracted sun in water (pointing down); w = cos θ_w.
    pub sun_dir_water: [f32; 4],
    /// width, height, band_count, march_steps
    pub image: [u32; 4],
    /// depth_count, phase_count, terrain kind (0 flat, 1 sdf), sky model (0 Preetham, 1 uniform)
    pub counts: [u32; 4],
    /// depth_step_m, max_depth_m, water ior, surface patch_m (0 = flat surface)
    pub tables: [f32; 4],
    /// terrain depth_m, relief_m, feature_size_m, rock_density
    pub terrain: [f32; 4],
    /// rock_radius_m, terrain seed (as f32), sky radiance (uniform model), max ray distance [m]
    pub terrain2: [f32; 4],
    /// Perez coefficients A–E for Y, x, y (rows) and zenith (Y cd/m², x, y) in the last.
    pub perez_y: [[f32; 4]; 2],
    pub perez_x: [[f32; 4]; 2],
    pub perez_yc: [[f32; 4]; 2],
    /// zenith Y, x, y, and F(0, θs) for Y
    pub zenith: [f32; 4],
    /// F(0, θs) for x, y; resolution of the surface textures; the particle
    /// phase function's share within `render.forward_scatter_deg` (the view's
    /// attenuation is c − w·b_p)
    pub zenith2: [f32; 4],
    /// Caustics map: floor origin x, z [m], period [m], enabled (1) or not (0).
    pub caustics: [f32; 4],
    /// Volumetric caustics: photon-grid origin x, z [m], slice spacing [m], slices (0 = off).
    pub caustics_volume: [f32; 4],
    /// View-ray march offset of this frame in [0, 1), per-pixel scramble (0 or 1),
    /// shaft fade for steps longer than the slice spacing (1 without temporal accumulation, else 0), unused.
    pub jitter: [f32; 4],
    /// Port kind (0 none, 1 flat, 2 dome), number of lights, forward-scatter blur on (1) — the
    /// water pass then writes τ_f into the image formation — , 0.
    pub devices: [u32; 4],
    /// Flat port: pinhole-to-glass distance [m] (dome: inner radius); glass thickness [m]; glass ior; 0.
    pub housing: [f32; 4],
    /// Dome port: the dome's centre (world, m); 0.
    pub dome_centre: [f32; 4],
    /// The light-field table (`light_field.rs`): depth step [m], depth samples, band groups, 0.
    pub light_field: [f32; 4],
    /// The view march: the distance beyond which every band is opaque (the view's
    /// optical depth exceeds [`OPAQUE_TAU`] in the clearest band at its clearest depth) [m]; 0, 0, 0.
    pub march: [f32; 4],
}

pub use undersea_world::OPAQUE_TAU;

/// One artificial light (WGSL `LightGpu`, a storage buffer of `lights.len()` entries, at least one).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct LightGpu {
    /// World position [m]; w = cos of the outer cone half-angle (−1 for a point light).
    pub position: [f32; 4],
    /// World unit aim; w = cos of the inner cone half-angle.
    pub axis: [f32; 4],
    /// Axial radiant intensity per band [W/(sr·nm)] (4 bands per vec4).
    pub intensity: [[f32; 4]; MAX_BANDS / 4],
}

/// Per-band constants (WGSL `BandConst`, a storage buffer indexed by band).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct BandConst {
    /// Beam-normal sun irradiance above the surface [W/(m²·nm)].
    pub sun_beam: f32,
    /// Sun radiance inside its disk [W/(m²·sr·nm)].
    pub sun_radiance: f32,
    /// Downwelling irradiance just below a flat surface from the sun and from the sky [W/(m²·nm)].
    pub ed_sun_below: f32,
    pub ed_sky_below: f32,
    pub albedo: f32,
    /// Band XYZ weights [nm].
    pub xyz_x: f32,
    pub xyz_y: f32,
    pub xyz_z: f32,
    /// Band-averaged CIE daylight basis S0, S1, S2; for the uniform sky S0 is its shape.
    pub basis0: f32,
    pub basis1: f32,
    pub basis2: f32,
    /// Mean cosine of the refracted sky's unscattered light (same in every band, `SkyCone`).
    pub sky_mean_cos: f32,
    /// The CIE ȳ weight [nm] (the sky's luminance; xyz_* are the sensor's weights).
    pub cie_y: f32,
}

/// CPU-side frame description: the scene's [`World`] and its GPU packing.
pub struct Frame {
    pub params: FrameParams,
    /// Photon grid and splat setup of the surface caustics (None when off or flat).
    pub caustics: Option<crate::passes::caustics::CausticsSetup>,
    pub band_consts: Vec<BandConst>,
    /// This view's lights in world space (uploaded per frame; one zeroed entry when there are none).
    pub lights: Vec<LightGpu>,
    /// The scene resolved on the CPU (f64): bands, optics tables, sun and sky, floor, sensor, lights.
    pub world: World,
}

impl Frame {
    pub fn new(scene: &Scene, max_texture_dimension: u32) -> Result<Self, GpuError> {
        let r = &scene.render;
        for (field, v) in [("render.width", r.width), ("render.height", r.height)] {
            if v > max_texture_dimension {
                return Err(GpuError::Unsupported { field: field.into(), message: format!("{v} exceeds this adapter's largest texture ({max_texture_dimension} pixels)") });
            }
        }
        let world = World::new(scene).map_err(|e| GpuError::Unsupported { field: e.field, message: e.message })?;
        Self::from_world(scene, world)
    }

    /// The GPU packing of `world` (built from `scene`).
    pub fn from_world(scene: &Scene, world: World) -> Result<Self, GpuError> {
        let r = &scene.render;
        let nb = world.bands.count();
        if nb > MAX_BANDS {
            return Err(GpuError::Unsupported { field: "water.optics.band_count".into(), message: format!("the renderer carries at most {MAX_BANDS} bands") });
        }
        let tables = &world.tables;
        let (sun, sky) = (&world.sun, &world.sky);
        let t = &scene.terrain;
        let n_w = world.ior;
        let sky_cone = undersea_optics::gpu_tables::SkyCone::new(n_w);
        let [basis0, basis1, basis2] = sky.basis();
        let preetham = &sky.preetham;
        let f0 = |c: &[f64; 5]| undersea_optics::sky::perez(c, 0.0, preetham.sun_zenith_rad);
        let pz = |c: &[f64; 5]| [[c[0] as f32, c[1] as f32, c[2] as f32, c[3] as f32], [c[4] as f32, 0.0, 0.0, 0.0]];
        let v4 = |v: [f64; 3], w: f64| [v[0] as f32, v[1] as f32, v[2] as f32, w as f32];
        let surface = &scene.water.surface;
        let params = FrameParams {
            camera_pos: [0.0; 4],
            camera_fwd: [0.0; 4],
            camera_right: [0.0; 4],
            camera_up: [0.0; 4],
            sun_dir: v4(sun.dir, sun.cos_radius),
            sun_dir_water: v4(sun.dir_water, sun.cos_water),
            image: [r.width, r.height, nb as u32, r.march_steps],
            counts: [tables.header.depth_count, tables.header.phase_count, (t.kind == TerrainKind::Sdf) as u32, (scene.sky.model != SkyModel::Preetham) as u32],
            tables: [tables.header.depth_step_m, tables.header.max_depth_m, n_w as f32, if surface.wind_mps > 0.0 { surface.patch_m as f32 } else { 0.0 }],
            terrain: [t.depth_m as f32, t.relief_m as f32, t.feature_size_m as f32, t.rock_density as f32],
            terrain2: [t.rock_radius_m as f32, t.seed as f32, scene.sky.radiance as f32, 400.0],
            perez_y: pz(&preetham.coeffs[0]),
            perez_x: pz(&preetham.coeffs[1]),
            perez_yc: pz(&preetham.coeffs[2]),
            zenith: [preetham.zenith[0] as f32, preetham.zenith[1] as f32, preetham.zenith[2] as f32, f0(&preetham.coeffs[0]) as f32],
            zenith2: [f0(&preetham.coeffs[1]) as f32, f0(&preetham.coeffs[2]) as f32, surface.resolution as f32, world.forward_share as f32],
            caustics: [0.0, 0.0, surface.patch_m as f32, 0.0],
            caustics_volume: [0.0; 4],
            jitter: [0.0; 4],
            devices: [scene.camera.housing.port as u32, scene.lights.len() as u32, scene.render.forward_scatter_blur as u32, 0],
            housing: [0.0; 4],
            dome_centre: [0.0; 4],
            light_field: [0.0; 4],
            march: [world.opaque_distance_m as f32, 0.0, 0.0, 0.0],
        };
        let band_consts = (0..nb)
            .map(|b| BandConst {
                sun_beam: sun.beam[b] as f32,
                sun_radiance: sun.radiance[b] as f32,
                ed_sun_below: sun.ed_below[b] as f32,
                ed_sky_below: world.sky_ed_below[b] as f32,
                albedo: world.floor_albedo[b] as f32,
                xyz_x: world.sensor_weights[b][0] as f32,
                xyz_y: world.sensor_weights[b][1] as f32,
                xyz_z: world.sensor_weights[b][2] as f32,
                basis0: basis0[b] as f32,
                basis1: basis1[b] as f32,
                basis2: basis2[b] as f32,
                sky_mean_cos: sky_cone.mean_cosine as f32,
                cie_y: world.cie_weights[b][1] as f32,
            })
            .collect();
        let mut frame = Self { params, caustics: None, band_consts, lights: Vec::new(), world };
        frame.set_view(scene);
        Ok(frame)
    }

    /// The camera and the caustics setup (the photon grid follows the camera's
    /// wave period): what changes when only `scene.camera` moved.
    pub fn set_view(&mut self, scene: &Scene) {
        let cam = &scene.camera;
        let [fwd, right, up] = camera_basis(cam.yaw_deg, cam.pitch_deg);
        let v4 = |v: [f64; 3], w: f64| [v[0] as f32, v[1] as f32, v[2] as f32, w as f32];
        let params = &mut self.params;
        params.camera_pos = v4(cam.position_m, (cam.vfov_deg.to_radians() / 2.0).tan());
        params.camera_fwd = v4(fwd, if scene.render.multiple_scattering { 1.0 } else { 0.0 });
        params.camera_right = v4(right, self.world.surface_diffuse_reflectance);
        params.camera_up = v4(up, self.world.particle_backscatter);
        let h = &cam.housing;
        let rig = |v: [f64; 3]| rig_to_world(cam.yaw_deg, cam.pitch_deg, v);
        params.housing = match h.port {
            PortKind::Dome => [h.dome_radius_m as f32, h.glass_thickness_m as f32, h.glass_ior as f32, 0.0],
            _ => [h.port_distance_m as f32, h.glass_thickness_m as f32, h.glass_ior as f32, 0.0],
        };
        let off = rig(h.dome_offset_m);
        params.dome_centre = v4(std::array::from_fn(|k| cam.position_m[k] + off[k]), 0.0);
        self.lights = self.world.lights.placed(cam).iter().map(|l| {
            let mut intensity = [[0.0f32; 4]; MAX_BANDS / 4];
            for (b, v) in l.intensity_w_sr_nm.iter().enumerate() {
                intensity[b / 4][b % 4] = *v as f32;
            }
            LightGpu { position: v4(l.position_m, l.cos_outer), axis: v4(l.axis, l.cos_inner), intensity }
        }).collect();
        if self.lights.is_empty() {
            self.lights.push(LightGpu::zeroed());
        }
        let (sun, sun_w, r_sun) = (self.world.sun.dir, self.world.sun.dir_water, self.world.sun.fresnel_r);
        let cos_w = -sun_w[1];
        let n_w = scene.water.ior;
        let surface = &scene.water.surface;
        let t = &scene.terrain;
        params.caustics = [0.0, 0.0, surface.patch_m as f32, 0.0];
        params.caustics_volume = [0.0; 4];
        self.caustics = if scene.caustics.surface && surface.wind_mps > 0.0 {
            use crate::passes::caustics::{CausticsSetup, PhotonParams, SplatParams, VolumeParams};
            let l = surface.patch_m;
            let origin = [(cam.position_m[0] / l).floor() * l, (cam.position_m[2] / l).floor() * l];
            // A flat surface shifts the pattern by the refracted sun's horizontal run to the base depth.
            let run = t.depth_m / cos_w;
            let map_origin = [origin[0] + sun_w[0] * run, origin[1] + sun_w[2] * run];
            params.caustics = [map_origin[0] as f32, map_origin[1] as f32, l as f32, 1.0];
            let sun4 = [sun[0] as f32, sun[1] as f32, sun[2] as f32, n_w as f32];
            let t_flat = (1.0 - r_sun) as f32;
            let c = &scene.caustics;
            let slices = if c.volume { c.volume_slices } else { 0 };
            let spacing = c.volume_depth_m / c.volume_slices.max(1) as f64;
            params.caustics_volume = [origin[0] as f32, origin[1] as f32, spacing as f32, slices as f32];
            let grid = |cells: u32| [origin[0] as f32, origin[1] as f32, l as f32, cells as f32];
            let photon_params = |cells: u32| PhotonParams {
                sun_dir: sun4,
                grid: grid(cells),
                ocean: [surface.resolution as f32, 0.0, 0.0, 0.0],
                terrain_a: params.terrain,
                terrain_b: [t.rock_radius_m as f32, t.seed as f32, (t.kind == TerrainKind::Sdf) as u32 as f32, 0.0],
            };
            let volume_params = (1..=slices)
                .map(|k| {
                    let depth = k as f64 * spacing;
                    let run = depth / cos_w;
                    VolumeParams {
                        sun_dir: [sun4[0], sun4[1], sun4[2], t_flat],
                        grid: grid(c.volume_photon_grid),
                        tess: [c.volume_tessellation as f32, c.max_compression as f32, depth as f32, (l / c.volume_map_resolution as f64) as f32],
                        map: [(origin[0] + sun_w[0] * run) as f32, (origin[1] + sun_w[2] * run) as f32, 0.0, 0.0],
                        camera: [0.0; 4],
                    }
                })
                .collect();
            Some(CausticsSetup {
                photon_params: photon_params(c.photon_grid),
                splat_params: SplatParams { sun_dir: [sun4[0], sun4[1], sun4[2], t_flat], grid: grid(c.photon_grid), limits: [c.max_compression as f32, map_origin[0] as f32, map_origin[1] as f32, (l / c.map_resolution as f64) as f32] },
                beam_params: photon_params(c.volume_photon_grid * c.volume_tessellation),
                volume_params,
                map_origin_xz: map_origin,
                period_m: l,
                slices,
                slice_spacing_m: spacing,
                volume_resolution: c.volume_map_resolution,
                photon_grid: c.photon_grid,
                map_resolution: c.map_resolution,
                volume_grid: c.volume_photon_grid,
                tessellation: c.volume_tessellation,
            })
        } else {
            None
        };
    }
}
