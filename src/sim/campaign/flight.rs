//! One strategy's campaign in flight: each retarget's rotation (and roll) chosen, planned and
//! flown from the positions and fuel the one before left.

use nalgebra::{Unit, UnitQuaternion, Vector3};

use super::geometry::{EMPTY_ANGLE, centroid, minimal_rotation};
use super::spec::{
    CampaignError, CampaignSpec, Exhaustion, MAX_CAMPAIGN_RETARGETS, Retarget, Roll, StrategyRun,
};
use crate::sim::engine::Integration;
use crate::sim::model::{
    PlanSettings, Rotation, RotationPointChoice, Search, Spacecraft, Strategy,
};
use crate::sim::orbit_plan::dwell_fuel;
use crate::sim::plan::{PlanError, RotationPlan, RotationStart, fuel_norm, plan_rotation};

/// `roll = "optimal"`: psi is scanned at this many points of the circle, then refined by this many
/// golden-section steps about the best.
const ROLL_GRID: usize = 36;
const ROLL_REFINEMENTS: usize = 12;

/// One strategy's campaign in flight.
pub(super) struct Flight<'a> {
    pub(super) spec: &'a CampaignSpec,
    pub(super) settings: PlanSettings,
    pub(super) integration: Integration,
    pub(super) strategy: Strategy,
    pub(super) current: Vec<Spacecraft>,
    pub(super) boresight: Unit<Vector3<f64>>,
    /// The body frames turned from the scene's: with thrusters fixed in the body, they do not
    /// realign for the next retarget's axis.
    pub(super) attitude: UnitQuaternion<f64>,
    pub(super) fuel_initial: Vec<f64>,
    pub(super) retargets: Vec<Retarget>,
    /// Target indices in visiting order.
    pub(super) order: Vec<usize>,
}

/// A member of the family R b = t with its plan.
#[derive(Clone)]
struct Candidate {
    roll: f64,
    rotation: Rotation,
    plan: RotationPlan,
    fallback: bool,
}

/// The one of least J (the first on a tie).
fn better(a: Option<Candidate>, b: Option<Candidate>) -> Option<Candidate> {
    // A J that is not finite is no candidate (it would beat nothing and hide what follows).
    let (a, b) = (finite(a), finite(b));
    match (a, b) {
        (Some(a), Some(b)) if b.plan.cost < a.plan.cost => Some(b),
        (Some(a), _) => Some(a),
        (None, b) => b,
    }
}

fn finite(c: Option<Candidate>) -> Option<Candidate> {
    c.filter(|c| c.plan.cost.is_finite() && c.rotation.angle.is_finite())
}

/// Golden-section refinement of the roll over [centre - step, centre + step] (one new roll per
/// step: the interior point kept is reused), keeping `best` unless a refined roll has a lower J.
fn golden_roll(
    centre: f64,
    step: f64,
    mut best: Option<Candidate>,
    at: &dyn Fn(f64) -> Option<Candidate>,
) -> Option<Candidate> {
    let ratio = 0.5 * (5f64.sqrt() - 1.0);
    let cost = |c: &Option<Candidate>| c.as_ref().map_or(f64::INFINITY, |c| c.plan.cost);
    let (mut lo, mut hi) = (centre - step, centre + step);
    let (mut x1, mut x2) = (hi - ratio * (hi - lo), lo + ratio * (hi - lo));
    let (mut c1, mut c2) = (at(x1), at(x2));
    for _ in 0..ROLL_REFINEMENTS {
        if cost(&c1) <= cost(&c2) {
            (hi, x2) = (x2, x1);
            best = better(best, c2);
            c2 = c1;
            x1 = hi - ratio * (hi - lo);
            c1 = at(x1);
        } else {
            (lo, x1) = (x1, x2);
            best = better(best, c1);
            c1 = c2;
            x2 = lo + ratio * (hi - lo);
            c2 = at(x2);
        }
    }
    better(better(best, c1), c2)
}

/// What one retarget's planning came to.
pub(super) enum Leg {
    Flown(Box<Retarget>),
    Exhausted(Exhaustion),
}

impl<'a> Flight<'a> {
    pub(super) fn new(
        spacecraft: &[Spacecraft],
        spec: &'a CampaignSpec,
        settings: &PlanSettings,
        integration: Integration,
        strategy: Strategy,
    ) -> Self {
        let mut settings = settings.clone();
        if strategy == Strategy::MinFuel {
            settings.mu = 0.0;
        }
        Flight {
            spec,
            settings,
            integration,
            strategy,
            current: spacecraft.to_vec(),
            boresight: spec.boresight,
            attitude: UnitQuaternion::identity(),
            fuel_initial: spacecraft.iter().map(|s| s.fuel).collect(),
            retargets: Vec::new(),
            order: (0..spec.targets.len()).collect(),
        }
    }

