//! One rotation flown: the state vector's layout, the RK4 stages of the rigid reference, the dynamic
//! point and the closed loop, the fuel and the tanks that run dry.

use nalgebra::{Unit, UnitQuaternion, Vector3};

use super::body::{Body, allocated, through_thrusters};
use super::hooks::{Dynamics, Hooks, NoNoise, NoiseSource, Truth};
use super::integration::{
    DryEvent, FuelNorm, Integration, PdGains, PointMotion, Sample, SampleSpacecraft, phase_grid,
    rk4_step, thrust_norm,
};
use super::pulses::{PulseTally, Pulses};
use crate::sim::model::Spacecraft;
use crate::sim::orbit::{Environment, Gravity};
use crate::sim::profile::Profile;
use crate::sim::snapshot::Phase;

/// Inputs of one rotation's integration.
pub struct RotationRun<'a> {
    pub spacecraft: &'a [Spacecraft],
    /// Where the rigid template of the formation starts (the plan's positions).
    pub template: &'a [Vector3<f64>],
    /// Actual positions and velocities at the start (the velocities of a formation at rest are zero).
    pub positions: &'a [Vector3<f64>],
    pub velocities: &'a [Vector3<f64>],
    /// Fuel at the start.
    pub fuel: &'a [f64],
    pub axis: Unit<Vector3<f64>>,
    pub profile: Profile,
    pub point: Vector3<f64>,
    pub point_velocity: Vector3<f64>,
    pub motion: PointMotion,
    pub norm: FuelNorm,
    /// None: every spacecraft flies its reference exactly (the planner's model). Some: PD tracking
    /// with thrust saturated at tau_l.
    pub tracking: Option<PdGains>,
    pub integration: Integration,
    /// Absolute time of the rotation's start and its index in the sequence.
    pub t0: f64,
    pub rotation_index: usize,
    /// The body frames turned from the scene's at the rotation's start (thrusters fixed in the
    /// body turn with the planned attitude).
    pub attitude: UnitQuaternion<f64>,
    /// With tracking, the on/off thrusters' control period (s); None: every thruster throttles.
    pub control_period: Option<f64>,
    /// The relative gravity the controller's feedforward pays for (the plan's environment;
    /// the true dynamics are the hooks').
    pub feedforward: Environment,
}

/// What an integrated rotation left behind.
pub struct RotationOutcome {
    pub samples: Vec<Sample>,
    pub dry: Vec<DryEvent>,
    pub positions: Vec<Vector3<f64>>,
    pub velocities: Vec<Vector3<f64>>,
    pub fuel: Vec<f64>,
    pub point: Vector3<f64>,
    pub point_velocity: Vector3<f64>,
    /// Per spacecraft, the largest distance from its reference at the end of any step (m); 0
    /// without tracking, where each spacecraft flies its reference.
    pub worst_tracking: Vec<f64>,
    /// The pulses the on/off thrusters fired.
    pub pulses: PulseTally,
}

/// The integration state's layout: the rotation point's position r_R and velocity v_R, then per
/// spacecraft its template point p, actual position r, actual velocity v and fuel f. Every index
/// into a state vector goes through these offsets (the Monte Carlo lanes use them too).
pub(crate) mod layout {
    /// r_R (3), v_R (3).
    pub const POINT: usize = 0;
    pub const POINT_VELOCITY: usize = 3;
    const HEAD: usize = 6;
    /// p (3), r (3), v (3), f (1) per spacecraft.
    const PER: usize = 10;

    pub const fn len(n: usize) -> usize {
        HEAD + PER * n
    }
    pub const fn template(i: usize) -> usize {
        HEAD + PER * i
    }
    pub const fn position(i: usize) -> usize {
        HEAD + PER * i + 3
    }
    pub const fn velocity(i: usize) -> usize {
        HEAD + PER * i + 6
    }
    pub const fn fuel(i: usize) -> usize {
        HEAD + PER * i + 9
    }
}

/// A read-only view of an integration state (see [`layout`]).
#[derive(Clone, Copy)]
struct State<'a>(&'a [f64]);

