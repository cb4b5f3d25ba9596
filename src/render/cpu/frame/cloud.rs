//! A swarm's frame (more than [`crate::limits::SWARM_POINT_CLOUD`] spacecraft): every body as a
//! point of a cloud that the GPU moves by one rigid motion, spheres, trails and arrows for the
//! detailed spacecraft only, the limiting one labelled, and the fuel panel as a summary.

use glam::{Mat4, Vec3};

use super::bodies::{TrailSpan, plumes, push_body, thrust_arrow};
use super::ctx::Ctx;
use super::data::{Cloud, Frame, FuelRow, FuelSummary, Label};
use crate::limits::SWARM_DRY_MARKERS;
use crate::render::cpu::camera::Camera;
use crate::render::cpu::lines::LineBatch;
use crate::render::cpu::options::Layers;
use crate::render::cpu::palette::rgba;
use crate::render::cpu::scene::{CloudStatics, SceneStatics};
use crate::render::cpu::style::{SphereFlags, SphereInstance};
use crate::sim::snapshot::{Positions, RigidPose, SparseSnapshot};

/// Fraction of spacecraft `i`'s tank left (0 where unknown), as the overlay reads it.
pub(crate) fn fuel_fraction(st: &SceneStatics, i: usize, fuel: f64) -> f32 {
    let f0 = st.info.initial_fuel.get(i).copied().unwrap_or(f64::NAN);
    if f0.is_finite() && f0 > 0.0 && fuel.is_finite() {
        (fuel / f0).clamp(0.0, 1.0) as f32
    } else {
        0.0
    }
}

/// The `k` smallest of `(fraction, index)` pairs, in order (ties by index).
fn smallest(fracs: &[f32], k: usize) -> Vec<(f32, u32)> {
    let key = |a: &(f32, u32), b: &(f32, u32)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
    let mut best: Vec<(f32, u32)> = Vec::with_capacity(k + 1);
    for (i, &f) in fracs.iter().enumerate() {
        let e = (f, i as u32);
        if best.len() == k && best.last().is_none_or(|l| key(&e, l).is_ge()) {
            continue;
        }
        let at = best.partition_point(|b| key(b, &e).is_lt());
        best.insert(at, e);
        best.truncate(k);
    }
    best
}

