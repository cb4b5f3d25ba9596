//! Planning a rotation or a sequence of rotations: where to put the rotation point and what
//! each spacecraft burns (JGCD Algorithm 1; ACC sections 3 and 4).

use nalgebra::{Rotation3, Vector3};
use serde::Serialize;

use super::cost::{CostSpec, FuelModel, PlanarFormation, PulseHint, equalising_term_of};
use super::engine::{DryEvent, FuelNorm, Integration, PdGains, PointMotion, RotationRun, Sample};
use super::model::{Model, PlanSettings, Rotation, RotationPointChoice, Search, Spacecraft};
use super::optimise::{Minimum, global_minimum, nelder_mead_restarted, scan_box};
use super::profile::{Profile, PulseEquation, RootCase, tf_min_by_recursion};

/// With `Search::Auto`, the global scan is used up to this many spacecraft.
pub const GLOBAL_AUTO_MAX_SPACECRAFT: usize = 2_000;

/// Why a rotation cannot be planned.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error(
        "rotation {rotation}: duration {duration} s is below t_f,min = {tf_min:.6} s{where_}",
        rotation = rotation + 1,
        where_ = if *at_best_point { " (the least over every rotation point)" } else { " at the given rotation point" }
    )]
    DurationTooShort {
        rotation: usize,
        duration: f64,
        tf_min: f64,
        at_best_point: bool,
    },
    #[error(
        "rotation {rotation}: spacecraft {name} would need {needed:.6} kg of fuel but has {available:.6} kg{where_}",
        rotation = rotation + 1,
        where_ = if *at_best_point { " at the best rotation point: no rotation point keeps every tank from running dry" } else { " at the given rotation point" }
    )]
    InsufficientFuel {
        rotation: usize,
        name: String,
        needed: f64,
        available: f64,
        at_best_point: bool,
    },
    #[error("rotation {rotation}: every spacecraft lies on the rotation axis; nothing would move", rotation = rotation + 1)]
    AllOnAxis { rotation: usize },
}

/// The plan of one rotation.
#[derive(Clone, Debug)]
pub struct RotationPlan {
    pub index: usize,
    pub rotation: Rotation,
    /// Start time within the sequence (s).
    pub start_time: f64,
    /// r_R: of the axis, the point nearest the formation's centroid (for the dynamic point: where it
    /// starts).
    pub rotation_point: Vector3<f64>,
    /// Where the dynamic point ends (equal to `rotation_point` for a fixed point).
    pub rotation_point_final: Vector3<f64>,
    pub centre_of_inverse_fuel_mass: Vector3<f64>,
    /// beta (eq. 5) at the start.
    pub limiting_spacecraft: usize,
    /// ||d_l|| (eq. 4) at the start.
    pub distances: Vec<f64>,
    /// K of eq. 12 (the acceleration bound of the model in use).
    pub k: f64,
    pub profile: Profile,
    pub root_case: RootCase,
    /// t_f,min at this rotation point (closed form) and by the paper's recursion (14)-(15).
    pub tf_min: f64,
    pub tf_min_recursion: f64,
    pub tf4: f64,
    /// J at the rotation point (eq. 2 or 3).
    pub cost: f64,
    pub fuel_initial: Vec<f64>,
    pub fuel_used: Vec<f64>,
    pub fuel_final: Vec<f64>,
    pub start_positions: Vec<Vector3<f64>>,
    pub end_positions: Vec<Vector3<f64>>,
    /// Evaluations of J the optimiser made (0 for a given point).
    pub evaluations: usize,
    /// For the dynamic point: the integrated trajectory (the plan is a simulation of the model).
    pub samples: Vec<Sample>,
    pub dry: Vec<DryEvent>,
}

/// The plan of a whole sequence.
#[derive(Clone, Debug)]
pub struct ManeuverPlan {
    pub scene_name: String,
    pub spacecraft: Vec<Spacecraft>,
    pub settings: PlanSettings,
    pub rotations: Vec<RotationPlan>,
}

impl ManeuverPlan {
    pub fn duration(&self) -> f64 {
        self.rotations
            .last()
            .map(|r| r.start_time + r.profile.duration)
            .unwrap_or(0.0)
    }

    /// Total fuel used per spacecraft over the sequence.
    pub fn cumulative_fuel_used(&self) -> Vec<f64> {
        let n = self.spacecraft.len();
        (0..n)
            .map(|i| self.rotations.iter().map(|r| r.fuel_used[i]).sum())
            .collect()
    }
}

