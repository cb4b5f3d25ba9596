//! Campaigns: a schedule of retargets, each one JGCD rotation planned by `sim::plan`, flown from
//! the positions and fuel the one before left, until a tank reaches its reserve (docs/campaigns.md).

use nalgebra::{Unit, Vector3};

use super::engine::Integration;
use super::model::{
    Model, PlanSettings, Rotation, RotationPointChoice, Search, Spacecraft, UnknownName,
    named_choice,
};
use super::plan::{PlanError, RotationPlan, plan_rotation};

mod order;
use order::choose_order;

/// At most this many retargets in one strategy's campaign (a `repeat` campaign whose legs cost
/// almost nothing would otherwise run for ever).
pub const MAX_CAMPAIGN_RETARGETS: usize = 100_000;

/// Below this |b x t| with b . t < 0 the target is the boresight's antipode.
const ANTIPODE_SINE: f64 = 1e-12;

/// `roll = "optimal"`: psi is scanned at this many points of the circle, then refined by this many
/// golden-section steps about the best.
const ROLL_GRID: usize = 36;
const ROLL_REFINEMENTS: usize = 12;

/// Below this angle (rad) a retarget is empty: the boresight already points at the target.
const EMPTY_ANGLE: f64 = 1e-12;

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

/// Which member of the family R b = t a retarget takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Roll {
    /// The minimal rotation about b x t.
    Minimal,
    /// The roll psi about t of least J, searched jointly with the rotation point.
    Optimal,
}

named_choice!(Roll {
    Minimal => "minimal",
    Optimal => "optimal",
});

/// The order the targets are visited in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Order {
    Given,
    /// Greedy (least fuel per leg), kept where it scores better than the given order.
    Optimised,
}

named_choice!(Order {
    Given => "given",
    Optimised => "optimised",
});

/// A campaign as the scene's `[campaign]` table gives it.
#[derive(Clone, Debug, PartialEq)]
pub struct CampaignSpec {
    /// The line of sight at t0, fixed in the formation.
    pub boresight: Unit<Vector3<f64>>,
    pub targets: Vec<Unit<Vector3<f64>>>,
    /// t_f of every retarget (s).
    pub slew_duration: f64,
    /// Fuel every tank must keep (kg).
    pub reserve: f64,
    pub repeat: bool,
    pub order: Order,
    pub roll: Roll,
    pub strategies: Vec<Strategy>,
}

/// Why a campaign cannot be run (an exhausted tank is an outcome, not one of these).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CampaignError {
    #[error(
        "strategy \"dynamic\" is not available in a campaign (the ACC moving point is planar); use centroid, min-fuel or equalised"
    )]
    DynamicNotAvailable,
    #[error(
        "plan.model \"acc-dynamic\" is not available in a campaign; use \"jgcd\" or \"acc-fixed\""
    )]
    DynamicModel,
    #[error("no targets: give targets or random_targets")]
    NoTargets,
    #[error(
        "retarget {retarget} ({strategy}): slew_duration {duration} s is below t_f,min = {tf_min:.6} s{where_}",
        where_ = if *at_best_point { " (the least over every rotation point)" } else { " at the centroid" }
    )]
    SlewTooShort {
        strategy: Strategy,
        /// 1-based.
        retarget: usize,
        duration: f64,
        tf_min: f64,
        at_best_point: bool,
    },
    #[error("retarget {retarget} ({strategy}): every spacecraft lies on the rotation axis")]
    AllOnAxis { strategy: Strategy, retarget: usize },
}

/// The minimal rotation taking unit vector `b` onto unit vector `t`: its axis and angle (rad), or
/// None when `t = b`. For `t = -b` the axis is `b x e_k` normalised, with e_k the coordinate axis
/// least aligned with `b` (the first such on a tie).
pub fn minimal_rotation(
    b: &Unit<Vector3<f64>>,
    t: &Unit<Vector3<f64>>,
) -> Option<(Unit<Vector3<f64>>, f64)> {
    let cross = b.cross(t);
    let sine = cross.norm();
    let angle = sine.atan2(b.dot(t));
    if angle < EMPTY_ANGLE {
        return None;
    }
    if sine < ANTIPODE_SINE {
        return Some((antipode_axis(b), std::f64::consts::PI));
    }
    Some((Unit::new_normalize(cross), angle))
}