/// The fuel panel of `sp` with `rows` rows: one pass for the fractions, the emptiest and the dry
/// count, and a selection for the median.
pub(crate) fn fuel_summary(st: &SceneStatics, sp: &SparseSnapshot, rows: usize) -> FuelSummary {
    use rayon::prelude::*;
    let n = st.n.min(sp.fuel.len());
    let is_dry = |i: usize| sp.dry.get(i).copied().unwrap_or(false) || sp.fuel[i] <= 0.0;
    let mut fracs: Vec<f32> = (0..n)
        .into_par_iter()
        .with_min_len(16_384)
        .map(|i| fuel_fraction(st, i, sp.fuel[i]))
        .collect();
    let first = smallest(&fracs, rows.min(n));
    let dry = (0..n).into_par_iter().filter(|&i| is_dry(i)).count();
    let median = if n > 0 {
        *fracs.select_nth_unstable_by(n / 2, f32::total_cmp).1
    } else {
        0.0
    };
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
        dry,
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

/// The pixels of a `width` x `height` view that the box `bounds`, moved by `transform`, can
/// cover (`None`: the box reaches behind the camera, so anywhere).
fn screen_rect(
    cam: &Camera,
    (width, height): (u32, u32),
    bounds: [Vec3; 2],
    transform: Mat4,
) -> Option<[u32; 4]> {
    let [lo, hi] = bounds;
    if !(lo.is_finite() && hi.is_finite()) {
        return Some([0, 0, 0, 0]);
    }
    let (mut x0, mut y0, mut x1, mut y1) = (
        f32::INFINITY,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NEG_INFINITY,
    );
    for k in 0..8 {
        let pick = |bit: usize, a: f32, b: f32| if k & bit == 0 { a } else { b };
        let corner = Vec3::new(
            pick(1, lo.x, hi.x),
            pick(2, lo.y, hi.y),
            pick(4, lo.z, hi.z),
        );
        let (x, y, _) = cam.project(transform.transform_point3(corner))?;
        (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
    }
    // A pixel of margin: a point lands on the pixel its projection falls in.
    let clamp = |v: f32, max: u32| (v.max(0.0) as u32).min(max);
    let (ax, ay) = (clamp(x0 - 1.0, width), clamp(y0 - 1.0, height));
    let (bx, by) = (clamp(x1 + 2.0, width), clamp(y1 + 2.0, height));
    Some([ax, ay, bx - ax, by - ay])
}

/// The cloud of `sp` seen by `cam` in a `size` view.
pub(crate) fn cloud(c: &Ctx, cs: &CloudStatics, sp: &SparseSnapshot, size: (u32, u32)) -> Cloud {
    let st = c.st;
    match &sp.positions {
        Positions::Rigid(pose) => {
            let transform = local_transform(st, pose);
            Cloud {
                transform,
                positions: None,
                id: cs.id,
                rect: screen_rect(c.cam, size, cs.bounds, transform),
            }
        }
        Positions::Each(ps) => Cloud {
            transform: Mat4::IDENTITY,
            positions: Some(ps.iter().map(|p| st.local(p)).collect()),
            id: cs.id,
            rect: None,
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

/// For each detailed spacecraft (in `cs.detail`'s order), its slot in `sp`'s states, if `sp`
/// holds it (a caller may ask for more spacecraft than the detailed ones, in any order).
pub(crate) fn detail_slots(cs: &CloudStatics, sp: &SparseSnapshot) -> Vec<Option<usize>> {
    let held = sp.snapshot.spacecraft.len().min(sp.which.len());
    let which = &sp.which[..held];
    let sorted = which.windows(2).all(|w| w[0] < w[1]);
    cs.detail
        .iter()
        .map(|i| {
            if sorted {
                which.binary_search(i).ok()
            } else {
                which.iter().position(|w| w == i)
            }
        })
        .collect()
}

/// The detailed spacecraft that `slots` finds: (place in `detail`, index, state's slot).
fn held<'a>(
    cs: &'a CloudStatics,
    slots: &'a [Option<usize>],
) -> impl Iterator<Item = (usize, usize, usize)> + 'a {
    cs.detail
        .iter()
        .zip(slots)
        .enumerate()
        .filter_map(|(j, (&i, k))| k.map(|k| (j, i, k)))
}

/// The trails of the detailed spacecraft.
pub(crate) fn trails(c: &Ctx, cs: &CloudStatics, slots: &[Option<usize>], out: &mut LineBatch) {
    let (st, snap) = (c.st, c.snap);
    let span = TrailSpan::new(c);
    let m = cs.detail.len();
    for (j, i, k) in held(cs, slots) {
        let now = st.local(&snap.spacecraft[k].position);
        span.draw(c, st.colors[i], |s| st.sample_pos[s * m + j], now, out);
    }
}

/// The detailed spacecraft: sphere and thrust arrow; the limiting one outlined and labelled.
pub(crate) fn details(
    c: &Ctx,
    (cs, slots): (&CloudStatics, &[Option<usize>]),
    layers: &Layers,
    f: &mut Frame,
) {
    let (st, snap) = (c.st, c.snap);
    for (_, i, k) in held(cs, slots) {
        let sc = &snap.spacecraft[k];
        let p = st.local(&sc.position);
        if !p.is_finite() {
            continue;
        }
        let limiting = snap.limiting_spacecraft == i;
        let dry = sc.empty();
        push_body(c, f, (i, p, dry), if limiting { 0.9 } else { 0.0 });
        // Arrows and plumes start at the sphere as drawn (a radius of at least 3 points, as the
        // shader draws it), not inside it.
        let drawn = c.cam.project(p).map_or(c.r_body, |(_, _, depth)| {
            c.r_body.max(3.0 * c.px * c.cam.world_per_pixel(depth))
        });
        if layers.thrusters && !dry {
            let at_sphere = Ctx {
                r_body: drawn,
                ..*c
            };
            plumes(&at_sphere, (i, k), p, f);
        }
        if layers.thrust && st.thrust_max > 0.0 && !dry {
            thrust_arrow(
                &Ctx {
                    r_body: drawn,
                    ..*c
                },
                k,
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
    let cloud = cloud(c, cs, sp, (f.view.width, f.view.height));
    dry_markers(c, sp, &cloud, f);
    f.cloud = Some(cloud);
    if f.layout.panel.is_some() {
        f.fuel = Some(fuel_summary(c.st, sp, f.layout.rows));
    }
}
