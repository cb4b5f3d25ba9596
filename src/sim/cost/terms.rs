//! mu's term of J: the entropy of eq. 2 or the pairwise term of eq. 3.

use super::fuel::Totals;
use crate::sim::model::{Cost, Spacecraft};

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
pub(super) fn entropy_change(totals: Totals, used_slope: f64, relative: f64, h0: f64) -> f64 {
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

/// J (eq. 2 or 3) of a rotation in which `spacecraft` burn `constant_mass` (kg at constant mass;
/// the rocket equation's where they have a dry mass) from their tanks as they are; infinite where
/// a tank would run dry.
pub fn cost_of_burn(spacecraft: &[Spacecraft], constant_mass: &[f64], cost: Cost, mu: f64) -> f64 {
    let mut squares = 0.0;
    let mut fuel_final = Vec::with_capacity(constant_mass.len());
    for (s, &u) in spacecraft.iter().zip(constant_mass) {
        let used = s.burnt(u, s.fuel);
        if used.is_nan() || used > s.fuel {
            return f64::INFINITY;
        }
        squares += used * used;
        fuel_final.push(s.fuel - used);
    }
    squares + mu * equalising_term_of(cost, &fuel_final)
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
