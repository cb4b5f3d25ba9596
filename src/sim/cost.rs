//! The cost J of a rotation point (JGCD eq. 2 or 3), evaluated fast over the plane perpendicular
//! to the axis (ERRATA.md choice 2: moving r_R along z changes no d_l).

use nalgebra::{Unit, Vector3};
use rayon::prelude::*;

use super::model::{Cost, Spacecraft};
use super::profile::PulseEquation;

/// Above this many spacecraft one evaluation of J is split across threads.
const PARALLEL_MIN_SPACECRAFT: usize = 32_768;

/// From this many spacecraft on, J is summed in `LANES` lanes (vectorised);
/// below it, one spacecraft after the other.
const LANES_MIN_SPACECRAFT: usize = 1024;

/// Lanes of the vectorised loops over a long formation.
const LANES: usize = 8;

/// Taylor coefficients of phi(t) / t^2 = sum_n (-1)^n t^n / ((n + 1) (n + 2)).
const PHI_SERIES: [f64; 16] = [
    1.0 / 2.0,
    -1.0 / 6.0,
    1.0 / 12.0,
    -1.0 / 20.0,
    1.0 / 30.0,
    -1.0 / 42.0,
    1.0 / 56.0,
    -1.0 / 72.0,
    1.0 / 90.0,
    -1.0 / 110.0,
    1.0 / 132.0,
    -1.0 / 156.0,
    1.0 / 182.0,
    -1.0 / 210.0,
    1.0 / 240.0,
    -1.0 / 272.0,
];

/// Below this |t| phi is summed from its series (16 terms: the remainder is below 2^-53 of
/// phi); above it, (1 + t) ln(1 + t) - t cancels by at most a factor 4 / |t| = 32.
const PHI_SERIES_MAX: f64 = 0.125;

/// Below this |t| the first 8 terms of the series already reach full precision.
const PHI_SHORT_SERIES_MAX: f64 = 1.0 / 64.0;

#[inline(always)]
fn phi_series(t: f64, terms: usize) -> f64 {
    let mut s = PHI_SERIES[terms - 1];
    for &c in PHI_SERIES[..terms - 1].iter().rev() {
        s = s * t + c;
    }
    t * t * s
}

/// phi(t) = (1 + t) ln(1 + t) - t >= 0 for t >= -1 (phi(-1) = 1, the limit), to a few ulps of
/// itself: the relative entropy of the final fuel against the initial one is sum p0 phi(t).
/// Near 0 phi ~ t^2/2 and the closed form would lose the digits that pin the optimum down.
#[inline]
pub fn phi(t: f64) -> f64 {
    let a = t.abs();
    if a <= PHI_SHORT_SERIES_MAX {
        phi_series(t, 8)
    } else if a <= PHI_SERIES_MAX {
        phi_series(t, 16)
    } else if t <= -1.0 {
        1.0
    } else {
        (1.0 + t) * t.ln_1p() - t
    }
}

/// What the entropy term of one evaluation needs besides the per-spacecraft values: U = sum of
/// the fuel used (= k P), S0 = sum f0 and S = S0 - U.
#[derive(Clone, Copy, Debug)]
struct Totals {
    used: f64,
    initial: f64,
    final_: f64,
}

