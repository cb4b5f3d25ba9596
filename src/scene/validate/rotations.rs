//! `[[rotation]]` and `[random_rotations]`: the sequence of rotations a formation makes.

use rand::{RngExt, SeedableRng};

use super::checks::Validator;
use crate::limits::{DURATION_S, ROTATIONS};
use crate::scene::error::SceneError;
use crate::scene::raw::{RawRandomRotations, RawRotation};
use crate::sim::model::{Model, PlanSettings, Rotation, RotationError};

/// At most this many rotations in a scene ([`ROTATIONS`]).
pub const MAX_ROTATIONS: usize = ROTATIONS.max as usize;

impl Validator<'_> {
    /// The `[[rotation]]` list followed by the `[random_rotations]` table's rotations: at least
    /// one, at most `MAX_ROTATIONS`.
    pub(crate) fn rotations(
        &self,
        raw: &[RawRotation],
        random: Option<&RawRandomRotations>,
        plan: &PlanSettings,
    ) -> Result<Vec<Rotation>, SceneError> {
        let duration_free = plan.model == Model::AccFixed && plan.lambda > 0.0;
        let mut out = Vec::new();
        for (i, r) in raw.iter().enumerate() {
            let at = format!("rotation[{}]", i + 1);
            out.push(self.one_rotation(&at, r, duration_free)?);
        }
        if let Some(r) = random {
            out.extend(self.random_rotations(r)?);
        }
        if out.is_empty() {
            return Err(self.err(
                "rotation",
                "none given; add at least one [[rotation]] or a [random_rotations] table",
            ));
        }
        if out.len() > MAX_ROTATIONS {
            return Err(self.err(
                "rotation",
                format!("{} given; at most {MAX_ROTATIONS}", out.len()),
            ));
        }
        Ok(out)
    }

    /// One `[[rotation]]` table (`at` names it): its duration, then a quaternion or an axis with
    /// an angle.
    fn one_rotation(
        &self,
        at: &str,
        r: &RawRotation,
        duration_free: bool,
    ) -> Result<Rotation, SceneError> {
        let duration = self.rotation_duration(at, r.duration, duration_free)?;
        match (r.quaternion, r.axis, r.angle_deg) {
            (Some(q), None, None) => Rotation::from_quaternion(q, duration).map_err(|e| {
                self.rotation_error(
                    &format!("{at}.quaternion"),
                    e,
                    q.iter().all(|c| c.is_finite()),
                )
            }),
            (None, Some(axis), Some(angle)) => self.axis_angle_rotation(at, axis, angle, duration),
            _ => Err(self.rotation_fields_error(at, r)),
        }
    }

    /// t_f of a rotation; it may be left out only for the fixed point's trade-off J2 = F +
    /// lambda t_f (ACC eqs. 9-10, lambda > 0), where t_f is an output (the 1.0 is a placeholder).
    fn rotation_duration(
        &self,
        at: &str,
        duration: Option<f64>,
        duration_free: bool,
    ) -> Result<f64, SceneError> {
        match duration {
            Some(d) => self.positive_within(&format!("{at}.duration"), d, "s", &DURATION_S),
            None if duration_free => Ok(1.0),
            None => Err(self.err(
                format!("{at}.duration"),
                "is missing; give t_f in seconds (> 0)",
            )),
        }
    }

    /// A rotation from an axis of any non-zero length and an angle in degrees.
    fn axis_angle_rotation(
        &self,
        at: &str,
        axis: [f64; 3],
        angle: f64,
        duration: f64,
    ) -> Result<Rotation, SceneError> {
        let axis = self.finite3(&format!("{at}.axis"), axis, "a direction")?;
        // Any non-zero length: scale first so that neither 1e300 nor 1e-300 over- or
        // underflows the norm.
        let largest = axis.amax();
        let axis = if largest > 0.0 { axis / largest } else { axis };
        Rotation::from_axis_angle(axis, angle, duration).map_err(|e| match e {
            RotationError::ZeroAxis => self.err(format!("{at}.axis"), e.to_string()),
            _ => self.err(format!("{at}.angle_deg"), e.to_string()),
        })
    }

    /// A `[[rotation]]` that gives neither a quaternion alone nor an axis with an angle: the
    /// field that is missing, or the quaternion that is given with axis/angle_deg.
    fn rotation_fields_error(&self, at: &str, r: &RawRotation) -> SceneError {
        match (r.quaternion, r.axis, r.angle_deg) {
            (None, Some(_), None) => self.err(
                format!("{at}.angle_deg"),
                "is missing; an axis needs an angle in degrees, in (0, 360]",
            ),
            (None, None, Some(_)) => self.err(
                format!("{at}.axis"),
                "is missing; an angle needs an axis [x, y, z]",
            ),
            (None, None, None) => self.err(
                at,
                "has no rotation; give quaternion = [x, y, z, w] or axis = [x, y, z] with angle_deg",
            ),
            _ => self.err(
                format!("{at}.quaternion"),
                "cannot be given together with axis/angle_deg; give one or the other",
            ),
        }
    }

    /// The `[random_rotations]` table's rotations.
    fn random_rotations(&self, r: &RawRandomRotations) -> Result<Vec<Rotation>, SceneError> {
        let at = "random_rotations";
        if r.count == 0 || r.count > MAX_ROTATIONS {
            return Err(self.err(
                format!("{at}.count"),
                format!("is {}; it must be in 1..={MAX_ROTATIONS}", r.count),
            ));
        }
        let duration = self.positive(&format!("{at}.duration"), r.duration, "s")?;
        let duration = self.within(&format!("{at}.duration"), duration, &DURATION_S)?;
        let [lo, hi] = r.angle_deg.unwrap_or([10.0, 180.0]);
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi && hi <= 360.0) {
            return Err(self.err(
                format!("{at}.angle_deg"),
                format!(
                    "is [{lo:?}, {hi:?}]; it must be [min, max] with 0 < min <= max <= 360 degrees"
                ),
            ));
        }
        Ok(random_rotations(r.count, r.seed, lo, hi, duration))
    }

    fn rotation_error(&self, field: &str, e: RotationError, finite: bool) -> SceneError {
        if !finite {
            return self.err(field, "every component must be a finite number; a unit quaternion (x, y, z, w) is required");
        }
        let hint = match e {
            RotationError::Identity => {
                "; allowed: a unit quaternion [x, y, z, w] with a non-zero vector part (x, y, z)"
            }
            _ => "",
        };
        self.err(field, format!("{e}{hint}"))
    }
}

/// `count` rotations with axes uniform on the sphere and angles uniform in [lo, hi] degrees, from a
/// seeded ChaCha8 generator: the same seed gives the same sequence on every machine.
pub fn random_rotations(count: usize, seed: u64, lo: f64, hi: f64, duration: f64) -> Vec<Rotation> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|_| {
            let axis = crate::sim::campaign::uniform_direction(&mut rng);
            let angle = lo + (hi - lo) * rng.random::<f64>();
            Rotation::from_axis_angle(axis, angle.max(1e-9), duration)
                .expect("a unit axis and an angle in range")
        })
        .collect()
}