/// The thrust norm whose integral is each model's fuel (JGCD: axial + radial + transverse, docs/errata.md,
/// item 22; ACC: the 2-norm).
pub fn fuel_norm(model: Model) -> FuelNorm {
    match model {
        Model::Jgcd => FuelNorm::AxialRadialTransverse,
        Model::AccFixed | Model::AccDynamic => FuelNorm::Euclidean,
    }
}

/// The dynamic rotation point's gains: the scene's, else `PdGains::rotation_point`.
pub fn point_gains(settings: &PlanSettings, duration: f64) -> PdGains {
    PdGains::rotation_point(duration).with(settings.point_kp, settings.point_kd)
}

/// The fuel model that the planner of `settings.model` optimises (the dynamic point: the one that
/// places its "optimal" start).
pub fn fuel_model(settings: &PlanSettings, rotation: &Rotation) -> FuelModel {
    match settings.model {
        Model::Jgcd => FuelModel::Jgcd {
            equation: PulseEquation::new(rotation.angle),
            duration: rotation.duration,
        },
        // The dynamic point starts, when asked for "optimal", where the fixed-point algorithm puts it
        // (ACC section 5: "the initial rotation point is given by the fixed point algorithm").
        Model::AccFixed | Model::AccDynamic if settings.lambda > 0.0 => FuelModel::AccTradeOff {
            angle: rotation.angle,
            lambda: settings.lambda,
        },
        Model::AccFixed | Model::AccDynamic => FuelModel::AccFixedTime {
            angle: rotation.angle,
            duration: rotation.duration,
        },
    }
}

/// rho(x) = max_l (M_l/tau_l) ||d_l|| at plane coordinates x.
fn rho_at(formation: &PlanarFormation, uv: [f64; 2]) -> (f64, usize) {
    let mut best = (0.0, 0);
    for i in 0..formation.len() {
        let d = (formation.a[i] - uv[0]).hypot(formation.b[i] - uv[1]);
        let r = formation.weight[i] * d;
        if r > best.0 {
            best = (r, i);
        }
    }
    best
}

/// A length that sets the scale of the formation in its plane.
fn formation_scale(formation: &PlanarFormation) -> f64 {
    let (lo, hi) = scan_box(&formation.a, &formation.b);
    (hi[0] - lo[0]).max(hi[1] - lo[1]) / 1.5
}

/// The point of least rho: where t_f,min is smallest (the weighted minimax centre).
fn least_rho(formation: &PlanarFormation) -> Minimum {
    let (lo, hi) = scan_box(&formation.a, &formation.b);
    let start = formation.centre_of_inverse_fuel_mass();
    let tol = 1e-12 * formation_scale(formation).max(1e-9);
    global_minimum(&mut |uv| rho_at(formation, uv).0, lo, hi, start, tol)
}

/// Minimises J over the plane.
fn optimise(formation: &PlanarFormation, spec: &CostSpec, search: Search) -> Minimum {
    let scale = formation_scale(formation).max(1e-9);
    let tol = 1e-10 * scale;
    let start = formation.centre_of_inverse_fuel_mass();
    // J less the constant mu H0 (far better conditioned; the same minimiser), with the pulse
    // fraction warm-started from the last evaluation.
    let mut hint = PulseHint::default();
    let mut f = |uv: [f64; 2]| formation.shifted_cost_with_hint(uv, spec, &mut hint);
    let global = match search {
        Search::Global => true,
        Search::Local => false,
        Search::Auto => formation.len() <= GLOBAL_AUTO_MAX_SPACECRAFT,
    };
    if !global {
        let m = nelder_mead_restarted(&mut f, start, 0.1 * scale, tol);
        if m.value.is_finite() {
            return m;
        }
    }
    let (lo, hi) = scan_box(&formation.a, &formation.b);
    let mut m = global_minimum(&mut f, lo, hi, start, tol);
    if !m.value.is_finite() {
        // The feasible set may be too small for the scan: it contains the point of least rho if
        // it is not empty.
        let centre = least_rho(formation);
        let again = nelder_mead_restarted(&mut f, centre.x, 1e-3 * scale, tol);
        m = Minimum {
            evaluations: m.evaluations + centre.evaluations + again.evaluations,
            ..again
        };
    }
    m
}

