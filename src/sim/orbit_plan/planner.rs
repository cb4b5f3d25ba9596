//! The rotation point in orbit and what the plan reports of the orbit: J minimised with the
//! orbit's fuel from the free-space optimum, the holding before and after, and the
//! free-space point flown in orbit.

use nalgebra::{Rotation3, Vector3};

use crate::sim::cost::{PlanarFormation, cost_of_burn};
use crate::sim::engine::FuelNorm;
use crate::sim::model::{Cost, Model, PlanSettings, Rotation, Spacecraft};
use crate::sim::optimise::{Minimum, POLISH_COARSENING, nelder_mead_coarse, nelder_mead_restarted};
use crate::sim::planned::{InOrbit, PlanError, RotationPlan, RotationStart};

use super::boundary::{Boundary, Reached};
use super::holding::{DAY, Held};
use super::rotation::OrbitRotation;
use super::timing::{Near, TimingError};

/// J is minimised to this part of the formation's size (5 um for Table 1: J's own resolution
/// in orbit, its round-off and the quadrature's, is coarser).
const POINT_TOLERANCE: f64 = 1e-8;

/// The first simplex's size, as a part of the formation's size.
const FIRST_STEP: f64 = 0.1;

/// The simplex that finishes a later start from its coarse look, as a part of the formation's
/// size (smaller ones stall sooner on the boundary t_f = t_f,min: GEO's J 1e-8 higher).
const FINISH_STEP: f64 = 0.01;

/// A later start whose coarse look ends within this part of the formation's size of the best
/// point, no lower, has found the same minimum.
const SAME_BASIN: f64 = 1e-3;

/// Minimises J in orbit from `starts` (the free-space optimum first): the environment moves the
/// optimum, but J keeps the free-space shape near it. From each start J is followed down its
/// gradient; where that reaches the boundary t_f = t_f,min (the least peak over c is 1), J's
/// least is searched along the boundary ([`Boundary`]: a simplex pressed against it stalls);
/// else restarted Nelder-Mead finds the least inside. The other starts guard against a J the
/// environment has made multimodal.
pub fn optimise_in_orbit(
    orbit: &OrbitRotation,
    starts: &[[f64; 2]],
    scale: f64,
    cost: Cost,
    mu: f64,
) -> Minimum {
    // Each evaluation starts its pulse fraction from the last one found (the simplex's points
    // are near each other).
    let mut near = Near::default();
    let mut f = |uv: [f64; 2]| orbit.cost(uv, cost, mu, &mut near);
    let mut best: Option<Minimum> = None;
    let mut evaluations = 0;
    let (step, tolerance) = (FIRST_STEP * scale, POINT_TOLERANCE * scale);
    // The least found on the boundary t_f = t_f,min so far.
    let mut on_curve: Option<Minimum> = None;
    for &start in starts {
        // Where J falls to the boundary, its least is searched along it, unless the boundary
        // leads from there down to the least already found on it.
        let boundary = Boundary::new(orbit, (cost, mu), scale);
        let reached = boundary.least_from(&mut f, start, on_curve.as_ref());
        evaluations += boundary.evaluations();
        match reached {
            Reached::Least(m) => {
                if best.as_ref().is_none_or(|b| m.value < b.value) {
                    best = Some(m);
                }
                if on_curve.as_ref().is_none_or(|b| m.value < b.value) {
                    on_curve = Some(m);
                }
                continue;
            }
            Reached::Known => continue,
            Reached::Inside => {}
        }
        // A later start is looked at coarsely first, and finished only where it leads lower
        // than the best so far or somewhere else (another basin, or another stretch of the
        // boundary t_f = t_f,min).
        let (from, first) = match &best {
            None => (start, step),
            Some(b) => {
                let coarse = nelder_mead_coarse(&mut f, start, step, POLISH_COARSENING * tolerance);
                evaluations += coarse.evaluations;
                let apart = (coarse.x[0] - b.x[0]).hypot(coarse.x[1] - b.x[1]);
                if coarse.value >= b.value && apart <= SAME_BASIN * scale {
                    continue;
                }
                (coarse.x, FINISH_STEP * scale)
            }
        };
        let m = nelder_mead_restarted(&mut f, from, first, tolerance);
        evaluations += m.evaluations;
        if best.as_ref().is_none_or(|b| m.value < b.value) {
            best = Some(m);
        }
    }
    Minimum {
        evaluations,
        ..best.expect("at least one start")
    }
}

