//! `[plan]`: the model, the cost, the rotation point and the gains of the planner.

use super::checks::Validator;
use crate::limits::{GAIN_KD, GAIN_KP, LAMBDA, MU};
use crate::scene::error::SceneError;
use crate::scene::raw::{RawPlan, RawPoint};
use crate::sim::model::{FinalTime, Model, PlanSettings, RotationPointChoice};

impl Validator<'_> {
    pub(crate) fn plan(&self, raw: RawPlan) -> Result<PlanSettings, SceneError> {
        let mut p = PlanSettings::default();
        if let Some(m) = raw.model.as_deref() {
            p.model = self.choice("plan.model", m)?;
        }
        if let Some(mu) = raw.mu {
            p.mu = self.non_negative("plan.mu", mu, "weight of the equalising term")?;
            p.mu = self.within("plan.mu", p.mu, &MU)?;
        }
        if let Some(c) = raw.cost.as_deref() {
            p.cost = self.choice("plan.cost", c)?;
        }
        if let Some(s) = raw.search.as_deref() {
            p.search = self.choice("plan.search", s)?;
        }
        if let Some(point) = raw.rotation_point {
            p.rotation_point = self.rotation_point(point)?;
        }
        p.lambda = self.lambda(p.model, raw.final_time.as_deref(), raw.lambda)?;
        self.point_gains(p.model, raw.point_kp, raw.point_kd)?;
        p.point_kp = raw.point_kp;
        p.point_kd = raw.point_kd;
        Ok(p)
    }

    /// `plan.rotation_point`: "optimal" or a point.
    fn rotation_point(&self, raw: RawPoint) -> Result<RotationPointChoice, SceneError> {
        match raw {
            RawPoint::Word(w) if w == "optimal" => Ok(RotationPointChoice::Optimal),
            RawPoint::Word(w) => Err(self.err(
                "plan.rotation_point",
                format!("is \"{w}\"; allowed: \"optimal\" or a point [x, y, z] in metres"),
            )),
            RawPoint::Point(x) => {
                let p = self.finite3("plan.rotation_point", x, "m")?;
                Ok(RotationPointChoice::Fixed(
                    self.coordinates("plan.rotation_point", p)?,
                ))
            }
        }
    }

    /// lambda of J2 = F + lambda t_f from `plan.final_time` and `plan.lambda` (0: t_f is the
    /// rotation's duration, and for JGCD, which has no trade-off).
    fn lambda(
        &self,
        model: Model,
        final_time: Option<&str>,
        lambda: Option<f64>,
    ) -> Result<f64, SceneError> {
        // ACC section 5: "lambda is always set equal to one"; t_f is then an output of J2.
        let mut out = if model == Model::Jgcd { 0.0 } else { 1.0 };
        let parsed = match final_time.map(str::parse::<FinalTime>) {
            None => None,
            Some(Ok(f)) => Some(f),
            Some(Err(e)) => {
                return Err(self.err(
                    "plan.final_time",
                    format!("is \"{}\"; allowed: \"trade-off\" (t_f from J2 = F + lambda t_f, ACC eqs. 9-10) or \"duration\" (t_f is the rotation's duration, ACC eq. 7)", e.given.escape_debug()),
                ));
            }
        };
        let only_acc_fixed = || {
            self.err(
                "plan.final_time",
                "is used only by model = \"acc-fixed\"; remove it",
            )
        };
        match parsed {
            None | Some(FinalTime::TradeOff) => {}
            Some(FinalTime::Duration) if model == Model::AccFixed => {
                if lambda.is_some() {
                    return Err(self.err(
                        "plan.lambda",
                        "cannot be given with final_time = \"duration\": t_f is the rotation's duration then; remove one",
                    ));
                }
                out = 0.0;
            }
            Some(FinalTime::Duration) => return Err(only_acc_fixed()),
        }
        if final_time.is_some() && model != Model::AccFixed {
            return Err(only_acc_fixed());
        }
        if let Some(l) = lambda {
            // acc-fixed: the fuel/time trade-off J2 = F + lambda t_f (ACC eqs. 9-10); acc-dynamic:
            // where an "optimal" dynamic point starts (the fixed-point algorithm, ACC section 5).
            if model == Model::Jgcd {
                return Err(self.err(
                    "plan.lambda",
                    "is used only by model = \"acc-fixed\" (the fuel/time trade-off) and \"acc-dynamic\" (where an optimal point starts); remove it for model = \"jgcd\"",
                ));
            }
            out = self.positive("plan.lambda", l, "kg/s")?;
            out = self.within("plan.lambda", out, &LAMBDA)?;
        }
        Ok(out)
    }

    /// `plan.point_kp` and `plan.point_kd`: the dynamic point's gains, >= 0.
    fn point_gains(
        &self,
        model: Model,
        kp: Option<f64>,
        kd: Option<f64>,
    ) -> Result<(), SceneError> {
        let gains = [
            ("plan.point_kp", kp, "1/s^2", &GAIN_KP),
            ("plan.point_kd", kd, "1/s", &GAIN_KD),
        ];
        for (field, v, unit, span) in gains {
            if let Some(v) = v {
                if model != Model::AccDynamic {
                    return Err(
                        self.err(field, "is used only by model = \"acc-dynamic\"; remove it")
                    );
                }
                self.within(field, self.non_negative(field, v, unit)?, span)?;
            }
        }
        Ok(())
    }
}