/// The deterministic axis of a half-turn onto the antipode (see `minimal_rotation`).
fn antipode_axis(b: &Unit<Vector3<f64>>) -> Unit<Vector3<f64>> {
    let mut k = 0;
    for i in 1..3 {
        if b[i].abs() < b[k].abs() {
            k = i;
        }
    }
    Unit::new_normalize(b.cross(&Vector3::ith(k, 1.0)))
}

/// One retarget as flown.
#[derive(Clone, Debug)]
pub struct Retarget {
    /// Index into the spec's targets.
    pub target_index: usize,
    pub target: Unit<Vector3<f64>>,
    pub boresight_before: Unit<Vector3<f64>>,
    pub boresight_after: Unit<Vector3<f64>>,
    /// None for an empty retarget (t = b).
    pub axis: Option<Unit<Vector3<f64>>>,
    /// rad (0 for an empty retarget).
    pub angle: f64,
    /// psi about t (rad): 0 with `roll = "minimal"`.
    pub roll: f64,
    /// None for an empty retarget.
    pub rotation_point: Option<Vector3<f64>>,
    pub fuel_before: Vec<f64>,
    pub fuel_used: Vec<f64>,
    pub fuel_after: Vec<f64>,
    /// The rotation's plan (None for an empty retarget), planned on the usable fuel f - reserve.
    pub plan: Option<RotationPlan>,
    /// The optimiser's point was infeasible and the best of the fallback points was taken.
    pub fallback: bool,
}

/// The first tank that could not keep its reserve.
#[derive(Clone, Debug, PartialEq)]
pub struct Exhaustion {
    pub spacecraft: usize,
    pub name: String,
    /// 1-based: the retarget no feasible point could do.
    pub at_retarget: usize,
}

/// One strategy's campaign.
#[derive(Clone, Debug)]
pub struct StrategyRun {
    pub strategy: Strategy,
    pub retargets: Vec<Retarget>,
    /// None if the schedule ended first.
    pub exhausted: Option<Exhaustion>,
    pub fuel_initial: Vec<f64>,
    pub fuel_final: Vec<f64>,
}

impl StrategyRun {
    pub fn completed(&self) -> usize {
        self.retargets.len()
    }

    pub fn fuel_used_total(&self) -> f64 {
        self.retargets.iter().flat_map(|r| r.fuel_used.iter()).sum()
    }
}

/// Every strategy's campaign over the same schedule.
#[derive(Clone, Debug)]
pub struct CampaignResult {
    pub spacecraft: Vec<Spacecraft>,
    pub reserve: f64,
    /// Target indices as visited in one pass of the schedule.
    pub order: Vec<usize>,
    pub runs: Vec<StrategyRun>,
}

impl CampaignResult {
    /// The campaign `strategy` flew; None where it was not run.
    pub fn run(&self, strategy: Strategy) -> Option<&StrategyRun> {
        self.runs.iter().find(|r| r.strategy == strategy)
    }

    /// Lifetime gain over `centroid` in percent (retargets completed), for every other strategy;
    /// None where there is no centroid run or it completed none.
    pub fn lifetime_gain_percent(&self, run: &StrategyRun) -> Option<f64> {
        let base = self.run(Strategy::Centroid)?.completed();
        (base > 0).then(|| 100.0 * (run.completed() as f64 - base as f64) / base as f64)
    }
}

/// Refuses what a campaign cannot do before any planning.
fn check(spec: &CampaignSpec, settings: &PlanSettings) -> Result<(), CampaignError> {
    if spec.strategies.contains(&Strategy::Dynamic) {
        return Err(CampaignError::DynamicNotAvailable);
    }
    if settings.model == Model::AccDynamic {
        return Err(CampaignError::DynamicModel);
    }
    if spec.targets.is_empty() {
        return Err(CampaignError::NoTargets);
    }
    Ok(())
}

