//! `[environment]`: free space, or the reference orbit at the scene's origin (circular or a
//! Keplerian ellipse) and what the formation holds in it, each value checked against `limits`
//! (docs/scenes.md); and the dynamics the Monte Carlo engine flies of it.

use super::checks::Validator;
use crate::limits::{
    EARTH_RADIUS, ECCENTRICITY, MEAN_MOTION, ORBIT_RADIUS, SEMI_MAJOR_AXIS, Span, TRUE_ANOMALY_DEG,
};
use crate::scene::error::SceneError;
use crate::scene::raw::RawEnvironment;
use crate::sim::orbit::{DynamicsKind, Environment, Hold, Orbit, mean_motion_of_radius};

/// Why a field of another dynamics is refused with `kind`, and what `kind` takes instead.
fn given_by(kind: DynamicsKind) -> &'static str {
    match kind {
        DynamicsKind::Free => " (free space has no reference orbit)",
        DynamicsKind::Hill => {
            "; with \"hill\" allowed: mean_motion or orbit_radius (a circular reference orbit)"
        }
        DynamicsKind::Elliptic => {
            "; with \"elliptic\" allowed: semi_major_axis, eccentricity and true_anomaly_deg"
        }
    }
}

impl Validator<'_> {
    /// `[environment]` (free space when the table is absent).
    pub(crate) fn environment(&self, e: Option<RawEnvironment>) -> Result<Environment, SceneError> {
        let e = e.unwrap_or_default();
        let kind = match e.dynamics.as_deref() {
            Some(w) => self.choice("environment.dynamics", w)?,
            None => DynamicsKind::Free,
        };
        // Each orbit field with the dynamics it belongs to, in the table's order.
        let fields = [
            ("mean_motion", e.mean_motion, DynamicsKind::Hill),
            ("orbit_radius", e.orbit_radius, DynamicsKind::Hill),
            ("semi_major_axis", e.semi_major_axis, DynamicsKind::Elliptic),
            ("eccentricity", e.eccentricity, DynamicsKind::Elliptic),
            (
                "true_anomaly_deg",
                e.true_anomaly_deg,
                DynamicsKind::Elliptic,
            ),
        ];
        for (name, value, needs) in fields {
            if value.is_some() && needs != kind {
                return Err(self.err(
                    format!("environment.{name}"),
                    format!("needs dynamics = \"{needs}\"{}", given_by(kind)),
                ));
            }
        }
        let orbit = match kind {
            DynamicsKind::Free => None,
            DynamicsKind::Hill => Some(Orbit::Circular {
                mean_motion: self.mean_motion(&e)?,
            }),
            DynamicsKind::Elliptic => Some(self.ellipse(&e)?),
        };
        let hold = match e.hold.as_deref() {
            Some(w) => self.choice("environment.hold", w)?,
            None => Hold::Lvlh,
        };
        if hold == Hold::Inertial && orbit.is_none() {
            return Err(self.err(
                "environment.hold",
                "is \"inertial\", but free space has no orbit frame to turn against; allowed: \
                 \"lvlh\" (the default) with dynamics = \"free\", \"inertial\" with \"hill\" or \
                 \"elliptic\"",
            ));
        }
        Ok(Environment { orbit, hold })
    }

    /// `"hill"`: n from `mean_motion` or `orbit_radius`.
    fn mean_motion(&self, e: &RawEnvironment) -> Result<f64, SceneError> {
        match (e.mean_motion, e.orbit_radius) {
            (Some(_), Some(_)) => Err(self.err(
                "environment.orbit_radius",
                "give mean_motion or orbit_radius, not both",
            )),
            (Some(n), None) => self.in_span("mean_motion", n, &MEAN_MOTION),
            (None, Some(r)) => Ok(mean_motion_of_radius(self.in_span(
                "orbit_radius",
                r,
                &ORBIT_RADIUS,
            )?)),
            (None, None) => Err(self.err(
                "environment.mean_motion",
                "dynamics = \"hill\" needs mean_motion (rad/s) or orbit_radius (m)",
            )),
        }
    }

    /// `"elliptic"`: a and e (the perigee outside the Earth), the true anomaly at t = 0.
    fn ellipse(&self, e: &RawEnvironment) -> Result<Orbit, SceneError> {
        let needs = |name: &str, what: String| {
            self.err(
                format!("environment.{name}"),
                format!("dynamics = \"elliptic\" needs {name}; allowed: {what}"),
            )
        };
        let a = e
            .semi_major_axis
            .ok_or_else(|| needs("semi_major_axis", SEMI_MAJOR_AXIS.to_string()))?;
        let a = self.in_span("semi_major_axis", a, &SEMI_MAJOR_AXIS)?;
        let ecc = e
            .eccentricity
            .ok_or_else(|| needs("eccentricity", ECCENTRICITY.to_string()))?;
        let ecc = self.in_span("eccentricity", ecc, &ECCENTRICITY)?;
        let perigee = a * (1.0 - ecc);
        if perigee < EARTH_RADIUS {
            let least = (EARTH_RADIUS / (1.0 - ecc)).ceil();
            let allowed = if SEMI_MAJOR_AXIS.contains(least) {
                format!("a semi_major_axis >= {least:.0} m at this eccentricity")
            } else {
                "a lower eccentricity".to_string()
            };
            return Err(self.err(
                "environment.semi_major_axis",
                format!(
                    "is {a:?} m: with eccentricity {ecc:?} the perigee a (1 - e) = {perigee:.0} m \
                     lies inside the Earth (radius {EARTH_RADIUS} m); allowed: {allowed}"
                ),
            ));
        }
        let f0 = match e.true_anomaly_deg {
            Some(f) => self.in_span("true_anomaly_deg", f, &TRUE_ANOMALY_DEG)?,
            None => 0.0,
        };
        Ok(Orbit::Elliptic {
            semi_major_axis: a,
            eccentricity: ecc,
            true_anomaly: f0.to_radians(),
        })
    }

    /// `environment.NAME = value` inside `span`.
    fn in_span(&self, name: &str, value: f64, span: &Span) -> Result<f64, SceneError> {
        span.check(value).map_err(|r| {
            self.err(
                format!("environment.{name}"),
                format!("is {value:?}; allowed: {r}"),
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(lines: &str) -> Result<Environment, SceneError> {
        let raw: RawEnvironment = toml::from_str(lines).expect("toml");
        Validator { file: "e.toml" }.environment(Some(raw))
    }

    #[test]
    fn no_table_is_free_space_held_in_the_orbit_frame() {
        let v = Validator { file: "e.toml" };
        assert_eq!(v.environment(None), Ok(Environment::FREE));
        assert_eq!(
            env("dynamics = \"free\"\nhold = \"lvlh\""),
            Ok(Environment::FREE)
        );
    }

    #[test]
    fn hill_takes_the_mean_motion_or_the_radius() {
        let n = env("dynamics = \"hill\"\nmean_motion = 7.2921e-5").unwrap();
        assert_eq!(
            n.orbit,
            Some(Orbit::Circular {
                mean_motion: 7.2921e-5
            })
        );
        assert_eq!(n.hold, Hold::Lvlh);
        let r = env("dynamics = \"hill\"\norbit_radius = 42164000.0\nhold = \"inertial\"").unwrap();
        assert_eq!(
            r.orbit,
            Some(Orbit::Circular {
                mean_motion: mean_motion_of_radius(42_164_000.0)
            })
        );
        assert_eq!(r.hold, Hold::Inertial);
    }

    #[test]
    fn an_ellipse_keeps_its_numbers_and_the_anomaly_in_radians() {
        let e = env(
            "dynamics = \"elliptic\"\nsemi_major_axis = 6.78e7\neccentricity = 0.81\n\
             true_anomaly_deg = 180.0\nhold = \"inertial\"",
        )
        .unwrap();
        assert_eq!(
            e.orbit,
            Some(Orbit::Elliptic {
                semi_major_axis: 6.78e7,
                eccentricity: 0.81,
                true_anomaly: std::f64::consts::PI,
            })
        );
        assert_eq!(e.hold, Hold::Inertial);
        let at_perigee = env("dynamics = \"elliptic\"\nsemi_major_axis = 7e6\neccentricity = 0");
        assert!(matches!(
            at_perigee.unwrap().orbit,
            Some(Orbit::Elliptic { true_anomaly, .. }) if true_anomaly == 0.0
        ));
    }
}
