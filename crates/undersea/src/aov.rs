//! Ground-truth channels beside a rendered image (`undersea render --aov …
//! --aov-dir DIR`), float32 per channel as .npy or OpenEXR (`--aov-format`,
//! crate::exr_io) and a JSON sidecar with the camera intrinsics, extrinsics
//! and the full scene (docs/robotics.md).
//!
//! The geometric channels come from the world point each pixel sees first
//! (the water pass's reprojection output: the floor point under water, the
//! surface point where the ray meets the sea first, or none) and the same
//! surface and floor functions on the CPU:
//! - `depth` [m]: (p − c) · forward, the camera-space z (0 where nothing is hit);
//! - `range` [m]: |p − c| from the pinhole c (0 where nothing is hit);
//! - `normal`: the world unit normal there [H, W, 3] (0 where nothing is hit);
//! - `segmentation`: 0 open water (nothing within the ray's range), 1 sky,
//!   2 sea surface, 3 sand floor, 4 rock (a floor point with rock weight > ½),
//!   5 a mesh object;
//! - `instance`: 0 where no object is seen first, i + 1 where `objects[i]` is;
//! - `semantic`: the id of that object's label (`semantic_ids` in camera.json), 0 for none.
//!
//! `instance` and `semantic` are uint32 (.npy `<u4`, an EXR `Y` channel of
//! uint samples); every other channel is float32. The object each
//! pixel sees first is the water pass's (the triangle it ends the primary view
//! on); its normal is the triangle's interpolated vertex normal at the point.
//! camera.json lists per object its label, semantic id, visible pixel count
//! and 2-D bounding box (pixel edges, [x_min, y_min, x_max, y_max), none when unseen).
//!
//! The photometric channels are the water pass's image formation of the
//! primary view segment, I = J·T + B (Akkaynak & Treibitz 2018), [H, W, 3]:
//! - `transmission`: T per CIE XYZ channel: the band transmittances of the
//!   path weighted by the object's radiance spectrum and the bands' X, Y, Z
//!   weights — the revised model's point: the wide-band attenuation of the
//!   direct signal depends on the object's spectrum (a flat spectrum's where J = 0);
//! - `backscatter`: B, the light scattered into the path (XYZ, W/(m²·sr));
//! - `clean`: J, the radiance leaving the first object toward the camera
//!   (the floor's, or what the surface sends down: window and mirror) — the
//!   scene with the water between camera and object removed (XYZ).
//! In air (camera above the sea) T = 1, B = 0 and J is the image.

use std::path::Path;

use anyhow::Context;
use serde::Serialize;
use undersea_ocean::cascade::OceanState;
use undersea_world::camera_basis;
use undersea_scene::Scene;

use crate::cli::CliError;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Aov {
    Depth,
    Range,
    Normal,
    Segmentation,
    Instance,
    Semantic,
    Transmission,
    Backscatter,
    Clean,
}

const AVAILABLE: &str = "depth, range, normal, segmentation, instance, semantic, transmission, backscatter, clean";

/// The file format of the channels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AovFormat {
    /// NumPy float32 .npy, shape [H, W] or [H, W, 3].
    #[default]
    Npy,
    /// OpenEXR, 32-bit float, one file per channel: `Y`, or `R`, `G`, `B` for 3-vectors.
    Exr,
}

impl AovFormat {
    /// The format named `name` ("npy", "exr"), or an error listing the names.
    pub fn parse(name: &str) -> Result<Self, String> {
        <Self as clap::ValueEnum>::from_str(name, false).map_err(|_| {
            let names: Vec<String> = <Self as clap::ValueEnum>::value_variants().iter().map(|v| format!("{:?}", v.extension())).collect();
            format!("{name:?} is not one of {}", names.join(", "))
        })
    }

