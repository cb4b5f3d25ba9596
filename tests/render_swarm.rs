//! A swarm at the renderer's scale (more than `limits::SWARM_POINT_CLOUD` spacecraft): the
//! timeline's rigid motion and sparse snapshots against its whole snapshots, the point cloud's
//! statics and frame (CPU, no device), and its fuel summary against a full sort.

mod common;

use common::scene_path;
use nalgebra::Vector3;
use pivot::limits::SWARM_POINT_CLOUD;
use pivot::render::{CameraMove, CameraOptions, Frame, Layers, SceneStatics, ViewTarget};
use pivot::scene::Scene;
use pivot::sim::snapshot::{Positions, SparseSnapshot, Timeline};

/// `scenes/swarm-10000.toml` with `count` spacecraft and a second rotation about x.
fn swarm(count: usize) -> Box<dyn Timeline> {
    let text = std::fs::read_to_string(scene_path("swarm-10000.toml")).unwrap();
    let extra = "[[rotation]]\naxis = [1.0, 0.0, 0.0]\nangle_deg = 30.0\nduration = 80000.0\n\n";
    let text = text
        .replace("count = 10000", &format!("count = {count}"))
        .replace("[plan]", &format!("{extra}[plan]"));
    let scene = Scene::parse(&text, &format!("swarm-{count}.toml")).unwrap();
    let plan = scene.plan(&mut |_| ()).unwrap();
    scene.timeline(plan, false)
}

fn times(tl: &dyn Timeline) -> Vec<f64> {
    let d = tl.info().duration();
    // Both rotations, their phases, a boundary and past the end.
    vec![
        0.0,
        0.03 * d,
        0.3 * d,
        0.5 * d,
        0.51 * d,
        0.97 * d,
        d,
        2.0 * d,
    ]
}

#[test]
fn the_rigid_motion_carries_the_start_positions_onto_every_snapshot() {
    let tl = swarm(2_000);
    let start: Vec<Vector3<f64>> = tl
        .snapshot(0.0)
        .spacecraft
        .iter()
        .map(|s| s.position)
        .collect();
    for t in times(tl.as_ref()) {
        let pose = tl.pose(t).expect("a fixed point's plan is rigid");
        let snap = tl.snapshot(t);
        for (p0, s) in start.iter().zip(&snap.spacecraft) {
            // Eq. 7 turn by turn against one composed motion: metres, within a micrometre.
            assert!((pose.apply(p0) - s.position).norm() < 1e-6, "t = {t}");
        }
        assert!((pose.rotation.matrix().determinant() - 1.0).abs() < 1e-12);
    }
}

#[test]
fn a_sparse_snapshot_is_the_whole_one_cut_to_the_few_asked() {
    let tl = swarm(2_000);
    let which = [0, 7, 1_999, 5_000, 1_234];
    for t in times(tl.as_ref()) {
        let sparse = tl.sparse_snapshot(t, &which);
        let cut = SparseSnapshot::from_full(tl.snapshot(t), &which);
        // Same states, fuel and flags, to the bit; only the positions' form differs.
        assert_eq!(sparse.snapshot, cut.snapshot, "t = {t}");
        assert_eq!(sparse.which, vec![0, 7, 1_999, 1_234]);
        assert_eq!((&sparse.fuel, &sparse.dry), (&cut.fuel, &cut.dry));
        let (Positions::Rigid(pose), Positions::Each(each)) = (&sparse.positions, &cut.positions)
        else {
            panic!("the plan's positions are one rigid motion, the cut's each spacecraft's");
        };
        let start = tl.snapshot(0.0);
        for (s0, p) in start.spacecraft.iter().zip(each) {
            assert!((pose.apply(&s0.position) - p).norm() < 1e-6);
        }
    }
}

fn framed(st: &SceneStatics, layers: &Layers) -> ViewTarget {
    ViewTarget::framed(
        st,
        &CameraOptions::default(),
        layers,
        (1280, 720),
        CameraMove::default(),
    )
}

