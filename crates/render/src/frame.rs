//! The GPU packing of a scene's [`World`]: the frame uniforms, per-band
//! constants and lights the shaders read.

use bytemuck::Zeroable;
use undersea_scene::devices::PortKind;
use undersea_scene::scene::SkyModel;
use undersea_scene::Scene;
use undersea_world::geometry::{camera_basis, rig_to_world};
use undersea_world::World;

use crate::context::GpuError;

pub use crate::gpu_types::{BandConst, FrameParams, LightGpu, MAX_BANDS};
use crate::gpu_types::{Caustics, Housing, Image, LightField, March, Medium, Sky, Sun, Surface, Terrain, View};
pub use undersea_world::OPAQUE_TAU;

/// Most cascades of the sea the GPU surface and caustics sum (the coarse one and the fine one).
pub const MAX_GPU_CASCADES: usize = 2;

/// The longest ray the water pass's surface search follows [m].
pub const MAX_RAY_M: f64 = 400.0;

/// The floor's GPU constants (shared by the water pass and the caustics
/// photons): the world's [`undersea_world::Floor`], the reference's floor, packed.
pub fn terrain_gpu(f: &undersea_world::Floor) -> Terrain {
    let (bottom, top) = f.band_m();
    let hm = f.heightmap.as_deref();
    Terrain {
        depth_m: f.depth_m,
        relief_m: f.relief_m,
        feature_m: f.feature_m,
        rock_density: f.rock_density,
        rock_radius_m: f.rock_radius_m,
        seed: f.seed,
        kind: if hm.is_some() { 2 } else { f.sdf as u32 },
        _pad0: 0,
        hm_origin_xz: hm.map_or([0.0; 2], |h| h.origin_m),
        hm_cell_m: hm.map_or([1.0; 2], |h| h.cell_m),
        hm_size: hm.map_or([1; 2], |h| [h.nx as u32, h.nz as u32]),
        hm_skirt_m: hm.map_or(1.0, |h| h.skirt_m()),
        hm_grad_bound: hm.map_or(0.0, |h| h.grad_bound_with_skirt(-f.depth_m)),
        bottom_m: bottom as f32,
        top_m: top as f32,
        hm_tiles: hm.map_or([1; 2], |h| [h.tiles[0] as u32, h.tiles[1] as u32]),
    }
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
        let n_w = world.ior;
        let [basis0, basis1, basis2] = sky.basis();
        let preetham = &sky.preetham;
        let f0 = |c: &[f64; 5]| undersea_optics::sky::perez(c, 0.0, preetham.sun_zenith_rad);
        let pz = |c: &[f64; 5]| [[c[0] as f32, c[1] as f32, c[2] as f32, c[3] as f32], [c[4] as f32, 0.0, 0.0, 0.0]];
        let surface = &scene.water.surface;
        if surface.cascades > MAX_GPU_CASCADES {
            return Err(GpuError::Unsupported { field: "water.surface.cascades".into(), message: format!("the real-time renderer draws 1 to {MAX_GPU_CASCADES} cascades (the reference traces up to 4), got {}", surface.cascades) });
        }
        let f32x3 = |v: [f64; 3]| v.map(|x| x as f32);
        let params = FrameParams {
            view: View { position_m: [0.0; 3], tan_half_vfov: 0.0, forward: [0.0; 3], max_ray_m: MAX_RAY_M as f32, right: [0.0; 3], _pad0: 0.0, up: [0.0; 3], _pad1: 0.0 },
            image: Image {
                width: r.width,
                height: r.height,
                band_count: nb as u32,
                march_steps: r.march_steps,
                light_count: scene.lights.len() as u32,
                forward_blur: scene.render.forward_scatter_blur as u32,
                _pad0: 0,
                _pad1: 0,
            },
            sun: Sun { dir: f32x3(sun.dir), cos_radius: sun.cos_radius as f32, dir_water: f32x3(sun.dir_water), cos_water: sun.cos_water as f32 },
            sky: Sky {
                perez_y: pz(&preetham.coeffs[0]),
                perez_x: pz(&preetham.coeffs[1]),
                perez_yc: pz(&preetham.coeffs[2]),
                zenith: f32x3(preetham.zenith),
                f0_y: f0(&preetham.coeffs[0]) as f32,
                f0_x: f0(&preetham.coeffs[1]) as f32,
                f0_yc: f0(&preetham.coeffs[2]) as f32,
                uniform: (scene.sky.model != SkyModel::Preetham) as u32,
                uniform_radiance: scene.sky.radiance as f32,
            },
            medium: Medium {
                depth_step_m: tables.header.depth_step_m,
                max_depth_m: tables.header.max_depth_m,
                depth_count: tables.header.depth_count,
                phase_count: tables.header.phase_count,
                ior: n_w as f32,
                forward_share: world.forward_share as f32,
                multiple_scattering: scene.render.multiple_scattering as u32,
                _pad0: 0.0,
            },
            surface: Surface {
                patch_m: if surface.wind_mps > 0.0 { surface.patch_m as f32 } else { 0.0 },
                resolution: surface.resolution as u32,
                fine_patch_m: if undersea_world::drawn_cascades(surface) == 2 { (surface.patch_m / surface.cascade_ratio) as f32 } else { 0.0 },
                fine_resolution: surface.resolution as u32,
            },
            terrain: terrain_gpu(&world.floor),
            caustics: Caustics { map_origin_xz: [0.0; 2], period_m: surface.patch_m as f32, enabled: 0, volume_origin_xz: [0.0; 2], slice_spacing_m: 0.0, slices: 0, near_origin_xz: [0.0; 2], near_size_m: 0.0, near_enabled: 0, window_origin_xz: [0.0; 2], window_size_m: 0.0, window_enabled: 0 },
            march: March { jitter: 0.0, scramble: 0.0, shaft_fade: 0.0, opaque_distance_m: world.opaque_distance_m as f32 },
            housing: Housing { port: scene.camera.housing.port as u32, distance_m: 0.0, glass_thickness_m: 0.0, glass_ior: 0.0, dome_centre_m: [0.0; 3], _pad0: 0.0 },
            light_field: LightField { depth_step_m: 0.0, depth_count: 0, groups: 0, _pad0: 0 },
            meshes: crate::objects::meshes(&world),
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
        let f32x3 = |v: [f64; 3]| v.map(|x| x as f32);
        let params = &mut self.params;
        let view = &mut params.view;
        view.position_m = f32x3(cam.position_m);
        view.tan_half_vfov = (cam.vfov_deg.to_radians() / 2.0).tan() as f32;
        (view.forward, view.right, view.up) = (f32x3(fwd), f32x3(right), f32x3(up));
        let h = &cam.housing;
        let rig = |v: [f64; 3]| rig_to_world(cam.yaw_deg, cam.pitch_deg, v);
        params.housing.distance_m = match h.port {
            PortKind::Dome => h.dome_radius_m as f32,
            _ => h.port_distance_m as f32,
        };
        (params.housing.glass_thickness_m, params.housing.glass_ior) = (h.glass_thickness_m as f32, h.glass_ior as f32);
        let off = rig(h.dome_offset_m);
        params.housing.dome_centre_m = std::array::from_fn(|k| (cam.position_m[k] + off[k]) as f32);
        self.lights = self.world.lights.placed(cam).iter().map(|l| {
            let mut intensity = [[0.0f32; 4]; MAX_BANDS / 4];
            for (b, v) in l.intensity_w_sr_nm.iter().enumerate() {
                intensity[b / 4][b % 4] = *v as f32;
            }
            LightGpu { position_m: f32x3(l.position_m), cos_outer: l.cos_outer as f32, axis: f32x3(l.axis), cos_inner: l.cos_inner as f32, intensity }
        }).collect();
        if self.lights.is_empty() {
            self.lights.push(LightGpu::zeroed());
        }
        let (sun, sun_w, r_sun) = (self.world.sun.dir, self.world.sun.dir_water, self.world.sun.fresnel_r);
        let cos_w = -sun_w[1];
        let n_w = scene.water.ior;
        let surface = &scene.water.surface;
        params.caustics = Caustics { map_origin_xz: [0.0; 2], period_m: surface.patch_m as f32, enabled: 0, volume_origin_xz: [0.0; 2], slice_spacing_m: 0.0, slices: 0, near_origin_xz: [0.0; 2], near_size_m: 0.0, near_enabled: 0, window_origin_xz: [0.0; 2], window_size_m: 0.0, window_enabled: 0 };
        let light = undersea_world::light_patch(scene).filter(|_| scene.caustics.surface);
        self.caustics = if let Some((light_side_m, light_n)) = light {
            use crate::passes::caustics::{CausticsSetup, PhotonGrid, PhotonParams, SplatParams, VolumeParams};
            // One period of the sea's finest cascade (`undersea_world::light_patch`).
            let l = light_side_m;
            let origin = [(cam.position_m[0] / l).floor() * l, (cam.position_m[2] / l).floor() * l];
            // A flat surface shifts the pattern by the refracted sun's horizontal run to the base depth.
            let run = self.world.floor.mean_depth_m().max(0.0) / cos_w;
            let map_origin = [origin[0] + sun_w[0] * run, origin[1] + sun_w[2] * run];
            (params.caustics.map_origin_xz, params.caustics.period_m, params.caustics.enabled) = ([map_origin[0] as f32, map_origin[1] as f32], l as f32, 1);
            let toward_sun = [sun[0] as f32, sun[1] as f32, sun[2] as f32];
            let t_flat = (1.0 - r_sun) as f32;
            let c = &scene.caustics;
            let slices = if c.volume { c.volume_slices } else { 0 };
            let spacing = c.volume_depth_m / c.volume_slices.max(1) as f64;
            (params.caustics.volume_origin_xz, params.caustics.slice_spacing_m, params.caustics.slices) = ([origin[0] as f32, origin[1] as f32], spacing as f32, slices);
            let grid = |cells: u32| PhotonGrid { origin_xz_m: [origin[0] as f32, origin[1] as f32], period_m: l as f32, cells };
            let photon_params = |cells: u32| PhotonParams {
                toward_sun,
                ior_water: n_w as f32,
                grid: grid(cells),
                ocean_n: light_n as u32,
                with_coarse: 0,
                coarse_patch_m: surface.patch_m as f32,
                coarse_n: surface.resolution as u32,
                fine_patch_m: l as f32,
                first_photon: 0,
                _pad1: 0,
                _pad2: 0,
                terrain: params.terrain,
            };
            // A floor map of side `side` [m] at `corner`, splatting the photons of `grid`.
            let splat = |grid: PhotonGrid, corner: [f64; 2], side: f64, periodic: bool| SplatParams {
                toward_sun,
                flat_transmittance: t_flat,
                grid,
                map_origin_xz_m: [corner[0] as f32, corner[1] as f32],
                map_texel_m: (side / c.map_resolution as f64) as f32,
                max_compression: c.max_compression as f32,
                map_size_m: side as f32,
                periodic: periodic as u32,
                _pad0: 0,
                _pad1: 0,
            };
            // The near map: a window of side `near_map_m` about the camera over
            // the whole sea (every cascade, not tiled). Its photons start a
            // quarter of the side wider (the runs to floor points off the base
            // depth), on a lattice fixed in the world so that the pattern stays
            // put as the camera moves; the map lies where a flat surface would
            // put them at the base depth.
            let near = (c.near_map_m > 0.0).then(|| {
                let side = c.near_map_m;
                let spacing_m = side / c.photon_grid as f64;
                let cells = c.photon_grid + c.photon_grid / 4;
                let shift = [sun_w[0] * run, sun_w[2] * run];
                let half = cells as f64 * spacing_m / 2.0;
                let start = [((cam.position_m[0] - shift[0] - half) / spacing_m).floor() * spacing_m, ((cam.position_m[2] - shift[1] - half) / spacing_m).floor() * spacing_m];
                let margin = (cells - c.photon_grid) as f64 * spacing_m / 2.0;
                let near_origin = [start[0] + shift[0] + margin, start[1] + shift[1] + margin];
                let grid = PhotonGrid { origin_xz_m: [start[0] as f32, start[1] as f32], period_m: (cells as f64 * spacing_m) as f32, cells };
                (params.caustics.near_origin_xz, params.caustics.near_size_m, params.caustics.near_enabled) = ([near_origin[0] as f32, near_origin[1] as f32], side as f32, 1);
                let trace = PhotonParams { grid, with_coarse: (surface.cascades > 1) as u32, ..photon_params(cells) };
                (trace, splat(grid, near_origin, side, false))
            });
            // The volume window: a square of side `volume_window_m` about the
            // point where the sun's beam to the camera entered the sea, its
            // beams traced through the whole sea (every cascade, not tiled),
            // started an eighth of the side wider (the beams' tilts) on a
            // lattice of coarse cells fixed in the world; each slice's map
            // lies where a flat surface would carry the window to its depth.
            let fine_beams = c.volume_photon_grid * c.volume_tessellation;
            let periodic_photons = (fine_beams + 1) * (fine_beams + 1);
            // One cascade: the periodic slices already hold the whole sea.
            let window = (slices > 0 && c.volume_window_m > 0.0 && surface.cascades > 1).then(|| {
                let side = c.volume_window_m;
                let cell_m = side / c.volume_photon_grid as f64;
                let cells = c.volume_photon_grid + c.volume_photon_grid / 8;
                let run_cam = (-cam.position_m[1]).max(0.0) / cos_w;
                let entry = [cam.position_m[0] - sun_w[0] * run_cam, cam.position_m[2] - sun_w[2] * run_cam];
                let half = cells as f64 * cell_m / 2.0;
                let start = [((entry[0] - half) / cell_m).floor() * cell_m, ((entry[1] - half) / cell_m).floor() * cell_m];
                let margin = (cells - c.volume_photon_grid) as f64 * cell_m / 2.0;
                let corner = [start[0] + margin, start[1] + margin];
                (params.caustics.window_origin_xz, params.caustics.window_size_m, params.caustics.window_enabled) = ([corner[0] as f32, corner[1] as f32], side as f32, 1);
                let grid = PhotonGrid { origin_xz_m: [start[0] as f32, start[1] as f32], period_m: (cells as f64 * cell_m) as f32, cells };
                let beams = PhotonParams { grid: PhotonGrid { cells: cells * c.volume_tessellation, ..grid }, with_coarse: 1, first_photon: periodic_photons, ..photon_params(0) };
                (grid, corner, side, beams)
            });
            let slice = |k: u32, grid: PhotonGrid, corner: [f64; 2], side: f64, periodic: bool| {
                let depth = k as f64 * spacing;
                let run = depth / cos_w;
                VolumeParams {
                    toward_sun,
                    flat_transmittance: t_flat,
                    grid,
                    max_tessellation: c.volume_tessellation,
                    max_compression: c.max_compression as f32,
                    depth_m: depth as f32,
                    texel_m: (side / c.volume_map_resolution as f64) as f32,
                    map_origin_xz_m: [(corner[0] + sun_w[0] * run) as f32, (corner[1] + sun_w[2] * run) as f32],
                    // The camera's part and the record offsets are written per frame (CausticsPass::prepare).
                    pixel_angle_rad: 0.0,
                    extra_capacity: 0,
                    camera_m: [0.0; 3],
                    max_subdivisions: 0,
                    first_record: 0,
                    first_photon: if periodic { 0 } else { periodic_photons },
                    periodic: periodic as u32,
                    _pad0: 0,
                }
            };
            let mut volume_params: Vec<VolumeParams> = (1..=slices).map(|k| slice(k, grid(c.volume_photon_grid), origin, l, true)).collect();
            if let Some((g, corner, side, _)) = &window {
                volume_params.extend((1..=slices).map(|k| slice(k, *g, *corner, *side, false)));
            }
            Some(CausticsSetup {
                photon_params: photon_params(c.photon_grid),
                splat_params: splat(grid(c.photon_grid), map_origin, l, true),
                near,
                beam_params: photon_params(fine_beams),
                window_beam_params: window.map(|w| w.3),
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