    pub fn extension(self) -> &'static str {
        match self {
            Self::Npy => "npy",
            Self::Exr => "exr",
        }
    }

    /// Writes one channel of `shape` in this format.
    pub fn write(self, w: &mut dyn std::io::Write, shape: &[usize], data: &[f32]) -> anyhow::Result<()> {
        match self {
            Self::Npy => Ok(crate::npy::write_f32(w, shape, data)?),
            Self::Exr => crate::exr_io::write_f32(w, shape, data, crate::exr_io::Meaning::Data),
        }
    }

    /// Writes a channel in this format: float32, or uint32 for the id channels.
    pub fn write_channel(self, w: &mut dyn std::io::Write, c: &Channel) -> anyhow::Result<()> {
        if !c.integer {
            return self.write(w, &c.shape, &c.data);
        }
        let ids: Vec<u32> = c.data.iter().map(|&v| v as u32).collect();
        match self {
            Self::Npy => Ok(crate::npy::write_u32(w, &c.shape, &ids)?),
            Self::Exr => Ok(w.write_all(&crate::exr_io::encode_u32(&c.shape, &ids)?)?),
        }
    }
}

pub const SEGMENT_OPEN_WATER: f32 = 0.0;
pub const SEGMENT_SKY: f32 = 1.0;
pub const SEGMENT_SURFACE: f32 = 2.0;
pub const SEGMENT_SAND: f32 = 3.0;
pub const SEGMENT_ROCK: f32 = 4.0;
pub const SEGMENT_OBJECT: f32 = 5.0;

impl Aov {
    pub fn name(self) -> &'static str {
        match self {
            Self::Depth => "depth",
            Self::Range => "range",
            Self::Normal => "normal",
            Self::Segmentation => "segmentation",
            Self::Instance => "instance",
            Self::Semantic => "semantic",
            Self::Transmission => "transmission",
            Self::Backscatter => "backscatter",
            Self::Clean => "clean",
        }
    }

    /// Parses a comma-separated list (`--aov depth,range`).
    pub fn parse_list(s: &str) -> Result<Vec<Aov>, CliError> {
        let mut v = Vec::new();
        for name in s.split(',').map(str::trim).filter(|n| !n.is_empty()) {
            let a = match name {
                "depth" => Self::Depth,
                "range" => Self::Range,
                "normal" => Self::Normal,
                "segmentation" => Self::Segmentation,
                "instance" => Self::Instance,
                "semantic" => Self::Semantic,
                "transmission" => Self::Transmission,
                "backscatter" => Self::Backscatter,
                "clean" => Self::Clean,
                other => return Err(CliError::Usage(format!("--aov: unknown channel '{other}'; available: {AVAILABLE}"))),
            };
            if !v.contains(&a) {
                v.push(a);
            }
        }
        if v.is_empty() {
            return Err(CliError::Usage(format!("--aov: name at least one channel ({AVAILABLE})")));
        }
        Ok(v)
    }
}

/// Renders `scene` as a still and writes its channels `aovs` into `dir`: the image.
pub fn render_with(ctx: std::sync::Arc<undersea_render::GpuContext>, scene: &Scene, dir: &Path, aovs: &[Aov], format: AovFormat) -> Result<undersea_render::renderer::RenderOutput, CliError> {
    let e = crate::render_cmd::gpu_error;
    let mut session = undersea_render::renderer::RenderSession::new(ctx, scene).map_err(e)?;
    let img = session.render_still().map_err(e)?;
    let points = session.read_world_points().map_err(e)?;
    let formation = session.read_image_formation().map_err(e)?;
    write(dir, scene, &geometry(scene, session.world(), &points, &formation)?, &formation, aovs, format)?;
    Ok(img)
}

/// The geometric channels of one image, row-major.
pub struct Geometry {
    pub depth_m: Vec<f32>,
    pub range_m: Vec<f32>,
    pub normal: Vec<[f32; 3]>,
    pub segment: Vec<f32>,
    pub instance: Vec<f32>,
    pub semantic: Vec<f32>,
    /// Per object: its visible pixels and 2-D box.
    pub objects: Vec<ObjectDoc>,
}

