//! One rotation in orbit: each spacecraft's rigid motion, the force that flies it against the
//! environment's relative gravity, what that force costs and how much capability it uses.

use nalgebra::{UnitQuaternion, Vector3};

use crate::sim::cost::PlanarFormation;
use crate::sim::engine::{FuelNorm, thrust_norm};
use crate::sim::model::{Rotation, Spacecraft};
use crate::sim::optimise::regula_falsi;
use crate::sim::orbit::{AnomalyWindow, Environment, Gravitation, Gravity};
use crate::sim::profile::Profile;
use crate::sim::thruster_set::ThrusterSet;

use super::quadrature;

/// Relative tolerance of each spacecraft's fuel integral (the plan's numbers to 1e-9 and J's
/// minimum to far better than the optimiser's own tolerance).
const FUEL_TOLERANCE: f64 = 1e-11;

/// Samples per phase in the search for the kinks of the fuel rate.
const KINK_SAMPLES: usize = 16;

/// A kink is located to this part of its phase: an error e in its place changes the piece's
/// integral by about e^2 of it, far below the quadrature's tolerance.
const KINK_TOLERANCE: f64 = 1e-7;

/// What a spacecraft can push with: a ball of radius `max_thrust`, or its thrusters.
#[derive(Clone, Copy, Debug)]
pub(super) enum Capacity<'a> {
    Ball { max_thrust: f64 },
    Thrusters(&'a ThrusterSet),
}

/// One spacecraft's rigid motion about the axis through the rotation point.
#[derive(Clone, Copy, Debug)]
pub(super) struct Arm<'a> {
    pub(super) mass: f64,
    pub(super) gamma: f64,
    /// The point of the axis nearest the spacecraft (plan frame, m).
    pub(super) foot: Vector3<f64>,
    /// The spacecraft's offset from the axis at the rotation's start.
    pub(super) offset: Vector3<f64>,
    /// The axis cross the offset: the offset a quarter turn on.
    pub(super) across: Vector3<f64>,
    pub(super) capacity: Capacity<'a>,
}

/// A turn about the formation's axis, by its cosine and sine.
#[derive(Clone, Copy, Debug)]
pub(super) struct Turn {
    pub(super) cos: f64,
    pub(super) sin: f64,
}

impl Turn {
    pub(super) fn by(angle: f64) -> Self {
        let (sin, cos) = angle.sin_cos();
        Turn { cos, sin }
    }

    /// This turn, then `other`.
    pub(super) fn then(self, other: Turn) -> Self {
        Turn {
            cos: self.cos * other.cos - self.sin * other.sin,
            sin: self.sin * other.cos + self.cos * other.sin,
        }
    }
}

/// One spacecraft's force at one instant of the rotation, and where it then is.
#[derive(Clone, Copy, Debug)]
pub(super) struct Push {
    /// Plan frame (N).
    pub(super) force: Vector3<f64>,
    /// Offset from the axis (m).
    pub(super) offset: Vector3<f64>,
    /// The rotation turned so far: body to plan frame is `turn * attitude`.
    pub(super) turn: Turn,
}

/// What every spacecraft's force shares at one time.
#[derive(Clone, Copy, Debug)]
pub(super) struct Instant {
    pub(super) turn: Turn,
    pub(super) omega: f64,
    pub(super) alpha: f64,
    pub(super) gravity: Option<Gravity>,
}

/// One phase of the profile: [start, end] at angular acceleration `alpha`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Phase {
    pub(super) start: f64,
    pub(super) end: f64,
    pub(super) alpha: f64,
}

/// The three phases of a profile (the coast empty at c = 1/2).
pub(super) fn phases(profile: &Profile) -> [Phase; 3] {
    let (tw, tf, a) = (
        profile.pulse_width,
        profile.duration,
        profile.angular_acceleration,
    );
    [
        Phase {
            start: 0.0,
            end: tw,
            alpha: a,
        },
        Phase {
            start: tw,
            end: (tf - tw).max(tw),
            alpha: 0.0,
        },
        Phase {
            start: (tf - tw).max(tw),
            end: tf,
            alpha: -a,
        },
    ]
}

/// One rotation of a formation in a non-free environment.
pub struct OrbitRotation<'a> {
    pub(super) spacecraft: &'a [Spacecraft],
    pub(super) formation: &'a PlanarFormation,
    /// The environment's gravity, its reference orbit's start solved once.
    pub(super) gravitation: Gravitation,
    /// An ellipse's anomaly over the rotation as a series (None for a circle, or where the
    /// series cannot match Kepler's equation).
    window: Option<AnomalyWindow>,
    /// Body frame to plan frame at the rotation's start.
    pub(super) attitude: UnitQuaternion<f64>,
    pub(super) angle: f64,
    pub(super) duration: f64,
    /// The rotation's start in the scene's time (s): where the reference orbit then is.
    pub(super) start_time: f64,
    pub(super) norm: FuelNorm,
}

