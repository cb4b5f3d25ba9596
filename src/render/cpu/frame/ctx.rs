//! What every part of a frame reads ([`Ctx`]), and where the camera's framing is centred.

use glam::Vec3;

use crate::render::cpu::camera::Camera;
use crate::render::cpu::scene::{SWARM, SWARM_DETAIL, SceneStatics, centre_of, unit_axis};
use crate::render::cpu::view::ViewTarget;
use crate::sim::snapshot::Snapshot;

/// What every part of the frame reads.
#[derive(Clone, Copy)]
pub(super) struct Ctx<'a> {
    pub(super) st: &'a SceneStatics,
    pub(super) snap: &'a Snapshot,
    pub(super) cam: &'a Camera,
    /// Pixel scale of line widths.
    pub(super) px: f32,
    pub(super) n: usize,
    pub(super) swarm: bool,
    /// In a swarm, every `stride`-th spacecraft gets a trail and an arrow.
    pub(super) stride: usize,
    pub(super) point: Vec3,
    pub(super) axis: Vec3,
    pub(super) r_body: f32,
    /// Where the camera's framing is centred (local): the origin, or a campaign's formation.
    pub(super) follow: Vec3,
}

impl Ctx<'_> {
    /// In a swarm, trails and thrust arrows of every spacecraft would be noise: draw them for an
    /// evenly spread subset (always with the limiting spacecraft).
    pub(super) fn detailed(&self, i: usize) -> bool {
        i.is_multiple_of(self.stride) || i == self.snap.limiting_spacecraft
    }
}

impl<'a> Ctx<'a> {
    /// What every part of the frame of `snap` seen by `view` (already following `follow`) reads.
    pub(super) fn new(
        statics: &'a SceneStatics,
        snap: &'a Snapshot,
        view: &'a ViewTarget,
        follow: Vec3,
    ) -> Ctx<'a> {
        let n = statics.n.min(snap.spacecraft.len());
        let stride = if n > SWARM {
            n.div_ceil(SWARM_DETAIL)
        } else {
            1
        };
        Ctx {
            follow,
            st: statics,
            snap,
            cam: &view.camera,
            px: view.pixels_per_point,
            n,
            swarm: n > SWARM,
            stride,
            point: statics.local(&snap.rotation_point),
            axis: unit_axis(&snap.axis, statics.axis0),
            r_body: statics.sphere_radius,
        }
    }
}

/// The formation's centre now (local): the mean of the finite positions.
fn formation_centre(st: &SceneStatics, snap: &Snapshot, n: usize) -> Vec3 {
    let ps: Vec<Vec3> = snap.spacecraft[..n]
        .iter()
        .map(|s| st.local(&s.position))
        .collect();
    centre_of(&ps)
}

/// Where the camera's framing is centred at `snap` (local): a campaign's formation centre, else
/// the origin.
pub(super) fn follow_point(statics: &SceneStatics, snap: &Snapshot) -> Vec3 {
    if statics.follow {
        formation_centre(statics, snap, statics.n.min(snap.spacecraft.len()))
    } else {
        Vec3::ZERO
    }
}

/// `camera` as `Frame::build` draws `snap` with it (a campaign's camera follows the formation):
/// what picking a body on screen must project with.
pub fn followed_camera(statics: &SceneStatics, snap: &Snapshot, camera: &Camera) -> Camera {
    match follow_point(statics, snap) {
        Vec3::ZERO => camera.clone(),
        f => camera.rebased(-f),
    }
}

/// `view` with its camera following `follow` (a campaign's formation centre).
pub(super) fn moved_view(view: &ViewTarget, follow: Vec3) -> ViewTarget {
    if follow != Vec3::ZERO {
        ViewTarget {
            camera: view.camera.rebased(-follow),
            ..view.clone()
        }
    } else {
        view.clone()
    }
}
