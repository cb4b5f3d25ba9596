//! Planning with thrusters fixed in the body (JGCD assumption 2 relaxed): the bang-off-bang
//! profile's pulse fraction and t_f,min, and each spacecraft's fuel, when its force is split
//! among its own thrusters by the least-fuel allocation.
//!
//! A spacecraft at offset `d` from the axis (through the rotation point, perpendicular to the
//! axis n) needs `F(t) = M (alpha(t) n x d - omega(t)^2 d)` (the acceleration of JGCD eq. 6 for
//! a fixed axis). In its body frame `P = M n x d` and `Q = -M d` are constant through the
//! rotation, since the spacecraft turns with the formation: `F = alpha P + omega^2 Q`.

use nalgebra::{UnitQuaternion, Vector3};

use super::cost::{PlanarFormation, cost_of_burn};
use super::model::{Cost, Rotation, Spacecraft};
use super::profile::Profile;
use super::thruster_set::{PlaneSection, ThrusterSet};
use super::thrusters::LpError;

mod demand;
mod timing;

pub use demand::{Demand, ThrustError, ThrustTiming};
pub use timing::{pulse_fraction, tf_min, timing};

/// From this many spacecraft one evaluation's fuel is split across threads: each spacecraft
/// integrates its allocated thrust exactly (microseconds), so far fewer than the closed forms'
/// threshold pay for the threads.
const PARALLEL_MIN_THRUSTER_SPACECRAFT: usize = 512;

/// Relative tolerance of a linear piece of the least thrust along a ray; well below the 1e-9
/// asked of the quadrature (the pieces are exact up to it).
const PIECE_TOLERANCE: f64 = 1e-12;

/// Subdivisions of one ray at most (each finds a kink of the convex piecewise-linear least
/// thrust; a handful in practice).
const MAX_PIECES: usize = 256;

/// One spacecraft's summed thrust integrated over each phase of `profile` (N s): the fuel at
/// constant mass is gamma times their sum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impulse {
    pub accelerating: f64,
    pub coasting: f64,
    pub braking: f64,
}

impl Impulse {
    pub fn total(&self) -> f64 {
        self.accelerating + self.coasting + self.braking
    }
}

/// The least summed thrust of `demand` integrated over `profile`, exactly: along each pulse the
/// force is `+-alpha P + w Q` with w = omega^2 = (alpha t)^2, and the least thrust is convex and
/// piecewise linear in w, so it is integrated piece by piece in closed form (`ray_integral`).
pub fn impulse(demand: &Demand, profile: &Profile) -> Result<Impulse, LpError> {
    let alpha = profile.angular_acceleration;
    let tw = profile.pulse_width;
    let omega = alpha * tw;
    let coast = (profile.duration - 2.0 * tw).max(0.0);
    let (q, p) = (demand.centripetal, demand.tangential);
    Ok(Impulse {
        accelerating: ray_integral(demand, alpha * p, q, alpha, tw)?,
        coasting: coast * demand.least_thrust(&(omega * omega * q))?.0,
        braking: ray_integral(demand, -alpha * p, q, alpha, tw)?,
    })
}

