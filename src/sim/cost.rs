//! The cost J of a rotation point (JGCD eq. 2 or 3), evaluated fast over the plane perpendicular
//! to the axis (ERRATA.md choice 2: moving r_R along z changes no d_l).

use nalgebra::{Unit, Vector3};
use rayon::prelude::*;

use super::model::{Cost, Spacecraft};
use super::profile::PulseEquation;

/// Above this many spacecraft one evaluation of J is split across threads.
const PARALLEL_MIN_SPACECRAFT: usize = 32_768;

/// From this many spacecraft on, J is summed in `LANES` lanes with `ln_positive` (vectorised);
/// below it, one spacecraft after the other with `f64::ln`.
const LANES_MIN_SPACECRAFT: usize = 1024;

/// Lanes of the vectorised loops over a long formation.
const LANES: usize = 8;

/// ln x for a positive normal x, within one ulp of `f64::ln` (the FreeBSD/musl e_log.c reduction
/// x = 2^k (1 + f), sqrt(2)/2 <= 1 + f < sqrt(2), and its polynomial in s = f / (2 + f), with
/// fdlibm's constants),
/// branch-free so that a loop of it vectorises. Any other input gives a finite value that the
/// caller must not use (`fuel_sums_lanes` multiplies it by f <= 0 or a subnormal f and drops it).
#[inline(always)]
fn ln_positive(x: f64) -> f64 {
    const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
    const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
    const LG1: f64 = f64::from_bits(0x3fe5_5555_5555_5593);
    const LG2: f64 = f64::from_bits(0x3fd9_9999_9997_fa04);
    const LG3: f64 = f64::from_bits(0x3fd2_4924_9422_9359);
    const LG4: f64 = f64::from_bits(0x3fcc_71c5_1d8e_78af);
    const LG5: f64 = f64::from_bits(0x3fc7_4664_96cb_03de);
    const LG6: f64 = f64::from_bits(0x3fc3_9a09_d078_c69f);
    const LG7: f64 = f64::from_bits(0x3fc2_f112_df3e_5244);
    const SQRT_HALF_BITS: u64 = 0x3fe6_a09e_667f_3bcd;
    let ix = x.to_bits().wrapping_sub(SQRT_HALF_BITS);
    let kf = (((ix as i64) >> 52) as i32) as f64;
    let f = f64::from_bits((ix & 0x000f_ffff_ffff_ffff) + SQRT_HALF_BITS) - 1.0;
    let hfsq = 0.5 * f * f;
    let s = f / (2.0 + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * (LG2 + w * (LG4 + w * LG6));
    let t2 = z * (LG1 + w * (LG3 + w * (LG5 + w * LG7)));
    let r = t2 + t1;
    s * (hfsq + r) + kf * LN2_LO - hfsq + f + kf * LN2_HI
}

/// An orthonormal basis (e1, e2) of the plane perpendicular to z.
pub fn plane_basis(axis: &Unit<Vector3<f64>>) -> (Vector3<f64>, Vector3<f64>) {
    let z = axis.into_inner();
    let helper = if z.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let e1 = (helper - z * z.dot(&helper)).normalize();
    let e2 = z.cross(&e1);
    (e1, e2)
}

/// How fuel use follows from the geometry: every model gives dF_l = k * (gamma_l M_l) * ||d_l||
/// with one scale k that depends on the rotation point only through a few sums.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FuelModel {
    /// JGCD: k = eq. 16 per unit gamma M ||d||, c from eq. 12 with rho = max_l M_l ||d_l|| / tau_l.
    Jgcd {
        equation: PulseEquation,
        duration: f64,
    },
    /// ACC eqs. 3-10: k = 2 t_w A with A = 1/rho (eq. 4) and t_w from eq. 10 with lambda.
    AccTradeOff { angle: f64, lambda: f64 },
    /// ACC with t_f given: t_w from eq. 7 (corrected), k = 2 t_w A.
    AccFixedTime { angle: f64, duration: f64 },
}

impl FuelModel {
    fn needs_burn_sum(&self) -> bool {
        matches!(self, FuelModel::AccTradeOff { .. })
    }

