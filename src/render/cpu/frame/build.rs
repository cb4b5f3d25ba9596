//! (snapshot, scene statics, view) to a [`Frame`]: the scenery first, then the spacecraft (or a
//! swarm's cloud), sorted back to front.

use glam::Vec3;

use super::bodies::{bodies, ghosts, trails};
use super::cloud;
use super::ctx::{Ctx, follow_point, moved_view};
use super::data::Frame;
use super::scenery::{scenery, target};
use crate::render::cpu::options::Layers;
use crate::render::cpu::scene::{SceneStatics, centre_of};
use crate::render::cpu::style::SphereInstance;
use crate::render::cpu::view::ViewTarget;
use crate::sim::snapshot::{Snapshot, SparseSnapshot, Timeline};

/// What a frame is built from: a whole snapshot, or a swarm's sparse one (statics of a cloud).
#[derive(Clone, Debug)]
pub enum FrameSnapshot {
    Full(Snapshot),
    Sparse(SparseSnapshot),
}

impl FrameSnapshot {
    /// The snapshot of `timeline` at `t` that a frame of `statics` needs: a swarm's sparse one,
    /// with the states of its detailed spacecraft only.
    pub fn at(statics: &SceneStatics, timeline: &dyn Timeline, t: f64) -> Self {
        match &statics.cloud {
            Some(cs) => FrameSnapshot::Sparse(timeline.sparse_snapshot(t, &cs.detail)),
            None => FrameSnapshot::Full(timeline.snapshot(t)),
        }
    }

    /// What the overlay reads (for a swarm, its detailed spacecraft's states only).
    pub fn snapshot(&self) -> &Snapshot {
        match self {
            FrameSnapshot::Full(s) => s,
            FrameSnapshot::Sparse(s) => &s.snapshot,
        }
    }

    /// The frame of this snapshot of `statics`' timeline seen by `view`.
    pub fn frame(&self, statics: &SceneStatics, view: &ViewTarget, layers: &Layers) -> Frame {
        match self {
            FrameSnapshot::Full(s) => Frame::build(statics, s, view, layers),
            FrameSnapshot::Sparse(s) => Frame::build_sparse(statics, s, view, layers),
        }
    }
}

impl Frame {
    /// Builds the frame of `snap` (a snapshot of the timeline of `statics`) seen by `view`: plain
    /// data, no device.
    ///
    /// ```
    /// use pivot::render::{CameraMove, CameraOptions, Frame, Layers, SceneStatics, ViewTarget};
    /// use pivot::scene::Scene;
    ///
    /// let scene = Scene::default_scene();
    /// let timeline = scene.timeline(scene.plan(&mut |_| {}).unwrap(), false);
    /// let statics = SceneStatics::new(timeline.as_ref());
    /// let layers = Layers::default();
    /// let camera = CameraOptions::default();
    /// let view = ViewTarget::framed(&statics, &camera, &layers, (640, 360), CameraMove::default());
    /// let snap = timeline.snapshot(20_000.0);
    /// let frame = Frame::build(&statics, &snap, &view, &layers);
    /// // JGCD Table 1: four spacecraft, each a body at its place relative to the frame's origin.
    /// assert_eq!(frame.bodies.len(), 4);
    /// for b in &frame.bodies {
    ///     let p = snap.spacecraft[b.spacecraft].position - statics.origin;
    ///     assert!((f64::from(b.center.x) - p.x).abs() < 1e-3);
    /// }
    /// ```
    pub fn build(
        statics: &SceneStatics,
        snap: &Snapshot,
        view: &ViewTarget,
        layers: &Layers,
    ) -> Frame {
        match &statics.cloud {
            Some(cs) => {
                let sp = SparseSnapshot::from_full(snap.clone(), &cs.detail);
                Frame::build_sparse(statics, &sp, view, layers)
            }
            None => Frame::build_full(statics, snap, view, layers),
        }
    }

