//! The cost J of a rotation point (JGCD eq. 2 or 3), evaluated fast over the plane perpendicular
//! to the axis (docs/errata.md, item 20: moving r_R along z changes no d_l).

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

/// Spacecraft per block of the one-pass evaluation: a block's x_l stay in L1 between its two
/// loops, so memory is read once.
const BLOCK: usize = 512;

/// Moments 0..=9 of x_l: the 8 series terms of phi (t^2 .. t^9) that are exact for |t| <= 1/64.
const MOMENTS: usize = 10;

/// Binomial coefficients C(n, j) for n, j < MOMENTS (moving moments to another centre).
const BINOMIAL: [[f64; MOMENTS]; MOMENTS] = {
    let mut t = [[0.0; MOMENTS]; MOMENTS];
    let mut n = 0;
    while n < MOMENTS {
        t[n][0] = 1.0;
        let mut j = 1;
        while j <= n {
            t[n][j] = t[n - 1][j - 1] + if j < n { t[n - 1][j] } else { 0.0 };
            j += 1;
        }
        n += 1;
    }
    t
};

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
///
/// ```
/// use pivot::sim::cost::phi;
/// // An empty tank (t = -1) and a doubled one (t = 1, 2 ln 2 - 1).
/// assert_eq!(phi(-1.0), 1.0);
/// assert!((phi(1.0) - (2.0 * 2f64.ln() - 1.0)).abs() < 1e-15);
/// // JGCD Table 1's plan burns about 3e-4 of each 1 kg tank, where phi is t^2/2 - t^3/6 +
/// // t^4/12 - ... (the closed form would keep only the first few digits of it).
/// let t = -3.17235e-4;
/// let series = t * t / 2.0 - t * t * t / 6.0 + t * t * t * t / 12.0;
/// assert!((phi(t) / series - 1.0).abs() < 1e-10);
/// ```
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

/// Defines a method `$name` that runs the `#[inline(always)]` method `$body` compiled for
/// AVX-512 (F, DQ) or AVX2 where the CPU has them (detected at run time), and for the baseline
/// otherwise: the same operations in wider lanes, no FMA, so every result is rounded as in the
/// SSE2 build. (A closure inside `$body` would not inherit the features: write plain loops.)
macro_rules! simd_dispatch {
    (fn $name:ident $(<const $c:ident: $ct:ty>)? ($($arg:ident: $ty:ty),* $(,)?) -> $ret:ty => $body:ident) => {
        fn $name $(<const $c: $ct>)? (&self, $($arg: $ty),*) -> $ret {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f,avx512dq")]
                fn avx512 $(<const $c: $ct>)? (f: &PlanarFormation, $($arg: $ty),*) -> $ret {
                    f.$body $(::<$c>)? ($($arg),*)
                }
                #[target_feature(enable = "avx2")]
                fn avx2 $(<const $c: $ct>)? (f: &PlanarFormation, $($arg: $ty),*) -> $ret {
                    f.$body $(::<$c>)? ($($arg),*)
                }
                if std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512dq")
                {
                    // SAFETY: the CPU has AVX-512 F and DQ, checked just above.
                    return unsafe { avx512 $(::<$c>)? (self, $($arg),*) };
                }
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU has AVX2, checked just above.
                    return unsafe { avx2 $(::<$c>)? (self, $($arg),*) };
                }
            }
            self.$body $(::<$c>)? ($($arg),*)
        }
    };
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

/// Which rho the scale k of an evaluation uses.
#[derive(Clone, Copy, Debug)]
enum Limit {
    /// rho(x) = max_l (M_l / tau_l) ||d_l|| (eq. 5): J itself.
    Max,
    /// A given rho: J with eq. 5's max replaced by this value, smooth in the point and in rho.
    Given(f64),
}

impl Limit {
    /// rho from the evaluation's own max_l (M_l / tau_l)^2 ||d_l||^2, or the given one.
    fn rho(self, rho2: f64) -> f64 {
        match self {
            Limit::Max => rho2.sqrt(),
            Limit::Given(rho) => rho,
        }
    }
}