impl<'a> OrbitRotation<'a> {
    /// The rotation `rotation` of `spacecraft` starting at `start_time` in `environment`, if the
    /// environment is not free space.
    pub fn of(
        spacecraft: &'a [Spacecraft],
        formation: &'a PlanarFormation,
        environment: Environment,
        attitude: UnitQuaternion<f64>,
        rotation: &Rotation,
        start_time: f64,
        norm: FuelNorm,
    ) -> Option<Self> {
        if environment.is_free() {
            return None;
        }
        let gravitation = environment.gravitation();
        let window = (start_time, start_time + rotation.duration);
        Some(OrbitRotation {
            spacecraft,
            formation,
            gravitation,
            window: gravitation
                .reference()
                .and_then(|r| AnomalyWindow::over(r, window)),
            attitude,
            angle: rotation.angle,
            duration: rotation.duration,
            start_time,
            norm,
        })
    }

    /// Every spacecraft's arm with the rotation point at plane coordinates `uv`.
    pub(super) fn arms(&self, uv: [f64; 2]) -> Vec<Arm<'a>> {
        (0..self.spacecraft.len())
            .map(|i| self.arm(uv, i))
            .collect()
    }

    /// Spacecraft `i`'s arm with the rotation point at plane coordinates `uv`.
    fn arm(&self, uv: [f64; 2], i: usize) -> Arm<'a> {
        let (f, s) = (self.formation, &self.spacecraft[i]);
        let axis = f.axis.into_inner();
        let offset = f.e1 * (f.a[i] - uv[0]) + f.e2 * (f.b[i] - uv[1]);
        Arm {
            mass: s.mass,
            gamma: s.gamma,
            foot: f.point(uv) + axis * (s.position - f.origin).dot(&axis),
            offset,
            across: axis.cross(&offset),
            capacity: match s.thrusters.as_deref() {
                Some(set) => Capacity::Thrusters(set),
                None => Capacity::Ball {
                    max_thrust: s.max_thrust,
                },
            },
        }
    }

    /// The profile of pulse fraction `c`.
    pub fn profile_of(&self, c: f64) -> Profile {
        Profile::new(self.angle, self.duration, c * self.duration)
    }

    /// What every spacecraft shares at time `t` of `profile`, in a phase of angular
    /// acceleration `alpha`: the turn, the rate and the relative gravity.
    pub(super) fn instant(&self, profile: &Profile, alpha: f64, t: f64) -> Instant {
        Instant {
            turn: Turn::by(profile.angle_at(t)),
            omega: profile.rate_at(t),
            alpha,
            gravity: self.gravity_at(self.start_time + t),
        }
    }

    /// The relative gravity at scene time `t`: from the anomaly's series inside the rotation.
    pub(super) fn gravity_at(&self, t: f64) -> Option<Gravity> {
        match self.window.as_ref().and_then(|w| w.rates_and_turn_at(t)) {
            Some((rates, turn)) => Some(self.gravitation.gravity_turned(rates, turn)),
            None => self.gravitation.gravity_at(t),
        }
    }

    /// The force on `arm` at `instant`: `M (alpha n x d - omega^2 d - a_natural(r, v))` with d
    /// the turned offset (perpendicular to the axis, so turned in its plane: d and n x d are
    /// the offset and `across` at the start, each turned).
    pub(super) fn push(&self, arm: &Arm, instant: &Instant) -> Push {
        let Instant {
            turn,
            omega,
            alpha,
            gravity,
        } = *instant;
        let offset = turn.cos * arm.offset + turn.sin * arm.across;
        let across = turn.cos * arm.across - turn.sin * arm.offset;
        let planned = alpha * across - omega * omega * offset;
        let natural = gravity.map_or_else(Vector3::zeros, |g| {
            g.acceleration(&(arm.foot + offset), &(omega * across))
        });
        Push {
            force: arm.mass * (planned - natural),
            offset,
            turn,
        }
    }

    /// The thrust a force costs per unit gamma (N): the model's norm, or the least summed
    /// thrust of the spacecraft's thrusters (infinite where they cannot give it).
    pub(super) fn thrust_of(&self, arm: &Arm, push: &Push) -> f64 {
        match arm.capacity {
            Capacity::Ball { .. } => thrust_norm(
                self.norm,
                &push.force,
                &push.offset,
                &self.formation.axis.into_inner(),
            ),
            Capacity::Thrusters(set) => set
                .least_thrust(&self.in_body(push))
                .map_or(f64::INFINITY, |(g, _)| g),
        }
    }

    /// A push's force in the spacecraft's body frame: turned back about the axis (Rodrigues'
    /// formula), then into the body from the attitude at the rotation's start.
    fn in_body(&self, push: &Push) -> Vector3<f64> {
        let (k, f) = (self.formation.axis.into_inner(), push.force);
        let Turn { cos, sin } = push.turn;
        let back = cos * f - sin * k.cross(&f) + (1.0 - cos) * k.dot(&f) * k;
        self.attitude.inverse_transform_vector(&back)
    }

    /// The fraction of its capability a force uses.
    pub(super) fn capability_used(&self, arm: &Arm, push: &Push) -> f64 {
        match arm.capacity {
            Capacity::Ball { max_thrust } => push.force.norm() / max_thrust,
            Capacity::Thrusters(set) => set.capability_used(&self.in_body(push)),
        }
    }

    /// Each spacecraft's fuel at constant mass (kg) for `profile` at `uv`: gamma times the
    /// integral of its thrust over the rotation.
    pub fn constant_mass_fuel(&self, uv: [f64; 2], profile: &Profile) -> Vec<f64> {
        let arms = self.arms(uv);
        let impulses = self.impulses(&arms, profile);
        arms.iter()
            .zip(impulses)
            .map(|(arm, u)| arm.gamma * u)
            .collect()
    }

    /// Spacecraft `i`'s planned force (N, plan frame) at time `t` of `profile` with the point at
    /// `uv`: the feedforward that flies the rigid rotation in this environment.
    pub fn planned_force(&self, uv: [f64; 2], profile: &Profile, i: usize, t: f64) -> Vector3<f64> {
        let arm = self.arm(uv, i);
        let alpha = profile.acceleration_at(t);
        self.push(&arm, &self.instant(profile, alpha, t)).force
    }

    /// The integral of each spacecraft's thrust over `profile` (N s), phase by phase and
    /// between the kinks of the fuel rate (smooth pieces: a few Kronrod rules each), every
    /// spacecraft at the same instants (the turn and the reference orbit solved once for all).
    pub(super) fn impulses(&self, arms: &[Arm], profile: &Profile) -> Vec<f64> {
        let mut total = vec![0.0; arms.len()];
        for ph in phases(profile) {
            if ph.end <= ph.start {
                continue;
            }
            let thrusts = |t: f64, out: &mut [f64]| {
                let instant = self.instant(profile, ph.alpha, t);
                for (o, arm) in out.iter_mut().zip(arms) {
                    *o = self.thrust_of(arm, &self.push(arm, &instant));
                }
            };
            let mut ends = vec![ph.start];
            ends.extend(self.kinks(arms, profile, &ph));
            ends.push(ph.end);
            for piece in ends.windows(2) {
                let part = quadrature::integrate_each(
                    thrusts,
                    arms.len(),
                    piece[0],
                    piece[1],
                    FUEL_TOLERANCE,
                );
                for (t, p) in total.iter_mut().zip(part) {
                    *t += p;
                }
            }
        }
        total
    }

    /// The signed parts of a force whose magnitudes the axial-radial-transverse norm adds up:
    /// along the axis, the offset and the axis cross the offset (the last two times |d|).
    fn components(&self, push: &Push) -> [f64; 3] {
        let z = self.formation.axis.into_inner();
        let d = push.offset;
        [
            push.force.dot(&z),
            push.force.dot(&d),
            push.force.dot(&z.cross(&d)),
        ]
    }

    /// The instants inside (t0, t1) where some spacecraft's force component changes sign
    /// between `samples` equally spaced samples, sorted: the kinks of its fuel rate, which
    /// Gauss-Kronrod would bisect down to round-off. (A pair of changes between two samples is
    /// left to it.) `pushes(t)` gives every spacecraft's force at t; only the axial-radial-
    /// transverse norm of a spacecraft without thrusters has kinks in this form.
    pub(super) fn kinks_in(
        &self,
        arms: &[Arm],
        (t0, t1): (f64, f64),
        samples: usize,
        pushes: &dyn Fn(f64) -> Vec<Push>,
    ) -> Vec<f64> {
        if self.norm != FuelNorm::AxialRadialTransverse {
            return Vec::new();
        }
        let step = (t1 - t0) / (samples - 1) as f64;
        let at = |k: usize| t0 + k as f64 * step;
        let tolerance = KINK_TOLERANCE * (t1 - t0);
        let parts: Vec<Vec<[f64; 3]>> = (0..samples)
            .map(|k| pushes(at(k)).iter().map(|p| self.components(p)).collect())
            .collect();
        let mut kinks = Vec::new();
        let balls = arms
            .iter()
            .enumerate()
            .filter(|(_, a)| matches!(a.capacity, Capacity::Ball { .. }));
        for (i, _) in balls {
            for (k, pair) in parts.windows(2).enumerate() {
                for (j, (&a, &b)) in pair[0][i].iter().zip(&pair[1][i]).enumerate() {
                    if a * b < 0.0 {
                        let sign = a.signum();
                        let g = |t: f64| sign * self.components(&pushes(t)[i])[j];
                        let (lo, hi) = ((at(k), sign * a), (at(k + 1), sign * b));
                        kinks.push(regula_falsi(&g, lo, hi, (tolerance, 0.0)));
                    }
                }
            }
        }
        kinks.sort_by(f64::total_cmp);
        kinks
    }

    /// The kinks of every spacecraft's fuel rate inside phase `ph` of `profile`.
    fn kinks(&self, arms: &[Arm], profile: &Profile, ph: &Phase) -> Vec<f64> {
        let pushes = |t: f64| {
            let instant = self.instant(profile, ph.alpha, t);
            arms.iter().map(|arm| self.push(arm, &instant)).collect()
        };
        self.kinks_in(arms, (ph.start, ph.end), KINK_SAMPLES, &pushes)
    }
}
