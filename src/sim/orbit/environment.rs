//! The environment a plan flies in: free space, or the linearised relative motion about a
//! reference orbit, in the frame the formation holds (the orbit frame, or inertial axes).

use nalgebra::{Rotation3, Vector3};

use super::reference::{FrameRates, Orbit, Reference};
use crate::sim::named::{UnknownName, named_choice};

/// What the formation keeps between and around maneuvers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Hold {
    /// Its shape and attitude in the orbit frame (x radial, y along-track, z normal).
    #[default]
    Lvlh,
    /// Its attitude in inertial space (an interferometer on an inertial target): in the orbit
    /// frame it turns about z at minus the frame's rate.
    Inertial,
}

named_choice!(Hold {
    Lvlh => "lvlh",
    Inertial => "inertial",
});

/// The words of `[environment] dynamics`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DynamicsKind {
    Free,
    Hill,
    Elliptic,
}

named_choice!(DynamicsKind {
    Free => "free",
    Hill => "hill",
    Elliptic => "elliptic",
});

/// Free space, or a reference orbit and what the formation holds in it.
///
/// The plan frame is the frame the formation's motion is planned in: the orbit frame for
/// [`Hold::Lvlh`]; for [`Hold::Inertial`] the non-rotating axes that coincide with the orbit
/// frame at t = 0 (the scene's coordinates at t = 0 are the same in both).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Environment {
    /// None: free space.
    pub orbit: Option<Orbit>,
    pub hold: Hold,
}

impl Environment {
    /// The papers' free space.
    pub const FREE: Environment = Environment {
        orbit: None,
        hold: Hold::Lvlh,
    };

    /// Whether nothing acts besides the thrust: free space, or a circular orbit with n = 0
    /// (the plans are then the free-space closed forms exactly).
    pub fn is_free(&self) -> bool {
        match self.orbit {
            None => true,
            Some(Orbit::Circular { mean_motion }) => mean_motion == 0.0,
            Some(Orbit::Elliptic { .. }) => false,
        }
    }

    /// The word of `dynamics`.
    pub fn kind(&self) -> DynamicsKind {
        match self.orbit {
            None => DynamicsKind::Free,
            Some(Orbit::Circular { .. }) => DynamicsKind::Hill,
            Some(Orbit::Elliptic { .. }) => DynamicsKind::Elliptic,
        }
    }

    /// The largest rate (rad/s) at which the orbit frame turns: n for a circle, the rate at
    /// perigee n (1 + e)^2 / (1 - e^2)^1.5 for an ellipse, 0 in free space.
    pub fn largest_rate(&self) -> f64 {
        match self.orbit {
            None => 0.0,
            Some(Orbit::Circular { mean_motion }) => mean_motion,
            Some(
                o @ Orbit::Elliptic {
                    eccentricity: e, ..
                },
            ) => o.mean_motion() * (1.0 + e) * (1.0 + e) / (1.0 - e * e).powf(1.5),
        }
    }

    /// The orbit frame's rates at time `t` (s; all zero in free space).
    pub fn rates_at(&self, t: f64) -> FrameRates {
        match self.orbit {
            Some(orbit) => orbit.rates_at(t),
            None => FrameRates {
                angle: 0.0,
                rate: 0.0,
                rate_dot: 0.0,
                tidal: 0.0,
                radius: f64::INFINITY,
            },
        }
    }

    /// The relative gravity (m/s^2) at plan-frame position `r` and velocity `v` at time `t`,
    /// linearised about the reference ([`Gravity::acceleration`]; zero in free space).
    #[inline]
    pub fn natural_acceleration(&self, t: f64, r: &Vector3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
        self.gravity_at(t)
            .map_or_else(Vector3::zeros, |g| g.acceleration(r, v))
    }

    /// The linear relative gravity at time `t` (None in free space): the reference's state
    /// solved once for every spacecraft at that time.
    #[inline]
    pub fn gravity_at(&self, t: f64) -> Option<Gravity> {
        self.gravitation().gravity_at(t)
    }

    /// The environment ready to give its relative gravity at many times.
    pub fn gravitation(&self) -> Gravitation {
        Gravitation {
            reference: self.orbit.map(|o| o.reference()),
            hold: self.hold,
        }
    }

    /// The turn from the plan frame to the orbit frame at time `t`: the identity for
    /// [`Hold::Lvlh`], the frame's angle backwards about z for [`Hold::Inertial`].
    pub fn to_orbit_frame(&self, t: f64) -> Rotation3<f64> {
        match (self.hold, self.orbit) {
            (Hold::Inertial, Some(orbit)) => {
                Rotation3::from_axis_angle(&Vector3::z_axis(), -orbit.rates_at(t).angle)
            }
            _ => Rotation3::identity(),
        }
    }
}

/// An environment with its reference orbit's start solved once ([`Orbit::reference`]): what
/// the planner asks for at thousands of instants.
#[derive(Clone, Copy, Debug)]
pub struct Gravitation {
    reference: Option<Reference>,
    hold: Hold,
}

impl Gravitation {
    /// The linear relative gravity at time `t` (None in free space), as
    /// [`Environment::gravity_at`] gives it.
    #[inline]
    pub fn gravity_at(&self, t: f64) -> Option<Gravity> {
        Some(self.gravity_of(self.reference?.rates_at(t)))
    }

    /// The reference orbit, None in free space.
    pub fn reference(&self) -> Option<&Reference> {
        self.reference.as_ref()
    }

