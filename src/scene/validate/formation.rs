//! Checks of the formation as a whole: no two spacecraft at one position, a size that its distance
//! from the origin leaves digits for, and rotations that move at least one spacecraft.

use nalgebra::Vector3;

use super::checks::Validator;
use crate::limits::{COINCIDENT_RELATIVE, FORMATION_SIZE_MIN_M, FORMATION_SIZE_RELATIVE};
use crate::scene::error::SceneError;
use crate::sim::model::{Model, PlanSettings, Rotation, RotationPointChoice, Spacecraft};

impl Validator<'_> {
    /// No two spacecraft at one position.
    pub(crate) fn apart(&self, out: &[Spacecraft]) -> Result<(), SceneError> {
        let Some((i, j)) = coincident(out) else {
            return Ok(());
        };
        let (p, q) = (out[j].position, out[i].position);
        let apart = (p - q).norm();
        let how = if apart == 0.0 {
            "the position".to_string()
        } else {
            format!("{apart:e} m from the position")
        };
        Err(self.err(
            format!("spacecraft[{}] ({}).position", j + 1, out[j].name),
            format!(
                "is {:?}, {how} of spacecraft[{}] ({}); two spacecraft cannot be at one position (allowed: more than {COINCIDENT_RELATIVE:e} of their distance from the origin apart)",
                [p.x, p.y, p.z],
                i + 1,
                out[i].name
            ),
        ))
    }

    /// The formation's size against its distance from the origin (`FORMATION_SIZE_RELATIVE`).
    pub(crate) fn formation_size(&self, sc: &[Spacecraft]) -> Result<(), SceneError> {
        let (mut lo, mut hi) = (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        );
        for s in sc {
            lo = lo.inf(&s.position);
            hi = hi.sup(&s.position);
        }
        let size = (hi - lo).amax();
        let far = lo
            .amax()
            .max(hi.amax())
            .max(lo.abs().amax())
            .max(hi.abs().amax());
        if size >= FORMATION_SIZE_RELATIVE * far && size >= FORMATION_SIZE_MIN_M {
            return Ok(());
        }
        Err(self.err(
            "spacecraft",
            format!(
                "the formation is {size:e} m across at {far:e} m from the origin; allowed: a size of at least {FORMATION_SIZE_MIN_M} m and {FORMATION_SIZE_RELATIVE:e} of its largest coordinate (put the origin nearer the formation)"
            ),
        ))
    }

    /// Rejects a rotation that moves no spacecraft: with the rotation point optimised (or moving), a
    /// formation on one line parallel to the axis; with a fixed point, every spacecraft on the axis
    /// through it. The formation is rigid, so for a sequence the line is turned by the rotations
    /// before each one.
    pub(crate) fn geometry(
        &self,
        sc: &[Spacecraft],
        rotations: &[Rotation],
        plan: &PlanSettings,
    ) -> Result<(), SceneError> {
        let scale = sc.iter().map(|s| s.position.amax()).fold(1.0_f64, f64::max);
        let tol = 1e-9 * scale;
        // The direction (times the farthest distance) of the line through `origin` that holds every
        // spacecraft, if there is one; zero if they are all at `origin`.
        let line = |origin: Vector3<f64>| -> Option<Vector3<f64>> {
            let (n, far) = sc
                .iter()
                .map(|s| {
                    let d = s.position - origin;
                    (d.norm(), d)
                })
                .max_by(|a, b| a.0.total_cmp(&b.0))?;
            if n.is_nan() || n <= tol {
                return Some(Vector3::zeros());
            }
            let u = far / n;
            sc.iter()
                .all(|s| {
                    let d = s.position - origin;
                    (d - u * d.dot(&u)).norm() <= tol
                })
                .then_some(far)
        };
        let fixed = match plan.rotation_point {
            RotationPointChoice::Fixed(p) if plan.model != Model::AccDynamic => Some(p),
            _ => None,
        };
        let Some(far) = line(fixed.unwrap_or(sc[0].position)) else {
            return Ok(());
        };
        let mut turned = nalgebra::Rotation3::identity();
        for (i, r) in rotations.iter().enumerate() {
            if (turned * far).cross(&r.axis).norm() <= tol {
                let after = if i == 0 {
                    ""
                } else {
                    " (as the rotations before it leave the formation)"
                };
                return Err(match fixed {
                    Some(_) => self.err(
                        "plan.rotation_point",
                        format!(
                            "every spacecraft lies on the axis of rotation[{}] through this point{after}: the rotation moves none of them; allowed: a point off the spacecraft's line, or another axis",
                            i + 1
                        ),
                    ),
                    None => self.err(
                        format!("rotation[{}].axis", i + 1),
                        format!(
                            "every spacecraft lies on one line along this axis{after}: the rotation moves none of them; allowed: an axis not parallel to the formation's line"
                        ),
                    ),
                });
            }
            turned = nalgebra::Rotation3::from_axis_angle(&r.axis, r.angle) * turned;
        }
        Ok(())
    }
}

/// Two spacecraft (i < j) closer than `COINCIDENT_RELATIVE` of the larger of their distances
/// from the origin (real distances, so the answer does not depend on where the others are): a
/// sweep along the coordinate of largest spread, O(n log n) unless the formation is degenerate.
fn coincident(sc: &[Spacecraft]) -> Option<(usize, usize)> {
    let (lo, hi) = sc.iter().fold(
        (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        ),
        |(lo, hi), s| (lo.inf(&s.position), hi.sup(&s.position)),
    );
    let spread = hi - lo;
    let k = (0..3)
        .max_by(|&a, &b| spread[a].total_cmp(&spread[b]))
        .unwrap_or(0);
    // The coordinate and the reach beside each index: the sweep reads contiguous entries, and
    // a spacecraft only for a pair within reach. A pair that coincides is within
    // tol (1 + tol) |p_a| of p_a along k.
    let mut order: Vec<(f64, f64, usize)> = sc
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let reach = 2.0 * COINCIDENT_RELATIVE * s.position.norm();
            (s.position[k], reach, i)
        })
        .collect();
    order.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
    let mut found: Option<(usize, usize)> = None;
    for (n, &(at, reach, a)) in order.iter().enumerate() {
        for &(along, _, b) in &order[n + 1..] {
            if along - at > reach {
                break;
            }
            if at_one_position(&sc[a].position, &sc[b].position) {
                let pair = (a.min(b), a.max(b));
                // Report the first pair in file order.
                if found.is_none_or(|f| (pair.1, pair.0) < (f.1, f.0)) {
                    found = Some(pair);
                }
            }
        }
    }
    found
}

/// Whether two positions are one as far as their coordinates can tell (`COINCIDENT_RELATIVE`).
fn at_one_position(a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
    (a - b).norm() <= COINCIDENT_RELATIVE * a.norm().max(b.norm())
}