impl State<'_> {
    #[inline(always)]
    fn point(self) -> Vector3<f64> {
        v3(self.0, layout::POINT)
    }
    #[inline(always)]
    fn point_velocity(self) -> Vector3<f64> {
        v3(self.0, layout::POINT_VELOCITY)
    }
    #[inline(always)]
    fn template(self, i: usize) -> Vector3<f64> {
        v3(self.0, layout::template(i))
    }
    #[inline(always)]
    fn position(self, i: usize) -> Vector3<f64> {
        v3(self.0, layout::position(i))
    }
    #[inline(always)]
    fn velocity(self, i: usize) -> Vector3<f64> {
        v3(self.0, layout::velocity(i))
    }
    #[inline(always)]
    fn fuel(self, i: usize) -> f64 {
        self.0[layout::fuel(i)]
    }
}

/// A writable view of an integration state or of its derivative (see [`layout`]).
struct StateMut<'a>(&'a mut [f64]);

impl StateMut<'_> {
    #[inline(always)]
    fn set_point(&mut self, v: &Vector3<f64>) {
        put(self.0, layout::POINT, v);
    }
    #[inline(always)]
    fn set_point_velocity(&mut self, v: &Vector3<f64>) {
        put(self.0, layout::POINT_VELOCITY, v);
    }
    #[inline(always)]
    fn set_template(&mut self, i: usize, v: &Vector3<f64>) {
        put(self.0, layout::template(i), v);
    }
    #[inline(always)]
    fn set_position(&mut self, i: usize, v: &Vector3<f64>) {
        put(self.0, layout::position(i), v);
    }
    #[inline(always)]
    fn set_velocity(&mut self, i: usize, v: &Vector3<f64>) {
        put(self.0, layout::velocity(i), v);
    }
    #[inline(always)]
    fn fuel_mut(&mut self, i: usize) -> &mut f64 {
        &mut self.0[layout::fuel(i)]
    }
}

#[inline(always)]
fn v3(y: &[f64], i: usize) -> Vector3<f64> {
    Vector3::new(y[i], y[i + 1], y[i + 2])
}

#[inline(always)]
fn put(y: &mut [f64], i: usize, v: &Vector3<f64>) {
    y[i] = v.x;
    y[i + 1] = v.y;
    y[i + 2] = v.z;
}

/// What every spacecraft of one RK4 stage shares: the axis, w = z phi' and dw/dt = z phi'',
/// and the rotation point's position and velocity (computed once per stage, not per spacecraft).
struct Stage {
    z: Vector3<f64>,
    w: Vector3<f64>,
    dw: Vector3<f64>,
    r_r: Vector3<f64>,
    v_r: Vector3<f64>,
    /// Body frame to scene frame now, where the spacecraft have thrusters.
    body: Option<Body>,
    /// The time in the sequence (s).
    t: f64,
    /// The feedforward's relative gravity now (None in free space).
    gravity: Option<Gravity>,
}

