//! Planning a rotation or a sequence of rotations: where to put the rotation point and what
//! each spacecraft burns (JGCD Algorithm 1; ACC sections 3 and 4).

use nalgebra::{Rotation3, UnitQuaternion, Vector3};

use super::cost::{CostSpec, FuelModel, PlanarFormation, PulseHint, equalising_term_of};
use super::engine::{DryEvent, FuelNorm, Integration, PdGains, PointMotion, RotationRun, Sample};
use super::model::{Fleet, Model, PlanSettings, Rotation, RotationPointChoice, Search, Spacecraft};
use super::optimise::{
    Minimum, global_minimum, global_minimum_parallel, local_minimum, nelder_mead_restarted,
    scan_box,
};
use super::orbit_plan::{
    OrbitRotation, TimingError, in_orbit, least_tf_min_in_orbit, optimise_in_orbit, orbit_rotation,
};
use super::plan_timing::{Timing, acc_tf_min, acc_timing, orbit_timing, thrust_timing};
pub use super::planned::{ManeuverPlan, PlanError, RotationPlan, RotationStart, tidy};
use super::profile::{Profile, PulseEquation, tf_min_by_recursion};
use super::thrust_plan::{AllocationError, ThrustError, ThrustRotation};

/// Bisection steps of `Setup::pull_inside`: the segment is halved down to 2^-60 of its length.
const FEASIBLE_BISECTIONS: usize = 60;

/// With `Search::Auto`, the global scan is used up to this many spacecraft.
pub const GLOBAL_AUTO_MAX_SPACECRAFT: usize = 2_000;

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

/// ||d_l|| (eq. 4) of every spacecraft at plane coordinates x.
fn distances_at(formation: &PlanarFormation, uv: [f64; 2]) -> Vec<f64> {
    (0..formation.len())
        .map(|i| (formation.a[i] - uv[0]).hypot(formation.b[i] - uv[1]))
        .collect()
}

