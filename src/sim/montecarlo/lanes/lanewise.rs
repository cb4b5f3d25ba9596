//! The lane-by-lane arithmetic the derivative is built of: the state it reads, Hill's
//! acceleration, the saturation and JGCD's thrust norm.

use super::super::wide::{V3, Wide};

/// What a derivative reads: a state, or an RK4 stage's input y + h k computed entry by entry as
/// it is read (the operations of `engine::rk4_step`'s stage input).
pub(super) trait Input: Copy {
    fn at(self, i: usize) -> Wide;

    #[inline(always)]
    fn v3(self, i: usize) -> V3 {
        V3 {
            x: self.at(i),
            y: self.at(i + 1),
            z: self.at(i + 2),
        }
    }
}

impl Input for &[Wide] {
    #[inline(always)]
    fn at(self, i: usize) -> Wide {
        self[i]
    }
}

/// y + h k.
#[derive(Clone, Copy)]
pub(super) struct Staged<'a> {
    pub y: &'a [Wide],
    pub k: &'a [Wide],
    pub h: Wide,
}

impl Input for Staged<'_> {
    #[inline(always)]
    fn at(self, i: usize) -> Wide {
        self.y[i] + self.h * self.k[i]
    }
}

/// A state as plain doubles, lane after lane of each entry.
#[inline(always)]
pub(super) fn flat(y: &[Wide]) -> &[f64] {
    bytemuck::cast_slice(y)
}

#[inline(always)]
pub(super) fn flat_mut(y: &mut [Wide]) -> &mut [f64] {
    bytemuck::cast_slice_mut(y)
}

/// `Dynamics::acceleration` of Hill's equations, lane by lane.
#[inline(always)]
pub(super) fn hill(n: f64, r: V3, v: V3) -> V3 {
    let n2 = n * n;
    V3 {
        x: Wide::splat(3.0 * n2) * r.x + Wide::splat(2.0 * n) * v.y,
        y: Wide::splat(-2.0 * n) * v.x,
        z: Wide::splat(-n2) * r.z,
    }
}

/// The engine's saturation at tau_l: `u * (tau_l / |u|)` where |u| > tau_l. The square root and
/// the division keep the divider busy (it is what bounds this loop), so where every lane is
/// clearly below tau_l (|u|^2 < 0.999 tau_l^2: sqrt is monotonic and correctly rounded, so no
/// lane can round above tau_l) neither is computed; u * 1 would be u, bit for bit.
#[inline(always)]
pub(super) fn saturate(u: V3, cap: f64) -> V3 {
    let square = u.dot(u);
    if !square.gt(0.999 * (cap * cap)).any() {
        return u;
    }
    let norm = square.sqrt();
    u * Wide::select(norm.gt(cap), Wide::splat(cap) / norm, Wide::splat(1.0))
}

/// `engine::thrust_norm` for JGCD's frame (eq. 1); the on-axis branch (one more square root)
/// only where some lane is on the axis.
#[inline(always)]
pub(super) fn thrust_norm(u: V3, r: V3, z: V3) -> Wide {
    let axial = u.dot(z);
    let d = r - z * r.dot(z);
    let dn = d.norm();
    let rest = u - z * axial;
    let radial = rest.dot(d);
    let transverse = rest.dot(z.cross(d));
    let framed = axial.abs() + (radial.abs() + transverse.abs()) / dn;
    let off_axis = dn.gt(0.0);
    if off_axis.all() {
        return framed;
    }
    let on_axis = axial.abs() + rest.norm();
    Wide::select(off_axis, framed, on_axis)
}