    /// The scale k, given rho = max_l (M_l/tau_l) ||d_l|| and P = sum_l gamma_l M_l ||d_l||;
    /// None where the rotation cannot be done (t_f < t_f,min).
    pub fn scale(&self, rho: f64, burn_sum: f64) -> Option<f64> {
        match *self {
            FuelModel::Jgcd { equation, duration } => {
                if rho <= 0.0 {
                    // Every spacecraft on the axis: nothing moves, the limit c -> 0 of eq. 16.
                    let p = equation.angle;
                    return Some((2.0 * p + p * p) / duration);
                }
                let (c, _) = equation
                    .pulse_fraction(PulseEquation::k(duration, rho))
                    .ok()?;
                let m = 1.0 - c;
                let p = equation.angle;
                Some((2.0 * p * m + p * p * (1.0 - 4.0 * c / 3.0)) / (duration * m * m))
            }
            FuelModel::AccTradeOff { angle, lambda } => {
                if rho <= 0.0 {
                    return Some(0.0);
                }
                // t_w = F / (2 sum gamma alpha) with F from eq. 10; A sum gamma alpha = A^2 P.
                let a = 1.0 / rho;
                Some(2.0 * (a * lambda * angle / (2.0 * a * burn_sum + lambda)).sqrt())
            }
            FuelModel::AccFixedTime { angle, duration } => {
                if rho <= 0.0 {
                    return Some(0.0);
                }
                let a = 1.0 / rho;
                let disc = duration * duration / 4.0 - angle / a;
                if disc < 0.0 {
                    return None;
                }
                // t_w = t_f/2 - sqrt(t_f^2/4 - theta/A), in the form that does not cancel.
                let tw = (angle / a) / (duration / 2.0 + disc.sqrt());
                Some(2.0 * tw * a)
            }
        }
    }
}

/// The formation projected on the plane perpendicular to z, in structure-of-arrays form.
#[derive(Clone, Debug)]
pub struct PlanarFormation {
    /// Origin of the plane coordinates: the formation's centroid.
    pub origin: Vector3<f64>,
    pub axis: Unit<Vector3<f64>>,
    pub e1: Vector3<f64>,
    pub e2: Vector3<f64>,
    pub a: Vec<f64>,
    pub b: Vec<f64>,
    /// M_l / tau_l.
    pub weight: Vec<f64>,
    /// gamma_l M_l as the planner knows it (no fault factor).
    pub burn: Vec<f64>,
    /// f_l(t_0).
    pub fuel: Vec<f64>,
    fuel_mean: f64,
}

/// The cost to minimise and its weight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CostSpec {
    pub model: FuelModel,
    pub cost: Cost,
    pub mu: f64,
}

impl PlanarFormation {
    pub fn new(spacecraft: &[Spacecraft], axis: &Unit<Vector3<f64>>) -> Self {
        let n = spacecraft.len().max(1) as f64;
        let origin = spacecraft
            .iter()
            .fold(Vector3::zeros(), |s, sc| s + sc.position)
            / n;
        let (e1, e2) = plane_basis(axis);
        let rel = |sc: &Spacecraft| sc.position - origin;
        let fuel: Vec<f64> = spacecraft.iter().map(|s| s.fuel).collect();
        let fuel_mean = fuel.iter().sum::<f64>() / n;
        PlanarFormation {
            origin,
            axis: *axis,
            e1,
            e2,
            a: spacecraft.iter().map(|s| rel(s).dot(&e1)).collect(),
            b: spacecraft.iter().map(|s| rel(s).dot(&e2)).collect(),
            weight: spacecraft
                .iter()
                .map(|s| s.inverse_acceleration())
                .collect(),
            burn: spacecraft.iter().map(|s| s.gamma * s.mass).collect(),
            fuel,
            fuel_mean,
        }
    }

    pub fn len(&self) -> usize {
        self.a.len()
    }

    pub fn is_empty(&self) -> bool {
        self.a.is_empty()
    }

    /// The point r_R = origin + u e1 + v e2: on the axis, the one nearest the centroid.
    pub fn point(&self, uv: [f64; 2]) -> Vector3<f64> {
        self.origin + self.e1 * uv[0] + self.e2 * uv[1]
    }

    /// Plane coordinates of a point (its projection).
    pub fn coordinates(&self, p: &Vector3<f64>) -> [f64; 2] {
        let r = p - self.origin;
        [r.dot(&self.e1), r.dot(&self.e2)]
    }