/// Plans one rotation of the formation `spacecraft` (positions and fuel as they are at its start).
pub fn plan_rotation(
    spacecraft: &[Spacecraft],
    rotation: &Rotation,
    settings: &PlanSettings,
    index: usize,
    start_time: f64,
    point_start: Option<(Vector3<f64>, Vector3<f64>)>,
    integration: Integration,
) -> Result<RotationPlan, PlanError> {
    let formation = PlanarFormation::new(spacecraft, &rotation.axis);
    let model = fuel_model(settings, rotation);
    let spec = CostSpec {
        model,
        cost: settings.cost,
        mu: settings.mu,
    };
    // Where the point is (or starts).
    let (uv, evaluations) = match (point_start, settings.rotation_point) {
        (Some((p, _)), _) if settings.model == Model::AccDynamic => (formation.coordinates(&p), 0),
        (_, RotationPointChoice::Fixed(p)) => (formation.coordinates(&p), 0),
        (_, RotationPointChoice::Optimal) => {
            let m = optimise(&formation, &spec, settings.search);
            (m.x, m.evaluations)
        }
    };
    let at_best_point =
        matches!(settings.rotation_point, RotationPointChoice::Optimal) && evaluations > 0;
    let rotation_point = formation.point(uv);
    let (rho, beta) = rho_at(&formation, uv);
    if rho == 0.0 {
        return Err(PlanError::AllOnAxis { rotation: index });
    }
    let distances: Vec<f64> = (0..formation.len())
        .map(|i| (formation.a[i] - uv[0]).hypot(formation.b[i] - uv[1]))
        .collect();
    let fuel_initial: Vec<f64> = spacecraft.iter().map(|s| s.fuel).collect();
    let start_positions: Vec<Vector3<f64>> = spacecraft.iter().map(|s| s.position).collect();
    let equation = PulseEquation::new(rotation.angle);

    let too_short = |tf_min: f64| PlanError::DurationTooShort {
        rotation: index,
        duration: rotation.duration,
        tf_min: if at_best_point {
            equation.tf_min(least_rho(&formation).value)
        } else {
            tf_min
        },
        at_best_point,
    };
    let short_of_fuel = |used: &[f64]| {
        let worst = (0..used.len())
            .filter(|&i| used[i] > fuel_initial[i])
            .max_by(|&i, &j| (used[i] - fuel_initial[i]).total_cmp(&(used[j] - fuel_initial[j])));
        worst.map(|i| PlanError::InsufficientFuel {
            rotation: index,
            name: spacecraft[i].name.clone(),
            needed: used[i],
            available: fuel_initial[i],
            at_best_point,
        })
    };

    let plan = match settings.model {
        Model::Jgcd | Model::AccFixed => {
            let burn_sum: f64 = (0..formation.len())
                .map(|i| formation.burn[i] * distances[i])
                .sum();
            let (profile, k, root_case, tf_min, tf4, tf_min_recursion) = match model {
                FuelModel::Jgcd { equation, duration } => {
                    let k = PulseEquation::k(duration, rho);
                    let tf_min = equation.tf_min(rho);
                    let (c, case) = equation.pulse_fraction(k).map_err(|_| too_short(tf_min))?;
                    let profile = Profile::new(rotation.angle, duration, c * duration);
                    let (rec, _) = tf_min_by_recursion(rotation.angle, rho);
                    (profile, k, case, tf_min, equation.tf4(rho), rec)
                }
                FuelModel::AccTradeOff { angle, lambda } => {
                    // Eq. 10 gives F, then t_w = F / (2 sum gamma alpha) and eq. 9 gives t_f.
                    let a = 1.0 / rho;
                    let tw = (lambda * angle / (a * (2.0 * a * burn_sum + lambda))).sqrt();
                    let tf = angle / (a * tw) + tw;
                    let profile = Profile::new(angle, tf, tw);
                    let tf_min = 2.0 * (angle * rho).sqrt();
                    (
                        profile,
                        (tf * tf / rho).powi(2),
                        acc_case(tw, tf),
                        tf_min,
                        tf_min,
                        tf_min,
                    )
                }
                FuelModel::AccFixedTime { angle, duration } => {
                    let tf_min = 2.0 * (angle * rho).sqrt();
                    let a = 1.0 / rho;
                    let disc = duration * duration / 4.0 - angle / a;
                    if disc < 0.0 {
                        return Err(too_short(tf_min));
                    }
                    let tw = (angle / a) / (duration / 2.0 + disc.sqrt());
                    let profile = Profile::new(angle, duration, tw);
                    (
                        profile,
                        (duration * duration / rho).powi(2),
                        acc_case(tw, duration),
                        tf_min,
                        tf_min,
                        tf_min,
                    )
                }
            };
            let fuel_used: Vec<f64> = match model {
                FuelModel::Jgcd { .. } => {
                    let per_unit = profile.jgcd_fuel_per_unit();
                    (0..formation.len())
                        .map(|i| per_unit * formation.burn[i] * distances[i])
                        .collect()
                }
                // ACC eq. 8: f_i(t_f) = f_i(0) - 2 gamma t_w alpha_i, alpha_i = A M_i ||d_i|| (eq. 5).
                _ => (0..formation.len())
                    .map(|i| 2.0 * profile.pulse_width * formation.burn[i] * distances[i] / rho)
                    .collect(),
            };
            if let Some(e) = short_of_fuel(&fuel_used) {
                return Err(e);
            }
            let fuel_final: Vec<f64> = (0..formation.len())
                .map(|i| fuel_initial[i] - fuel_used[i])
                .collect();
            let rot = Rotation3::from_axis_angle(&rotation.axis, rotation.angle);
            let end_positions = start_positions
                .iter()
                .map(|p| rotation_point + rot * (p - rotation_point))
                .collect();
            let rotation_out = Rotation {
                duration: profile.duration,
                ..rotation.clone()
            };
            let squares: f64 = fuel_used.iter().map(|u| u * u).sum();
            RotationPlan {
                index,
                rotation: rotation_out,
                start_time,
                rotation_point,
                rotation_point_final: rotation_point,
                centre_of_inverse_fuel_mass: formation
                    .point(formation.centre_of_inverse_fuel_mass()),
                limiting_spacecraft: beta,
                distances,
                k,
                profile,
                root_case,
                tf_min,
                tf_min_recursion,
                tf4,
                cost: squares + settings.mu * equalising_term_of(settings.cost, &fuel_final),
                fuel_initial,
                fuel_used,
                fuel_final,
                start_positions,
                end_positions,
                evaluations,
                samples: Vec::new(),
                dry: Vec::new(),
            }
        }
        Model::AccDynamic => {
            // ACC section 4: t_w from a_max = r_max sqrt(...) with r_max the largest distance between
            // two spacecraft (in the plane of rotation) and a_max the least tau/M.
            let mut r_max = 0.0_f64;
            for i in 0..formation.len() {
                for j in i + 1..formation.len() {
                    r_max = r_max.max(
                        (formation.a[i] - formation.a[j]).hypot(formation.b[i] - formation.b[j]),
                    );
                }
            }
            let a_max = spacecraft
                .iter()
                .map(|s| s.max_thrust / s.mass)
                .fold(f64::INFINITY, f64::min);
            let rho_dyn = r_max / a_max;
            let k = PulseEquation::k(rotation.duration, rho_dyn);
            let tf_min = equation.tf_min(rho_dyn);
            let (c, root_case) =
                equation
                    .pulse_fraction(k)
                    .map_err(|_| PlanError::DurationTooShort {
                        rotation: index,
                        duration: rotation.duration,
                        tf_min,
                        at_best_point: false,
                    })?;
            let profile = Profile::new(rotation.angle, rotation.duration, c * rotation.duration);
            let gains = point_gains(settings, rotation.duration);
            let point_velocity = point_start.map(|(_, v)| v).unwrap_or_else(Vector3::zeros);
            let velocities = vec![Vector3::zeros(); spacecraft.len()];
            let run = RotationRun {
                spacecraft,
                template: &start_positions,
                positions: &start_positions,
                velocities: &velocities,
                fuel: &fuel_initial,
                axis: rotation.axis,
                profile,
                point: rotation_point,
                point_velocity,
                motion: PointMotion::Dynamic(gains),
                norm: fuel_norm(settings.model),
                tracking: None,
                integration,
                t0: start_time,
                rotation_index: index,
            };
            let out = run.run();
            let fuel_final = out.fuel.clone();
            let fuel_used: Vec<f64> = (0..fuel_final.len())
                .map(|i| fuel_initial[i] - fuel_final[i])
                .collect();
            let squares: f64 = fuel_used.iter().map(|u| u * u).sum();
            RotationPlan {
                index,
                rotation: rotation.clone(),
                start_time,
                rotation_point,
                rotation_point_final: out.point,
                centre_of_inverse_fuel_mass: formation
                    .point(formation.centre_of_inverse_fuel_mass()),
                limiting_spacecraft: beta,
                distances,
                k,
                profile,
                root_case,
                tf_min,
                tf_min_recursion: tf_min_by_recursion(rotation.angle, rho_dyn).0,
                tf4: equation.tf4(rho_dyn),
                cost: squares + settings.mu * equalising_term_of(settings.cost, &fuel_final),
                fuel_initial,
                fuel_used,
                fuel_final,
                start_positions,
                end_positions: out.positions,
                evaluations,
                samples: out.samples,
                dry: out.dry,
            }
        }
    };
    Ok(plan)
}

