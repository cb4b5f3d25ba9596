//! The validated settings of `[simulation]`, `[render]` and `[export]`.

use nalgebra::Vector3;
use serde::Deserialize;

use super::epoch::Epoch;
use crate::sim::engine::{Integration, PdGains};
// `named_choice!` names the error of its `FromStr` as `UnknownName`.
use crate::sim::model::UnknownName;

/// Closed-loop simulation settings (`[simulation]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimulationSettings {
    pub integration: Integration,
    /// None: `PdGains::tracking` of each rotation.
    pub tracking_kp: Option<f64>,
    pub tracking_kd: Option<f64>,
    /// The on/off thrusters' control period (s).
    pub control_period: f64,
}

impl SimulationSettings {
    pub fn tracking_for(&self, duration: f64) -> PdGains {
        PdGains::tracking(duration).with(self.tracking_kp, self.tracking_kd)
    }
}

/// The optional `[render]` table: camera and output overrides for the renderer.
#[derive(Deserialize, Debug, Default, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RenderSettings {
    pub azimuth_deg: Option<f64>,
    pub elevation_deg: Option<f64>,
    pub distance: Option<f64>,
    pub fov_deg: Option<f64>,
    pub top_view: Option<bool>,
    pub size: Option<[u32; 2]>,
    pub fps: Option<f64>,
    pub frames: Option<usize>,
}

/// The inertial CCSDS reference frames a free-space scene may be placed in (`[export].ref_frame`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RefFrame {
    Icrf,
    Eme2000,
    Gcrf,
}

crate::sim::model::named_choice!(RefFrame {
    Icrf => "ICRF",
    Eme2000 => "EME2000",
    Gcrf => "GCRF",
});

/// `[export]`, validated, with the defaults of docs/exports.md.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportSettings {
    /// UTC of t = 0.
    pub epoch: Epoch,
    /// CCSDS CENTER_NAME: the body or virtual point at the frame's origin.
    pub center_name: String,
    pub ref_frame: RefFrame,
    /// Where the scene's origin lies in that frame (m).
    pub origin: Vector3<f64>,
}

impl Default for ExportSettings {
    fn default() -> Self {
        ExportSettings {
            epoch: Epoch::DEFAULT,
            center_name: "FORMATION".into(),
            ref_frame: RefFrame::Icrf,
            origin: Vector3::zeros(),
        }
    }
}