    pub(super) fn with_order(self, order: Vec<usize>) -> Self {
        Flight { order, ..self }
    }

    pub(super) fn run(
        mut self,
        on_retarget: &(dyn Fn() + Sync),
    ) -> Result<StrategyRun, CampaignError> {
        let n = self.spec.targets.len();
        let mut exhausted = None;
        let mut k = 0;
        while k < MAX_CAMPAIGN_RETARGETS && (self.spec.repeat || k < n) {
            match self.leg(self.order[k % n], k)? {
                Leg::Flown(r) => self.fly(*r),
                Leg::Exhausted(e) => {
                    exhausted = Some(e);
                    break;
                }
            }
            on_retarget();
            k += 1;
            if self.spec.repeat && k % n == 0 && self.last_cycle_free(n) {
                break;
            }
        }
        Ok(StrategyRun {
            strategy: self.strategy,
            fuel_final: self.current.iter().map(|s| s.fuel).collect(),
            fuel_initial: self.fuel_initial,
            retargets: self.retargets,
            exhausted,
        })
    }

    /// A whole cycle that burnt nothing would repeat for ever.
    fn last_cycle_free(&self, n: usize) -> bool {
        self.retargets[self.retargets.len() - n..]
            .iter()
            .all(|r| r.fuel_used.iter().all(|&u| u == 0.0))
    }

    /// Moves the formation, its fuel and its boresight to where the retarget left them.
    pub(super) fn fly(&mut self, r: Retarget) {
        if let Some(plan) = &r.plan {
            for (i, sc) in self.current.iter_mut().enumerate() {
                sc.position = plan.end_positions[i];
            }
            self.attitude = plan.attitude_after();
        }
        // The next retarget is planned with the mass it starts with.
        for (sc, f) in self.current.iter_mut().zip(&r.fuel_after) {
            sc.refuel(*f);
        }
        self.boresight = r.boresight_after;
        self.retargets.push(r);
    }

    /// Plans retarget `k` (0-based) onto target `index`.
    pub(super) fn leg(&self, index: usize, k: usize) -> Result<Leg, CampaignError> {
        let target = self.spec.targets[index];
        let fuel_before: Vec<f64> = self.current.iter().map(|s| s.fuel).collect();
        let empty = Retarget {
            target_index: index,
            target,
            boresight_before: self.boresight,
            boresight_after: self.boresight,
            axis: None,
            angle: 0.0,
            roll: 0.0,
            rotation_point: None,
            fuel_used: vec![0.0; fuel_before.len()],
            fuel_after: fuel_before.clone(),
            dwell_fuel_used: vec![0.0; fuel_before.len()],
            fuel_before,
            start_time: self.start_time(k),
            plan: None,
            fallback: false,
        };
        let Some((axis, angle)) = minimal_rotation(&self.boresight, &target) else {
            return Ok(Leg::Flown(Box::new(empty)));
        };
        let chosen = match self.choose(&target, axis, angle, k) {
            Ok(c) => c,
            Err(e) => return self.failed(e, k),
        };
        let (plan, rotation) = (chosen.plan, chosen.rotation);
        let r = nalgebra::Rotation3::from_axis_angle(&rotation.axis, rotation.angle);
        let dwell_fuel_used = self.dwell(&plan);
        let fuel_used: Vec<f64> = (0..plan.fuel_used.len())
            .map(|i| plan.fuel_used[i] + dwell_fuel_used[i])
            .collect();
        // The observation is part of the retarget: a tank it takes below the reserve ends the
        // campaign at this retarget.
        if let Some(i) = (0..fuel_used.len()).find(|&i| {
            dwell_fuel_used[i] > 0.0 && empty.fuel_before[i] - fuel_used[i] < self.spec.reserve
        }) {
            return Ok(Leg::Exhausted(Exhaustion {
                spacecraft: i,
                name: self.current[i].name.clone(),
                at_retarget: k + 1,
            }));
        }
        Ok(Leg::Flown(Box::new(Retarget {
            axis: Some(rotation.axis),
            angle: rotation.angle,
            roll: chosen.roll,
            boresight_after: Unit::new_normalize(r * self.boresight.into_inner()),
            rotation_point: Some(plan.rotation_point),
            fuel_after: (0..fuel_used.len())
                .map(|i| empty.fuel_before[i] - fuel_used[i])
                .collect(),
            fuel_used,
            dwell_fuel_used,
            plan: Some(plan),
            fallback: chosen.fallback,
            ..empty
        })))
    }

    /// Retarget `k`'s start: each before it took its slew and its dwell.
    fn start_time(&self, k: usize) -> f64 {
        k as f64 * (self.spec.slew_duration + self.spec.dwell)
    }