impl RotationRun<'_> {
    /// Whether the spacecraft have thrusters fixed in the body (a scene gives them to every
    /// spacecraft or to none).
    #[inline(always)]
    fn has_thrusters(&self) -> bool {
        self.spacecraft
            .first()
            .is_some_and(|s| s.thrusters.is_some())
    }

    #[inline(always)]
    /// The stage at `t`; the body frame only in a hooked step loop (a flight with thrusters is
    /// hooked, so that the plain flight pays nothing for them).
    fn stage<const HOOKED: bool>(&self, t: f64, phase_acceleration: f64, y: &[f64]) -> Stage {
        let z = self.axis.into_inner();
        Stage {
            z,
            w: z * self.profile.rate_at(t),
            dw: z * phase_acceleration,
            r_r: State(y).point(),
            v_r: State(y).point_velocity(),
            body: (HOOKED && self.has_thrusters())
                .then(|| Body::at(&self.axis, self.profile.angle_at(t), &self.attitude)),
            t: self.t0 + t,
            gravity: self.feedforward.gravity_at(self.t0 + t),
        }
    }

    /// Reference velocity and acceleration of a template point p about the (moving) rotation point:
    /// v = w x (p - r_R), a = dw/dt x (p - r_R) + w x (v - v_R) (docs/errata.md, item 24).
    #[inline(always)]
    fn reference(stage: &Stage, p: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let rel = p - stage.r_r;
        let v = stage.w.cross(&rel);
        let a = stage.dw.cross(&rel) + stage.w.cross(&(v - stage.v_r));
        (v, a)
    }

    /// Spacecraft `sc`'s force `u` as its thrusters fixed in the body give it
    /// ([`through_thrusters`]) and their summed thrust; `u` itself and None without thrusters.
    #[inline(always)]
    fn through_body(
        sc: &Spacecraft,
        stage: &Stage,
        u: Vector3<f64>,
        truly: Option<&[Vector3<f64>]>,
    ) -> (Vector3<f64>, Option<f64>) {
        match (&sc.thrusters, &stage.body) {
            (Some(set), Some(body)) => {
                let (u, summed) = through_thrusters(set, &body.turn, u, truly);
                (u, Some(summed))
            }
            _ => (u, None),
        }
    }

    /// A spacecraft's force (scene frame) and summed thrust from its valves' mean force over
    /// the step (body frame, [`Pulses::force`]); zero once the tank is empty.
    #[inline(always)]
    fn pulsed(
        stage: &Stage,
        (force, summed): (Vector3<f64>, f64),
        fuel: f64,
    ) -> (Vector3<f64>, Option<f64>) {
        match (&stage.body, fuel > 0.0) {
            // The matrix, as the Monte Carlo's lanes turn it.
            (Some(body), true) => (body.matrix * force, Some(summed)),
            _ => (Vector3::zeros(), Some(0.0)),
        }
    }

    /// The controller's decision at the step from `t` (steps of `dt`): each spacecraft with
    /// valves turns its commanded force, allocated, into the period's pulses.
    fn decide_pulses(
        &self,
        pulses: &mut Pulses,
        (t, dt): (f64, f64),
        phase_acceleration: f64,
        (y, noise): (&[f64], &[Draw]),
    ) {
        let stage = self.stage::<true>(t, phase_acceleration, y);
        for (i, sc) in self.spacecraft.iter().enumerate() {
            let (Some(set), Some(body), true) = (&sc.thrusters, &stage.body, pulses.has_valves(i))
            else {
                continue;
            };
            let mass = sc.mass_with(State(y).fuel(i));
            let (u, _) = self.thrust(&stage, y, (i, mass), noise.get(i));
            pulses.decide(i, set.thrusters(), &allocated(set, &body.turn, u), (t, dt));
        }
        pulses.decided(t, dt);
    }

    /// Commanded thrust of spacecraft i (zero when empty) and the template's velocity. The
    /// controller sees the measured state: the true one plus `noise` (position, velocity), and
    /// knows its `mass` (from its fuel gauge, with a dry mass).
    /// The stage's phi'' is that of the phase being integrated: a stage evaluated at the end
    /// of a phase must not see the next phase's value, or RK4 drops to first order.
    #[inline(always)]
    fn thrust(
        &self,
        stage: &Stage,
        y: &[f64],
        (i, mass): (usize, f64),
        noise: Option<&(Vector3<f64>, Vector3<f64>)>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let sc = &self.spacecraft[i];
        let y = State(y);
        let p = y.template(i);
        let (v_ref, a_ref) = Self::reference(stage, &p);
        // In orbit the reference pays for the relative gravity along it.
        let a_ref = match &stage.gravity {
            Some(g) => a_ref - g.acceleration(&p, &v_ref),
            None => a_ref,
        };
        if y.fuel(i) <= 0.0 {
            return (Vector3::zeros(), v_ref);
        }
        let u = match self.tracking {
            None => a_ref * mass,
            Some(g) => {
                let (mut r, mut v) = (y.position(i), y.velocity(i));
                if let Some((dr, dv)) = noise {
                    r += dr;
                    v += dv;
                }
                let u = (a_ref + (p - r) * g.kp + (v_ref - v) * g.kd) * mass;
                let n = u.norm();
                // Thrusters saturate at their own set's boundary (`through_thrusters`).
                if n > sc.max_thrust && sc.thrusters.is_none() {
                    u * (sc.max_thrust / n)
                } else {
                    u
                }
            }
        };
        (u, v_ref)
    }

    /// The rotation point's derivative: still, or the PD law toward r_uf (ACC section 4).
    #[inline(always)]
    fn point_derivative(&self, stage: &Stage, y: &[f64], dy: &mut StateMut) {
        match self.motion {
            PointMotion::Fixed => {
                dy.set_point(&Vector3::zeros());
                dy.set_point_velocity(&Vector3::zeros());
            }
            PointMotion::Dynamic(g) => {
                let r_uf = centre_of_unavailable_fuel_in_state(y, self.spacecraft.len());
                let a = (r_uf - stage.r_r) * g.kp - stage.v_r * g.kd;
                // Motion along z changes nothing (docs/errata.md, item 20): keep the point in its plane.
                let a = a - stage.z * a.dot(&stage.z);
                dy.set_point(&stage.v_r);
                dy.set_point_velocity(&a);
            }
        }
    }

    #[inline(always)]
    fn derivative<const HOOKED: bool>(
        &self,
        t: f64,
        phase_acceleration: f64,
        step: &StepInputs<HOOKED>,
        y: &[f64],
        dy: &mut [f64],
    ) {
        let stage = self.stage::<HOOKED>(t, phase_acceleration, y);
        let mut dy = StateMut(dy);
        self.point_derivative(&stage, y, &mut dy);
        // One spacecraft at a time: the CPU overlaps their chains of square roots and divisions
        // by itself (blocks of thrusts, then fuel rates, measured 5 to 15 % slower).
        for i in 0..self.spacecraft.len() {
            let (u, burn, summed) = self.motion_derivative(&stage, step, y, &mut dy, i);
            *dy.fuel_mut(i) = self.fuel_rate(&stage, y, i, (&u, summed), burn);
        }
    }

    /// Spacecraft i's derivatives of template, position and velocity; returns the delivered
    /// thrust, the burn-rate factor and, with thrusters, the summed thrust of their allocation.
    #[inline(always)]
    fn motion_derivative<const HOOKED: bool>(
        &self,
        stage: &Stage,
        step: &StepInputs<HOOKED>,
        y: &[f64],
        dy: &mut StateMut,
        i: usize,
    ) -> (Vector3<f64>, f64, Option<f64>) {
        let sc = &self.spacecraft[i];
        let state = State(y);
        let (truth, noise, dynamics) = step.of(i);
        let truly = step.thrusters_of(i);
        // A flight as planned has a constant mass (a falling one is hooked).
        let mass = if HOOKED {
            sc.mass_with(state.fuel(i))
        } else {
            sc.mass
        };
        // Valves hold their pulses through the step: no command to compute.
        let ((u, summed), v_ref) = match step.pulses_of(i) {
            Some(force) => (
                Self::pulsed(stage, force, state.fuel(i)),
                Self::reference(stage, &state.template(i)).0,
            ),
            None => {
                let (u, v_ref) = self.thrust(stage, y, (i, mass), noise);
                match HOOKED {
                    true => (Self::through_body(sc, stage, u, truly), v_ref),
                    false => ((u, None), v_ref),
                }
            }
        };
        dy.set_template(i, &v_ref);
        // The dynamics see the delivered thrust and the true mass.
        let (u, mass, burn) = match truth {
            None => (u, mass, sc.burn_rate),
            Some(t) => (
                t.delivered(u),
                t.mass_with(state.fuel(i)),
                sc.burn_rate * t.burn_rate,
            ),
        };
        let v = match self.tracking {
            None => v_ref,
            Some(_) => state.velocity(i),
        };
        dy.set_position(i, &v);
        // One division, not three (the lanes of `montecarlo` keep 1 / mass per run).
        let a = u * (1.0 / mass);
        match dynamics.acceleration(stage.t, &state.position(i), &v) {
            None => dy.set_velocity(i, &a),
            Some(extra) => dy.set_velocity(i, &(a + extra)),
        }
        (u, burn, summed)
    }

    /// df/dt of spacecraft i for delivered thrust `u` (eq. 1; zero once the tank is empty).
    #[inline(always)]
    fn fuel_rate(
        &self,
        stage: &Stage,
        y: &[f64],
        i: usize,
        (u, summed): (&Vector3<f64>, Option<f64>),
        burn: f64,
    ) -> f64 {
        let state = State(y);
        if state.fuel(i) <= 0.0 {
            return 0.0;
        }
        // Thrusters burn their summed thrust (the least-fuel allocation).
        let norm = match (summed, self.norm) {
            (Some(summed), _) => summed,
            // The 2-norm needs no offset from the axis.
            (None, FuelNorm::Euclidean) => u.norm(),
            (None, FuelNorm::AxialRadialTransverse) => {
                let rel = state.position(i) - stage.r_r;
                thrust_norm(self.norm, u, &rel, &stage.z)
            }
        };
        -self.spacecraft[i].gamma * burn * norm
    }

    /// The sample at `t`; a spacecraft with valves shows the mean thrust of the step just flown.
    fn sample(&self, t: f64, y: &[f64], pulses: Option<&Pulses>) -> Sample {
        let n = self.spacecraft.len();
        let stage = self.stage::<true>(t, self.profile.acceleration_at(t), y);
        let spacecraft = (0..n)
            .map(|i| {
                let (state, sc) = (State(y), &self.spacecraft[i]);
                let mass = sc.mass_with(state.fuel(i));
                let (thrust, _) = self.thrust(&stage, y, (i, mass), None);
                let (thrust, _) = match pulses.and_then(|p| p.force(i)) {
                    Some(force) => Self::pulsed(&stage, force, state.fuel(i)),
                    None => Self::through_body(sc, &stage, thrust, None),
                };
                SampleSpacecraft {
                    position: state.position(i),
                    velocity: state.velocity(i),
                    thrust,
                    fuel: state.fuel(i).max(0.0),
                    dry: state.fuel(i) <= 0.0,
                }
            })
            .collect();
        Sample {
            t: self.t0 + t,
            spacecraft,
            rotation_point: State(y).point(),
            rotation_point_velocity: State(y).point_velocity(),
            angle_turned: self.profile.angle_at(t),
            phase: if t >= self.profile.duration {
                Phase::Done
            } else {
                self.profile.phase(t)
            },
        }
    }

    /// Integrates the rotation as planned, in free space, keeping samples.
    pub fn run(&self) -> RotationOutcome {
        self.run_with::<NoNoise>(&Hooks::NONE, None)
    }

    /// Integrates the rotation with `hooks` and, if given, navigation noise drawn once per step.
    pub fn run_with<N: NoiseSource>(
        &self,
        hooks: &Hooks,
        noise: Option<&mut N>,
    ) -> RotationOutcome {
        self.run_into(hooks, noise, None)
    }

    /// [`RotationRun::run_with`], handing each kept sample to `sink` (in order) as soon as the
    /// next one is taken, instead of keeping it (the outcome's `samples` is then empty): a long
    /// rotation of a large formation need not hold its samples. The last sample waits for the
    /// end, which marks it Done.
    pub fn run_into<N: NoiseSource>(
        &self,
        hooks: &Hooks,
        mut noise: Option<&mut N>,
        mut sink: Option<&mut dyn FnMut(Sample)>,
    ) -> RotationOutcome {
        let mut progress = self.start(hooks);
        if noise.is_some() {
            progress.noise = vec![(Vector3::zeros(), Vector3::zeros()); self.spacecraft.len()];
        }
        let every = self.integration.sample_every.max(1);
        // A flight as planned runs a step loop compiled without the hooks' branches (nor a
        // falling mass, nor thrusters fixed in the body).
        let hooked = hooks.truth.is_some()
            || hooks.dynamics != Dynamics::Free
            || noise.is_some()
            || self.has_thrusters()
            || self.spacecraft.iter().any(|s| s.dry_mass.is_some());
        for phase in phase_grid(&self.profile, self.integration.steps.max(3)) {
            let (p, knobs, noise, sink) = (&mut progress, (every, hooks), &mut noise, &mut sink);
            if hooked {
                self.integrate_phase::<N, true>(p, phase, knobs, noise, sink);
            } else {
                self.integrate_phase::<N, false>(p, phase, knobs, noise, sink);
            }
        }
        progress.end_samples_done();
        if let Some(sink) = sink {
            progress.samples.drain(..).for_each(sink);
        }
        self.outcome(progress)
    }

    /// The state at the start (see [`layout`]) and, if kept, the first sample.
    fn start(&self, hooks: &Hooks) -> Progress {
        let record = hooks.record_samples;
        let n = self.spacecraft.len();
        let mut y = vec![0.0; layout::len(n)];
        let mut start = StateMut(&mut y);
        start.set_point(&self.point);
        start.set_point_velocity(&self.point_velocity);
        for i in 0..n {
            start.set_template(i, &self.template[i]);
            start.set_position(i, &self.positions[i]);
            start.set_velocity(i, &self.velocities[i]);
            *start.fuel_mut(i) = self.fuel[i];
        }
        let samples = if record {
            vec![self.sample(0.0, &y, None)]
        } else {
            Vec::new()
        };
        Progress {
            y,
            scratch: Default::default(),
            samples,
            record,
            dry: Vec::new(),
            was_dry: (0..n).map(|i| self.fuel[i] <= 0.0).collect(),
            before: vec![0.0; n],
            worst: vec![0.0; n],
            noise: Vec::new(),
            count: 0,
            pulses: self
                .tracking
                .and(self.control_period)
                .and_then(|period| Pulses::new(self.spacecraft, period, hooks.thrusters)),
        }
    }

    /// RK4 over one phase `(a, b, steps)` of the grid, with that phase's phi'' held fixed (a
    /// stage at the phase's end must not see the next phase's value); samples every `every` steps
    /// and at the phase's end. The navigation noise is drawn once per step and held over its four
    /// stages: RK4 integrates a derivative that is smooth over the step, and noise that changed
    /// from stage to stage would be no function of (t, y) at all.
    fn integrate_phase<N: NoiseSource, const HOOKED: bool>(
        &self,
        p: &mut Progress,
        (a, b, steps): (f64, f64, usize),
        (every, hooks): (usize, &Hooks),
        noise: &mut Option<&mut N>,
        sink: &mut Option<&mut dyn FnMut(Sample)>,
    ) {
        let dt = (b - a) / steps as f64;
        let phase_acceleration = self.profile.acceleration_at(0.5 * (a + b));
        for k in 0..steps {
            let t = a + k as f64 * dt;
            if let Some(source) = noise.as_deref_mut() {
                p.noise.iter_mut().for_each(|slot| *slot = source.draw());
            }
            for (i, b) in p.before.iter_mut().enumerate() {
                *b = State(&p.y).fuel(i);
            }
            if let Some(pulses) = p.pulses.as_mut().filter(|_| HOOKED) {
                if pulses.decides_at(t, dt) {
                    self.decide_pulses(pulses, (t, dt), phase_acceleration, (&p.y, &p.noise));
                }
                pulses.step(t, dt);
            }
            let step = StepInputs::<HOOKED> {
                truth: hooks.truth,
                thrusters: hooks.thrusters,
                dynamics: hooks.dynamics,
                noise: &p.noise,
                pulses: p.pulses.as_ref(),
            };
            let mut f = |t: f64, y: &[f64], dy: &mut [f64]| {
                self.derivative(t, phase_acceleration, &step, y, dy)
            };
            rk4_step(&mut f, t, dt, &mut p.y, &mut p.scratch);
            self.record_dry(p, t, dt);
            // Without tracking every spacecraft is its reference: no error to record.
            if self.tracking.is_some() {
                p.record_tracking();
            }
            p.count += 1;
            let last = k + 1 == steps;
            if p.record && (p.count.is_multiple_of(every) || last) {
                p.samples.push(self.sample(t + dt, &p.y, p.pulses.as_ref()));
                if let Some(sink) = sink.as_deref_mut() {
                    let held = p.samples.len() - 1;
                    p.samples.drain(..held).for_each(&mut *sink);
                }
            }
        }
    }

    /// After the step from t to t + dt: empties each tank that ran out inside the step and
    /// records when, by linear interpolation of its fuel over the step.
    fn record_dry(&self, p: &mut Progress, t: f64, dt: f64) {
        let mut after = StateMut(&mut p.y);
        for i in 0..self.spacecraft.len() {
            let fi = after.fuel_mut(i);
            if !p.was_dry[i] && *fi <= 0.0 {
                let before = p.before[i];
                let s = if before > *fi {
                    before / (before - *fi)
                } else {
                    1.0
                };
                *fi = 0.0;
                p.was_dry[i] = true;
                p.dry.push(DryEvent {
                    spacecraft: i,
                    name: self.spacecraft[i].name.clone(),
                    t: self.t0 + t + s * dt,
                    rotation: self.rotation_index,
                });
            }
        }
    }

    /// The formation, the fuel and the rotation point where the integration ended.
    fn outcome(&self, p: Progress) -> RotationOutcome {
        let n = self.spacecraft.len();
        let end = State(&p.y);
        let positions = (0..n).map(|i| end.position(i)).collect();
        let velocities = (0..n)
            .map(|i| match self.tracking {
                // The planner's formation stops exactly.
                None => Vector3::zeros(),
                Some(_) => end.velocity(i),
            })
            .collect();
        RotationOutcome {
            samples: p.samples,
            dry: p.dry,
            positions,
            velocities,
            fuel: (0..n).map(|i| end.fuel(i).max(0.0)).collect(),
            point: end.point(),
            point_velocity: end.point_velocity(),
            worst_tracking: p.worst.iter().map(|w| w.sqrt()).collect(),
            pulses: p.pulses.map_or_else(PulseTally::none, |p| p.tally),
        }
    }
}