    /// rho(x) = max_l (M_l / tau_l) ||d_l|| (eq. 5) and P = sum_l gamma_l M_l ||d_l||.
    fn limits(
        &self,
        uv: [f64; 2],
        with_burn_sum: bool,
        range: std::ops::Range<usize>,
    ) -> (f64, f64) {
        let (u, v) = (uv[0], uv[1]);
        let (mut rho2, mut p) = (0.0_f64, 0.0_f64);
        let a = &self.a[range.clone()];
        let b = &self.b[range.clone()];
        let w = &self.weight[range.clone()];
        let s = &self.burn[range];
        if with_burn_sum {
            for i in 0..a.len() {
                let d2 = (a[i] - u) * (a[i] - u) + (b[i] - v) * (b[i] - v);
                rho2 = rho2.max(w[i] * w[i] * d2);
                p += s[i] * d2.sqrt();
            }
        } else {
            for i in 0..a.len() {
                let d2 = (a[i] - u) * (a[i] - u) + (b[i] - v) * (b[i] - v);
                rho2 = rho2.max(w[i] * w[i] * d2);
            }
        }
        (rho2, p)
    }

    /// Sums over spacecraft of (dF^2, f, f ln f, (f - mean)^2, f - mean), or None if a tank
    /// would run dry (ERRATA.md choice 5).
    fn fuel_sums(&self, uv: [f64; 2], k: f64, range: std::ops::Range<usize>) -> Option<[f64; 5]> {
        let (u, v) = (uv[0], uv[1]);
        let a = &self.a[range.clone()];
        let b = &self.b[range.clone()];
        let s = &self.burn[range.clone()];
        let f0 = &self.fuel[range];
        let mut sums = [0.0_f64; 5];
        let mut dry = false;
        for i in 0..a.len() {
            let d = ((a[i] - u) * (a[i] - u) + (b[i] - v) * (b[i] - v)).sqrt();
            let used = k * s[i] * d;
            let f = f0[i] - used;
            dry |= f < 0.0;
            sums[0] += used * used;
            sums[1] += f;
            sums[2] += if f > 0.0 { f * f.ln() } else { 0.0 };
            let dev = f - self.fuel_mean;
            sums[3] += dev * dev;
            sums[4] += dev;
        }
        (!dry).then_some(sums)
    }

    /// `limits` for a long range, in `LANES` independent lanes so that it vectorises (the max is
    /// exact in any order; the sum P is reassociated, as the parallel split already does).
    #[inline(always)]
    fn limits_lanes_body(
        &self,
        uv: [f64; 2],
        with_burn_sum: bool,
        range: std::ops::Range<usize>,
    ) -> (f64, f64) {
        let (u, v) = (uv[0], uv[1]);
        let a = &self.a[range.clone()];
        let b = &self.b[range.clone()];
        let w = &self.weight[range.clone()];
        let s = &self.burn[range];
        let whole = a.len() / LANES * LANES;
        let (mut rho2, mut p) = ([0.0_f64; LANES], [0.0_f64; LANES]);
        for j in (0..whole).step_by(LANES) {
            let (a, b, w, s) = (
                &a[j..j + LANES],
                &b[j..j + LANES],
                &w[j..j + LANES],
                &s[j..j + LANES],
            );
            for l in 0..LANES {
                let d2 = (a[l] - u) * (a[l] - u) + (b[l] - v) * (b[l] - v);
                let r = w[l] * w[l] * d2;
                rho2[l] = if r > rho2[l] { r } else { rho2[l] };
                if with_burn_sum {
                    p[l] += s[l] * d2.sqrt();
                }
            }
        }
        let mut rho2 = rho2.iter().fold(0.0_f64, |x, &y| x.max(y));
        let mut p = p.iter().sum::<f64>();
        for i in whole..a.len() {
            let d2 = (a[i] - u) * (a[i] - u) + (b[i] - v) * (b[i] - v);
            rho2 = rho2.max(w[i] * w[i] * d2);
            if with_burn_sum {
                p += s[i] * d2.sqrt();
            }
        }
        (rho2, p)
    }