/// What the plan of a rotation in orbit adds, with the point at `point` (plane coordinates
/// `uv`) and the free-space planner's at `free_uv` (None for a given point); `spacecraft` as at
/// the rotation's start.
pub fn in_orbit(
    orbit: &OrbitRotation,
    spacecraft: &[Spacecraft],
    uv: [f64; 2],
    free_uv: Option<[f64; 2]>,
    (cost, mu): (Cost, f64),
) -> InOrbit {
    let point = orbit.formation.point(uv);
    let axis = orbit.formation.axis;
    let turn = Rotation3::from_axis_angle(&axis, orbit.angle);
    let start: Vec<Vector3<f64>> = spacecraft.iter().map(|s| s.position).collect();
    let end: Vec<Vector3<f64>> = start.iter().map(|p| point + turn * (p - point)).collect();
    let (t0, t1) = (orbit.start_time, orbit.start_time + orbit.duration);
    let before = Held {
        positions: &start,
        angle: 0.0,
        point,
    };
    let after = Held {
        positions: &end,
        angle: orbit.angle,
        point,
    };
    // The free-space point flown in orbit, at constant mass: its fuel and J from one flight.
    let free_flight = free_uv.and_then(|free| {
        let c = orbit.pulse_fraction(free, &mut Near::default())?;
        Some(orbit.constant_mass_fuel(free, &orbit.profile_of(c)))
    });
    InOrbit {
        holding_fuel_per_day_before: orbit.holding_fuel_per_day(&before, t0 - DAY),
        holding_fuel_per_day_after: orbit.holding_fuel_per_day(&after, t1),
        free_space_point: free_uv.map(|free| orbit.formation.point(free)),
        free_space_point_fuel_used: free_flight.as_ref().map(|u| {
            spacecraft
                .iter()
                .zip(u)
                .map(|(s, &u)| s.burnt(u, s.fuel))
                .collect()
        }),
        free_space_point_cost: free_flight
            .map(|u| cost_of_burn(spacecraft, &u, cost, mu))
            .filter(|j| j.is_finite()),
    }
}

/// Each spacecraft's fuel (kg, at constant mass) to hold the formation where `plan` left it
/// for `dwell` seconds after the rotation, in `settings.environment` (zeros in free space);
/// `spacecraft` as at the rotation's start.
pub fn dwell_fuel(
    plan: &RotationPlan,
    spacecraft: &[Spacecraft],
    (settings, norm): (&PlanSettings, FuelNorm),
    dwell: f64,
) -> Vec<f64> {
    let formation = PlanarFormation::new(spacecraft, &plan.rotation.axis);
    let Some(o) = OrbitRotation::of(
        spacecraft,
        &formation,
        settings.environment,
        plan.attitude,
        &plan.rotation,
        plan.start_time,
        norm,
    ) else {
        return vec![0.0; spacecraft.len()];
    };
    let held = Held {
        positions: &plan.end_positions,
        angle: plan.rotation.angle,
        point: plan.rotation_point,
    };
    let end = plan.start_time + plan.profile.duration;
    o.holding_fuel(&held, end, end + dwell)
}

/// The rotation in orbit of `spacecraft` (fuel measured by `norm`), None in free space; an
/// error where the model plans in free space only, or where some spacecraft cannot hold its
/// place at the start at all.
pub fn orbit_rotation<'a>(
    spacecraft: &'a [Spacecraft],
    formation: &'a PlanarFormation,
    rotation: &Rotation,
    (settings, norm): (&PlanSettings, FuelNorm),
    (index, start): (usize, RotationStart),
) -> Result<Option<OrbitRotation<'a>>, PlanError> {
    let environment = settings.environment;
    let Some(o) = OrbitRotation::of(
        spacecraft,
        formation,
        environment,
        start.attitude,
        rotation,
        start.time,
        norm,
    ) else {
        return Ok(None);
    };
    if settings.model != Model::Jgcd {
        return Err(PlanError::FreeSpaceModel {
            model: settings.model,
            dynamics: environment.kind(),
        });
    }
    let positions: Vec<Vector3<f64>> = spacecraft.iter().map(|s| s.position).collect();
    let held = Held {
        positions: &positions,
        angle: 0.0,
        point: formation.origin,
    };
    let window = (start.time, start.time + rotation.duration);
    if let Some(short) = o.holding_shortfall(&held, window.0, window.1) {
        return Err(PlanError::HoldingBeyondThrust {
            rotation: index,
            name: spacecraft[short.spacecraft].name.clone(),
            needed: short.needed,
            available: short.available,
        });
    }
    Ok(Some(o))
}

/// The least t_f,min in orbit near `uv` (infinite where none flies).
pub fn least_tf_min_in_orbit(o: &OrbitRotation, uv: [f64; 2], scale: f64) -> f64 {
    let mut f = |uv: [f64; 2]| match o.timing(uv) {
        Ok(timing) => timing.tf_min,
        Err(TimingError::TooShort { tf_min }) => tf_min,
        Err(TimingError::Never { .. }) => f64::INFINITY,
    };
    nelder_mead_restarted(&mut f, uv, 0.1 * scale, 1e-9 * scale).value
}
