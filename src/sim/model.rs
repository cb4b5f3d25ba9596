//! The formation and the maneuver it is asked to make, as the planners see them.

use std::sync::Arc;

use nalgebra::{Unit, Vector3};

use super::orbit::Environment;
use super::thruster_set::ThrusterSet;

/// One spacecraft of the formation at the start of a rotation.
#[derive(Clone, Debug, PartialEq)]
pub struct Spacecraft {
    pub name: String,
    /// r_l(t_0) in the inertial frame C_O (m).
    pub position: Vector3<f64>,
    /// M_l (kg): the mass the rotation is planned with. Time-invariant (JGCD assumption 3) unless
    /// the spacecraft has a `dry_mass`; then it is the wet mass `dry_mass + fuel` at the start.
    pub mass: f64,
    /// tau_l: the smallest maximum thrust available in any direction (N).
    pub max_thrust: f64,
    /// f_l(t_0) (kg).
    pub fuel: f64,
    /// gamma_l: fuel per unit impulse (s/m), eq. 1.
    pub gamma: f64,
    /// Fault input: the real burn rate is `burn_rate * gamma` (ACC case d). The open-loop planners
    /// do not know it; the dynamic point and every simulation do.
    pub burn_rate: f64,
    /// The mass without fuel (kg): with it the mass is `dry_mass + fuel` and falls as fuel burns
    /// (JGCD assumption 3 relaxed); None keeps the constant `mass`.
    pub dry_mass: Option<f64>,
    /// Thrusters fixed in the body (JGCD assumption 2 relaxed): the force is split among them
    /// and `max_thrust` is not used. None: thrust in any direction up to `max_thrust`.
    pub thrusters: Option<Arc<ThrusterSet>>,
}

impl Spacecraft {
    /// The mass with `fuel` kg in the tank: `dry_mass + fuel`, or the constant mass.
    #[inline(always)]
    pub fn mass_with(&self, fuel: f64) -> f64 {
        match self.dry_mass {
            None => self.mass,
            Some(dry) => dry + fuel.max(0.0),
        }
    }

    /// The fuel burnt by a flight whose constant-mass fuel is `u` (kg, planned with the mass
    /// `self.mass`), starting with `fuel` in the tank. The acceleration profile is the plan's, so
    /// the thrust falls with the mass: dm/dt = -gamma m |a| gives the rocket equation
    /// `f = m_s (1 - exp(-u / M))`, with `m_s = dry_mass + fuel` (= M on the first rotation).
    /// Without a dry mass it is `u`.
    ///
    /// ```
    /// # use pivot::sim::model::Spacecraft;
    /// # use nalgebra::Vector3;
    /// let sc = Spacecraft { name: "SC1".into(), position: Vector3::zeros(), mass: 100.0,
    ///     max_thrust: 0.1, fuel: 30.0, gamma: 1e-3, burn_rate: 1.0, dry_mass: Some(70.0),
    ///     thrusters: None };
    /// let burnt = sc.burnt(1.0, 30.0);
    /// assert!((burnt - 100.0 * (1.0 - (-0.01f64).exp())).abs() < 1e-14);
    /// assert!((sc.constant_mass_fuel(burnt, 30.0) - 1.0).abs() < 1e-12);
    /// ```
    #[inline]
    pub fn burnt(&self, u: f64, fuel: f64) -> f64 {
        match self.dry_mass {
            None => u,
            Some(_) => -self.mass_with(fuel) * (-u / self.mass).exp_m1(),
        }
    }

    /// The inverse of [`Spacecraft::burnt`]: the constant-mass fuel of a flight that burnt
    /// `burnt` kg starting with `fuel` in the tank.
    #[inline]
    pub fn constant_mass_fuel(&self, burnt: f64, fuel: f64) -> f64 {
        match self.dry_mass {
            None => burnt,
            Some(_) => -self.mass * (-burnt / self.mass_with(fuel)).ln_1p(),
        }
    }

    /// Sets the fuel in the tank; with a dry mass the planning mass becomes the wet mass.
    pub fn refuel(&mut self, fuel: f64) {
        self.fuel = fuel;
        if let Some(dry) = self.dry_mass {
            self.mass = dry + fuel.max(0.0);
        }
    }

    /// M_l / tau_l (s^2/m): the weight of the distance in eq. 5.
    pub fn inverse_acceleration(&self) -> f64 {
        self.mass / self.max_thrust
    }
}

