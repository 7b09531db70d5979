//! Artificial lights placed in the world for one camera pose.

use undersea_optics::colour::SpectralBands;
use undersea_scene::devices::LightMount;
use undersea_scene::scene::Camera;
use undersea_scene::Scene;

use crate::geometry::{camera_basis, normalize, rig_to_world, V3};

/// One light where it is for this view.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedLight {
    /// World position [m].
    pub position_m: V3,
    /// World unit aim.
    pub axis: V3,
    /// Cosines of the cone's inner and outer half-angles (−1, −1: a point light).
    pub cos_inner: f64,
    pub cos_outer: f64,
    /// Axial radiant intensity per band [W/(sr·nm)].
    pub intensity_w_sr_nm: Vec<f64>,
}

/// The scene's lights: their band intensities are fixed by the scene, their
/// placement follows the camera for rig-mounted ones.
#[derive(Debug, Clone, PartialEq)]
pub struct Lights {
    lights: Vec<undersea_scene::devices::Light>,
    bands: Vec<Vec<f64>>,
}

impl Lights {
    pub fn new(scene: &Scene, bands: &SpectralBands) -> Self {
        Self { lights: scene.lights.clone(), bands: scene.lights.iter().map(|l| l.emission().band_intensity_w_sr_nm(bands, l.intensity_cd())).collect() }
    }

    pub fn len(&self) -> usize {
        self.lights.len()
    }

    pub fn is_empty(&self) -> bool {
        self.lights.is_empty()
    }

    /// The lights for the camera pose `cam`: a rig light's offset is in the
    /// camera's frame [right, up, forward] and its aim turns with the view (yaw
    /// toward `right`, pitch toward `up`).
    pub fn placed(&self, cam: &Camera) -> Vec<PlacedLight> {
        let rig = |v: V3| rig_to_world(cam.yaw_deg, cam.pitch_deg, v);
        self.lights
            .iter()
            .zip(&self.bands)
            .map(|(l, ib)| {
                let [aim, _, _] = camera_basis(l.yaw_deg, l.pitch_deg);
                let (position_m, axis) = match l.mount {
                    LightMount::World => (l.position_m, aim),
                    LightMount::Rig => {
                        let p = rig(l.position_m);
                        let (y, pt) = (l.yaw_deg.to_radians(), l.pitch_deg.to_radians());
                        (std::array::from_fn(|k| cam.position_m[k] + p[k]), normalize(rig([pt.cos() * y.sin(), pt.sin(), pt.cos() * y.cos()])))
                    }
                };
                let (cos_inner, cos_outer) = l.cone_cos();
                PlacedLight { position_m, axis, cos_inner, cos_outer, intensity_w_sr_nm: ib.clone() }
            })
            .collect()
    }
}