/// The integral over t in [0, t_end] of the least thrust of `base + (alpha t)^2 dir`.
///
/// The least thrust g(w) of `base + w dir` is convex and piecewise linear in w. Its pieces are
/// found by tangents: the programme's dual at each end of an interval gives a supporting line;
/// where either line reaches the other end, g is linear there; otherwise the lines meet at w*,
/// and if g(w*) lies on them the interval is two pieces, else both halves are searched again.
/// On a piece g = g1 + m (w - w1), and t = sqrt(w) / alpha turns it into a polynomial in t.
/// Within a section of the set the pieces are walked instead, from each vertex's line to the
/// neighbour's that overtakes it ([`PlaneSection::along_ray`]).
fn ray_integral(
    demand: &Demand,
    base: Vector3<f64>,
    dir: Vector3<f64>,
    alpha: f64,
    t_end: f64,
) -> Result<f64, LpError> {
    let w_end = (alpha * t_end).powi(2);
    if let Some(section) = demand.section {
        let mut total = 0.0;
        section.along_ray(&base, &dir, w_end, |w1, w2, intercept, slope| {
            total += line_piece(w1, w2, intercept, slope, alpha);
        })?;
        return Ok(total);
    }
    let eval = |w: f64| -> Result<(f64, f64), LpError> {
        let (g, y) = demand.least_thrust(&(base + w * dir))?;
        Ok((g, y.dot(&dir)))
    };
    let start = (0.0, eval(0.0)?);
    let end = (w_end, eval(w_end)?);
    // The interval next searched, then the stack of those left (right halves first); most rays
    // are one or two pieces, so the stack is rarely used and allocated.
    let mut next = Some((start, end));
    let mut stack = Vec::new();
    let mut total = 0.0;
    let mut pieces = 0;
    while let Some(((w1, (g1, s1)), (w2, (g2, s2)))) = next.take().or_else(|| stack.pop()) {
        let tol = PIECE_TOLERANCE * (g1.abs() + g2.abs()).max(f64::MIN_POSITIVE);
        let span = w2 - w1;
        let linear = (g1 + s1 * span - g2).abs() <= tol || (g2 - s2 * span - g1).abs() <= tol;
        pieces += 1;
        if linear || span <= 0.0 || s2 <= s1 || pieces >= MAX_PIECES {
            total += piece(w1, g1, w2, g2, alpha);
            continue;
        }
        let w = ((g2 - s2 * w2) - (g1 - s1 * w1)) / (s1 - s2);
        let w = w.clamp(w1, w2);
        let (g, s) = eval(w)?;
        if (g - (g1 + s1 * (w - w1))).abs() <= tol {
            total += piece(w1, g1, w, g, alpha) + piece(w, g, w2, g2, alpha);
        } else {
            stack.push(((w1, (g1, s1)), (w, (g, s))));
            next = Some(((w, (g, s)), (w2, (g2, s2))));
        }
    }
    Ok(total)
}

/// The integral over the times of w in [w1, w2] (w = (alpha t)^2) of the line through
/// (w1, g1) and (w2, g2).
fn piece(w1: f64, g1: f64, w2: f64, g2: f64, alpha: f64) -> f64 {
    if w2 <= w1 {
        return 0.0;
    }
    let m = (g2 - g1) / (w2 - w1);
    line_piece(w1, w2, g1 - m * w1, m, alpha)
}

/// The integral over the times of w in [w1, w2] (w = (alpha t)^2) of `intercept + slope w`.
fn line_piece(w1: f64, w2: f64, intercept: f64, slope: f64, alpha: f64) -> f64 {
    if w2 <= w1 {
        return 0.0;
    }
    let (t1, t2) = (w1.sqrt() / alpha, w2.sqrt() / alpha);
    intercept * (t2 - t1) + slope * alpha * alpha * (t2.powi(3) - t1.powi(3)) / 3.0
}

/// The largest fraction of its capability a spacecraft uses over the profile, at constant mass:
/// at the ends of the two pulses (the force's path is two segments and the gauge is convex).
pub fn capability_used(demand: &Demand, profile: &Profile) -> f64 {
    let alpha = profile.angular_acceleration;
    let omega = alpha * profile.pulse_width;
    [
        demand.force(alpha, 0.0),
        demand.force(alpha, omega),
        demand.force(-alpha, omega),
        demand.force(-alpha, 0.0),
    ]
    .iter()
    .map(|f| demand.set.capability_used(f))
    .fold(0.0, f64::max)
}

/// One rotation of a formation whose spacecraft all have thrusters: the demands at a rotation
/// point, the timing, the fuel and J there.
#[derive(Clone)]
pub struct ThrustRotation<'a> {
    spacecraft: &'a [Spacecraft],
    formation: &'a PlanarFormation,
    /// Body frame to scene frame at the rotation's start.
    attitude: UnitQuaternion<f64>,
    angle: f64,
    duration: f64,
    /// The distinct sets' sections by the rotation's plane, and which is each spacecraft's
    /// (empty until [`ThrustRotation::with_sections`]).
    sections: Vec<PlaneSection>,
    section_of: Vec<Option<usize>>,
}

/// Spacecraft `spacecraft`'s force left its thrusters' set along the profile (round-off at the
/// boundary of the set): no allocation gives it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AllocationError {
    pub spacecraft: usize,
}

impl<'a> ThrustRotation<'a> {
    /// The rotation `rotation` of `spacecraft`, if they all have thrusters (in the plane of
    /// `formation`), the body frames turned by `attitude` from the scene's at its start.
    pub fn of(
        spacecraft: &'a [Spacecraft],
        formation: &'a PlanarFormation,
        attitude: UnitQuaternion<f64>,
        rotation: &Rotation,
    ) -> Option<Self> {
        spacecraft
            .iter()
            .all(|s| s.thrusters.is_some())
            .then_some(ThrustRotation {
                spacecraft,
                formation,
                attitude,
                angle: rotation.angle,
                duration: rotation.duration,
                sections: Vec::new(),
                section_of: Vec::new(),
            })
    }

