//! What a Monte Carlo run adds to a flight: the true spacecraft (mass, thrust errors), the
//! dynamics of the orbit frame and the navigation noise. A flight as planned has none of them.

use nalgebra::{Matrix3, Vector3};

use crate::sim::model::Spacecraft;
use crate::sim::orbit::{Environment, Hold, Orbit};

/// The motion of each spacecraft when no thrust acts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Dynamics {
    /// The papers' free space: r'' = T / M.
    Free,
    /// Clohessy-Wiltshire (Hill) motion relative to a circular reference orbit of mean motion n
    /// (rad/s). The scene's x, y and z are the radial, along-track and cross-track axes.
    Hill { mean_motion: f64 },
    /// Any other reference orbit or hold (an ellipse; inertial axes): the linearised relative
    /// gravity of the environment, which changes with time.
    Orbit(Environment),
}

impl Dynamics {
    /// The dynamics of an environment: Hill's constant-coefficient equations for a circular
    /// orbit held in the orbit frame (what the Monte Carlo's lanes fly), else the environment's.
    pub fn of(environment: &Environment) -> Self {
        match (environment.orbit, environment.hold) {
            _ if environment.is_free() => Dynamics::Free,
            (Some(Orbit::Circular { mean_motion }), Hold::Lvlh) => Dynamics::Hill { mean_motion },
            _ => Dynamics::Orbit(*environment),
        }
    }

    /// The acceleration that the dynamics add to T / M at relative position r and velocity v
    /// at time `t` (CW: x'' = 3 n^2 x + 2 n y', y'' = -2 n x', z'' = -n^2 z).
    #[inline(always)]
    pub fn acceleration(self, t: f64, r: &Vector3<f64>, v: &Vector3<f64>) -> Option<Vector3<f64>> {
        match self {
            Dynamics::Free => None,
            Dynamics::Orbit(environment) => Some(environment.natural_acceleration(t, r, v)),
            Dynamics::Hill { mean_motion: n } => {
                let n2 = n * n;
                Some(Vector3::new(
                    3.0 * n2 * r.x + 2.0 * n * v.y,
                    -2.0 * n * v.x,
                    -n2 * r.z,
                ))
            }
        }
    }
}

/// What one spacecraft really is, against what the plan and the controller assume.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Truth {
    /// True mass (kg); the controller divides by the planned one. With a dry mass, the true dry
    /// mass: the true mass is then `mass + fuel`.
    pub mass: f64,
    /// Whether `mass` is a dry mass (the spacecraft's mass falls as its fuel burns).
    pub dry: bool,
    /// Factor on the magnitude of the thrust delivered (after saturation at tau_l).
    pub thrust_scale: f64,
    /// Fixed rotation of the delivered thrust against the commanded one (None: aligned).
    pub misalignment: Option<Matrix3<f64>>,
    /// Factor on gamma * burn_rate.
    pub burn_rate: f64,
}

impl Truth {
    /// The spacecraft exactly as planned.
    pub fn exact(sc: &Spacecraft) -> Self {
        Truth {
            mass: sc.dry_mass.unwrap_or(sc.mass),
            dry: sc.dry_mass.is_some(),
            thrust_scale: 1.0,
            misalignment: None,
            burn_rate: 1.0,
        }
    }

    /// The true mass with `fuel` kg in the tank.
    #[inline(always)]
    pub fn mass_with(&self, fuel: f64) -> f64 {
        if self.dry {
            self.mass + fuel.max(0.0)
        } else {
            self.mass
        }
    }

    /// The thrust delivered for the commanded `u`.
    #[inline(always)]
    pub(super) fn delivered(&self, u: Vector3<f64>) -> Vector3<f64> {
        let u = u * self.thrust_scale;
        match &self.misalignment {
            Some(m) => m * u,
            None => u,
        }
    }
}

/// Navigation noise on the measured state, one draw per spacecraft and RK4 step.
pub trait NoiseSource {
    /// Position and velocity noise of one spacecraft for the next step.
    fn draw(&mut self) -> (Vector3<f64>, Vector3<f64>);
}

/// How a flight differs from the plan: per-spacecraft truth (None: exactly as planned), the
/// dynamics, and whether to keep samples (a Monte Carlo run needs none).
#[derive(Clone, Copy)]
pub struct Hooks<'a> {
    pub truth: Option<&'a [Truth]>,
    /// Per spacecraft, the true directions of its thrusters (body frame), each turned by its own
    /// misalignment; None: as built.
    pub thrusters: Option<&'a [Vec<Vector3<f64>>]>,
    pub dynamics: Dynamics,
    pub record_samples: bool,
}

impl Hooks<'_> {
    /// Today's `pivot simulate`: as planned, free space, samples kept.
    pub const NONE: Hooks<'static> = Hooks {
        truth: None,
        thrusters: None,
        dynamics: Dynamics::Free,
        record_samples: true,
    };
}

/// No navigation noise.
pub struct NoNoise;

impl NoiseSource for NoNoise {
    fn draw(&mut self) -> (Vector3<f64>, Vector3<f64>) {
        (Vector3::zeros(), Vector3::zeros())
    }
}