/// The formation's spacecraft, held once and shared: a scene and every plan made from it read
/// the same list (a million spacecraft are ~120 MB; a copy per holder would double the peak).
/// It reads like a slice; writing through it copies the list only while another holder shares it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Fleet(Arc<Vec<Spacecraft>>);

impl Fleet {
    /// Whether `self` and `other` are one list in memory (not a copy).
    pub fn shares(&self, other: &Fleet) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

impl std::ops::Deref for Fleet {
    type Target = [Spacecraft];
    fn deref(&self) -> &[Spacecraft] {
        &self.0
    }
}

impl std::ops::DerefMut for Fleet {
    fn deref_mut(&mut self) -> &mut [Spacecraft] {
        Arc::make_mut(&mut self.0).as_mut_slice()
    }
}

impl From<Vec<Spacecraft>> for Fleet {
    /// Takes the list as it is (no copy: a scene's list becomes the fleet).
    fn from(v: Vec<Spacecraft>) -> Self {
        Fleet(Arc::new(v))
    }
}

impl From<&[Spacecraft]> for Fleet {
    fn from(v: &[Spacecraft]) -> Self {
        Fleet(Arc::new(v.to_vec()))
    }
}

impl FromIterator<Spacecraft> for Fleet {
    fn from_iter<I: IntoIterator<Item = Spacecraft>>(iter: I) -> Self {
        Fleet(Arc::new(iter.into_iter().collect()))
    }
}

impl<'a> IntoIterator for &'a Fleet {
    type Item = &'a Spacecraft;
    type IntoIter = std::slice::Iter<'a, Spacecraft>;
    fn into_iter(self) -> Self::IntoIter {
        self.0.iter()
    }
}

impl<'a> IntoIterator for &'a mut Fleet {
    type Item = &'a mut Spacecraft;
    type IntoIter = std::slice::IterMut<'a, Spacecraft>;
    fn into_iter(self) -> Self::IntoIter {
        Arc::make_mut(&mut self.0).iter_mut()
    }
}

impl PartialEq<Vec<Spacecraft>> for Fleet {
    fn eq(&self, other: &Vec<Spacecraft>) -> bool {
        self[..] == other[..]
    }
}

/// A rotation of the whole formation through `angle` about the unit vector `axis`, in `duration`.
#[derive(Clone, Debug, PartialEq)]
pub struct Rotation {
    /// z, in inertial coordinates (the frame C_R is C_O translated to r_R).
    pub axis: Unit<Vector3<f64>>,
    /// phi-hat (rad), in (0, 2 pi].
    pub angle: f64,
    /// t_f (s). For the ACC fixed point it is an output of the fuel/time trade-off instead.
    pub duration: f64,
}

/// Why a quaternion or axis cannot describe a rotation.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RotationError {
    #[error(
        "the quaternion has norm {0}; a unit quaternion (x, y, z, w) with norm 1 (within 1e-9) is required"
    )]
    NotUnit(f64),
    #[error("the quaternion is the identity (angle 0): it asks for no rotation")]
    Identity,
    #[error("the axis has zero length; give a non-zero vector")]
    ZeroAxis,
    #[error("angle must be finite and in (0, 360] degrees, got {0}")]
    BadAngle(f64),
}

impl Rotation {
    /// From q = (z sin(phi/2), cos(phi/2)), vector part first (JGCD, Definitions). The inverse
    /// formulas phi = 2 atan2(|v|, w), z = v/|v| give phi in (0, 2 pi]: a quaternion with w < 0 asks
    /// for the long way round, as written. A non-unit quaternion is an input error, not normalised.
    pub fn from_quaternion(q: [f64; 4], duration: f64) -> Result<Self, RotationError> {
        let norm = q.iter().map(|c| c * c).sum::<f64>().sqrt();
        if !norm.is_finite() || (norm - 1.0).abs() > 1e-9 {
            return Err(RotationError::NotUnit(norm));
        }
        let v = Vector3::new(q[0], q[1], q[2]);
        let s = v.norm();
        if s < 1e-12 {
            return Err(RotationError::Identity);
        }
        let angle = 2.0 * s.atan2(q[3]);
        Ok(Rotation {
            axis: Unit::new_normalize(v),
            angle,
            duration,
        })
    }

