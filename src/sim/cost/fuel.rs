//! How fuel use follows from the geometry: the scale k of each fuel model, and one
//! spacecraft's terms of the sums of J.

use crate::sim::model::Cost;
use crate::sim::profile::PulseEquation;

/// What the entropy term of one evaluation needs besides the per-spacecraft values: U = sum of
/// the fuel used (= k P), S0 = sum f0 and S = S0 - U.
#[derive(Clone, Copy, Debug)]
pub(super) struct Totals {
    pub(super) used: f64,
    pub(super) initial: f64,
    pub(super) final_: f64,
}

/// One spacecraft's contributions to the sums of `fuel_sums`: used^2, used * g, f0 phi(t),
/// (f - mean)^2, f - mean, and whether it runs dry. g = ln f0 - C0/S0 (0 for an empty tank,
/// which may then use no fuel), t = (U f0 - u S0) / (f0 S).
#[inline(always)]
pub(super) fn fuel_terms(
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
pub(super) enum Limit {
    /// rho(x) = max_l (M_l / tau_l) ||d_l|| (eq. 5): J itself.
    Max,
    /// A given rho: J with eq. 5's max replaced by this value, smooth in the point and in rho.
    Given(f64),
}

impl Limit {
    /// rho from the evaluation's own max_l (M_l / tau_l)^2 ||d_l||^2, or the given one.
    pub(super) fn rho(self, rho2: f64) -> f64 {
        match self {
            Limit::Max => rho2.sqrt(),
            Limit::Given(rho) => rho,
        }
    }
}

/// The cost to minimise and its weight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CostSpec {
    pub model: FuelModel,
    pub cost: Cost,
    pub mu: f64,
}