    /// Builds the frame of `sp`, a sparse snapshot of the spacecraft of `statics.cloud`'s
    /// `detail` (what [`crate::sim::snapshot::Timeline::sparse_snapshot`] gives): a swarm's
    /// frame without 10^6 states. Statics of no cloud draw the states `sp` holds as a snapshot.
    pub fn build_sparse(
        statics: &SceneStatics,
        sp: &SparseSnapshot,
        view: &ViewTarget,
        layers: &Layers,
    ) -> Frame {
        let Some(cs) = &statics.cloud else {
            return Frame::build_full(statics, &sp.snapshot, view, layers);
        };
        let snap = &sp.snapshot;
        let slots = cloud::detail_slots(cs, sp);
        // A campaign's camera follows the centre of the detailed spacecraft.
        let follow = if statics.follow {
            let ps: Vec<Vec3> = slots
                .iter()
                .flatten()
                .map(|&k| statics.local(&snap.spacecraft[k].position))
                .collect();
            centre_of(&ps)
        } else {
            Vec3::ZERO
        };
        let view = moved_view(view, follow);
        let c = Ctx {
            n: statics.n.min(sp.fuel.len()),
            stride: cs.stride,
            swarm: true,
            ..Ctx::new(statics, snap, &view, follow)
        };
        let mut f = Frame::empty(&view, layers, statics.n, c.axis);
        scenery(&c, &mut f);
        if layers.trails && statics.duration > 0.0 {
            cloud::trails(&c, cs, &slots, &mut f.lines);
        }
        if layers.target {
            target(&c, &mut f);
        }
        cloud::details(&c, (cs, &slots), layers, &mut f);
        cloud::bodies(&c, cs, sp, &mut f);
        sort_by_depth(&mut f, view.camera.forward);
        f
    }

    /// [`Self::build`] of every spacecraft's state.
    fn build_full(
        statics: &SceneStatics,
        snap: &Snapshot,
        view: &ViewTarget,
        layers: &Layers,
    ) -> Frame {
        let follow = follow_point(statics, snap);
        let view = moved_view(view, follow);
        let c = Ctx::new(statics, snap, &view, follow);
        let mut f = Frame::empty(&view, layers, statics.n, c.axis);
        scenery(&c, &mut f);
        if layers.trails && statics.duration > 0.0 {
            trails(&c, &mut f.lines);
        }
        if layers.ghosts && !c.swarm {
            ghosts(&c, &mut f.ghosts);
        }
        if layers.target {
            target(&c, &mut f);
        }
        bodies(&c, layers, &mut f);
        sort_by_depth(&mut f, view.camera.forward);
        f
    }
}

