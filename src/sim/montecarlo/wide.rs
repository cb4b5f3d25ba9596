//! Arithmetic on [`LANES`] independent values at once, one Monte Carlo run per lane: every
//! operation is a plain loop over the lanes, which the compiler turns into SIMD instructions.
//! Each lane sees exactly the IEEE operations, in exactly the order, that nalgebra's `Vector3`
//! performs in the scalar engine (no FMA, no reassociation), so a run flown in a lane gives the
//! same bits as the run flown alone.

// Indexed loops over the lanes are the form that vectorises, closure-free (a closure would not
// inherit the caller's target features).
#![allow(clippy::needless_range_loop)]

use std::ops::{Add, Div, Mul, Sub};

use nalgebra::{Matrix3, Vector3};

/// Runs flown side by side: 8 doubles, one AVX-512 register or two AVX2 registers.
pub const LANES: usize = 8;

/// One value per lane.
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(transparent)]
pub struct Wide(pub [f64; LANES]);

/// One condition per lane, as all-one or all-zero bits: the form a vector compare gives, so
/// that a select is two bitwise operations (a mask of bools was rebuilt bit by bit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mask(pub [u64; LANES]);

impl Mask {
    pub const NONE: Mask = Mask([0; LANES]);
    pub const ALL: Mask = Mask([!0; LANES]);

    /// Lane `l`'s condition.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> bool {
        self.0[l] != 0
    }

    #[inline(always)]
    pub fn set(&mut self, l: usize, on: bool) {
        self.0[l] = bits_of(on);
    }

    /// Bit l set where lane l's condition holds.
    #[inline(always)]
    pub fn bits(&self) -> u8 {
        let mut b = 0;
        for l in 0..LANES {
            b |= ((self.0[l] & 1) as u8) << l;
        }
        b
    }

    /// Whether any lane's condition holds.
    #[inline(always)]
    pub fn any(&self) -> bool {
        let mut or = 0;
        for l in 0..LANES {
            or |= self.0[l];
        }
        or != 0
    }

    /// Whether every lane's condition holds.
    #[inline(always)]
    pub fn all(&self) -> bool {
        let mut and = !0;
        for l in 0..LANES {
            and &= self.0[l];
        }
        and != 0
    }
}

impl std::ops::BitAnd for Mask {
    type Output = Mask;
    #[inline(always)]
    fn bitand(self, o: Mask) -> Mask {
        let mut m = [0; LANES];
        for l in 0..LANES {
            m[l] = self.0[l] & o.0[l];
        }
        Mask(m)
    }
}

/// All ones where `c`.
#[inline(always)]
fn bits_of(c: bool) -> u64 {
    (c as u64).wrapping_neg()
}

macro_rules! lanewise {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for Wide {
            type Output = Wide;
            #[inline(always)]
            fn $f(self, o: Wide) -> Wide {
                let mut r = [0.0; LANES];
                for l in 0..LANES {
                    r[l] = self.0[l] $op o.0[l];
                }
                Wide(r)
            }
        }
    };
}

lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);
lanewise!(Div, div, /);

impl Wide {
    pub const ZERO: Wide = Wide([0.0; LANES]);

    #[inline(always)]
    pub fn splat(v: f64) -> Wide {
        Wide([v; LANES])
    }

    #[inline(always)]
    pub fn sqrt(self) -> Wide {
        let mut r = [0.0; LANES];
        for l in 0..LANES {
            r[l] = self.0[l].sqrt();
        }
        Wide(r)
    }

    #[inline(always)]
    pub fn abs(self) -> Wide {
        let mut r = [0.0; LANES];
        for l in 0..LANES {
            r[l] = self.0[l].abs();
        }
        Wide(r)
    }

    /// `f64::max` per lane.
    #[inline(always)]
    pub fn max(self, o: Wide) -> Wide {
        let mut r = [0.0; LANES];
        for l in 0..LANES {
            r[l] = self.0[l].max(o.0[l]);
        }
        Wide(r)
    }

    #[inline(always)]
    pub fn le(self, v: f64) -> Mask {
        let mut m = [0; LANES];
        for l in 0..LANES {
            m[l] = bits_of(self.0[l] <= v);
        }
        Mask(m)
    }

    #[inline(always)]
    pub fn gt(self, v: f64) -> Mask {
        let mut m = [0; LANES];
        for l in 0..LANES {
            m[l] = bits_of(self.0[l] > v);
        }
        Mask(m)
    }

    /// `a` where `m`, else `b`: the branch of the scalar code, taken per lane.
    #[inline(always)]
    pub fn select(m: Mask, a: Wide, b: Wide) -> Wide {
        let mut r = [0.0; LANES];
        for l in 0..LANES {
            let (a, b, m) = (a.0[l].to_bits(), b.0[l].to_bits(), m.0[l]);
            r[l] = f64::from_bits((a & m) | (b & !m));
        }
        Wide(r)
    }
}

/// A 3-vector per lane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3 {
    pub x: Wide,
    pub y: Wide,
    pub z: Wide,
}

