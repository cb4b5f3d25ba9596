//! The cost J of a rotation point (JGCD eq. 2 or 3), evaluated fast over the plane perpendicular
//! to the axis (ERRATA.md choice 2: moving r_R along z changes no d_l).

use nalgebra::{Unit, Vector3};
use rayon::prelude::*;

use super::model::{Cost, Spacecraft};
use super::profile::PulseEquation;

/// Above this many spacecraft one evaluation of J is split across threads.
const PARALLEL_MIN_SPACECRAFT: usize = 32_768;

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
                .map(|r| self.limits(uv, burn_sum, r.clone()))
                .reduce(|| (0.0, 0.0), |x, y| (x.0.max(y.0), x.1 + y.1));
            let Some(k) = spec.model.scale(rho2.sqrt(), p) else {
                return f64::INFINITY;
            };
            let sums = ranges
                .par_iter()
                .map(|r| self.fuel_sums(uv, k, r.clone()))
                .reduce(
                    || Some([0.0; 5]),
                    |x, y| {
                        let (x, y) = (x?, y?);
                        Some(std::array::from_fn(|i| x[i] + y[i]))
                    },
                );
            (rho2, p, sums)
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