    /// From an axis (any non-zero length) and an angle in degrees.
    pub fn from_axis_angle(
        axis: Vector3<f64>,
        angle_deg: f64,
        duration: f64,
    ) -> Result<Self, RotationError> {
        let n = axis.norm();
        if !(n.is_finite() && n > 1e-12) {
            return Err(RotationError::ZeroAxis);
        }
        if !(angle_deg.is_finite() && angle_deg > 0.0 && angle_deg <= 360.0) {
            return Err(RotationError::BadAngle(angle_deg));
        }
        Ok(Rotation {
            axis: Unit::new_normalize(axis),
            angle: angle_deg.to_radians(),
            duration,
        })
    }

    /// The quaternion (x, y, z, w) of this rotation.
    pub fn quaternion(&self) -> [f64; 4] {
        let (s, c) = (self.angle / 2.0).sin_cos();
        [self.axis.x * s, self.axis.y * s, self.axis.z * s, c]
    }
}

/// Why a word is not one of a named choice's spellings.
pub(crate) use super::named::named_choice;
pub use super::named::{Named, UnknownName, quoted};

/// Which paper's planner places the rotation point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Model {
    /// JGCD: 3-D, fixed point, bang-off-bang bounded by the centripetal + transverse thrust.
    Jgcd,
    /// ACC section 3: planar fixed point with the fuel/time trade-off lambda.
    AccFixed,
    /// ACC section 4: the rotation point moves towards the centre of unavailable fuel mass.
    AccDynamic,
}

named_choice!(Model {
    Jgcd => "jgcd",
    AccFixed => "acc-fixed",
    AccDynamic => "acc-dynamic",
});

/// Where each retarget's rotation point goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Strategy {
    /// The formation's centroid (unweighted mean of the positions): the naive baseline.
    Centroid,
    /// The optimal point of J with mu = 0 (JGCD eq. 2 without its equalising term).
    MinFuel,
    /// The optimal point of J with the scene's mu and cost (JGCD eq. 2 or 3).
    Equalised,
    /// The ACC moving point: not available in a campaign (refused, docs/campaigns.md).
    Dynamic,
}

named_choice!(Strategy {
    Centroid => "centroid",
    MinFuel => "min-fuel",
    Equalised => "equalised",
    Dynamic => "dynamic",
});

/// The fuel-equalising term of the cost.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cost {
    /// JGCD eq. 2: negative entropy of the final fuel distribution.
    Entropy,
    /// JGCD eq. 3: sum of squared pairwise differences of the final fuel.
    Pairwise,
}

named_choice!(Cost {
    Entropy => "entropy",
    Pairwise => "pairwise",
});

/// How the optimal rotation point is searched.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Search {
    /// Global when it is cheap (N <= `GLOBAL_AUTO_MAX_SPACECRAFT`), local otherwise.
    Auto,
    /// Nelder-Mead from the centre of inverse fuel mass (eq. 17), with restarts.
    Local,
    /// A coarse scan of the plane, then Nelder-Mead from the best cells and from eq. 17.
    Global,
}

named_choice!(Search {
    Auto => "auto",
    Local => "local",
    Global => "global",
});

/// How an ACC fixed point's t_f is chosen (the scene's `plan.final_time`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FinalTime {
    /// t_f from the trade-off J2 = F + lambda t_f (ACC eqs. 9-10).
    TradeOff,
    /// t_f is the rotation's duration (ACC eq. 7).
    Duration,
}

named_choice!(FinalTime {
    TradeOff => "trade-off",
    Duration => "duration",
});

/// Where the rotation point goes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RotationPointChoice {
    Optimal,
    Fixed(Vector3<f64>),
}

/// Everything the planners need besides the formation and the rotations.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanSettings {
    pub model: Model,
    /// Weight mu of the equalising term (eq. 2 / eq. 3).
    pub mu: f64,
    pub cost: Cost,
    pub rotation_point: RotationPointChoice,
    pub search: Search,
    /// lambda of ACC J2 = F + lambda t_f (kg/s).
    pub lambda: f64,
    /// Gains of the dynamic rotation point a_R = k_p (r_uf - r_R) - k_d v_R (1/s^2, 1/s);
    /// None: chosen from t_f so that the point settles within the maneuver.
    pub point_kp: Option<f64>,
    pub point_kd: Option<f64>,
    /// The dynamics the plan flies in (`[environment]`; free space by default).
    pub environment: Environment,
}

impl Default for PlanSettings {
    fn default() -> Self {
        PlanSettings {
            model: Model::Jgcd,
            mu: 0.0,
            cost: Cost::Entropy,
            rotation_point: RotationPointChoice::Optimal,
            search: Search::Auto,
            lambda: 1.0,
            point_kp: None,
            point_kd: None,
            environment: Environment::FREE,
        }
    }
}
