//! What a frame is, as plain data: sphere instances, line batches, labels, pick targets, the
//! overlay's layout and, for a swarm, its cloud of points and fuel summary.

use glam::{Mat4, Vec3};

use crate::render::cpu::layout::OverlayLayout;
use crate::render::cpu::lines::LineBatch;
use crate::render::cpu::options::Layers;
use crate::render::cpu::style::SphereInstance;
use crate::render::cpu::view::ViewTarget;

/// A name drawn next to a spacecraft by the overlay.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// Position of the body on screen (px, y down).
    pub x: f32,
    pub y: f32,
    /// Projected radius of the body (px).
    pub r_px: f32,
    pub text: String,
    pub color: [f32; 3],
    pub limiting: bool,
    pub dry: bool,
}

/// A spacecraft's body as drawn, in spacecraft order (the sphere list is sorted by depth).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    /// Index of the spacecraft.
    pub spacecraft: usize,
    /// Centre (local frame).
    pub center: Vec3,
    pub dry: bool,
}

/// Everything drawn in one frame, as plain data.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub view: ViewTarget,
    pub layers: Layers,
    pub layout: OverlayLayout,
    /// Opaque spheres (bodies, the rotation point's marker), back to front.
    pub spheres: Vec<SphereInstance>,
    /// Start and end ghosts, back to front, drawn last.
    pub ghosts: Vec<SphereInstance>,
    /// The reference grid (drawn first, under everything).
    pub grid: LineBatch,
    /// Axis, rotation point, trails and thrust arrows.
    pub lines: LineBatch,
    pub labels: Vec<Label>,
    pub bodies: Vec<Body>,
    /// Rotation point on screen (px) and the radius of its ring (px), for its label.
    pub point_px: Option<(f32, f32, f32)>,
    /// Thrust arrows on screen (px, start and end): labels are kept off them.
    pub arrows_px: Vec<[(f32, f32); 2]>,
    /// Normal of the current grid plane: the rotation axis.
    pub grid_normal: Vec3,
    /// A swarm's bodies as points (statics of a point cloud only).
    pub cloud: Option<Cloud>,
    /// A swarm's fuel panel, summarised here (statics of a point cloud only).
    pub fuel: Option<FuelSummary>,
}

/// Every body of a swarm as a point.
#[derive(Clone, Debug, PartialEq)]
pub struct Cloud {
    /// Local positions at t = 0
    /// ([`SceneStatics::start_pos`](crate::render::SceneStatics::start_pos)) to local positions
    /// now.
    pub transform: Mat4,
    /// Each local position now, where the formation is not rigid (`transform` is then the
    /// identity and these are drawn instead of the base).
    pub positions: Option<Vec<Vec3>>,
    /// The statics' cloud ([`CloudStatics::id`](crate::render::CloudStatics::id)): whose base
    /// positions to draw.
    pub id: u64,
    /// Where on screen the cloud can land (x, y, width, height in pixels; `None`: anywhere):
    /// the only pixels its resolve pass needs to visit.
    pub rect: Option<[u32; 4]>,
}

/// One row of a swarm's fuel panel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FuelRow {
    pub spacecraft: usize,
    /// f_l(t) (kg).
    pub fuel: f64,
    pub dry: bool,
}

/// A swarm's fuel panel: its emptiest tanks and a summary of all (O(n), no sort of all).
#[derive(Clone, Debug, PartialEq)]
pub struct FuelSummary {
    /// The emptiest tanks by fraction left, emptiest first (ties by index).
    pub rows: Vec<FuelRow>,
    /// Median fraction of the tank left (0 to 1).
    pub median: f32,
    /// Tanks that ran dry.
    pub dry: usize,
    pub n: usize,
}

impl Frame {
    /// A frame of `view` showing nothing yet.
    pub(super) fn empty(view: &ViewTarget, layers: &Layers, n: usize, grid_normal: Vec3) -> Frame {
        Frame {
            view: view.clone(),
            layers: *layers,
            layout: OverlayLayout::new(view.width, view.height, layers, n),
            spheres: Vec::new(),
            ghosts: Vec::new(),
            grid: LineBatch::default(),
            lines: LineBatch::default(),
            labels: Vec::new(),
            bodies: Vec::new(),
            point_px: None,
            arrows_px: Vec::new(),
            grid_normal,
            cloud: None,
            fuel: None,
        }
    }
}
