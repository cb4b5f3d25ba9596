//! Holding the formation still in orbit: the force that keeps each spacecraft at rest in the
//! plan frame against the relative gravity, what it costs per day, and whether the thrust
//! gives it at all.

use nalgebra::Vector3;

use crate::sim::orbit::Gravity;

use super::quadrature;
use super::rotation::{Capacity, OrbitRotation, Push, Turn};

/// One day (s): the holding fuel is stated per day.
pub const DAY: f64 = 86_400.0;

/// Instants tried across a window for the holding's largest demand (it changes smoothly with
/// the reference's anomaly; a circular orbit's is constant in the orbit frame).
const HOLD_SAMPLES: usize = 65;

/// Samples across a window in the search for the kinks of the holding's fuel rate (a few per
/// orbit; the perigee pass of an ellipse may hide a pair between two, left to the quadrature).
const HOLD_KINK_SAMPLES: usize = 97;

/// Relative tolerance of the holding fuel's integral.
const HOLD_TOLERANCE: f64 = 1e-11;

/// A spacecraft whose thrust cannot hold it in place against the relative gravity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HoldingShortfall {
    pub spacecraft: usize,
    /// The acceleration holding needs (m/s^2).
    pub needed: f64,
    /// What the spacecraft's thrust gives in that direction (m/s^2).
    pub available: f64,
}

/// Where the formation is held: its positions (plan frame), turned by `angle` (rad) about
/// the rotation's axis from the rotation's start, about the axis through `point`.
#[derive(Clone, Copy, Debug)]
pub struct Held<'p> {
    pub positions: &'p [Vector3<f64>],
    pub angle: f64,
    pub point: Vector3<f64>,
}

impl OrbitRotation<'_> {
    /// The force that holds spacecraft `i` of `held` at rest against `gravity` (the relative
    /// gravity at that time; None in free space).
    fn holding_push(&self, held: &Held, i: usize, gravity: Option<&Gravity>) -> Push {
        let r = held.positions[i];
        let natural =
            gravity.map_or_else(Vector3::zeros, |g| g.acceleration(&r, &Vector3::zeros()));
        Push {
            force: -self.spacecraft[i].mass * natural,
            offset: r - held.point,
            turn: Turn::by(held.angle),
        }
    }

    /// Each spacecraft's fuel (kg) to hold `held` over [t0, t0 + DAY], at constant mass.
    pub fn holding_fuel_per_day(&self, held: &Held, t0: f64) -> Vec<f64> {
        self.holding_fuel(held, t0, t0 + DAY)
    }

    /// Each spacecraft's fuel (kg) to hold `held` over [t0, t1], at constant mass: every
    /// spacecraft at the same instants (the reference orbit solved once for all).
    pub fn holding_fuel(&self, held: &Held, t0: f64, t1: f64) -> Vec<f64> {
        let arms = self.arms(self.formation.coordinates(&held.point));
        let rates = |t: f64, out: &mut [f64]| {
            let gravity = self.gravitation.gravity_at(t);
            for (i, (o, arm)) in out.iter_mut().zip(&arms).enumerate() {
                *o = self.thrust_of(arm, &self.holding_push(held, i, gravity.as_ref()));
            }
        };
        let pushes = |t: f64| {
            let gravity = self.gravitation.gravity_at(t);
            (0..arms.len())
                .map(|i| self.holding_push(held, i, gravity.as_ref()))
                .collect()
        };
        let mut ends = vec![t0];
        ends.extend(self.kinks_in(&arms, (t0, t1), HOLD_KINK_SAMPLES, &pushes));
        ends.push(t1);
        let mut impulses = vec![0.0; arms.len()];
        for piece in ends.windows(2) {
            let part =
                quadrature::integrate_each(rates, arms.len(), piece[0], piece[1], HOLD_TOLERANCE);
            for (u, p) in impulses.iter_mut().zip(part) {
                *u += p;
            }
        }
        arms.iter()
            .zip(impulses)
            .map(|(arm, u)| arm.gamma * u)
            .collect()
    }

    /// The spacecraft whose thrust falls shortest of holding `held` over [t0, t1], if any
    /// falls short.
    pub fn holding_shortfall(&self, held: &Held, t0: f64, t1: f64) -> Option<HoldingShortfall> {
        let arms = self.arms(self.formation.coordinates(&held.point));
        let mut worst: Option<(f64, HoldingShortfall)> = None;
        for k in 0..HOLD_SAMPLES {
            let t = t0 + (t1 - t0) * k as f64 / (HOLD_SAMPLES - 1) as f64;
            let gravity = self.gravitation.gravity_at(t);
            for (i, arm) in arms.iter().enumerate() {
                let push = self.holding_push(held, i, gravity.as_ref());
                let used = self.capability_used(arm, &push);
                if used > 1.0 && worst.is_none_or(|(w, _)| used > w) {
                    let needed = push.force.norm() / arm.mass;
                    let available = match arm.capacity {
                        Capacity::Ball { max_thrust } => max_thrust / arm.mass,
                        Capacity::Thrusters(_) => needed / used,
                    };
                    let shortfall = HoldingShortfall {
                        spacecraft: i,
                        needed,
                        available,
                    };
                    worst = Some((used, shortfall));
                }
            }
        }
        worst.map(|(_, s)| s)
    }
}
