//! One spacecraft's demand on its thrusters in one rotation, and what the timing finds of it.

use nalgebra::{UnitQuaternion, Vector3};

use crate::sim::profile::RootCase;
use crate::sim::thruster_set::{Face, PlaneSection, ThrusterSet};
use crate::sim::thrusters::LpError;

/// One spacecraft's demand in one rotation, in its body frame: `F = alpha P + omega^2 Q`.
#[derive(Clone, Copy, Debug)]
pub struct Demand<'a> {
    pub set: &'a ThrusterSet,
    /// The set's section by the rotation's plane, where the search over the plane made one (the
    /// faces and vertices its forces can meet): the same numbers to round-off, for less work.
    pub section: Option<&'a PlaneSection>,
    /// P = M n x d (N per rad/s^2).
    pub tangential: Vector3<f64>,
    /// Q = -M d (N per (rad/s)^2).
    pub centripetal: Vector3<f64>,
}

impl<'a> Demand<'a> {
    /// The demand of a spacecraft of mass `mass` at in-plane offset `offset` (scene frame) from
    /// the axis `axis`, whose body frame is turned by `attitude` from the scene's.
    pub fn new(
        set: &'a ThrusterSet,
        mass: f64,
        axis: &Vector3<f64>,
        offset: &Vector3<f64>,
        attitude: &UnitQuaternion<f64>,
    ) -> Self {
        let to_body = attitude.inverse();
        Demand {
            set,
            section: None,
            tangential: to_body * (mass * axis.cross(offset)),
            centripetal: to_body * (-mass * offset),
        }
    }

    /// The force (N, body frame) at angular acceleration `alpha` and rate `omega`.
    pub fn force(&self, alpha: f64, omega: f64) -> Vector3<f64> {
        alpha * self.tangential + omega * omega * self.centripetal
    }

    /// The faces that can bound this demand's forces: the section's, or all the set's.
    pub(super) fn faces(&self) -> &'a [Face] {
        self.section.map_or(self.set.faces(), PlaneSection::faces)
    }

    /// The largest `|normal| / support` of [`Demand::faces`] (1/N).
    pub(super) fn reach(&self) -> f64 {
        self.section.map_or(self.set.reach(), PlaneSection::reach)
    }

    /// [`ThrusterSet::least_thrust`] of one of this demand's forces.
    pub(super) fn least_thrust(
        &self,
        force: &Vector3<f64>,
    ) -> Result<(f64, Vector3<f64>), LpError> {
        match self.section {
            Some(section) => section.least_thrust(force),
            None => self.set.least_thrust(force),
        }
    }
}

/// Why no profile flies the rotation.
#[derive(Clone, Debug, PartialEq)]
pub enum ThrustError {
    /// Spacecraft `spacecraft` would have to push towards `direction` (body frame, unit), where
    /// none of its thrusters pushes.
    Blocked {
        spacecraft: usize,
        direction: Vector3<f64>,
    },
    /// The duration is below t_f,min (s) here.
    TooShort { tf_min: f64 },
}

/// The profile's numbers with thrusters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThrustTiming {
    /// The pulse fraction c: the least that keeps every spacecraft's force feasible throughout.
    pub c: f64,
    pub root_case: RootCase,
    /// The least t_f for which a feasible c exists (s).
    pub tf_min: f64,
    /// The least t_f for which c = 1/2 is feasible (s).
    pub tf4: f64,
    /// The spacecraft whose thrusters bound c.
    pub limiting: usize,
}