/// One spacecraft's contributions to the sums of `fuel_sums`: used^2, used * g, f0 phi(t),
/// (f - mean)^2, f - mean, and whether it runs dry. g = ln f0 - C0/S0 (0 for an empty tank,
/// which may then use no fuel), t = (U f0 - u S0) / (f0 S).
#[inline(always)]
fn fuel_terms(
    used: f64,
    f0: f64,
    g: f64,
    mean: f64,
    totals: Totals,
    phi_of: impl Fn(f64) -> f64,
) -> ([f64; 5], bool) {
    let f = f0 - used;
    let t = (totals.used * f0 - used * totals.initial) / (f0 * totals.final_);
    let rel = if f0 > 0.0 { f0 * phi_of(t) } else { 0.0 };
    let dev = f - mean;
    ([used * used, used * g, rel, dev * dev, dev], f < 0.0)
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
    /// The scale k, given rho = max_l (M_l/tau_l) ||d_l|| and P = sum_l gamma_l M_l ||d_l||;
    /// None where the rotation cannot be done (t_f < t_f,min).
    pub fn scale(&self, rho: f64, burn_sum: f64) -> Option<f64> {
        self.scale_with_hint(rho, burn_sum, &mut PulseHint::default())
    }

    /// `scale`, with JGCD's pulse fraction started from the last one found (`hint`), which
    /// is then updated. The root is the same to within a few ulps (the same safeguarded Newton
    /// iteration and stopping rule, from a closer start).
    pub fn scale_with_hint(&self, rho: f64, burn_sum: f64, hint: &mut PulseHint) -> Option<f64> {
        match *self {
            FuelModel::Jgcd { equation, duration } => {
                if rho <= 0.0 {
                    // Every spacecraft on the axis: nothing moves, the limit c -> 0 of eq. 16.
                    let p = equation.angle;
                    return Some((2.0 * p + p * p) / duration);
                }
                let k = PulseEquation::k(duration, rho);
                let (c, _) = match hint.c {
                    Some(c0) => equation.pulse_fraction_from(k, c0),
                    None => equation.pulse_fraction(k),
                }
                .ok()?;
                hint.c = Some(c);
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

/// The last pulse fraction an evaluation found, carried from one evaluation of J to the next by
/// the optimiser (consecutive simplex points have nearly the same rho, hence nearly the same c).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PulseHint {
    c: Option<f64>,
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
    /// g_l = ln f_l(t_0) - C0 / S0 = ln p0_l - H0 (0 for an empty tank): the slope of the
    /// entropy in the fuel used (C0 = sum f0 ln f0, S0 = sum f0).
    entropy_slope: Vec<f64>,
    fuel_mean: f64,
    /// S0 = sum f_l(t_0).
    fuel_total: f64,
    /// H0 = sum p0 ln p0 of the initial fuel (eq. 2's term before the rotation).
    entropy_initial: f64,
}

/// The cost to minimise and its weight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CostSpec {
    pub model: FuelModel,
    pub cost: Cost,
    pub mu: f64,
}

/// The parts of J at one point: sum used^2 and the equalising term relative to its value before
/// the rotation (H - H0 for the entropy; the pairwise term itself, which needs no shift).
#[derive(Clone, Copy, Debug)]
struct CostParts {
    squares: f64,
    equalising_change: f64,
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
        let fuel_total = fuel.iter().sum::<f64>();
        let fuel_mean = fuel_total / n;
        let f_ln_f: f64 = fuel
            .iter()
            .map(|&f| if f > 0.0 { f * f.ln() } else { 0.0 })
            .sum();
        let (entropy_initial, mean_ln) = if fuel_total > 0.0 {
            (f_ln_f / fuel_total - fuel_total.ln(), f_ln_f / fuel_total)
        } else {
            (0.0, 0.0)
        };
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
            entropy_slope: fuel
                .iter()
                .map(|&f| if f > 0.0 { f.ln() - mean_ln } else { 0.0 })
                .collect(),
            fuel,
            fuel_mean,
            fuel_total,
            entropy_initial,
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

    /// H0 = sum p0 ln p0, the entropy term of the initial fuel (0 when every tank is empty).
    pub fn initial_entropy(&self) -> f64 {
        self.entropy_initial
    }

    /// rho(x)^2 = max_l (M_l / tau_l)^2 ||d_l||^2 (eq. 5) and P = sum_l gamma_l M_l ||d_l||.
    fn limits(&self, uv: [f64; 2], range: std::ops::Range<usize>) -> (f64, f64) {
        let (u, v) = (uv[0], uv[1]);
        let (mut rho2, mut p) = (0.0_f64, 0.0_f64);
        let a = &self.a[range.clone()];
        let b = &self.b[range.clone()];
        let w = &self.weight[range.clone()];
        let s = &self.burn[range];
        for i in 0..a.len() {
            let d2 = (a[i] - u) * (a[i] - u) + (b[i] - v) * (b[i] - v);
            rho2 = rho2.max(w[i] * w[i] * d2);
            p += s[i] * d2.sqrt();
        }
        (rho2, p)
    }

    /// Sums over spacecraft of (used^2, used g, f0 phi(t), (f - mean)^2, f - mean) (see
    /// `fuel_terms`), or None if a tank would run dry (ERRATA.md choice 5).
    fn fuel_sums(
        &self,
        uv: [f64; 2],
        k: f64,
        totals: Totals,
        range: std::ops::Range<usize>,
    ) -> Option<[f64; 5]> {
        let (u, v) = (uv[0], uv[1]);
        let a = &self.a[range.clone()];
        let b = &self.b[range.clone()];
        let s = &self.burn[range.clone()];
        let f0 = &self.fuel[range.clone()];
        let g = &self.entropy_slope[range];
        let mut sums = [0.0_f64; 5];
        let mut dry = false;
        for i in 0..a.len() {
            let d = ((a[i] - u) * (a[i] - u) + (b[i] - v) * (b[i] - v)).sqrt();
            let (terms, is_dry) =
                fuel_terms(k * s[i] * d, f0[i], g[i], self.fuel_mean, totals, phi);
            dry |= is_dry;
            for q in 0..5 {
                sums[q] += terms[q];
            }
        }
        (!dry).then_some(sums)
    }

    /// `limits` for a long range, in `LANES` independent lanes so that it vectorises (the max is
    /// exact in any order; the sum P is reassociated, as the parallel split already does).
    #[inline(always)]
    fn limits_lanes_body(&self, uv: [f64; 2], range: std::ops::Range<usize>) -> (f64, f64) {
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
                p[l] += s[l] * d2.sqrt();
            }
        }
        let mut rho2 = rho2.iter().fold(0.0_f64, |x, &y| x.max(y));
        let mut p = p.iter().sum::<f64>();
        for i in whole..a.len() {
            let d2 = (a[i] - u) * (a[i] - u) + (b[i] - v) * (b[i] - v);
            rho2 = rho2.max(w[i] * w[i] * d2);
            p += s[i] * d2.sqrt();
        }
        (rho2, p)
    }

    /// `fuel_sums` for a long range, in `LANES` lanes so that it vectorises (phi from its series;
    /// the logarithm only in the rare chunk that needs the closed form).
    #[inline(always)]
    fn fuel_sums_lanes_body(
        &self,
        uv: [f64; 2],
        k: f64,
        totals: Totals,
        range: std::ops::Range<usize>,
    ) -> Option<[f64; 5]> {
        let (u, v) = (uv[0], uv[1]);
        let a = &self.a[range.clone()];
        let b = &self.b[range.clone()];
        let s = &self.burn[range.clone()];
        let f0 = &self.fuel[range.clone()];
        let g = &self.entropy_slope[range];
        let mean = self.fuel_mean;
        let whole = a.len() / LANES * LANES;
        let mut lanes = [[0.0_f64; LANES]; 5];
        let mut dry = [false; LANES];
        let (used_total, initial, final_) = (totals.used, totals.initial, totals.final_);
        for j in (0..whole).step_by(LANES) {
            let (a, b, s, f0, g) = (
                &a[j..j + LANES],
                &b[j..j + LANES],
                &s[j..j + LANES],
                &f0[j..j + LANES],
                &g[j..j + LANES],
            );
            // The operations of `fuel_terms`, fused in one loop over the lanes (the shape the
            // vectoriser handles, with few live registers). phi comes from its first 8 series
            // terms at t clamped to +-1/64, exact there; a chunk where some lane has a larger
            // |t| (rare: a usage that differs from the mean by more than 1/64 of the fuel left)
            // is corrected afterwards with the exact `phi`.
            let mut long = false;
            for l in 0..LANES {
                let d = ((a[l] - u) * (a[l] - u) + (b[l] - v) * (b[l] - v)).sqrt();
                let used = k * s[l] * d;
                let t = (used_total * f0[l] - used * initial) / (f0[l] * final_);
                long |= t.abs() > PHI_SHORT_SERIES_MAX;
                let tc = t.clamp(-PHI_SHORT_SERIES_MAX, PHI_SHORT_SERIES_MAX);
                let mut p = PHI_SERIES[7];
                p = p * tc + PHI_SERIES[6];
                p = p * tc + PHI_SERIES[5];
                p = p * tc + PHI_SERIES[4];
                p = p * tc + PHI_SERIES[3];
                p = p * tc + PHI_SERIES[2];
                p = p * tc + PHI_SERIES[1];
                p = p * tc + PHI_SERIES[0];
                let phi = tc * tc * p;
                let f = f0[l] - used;
                dry[l] |= f < 0.0;
                lanes[0][l] += used * used;
                lanes[1][l] += used * g[l];
                lanes[2][l] += if f0[l] > 0.0 { f0[l] * phi } else { 0.0 };
                let dev = f - mean;
                lanes[3][l] += dev * dev;
                lanes[4][l] += dev;
            }
            if long {
                for l in 0..LANES {
                    let d = ((a[l] - u) * (a[l] - u) + (b[l] - v) * (b[l] - v)).sqrt();
                    let used = k * s[l] * d;
                    let t = (used_total * f0[l] - used * initial) / (f0[l] * final_);
                    if f0[l] > 0.0 && t.abs() > PHI_SHORT_SERIES_MAX {
                        let tc = t.clamp(-PHI_SHORT_SERIES_MAX, PHI_SHORT_SERIES_MAX);
                        lanes[2][l] += f0[l] * phi(t) - f0[l] * phi_series(tc, 8);
                    }
                }
            }
        }
        let mut sums: [f64; 5] = std::array::from_fn(|q| lanes[q].iter().sum::<f64>());
        let mut dry = dry.iter().any(|&d| d);
        for i in whole..a.len() {
            let d = ((a[i] - u) * (a[i] - u) + (b[i] - v) * (b[i] - v)).sqrt();
            let (terms, is_dry) = fuel_terms(k * s[i] * d, f0[i], g[i], mean, totals, phi);
            dry |= is_dry;
            for q in 0..5 {
                sums[q] += terms[q];
            }
        }
        (!dry).then_some(sums)
    }

    fn limits_lanes(&self, uv: [f64; 2], range: std::ops::Range<usize>) -> (f64, f64) {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512dq")
            {
                // SAFETY: the CPU has AVX-512 F and DQ, checked just above.
                return unsafe { self.limits_lanes_avx512(uv, range) };
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU has AVX2, checked just above.
                return unsafe { self.limits_lanes_avx2(uv, range) };
            }
        }
        self.limits_lanes_body(uv, range)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512dq")]
    fn limits_lanes_avx512(&self, uv: [f64; 2], range: std::ops::Range<usize>) -> (f64, f64) {
        self.limits_lanes_body(uv, range)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn limits_lanes_avx2(&self, uv: [f64; 2], range: std::ops::Range<usize>) -> (f64, f64) {
        self.limits_lanes_body(uv, range)
    }

    fn fuel_sums_lanes(
        &self,
        uv: [f64; 2],
        k: f64,
        totals: Totals,
        range: std::ops::Range<usize>,
    ) -> Option<[f64; 5]> {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512dq")
            {
                // SAFETY: the CPU has AVX-512 F and DQ, checked just above.
                return unsafe { self.fuel_sums_lanes_avx512(uv, k, totals, range) };
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU has AVX2, checked just above.
                return unsafe { self.fuel_sums_lanes_avx2(uv, k, totals, range) };
            }
        }
        self.fuel_sums_lanes_body(uv, k, totals, range)
    }

    /// The same operations in 512-bit or 256-bit registers (no FMA: every result is rounded as in
    /// the SSE2 build; only the lanes are wider).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512dq")]
    fn fuel_sums_lanes_avx512(
        &self,
        uv: [f64; 2],
        k: f64,
        totals: Totals,
        range: std::ops::Range<usize>,
    ) -> Option<[f64; 5]> {
        self.fuel_sums_lanes_body(uv, k, totals, range)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn fuel_sums_lanes_avx2(
        &self,
        uv: [f64; 2],
        k: f64,
        totals: Totals,
        range: std::ops::Range<usize>,
    ) -> Option<[f64; 5]> {
        self.fuel_sums_lanes_body(uv, k, totals, range)
    }

    /// U, S0 and S for a scale k and P = sum gamma M ||d||.
    fn totals(&self, k: f64, burn_sum: f64) -> Totals {
        let used = k * burn_sum;
        Totals {
            used,
            initial: self.fuel_total,
            final_: self.fuel_total - used,
        }
    }

    /// The parts of J at uv, or None where infeasible.
    fn parts(&self, uv: [f64; 2], spec: &CostSpec, hint: &mut PulseHint) -> Option<CostParts> {
        let n = self.len();
        let sums = if n >= PARALLEL_MIN_SPACECRAFT {
            let chunk = n.div_ceil(rayon::current_num_threads() * 4).max(4096);
            let ranges: Vec<_> = (0..n)
                .step_by(chunk)
                .map(|s| s..(s + chunk).min(n))
                .collect();
            let (rho2, p) = ranges
                .par_iter()
                .map(|r| self.limits_lanes(uv, r.clone()))
                .reduce(|| (0.0, 0.0), |x, y| (x.0.max(y.0), x.1 + y.1));
            let k = spec.model.scale_with_hint(rho2.sqrt(), p, hint)?;
            let totals = self.totals(k, p);
            let sums = ranges
                .par_iter()
                .map(|r| self.fuel_sums_lanes(uv, k, totals, r.clone()))
                .reduce(
                    || Some([0.0; 5]),
                    |x, y| {
                        let (x, y) = (x?, y?);
                        Some(std::array::from_fn(|i| x[i] + y[i]))
                    },
                );
            sums.map(|s| (s, totals))
        } else if n >= LANES_MIN_SPACECRAFT {
            let (rho2, p) = self.limits_lanes(uv, 0..n);
            let k = spec.model.scale_with_hint(rho2.sqrt(), p, hint)?;
            let totals = self.totals(k, p);
            self.fuel_sums_lanes(uv, k, totals, 0..n)
                .map(|s| (s, totals))
        } else {
            let (rho2, p) = self.limits(uv, 0..n);
            let k = spec.model.scale_with_hint(rho2.sqrt(), p, hint)?;
            let totals = self.totals(k, p);
            self.fuel_sums(uv, k, totals, 0..n).map(|s| (s, totals))
        };
        let ([squares, used_slope, relative, dev2, dev], totals) = sums?;
        let equalising_change = match spec.cost {
            Cost::Entropy => entropy_change(totals, used_slope, relative, self.entropy_initial),
            Cost::Pairwise => 2.0 * n as f64 * dev2 - 2.0 * dev * dev,
        };
        Some(CostParts {
            squares,
            equalising_change,
        })
    }

    /// J at plane coordinates uv: eq. 2 (entropy) or eq. 2 with eq. 3 (pairwise), keeping the
    /// squares of the first term (ERRATA.md). +infinity where infeasible. This is the paper's
    /// value; the optimiser minimises `shifted_cost`, which differs from it by the constant
    /// mu H0 and is far better conditioned.
    pub fn cost(&self, uv: [f64; 2], spec: &CostSpec) -> f64 {
        match self.parts(uv, spec, &mut PulseHint::default()) {
            Some(p) => {
                let shift = match spec.cost {
                    Cost::Entropy => self.entropy_initial,
                    Cost::Pairwise => 0.0,
                };
                p.squares + spec.mu * (shift + p.equalising_change)
            }
            None => f64::INFINITY,
        }
    }

    /// J - mu H0 (entropy) or J (pairwise): `cost` less a constant of the rotation, so it has
    /// the same minimiser. Every term is proportional to the fuel used and is computed without
    /// cancelling the large constant H0 ~ -ln N: J's point-dependent part is resolved to the
    /// rounding of the fuel used, not to 1e-16 of ln N. +infinity where infeasible.
    pub fn shifted_cost(&self, uv: [f64; 2], spec: &CostSpec) -> f64 {
        self.shifted_cost_with_hint(uv, spec, &mut PulseHint::default())
    }

    /// `shifted_cost` with the pulse fraction warm-started from `hint` (see `PulseHint`).
    pub fn shifted_cost_with_hint(
        &self,
        uv: [f64; 2],
        spec: &CostSpec,
        hint: &mut PulseHint,
    ) -> f64 {
        match self.parts(uv, spec, hint) {
            Some(p) => p.squares + spec.mu * p.equalising_change,
            None => f64::INFINITY,
        }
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

/// H - H0, the change of eq. 2's entropy term sum p ln p (p = f / S) from the initial fuel (p0 =
/// f0 / S0) to the final one, as the sum of two terms that vanish with the fuel used:
///
///   H - H0 = sum (p - p0) ln p0 + sum p ln (p / p0)
///          = -(1/S) sum u_l g_l + (1/S0) sum f0_l phi(t_l),
///
/// with g_l = ln p0_l - H0 = ln f0_l - C0/S0 (since sum (p - p0) = 0 and sum f0 g = 0),
/// t_l = p_l/p0_l - 1 = (U f0_l - u_l S0) / (f0_l S) and phi(t) = (1 + t) ln(1 + t) - t (the
/// second sum is the relative entropy, sum p0 (r ln r - r + 1) with r = p / p0, non-negative term
/// by term). Neither sum cancels: the first is the entropy's gradient in u, the second is
/// quadratic in the spread of u_l / f0_l. (0 ln 0 = 0: an empty tank at the end has t = -1 and
/// phi = 1; an empty tank at the start uses no fuel and adds nothing.) With every tank empty at
/// the end, H = 0 as in `equalising_term`.
fn entropy_change(totals: Totals, used_slope: f64, relative: f64, h0: f64) -> f64 {
    if totals.final_ > 0.0 {
        relative / totals.initial - used_slope / totals.final_
    } else {
        -h0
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
    fn phi_is_accurate() {
        // The series against the closed form where the latter is accurate enough, and against
        // t^2/2 - t^3/6 + t^4/12 where the rest is below an ulp.
        for t in [
            -0.125,
            -0.1,
            -1.0 / 64.0,
            -0.01,
            0.01,
            1.0 / 64.0,
            0.1,
            0.125,
        ] {
            let closed = (1.0 + t) * f64::ln_1p(t) - t;
            assert!((phi(t) - closed).abs() <= 1e-13 * closed, "{t}");
            assert!((phi_series(t, 16) - closed).abs() <= 1e-13 * closed, "{t}");
            assert!((phi_series(t, 8) - closed).abs() <= 1e-13 * closed || t.abs() > 1.0 / 64.0);
        }
        for t in [1e-7, -3e-6, 2e-5, -1e-9] {
            let series = t * t / 2.0 - t * t * t / 6.0 + t * t * t * t / 12.0;
            assert!((phi(t) - series).abs() <= 1e-15 * series, "{t}");
        }
        // Continuity where phi changes form.
        for t in [
            PHI_SHORT_SERIES_MAX,
            PHI_SERIES_MAX,
            -PHI_SHORT_SERIES_MAX,
            -PHI_SERIES_MAX,
        ] {
            let (below, above) = (phi(t), phi(t * (1.0 + 1e-15)));
            assert!(
                (below - above).abs() <= 1e-14 * below,
                "{t}: {below} vs {above}"
            );
        }
        assert_eq!(phi(-1.0), 1.0);
        assert!((phi(-1.0 + 1e-12) - 1.0).abs() < 1e-10);
        assert_eq!(phi(0.0), 0.0);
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
                let (rho2, p) = f.limits(uv, 0..n);
                let (rho2_l, p_l) = f.limits_lanes(uv, 0..n);
                assert_eq!(rho2, rho2_l);
                assert!((p - p_l).abs() <= 1e-12 * p, "{p} vs {p_l}");
                let k = spec.model.scale(rho2.sqrt(), p).unwrap();
                let totals = f.totals(k, p);
                // Spacecraft 0 starts empty: the point is infeasible unless it is left out.
                let seq = f.fuel_sums(uv, k, totals, 0..n);
                let lanes = f.fuel_sums_lanes(uv, k, totals, 0..n);
                assert_eq!(seq.is_some(), lanes.is_some());
                let (seq, lanes) = (
                    f.fuel_sums(uv, k, totals, 1..n).unwrap(),
                    f.fuel_sums_lanes(uv, k, totals, 1..n).unwrap(),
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