impl Add for V3 {
    type Output = V3;
    #[inline(always)]
    fn add(self, o: V3) -> V3 {
        V3 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
}

impl Sub for V3 {
    type Output = V3;
    #[inline(always)]
    fn sub(self, o: V3) -> V3 {
        V3 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
}

/// `v * s` of nalgebra: each component times the lane's scalar.
impl Mul<Wide> for V3 {
    type Output = V3;
    #[inline(always)]
    fn mul(self, s: Wide) -> V3 {
        V3 {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
}

impl Div<Wide> for V3 {
    type Output = V3;
    #[inline(always)]
    fn div(self, s: Wide) -> V3 {
        V3 {
            x: self.x / s,
            y: self.y / s,
            z: self.z / s,
        }
    }
}

impl V3 {
    pub const ZERO: V3 = V3 {
        x: Wide::ZERO,
        y: Wide::ZERO,
        z: Wide::ZERO,
    };

    /// The same vector in every lane.
    #[inline(always)]
    pub fn splat(v: &Vector3<f64>) -> V3 {
        V3 {
            x: Wide::splat(v.x),
            y: Wide::splat(v.y),
            z: Wide::splat(v.z),
        }
    }

    /// Lane `l` as a `Vector3`.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> Vector3<f64> {
        Vector3::new(self.x.0[l], self.y.0[l], self.z.0[l])
    }

    /// Sets lane `l` to `v`.
    #[inline(always)]
    pub fn set_lane(&mut self, l: usize, v: &Vector3<f64>) {
        self.x.0[l] = v.x;
        self.y.0[l] = v.y;
        self.z.0[l] = v.z;
    }

    /// Components `i..i + 3` of a state.
    #[inline(always)]
    pub fn at(y: &[Wide], i: usize) -> V3 {
        V3 {
            x: y[i],
            y: y[i + 1],
            z: y[i + 2],
        }
    }

    #[inline(always)]
    pub fn put(self, y: &mut [Wide], i: usize) {
        y[i] = self.x;
        y[i + 1] = self.y;
        y[i + 2] = self.z;
    }

    /// nalgebra's 3-vector dot: (x x' + y y') + z z'.
    #[inline(always)]
    pub fn dot(self, o: V3) -> Wide {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// nalgebra's norm: the square root of the dot with itself.
    #[inline(always)]
    pub fn norm(self) -> Wide {
        self.dot(self).sqrt()
    }

    /// nalgebra's cross product, component by component.
    #[inline(always)]
    pub fn cross(self, b: V3) -> V3 {
        V3 {
            x: self.y * b.z - self.z * b.y,
            y: self.z * b.x - self.x * b.z,
            z: self.x * b.y - self.y * b.x,
        }
    }

    #[inline(always)]
    pub fn select(m: Mask, a: V3, b: V3) -> V3 {
        V3 {
            x: Wide::select(m, a.x, b.x),
            y: Wide::select(m, a.y, b.y),
            z: Wide::select(m, a.z, b.z),
        }
    }
}

/// A 3x3 matrix per lane, by rows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct M3(pub [[Wide; 3]; 3]);

impl M3 {
    /// The same matrix in every lane.
    #[inline(always)]
    pub fn splat(m: &Matrix3<f64>) -> M3 {
        M3(std::array::from_fn(|r| {
            std::array::from_fn(|c| Wide::splat(m[(r, c)]))
        }))
    }

    /// nalgebra's matrix times vector (gemv, column after column): row . u accumulated as
    /// (m0 u0 + m1 u1) + m2 u2.
    #[inline(always)]
    pub fn mul(&self, u: V3) -> V3 {
        V3 {
            x: row_times(&self.0[0], u),
            y: row_times(&self.0[1], u),
            z: row_times(&self.0[2], u),
        }
    }
}

/// A plain function, not a closure: a closure would not inherit the caller's target features.
#[inline(always)]
fn row_times(r: &[Wide; 3], u: V3) -> Wide {
    r[0] * u.x + r[1] * u.y + r[2] * u.z
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};

    fn lanes_of(f: impl Fn(usize) -> Vector3<f64>) -> V3 {
        let mut v = V3::ZERO;
        for l in 0..LANES {
            v.set_lane(l, &f(l));
        }
        v
    }

    #[test]
    fn each_lane_gives_nalgebras_bits() {
        let a = |l: usize| Vector3::new(0.1 + l as f64, -3.7e-3 * l as f64, 7.3 / (l + 1) as f64);
        let b = |l: usize| Vector3::new(1.0 / 3.0, 2.9e5 - l as f64, -0.77 * l as f64);
        let m: Vec<Matrix3<f64>> = (0..LANES)
            .map(|l| {
                let axis = Unit::new_normalize(Vector3::new(1.0, l as f64, 0.3));
                *Rotation3::from_axis_angle(&axis, 0.01 * (l + 1) as f64).matrix()
            })
            .collect();
        let mut wide_m = M3([[Wide::ZERO; 3]; 3]);
        for (l, ml) in m.iter().enumerate() {
            for r in 0..3 {
                for c in 0..3 {
                    wide_m.0[r][c].0[l] = ml[(r, c)];
                }
            }
        }
        let (wa, wb) = (lanes_of(a), lanes_of(b));
        let (cross, dot, norm, mv) = (wa.cross(wb), wa.dot(wb), wa.norm(), wide_m.mul(wb));
        for l in 0..LANES {
            let (al, bl) = (a(l), b(l));
            assert_eq!(cross.lane(l), al.cross(&bl));
            assert_eq!(dot.0[l].to_bits(), al.dot(&bl).to_bits());
            assert_eq!(norm.0[l].to_bits(), al.norm().to_bits());
            assert_eq!(mv.lane(l), m[l] * bl);
        }
    }
}
