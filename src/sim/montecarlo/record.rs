//! What one run leaves: its fuel, pointing and tracking errors and dry tanks, as the summary and
//! the per-run CSV read them.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::sim::closed_loop::{FlightEnd, FlightStart};
use crate::sim::plan::ManeuverPlan;

/// What one run left behind (per spacecraft in the plan's order).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    pub run: u64,
    pub fuel_initial: Vec<f64>,
    pub fuel_used: Vec<f64>,
    pub fuel_used_total: f64,
    pub final_attitude_error_deg: f64,
    /// Distance of each spacecraft's final position from the planned one (m).
    pub final_position_error: Vec<f64>,
    /// Largest distance of each spacecraft from its reference at any step (m).
    pub max_tracking_error: Vec<f64>,
    /// When each tank ran dry (s since the start), if it did.
    pub dry_at: Vec<Option<f64>>,
}

impl RunRecord {
    /// The spacecraft with the least fuel left as a fraction of its initial fuel (the first of
    /// equals): the one that limits this run.
    pub fn limiting(&self) -> usize {
        let left = |i: usize| {
            let f0 = self.fuel_initial[i];
            if f0 > 0.0 {
                (f0 - self.fuel_used[i]) / f0
            } else {
                0.0
            }
        };
        (0..self.fuel_used.len()).fold(0, |best, i| if left(i) < left(best) { i } else { best })
    }
}

pub(crate) fn record(
    plan: &ManeuverPlan,
    run: u64,
    start: &FlightStart,
    end: &FlightEnd,
) -> RunRecord {
    let n = plan.spacecraft.len();
    let planned_end: Vec<Vector3<f64>> = match plan.rotations.last() {
        Some(r) => r.end_positions.clone(),
        None => plan.spacecraft.iter().map(|s| s.position).collect(),
    };
    let fuel_used: Vec<f64> = (0..n).map(|i| start.fuel[i] - end.fuel[i]).collect();
    RunRecord {
        run,
        fuel_initial: start.fuel.clone(),
        fuel_used_total: fuel_used.iter().sum(),
        fuel_used,
        final_attitude_error_deg: attitude_error_deg(&planned_end, &end.positions),
        final_position_error: (0..n)
            .map(|i| (end.positions[i] - planned_end[i]).norm())
            .collect(),
        max_tracking_error: end.worst_tracking.clone(),
        dry_at: (0..n)
            .map(|i| end.dry.iter().find(|d| d.spacecraft == i).map(|d| d.t))
            .collect(),
    }
}

/// The angle (degrees) of the best-fit rotation (Kabsch: the SVD of the cross-covariance, with
/// the sign of its determinant fixed so that it is a proper rotation) that takes the planned
/// positions about their centroid onto the actual ones about theirs. Where the planned formation
/// is a line, only the line's direction is defined and the angle is that between the lines.
pub fn attitude_error_deg(planned: &[Vector3<f64>], actual: &[Vector3<f64>]) -> f64 {
    let n = planned.len().max(1) as f64;
    let cp = planned.iter().sum::<Vector3<f64>>() / n;
    let ca = actual.iter().sum::<Vector3<f64>>() / n;
    let mut h = Matrix3::zeros();
    for (p, a) in planned.iter().zip(actual) {
        h += (p - cp) * (a - ca).transpose();
    }
    let svd = h.svd(true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        return 0.0;
    };
    let s = svd.singular_values;
    let (i0, _) = s.argmax();
    let rest = s.iter().enumerate().filter(|&(i, _)| i != i0);
    let second = rest.map(|(_, &x)| x).fold(0.0_f64, f64::max);
    let angle = if second <= 1e-12 * s[i0] {
        let (pu, pv) = (u.column(i0), v_t.row(i0).transpose());
        pu.dot(&pv).clamp(-1.0, 1.0).acos().to_degrees()
    } else {
        let d = (v_t.transpose() * u.transpose()).determinant().signum();
        // The sign fix goes on the smallest singular value's direction.
        let mut fix = Matrix3::identity();
        let (imin, _) = s.argmin();
        fix[(imin, imin)] = d;
        let r = v_t.transpose() * fix * u.transpose();
        // atan2 of sin (from the skew part) and cos (from the trace) keeps small angles exact,
        // where acos of a cosine near 1 would round them to 0.
        let skew = Vector3::new(
            r[(2, 1)] - r[(1, 2)],
            r[(0, 2)] - r[(2, 0)],
            r[(1, 0)] - r[(0, 1)],
        );
        (0.5 * skew.norm())
            .atan2(0.5 * (r.trace() - 1.0))
            .to_degrees()
    };
    if angle.is_finite() { angle } else { 0.0 }
}