/// What one pass over a range of spacecraft gives at a point, with s_l = gamma_l M_l,
/// x_l = q_l ||d_l|| = s_l ||d_l|| / f0_l and the moments of x weighted by f0 about the range's
/// own mean (so that they do not cancel). Every sum of `fuel_sums` follows from these once k is
/// known, without a second pass: the fuel used is u_l = k s_l ||d_l||, linear in k, and the
/// relative entropy's t_l = beta (xbar - x_l) (see `PlanarFormation::one_pass_sums`).
#[derive(Clone, Copy, Debug)]
struct Moments {
    /// max_l (M_l / tau_l)^2 ||d_l||^2.
    rho2: f64,
    /// P = sum s ||d||.
    burn_sum: f64,
    /// sum (s ||d||)^2.
    squares: f64,
    /// sum s ||d|| g (entropy) or sum s ||d|| (f0 - mean fuel) (pairwise).
    linear: f64,
    /// sum f0 (x - xbar_range)^n for n = 0..MOMENTS (n = 0: sum f0; n = 1: 0 up to rounding).
    central: [f64; MOMENTS],
    x_min: f64,
    x_max: f64,
}

impl Moments {
    /// The f0-weighted mean of x over the range: P / sum f0.
    fn mean(&self) -> f64 {
        self.burn_sum / self.central[0]
    }

    /// The moments about `to` (a shift of the binomial expansion: (y + d)^n).
    fn central_about(&self, to: f64) -> [f64; MOMENTS] {
        let d = self.mean() - to;
        let mut power = [1.0_f64; MOMENTS];
        for i in 1..MOMENTS {
            power[i] = power[i - 1] * d;
        }
        std::array::from_fn(|n| {
            (0..=n)
                .map(|j| BINOMIAL[n][j] * self.central[j] * power[n - j])
                .sum()
        })
    }

    /// The moments of two disjoint ranges together (Pebay's pairwise update, any order).
    fn merge(self, other: Moments) -> Moments {
        if other.central[0] == 0.0 {
            return self;
        }
        if self.central[0] == 0.0 {
            return other;
        }
        let burn_sum = self.burn_sum + other.burn_sum;
        let mean = burn_sum / (self.central[0] + other.central[0]);
        let (a, b) = (self.central_about(mean), other.central_about(mean));
        Moments {
            rho2: self.rho2.max(other.rho2),
            burn_sum,
            squares: self.squares + other.squares,
            linear: self.linear + other.linear,
            central: std::array::from_fn(|n| a[n] + b[n]),
            x_min: self.x_min.min(other.x_min),
            x_max: self.x_max.max(other.x_max),
        }
    }

    const EMPTY: Moments = Moments {
        rho2: 0.0,
        burn_sum: 0.0,
        squares: 0.0,
        linear: 0.0,
        central: [0.0; MOMENTS],
        x_min: f64::INFINITY,
        x_max: f64::NEG_INFINITY,
    };
}

/// Where the one-pass evaluation cannot give the sums and the two passes must.
enum OnePass {
    Sums([f64; 5], Totals),
    Infeasible,
    /// A tank near empty at the end, or every tank empty.
    Fallback,
    /// The entropy's t_l are too large for the moment series: only the relative entropy needs
    /// a second pass, at this beta and xbar; the other sums are known.
    RelativeEntropy {
        sums: [f64; 5],
        totals: Totals,
        beta: f64,
        xbar: f64,
    },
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
    /// q_l = gamma_l M_l / f_l(t_0) (0 for an empty tank): x_l = q_l ||d_l|| is the fraction of
    /// its tank a spacecraft burns per unit scale k.
    burn_per_fuel: Vec<f64>,
    /// Some tank is empty at the start: the one-pass evaluation does not apply.
    any_empty_tank: bool,
    /// sum (f_l(t_0) - mean) and sum (f_l(t_0) - mean)^2, for the pairwise term.
    fuel_dev_initial: f64,
    fuel_dev2_initial: f64,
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
        let burn: Vec<f64> = spacecraft.iter().map(|s| s.gamma * s.mass).collect();
        let burn_per_fuel = burn
            .iter()
            .zip(&fuel)
            .map(|(&s, &f)| if f > 0.0 { s / f } else { 0.0 })
            .collect();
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
            burn,
            entropy_slope: fuel
                .iter()
                .map(|&f| if f > 0.0 { f.ln() - mean_ln } else { 0.0 })
                .collect(),
            burn_per_fuel,
            any_empty_tank: fuel.iter().any(|&f| f <= 0.0),
            fuel_dev_initial: fuel.iter().map(|&f| f - fuel_mean).sum(),
            fuel_dev2_initial: fuel
                .iter()
                .map(|&f| (f - fuel_mean) * (f - fuel_mean))
                .sum(),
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

