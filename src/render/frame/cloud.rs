//! A swarm's frame (more than [`crate::limits::SWARM_POINT_CLOUD`] spacecraft): every body as a
//! point of a cloud that the GPU moves by one rigid motion, spheres, trails and arrows for the
//! detailed spacecraft only, the limiting one labelled, and the fuel panel as a summary.

use glam::{Mat4, Vec3};

use super::{Body, Ctx, Frame, Label, TrailSpan, thrust_arrow};
use crate::limits::SWARM_DRY_MARKERS;
use crate::render::Layers;
use crate::render::lines::LineBatch;
use crate::render::palette::rgba;
use crate::render::scene::{CloudStatics, SceneStatics};
use crate::render::style::{SphereFlags, SphereInstance};
use crate::sim::snapshot::{Positions, RigidPose, SparseSnapshot};

/// Every body of a swarm as a point.
#[derive(Clone, Debug, PartialEq)]
pub struct Cloud {
    /// Local positions at t = 0 ([`SceneStatics::start_pos`]) to local positions now.
    pub transform: Mat4,
    /// Each local position now, where the formation is not rigid (`transform` is then the
    /// identity and these are drawn instead of the base).
    pub positions: Option<Vec<Vec3>>,
    /// The statics' cloud ([`CloudStatics::id`]): whose base positions to draw.
    pub id: u64,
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

/// Fraction of spacecraft `i`'s tank left (0 where unknown), as the overlay reads it.
pub(crate) fn fuel_fraction(st: &SceneStatics, i: usize, fuel: f64) -> f32 {
    let f0 = st.info.initial_fuel.get(i).copied().unwrap_or(f64::NAN);
    if f0.is_finite() && f0 > 0.0 && fuel.is_finite() {
        (fuel / f0).clamp(0.0, 1.0) as f32
    } else {
        0.0
    }
}

/// The fuel panel of `sp` with `rows` rows.
pub(crate) fn fuel_summary(st: &SceneStatics, sp: &SparseSnapshot, rows: usize) -> FuelSummary {
    let n = st.n.min(sp.fuel.len());
    let is_dry = |i: usize| sp.dry.get(i).copied().unwrap_or(false) || sp.fuel[i] <= 0.0;
    let mut order: Vec<(f32, u32)> = (0..n)
        .map(|i| (fuel_fraction(st, i, sp.fuel[i]), i as u32))
        .collect();
    let cmp = |a: &(f32, u32), b: &(f32, u32)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
    let median = if n > 0 {
        order.select_nth_unstable_by(n / 2, cmp).1.0
    } else {
        0.0
    };
    let k = rows.min(n);
    if k > 0 && k < n {
        order.select_nth_unstable_by(k - 1, cmp);
    }
    let mut first = order[..k].to_vec();
    first.sort_unstable_by(cmp);
    FuelSummary {
        rows: first
            .iter()
            .map(|&(_, i)| FuelRow {
                spacecraft: i as usize,
                fuel: sp.fuel[i as usize],
                dry: is_dry(i as usize),
            })
            .collect(),
        median,
        dry: (0..n).filter(|&i| is_dry(i)).count(),
        n,
    }
}

/// `pose` (world) as a map of local positions: R p + (R o + d - o) for the scene origin o.
fn local_transform(st: &SceneStatics, pose: &RigidPose) -> Mat4 {
    let o = st.origin;
    let t = pose.rotation * o + pose.translation - o;
    let m = pose.rotation.matrix();
    let col = |j: usize| [m[(0, j)] as f32, m[(1, j)] as f32, m[(2, j)] as f32, 0.0];
    Mat4::from_cols_array_2d(&[
        col(0),
        col(1),
        col(2),
        [t.x as f32, t.y as f32, t.z as f32, 1.0],
    ])
}

/// The cloud of `sp`.
pub(crate) fn cloud(st: &SceneStatics, cs: &CloudStatics, sp: &SparseSnapshot) -> Cloud {
    match &sp.positions {
        Positions::Rigid(pose) => Cloud {
            transform: local_transform(st, pose),
            positions: None,
            id: cs.id,
        },
        Positions::Each(ps) => Cloud {
            transform: Mat4::IDENTITY,
            positions: Some(ps.iter().map(|p| st.local(p)).collect()),
            id: cs.id,
        },
    }
}

/// Local position now of spacecraft `i` of the cloud.
fn cloud_position(st: &SceneStatics, cloud: &Cloud, i: usize) -> Vec3 {
    match &cloud.positions {
        Some(ps) => ps.get(i).copied().unwrap_or(Vec3::NAN),
        None => st
            .start_pos
            .get(i)
            .map_or(Vec3::NAN, |p| cloud.transform.transform_point3(*p)),
    }
}

/// The first [`SWARM_DRY_MARKERS`] dry tanks: a dry sphere over their point.
fn dry_markers(c: &Ctx, sp: &SparseSnapshot, cloud: &Cloud, f: &mut Frame) {
    let st = c.st;
    let dry = (0..c.n).filter(|&i| sp.dry.get(i).copied().unwrap_or(false) || sp.fuel[i] <= 0.0);
    for i in dry.take(SWARM_DRY_MARKERS) {
        let p = cloud_position(st, cloud, i);
        if p.is_finite() {
            f.spheres.push(SphereInstance {
                center: p.to_array(),
                radius: c.r_body,
                color: rgba(st.colors[i], 1.0),
                flags: SphereFlags::DRY,
                ..Default::default()
            });
        }
    }
}

/// The trails of the detailed spacecraft.
pub(crate) fn trails(c: &Ctx, cs: &CloudStatics, out: &mut LineBatch) {
    let (st, snap) = (c.st, c.snap);
    let span = TrailSpan::new(c);
    let m = cs.detail.len();
    for (j, (&i, sc)) in cs.detail.iter().zip(&snap.spacecraft).enumerate() {
        let now = st.local(&sc.position);
        span.draw(c, st.colors[i], |k| st.sample_pos[k * m + j], now, out);
    }
}

/// The detailed spacecraft: sphere and thrust arrow; the limiting one outlined and labelled.
pub(crate) fn details(c: &Ctx, cs: &CloudStatics, layers: &Layers, f: &mut Frame) {
    let (st, snap) = (c.st, c.snap);
    for (j, (&i, sc)) in cs.detail.iter().zip(&snap.spacecraft).enumerate() {
        let p = st.local(&sc.position);
        if !p.is_finite() {
            continue;
        }
        let limiting = snap.limiting_spacecraft == i;
        let dry = sc.dry || (sc.fuel.is_finite() && sc.fuel <= 0.0);
        f.bodies.push(Body {
            spacecraft: i,
            center: p,
            dry,
        });
        f.spheres.push(SphereInstance {
            center: p.to_array(),
            radius: c.r_body,
            color: rgba(st.colors[i], 1.0),
            flags: if dry {
                SphereFlags::DRY
            } else {
                SphereFlags::empty()
            },
            outline: if limiting { 0.9 } else { 0.0 },
            ..Default::default()
        });
        if layers.thrust && st.thrust_max > 0.0 && !dry {
            // The arrow starts at the sphere as drawn (a radius of at least 3 points, as the
            // shader draws it), not inside it.
            let drawn = c.cam.project(p).map_or(c.r_body, |(_, _, depth)| {
                c.r_body.max(3.0 * c.px * c.cam.world_per_pixel(depth))
            });
            thrust_arrow(
                &Ctx {
                    r_body: drawn,
                    ..*c
                },
                j,
                p,
                f,
            );
        }
        if layers.labels
            && limiting
            && let Some((x, y, depth)) = c.cam.project(p)
        {
            f.labels.push(Label {
                x,
                y,
                r_px: (c.r_body / c.cam.world_per_pixel(depth)).max(3.0),
                text: st.names[i].clone(),
                color: st.colors[i],
                limiting,
                dry,
            });
        }
    }
}

/// The cloud, its dry markers and the fuel summary of `sp`.
pub(crate) fn bodies(c: &Ctx, cs: &CloudStatics, sp: &SparseSnapshot, f: &mut Frame) {
    let cloud = cloud(c.st, cs, sp);
    dry_markers(c, sp, &cloud, f);
    f.cloud = Some(cloud);
    if f.layout.panel.is_some() {
        f.fuel = Some(fuel_summary(c.st, sp, f.layout.rows));
    }
}