/// One object as the image sees it (camera.json's `objects`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObjectDoc {
    pub instance: u32,
    pub label: String,
    pub semantic: u32,
    pub pixels: u64,
    /// [x_min, y_min, x_max, y_max) in pixels (x right, y down), None when unseen.
    pub bbox_px: Option<[u32; 4]>,
}

/// Channels from the first world points (`RenderSession::read_world_points`)
/// and the objects the primary views end on (`read_image_formation`'s
/// `[2][3]`: the triangle + 1 as bits, 0 for none), with the floor and the
/// objects of the session's `world` (`RenderSession::world`).
pub fn geometry(scene: &Scene, world: &undersea_world::World, points: &[[f32; 4]], formation: &[[[f32; 4]; 3]]) -> Result<Geometry, CliError> {
    let c = scene.camera.position_m;
    let [fwd, _, _] = camera_basis(scene.camera.yaw_deg, scene.camera.pitch_deg);
    let floor = &world.floor;
    let waves: Option<OceanState> = if scene.water.surface.wind_mps > 0.0 {
        let mut s = scene.water.surface.ocean().map_err(|e| CliError::Usage(e.to_string()))?.update(scene.render.time_s);
        // The cascades the water pass draws, so that normals and heights are its surface's.
        s.fields.truncate(undersea_world::drawn_cascades(&scene.water.surface));
        Some(s)
    } else {
        None
    };
    let surface_at = |x: f64, z: f64| waves.as_ref().map_or((0.0, [0.0, 1.0, 0.0]), |w| {
        let s = w.sample_world(x, z);
        (s.displacement_m[1], s.normal)
    });
    let camera_under = c[1] < surface_at(c[0], c[2]).0;
    let objects = &world.objects;
    let n = points.len();
    let w = scene.render.width as usize;
    let mut g = Geometry {
        depth_m: vec![0.0; n],
        range_m: vec![0.0; n],
        normal: vec![[0.0; 3]; n],
        segment: vec![SEGMENT_OPEN_WATER; n],
        instance: vec![0.0; n],
        semantic: vec![0.0; n],
        objects: objects.info.iter().enumerate().map(|(i, o)| ObjectDoc { instance: i as u32 + 1, label: o.label.clone(), semantic: o.semantic, pixels: 0, bbox_px: None }).collect(),
    };
    for (i, q) in points.iter().enumerate() {
        if q[3] < 0.5 {
            // Nothing hit: q is the view direction.
            g.segment[i] = if !camera_under && q[1] > 0.0 { SEGMENT_SKY } else { SEGMENT_OPEN_WATER };
            continue;
        }
        let p = [q[0] as f64, q[1] as f64, q[2] as f64];
        let v = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
        g.range_m[i] = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt() as f32;
        g.depth_m[i] = (v[0] * fwd[0] + v[1] * fwd[1] + v[2] * fwd[2]) as f32;
        let tri = formation.get(i).map_or(0, |f| f[2][3].to_bits());
        if tri > 0 && (tri as usize) <= objects.positions.len() {
            let tri = tri - 1;
            let k = objects.object_of(tri) as usize;
            g.normal[i] = objects.normal_at_point(tri, p, v).map(|x| x as f32);
            g.segment[i] = SEGMENT_OBJECT;
            g.instance[i] = (k + 1) as f32;
            g.semantic[i] = objects.info[k].semantic as f32;
            let doc = &mut g.objects[k];
            doc.pixels += 1;
            let (x, y) = ((i % w) as u32, (i / w) as u32);
            let b = doc.bbox_px.get_or_insert([x, y, x + 1, y + 1]);
            *b = [b[0].min(x), b[1].min(y), b[2].max(x + 1), b[3].max(y + 1)];
            continue;
        }
        // The floor or the surface: whichever the point lies closer to.
        let (h, n_surface) = surface_at(p[0], p[2]);
        let to_floor = floor.sdf(p).abs();
        if to_floor < (p[1] - h).abs() {
            g.normal[i] = floor.normal(p).map(|x| x as f32);
            g.segment[i] = if floor.sdf && floor.surface(p[0], p[2]).1 > 0.5 { SEGMENT_ROCK } else { SEGMENT_SAND };
        } else {
            g.normal[i] = n_surface.map(|x| x as f32);
            g.segment[i] = SEGMENT_SURFACE;
        }
    }
    Ok(g)
}