    /// The per-spacecraft arrays one evaluation of J reads from memory for a long formation with
    /// no empty tank (the one-pass path): what the benchmark's floor reads.
    pub fn arrays_read(&self, cost: Cost) -> Vec<&[f64]> {
        let mut arrays: Vec<&[f64]> = vec![
            &self.a,
            &self.b,
            &self.weight,
            &self.burn_per_fuel,
            &self.fuel,
        ];
        if cost == Cost::Entropy {
            arrays.push(&self.entropy_slope);
        }
        arrays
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
    /// `fuel_terms`), or None if a tank would run dry (docs/errata.md, item 23).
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

    simd_dispatch! {
        fn limits_lanes(uv: [f64; 2], range: std::ops::Range<usize>) -> (f64, f64) => limits_lanes_body
    }

    simd_dispatch! {
        fn fuel_sums_lanes(
            uv: [f64; 2],
            k: f64,
            totals: Totals,
            range: std::ops::Range<usize>,
        ) -> Option<[f64; 5]> => fuel_sums_lanes_body
    }

    /// One block (at most `BLOCK` spacecraft) of the one-pass evaluation, in `LANES` lanes: a
    /// first loop for the distances and the sums linear in k, a second over the block's x_l
    /// (still in L1) for their central moments (entropy only).
    #[inline(always)]
    fn block_moments<const ENTROPY: bool>(
        &self,
        uv: [f64; 2],
        range: std::ops::Range<usize>,
    ) -> Moments {
        let (u, v) = (uv[0], uv[1]);
        let a = &self.a[range.clone()];
        let b = &self.b[range.clone()];
        let w = &self.weight[range.clone()];
        let q = &self.burn_per_fuel[range.clone()];
        let f0 = &self.fuel[range.clone()];
        let g = &self.entropy_slope[range];
        let n = a.len();
        debug_assert!(n <= BLOCK);
        let mean_fuel = self.fuel_mean;
        let mut xs = [0.0_f64; BLOCK];
        let whole = n / LANES * LANES;
        let (mut rho2, mut p, mut sq) = ([0.0_f64; LANES], [0.0_f64; LANES], [0.0_f64; LANES]);
        let (mut lin, mut wsum) = ([0.0_f64; LANES], [0.0_f64; LANES]);
        let (mut x_min, mut x_max) = ([f64::INFINITY; LANES], [f64::NEG_INFINITY; LANES]);
        for j in (0..whole).step_by(LANES) {
            let (a, b, w, q, f0, g) = (
                &a[j..j + LANES],
                &b[j..j + LANES],
                &w[j..j + LANES],
                &q[j..j + LANES],
                &f0[j..j + LANES],
                &g[j..j + LANES],
            );
            let xs = &mut xs[j..j + LANES];
            for l in 0..LANES {
                let d2 = (a[l] - u) * (a[l] - u) + (b[l] - v) * (b[l] - v);
                let r = w[l] * w[l] * d2;
                rho2[l] = if r > rho2[l] { r } else { rho2[l] };
                let x = q[l] * d2.sqrt();
                let sd = f0[l] * x;
                xs[l] = x;
                p[l] += sd;
                sq[l] += sd * sd;
                lin[l] += if ENTROPY {
                    sd * g[l]
                } else {
                    sd * (f0[l] - mean_fuel)
                };
                wsum[l] += f0[l];
                x_min[l] = if x < x_min[l] { x } else { x_min[l] };
                x_max[l] = if x > x_max[l] { x } else { x_max[l] };
            }
        }
        let mut m = Moments {
            rho2: rho2.iter().fold(0.0_f64, |x, &y| x.max(y)),
            burn_sum: p.iter().sum(),
            squares: sq.iter().sum(),
            linear: lin.iter().sum(),
            central: [0.0; MOMENTS],
            x_min: x_min.iter().fold(f64::INFINITY, |x, &y| x.min(y)),
            x_max: x_max.iter().fold(f64::NEG_INFINITY, |x, &y| x.max(y)),
        };
        m.central[0] = wsum.iter().sum();
        for i in whole..n {
            let d2 = (a[i] - u) * (a[i] - u) + (b[i] - v) * (b[i] - v);
            m.rho2 = m.rho2.max(w[i] * w[i] * d2);
            let x = q[i] * d2.sqrt();
            let sd = f0[i] * x;
            xs[i] = x;
            m.burn_sum += sd;
            m.squares += sd * sd;
            m.linear += if ENTROPY {
                sd * g[i]
            } else {
                sd * (f0[i] - mean_fuel)
            };
            m.central[0] += f0[i];
            m.x_min = m.x_min.min(x);
            m.x_max = m.x_max.max(x);
        }
        if !ENTROPY || n == 0 {
            return m;
        }
        let mean = m.mean();
        central_moments(f0, &xs[..n], mean, &mut m.central);
        m
    }

    /// `block_moments` over a range, block by block (a plain loop: a closure would not inherit
    /// the caller's target features, and would not vectorise).
    #[inline(always)]
    fn range_moments_body<const ENTROPY: bool>(
        &self,
        uv: [f64; 2],
        range: std::ops::Range<usize>,
    ) -> Moments {
        let mut m = Moments::EMPTY;
        let mut start = range.start;
        while start < range.end {
            let end = (start + BLOCK).min(range.end);
            m = m.merge(self.block_moments::<ENTROPY>(uv, start..end));
            start = end;
        }
        m
    }

    simd_dispatch! {
        fn range_moments<const ENTROPY: bool>(
            uv: [f64; 2],
            range: std::ops::Range<usize>,
        ) -> Moments => range_moments_body
    }

    /// sum f0_l phi(t_l) with t_l = beta (xbar - x_l), element by element (the second pass of
    /// the one-pass evaluation where the moment series does not reach: some |t_l| > 1/64).
    #[inline(always)]
    fn relative_entropy_body(
        &self,
        uv: [f64; 2],
        beta: f64,
        xbar: f64,
        range: std::ops::Range<usize>,
    ) -> f64 {
        let (u, v) = (uv[0], uv[1]);
        let a = &self.a[range.clone()];
        let b = &self.b[range.clone()];
        let q = &self.burn_per_fuel[range.clone()];
        let f0 = &self.fuel[range];
        let whole = a.len() / LANES * LANES;
        let mut rel = [0.0_f64; LANES];
        for j in (0..whole).step_by(LANES) {
            let (a, b, q, f0) = (
                &a[j..j + LANES],
                &b[j..j + LANES],
                &q[j..j + LANES],
                &f0[j..j + LANES],
            );
            let mut long = false;
            let mut ts = [0.0_f64; LANES];
            for l in 0..LANES {
                let x = q[l] * ((a[l] - u) * (a[l] - u) + (b[l] - v) * (b[l] - v)).sqrt();
                let t = beta * (xbar - x);
                ts[l] = t;
                long |= t.abs() > PHI_SHORT_SERIES_MAX;
                let tc = t.clamp(-PHI_SHORT_SERIES_MAX, PHI_SHORT_SERIES_MAX);
                rel[l] += f0[l] * phi_series(tc, 8);
            }
            if long {
                for (l, &t) in ts.iter().enumerate() {
                    if t.abs() > PHI_SHORT_SERIES_MAX {
                        let tc = t.clamp(-PHI_SHORT_SERIES_MAX, PHI_SHORT_SERIES_MAX);
                        rel[l] += f0[l] * phi(t) - f0[l] * phi_series(tc, 8);
                    }
                }
            }
        }
        let tail: f64 = (whole..a.len())
            .map(|i| {
                let x = q[i] * ((a[i] - u) * (a[i] - u) + (b[i] - v) * (b[i] - v)).sqrt();
                f0[i] * phi(beta * (xbar - x))
            })
            .sum();
        rel.iter().sum::<f64>() + tail
    }

    simd_dispatch! {
        fn relative_entropy(
            uv: [f64; 2],
            beta: f64,
            xbar: f64,
            range: std::ops::Range<usize>,
        ) -> f64 => relative_entropy_body
    }

    /// The sums of `fuel_sums` from one pass over memory (`Moments`), for a formation with no
    /// empty tank. With u_l = k s_l ||d_l||, U = k P, S = S0 - U and x_l = s_l ||d_l|| / f0_l:
    ///
    ///   sum u^2 = k^2 sum (s ||d||)^2,  sum u g = k sum s ||d|| g,
    ///   sum (f - m)^2 = sum (f0 - m)^2 - 2 k sum s ||d|| (f0 - m) + k^2 sum (s ||d||)^2,
    ///   t_l = (U f0_l - u_l S0) / (f0_l S) = beta (xbar - x_l), beta = k S0 / S, xbar = P / S0,
    ///   sum f0 phi(t) = sum_{n=2..9} beta^n M_n / ((n - 1) n), M_n = sum f0 (x - xbar)^n,
    ///
    /// the last exact to an ulp when every |t_l| <= 1/64 (phi's 8-term series, as in the two
    /// passes); beyond that the relative entropy takes a second pass. Near a dry tank
    /// (k max x >= 1 - 1e-12), where only the exact f0 - u < 0 decides, the two passes run.
    fn one_pass_sums(
        &self,
        uv: [f64; 2],
        spec: &CostSpec,
        limit: Limit,
        hint: &mut PulseHint,
    ) -> OnePass {
        let entropy = spec.cost == Cost::Entropy;
        let moments = |r: std::ops::Range<usize>| {
            if entropy {
                self.range_moments::<true>(uv, r)
            } else {
                self.range_moments::<false>(uv, r)
            }
        };
        let m = self.map_ranges(moments, || Moments::EMPTY, Moments::merge);
        let p = m.burn_sum;
        let Some(k) = spec.model.scale_with_hint(limit.rho(m.rho2), p, hint) else {
            return OnePass::Infeasible;
        };
        let totals = self.totals(k, p);
        // Written so that a NaN falls back too.
        let clear_of_dry = k * m.x_max < 1.0 - 1e-12 && totals.final_ > 0.0;
        if !clear_of_dry {
            return OnePass::Fallback;
        }
        let mut sums = [0.0_f64; 5];
        sums[0] = k * k * m.squares;
        if !entropy {
            sums[3] = self.fuel_dev2_initial - 2.0 * k * m.linear + k * k * m.squares;
            sums[4] = self.fuel_dev_initial - k * p;
            return OnePass::Sums(sums, totals);
        }
        sums[1] = k * m.linear;
        let beta = k * totals.initial / totals.final_;
        let xbar = p / totals.initial;
        let t_max = beta * (m.x_max - xbar).max(xbar - m.x_min);
        let series_is_exact = t_max <= PHI_SHORT_SERIES_MAX;
        if !series_is_exact {
            return OnePass::RelativeEntropy {
                sums,
                totals,
                beta,
                xbar,
            };
        }
        let central = m.central_about(xbar);
        let mut power = beta * beta;
        for (i, c) in central.iter().enumerate().skip(2) {
            sums[2] += power * c / ((i - 1) * i) as f64;
            power *= beta;
        }
        OnePass::Sums(sums, totals)
    }

    /// `f` over the ranges of `ranges`, combined with `op`: on the calling thread when there
    /// is one range, across threads otherwise.
    fn map_ranges<T: Send>(
        &self,
        f: impl Fn(std::ops::Range<usize>) -> T + Sync + Send,
        identity: impl Fn() -> T + Sync + Send,
        op: impl Fn(T, T) -> T + Sync + Send,
    ) -> T {
        let ranges = self.ranges();
        if let [only] = ranges.as_slice() {
            return f(only.clone());
        }
        ranges.par_iter().map(|r| f(r.clone())).reduce(identity, op)
    }

    /// The split of 0..N across threads (one range below `PARALLEL_MIN_SPACECRAFT`).
    fn ranges(&self) -> Vec<std::ops::Range<usize>> {
        let n = self.len();
        if n < PARALLEL_MIN_SPACECRAFT {
            return std::iter::once(0..n).collect();
        }
        let chunk = n.div_ceil(rayon::current_num_threads() * 4).max(4096);
        (0..n)
            .step_by(chunk)
            .map(|s| s..(s + chunk).min(n))
            .collect()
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

    /// The sums of `fuel_sums` in two passes over memory (rho and P first, then the rest at the
    /// scale k they give), vectorised and split across threads where long.
    fn two_pass_sums(
        &self,
        uv: [f64; 2],
        spec: &CostSpec,
        limit: Limit,
        hint: &mut PulseHint,
    ) -> Option<([f64; 5], Totals)> {
        let (rho2, p) = self.map_ranges(
            |r| self.limits_lanes(uv, r),
            || (0.0, 0.0),
            |x, y| (x.0.max(y.0), x.1 + y.1),
        );
        let k = spec.model.scale_with_hint(limit.rho(rho2), p, hint)?;
        let totals = self.totals(k, p);
        let sums = self.map_ranges(
            |r| self.fuel_sums_lanes(uv, k, totals, r),
            || Some([0.0; 5]),
            |x, y| {
                let (x, y) = (x?, y?);
                Some(std::array::from_fn(|i| x[i] + y[i]))
            },
        );
        sums.map(|s| (s, totals))
    }

    /// The parts of J at uv, or None where infeasible.
    fn parts(&self, uv: [f64; 2], spec: &CostSpec, hint: &mut PulseHint) -> Option<CostParts> {
        self.parts_by(uv, spec, Limit::Max, hint, true)
    }

    /// `parts`, with the one-pass evaluation allowed or not (benchmarks and tests compare).
    fn parts_by(
        &self,
        uv: [f64; 2],
        spec: &CostSpec,
        limit: Limit,
        hint: &mut PulseHint,
        one_pass: bool,
    ) -> Option<CostParts> {
        let n = self.len();
        let sums = if n >= LANES_MIN_SPACECRAFT && one_pass && !self.any_empty_tank {
            match self.one_pass_sums(uv, spec, limit, hint) {
                OnePass::Sums(sums, totals) => Some((sums, totals)),
                OnePass::Infeasible => None,
                OnePass::Fallback => self.two_pass_sums(uv, spec, limit, hint),
                OnePass::RelativeEntropy {
                    mut sums,
                    totals,
                    beta,
                    xbar,
                } => {
                    sums[2] = self.map_ranges(
                        |r| self.relative_entropy(uv, beta, xbar, r),
                        || 0.0,
                        |x, y| x + y,
                    );
                    Some((sums, totals))
                }
            }
        } else if n >= LANES_MIN_SPACECRAFT {
            self.two_pass_sums(uv, spec, limit, hint)
        } else {
            let (rho2, p) = self.limits(uv, 0..n);
            let k = spec.model.scale_with_hint(limit.rho(rho2), p, hint)?;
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
    /// squares of the first term (docs/errata.md, item 7). +infinity where infeasible. This is the paper's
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

    /// `shifted_cost_with_hint` with eq. 5's rho = max_l (M_l / tau_l) ||d_l|| replaced by a given
    /// `rho`: J's smooth part phi(x, rho), so that J(x) = phi(x, rho(x)). The max over spacecraft
    /// is J's cusp; phi has none there, so a quadratic model of it in (x, rho) is accurate across
    /// the boundaries of the regions D_j (`optimise::cusp_newton`). +infinity where infeasible.
    pub fn shifted_cost_at_rho(
        &self,
        uv: [f64; 2],
        rho: f64,
        spec: &CostSpec,
        hint: &mut PulseHint,
    ) -> f64 {
        match self.parts_by(uv, spec, Limit::Given(rho), hint, true) {
            Some(p) => p.squares + spec.mu * p.equalising_change,
            None => f64::INFINITY,
        }
    }

    /// `shifted_cost` by the two passes over memory only, never the one-pass evaluation (which
    /// benchmarks and tests compare with it).
    #[doc(hidden)]
    pub fn shifted_cost_two_pass(&self, uv: [f64; 2], spec: &CostSpec) -> f64 {
        match self.parts_by(uv, spec, Limit::Max, &mut PulseHint::default(), false) {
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

/// The central moments sum f0_l (x_l - mean)^o, o = 1..9, of one block's x_l (entropy only):
/// `LANES` lanes, one local accumulator per moment (see `block_moments`).
#[inline(always)]
fn central_moments(f0: &[f64], xs: &[f64], mean: f64, central: &mut [f64; MOMENTS]) {
    let n = xs.len();
    let whole = n / LANES * LANES;
    // One accumulator per moment and lane, each its own local so that they stay in
    // registers (an array of them is kept in memory, and the loop does not vectorise).
    let z = [0.0_f64; LANES];
    let (mut m1, mut m2, mut m3, mut m4, mut m5) = (z, z, z, z, z);
    let (mut m6, mut m7, mut m8, mut m9) = (z, z, z, z);
    for j in (0..whole).step_by(LANES) {
        let f0: &[f64; LANES] = f0[j..j + LANES].try_into().unwrap();
        let xs: &[f64; LANES] = xs[j..j + LANES].try_into().unwrap();
        for l in 0..LANES {
            let y = xs[l] - mean;
            let p1 = f0[l] * y;
            let p2 = p1 * y;
            let p3 = p2 * y;
            let p4 = p3 * y;
            let p5 = p4 * y;
            let p6 = p5 * y;
            let p7 = p6 * y;
            let p8 = p7 * y;
            let p9 = p8 * y;
            m1[l] += p1;
            m2[l] += p2;
            m3[l] += p3;
            m4[l] += p4;
            m5[l] += p5;
            m6[l] += p6;
            m7[l] += p7;
            m8[l] += p8;
            m9[l] += p9;
        }
    }
    for (o, lanes) in [m1, m2, m3, m4, m5, m6, m7, m8, m9].iter().enumerate() {
        central[o + 1] = lanes.iter().sum();
    }
    for i in whole..n {
        let y = xs[i] - mean;
        let mut power = f0[i] * y;
        for c in &mut central[1..] {
            *c += power;
            power *= y;
        }
    }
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

    /// A seeded random formation of n spacecraft, fuel in [fuel_min, fuel_min + 1) kg.
    fn random_formation(n: usize, seed: u64, gamma: f64, fuel_min: f64) -> Vec<Spacecraft> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|i| Spacecraft {
                name: format!("{i}"),
                position: Vector3::new(
                    500.0 * rng.random::<f64>() - 250.0,
                    500.0 * rng.random::<f64>() - 250.0,
                    0.0,
                ),
                mass: 50.0 + 150.0 * rng.random::<f64>(),
                max_thrust: 700e-6,
                fuel: fuel_min + rng.random::<f64>(),
                gamma,
                burn_rate: 1.0,
            })
            .collect()
    }

    #[test]
    fn the_one_pass_sums_agree_with_the_sequential_ones() {
        let jgcd = FuelModel::Jgcd {
            equation: PulseEquation::new(1.3),
            duration: 60_000.0,
        };
        // (n, gamma, least fuel, cost, the path expected): gamma sets how much of its tank a
        // spacecraft burns, hence |t| (the moment series up to 1/64, a second pass beyond);
        // the last case burns more than the emptiest tank holds somewhere in the plane.
        let cases = [
            (1500, 0.000088673, 0.5, Cost::Entropy, "moments"),
            (
                PARALLEL_MIN_SPACECRAFT + 777,
                0.000088673,
                0.5,
                Cost::Entropy,
                "moments",
            ),
            (3000, 0.004, 0.5, Cost::Entropy, "relative entropy"),
            (
                PARALLEL_MIN_SPACECRAFT + 5,
                0.004,
                0.5,
                Cost::Entropy,
                "relative entropy",
            ),
            (2000, 0.000088673, 0.5, Cost::Pairwise, "moments"),
            (
                PARALLEL_MIN_SPACECRAFT + 1,
                0.004,
                0.5,
                Cost::Pairwise,
                "moments",
            ),
            (1100, 0.2, 0.001, Cost::Entropy, "fallback"),
        ];
        let mut fallbacks = 0;
        for (n, gamma, fuel_min, cost, expected) in cases {
            let sc = random_formation(n, n as u64, gamma, fuel_min);
            let f = PlanarFormation::new(&sc, &Vector3::z_axis());
            let spec = CostSpec {
                model: jgcd,
                cost,
                mu: 100.0,
            };
            for uv in [[0.0, 0.0], [30.0, -20.0], [-200.0, 180.0]] {
                let (rho2, p) = f.limits(uv, 0..n);
                let k = spec.model.scale(rho2.sqrt(), p).unwrap();
                let totals = f.totals(k, p);
                let exact = f.fuel_sums(uv, k, totals, 0..n);
                let one = f.one_pass_sums(uv, &spec, Limit::Max, &mut PulseHint::default());
                let (sums, path) = match one {
                    OnePass::Sums(s, t) => {
                        assert!((t.used - totals.used).abs() <= 1e-12 * totals.used);
                        (s, "moments")
                    }
                    OnePass::RelativeEntropy {
                        mut sums,
                        beta,
                        xbar,
                        ..
                    } => {
                        sums[2] = f.relative_entropy(uv, beta, xbar, 0..n);
                        (sums, "relative entropy")
                    }
                    OnePass::Fallback => {
                        // The two passes decide; J is theirs.
                        assert_eq!(expected, "fallback", "{n} {uv:?}");
                        fallbacks += 1;
                        assert_eq!(
                            f.shifted_cost(uv, &spec).to_bits(),
                            f.shifted_cost_two_pass(uv, &spec).to_bits()
                        );
                        continue;
                    }
                    OnePass::Infeasible => panic!("{n} {uv:?}: feasible"),
                };
                assert_eq!(path, expected, "{n} {uv:?}");
                let exact = exact.unwrap();
                let used: [usize; 3] = match cost {
                    Cost::Entropy => [0, 1, 2],
                    Cost::Pairwise => [0, 3, 4],
                };
                for q in used {
                    let scale = if q == 4 {
                        totals.initial
                    } else {
                        exact[q].abs()
                    };
                    assert!(
                        (sums[q] - exact[q]).abs() <= 1e-11 * scale,
                        "{n} {uv:?} sum {q}: {} vs {}",
                        sums[q],
                        exact[q]
                    );
                }
                // And J itself, through whichever path `parts` takes.
                let j = f.shifted_cost(uv, &spec);
                let j_two = f.shifted_cost_two_pass(uv, &spec);
                assert!((j - j_two).abs() <= 1e-11 * j.abs(), "{j} vs {j_two}");
            }
        }
        assert!(fallbacks > 0);
    }

    #[test]
    fn j_at_its_own_rho_is_j_and_grows_with_rho() {
        // N = 600 takes the sequential path, 3000 the one pass (gamma = 0.004: with the relative
        // entropy's second pass) and, asked to, the two passes.
        let spec = CostSpec {
            model: FuelModel::Jgcd {
                equation: PulseEquation::new(1.3),
                duration: 60_000.0,
            },
            cost: Cost::Entropy,
            mu: 100.0,
        };
        let mut finite = 0;
        for (n, gamma, fuel_min) in [
            (600, 0.000088673, 0.5),
            (3000, 0.000088673, 0.5),
            (3000, 0.004, 0.5),
        ] {
            let sc = random_formation(n, 77, gamma, fuel_min);
            let f = PlanarFormation::new(&sc, &Vector3::z_axis());
            for uv in [[0.0, 0.0], [30.0, -20.0], [-70.0, 45.0]] {
                let rho = (0..n)
                    .map(|i| {
                        f.weight[i]
                            * f.weight[i]
                            * ((f.a[i] - uv[0]).powi(2) + (f.b[i] - uv[1]).powi(2))
                    })
                    .fold(0.0_f64, f64::max)
                    .sqrt();
                let j = f.shifted_cost(uv, &spec);
                let mut hint = PulseHint::default();
                let at = |r: f64, hint: &mut PulseHint| f.shifted_cost_at_rho(uv, r, &spec, hint);
                assert_eq!(at(rho, &mut hint).to_bits(), j.to_bits(), "{n} {uv:?}");
                let two_pass = f.parts_by(uv, &spec, Limit::Given(rho), &mut hint, false);
                let two_pass = two_pass.map(|p| p.squares + spec.mu * p.equalising_change);
                let expected = f.shifted_cost_two_pass(uv, &spec);
                assert_eq!(
                    two_pass.unwrap_or(f64::INFINITY).to_bits(),
                    expected.to_bits()
                );
                if !j.is_finite() {
                    continue;
                }
                finite += 1;
                // A larger rho asks for a longer pulse: more fuel, a larger J.
                let (below, above) = (
                    at(rho * (1.0 - 1e-6), &mut hint),
                    at(rho * (1.0 + 1e-6), &mut hint),
                );
                assert!(below < j && j < above, "{n} {uv:?}: {below} {j} {above}");
            }
        }
        assert_eq!(finite, 9);
    }

    #[test]
    fn moving_moments_to_another_centre_is_exact() {
        // Moments of {1, 2, 4} (weights 1, 2, 1) about their mean, merged from two parts.
        let xs = [(1.0, 1.0), (2.0, 2.0), (4.0, 1.0)];
        let part = |pts: &[(f64, f64)]| {
            let w: f64 = pts.iter().map(|p| p.1).sum();
            let p: f64 = pts.iter().map(|p| p.0 * p.1).sum();
            let mean = p / w;
            Moments {
                burn_sum: p,
                central: std::array::from_fn(|n| {
                    pts.iter()
                        .map(|&(x, w)| w * (x - mean).powi(n as i32))
                        .sum()
                }),
                ..Moments::EMPTY
            }
        };
        let merged = part(&xs[..1]).merge(part(&xs[1..]));
        let whole = part(&xs);
        for n in 0..MOMENTS {
            assert!(
                (merged.central[n] - whole.central[n]).abs()
                    <= 1e-12 * whole.central[2].powf(n as f64 / 2.0).max(1.0),
                "{n}: {} vs {}",
                merged.central[n],
                whole.central[n]
            );
        }
    }
}