    /// The same rotation with each thruster set's section by the rotation's plane made once
    /// (a set shared by several spacecraft, or equal to another's, once), for a search that
    /// evaluates J or t_f,min many times: each evaluation then meets only the faces and dual
    /// vertices of the section.
    pub fn with_sections(mut self) -> Self {
        let normal = self.attitude.inverse() * self.formation.axis.into_inner();
        // Only sets that have a section are remembered: a set of few vertices says so at once,
        // so a swarm of distinct small sets is not compared with every set before it.
        let mut made: Vec<(&ThrusterSet, usize)> = Vec::new();
        self.section_of = self
            .spacecraft
            .iter()
            .map(|s| {
                let set = s
                    .thrusters
                    .as_deref()
                    .expect("every spacecraft has thrusters");
                if let Some((_, k)) = made.iter().find(|(m, _)| m.thrusters() == set.thrusters()) {
                    return Some(*k);
                }
                self.sections.push(set.section(&normal)?);
                let k = self.sections.len() - 1;
                made.push((set, k));
                Some(k)
            })
            .collect();
        self
    }

    /// Every spacecraft's demand with the rotation point at plane coordinates `uv`.
    pub fn demands(&self, uv: [f64; 2]) -> Vec<Demand<'_>> {
        let f = self.formation;
        let axis = f.axis.into_inner();
        self.spacecraft
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let offset = f.e1 * (f.a[i] - uv[0]) + f.e2 * (f.b[i] - uv[1]);
                let set = s
                    .thrusters
                    .as_deref()
                    .expect("every spacecraft has thrusters");
                let section = self.section_of.get(i).copied().flatten();
                Demand {
                    section: section.map(|k| &self.sections[k]),
                    ..Demand::new(set, s.mass, &axis, &offset, &self.attitude)
                }
            })
            .collect()
    }

    /// The timing at `uv`.
    pub fn timing(&self, uv: [f64; 2]) -> Result<ThrustTiming, ThrustError> {
        timing(&self.demands(uv), self.angle, self.duration)
    }

    /// t_f,min at `uv` (s), without the rest of the timing.
    pub fn tf_min(&self, uv: [f64; 2]) -> Result<f64, ThrustError> {
        tf_min(&self.demands(uv), self.angle)
    }

    /// The profile of a timing.
    pub fn profile(&self, t: &ThrustTiming) -> Profile {
        self.profile_of(t.c)
    }

    /// The profile of pulse fraction `c`.
    fn profile_of(&self, c: f64) -> Profile {
        Profile::new(self.angle, self.duration, c * self.duration)
    }

    /// Each spacecraft's constant-mass fuel (kg) for `profile` at `uv`: gamma times its
    /// impulse.
    pub fn constant_mass_fuel(
        &self,
        uv: [f64; 2],
        profile: &Profile,
    ) -> Result<Vec<f64>, AllocationError> {
        self.fuel_of(&self.demands(uv), profile)
    }

    /// [`ThrustRotation::constant_mass_fuel`] of demands already made.
    ///
    /// Across threads from [`PARALLEL_MIN_THRUSTER_SPACECRAFT`] on; each spacecraft's fuel is its own
    /// computation, so the bits do not depend on the split.
    fn fuel_of(&self, demands: &[Demand], profile: &Profile) -> Result<Vec<f64>, AllocationError> {
        use rayon::prelude::*;
        let one = |(i, d): (usize, &Demand)| {
            impulse(d, profile)
                .map(|imp| self.spacecraft[i].gamma * imp.total())
                .map_err(|_| AllocationError { spacecraft: i })
        };
        if demands.len() < PARALLEL_MIN_THRUSTER_SPACECRAFT {
            return demands.iter().enumerate().map(one).collect();
        }
        demands.par_iter().enumerate().map(one).collect()
    }

    /// J (eq. 2 or 3 with this fuel) at `uv`; infinite where the point cannot fly the rotation
    /// or a tank would run dry.
    pub fn cost(&self, uv: [f64; 2], cost: Cost, mu: f64) -> f64 {
        let demands = self.demands(uv);
        let Ok(c) = pulse_fraction(&demands, self.angle, self.duration) else {
            return f64::INFINITY;
        };
        let Ok(u) = self.fuel_of(&demands, &self.profile_of(c)) else {
            return f64::INFINITY;
        };
        cost_of_burn(self.spacecraft, &u, cost, mu)
    }
}