#[test]
fn a_swarm_past_the_threshold_is_a_point_cloud_moved_by_one_transform() {
    let n = SWARM_POINT_CLOUD + 1_000;
    let tl = swarm(n);
    let st = SceneStatics::new(tl.as_ref());
    let cs = st.cloud.as_ref().expect("a point cloud");
    assert_eq!((st.n, st.start_pos.len()), (n, n));
    assert!(st.end_pos.is_empty());
    assert_eq!(st.sample_pos.len(), st.sample_t.len() * cs.detail.len());
    // Every stride-th spacecraft and each rotation's limiting one, once each, in order.
    let limiting: Vec<usize> = [0.25, 0.75]
        .iter()
        .map(|f| tl.snapshot(f * tl.info().duration()).limiting_spacecraft)
        .collect();
    for i in (0..n).step_by(cs.stride).chain(limiting.iter().copied()) {
        assert!(cs.slot(i).is_some(), "{i} is not detailed");
    }
    assert!(cs.detail.windows(2).all(|w| w[0] < w[1]));
    assert!(cs.detail.len() <= n.div_ceil(cs.stride) + 2);

    let layers = Layers::default();
    let view = framed(&st, &layers);
    for t in times(tl.as_ref()) {
        let sparse = tl.sparse_snapshot(t, &cs.detail);
        let f = Frame::build_sparse(&st, &sparse, &view, &layers);
        let cloud = f.cloud.as_ref().expect("the frame's cloud");
        assert!(cloud.positions.is_none() && cloud.id == cs.id);
        // The transform of the start positions is where the whole snapshot has them, and where
        // the frame of the whole snapshot puts its points.
        let snap = tl.snapshot(t);
        let full = Frame::build(&st, &snap, &view, &layers);
        let each = full.cloud.as_ref().unwrap().positions.as_ref().unwrap();
        for i in (0..n).step_by(997) {
            let want = st.local(&snap.spacecraft[i].position);
            let got = cloud.transform.transform_point3(st.start_pos[i]);
            assert!(
                (got - want).length() < 2e-3,
                "t = {t}, {i}: {got} vs {want}"
            );
            assert_eq!(each[i], want);
        }
        assert_eq!((&full.bodies, &full.fuel), (&f.bodies, &f.fuel));
        // Bodies, spheres and a label for the detailed ones only; the limiting one labelled.
        assert_eq!(f.bodies.len(), cs.detail.len());
        assert_eq!(f.labels.len(), 1);
        assert!(f.labels[0].limiting);
        assert_eq!(
            f.labels[0].text,
            tl.info().spacecraft_names[snap.limiting_spacecraft]
        );
    }
}

#[test]
fn the_fuel_summary_is_a_full_sort_of_the_tanks() {
    let n = SWARM_POINT_CLOUD + 1_000;
    let tl = swarm(n);
    let st = SceneStatics::new(tl.as_ref());
    let cs = st.cloud.as_ref().unwrap();
    let layers = Layers::default();
    let view = framed(&st, &layers);
    let t = 0.6 * tl.info().duration();
    let sparse = tl.sparse_snapshot(t, &cs.detail);
    let f = Frame::build_sparse(&st, &sparse, &view, &layers);
    let sum = f.fuel.as_ref().expect("a fuel panel");
    let frac = |i: usize| (sparse.fuel[i] / st.info.initial_fuel[i]) as f32;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| frac(a).total_cmp(&frac(b)));
    let rows: Vec<usize> = sum.rows.iter().map(|r| r.spacecraft).collect();
    assert_eq!(rows, order[..f.layout.rows]);
    assert_eq!(sum.median, frac(order[n / 2]));
    assert_eq!((sum.n, sum.dry), (n, 0));
    for r in &sum.rows {
        assert_eq!(r.fuel, sparse.fuel[r.spacecraft]);
    }
    // Nothing was burnt yet at t = 0: the emptiest are the first spacecraft, all full.
    let sparse0 = tl.sparse_snapshot(0.0, &cs.detail);
    let f0 = Frame::build_sparse(&st, &sparse0, &view, &layers);
    let s0 = f0.fuel.unwrap();
    assert_eq!(s0.median, 1.0);
    assert!(s0.rows.iter().enumerate().all(|(k, r)| r.spacecraft == k));
}

#[test]
fn a_small_swarm_keeps_its_spheres_and_has_no_cloud() {
    let tl = swarm(SWARM_POINT_CLOUD);
    let st = SceneStatics::new(tl.as_ref());
    assert!(st.cloud.is_none());
    assert_eq!(st.sample_pos.len(), st.sample_t.len() * st.n);
    let layers = Layers::default();
    let f = Frame::build(&st, &tl.snapshot(1.0), &framed(&st, &layers), &layers);
    assert!(f.cloud.is_none() && f.fuel.is_none());
    // One sphere a body and the rotation point's marker.
    assert_eq!(f.spheres.len(), st.n + 1);
}

#[test]
fn a_frame_of_more_spacecraft_than_the_detailed_ones_draws_the_same() {
    let tl = swarm(SWARM_POINT_CLOUD + 1_000);
    let st = SceneStatics::new(tl.as_ref());
    let cs = st.cloud.as_ref().unwrap();
    let layers = Layers::default();
    let view = framed(&st, &layers);
    let t = 0.3 * tl.info().duration();
    let f = Frame::build_sparse(&st, &tl.sparse_snapshot(t, &cs.detail), &view, &layers);
    // The viewer also asks for its table's rows and the selected one; any order.
    let mut more: Vec<usize> = cs.detail.iter().rev().copied().collect();
    more.extend([3, 11, 5]);
    let g = Frame::build_sparse(&st, &tl.sparse_snapshot(t, &more), &view, &layers);
    assert_eq!(
        (&g.bodies, &g.labels, &g.lines),
        (&f.bodies, &f.labels, &f.lines)
    );
    assert_eq!(
        (&g.spheres, &g.cloud, &g.fuel),
        (&f.spheres, &f.cloud, &f.fuel)
    );
}