    /// `fuel_sums` for a long range, in `LANES` lanes with `ln_positive` (within an ulp of `ln`),
    /// so that the logarithms vectorise: they are most of the cost of J for a large formation.
    #[inline(always)]
    fn fuel_sums_lanes_body(
        &self,
        uv: [f64; 2],
        k: f64,
        range: std::ops::Range<usize>,
    ) -> Option<[f64; 5]> {
        let (u, v) = (uv[0], uv[1]);
        let a = &self.a[range.clone()];
        let b = &self.b[range.clone()];
        let s = &self.burn[range.clone()];
        let f0 = &self.fuel[range];
        let mean = self.fuel_mean;
        let whole = a.len() / LANES * LANES;
        let mut lanes = [[0.0_f64; LANES]; 5];
        let mut dry = [false; LANES];
        for j in (0..whole).step_by(LANES) {
            let (a, b, s, f0) = (
                &a[j..j + LANES],
                &b[j..j + LANES],
                &s[j..j + LANES],
                &f0[j..j + LANES],
            );
            for l in 0..LANES {
                let d = ((a[l] - u) * (a[l] - u) + (b[l] - v) * (b[l] - v)).sqrt();
                let used = k * s[l] * d;
                let f = f0[l] - used;
                dry[l] |= f < 0.0;
                lanes[0][l] += used * used;
                lanes[1][l] += f;
                let fl = f * ln_positive(f);
                lanes[2][l] += if f > 0.0 { fl } else { 0.0 };
                let dev = f - mean;
                lanes[3][l] += dev * dev;
                lanes[4][l] += dev;
            }
        }
        let mut sums: [f64; 5] = std::array::from_fn(|q| lanes[q].iter().sum::<f64>());
        let mut dry = dry.iter().any(|&d| d);
        for i in whole..a.len() {
            let d = ((a[i] - u) * (a[i] - u) + (b[i] - v) * (b[i] - v)).sqrt();
            let used = k * s[i] * d;
            let f = f0[i] - used;
            dry |= f < 0.0;
            sums[0] += used * used;
            sums[1] += f;
            sums[2] += if f > 0.0 { f * f.ln() } else { 0.0 };
            let dev = f - mean;
            sums[3] += dev * dev;
            sums[4] += dev;
        }
        (!dry).then_some(sums)
    }

    fn limits_lanes(
        &self,
        uv: [f64; 2],
        with_burn_sum: bool,
        range: std::ops::Range<usize>,
    ) -> (f64, f64) {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512dq")
            {
                // SAFETY: the CPU has AVX-512 F and DQ, checked just above.
                return unsafe { self.limits_lanes_avx512(uv, with_burn_sum, range) };
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU has AVX2, checked just above.
                return unsafe { self.limits_lanes_avx2(uv, with_burn_sum, range) };
            }
        }
        self.limits_lanes_body(uv, with_burn_sum, range)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512dq")]
    fn limits_lanes_avx512(
        &self,
        uv: [f64; 2],
        with_burn_sum: bool,
        range: std::ops::Range<usize>,
    ) -> (f64, f64) {
        self.limits_lanes_body(uv, with_burn_sum, range)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn limits_lanes_avx2(
        &self,
        uv: [f64; 2],
        with_burn_sum: bool,
        range: std::ops::Range<usize>,
    ) -> (f64, f64) {
        self.limits_lanes_body(uv, with_burn_sum, range)
    }

    fn fuel_sums_lanes(
        &self,
        uv: [f64; 2],
        k: f64,
        range: std::ops::Range<usize>,
    ) -> Option<[f64; 5]> {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512dq")
            {
                // SAFETY: the CPU has AVX-512 F and DQ, checked just above.
                return unsafe { self.fuel_sums_lanes_avx512(uv, k, range) };
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU has AVX2, checked just above.
                return unsafe { self.fuel_sums_lanes_avx2(uv, k, range) };
            }
        }
        self.fuel_sums_lanes_body(uv, k, range)
    }