/// What `RotationRun::run` carries from step to step: the state and RK4's scratch, the samples
/// and dry events so far, which tanks are empty, each tank's fuel before the current step, and
/// the steps taken; whether samples are kept, each spacecraft's largest squared distance from its
/// reference so far, this step's navigation noise (empty without noise) and the valves.
struct Progress {
    y: Vec<f64>,
    scratch: [Vec<f64>; 5],
    samples: Vec<Sample>,
    record: bool,
    dry: Vec<DryEvent>,
    was_dry: Vec<bool>,
    before: Vec<f64>,
    worst: Vec<f64>,
    noise: Vec<(Vector3<f64>, Vector3<f64>)>,
    count: usize,
    /// The on/off thrusters' valves (None: every thruster throttles).
    pulses: Option<Pulses>,
}

/// What the derivative reads besides the state. Without `HOOKED` it reads none of it: every
/// spacecraft as planned, free space, no noise, known when the step loop is compiled.
struct StepInputs<'a, const HOOKED: bool> {
    truth: Option<&'a [Truth]>,
    thrusters: Option<&'a [Vec<Vector3<f64>>]>,
    dynamics: Dynamics,
    noise: &'a [Draw],
    pulses: Option<&'a Pulses>,
}

/// One spacecraft's position and velocity noise for a step.
type Draw = (Vector3<f64>, Vector3<f64>);