/// Runs every strategy of `spec` from the formation `spacecraft`; `on_retarget` is called after
/// each retarget flown (any strategy).
pub fn run_campaign(
    spacecraft: &[Spacecraft],
    spec: &CampaignSpec,
    settings: &PlanSettings,
    integration: Integration,
    on_retarget: &(dyn Fn() + Sync),
) -> Result<CampaignResult, CampaignError> {
    use rayon::prelude::*;
    check(spec, settings)?;
    let order = choose_order(spacecraft, spec, settings, integration)?;
    // Each strategy is sequential; the strategies run side by side (same result on any pool).
    let runs = spec
        .strategies
        .par_iter()
        .map(|&s| {
            Flight::new(spacecraft, spec, settings, integration, s)
                .with_order(order.clone())
                .run(on_retarget)
        })
        .collect::<Vec<_>>()
        // The first error in the strategies' order, whichever thread met it first.
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?;
    Ok(CampaignResult {
        spacecraft: spacecraft.to_vec(),
        reserve: spec.reserve,
        order,
        runs,
    })
}

/// One strategy's campaign in flight.
struct Flight<'a> {
    spec: &'a CampaignSpec,
    settings: PlanSettings,
    integration: Integration,
    strategy: Strategy,
    current: Vec<Spacecraft>,
    boresight: Unit<Vector3<f64>>,
    fuel_initial: Vec<f64>,
    retargets: Vec<Retarget>,
    /// Target indices in visiting order.
    order: Vec<usize>,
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
enum Leg {
    Flown(Box<Retarget>),
    Exhausted(Exhaustion),
}

impl<'a> Flight<'a> {
    fn new(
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
            fuel_initial: spacecraft.iter().map(|s| s.fuel).collect(),
            retargets: Vec::new(),
            order: (0..spec.targets.len()).collect(),
        }
    }

    fn with_order(self, order: Vec<usize>) -> Self {
        Flight { order, ..self }
    }

    fn run(mut self, on_retarget: &(dyn Fn() + Sync)) -> Result<StrategyRun, CampaignError> {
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
    fn fly(&mut self, r: Retarget) {
        if let Some(plan) = &r.plan {
            for (i, sc) in self.current.iter_mut().enumerate() {
                sc.position = plan.end_positions[i];
            }
        }
        for (sc, f) in self.current.iter_mut().zip(&r.fuel_after) {
            sc.fuel = *f;
        }
        self.boresight = r.boresight_after;
        self.retargets.push(r);
    }

    /// Plans retarget `k` (0-based) onto target `index`.
    fn leg(&self, index: usize, k: usize) -> Result<Leg, CampaignError> {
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
            fuel_before,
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
        let fuel_used = plan.fuel_used.clone();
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
            plan: Some(plan),
            fallback: chosen.fallback,
            ..empty
        })))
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
            .map(|s| Spacecraft {
                fuel: if reserve > 0.0 {
                    (s.fuel - reserve).max(0.0)
                } else {
                    s.fuel
                },
                ..s.clone()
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
        plan_rotation(&usable, rotation, &settings, k, 0.0, None, self.integration)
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
            plan_rotation(&usable, rotation, settings, k, 0.0, None, self.integration).ok()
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
            PlanError::InsufficientFuel { name, .. } => Ok(Leg::Exhausted(Exhaustion {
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

/// The unweighted mean of the positions.
pub fn centroid(spacecraft: &[Spacecraft]) -> Vector3<f64> {
    let sum: Vector3<f64> = spacecraft.iter().map(|s| s.position).sum();
    sum / spacecraft.len().max(1) as f64
}

/// `count` directions uniform on the sphere from a seeded ChaCha8 generator, drawn as
/// `[random_rotations]` draws its axes: the same seed gives the same targets on every machine.
pub fn random_targets(count: usize, seed: u64) -> Vec<Unit<Vector3<f64>>> {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|_| Unit::new_normalize(uniform_direction(&mut rng)))
        .collect()
}

/// A direction uniform on the unit sphere: z uniform in [-1, 1], then the longitude (two draws,
/// in that order, so the targets and the random rotations' axes come from one rule).
pub fn uniform_direction(rng: &mut rand_chacha::ChaCha8Rng) -> Vector3<f64> {
    use rand::RngExt;
    let z: f64 = 2.0 * rng.random::<f64>() - 1.0;
    let lon: f64 = std::f64::consts::TAU * rng.random::<f64>();
    let s = (1.0 - z * z).max(0.0).sqrt();
    Vector3::new(s * lon.cos(), s * lon.sin(), z)
}
