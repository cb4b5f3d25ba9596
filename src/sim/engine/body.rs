//! The body frames the thrusters turn with, and the force they give: turned into the body,
//! brought inside their set, split by the least-fuel allocation and turned back.

use nalgebra::{Matrix3, Unit, UnitQuaternion, Vector3};

use crate::sim::thruster_set::ThrusterSet;

/// The body frames at one instant (to the scene frame), as a rotation and as its matrix.
#[derive(Clone, Copy)]
pub(crate) struct Body {
    pub turn: UnitQuaternion<f64>,
    pub matrix: Matrix3<f64>,
}

impl Body {
    /// The body frames turned by `angle` about `axis` from `attitude` (the rotation's start).
    #[inline(always)]
    pub fn at(axis: &Unit<Vector3<f64>>, angle: f64, attitude: &UnitQuaternion<f64>) -> Self {
        let turn = UnitQuaternion::from_axis_angle(axis, angle) * attitude;
        Body {
            turn,
            matrix: *turn.to_rotation_matrix().matrix(),
        }
    }
}

/// The force `u` (scene frame) as body-fixed thrusters give it: turned into the body frame,
/// brought back inside the set they can give (along its own direction) where it lies outside,
/// split by the least-fuel allocation and turned back. Returns it and the summed thrust. With
/// `truly` (each thruster's true direction) the split is the planned one, and the force what the
/// misaligned thrusters give with it. Kept out of line: inlined, its programme would crowd the
/// step loop of every flight, with thrusters or not.
#[inline(never)]
pub(super) fn through_thrusters(
    set: &ThrusterSet,
    body: &UnitQuaternion<f64>,
    u: Vector3<f64>,
    truly: Option<&[Vector3<f64>]>,
) -> (Vector3<f64>, f64) {
    let f = within_set(set, body, u);
    match truly {
        None => match set.least_thrust(&f) {
            Ok((total, _)) => (body.transform_vector(&f), total),
            Err(_) => (Vector3::zeros(), 0.0),
        },
        Some(directions) => match set.allocate(&f) {
            Ok(a) => given(body, &a.thrusts, directions.iter().copied()),
            Err(_) => (Vector3::zeros(), 0.0),
        },
    }
}

/// The force `u` (scene frame) in the body frame, brought back inside the thrusters' set along
/// its own direction where it lies outside.
pub(super) fn within_set(
    set: &ThrusterSet,
    body: &UnitQuaternion<f64>,
    u: Vector3<f64>,
) -> Vector3<f64> {
    let f = body.inverse_transform_vector(&u);
    let used = set.capability_used(&f);
    if used > 1.0 {
        // Just inside the boundary, so that round-off keeps the programme feasible.
        f * ((1.0 - 1e-12) / used)
    } else {
        f
    }
}

/// The force (scene frame) and summed thrust of `thrusts` along body `directions`.
pub(super) fn given(
    body: &UnitQuaternion<f64>,
    thrusts: &[f64],
    directions: impl IntoIterator<Item = Vector3<f64>>,
) -> (Vector3<f64>, f64) {
    let (force, total) = along(thrusts, directions);
    (body.transform_vector(&force), total)
}

/// The force (body frame) of `thrusts` along `directions`, and their sum.
pub(super) fn along(
    thrusts: &[f64],
    directions: impl IntoIterator<Item = Vector3<f64>>,
) -> (Vector3<f64>, f64) {
    let force = thrusts.iter().zip(directions).map(|(u, d)| d * *u).sum();
    (force, thrusts.iter().sum())
}

/// The least-fuel thrusts of the set for the force `u` (scene frame), brought inside the set;
/// none where the programme fails.
pub(crate) fn allocated(
    set: &ThrusterSet,
    body: &UnitQuaternion<f64>,
    u: Vector3<f64>,
) -> Vec<f64> {
    match set.allocate(&within_set(set, body, u)) {
        Ok(a) => a.thrusts,
        Err(_) => vec![0.0; set.thrusters().len()],
    }
}