/// The root case an ACC profile corresponds to: t_w < t_f / 2 is one pulse fraction below 1/2.
fn acc_case(tw: f64, tf: f64) -> RootCase {
    if tw >= 0.5 * tf * (1.0 - 1e-12) {
        RootCase::Double
    } else {
        RootCase::One
    }
}

/// Plans a sequence: each rotation starts from the positions and fuel the one before left and
/// re-optimises its rotation point for that fuel (ERRATA.md choice 8).
pub fn plan_sequence(
    scene_name: &str,
    spacecraft: &[Spacecraft],
    rotations: &[Rotation],
    settings: &PlanSettings,
    integration: Integration,
    on_rotation_done: &mut dyn FnMut(usize),
) -> Result<ManeuverPlan, PlanError> {
    let mut current = spacecraft.to_vec();
    let mut plans = Vec::with_capacity(rotations.len());
    let mut t = 0.0;
    let mut point_state: Option<(Vector3<f64>, Vector3<f64>)> = None;
    for (index, rotation) in rotations.iter().enumerate() {
        let plan = plan_rotation(
            &current,
            rotation,
            settings,
            index,
            t,
            point_state,
            integration,
        )?;
        for (i, sc) in current.iter_mut().enumerate() {
            sc.position = plan.end_positions[i];
            sc.fuel = plan.fuel_final[i];
        }
        t += plan.profile.duration;
        let v_end = plan
            .samples
            .last()
            .map(|s| s.rotation_point_velocity)
            .unwrap_or_else(Vector3::zeros);
        point_state = Some((plan.rotation_point_final, v_end));
        plans.push(plan);
        on_rotation_done(index);
    }
    Ok(ManeuverPlan {
        scene_name: scene_name.to_string(),
        spacecraft: spacecraft.to_vec(),
        settings: settings.clone(),
        rotations: plans,
    })
}