impl<const HOOKED: bool> StepInputs<'_, HOOKED> {
    /// Spacecraft i's truth and noise, and the dynamics.
    #[inline(always)]
    fn of(&self, i: usize) -> (Option<&Truth>, Option<&Draw>, Dynamics) {
        if !HOOKED {
            return (None, None, Dynamics::Free);
        }
        (self.truth.map(|t| &t[i]), self.noise.get(i), self.dynamics)
    }

    /// Spacecraft i's valves' mean force (body frame) and summed thrust over the step, where
    /// it has valves.
    #[inline(always)]
    fn pulses_of(&self, i: usize) -> Option<(Vector3<f64>, f64)> {
        if !HOOKED {
            return None;
        }
        self.pulses.and_then(|p| p.force(i))
    }

    /// Spacecraft i's true thruster directions, where they are drawn.
    #[inline(always)]
    fn thrusters_of(&self, i: usize) -> Option<&[Vector3<f64>]> {
        if !HOOKED {
            return None;
        }
        self.thrusters.map(|t| &t[i][..])
    }
}

impl Progress {
    /// Each spacecraft's squared distance from its reference (the template) after a step. The
    /// largest square is rooted once at the end: sqrt is monotonic and correctly rounded, so that
    /// is the largest distance to the bit.
    fn record_tracking(&mut self) {
        let y = State(&self.y);
        for (i, w) in self.worst.iter_mut().enumerate() {
            *w = w.max((y.position(i) - y.template(i)).norm_squared());
        }
    }

    /// The final sample's phase is Done and it shows no thrust.
    fn end_samples_done(&mut self) {
        if let Some(s) = self.samples.last_mut() {
            s.phase = Phase::Done;
            s.spacecraft
                .iter_mut()
                .for_each(|sc| sc.thrust = Vector3::zeros());
        }
    }
}

/// `centre_of_unavailable_fuel` of the actual positions and fuel in an integration state, with the
/// same operations in the same order, without collecting them (it runs four times per RK4 step).
#[inline(always)]
fn centre_of_unavailable_fuel_in_state(y: &[f64], n: usize) -> Vector3<f64> {
    let y = State(y);
    let (mut empty_sum, mut empty) = (Vector3::zeros(), 0usize);
    for i in 0..n {
        if y.fuel(i) <= 0.0 {
            empty_sum += y.position(i);
            empty += 1;
        }
    }
    if empty > 0 {
        return empty_sum / empty as f64;
    }
    let (mut s, mut w) = (Vector3::zeros(), 0.0);
    for i in 0..n {
        let (p, f) = (y.position(i), y.fuel(i));
        s += p / f;
        w += 1.0 / f;
    }
    s / w
}