    /// The same operations in 512-bit or 256-bit registers (no FMA: every result is rounded as in
    /// the SSE2 build; only the lanes are wider).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512dq")]
    fn fuel_sums_lanes_avx512(
        &self,
        uv: [f64; 2],
        k: f64,
        range: std::ops::Range<usize>,
    ) -> Option<[f64; 5]> {
        self.fuel_sums_lanes_body(uv, k, range)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn fuel_sums_lanes_avx2(
        &self,
        uv: [f64; 2],
        k: f64,
        range: std::ops::Range<usize>,
    ) -> Option<[f64; 5]> {
        self.fuel_sums_lanes_body(uv, k, range)
    }

    /// J at plane coordinates uv: eq. 2 (entropy) or eq. 2 with eq. 3 (pairwise), keeping the
    /// squares of the first term (ERRATA.md). +infinity where infeasible.
    pub fn cost(&self, uv: [f64; 2], spec: &CostSpec) -> f64 {
        let n = self.len();
        let burn_sum = spec.model.needs_burn_sum();
        let (rho2, p, sums) = if n >= PARALLEL_MIN_SPACECRAFT {
            let chunk = n.div_ceil(rayon::current_num_threads() * 4).max(4096);
            let ranges: Vec<_> = (0..n)
                .step_by(chunk)
                .map(|s| s..(s + chunk).min(n))
                .collect();
            let (rho2, p) = ranges
                .par_iter()
                .map(|r| self.limits_lanes(uv, burn_sum, r.clone()))
                .reduce(|| (0.0, 0.0), |x, y| (x.0.max(y.0), x.1 + y.1));
            let Some(k) = spec.model.scale(rho2.sqrt(), p) else {
                return f64::INFINITY;
            };
            let sums = ranges
                .par_iter()
                .map(|r| self.fuel_sums_lanes(uv, k, r.clone()))
                .reduce(
                    || Some([0.0; 5]),
                    |x, y| {
                        let (x, y) = (x?, y?);
                        Some(std::array::from_fn(|i| x[i] + y[i]))
                    },
                );
            (rho2, p, sums)
        } else if n >= LANES_MIN_SPACECRAFT {
            let (rho2, p) = self.limits_lanes(uv, burn_sum, 0..n);
            let Some(k) = spec.model.scale(rho2.sqrt(), p) else {
                return f64::INFINITY;
            };
            (rho2, p, self.fuel_sums_lanes(uv, k, 0..n))
        } else {
            let (rho2, p) = self.limits(uv, burn_sum, 0..n);
            let Some(k) = spec.model.scale(rho2.sqrt(), p) else {
                return f64::INFINITY;
            };
            (rho2, p, self.fuel_sums(uv, k, 0..n))
        };
        let _ = (rho2, p);
        let Some([squares, total, f_ln_f, dev2, dev]) = sums else {
            return f64::INFINITY;
        };
        squares + spec.mu * equalising_term(spec.cost, n, total, f_ln_f, dev2, dev)
    }

    /// The centre of inverse fuel mass (eq. 17), in plane coordinates. Empty tanks pull it onto
    /// themselves (the limit of 1/f -> infinity).
    pub fn centre_of_inverse_fuel_mass(&self) -> [f64; 2] {
        let empty: Vec<usize> = (0..self.len()).filter(|&i| self.fuel[i] <= 0.0).collect();
        let (mut su, mut sv, mut sw) = (0.0, 0.0, 0.0);
        if empty.is_empty() {
            for i in 0..self.len() {
                let w = 1.0 / self.fuel[i];
                su += w * self.a[i];
                sv += w * self.b[i];
                sw += w;
            }
        } else {
            for &i in &empty {
                su += self.a[i];
                sv += self.b[i];
                sw += 1.0;
            }
        }
        [su / sw, sv / sw]
    }
}

/// mu's term of J: sum p ln p with p = f / sum f (eq. 2; 0 ln 0 = 0), or sum_i sum_{j != i}
/// (f_i - f_j)^2 = 2 N sum (f - m)^2 - 2 (sum (f - m))^2 (eq. 3), for any shift m.
fn equalising_term(cost: Cost, n: usize, total: f64, f_ln_f: f64, dev2: f64, dev: f64) -> f64 {
    match cost {
        Cost::Entropy => {
            if total > 0.0 {
                f_ln_f / total - total.ln()
            } else {
                0.0
            }
        }
        Cost::Pairwise => 2.0 * n as f64 * dev2 - 2.0 * dev * dev,
    }
}

/// The equalising term for explicit final fuel values (reporting, tests).
pub fn equalising_term_of(cost: Cost, final_fuel: &[f64]) -> f64 {
    let n = final_fuel.len();
    let total: f64 = final_fuel.iter().sum();
    let f_ln_f: f64 = final_fuel
        .iter()
        .map(|&f| if f > 0.0 { f * f.ln() } else { 0.0 })
        .sum();
    let m = total / n.max(1) as f64;
    let dev2: f64 = final_fuel.iter().map(|f| (f - m) * (f - m)).sum();
    equalising_term(cost, n, total, f_ln_f, dev2, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::model::Spacecraft;
    use nalgebra::Vector3;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn ln_positive_is_within_an_ulp_of_ln() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut worst = 0u64;
        for i in 0..2_000_000 {
            let x = match i % 3 {
                0 => rng.random::<f64>() * 2.0,
                1 => 1.0 + (rng.random::<f64>() - 0.5) * 1e-6,
                _ => 10f64.powf(600.0 * rng.random::<f64>() - 300.0),
            };
            if x < f64::MIN_POSITIVE {
                continue;
            }
            let (a, b) = (ln_positive(x), x.ln());
            let ulps = (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs();
            assert!(
                a.signum() == b.signum() || a == 0.0 || b == 0.0,
                "{x}: {a} vs {b}"
            );
            worst = worst.max(ulps);
        }
        assert!(worst <= 1, "worst {worst} ulps");
        for x in [
            1.0,
            2.0,
            0.5,
            f64::MIN_POSITIVE,
            f64::MAX,
            std::f64::consts::SQRT_2,
        ] {
            let ulps = (ln_positive(x).to_bits() as i64 - x.ln().to_bits() as i64).unsigned_abs();
            assert!(ulps <= 1, "{x}: {} vs {}", ln_positive(x), x.ln());
        }
    }

    #[test]
    fn the_parallel_cost_agrees_with_the_sequential_one() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let n = PARALLEL_MIN_SPACECRAFT + 1234;
        let sc: Vec<Spacecraft> = (0..n)
            .map(|i| Spacecraft {
                name: format!("{i}"),
                position: Vector3::new(
                    500.0 * rng.random::<f64>() - 250.0,
                    500.0 * rng.random::<f64>() - 250.0,
                    0.0,
                ),
                mass: 50.0 + 150.0 * rng.random::<f64>(),
                max_thrust: 700e-6,
                fuel: if i == 0 {
                    0.0
                } else {
                    0.5 + rng.random::<f64>()
                },
                gamma: 0.000088673,
                burn_rate: 1.0,
            })
            .collect();
        let f = PlanarFormation::new(&sc, &Vector3::z_axis());
        for (model, cost, mu) in [
            (
                FuelModel::Jgcd {
                    equation: PulseEquation::new(1.3),
                    duration: 60_000.0,
                },
                Cost::Entropy,
                100.0,
            ),
            (
                FuelModel::AccTradeOff {
                    angle: 1.3,
                    lambda: 1.0,
                },
                Cost::Pairwise,
                1e3,
            ),
        ] {
            let spec = CostSpec { model, cost, mu };
            for uv in [[0.0, 0.0], [30.0, -20.0], [-100.0, 80.0]] {
                let (rho2, p) = f.limits(uv, true, 0..n);
                let (rho2_l, p_l) = f.limits_lanes(uv, true, 0..n);
                assert_eq!(rho2, rho2_l);
                assert!((p - p_l).abs() <= 1e-12 * p, "{p} vs {p_l}");
                let k = spec.model.scale(rho2.sqrt(), p).unwrap();
                // Spacecraft 0 starts empty: the point is infeasible unless it is left out.
                let seq = f.fuel_sums(uv, k, 0..n);
                let lanes = f.fuel_sums_lanes(uv, k, 0..n);
                assert_eq!(seq.is_some(), lanes.is_some());
                let (seq, lanes) = (
                    f.fuel_sums(uv, k, 1..n).unwrap(),
                    f.fuel_sums_lanes(uv, k, 1..n).unwrap(),
                );
                for q in 0..5 {
                    assert!(
                        (seq[q] - lanes[q]).abs() <= 1e-11 * seq[q].abs().max(1e-300),
                        "sum {q}: {} vs {}",
                        seq[q],
                        lanes[q]
                    );
                }
            }
        }
    }
}
