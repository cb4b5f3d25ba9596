//! What a frame shows and from where: the camera's overrides and the layers, plain options of
//! the CPU layer.

/// Camera overrides. `None` fields are chosen automatically from the whole maneuver.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraOptions {
    /// Azimuth about the rotation axis, degrees (0 looks along +y of the axis frame).
    pub azimuth_deg: f64,
    /// Elevation above the plane perpendicular to the axis, degrees.
    pub elevation_deg: f64,
    /// Distance from the framed centre (m); `None`: fit the whole maneuver.
    pub distance: Option<f64>,
    /// Vertical field of view, degrees (perspective only).
    pub fov_deg: f64,
    /// Orthographic view looking down the rotation axis.
    pub top_view: bool,
}

impl Default for CameraOptions {
    fn default() -> Self {
        Self {
            azimuth_deg: -35.0,
            elevation_deg: 32.0,
            distance: None,
            fov_deg: 35.0,
            top_view: false,
        }
    }
}

/// What a frame shows; everything on by default.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layers {
    pub grid: bool,
    pub axis: bool,
    pub rotation_point: bool,
    pub trails: bool,
    pub ghosts: bool,
    pub thrust: bool,
    pub labels: bool,
    pub fuel_bars: bool,
    pub caption: bool,
    /// A campaign's target direction and boresight.
    pub target: bool,
    /// A plume at each firing thruster fixed in the body, its length by its thrust.
    pub thrusters: bool,
}

impl Layers {
    /// Every layer off: a start for drawing one or two of them.
    pub fn none() -> Self {
        Layers {
            grid: false,
            axis: false,
            rotation_point: false,
            trails: false,
            ghosts: false,
            thrust: false,
            labels: false,
            fuel_bars: false,
            caption: false,
            target: false,
            thrusters: false,
        }
    }
}

impl Default for Layers {
    fn default() -> Self {
        Self {
            grid: true,
            axis: true,
            rotation_point: true,
            trails: true,
            ghosts: true,
            thrust: true,
            labels: true,
            fuel_bars: true,
            caption: true,
            target: true,
            thrusters: true,
        }
    }
}