#[derive(Serialize)]
struct Sidecar<'a> {
    width: u32,
    height: u32,
    /// Pinhole intrinsics in pixels (x right, y down, principal point at the centre).
    fx_px: f64,
    fy_px: f64,
    cx_px: f64,
    cy_px: f64,
    vfov_deg: f64,
    /// Camera centre [m] (world: y up, depth = −y) and the camera-to-world rotation,
    /// columns right, down, forward (OpenCV camera axes).
    position_m: [f64; 3],
    rotation_camera_to_world: [[f64; 3]; 3],
    /// Distance of the lens (near plane) from the pinhole [m]: rays start there
    /// (without a port; with `scene.camera.housing.port` "flat" or "dome" the
    /// intrinsics are those of the pinhole in the housing's air, and each ray
    /// refracts through the port's glass: `undersea_world::housing::camera_ray`).
    near_m: f64,
    /// The camera's housing port ("none", "flat", "dome"; parameters in scene.camera.housing).
    port: undersea_scene::devices::PortKind,
    /// The matrix from the image's XYZ channels to the sensor's raw RGB
    /// (identity for "cie-xyz"; scene.camera.sensor.response).
    xyz_to_raw: [[f64; 3]; 3],
    channels: Vec<ChannelDoc>,
    segmentation_ids: [(&'static str, f32); 6],
    /// The `semantic` AOV's ids: (label, id) per distinct label.
    semantic_ids: Vec<(String, u32)>,
    /// Per object (`objects[i]` is instance i + 1): label, semantic id, visible pixels, 2-D box.
    objects: &'a [ObjectDoc],
    scene: &'a Scene,
}

#[derive(Serialize)]
struct ChannelDoc {
    name: &'static str,
    file: String,
    shape: Vec<usize>,
    /// "float32" or "uint32".
    dtype: &'static str,
    unit: &'static str,
}

/// One ground-truth channel of an image, row-major.
pub struct Channel {
    pub aov: Aov,
    /// The values (the id channels' exact integers, written as uint32 where `integer`).
    pub data: Vec<f32>,
    pub integer: bool,
    /// [H, W] or [H, W, 3].
    pub shape: Vec<usize>,
    pub unit: &'static str,
}

/// The requested channels of one image; `formation` is `RenderSession::read_image_formation`.
pub fn channels(scene: &Scene, g: &Geometry, formation: &[[[f32; 4]; 3]], aovs: &[Aov]) -> Vec<Channel> {
    let (w, h) = (scene.render.width as usize, scene.render.height as usize);
    aovs.iter()
        .map(|&aov| {
            let (data, shape, unit): (Vec<f32>, Vec<usize>, &str) = match aov {
                Aov::Depth => (g.depth_m.clone(), vec![h, w], "m"),
                Aov::Range => (g.range_m.clone(), vec![h, w], "m"),
                Aov::Normal => (g.normal.iter().flatten().copied().collect(), vec![h, w, 3], "unit vector (world)"),
                Aov::Segmentation => (g.segment.clone(), vec![h, w], "id"),
                Aov::Instance => (g.instance.clone(), vec![h, w], "id (objects[i] is i + 1)"),
                Aov::Semantic => (g.semantic.clone(), vec![h, w], "id (camera.json semantic_ids)"),
                Aov::Transmission => (formation.iter().flat_map(|f| [f[0][0], f[0][1], f[0][2]]).collect(), vec![h, w, 3], "1 (per XYZ channel)"),
                Aov::Backscatter => (formation.iter().flat_map(|f| [f[1][0], f[1][1], f[1][2]]).collect(), vec![h, w, 3], "XYZ, W/(m²·sr)"),
                Aov::Clean => (formation.iter().flat_map(|f| [f[2][0], f[2][1], f[2][2]]).collect(), vec![h, w, 3], "XYZ, W/(m²·sr)"),
            };
            Channel { aov, data, shape, unit, integer: matches!(aov, Aov::Instance | Aov::Semantic) }
        })
        .collect()
}

/// The file name of a channel in an AOV folder.
pub fn file_name(aov: Aov, format: AovFormat) -> String {
    format!("{}.{}", aov.name(), format.extension())
}

/// The content of `camera.json` (intrinsics, extrinsics, the channels, the objects seen and the full scene).
pub fn camera_json(scene: &Scene, objects: &[ObjectDoc], channels: &[Channel], format: AovFormat) -> Result<String, CliError> {
    let (w, h) = (scene.render.width as usize, scene.render.height as usize);
    let [fwd, right, up] = camera_basis(scene.camera.yaw_deg, scene.camera.pitch_deg);
    let f = (h as f64 / 2.0) / (scene.camera.vfov_deg.to_radians() / 2.0).tan();
    let down = up.map(|v| -v);
    let sidecar = Sidecar {
        width: w as u32,
        height: h as u32,
        fx_px: f,
        fy_px: f,
        cx_px: w as f64 / 2.0,
        cy_px: h as f64 / 2.0,
        vfov_deg: scene.camera.vfov_deg,
        position_m: scene.camera.position_m,
        rotation_camera_to_world: std::array::from_fn(|r| [right[r], down[r], fwd[r]]),
        near_m: undersea_reference::tracer::NEAR_M,
        port: scene.camera.housing.port,
        xyz_to_raw: {
            let bands = scene.water.optics.bands().map_err(|e| CliError::Usage(format!("water.optics.{}", e)))?;
            scene.camera.sensor.response.band_weights(&bands).1
        },
        channels: channels.iter().map(|c| ChannelDoc { name: c.aov.name(), file: file_name(c.aov, format), shape: c.shape.clone(), dtype: if c.integer { "uint32" } else { "float32" }, unit: c.unit }).collect(),
        segmentation_ids: [("open water", SEGMENT_OPEN_WATER), ("sky", SEGMENT_SKY), ("sea surface", SEGMENT_SURFACE), ("sand floor", SEGMENT_SAND), ("rock", SEGMENT_ROCK), ("object", SEGMENT_OBJECT)],
        semantic_ids: {
            let mut ids: Vec<(String, u32)> = Vec::new();
            for o in objects {
                if !ids.iter().any(|(_, s)| *s == o.semantic) {
                    ids.push((o.label.clone(), o.semantic));
                }
            }
            ids
        },
        objects,
        scene,
    };
    Ok(serde_json::to_string_pretty(&sidecar).context("camera.json")?)
}

/// Writes the requested channels and `camera.json` into `dir` (each file
/// atomically); `formation` is `RenderSession::read_image_formation`.
pub fn write(dir: &Path, scene: &Scene, g: &Geometry, formation: &[[[f32; 4]; 3]], aovs: &[Aov], format: AovFormat) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).with_context(|| format!("create {}", dir.display()))?;
    let channels = channels(scene, g, formation, aovs);
    for c in &channels {
        crate::output::write_atomically(&dir.join(file_name(c.aov, format)), |wr| format.write_channel(wr, c))?;
    }
    let text = camera_json(scene, &g.objects, &channels, format)?;
    crate::output::write_atomically(&dir.join("camera.json"), |wr| Ok(wr.write_all(text.as_bytes())?))?;
    Ok(())
}