/// A JSON-ready summary of a rotation plan (the keys `pivot plan --json` promises).
#[derive(Clone, Debug, Serialize)]
pub struct RotationReport {
    pub rotation_point: [f64; 3],
    pub rotation_point_final: [f64; 3],
    pub centre_of_inverse_fuel_mass: [f64; 3],
    pub limiting_spacecraft: String,
    pub axis: [f64; 3],
    pub angle_deg: f64,
    pub duration: f64,
    pub pulse_fraction: f64,
    pub root_case: u8,
    pub pulse_width: f64,
    pub angular_acceleration: f64,
    pub tf_min: f64,
    pub tf_min_recursion: f64,
    pub tf4: f64,
    pub k: f64,
    pub cost: f64,
    pub fuel_used_total: f64,
    pub spacecraft: Vec<SpacecraftReport>,
    pub ran_dry: Vec<DryEvent>,
}

#[derive(Clone, Debug, Serialize)]
pub struct SpacecraftReport {
    pub name: String,
    pub distance_to_axis: f64,
    pub fuel_initial: f64,
    pub fuel_used: f64,
    pub fuel_final: f64,
}

impl RotationPlan {
    pub fn report(&self, names: &[String]) -> RotationReport {
        let arr = |v: &Vector3<f64>| [v.x, v.y, v.z];
        RotationReport {
            rotation_point: arr(&self.rotation_point),
            rotation_point_final: arr(&self.rotation_point_final),
            centre_of_inverse_fuel_mass: arr(&self.centre_of_inverse_fuel_mass),
            limiting_spacecraft: names[self.limiting_spacecraft].clone(),
            axis: arr(&self.rotation.axis),
            angle_deg: self.rotation.angle.to_degrees(),
            duration: self.profile.duration,
            pulse_fraction: self.profile.pulse_fraction(),
            root_case: self.root_case.number(),
            pulse_width: self.profile.pulse_width,
            angular_acceleration: self.profile.angular_acceleration,
            tf_min: self.tf_min,
            tf_min_recursion: self.tf_min_recursion,
            tf4: self.tf4,
            k: self.k,
            cost: self.cost,
            fuel_used_total: self.fuel_used.iter().sum(),
            spacecraft: (0..names.len())
                .map(|i| SpacecraftReport {
                    name: names[i].clone(),
                    distance_to_axis: self.distances[i],
                    fuel_initial: self.fuel_initial[i],
                    fuel_used: self.fuel_used[i],
                    fuel_final: self.fuel_final[i],
                })
                .collect(),
            ran_dry: self.dry.clone(),
        }
    }
}