/// Opaque bodies back to front, so that their anti-aliased edges blend over what is behind.
fn sort_by_depth(f: &mut Frame, fwd: Vec3) {
    let depth_of = |s: &SphereInstance| -> f32 { Vec3::from(s.center).dot(fwd) };
    f.spheres
        .sort_by(|a, b| depth_of(b).total_cmp(&depth_of(a)));
    f.ghosts.sort_by(|a, b| depth_of(b).total_cmp(&depth_of(a)));
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;
    use crate::render::cpu::camera::CameraMove;
    use crate::render::cpu::frame::ctx::followed_camera;
    use crate::render::cpu::options::CameraOptions;
    use crate::render::cpu::scene::TARGET_REACH;
    use crate::render::cpu::style::{LineFlags, SphereFlags};
    use crate::sim::snapshot::{Phase, SpacecraftState, Timeline, TimelineInfo};

    /// Two spacecraft turning a quarter turn about +z around a fixed point in 100 s, far from the
    /// world's origin; the second one thrusts.
    struct Turn {
        info: TimelineInfo,
    }

    const CENTRE: [f64; 3] = [7000e3, -20e3, 5e3];

    impl Turn {
        fn new() -> Self {
            Self {
                info: TimelineInfo {
                    scene_name: "turn".into(),
                    spacecraft_names: vec!["A".into(), "B".into()],
                    initial_fuel: vec![1.0, 1.0],
                    max_thrust: vec![1e-3, 1e-3],
                    mu: 0.0,
                    model: crate::sim::model::Model::Jgcd,
                    rotation_boundaries: vec![0.0, 100.0],
                    thrusters: vec![None, None],
                    attitudes: Vec::new(),
                    environment: crate::sim::orbit::Environment::FREE,
                },
            }
        }
    }

    impl Timeline for Turn {
        fn info(&self) -> &TimelineInfo {
            &self.info
        }
        fn snapshot(&self, t: f64) -> Snapshot {
            let a = std::f64::consts::FRAC_PI_2 * t / 100.0;
            let centre = Vector3::from(CENTRE);
            let at = |r: f64, phase: f64| {
                centre + Vector3::new(r * (a + phase).cos(), r * (a + phase).sin(), 0.0)
            };
            let state = |p: Vector3<f64>, thrust: f64| SpacecraftState {
                position: p,
                velocity: Vector3::zeros(),
                thrust: Vector3::new(0.0, thrust, 0.0),
                fuel: 0.5,
                dry: false,
            };
            Snapshot {
                t,
                rotation_index: 0,
                spacecraft: vec![state(at(100.0, 0.0), 0.0), state(at(50.0, 2.0), 1e-3)],
                rotation_point: centre,
                rotation_point_velocity: Vector3::zeros(),
                axis: Vector3::z(),
                angle_turned: a,
                angle_total: std::f64::consts::FRAC_PI_2,
                phase: Phase::Coast,
                limiting_spacecraft: 0,
                campaign: None,
            }
        }
        fn phase_spans(&self) -> Vec<(f64, f64, Phase)> {
            vec![(0.0, 100.0, Phase::Coast)]
        }
    }

    /// `Turn` as a campaign's retarget whose formation drifts along +x (1 m/s): the target is
    /// +y, the boresight turns from +x onto it.
    struct Retarget(Turn);

    impl Timeline for Retarget {
        fn info(&self) -> &TimelineInfo {
            &self.0.info
        }
        fn snapshot(&self, t: f64) -> Snapshot {
            let mut s = self.0.snapshot(t);
            for sc in &mut s.spacecraft {
                sc.position.x += t;
            }
            s.rotation_point.x += t;
            let a = s.angle_turned;
            s.campaign = Some(crate::sim::snapshot::CampaignState {
                strategy: crate::sim::campaign::Strategy::Equalised,
                retarget: 3,
                retargets: 7,
                target: Vector3::y(),
                boresight: Vector3::new(a.cos(), a.sin(), 0.0),
                reserve: 0.1,
            });
            s
        }
        fn phase_spans(&self) -> Vec<(f64, f64, Phase)> {
            self.0.phase_spans()
        }
    }

    fn retarget_frame(t: f64, layers: Layers) -> (SceneStatics, Snapshot, Frame) {
        frame_of(&Retarget(Turn::new()), t, layers)
    }

    #[test]
    fn a_campaign_frame_marks_the_target_and_the_boresight_and_follows_the_formation() {
        let off = retarget_frame(50.0, only(|_| {})).2;
        assert!(off.lines.is_empty());
        let (st, snap, f) = retarget_frame(50.0, only(|l| l.target = true));
        assert!(st.follow && !st.point_moves);
        // The boresight's arrow, the dashed sight line, the 32-segment ring and its cross.
        assert_eq!(f.lines.len(), 1 + 1 + 32 + 4);
        let centre = (0..2)
            .map(|i| st.local(&snap.spacecraft[i].position))
            .sum::<Vec3>()
            / 2.0;
        let bore = &f.lines.segments[0];
        assert!(bore.head_px > 0.0);
        assert!((Vec3::from(bore.p0) - centre).length() < 1e-3);
        let reach = st.radius * TARGET_REACH;
        let dir = (Vec3::from(bore.p1) - centre).normalize();
        let a = snap.angle_turned as f32;
        assert!((dir - Vec3::new(a.cos(), a.sin(), 0.0)).length() < 1e-4);
        // The ring lies across t = +y about centre + t reach.
        for seg in &f.lines.segments[2..34] {
            let p = Vec3::from(seg.p0) - (centre + Vec3::Y * reach);
            assert!(p.y.abs() < 1e-2, "{p}");
            assert!((p.length() - st.sphere_radius * 1.8).abs() < 1e-2);
        }
        // The camera follows the formation: its centre lands on the same pixel as it drifts.
        let px = |t: f64| {
            let (st, snap, f) = retarget_frame(t, Layers::default());
            let c = (0..2)
                .map(|i| st.local(&snap.spacecraft[i].position))
                .sum::<Vec3>()
                / 2.0;
            let (x, y, _) = f.view.camera.project(c).unwrap();
            (x, y)
        };
        let (a, b) = (px(0.0), px(100.0));
        assert!(
            (a.0 - b.0).abs() < 0.5 && (a.1 - b.1).abs() < 0.5,
            "{a:?} {b:?}"
        );
        // Picking projects with the camera the frame was drawn with.
        let view = ViewTarget::framed(
            &st,
            &CameraOptions::default(),
            &f.layers,
            (640, 360),
            CameraMove::default(),
        );
        let picked = followed_camera(&st, &snap, &view.camera);
        assert_eq!(picked.project(centre), f.view.camera.project(centre));
    }

    fn only(f: impl FnOnce(&mut Layers)) -> Layers {
        let mut l = Layers::none();
        f(&mut l);
        l
    }

    fn frame_at(t: f64, layers: Layers) -> (SceneStatics, Snapshot, Frame) {
        frame_of(&Turn::new(), t, layers)
    }

    /// The frame of `tl` at `t`, 640x360, framed with the default camera.
    fn frame_of(tl: &dyn Timeline, t: f64, layers: Layers) -> (SceneStatics, Snapshot, Frame) {
        let st = SceneStatics::new(tl);
        let snap = tl.snapshot(t);
        let view = ViewTarget::framed(
            &st,
            &CameraOptions::default(),
            &layers,
            (640, 360),
            CameraMove::default(),
        );
        let frame = Frame::build(&st, &snap, &view, &layers);
        (st, snap, frame)
    }

    #[test]
    fn bodies_sit_at_the_snapshot_positions_minus_the_origin() {
        let (st, snap, f) = frame_at(50.0, Layers::default());
        assert_eq!(f.bodies.len(), 2);
        for b in &f.bodies {
            let p = snap.spacecraft[b.spacecraft].position - st.origin;
            let want = Vec3::new(p.x as f32, p.y as f32, p.z as f32);
            assert!((b.center - want).length() < 1e-3, "{b:?} vs {want}");
            // Its sphere is there too, with the spacecraft's colour.
            let s = f
                .spheres
                .iter()
                .find(|s| Vec3::from(s.center) == b.center)
                .expect("a sphere at the body");
            assert_eq!(s.flags, SphereFlags::empty());
            assert_eq!(&s.color[..3], &st.colors[b.spacecraft]);
        }
        // Local coordinates are small although the world's are thousands of kilometres.
        assert!(
            f.spheres
                .iter()
                .all(|s| Vec3::from(s.center).length() < 1e3)
        );
        // The marker of the rotation point, the only other sphere, lies at the centre.
        let marker: Vec<_> = f
            .spheres
            .iter()
            .filter(|s| s.flags == SphereFlags::MARKER)
            .collect();
        assert_eq!(marker.len(), 1);
        let c = Vector3::from(CENTRE) - st.origin;
        assert!(
            (Vec3::from(marker[0].center) - Vec3::new(c.x as f32, c.y as f32, c.z as f32)).length()
                < 1e-3
        );
        assert_eq!(f.spheres.len(), 3);
    }

    #[test]
    fn each_layer_adds_its_own_lines_and_nothing_when_off() {
        let none = frame_at(50.0, only(|_| {})).2;
        assert!(none.grid.is_empty() && none.lines.is_empty());
        assert!(none.labels.is_empty() && none.ghosts.is_empty() && none.arrows_px.is_empty());
        // Bodies are always drawn.
        assert_eq!(none.bodies.len(), 2);

        // The axis: a fading stub below the plane and an arrow above it.
        let axis = frame_at(50.0, only(|l| l.axis = true)).2;
        assert_eq!(axis.lines.len(), 2);
        assert!(axis.lines.segments[1].head_px > 0.0);
        assert!(axis.grid.is_empty());

        // A fixed rotation point: its 40-segment ring, round-capped, and no path.
        let point = frame_at(50.0, only(|l| l.rotation_point = true)).2;
        assert_eq!(point.lines.len(), 40);
        assert!(
            point
                .lines
                .segments
                .iter()
                .all(|s| s.flags == LineFlags::ROUND_CAPS)
        );
        assert!(point.point_px.is_some());

        // One thrust arrow (the second spacecraft's), kept for the labels.
        let thrust = frame_at(50.0, only(|l| l.thrust = true)).2;
        assert_eq!((thrust.lines.len(), thrust.arrows_px.len()), (1, 1));

        // Trails: one segment per sample passed (and one to the body) for each spacecraft.
        let (st, _, trails) = frame_at(50.0, only(|l| l.trails = true));
        let passed = st.sample_t.partition_point(|&s| s < 50.0);
        assert_eq!(trails.lines.len(), 2 * passed);

        // The grid goes to its own batch, drawn under everything.
        let grid = frame_at(50.0, only(|l| l.grid = true)).2;
        assert!(grid.lines.is_empty() && grid.grid.len() > 50);

        // Labels and ghosts (the bodies have moved off their start and end).
        let labels = frame_at(50.0, only(|l| l.labels = true)).2;
        assert_eq!(labels.labels.len(), 2);
        assert_eq!(labels.labels[1].text, "B");
        let ghosts = frame_at(50.0, only(|l| l.ghosts = true)).2;
        assert_eq!(ghosts.ghosts.len(), 4);
        assert!(ghosts.ghosts.iter().all(|g| g.flags == SphereFlags::GHOST));
    }

    #[test]
    fn the_view_and_layout_travel_with_the_frame() {
        let (_, _, f) = frame_at(0.0, Layers::default());
        assert_eq!((f.view.width, f.view.height), (640, 360));
        assert_eq!(f.view.pixels_per_point, 0.75);
        assert_eq!(f.layout.ppp, f.view.pixels_per_point);
        assert!(f.layout.panel.is_some() && f.layout.caption.is_some());
        let top = frame_at(
            0.0,
            Layers {
                fuel_bars: false,
                ..Layers::default()
            },
        )
        .2;
        assert!(top.layout.panel.is_none());
        // Every body is projected inside the image.
        for l in &f.labels {
            assert!(
                (0.0..640.0).contains(&l.x) && (0.0..360.0).contains(&l.y),
                "{l:?}"
            );
        }
    }
}