/// [`rho_at`] from the distances already known (the same numbers, one pass fewer).
fn rho_of(formation: &PlanarFormation, distances: &[f64]) -> (f64, usize) {
    let mut best = (0.0, 0);
    for (i, d) in distances.iter().enumerate() {
        let r = formation.weight[i] * d;
        if r > best.0 {
            best = (r, i);
        }
    }
    best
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

/// Whether `search` scans the whole plane for a formation of `n` spacecraft.
fn scans_globally(search: Search, n: usize) -> bool {
    match search {
        Search::Global => true,
        Search::Local => false,
        Search::Auto => n <= GLOBAL_AUTO_MAX_SPACECRAFT,
    }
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
    if !scans_globally(search, formation.len()) {
        let m = local_minimum(formation, spec, start, 0.1 * scale, tol);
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

/// Where the formation, its fuel and the rotation point are when a rotation ends.
struct Flight {
    fuel_used: Vec<f64>,
    fuel_final: Vec<f64>,
    end_positions: Vec<Vector3<f64>>,
    rotation_point_final: Vector3<f64>,
    samples: Vec<Sample>,
    dry: Vec<DryEvent>,
}

/// What one rotation's planning knows before its timing: the formation in the rotation's plane,
/// where the point is, and the errors it reports against.
struct Setup<'a> {
    spacecraft: &'a [Spacecraft],
    rotation: &'a Rotation,
    settings: &'a PlanSettings,
    index: usize,
    formation: PlanarFormation,
    model: FuelModel,
    uv: [f64; 2],
    evaluations: usize,
    at_best_point: bool,
    /// rho = max_l (M_l/tau_l) ||d_l|| and its spacecraft beta (eq. 5).
    rho: f64,
    beta: usize,
    distances: Vec<f64>,
    fuel_initial: Vec<f64>,
    start_positions: Vec<Vector3<f64>>,
    attitude: UnitQuaternion<f64>,
    /// The rotation's start in the sequence (s): where the reference orbit is.
    start_time: f64,
    /// In orbit, where the free-space planner put the point (None for a given point).
    free_uv: Option<[f64; 2]>,
}

impl<'a> Setup<'a> {
    fn new(
        spacecraft: &'a [Spacecraft],
        rotation: &'a Rotation,
        settings: &'a PlanSettings,
        index: usize,
        start: RotationStart,
    ) -> Result<Self, PlanError> {
        let RotationStart {
            time: start_time,
            point: point_start,
            attitude,
        } = start;
        let formation = PlanarFormation::new(spacecraft, &rotation.axis);
        let thrust = ThrustRotation::of(spacecraft, &formation, attitude, rotation);
        let norm = fuel_norm(settings.model);
        let orbit = orbit_rotation(
            spacecraft,
            &formation,
            rotation,
            (settings, norm),
            (index, start),
        )?;
        let model = fuel_model(settings, rotation);
        let spec = CostSpec {
            model,
            cost: settings.cost,
            mu: settings.mu,
        };
        // Where the point is (or starts).
        let (uv, evaluations, free_uv) = match (point_start, settings.rotation_point) {
            (Some((p, _)), _) if settings.model == Model::AccDynamic => {
                (formation.coordinates(&p), 0, None)
            }
            (_, RotationPointChoice::Fixed(p)) => (formation.coordinates(&p), 0, None),
            (_, RotationPointChoice::Optimal) => {
                let m = match &thrust {
                    Some(t) => optimise_thrust(&formation, t, settings),
                    None => optimise(&formation, &spec, settings.search),
                };
                match &orbit {
                    None => (m.x, m.evaluations, None),
                    Some(o) => {
                        let starts = [m.x, formation.centre_of_inverse_fuel_mass()];
                        let scale = formation_scale(&formation).max(1e-9);
                        let at = optimise_in_orbit(o, &starts, scale, settings.cost, settings.mu);
                        (at.x, m.evaluations + at.evaluations, Some(m.x))
                    }
                }
            }
        };
        let at_best_point =
            matches!(settings.rotation_point, RotationPointChoice::Optimal) && evaluations > 0;
        let distances = distances_at(&formation, uv);
        let (rho, beta) = rho_of(&formation, &distances);
        if rho == 0.0 {
            return Err(PlanError::AllOnAxis { rotation: index });
        }
        Ok(Setup {
            spacecraft,
            rotation,
            settings,
            index,
            model,
            uv,
            evaluations,
            at_best_point,
            rho,
            beta,
            distances,
            fuel_initial: spacecraft.iter().map(|s| s.fuel).collect(),
            start_positions: spacecraft.iter().map(|s| s.position).collect(),
            formation,
            attitude,
            start_time,
            free_uv,
        })
    }

    /// The rotation in orbit, when the environment is not free space.
    fn orbit(&self) -> Option<OrbitRotation<'_>> {
        OrbitRotation::of(
            self.spacecraft,
            &self.formation,
            self.settings.environment,
            self.attitude,
            self.rotation,
            self.start_time,
            fuel_norm(self.settings.model),
        )
    }

    /// The rotation with thrusters fixed in the body, when the spacecraft have them.
    fn thrust(&self) -> Option<ThrustRotation<'_>> {
        ThrustRotation::of(
            self.spacecraft,
            &self.formation,
            self.attitude,
            self.rotation,
        )
    }

    fn equation(&self) -> PulseEquation {
        PulseEquation::new(self.rotation.angle)
    }

    /// The duration is below t_f,min: at the best point, the least t_f,min over every point.
    fn too_short(&self, tf_min: f64) -> PlanError {
        PlanError::DurationTooShort {
            rotation: self.index,
            duration: self.rotation.duration,
            tf_min: if self.at_best_point {
                match (self.orbit(), self.thrust()) {
                    (Some(o), _) => {
                        least_tf_min_in_orbit(&o, self.uv, formation_scale(&self.formation))
                    }
                    (None, Some(t)) => least_tf_min(&self.formation, &t),
                    (None, None) => self.equation().tf_min(least_rho(&self.formation).value),
                }
            } else {
                tf_min
            },
            at_best_point: self.at_best_point,
        }
    }

    /// The spacecraft short of the most fuel, if any is.
    fn short_of_fuel(&self, used: &[f64]) -> Option<PlanError> {
        let f0 = &self.fuel_initial;
        let worst = (0..used.len())
            .filter(|&i| used[i] > f0[i])
            .max_by(|&i, &j| (used[i] - f0[i]).total_cmp(&(used[j] - f0[j])));
        worst.map(|i| PlanError::InsufficientFuel {
            rotation: self.index,
            name: self.spacecraft[i].name.clone(),
            needed: used[i],
            available: f0[i],
            at_best_point: self.at_best_point,
        })
    }

    /// A fixed point's timing: JGCD eq. 12, or ACC eqs. 9-10 (trade-off) / eq. 7 (fixed time).
    fn fixed_timing(&self) -> Result<Timing, PlanError> {
        if let Some(o) = self.orbit() {
            let timing = o.timing(self.uv).map_err(|e| self.orbit_error(e))?;
            return Ok(orbit_timing(&o, &timing));
        }
        if let Some(t) = self.thrust() {
            let timing = t.timing(self.uv).map_err(|e| self.thrust_error(e))?;
            return Ok(thrust_timing(&t, &timing));
        }
        let rho = self.rho;
        match self.model {
            FuelModel::Jgcd { equation, duration } => {
                let k = PulseEquation::k(duration, rho);
                let tf_min = equation.tf_min(rho);
                let (c, root_case) = equation
                    .pulse_fraction(k)
                    .map_err(|_| self.too_short(tf_min))?;
                Ok(Timing {
                    profile: Profile::new(self.rotation.angle, duration, c * duration),
                    k,
                    root_case,
                    tf_min,
                    tf_min_recursion: tf_min_by_recursion(self.rotation.angle, rho).0,
                    tf4: equation.tf4(rho),
                    limiting: None,
                })
            }
            FuelModel::AccTradeOff { angle, lambda } => {
                let burn_sum: f64 = (0..self.formation.len())
                    .map(|i| self.formation.burn[i] * self.distances[i])
                    .sum();
                // Eq. 10 gives F, then t_w = F / (2 sum gamma alpha) and eq. 9 gives t_f.
                let a = 1.0 / rho;
                let tw = (lambda * angle / (a * (2.0 * a * burn_sum + lambda))).sqrt();
                let tf = angle / (a * tw) + tw;
                Ok(acc_timing(angle, tf, tw, rho))
            }
            FuelModel::AccFixedTime { angle, duration } => {
                let a = 1.0 / rho;
                let disc = duration * duration / 4.0 - angle / a;
                if disc < 0.0 {
                    return Err(self.too_short(acc_tf_min(angle, rho)));
                }
                let tw = (angle / a) / (duration / 2.0 + disc.sqrt());
                Ok(acc_timing(angle, duration, tw, rho))
            }
        }
    }

    /// A fixed point's fuel and end positions: the rigid rotation about it.
    fn fixed_flight(&self, profile: &Profile) -> Result<Flight, PlanError> {
        let formation = &self.formation;
        let fuel_used = self.constant_mass_fuel(profile)?;
        // With a dry mass the same profile burns less as the spacecraft lightens.
        let fuel_used: Vec<f64> = if self.spacecraft.iter().any(|s| s.dry_mass.is_some()) {
            (0..formation.len())
                .map(|i| self.spacecraft[i].burnt(fuel_used[i], self.fuel_initial[i]))
                .collect()
        } else {
            fuel_used
        };
        if let Some(e) = self.short_of_fuel(&fuel_used) {
            return Err(e);
        }
        let fuel_final = (0..formation.len())
            .map(|i| self.fuel_initial[i] - fuel_used[i])
            .collect();
        let point = formation.point(self.uv);
        let rot = Rotation3::from_axis_angle(&self.rotation.axis, self.rotation.angle);
        let end_positions = self
            .start_positions
            .iter()
            .map(|p| point + rot * (p - point))
            .collect();
        Ok(Flight {
            fuel_used,
            fuel_final,
            end_positions,
            rotation_point_final: point,
            samples: Vec::new(),
            dry: Vec::new(),
        })
    }

    /// Each spacecraft's fuel for `profile` at constant mass: the thrusters' allocation, JGCD
    /// eq. 16 or ACC eq. 8.
    fn constant_mass_fuel(&self, profile: &Profile) -> Result<Vec<f64>, PlanError> {
        if let Some(o) = self.orbit() {
            return Ok(o.constant_mass_fuel(self.uv, profile));
        }
        if let Some(t) = self.thrust() {
            return t
                .constant_mass_fuel(self.uv, profile)
                .map_err(|e| self.allocation_error(e));
        }
        let (formation, distances) = (&self.formation, &self.distances);
        Ok(match self.model {
            FuelModel::Jgcd { .. } => {
                let per_unit = profile.jgcd_fuel_per_unit();
                (0..formation.len())
                    .map(|i| per_unit * formation.burn[i] * distances[i])
                    .collect()
            }
            // ACC eq. 8: f_i(t_f) = f_i(0) - 2 gamma t_w alpha_i, alpha_i = A M_i ||d_i|| (eq. 5).
            _ => (0..formation.len())
                .map(|i| 2.0 * profile.pulse_width * formation.burn[i] * distances[i] / self.rho)
                .collect(),
        })
    }

    /// A thruster failure at the rotation point as the plan's error.
    fn thrust_error(&self, e: ThrustError) -> PlanError {
        match e {
            ThrustError::Blocked {
                spacecraft,
                direction,
            } => PlanError::Blocked {
                rotation: self.index,
                name: self.spacecraft[spacecraft].name.clone(),
                direction,
                at_best_point: self.at_best_point,
            },
            ThrustError::TooShort { tf_min } => self.too_short(tf_min),
        }
    }

    /// An orbit timing's failure as the plan's error.
    fn orbit_error(&self, e: TimingError) -> PlanError {
        match e {
            TimingError::TooShort { tf_min } => self.too_short(tf_min),
            TimingError::Never { spacecraft } => PlanError::NoDurationInOrbit {
                rotation: self.index,
                name: self.spacecraft[spacecraft].name.clone(),
                at_best_point: self.at_best_point,
            },
        }
    }

    /// The force left the set by round-off: as if the duration were a hair too short.
    fn allocation_error(&self, _: AllocationError) -> PlanError {
        self.too_short(self.rotation.duration)
    }

    /// A fixed point's timing and flight, or why the point cannot do the rotation.
    fn fixed(&self) -> Result<(Timing, Flight), PlanError> {
        let timing = self.fixed_timing()?;
        let flight = self.fixed_flight(&timing.profile)?;
        Ok((timing, flight))
    }

    /// Puts the point at plane coordinates `uv`.
    fn move_to(&mut self, uv: [f64; 2]) {
        self.distances = distances_at(&self.formation, uv);
        (self.rho, self.beta) = rho_of(&self.formation, &self.distances);
        self.uv = uv;
    }

    /// The optimum of J often lies on the boundary of the feasible set (t_f,min = t_f, or a tank
    /// that ends exactly at its reserve). J and the plan compute rho and the fuel by formulas that
    /// round differently, so a point J calls feasible may fail the plan's own test by an ulp. Then
    /// the point is moved, by bisection on the segment towards an anchor the plan accepts (the
    /// point of least rho, else the centre of inverse fuel mass, eq. 17), to the feasible end
    /// nearest the optimum: within ~1e-15 of the formation of it. False, with the point where it
    /// was, when neither anchor is feasible.
    fn pull_inside(&mut self) -> bool {
        let optimum = self.uv;
        let anchors = [
            least_rho(&self.formation).x,
            self.formation.centre_of_inverse_fuel_mass(),
        ];
        let Some(anchor) = anchors.into_iter().find(|&x| {
            self.move_to(x);
            self.rho > 0.0 && self.fixed().is_ok()
        }) else {
            self.move_to(optimum);
            return false;
        };
        let at = |t: f64| {
            [
                optimum[0] + t * (anchor[0] - optimum[0]),
                optimum[1] + t * (anchor[1] - optimum[1]),
            ]
        };
        // Invariant: at(lo) fails, at(hi) is feasible.
        let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
        for _ in 0..FEASIBLE_BISECTIONS {
            let mid = 0.5 * (lo + hi);
            self.move_to(at(mid));
            if self.rho > 0.0 && self.fixed().is_ok() {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        self.move_to(at(hi));
        true
    }

    /// The dynamic point's timing (ACC section 4): t_w from a_max = r_max sqrt(...), with r_max
    /// the largest distance between two spacecraft in the plane and a_max the least tau/M.
    fn dynamic_timing(&self) -> Result<Timing, PlanError> {
        let formation = &self.formation;
        let mut r_max = 0.0_f64;
        for i in 0..formation.len() {
            for j in i + 1..formation.len() {
                r_max = r_max
                    .max((formation.a[i] - formation.a[j]).hypot(formation.b[i] - formation.b[j]));
            }
        }
        let a_max = self
            .spacecraft
            .iter()
            .map(|s| s.max_thrust / s.mass)
            .fold(f64::INFINITY, f64::min);
        let rho_dyn = r_max / a_max;
        let (angle, duration) = (self.rotation.angle, self.rotation.duration);
        let equation = self.equation();
        let k = PulseEquation::k(duration, rho_dyn);
        let tf_min = equation.tf_min(rho_dyn);
        let (c, root_case) =
            equation
                .pulse_fraction(k)
                .map_err(|_| PlanError::DurationTooShort {
                    rotation: self.index,
                    duration,
                    tf_min,
                    at_best_point: false,
                })?;
        Ok(Timing {
            profile: Profile::new(angle, duration, c * duration),
            k,
            root_case,
            tf_min,
            tf_min_recursion: tf_min_by_recursion(angle, rho_dyn).0,
            tf4: equation.tf4(rho_dyn),
            limiting: None,
        })
    }

    /// The dynamic point's flight: the plan is an integration of the model (ACC section 4).
    fn dynamic_flight(
        &self,
        profile: Profile,
        start_time: f64,
        point_velocity: Vector3<f64>,
        integration: Integration,
    ) -> Flight {
        let velocities = vec![Vector3::zeros(); self.spacecraft.len()];
        let run = RotationRun {
            spacecraft: self.spacecraft,
            template: &self.start_positions,
            positions: &self.start_positions,
            velocities: &velocities,
            fuel: &self.fuel_initial,
            axis: self.rotation.axis,
            profile,
            point: self.formation.point(self.uv),
            point_velocity,
            motion: PointMotion::Dynamic(point_gains(self.settings, self.rotation.duration)),
            norm: fuel_norm(self.settings.model),
            tracking: None,
            integration,
            t0: start_time,
            rotation_index: self.index,
            attitude: self.attitude,
            control_period: None,
            feedforward: self.settings.environment,
        };
        let out = run.run();
        Flight {
            fuel_used: (0..out.fuel.len())
                .map(|i| self.fuel_initial[i] - out.fuel[i])
                .collect(),
            fuel_final: out.fuel,
            end_positions: out.positions,
            rotation_point_final: out.point,
            samples: out.samples,
            dry: out.dry,
        }
    }

    /// The plan from its timing and flight.
    fn into_plan(self, start_time: f64, timing: Timing, flight: Flight) -> RotationPlan {
        let in_orbit = self.orbit().map(|o| {
            let objective = (self.settings.cost, self.settings.mu);
            in_orbit(&o, self.spacecraft, self.uv, self.free_uv, objective)
        });
        let squares: f64 = flight.fuel_used.iter().map(|u| u * u).sum();
        let cost =
            squares + self.settings.mu * equalising_term_of(self.settings.cost, &flight.fuel_final);
        let formation = &self.formation;
        RotationPlan {
            index: self.index,
            rotation: Rotation {
                duration: timing.profile.duration,
                ..self.rotation.clone()
            },
            start_time,
            rotation_point: formation.point(self.uv),
            rotation_point_final: flight.rotation_point_final,
            centre_of_inverse_fuel_mass: formation.point(formation.centre_of_inverse_fuel_mass()),
            limiting_spacecraft: timing.limiting.unwrap_or(self.beta),
            distances: self.distances,
            k: timing.k,
            profile: timing.profile,
            root_case: timing.root_case,
            tf_min: timing.tf_min,
            tf_min_recursion: timing.tf_min_recursion,
            tf4: timing.tf4,
            cost,
            fuel_initial: self.fuel_initial,
            fuel_used: flight.fuel_used,
            fuel_final: flight.fuel_final,
            start_positions: self.start_positions,
            end_positions: flight.end_positions,
            evaluations: self.evaluations,
            samples: flight.samples,
            dry: flight.dry,
            attitude: self.attitude,
            in_orbit,
        }
    }
}

/// Minimises J with thrusters over the plane: the global scan and restarted Nelder-Mead, as
/// for the papers' model (the closed forms do not apply; each evaluation integrates the
/// allocated thrust).
fn optimise_thrust(
    formation: &PlanarFormation,
    t: &ThrustRotation,
    settings: &PlanSettings,
) -> Minimum {
    let scale = formation_scale(formation).max(1e-9);
    let tol = 1e-10 * scale;
    let start = formation.centre_of_inverse_fuel_mass();
    let t = t.clone().with_sections();
    let f = |uv: [f64; 2]| t.cost(uv, settings.cost, settings.mu);
    let (lo, hi) = scan_box(&formation.a, &formation.b);
    if scans_globally(settings.search, formation.len()) {
        global_minimum_parallel(&f, lo, hi, start, tol)
    } else {
        nelder_mead_restarted(&mut |uv| f(uv), start, 0.1 * scale, tol)
    }
}

/// The least t_f,min with thrusters over the plane (infinite where a blocked side rules out
/// every point tried).
fn least_tf_min(formation: &PlanarFormation, t: &ThrustRotation) -> f64 {
    let scale = formation_scale(formation).max(1e-9);
    let (lo, hi) = scan_box(&formation.a, &formation.b);
    let start = formation.centre_of_inverse_fuel_mass();
    let t = t.clone().with_sections();
    let f = |uv: [f64; 2]| t.tf_min(uv).unwrap_or(f64::INFINITY);
    global_minimum_parallel(&f, lo, hi, start, 1e-12 * scale).value
}

/// Plans one rotation of the formation `spacecraft` (positions and fuel as they are at its start).
pub fn plan_rotation(
    spacecraft: &[Spacecraft],
    rotation: &Rotation,
    settings: &PlanSettings,
    index: usize,
    start: RotationStart,
    integration: Integration,
) -> Result<RotationPlan, PlanError> {
    let RotationStart {
        time: start_time,
        point: point_start,
        ..
    } = start;
    let mut setup = Setup::new(spacecraft, rotation, settings, index, start)?;
    let (timing, flight) = match settings.model {
        Model::Jgcd | Model::AccFixed => match setup.fixed() {
            Ok(fixed) => fixed,
            Err(e) if setup.at_best_point && setup.pull_inside() => setup.fixed().map_err(|_| e)?,
            Err(e) => return Err(e),
        },
        Model::AccDynamic => {
            let timing = setup.dynamic_timing()?;
            let point_velocity = point_start.map(|(_, v)| v).unwrap_or_else(Vector3::zeros);
            let flight =
                setup.dynamic_flight(timing.profile, start_time, point_velocity, integration);
            (timing, flight)
        }
    };
    Ok(setup.into_plan(start_time, timing, flight))
}

/// Plans a sequence: each rotation starts from the positions and fuel the one before left and
/// re-optimises its rotation point for that fuel (docs/errata.md, item 26).
pub fn plan_sequence(
    scene_name: &str,
    spacecraft: &[Spacecraft],
    rotations: &[Rotation],
    settings: &PlanSettings,
    integration: Integration,
    on_rotation_done: &mut dyn FnMut(usize),
) -> Result<ManeuverPlan, PlanError> {
    let fleet = Fleet::from(spacecraft);
    plan_fleet(
        scene_name,
        &fleet,
        rotations,
        settings,
        integration,
        on_rotation_done,
    )
}

/// [`plan_sequence`] of a shared formation: the plan holds `spacecraft` itself, not a copy, and
/// the formation is copied (to move it and spend its fuel) only when a second rotation follows.
pub fn plan_fleet(
    scene_name: &str,
    spacecraft: &Fleet,
    rotations: &[Rotation],
    settings: &PlanSettings,
    integration: Integration,
    on_rotation_done: &mut dyn FnMut(usize),
) -> Result<ManeuverPlan, PlanError> {
    let mut moved: Option<Vec<Spacecraft>> = None;
    let mut plans = Vec::with_capacity(rotations.len());
    let mut t = 0.0;
    let mut point_state: Option<(Vector3<f64>, Vector3<f64>)> = None;
    let mut attitude = UnitQuaternion::identity();
    for (index, rotation) in rotations.iter().enumerate() {
        let current = moved.as_deref().unwrap_or(spacecraft);
        let plan = plan_rotation(
            current,
            rotation,
            settings,
            index,
            RotationStart {
                time: t,
                point: point_state,
                attitude,
            },
            integration,
        )?;
        attitude = plan.attitude_after();
        if index + 1 < rotations.len() {
            let next = moved.get_or_insert_with(|| spacecraft.to_vec());
            for (i, sc) in next.iter_mut().enumerate() {
                sc.position = plan.end_positions[i];
                sc.fuel = plan.fuel_final[i];
            }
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
        spacecraft: spacecraft.clone(),
        settings: settings.clone(),
        rotations: plans,
    })
}