    /// Whether the relative gravity is the same at every time: a circle held in its own frame
    /// (Clohessy-Wiltshire's constant coefficients).
    pub fn is_steady(&self) -> bool {
        self.hold == Hold::Lvlh && self.reference.is_some_and(|r| r.is_circular())
    }

    /// The linear relative gravity where the orbit frame moves at `rates`.
    #[inline]
    pub fn gravity_of(&self, rates: FrameRates) -> Gravity {
        let (sin, cos) = match self.hold {
            Hold::Inertial => rates.angle.sin_cos(),
            Hold::Lvlh => (0.0, 0.0),
        };
        self.gravity_turned(rates, (cos, sin))
    }

    /// [`Gravitation::gravity_of`] given the cosine and sine of the frame's angle (where they
    /// are known already: the anomaly's series gives them without a sine and cosine).
    #[inline]
    pub fn gravity_turned(&self, rates: FrameRates, (cos, sin): (f64, f64)) -> Gravity {
        let radial = match self.hold {
            Hold::Inertial => Vector3::new(cos, sin, 0.0),
            Hold::Lvlh => Vector3::zeros(),
        };
        Gravity {
            hold: self.hold,
            radial,
            rates,
        }
    }
}

/// The relative gravity at one time, in the plan frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gravity {
    hold: Hold,
    rates: FrameRates,
    /// The reference's radial direction in inertial axes (zero where the hold does not use it).
    radial: Vector3<f64>,
}

impl Gravity {
    /// The acceleration (m/s^2) at plan-frame position `r` and velocity `v`.
    ///
    /// In the orbit frame (Tschauner-Hempel in time; Clohessy-Wiltshire where f' = n, f'' = 0,
    /// mu / r^3 = n^2):
    /// `x'' = 2 f' y' + f'' y + (f'^2 + 2 k) x`, `y'' = -2 f' x' - f'' x + (f'^2 - k) y`,
    /// `z'' = -k z`, k = mu / r^3. In inertial axes only the gravity gradient is left:
    /// `k (3 (e . r) e - r)`, e the reference's radial direction.
    #[inline]
    pub fn acceleration(&self, r: &Vector3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
        let FrameRates {
            rate: w,
            rate_dot: wd,
            tidal: k,
            ..
        } = self.rates;
        match self.hold {
            // A frame turning uniformly (a circle, or an ellipse of e = 0): the constant
            // coefficients of Clohessy-Wiltshire, in the engine's Hill dynamics' own arithmetic.
            Hold::Lvlh if wd == 0.0 && k == w * w => {
                Vector3::new(3.0 * k * r.x + 2.0 * w * v.y, -2.0 * w * v.x, -k * r.z)
            }
            Hold::Lvlh => Vector3::new(
                2.0 * w * v.y + wd * r.y + (w * w + 2.0 * k) * r.x,
                -2.0 * w * v.x - wd * r.x + (w * w - k) * r.y,
                -k * r.z,
            ),
            Hold::Inertial => {
                let e = &self.radial;
                k * (3.0 * e.dot(r) * e - r)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_orbit_frame_gives_clohessy_wiltshire_for_a_circle() {
        let n = 7.2921e-5;
        let env = Environment {
            orbit: Some(Orbit::Circular { mean_motion: n }),
            hold: Hold::Lvlh,
        };
        let (r, v) = (
            Vector3::new(110.0, -40.0, 25.0),
            Vector3::new(1e-3, 2e-3, -3e-3),
        );
        let a = env.natural_acceleration(5.0, &r, &v);
        let cw = Vector3::new(
            3.0 * n * n * r.x + 2.0 * n * v.y,
            -2.0 * n * v.x,
            -n * n * r.z,
        );
        assert!((a - cw).norm() < 1e-15 * cw.norm(), "{a} against {cw}");
    }

    #[test]
    fn inertial_axes_and_the_orbit_frame_agree_on_the_force_of_a_spacecraft_at_rest_inertially() {
        // A point fixed in inertial axes moves in the orbit frame at -f' about z; the force per
        // mass that holds it there is the same vector seen from either frame.
        let orbit = Orbit::Elliptic {
            semi_major_axis: 6.78e7,
            eccentricity: 0.81,
            true_anomaly: 2.5,
        };
        let lvlh = Environment {
            orbit: Some(orbit),
            hold: Hold::Lvlh,
        };
        let inertial = Environment {
            orbit: Some(orbit),
            hold: Hold::Inertial,
        };
        let p = Vector3::new(150.0, -75.0, 40.0);
        for t in [0.0, 3000.0, 20000.0] {
            let rates = orbit.rates_at(t);
            let turn = inertial.to_orbit_frame(t);
            let z = Vector3::z();
            // In the orbit frame: r = B p, v = -f' z x r, a = -f'' z x r + f'^2 (z x (z x r)).
            let r = turn * p;
            let v = -rates.rate * z.cross(&r);
            let a = -rates.rate_dot * z.cross(&r) + rates.rate * rates.rate * z.cross(&z.cross(&r));
            let thrust_lvlh = a - lvlh.natural_acceleration(t, &r, &v);
            let thrust_inertial = turn * (-inertial.natural_acceleration(t, &p, &Vector3::zeros()));
            assert!(
                (thrust_lvlh - thrust_inertial).norm() < 1e-12 * thrust_lvlh.norm(),
                "t {t}: {thrust_lvlh} against {thrust_inertial}"
            );
        }
    }
}