    /// Each tank's fuel holding the formation through the dwell after `plan`, from the mass
    /// the slew left (zeros in free space or without a dwell).
    fn dwell(&self, plan: &RotationPlan) -> Vec<f64> {
        let n = self.current.len();
        if self.spec.dwell <= 0.0 {
            return vec![0.0; n];
        }
        let norm = fuel_norm(self.settings.model);
        let at_constant_mass =
            dwell_fuel(plan, &self.current, (&self.settings, norm), self.spec.dwell);
        (0..n)
            .map(|i| {
                let s = &self.current[i];
                s.burnt(at_constant_mass[i], s.fuel - plan.fuel_used[i])
            })
            .collect()
    }

    /// The rotation planned, or at the fallback point where the optimiser's is infeasible.
    fn planned(&self, rotation: Rotation, roll: f64, k: usize) -> Result<Candidate, PlanError> {
        let (plan, fallback) = match self.plan(&rotation, k, &self.settings) {
            Ok(plan) => (plan, false),
            Err(e) => (self.fallback(&rotation, k, e)?, true),
        };
        Ok(Candidate {
            roll,
            rotation,
            plan,
            fallback,
        })
    }

    /// The rotation planned with a local search of the point only (no global scan, no
    /// fallback): the roll scan's cheap score, an upper bound on J at that roll.
    fn quick(&self, rotation: Rotation, roll: f64, k: usize) -> Option<Candidate> {
        let settings = PlanSettings {
            search: Search::Local,
            ..self.settings.clone()
        };
        let plan = self.plan(&rotation, k, &settings).ok()?;
        Some(Candidate {
            roll,
            rotation,
            plan,
            fallback: false,
        })
    }

    /// The member of the family R b = t with roll `psi` about t: Rot(t, psi) Rot(axis, angle),
    /// composed as quaternions and read back as 2 atan2(|v|, w), which stays finite and accurate
    /// near a half turn (a rotation matrix's acos of its trace does not: it gave NaN there).
    fn rolled(
        &self,
        target: &Unit<Vector3<f64>>,
        axis: Unit<Vector3<f64>>,
        angle: f64,
        psi: f64,
    ) -> Option<Rotation> {
        use nalgebra::UnitQuaternion;
        let q = UnitQuaternion::from_axis_angle(target, psi)
            * UnitQuaternion::from_axis_angle(&axis, angle);
        let (v, w) = (q.imag(), q.w);
        let (v, w) = if w < 0.0 { (-v, -w) } else { (v, w) };
        let angle = 2.0 * v.norm().atan2(w);
        (angle >= EMPTY_ANGLE).then(|| Rotation {
            axis: Unit::new_normalize(v),
            angle,
            duration: self.spec.slew_duration,
        })
    }

    /// The minimal rotation; with `roll = "optimal"` the roll of least J: psi is scored on a
    /// grid of the circle (psi = 0 among it) and refined by golden section about the best, each
    /// psi with a local search of the point (`quick`); the roll found is then planned with the
    /// strategy's own search and kept only if its J is below the minimal rotation's.
    fn choose(
        &self,
        target: &Unit<Vector3<f64>>,
        axis: Unit<Vector3<f64>>,
        angle: f64,
        k: usize,
    ) -> Result<Candidate, PlanError> {
        let duration = self.spec.slew_duration;
        let minimal_rotation = Rotation {
            axis,
            angle,
            duration,
        };
        let minimal = self.planned(minimal_rotation.clone(), 0.0, k);
        if self.spec.roll == Roll::Minimal {
            return minimal;
        }
        let at = |psi: f64| {
            self.rolled(target, axis, angle, psi)
                .and_then(|r| self.quick(r, psi, k))
        };
        let step = std::f64::consts::TAU / ROLL_GRID as f64;
        let mut best = self.quick(minimal_rotation, 0.0, k);
        let half = ROLL_GRID as i32 / 2;
        for j in (-half..half).filter(|&j| j != 0) {
            best = better(best, at(j as f64 * step));
        }
        let Some(centre) = best.as_ref().map(|c| c.roll) else {
            return minimal;
        };
        let found = golden_roll(centre, step, best, &at)
            .filter(|c| c.roll != 0.0)
            .and_then(|c| self.planned(c.rotation, c.roll, k).ok())
            .filter(|c| !c.fallback);
        better(minimal.as_ref().ok().cloned(), found).map_or(minimal, Ok)
    }

    /// The formation with its usable fuel f - reserve (f itself for reserve 0).
    fn usable(&self) -> Vec<Spacecraft> {
        let reserve = self.spec.reserve;
        self.current
            .iter()
            .map(|s| {
                let fuel = if reserve > 0.0 {
                    (s.fuel - reserve).max(0.0)
                } else {
                    s.fuel
                };
                // The reserve stays aboard: it weighs as dry mass would.
                let dry_mass = s.dry_mass.map(|d| d + (s.fuel - fuel));
                Spacecraft {
                    fuel,
                    dry_mass,
                    ..s.clone()
                }
            })
            .collect()
    }

    /// The rotation planned on the usable fuel, so that a point at which a tank would end below
    /// its reserve is infeasible for the optimiser.
    fn plan(
        &self,
        rotation: &Rotation,
        k: usize,
        settings: &PlanSettings,
    ) -> Result<RotationPlan, PlanError> {
        let usable = self.usable();
        let mut settings = settings.clone();
        if self.strategy == Strategy::Centroid {
            settings.rotation_point = RotationPointChoice::Fixed(centroid(&usable));
        }
        plan_rotation(
            &usable,
            rotation,
            &settings,
            k,
            RotationStart {
                time: self.start_time(k),
                attitude: self.attitude,
                ..RotationStart::first()
            },
            self.integration,
        )
    }

    /// Where the optimiser found no feasible point, the feasible one of least J (the strategy's mu
    /// and cost) of the mu = 0 optimum and the centroid; the optimiser's error if neither is.
    fn fallback(
        &self,
        rotation: &Rotation,
        k: usize,
        e: PlanError,
    ) -> Result<RotationPlan, PlanError> {
        if self.strategy == Strategy::Centroid || matches!(e, PlanError::AllOnAxis { .. }) {
            return Err(e);
        }
        let usable = self.usable();
        let plan_at = |settings: &PlanSettings| {
            plan_rotation(
                &usable,
                rotation,
                settings,
                k,
                RotationStart {
                    time: self.start_time(k),
                    attitude: self.attitude,
                    ..RotationStart::first()
                },
                self.integration,
            )
            .ok()
        };
        let mu0 = PlanSettings {
            mu: 0.0,
            ..self.settings.clone()
        };
        let mut points = vec![centroid(&usable)];
        points.extend(plan_at(&mu0).map(|p| p.rotation_point));
        points
            .into_iter()
            .filter_map(|p| {
                plan_at(&PlanSettings {
                    rotation_point: RotationPointChoice::Fixed(p),
                    ..self.settings.clone()
                })
            })
            .min_by(|a, b| a.cost.total_cmp(&b.cost))
            .ok_or(e)
    }

    /// A failed plan: a tank that cannot keep its reserve ends the campaign; a slew too short for
    /// every point is an error.
    fn failed(&self, e: PlanError, k: usize) -> Result<Leg, CampaignError> {
        let (strategy, retarget) = (self.strategy, k + 1);
        match e {
            // In orbit the formation drifts from the reference retarget after retarget; where
            // its thrust can no longer hold a spacecraft, that spacecraft ends the campaign as
            // an empty tank would.
            PlanError::InsufficientFuel { name, .. }
            | PlanError::HoldingBeyondThrust { name, .. }
            | PlanError::NoDurationInOrbit { name, .. } => Ok(Leg::Exhausted(Exhaustion {
                spacecraft: self
                    .current
                    .iter()
                    .position(|s| s.name == name)
                    .unwrap_or(0),
                name,
                at_retarget: retarget,
            })),
            PlanError::DurationTooShort {
                duration,
                tf_min,
                at_best_point,
                ..
            } if tf_min > duration || !at_best_point => Err(CampaignError::SlewTooShort {
                strategy,
                retarget,
                duration,
                tf_min,
                at_best_point,
            }),
            // The optimiser found no point with fuel enough although some point is fast enough.
            PlanError::DurationTooShort { .. } => Ok(Leg::Exhausted(self.least_fuel(k))),
            PlanError::AllOnAxis { .. } => Err(CampaignError::AllOnAxis { strategy, retarget }),
            PlanError::Blocked {
                name, direction, ..
            } => Err(CampaignError::Blocked {
                strategy,
                retarget,
                name,
                direction,
            }),
            PlanError::FreeSpaceModel { .. } => Err(CampaignError::InOrbit {
                strategy,
                retarget,
                reason: e.to_string(),
            }),
        }
    }

    /// The spacecraft with the least fuel (names an exhaustion the optimiser reported as a
    /// too-short slew: no point it tried had fuel enough).
    fn least_fuel(&self, k: usize) -> Exhaustion {
        let worst = (0..self.current.len())
            .min_by(|&i, &j| self.current[i].fuel.total_cmp(&self.current[j].fuel))
            .unwrap_or(0);
        Exhaustion {
            spacecraft: worst,
            name: self.current[worst].name.clone(),
            at_retarget: k + 1,
        }
    }
}
