//! Monte Carlo runs flown [`LANES`] at a time: the RK4 closed loop of `engine::RotationRun`, with
//! every state component held as one value per run ([`Wide`]). The runs share the plan, so the
//! step grid, the axis, phi' and phi'' of each stage are the same in every lane; what differs
//! (drawn errors, noise, dry tanks, saturation) is per lane, the scalar engine's branches taken as
//! masks. Each lane performs exactly the scalar engine's operations in its order, so a run gives
//! the same bits here as in `fly_run` (tests/montecarlo_lanes.rs checks it).

mod carry;
mod lanewise;
mod noise;
mod valves;

use nalgebra::Vector3;

use super::super::closed_loop::{FlightEnd, FlightStart, SimulationOptions};
use super::super::dispersion::{NavNoise, RunErrors, draw_run};
use super::super::engine::pulses::{PulseTally, Pulses, flies_pulses};
use super::super::engine::{
    Body, DryEvent, Dynamics, FuelNorm, PdGains, PointMotion, allocated, layout, phase_grid,
};
use super::super::model::{Model, Spacecraft};
use super::super::plan::{ManeuverPlan, RotationPlan, fuel_norm, point_gains};
use super::super::profile::Profile;
use super::record::{RunRecord, record};
use super::spec::MonteCarloSpec;
use super::wide::{LANES, M3, Mask, V3, Wide};
use carry::{Carry, LaneTruth};
use lanewise::{Input, Staged, flat, flat_mut, hill, saturate, thrust_norm};
use noise::{draw_noise, noise_of};
use valves::LaneValves;
pub use valves::flies_in_lanes;

/// The instruction sets the step loop is compiled for. Each performs the same operations, so
/// each gives the same bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Simd {
    /// The target's baseline (SSE2 on x86-64).
    Baseline,
    /// Two registers per [`Wide`].
    Avx2,
    /// AVX-512 F, DQ and VL: one register per [`Wide`], and masks in mask registers.
    Avx512,
}

impl Simd {
    /// Every one this CPU can run, narrowest first.
    pub fn available() -> Vec<Simd> {
        let mut all = vec![Simd::Baseline];
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::is_x86_feature_detected as has;
            if has!("avx2") {
                all.push(Simd::Avx2);
            }
            if has!("avx512f") && has!("avx512dq") && has!("avx512vl") {
                all.push(Simd::Avx512);
            }
        }
        all
    }

    /// The widest this CPU has: the fastest (docs/performance.md).
    pub fn widest() -> Simd {
        static WIDEST: std::sync::OnceLock<Simd> = std::sync::OnceLock::new();
        *WIDEST.get_or_init(|| {
            *Simd::available()
                .last()
                .expect("the baseline is always there")
        })
    }
}

/// Flies `runs` (at most [`LANES`]) of the plan side by side, each as `fly_run` would, with the
/// step loop compiled for `simd` (one of [`Simd::available`]), and gives their records in the
/// order of `runs`.
pub fn fly_batch(
    plan: &ManeuverPlan,
    options: &SimulationOptions,
    spec: &MonteCarloSpec,
    runs: &[u64],
    simd: Simd,
) -> Vec<RunRecord> {
    let mut flight = LaneFlight::new(&plan.spacecraft, spec, runs);
    flight.fly(plan, options, spec.dynamics, simd);
    (0..runs.len())
        .map(|l| record(plan, runs[l], flight.start(l), &flight.end(l)))
        .collect()
}

/// Runs flown side by side, plan after plan, each plan from where the last left the lanes (a
/// campaign's retargets): every lane as `closed_loop::fly_rotations` flies the run, bit for bit.
pub struct LaneFlight {
    errors: Vec<RunErrors>,
    carry: Carry,
    /// Each lane's navigation noise, a stream every plan flown goes on consuming.
    noise: Vec<NavNoise>,
    runs: usize,
}

impl LaneFlight {
    /// `runs` (1 to [`LANES`]) with their errors drawn for `spacecraft`, at their drawn start.
    /// Spare lanes fly the last run again.
    pub fn new(spacecraft: &[Spacecraft], spec: &MonteCarloSpec, runs: &[u64]) -> Self {
        assert!(!runs.is_empty() && runs.len() <= LANES);
        let mut errors: Vec<RunErrors> = (0..LANES)
            .map(|l| {
                let run = runs[l.min(runs.len() - 1)];
                draw_run(&spec.dispersions, spacecraft, spec.seed, run)
            })
            .collect();
        let carry = Carry::start(&errors, spacecraft.len());
        let noise = errors.iter_mut().filter_map(|e| e.noise.take()).collect();
        LaneFlight {
            errors,
            carry,
            noise,
            runs: runs.len(),
        }
    }

    /// Flies every rotation of `plan` on from where the lanes are, under `dynamics`, with the
    /// step loop compiled for `simd`.
    pub fn fly(
        &mut self,
        plan: &ManeuverPlan,
        options: &SimulationOptions,
        dynamics: Dynamics,
        simd: Simd,
    ) {
        assert!(
            Simd::available().contains(&simd),
            "{simd:?} is not on this CPU"
        );
        assert!(
            flies_in_lanes(plan, options, dynamics),
            "throttled thrusters and time-varying orbits fly on the scalar engine"
        );
        let LaneFlight {
            errors,
            carry,
            noise,
            ..
        } = self;
        let truth: Vec<LaneTruth> = (0..plan.spacecraft.len())
            .map(|i| LaneTruth::new(&plan.spacecraft[i], i, errors))
            .collect();
        // Every lane has noise or none does: the sigmas are the job's.
        let mut noise = (noise.len() == LANES).then_some(&mut noise[..]);
        let truly: [Option<&[Vec<Vector3<f64>>]>; LANES] = std::array::from_fn(|l| {
            (!errors[l].thrusters.is_empty()).then(|| &errors[l].thrusters[..])
        });
        // In lanes, thrusters are on/off ones with a control period (`flies_in_lanes`).
        let period = options
            .control_period
            .filter(|_| flies_pulses(&plan.spacecraft));
        for r in &plan.rotations {
            let mut rotation = LaneRotation::new(plan, r, options, dynamics, &truth);
            rotation.valves = period.map(|period| LaneValves {
                axis: r.rotation.axis,
                attitude: r.attitude,
                period,
                truly,
            });
            rotation.fly(carry, noise.as_deref_mut(), simd);
        }
    }

    /// How many of the lanes fly runs asked for (the rest repeat the last).
    pub fn runs(&self) -> usize {
        self.runs
    }

    /// Where lane `l` started: its run's drawn start.
    pub fn start(&self, l: usize) -> &FlightStart {
        &self.errors[l].start
    }

    /// Lane `l` as the scalar flight's end of what was flown since the start or [`Self::restart`].
    pub fn end(&self, l: usize) -> FlightEnd {
        self.carry.end(l)
    }

    /// The next plan is a new flight from where the lanes are, as `fly_rotations` starts one
    /// from a flight's end: no dry tank, tracking error or pulse counted yet, and the rotation
    /// point where that plan puts it.
    pub fn restart(&mut self) {
        let c = &mut self.carry;
        c.point = None;
        c.dry.iter_mut().for_each(Vec::clear);
        c.worst.iter_mut().for_each(|w| *w = Wide::ZERO);
        c.pulses = [PulseTally::none(); LANES];
    }
}

/// One rotation of the plan, as `closed_loop::fly_rotations` sets it up.
struct LaneRotation<'a> {
    /// With on/off thrusters.
    valves: Option<LaneValves<'a>>,
    spacecraft: &'a [Spacecraft],
    truth: &'a [LaneTruth],
    z: Vector3<f64>,
    profile: Profile,
    motion: PointMotion,
    norm: FuelNorm,
    gains: PdGains,
    dynamics: Dynamics,
    /// The mean motion of the Hill frame the plan's feedforward pays for (None: free space).
    feedforward: Option<f64>,
    steps: usize,
    /// Fixed point: where it is and the template's start (the same in every lane).
    fixed: Option<(Vector3<f64>, &'a [Vector3<f64>])>,
    dynamic_start: Vector3<f64>,
    t0: f64,
    rotation_index: usize,
}

/// What every spacecraft of one RK4 stage shares (w = z phi', dw/dt = z phi'') and the rotation
/// point in each lane.
struct Stage {
    z: V3,
    w: V3,
    dw: V3,
    r_r: V3,
    v_r: V3,
    /// The reference of a fixed point is the same in every lane: w and dw/dt as one vector.
    shared: Option<(Vector3<f64>, Vector3<f64>)>,
}

/// The integration's state and scratch for one rotation.
struct Progress {
    y: Vec<Wide>,
    k: [Vec<Wide>; 4],
    was_dry: Vec<Mask>,
    before: Vec<Wide>,
    /// This step's navigation noise: per spacecraft, position then velocity ([`noise_of`]).
    noise: Vec<Wide>,
    /// The lanes (bit l for lane l) of each of this step's noise draws that the fast path
    /// rejected.
    rejected: Vec<u8>,
    /// With on/off thrusters: each lane's valves, and per spacecraft the step's mean force
    /// (body frame) and summed thrust in every lane.
    pulses: Vec<Pulses>,
    forces: Vec<(V3, Wide)>,
}

impl<'a> LaneRotation<'a> {
    fn new(
        plan: &'a ManeuverPlan,
        r: &'a RotationPlan,
        options: &SimulationOptions,
        dynamics: Dynamics,
        truth: &'a [LaneTruth],
    ) -> Self {
        let duration = r.profile.duration;
        let rate = plan.settings.environment.largest_rate();
        let gains =
            PdGains::tracking_in(duration, rate).with(options.tracking_kp, options.tracking_kd);
        let (motion, fixed) = match plan.settings.model {
            Model::AccDynamic => (
                PointMotion::Dynamic(point_gains(&plan.settings, duration)),
                None,
            ),
            _ => (
                PointMotion::Fixed,
                Some((r.rotation_point, &r.start_positions[..])),
            ),
        };
        LaneRotation {
            valves: None,
            spacecraft: &plan.spacecraft,
            truth,
            z: r.rotation.axis.into_inner(),
            profile: r.profile,
            motion,
            norm: fuel_norm(plan.settings.model),
            gains,
            dynamics,
            feedforward: match Dynamics::of(&plan.settings.environment) {
                Dynamics::Hill { mean_motion } => Some(mean_motion),
                _ => None,
            },
            steps: options.integration.steps.max(3),
            fixed,
            dynamic_start: r.rotation_point,
            t0: r.start_time,
            rotation_index: r.index,
        }
    }

    /// The start state (`RotationRun::start` with `fly_rotations`' choice of point and template).
    fn start(&self, c: &Carry) -> Progress {
        let n = self.spacecraft.len();
        let mut y = vec![Wide::ZERO; layout::len(n)];
        let (point, point_velocity) = match (self.fixed, c.point) {
            (Some((p, _)), _) => (V3::splat(&p), V3::ZERO),
            (None, Some(state)) => state,
            (None, None) => (V3::splat(&self.dynamic_start), V3::ZERO),
        };
        point.put(&mut y, layout::POINT);
        point_velocity.put(&mut y, layout::POINT_VELOCITY);
        for i in 0..n {
            let template = match self.fixed {
                Some((_, start)) => V3::splat(&start[i]),
                None => c.positions[i],
            };
            template.put(&mut y, layout::template(i));
            c.positions[i].put(&mut y, layout::position(i));
            c.velocities[i].put(&mut y, layout::velocity(i));
            y[layout::fuel(i)] = c.fuel[i];
        }
        let len = y.len();
        Progress {
            y,
            k: std::array::from_fn(|_| vec![Wide::ZERO; len]),
            was_dry: c.fuel.iter().map(|f| f.le(0.0)).collect(),
            before: vec![Wide::ZERO; n],
            noise: vec![Wide::ZERO; 6 * n],
            rejected: vec![0; 6 * n],
            pulses: match &self.valves {
                Some(v) => (0..LANES)
                    .filter_map(|l| Pulses::new(self.spacecraft, v.period, v.truly[l]))
                    .collect(),
                None => Vec::new(),
            },
            forces: vec![(V3::ZERO, Wide::ZERO); n],
        }
    }

    /// Integrates the rotation and leaves its end in `c` (`RotationRun::outcome`).
    fn fly(&self, c: &mut Carry, noise: Option<&mut [NavNoise]>, simd: Simd) {
        let mut p = self.start(c);
        self.integrate(&mut p, c, noise, simd);
        for (tally, pulses) in c.pulses.iter_mut().zip(&p.pulses) {
            tally.add(&pulses.tally);
        }
        let n = self.spacecraft.len();
        for i in 0..n {
            c.positions[i] = V3::at(&p.y, layout::position(i));
            c.velocities[i] = V3::at(&p.y, layout::velocity(i));
            c.fuel[i] = p.y[layout::fuel(i)].max(Wide::ZERO);
        }
        c.point = Some((
            V3::at(&p.y, layout::POINT),
            V3::at(&p.y, layout::POINT_VELOCITY),
        ));
    }

    /// The step loop compiled for `simd`: the same operations in wider registers, no FMA. A
    /// falling mass takes a copy of its own, compiled once for the baseline instruction set (the
    /// same bits on every set; a second and third copy would cost build time, not bits).
    fn integrate(
        &self,
        p: &mut Progress,
        c: &mut Carry,
        noise: Option<&mut [NavNoise]>,
        simd: Simd,
    ) {
        if self.truth.iter().any(|t| t.dry_mass.is_some()) {
            return self.integrate_body::<false, true>(p, c, noise);
        }
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = "avx512f,avx512dq,avx512vl")]
            fn avx512(
                r: &LaneRotation,
                p: &mut Progress,
                c: &mut Carry,
                noise: Option<&mut [NavNoise]>,
            ) {
                r.integrate_body::<true, false>(p, c, noise)
            }
            #[target_feature(enable = "avx2")]
            fn avx2(
                r: &LaneRotation,
                p: &mut Progress,
                c: &mut Carry,
                noise: Option<&mut [NavNoise]>,
            ) {
                r.integrate_body::<false, false>(p, c, noise)
            }
            match simd {
                // SAFETY: `fly_batch` takes only a `Simd` the CPU has (`Simd::available`).
                Simd::Avx512 => return unsafe { avx512(self, p, c, noise) },
                // SAFETY: as above.
                Simd::Avx2 => return unsafe { avx2(self, p, c, noise) },
                Simd::Baseline => {}
            }
        }
        self.integrate_body::<false, false>(p, c, noise)
    }

    /// Each spacecraft's largest distance from its template so far.
    #[inline(always)]
    fn track(&self, p: &Progress, c: &mut Carry) {
        for i in 0..self.spacecraft.len() {
            let off = V3::at(&p.y, layout::position(i)) - V3::at(&p.y, layout::template(i));
            // The largest square, rooted at the end: sqrt is monotonic and correctly rounded,
            // so this is the largest norm, bit for bit, with one square root a run.
            c.worst[i] = c.worst[i].max(off.dot(off));
        }
    }

    /// `RotationRun::integrate_phase` over every phase: phi'' fixed per phase, the noise drawn
    /// once per step and held over its four stages.
    #[inline(always)]
    fn integrate_body<const AVX512: bool, const FALLING: bool>(
        &self,
        p: &mut Progress,
        c: &mut Carry,
        mut noise: Option<&mut [NavNoise]>,
    ) {
        let n = self.spacecraft.len();
        for (a, b, steps) in phase_grid(&self.profile, self.steps) {
            let dt = (b - a) / steps as f64;
            let phase_acceleration = self.profile.acceleration_at(0.5 * (a + b));
            for k in 0..steps {
                let t = a + k as f64 * dt;
                if let Some(sources) = noise.as_deref_mut() {
                    draw_noise::<AVX512>(sources, &mut p.noise, &mut p.rejected);
                }
                for i in 0..n {
                    p.before[i] = p.y[layout::fuel(i)];
                }
                if self.valves.is_some() {
                    self.open_valves::<FALLING>(p, (t, dt), phase_acceleration, noise.is_some());
                }
                self.rk4::<FALLING>(p, t, dt, phase_acceleration, noise.is_some());
                self.record_dry(p, c, t, dt);
                self.track(p, c);
            }
        }
    }

    /// `RotationRun::decide_pulses` in every lane where the controller decides at the step
    /// from `t`, then each lane's mean forces over the step, gathered.
    #[inline(never)]
    fn open_valves<const FALLING: bool>(
        &self,
        p: &mut Progress,
        (t, dt): (f64, f64),
        phase_acceleration: f64,
        noisy: bool,
    ) {
        let Some(valves) = &self.valves else {
            return;
        };
        if p.pulses[0].decides_at(t, dt) {
            let stage = self.stage(t, phase_acceleration, &p.y[..]);
            let body = Body::at(&valves.axis, self.profile.angle_at(t), &valves.attitude).turn;
            for (i, sc) in self.spacecraft.iter().enumerate() {
                let Some(set) = &sc.thrusters else { continue };
                let noise = noisy.then(|| noise_of(&p.noise, i));
                let b = self.basics::<FALLING>(&stage, &p.y[..], i);
                let u = self.command(&b, noise);
                for (l, pulses) in p.pulses.iter_mut().enumerate() {
                    let u = if b.dry.lane(l) {
                        Vector3::zeros()
                    } else {
                        u.lane(l)
                    };
                    pulses.decide(i, set.thrusters(), &allocated(set, &body, u), (t, dt));
                }
            }
            p.pulses.iter_mut().for_each(|v| v.decided(t, dt));
        }
        for (l, pulses) in p.pulses.iter_mut().enumerate() {
            if !pulses.step(t, dt) {
                continue;
            }
            for (i, (force, summed)) in p.forces.iter_mut().enumerate() {
                let (f, s) = pulses.force(i).unwrap_or((Vector3::zeros(), 0.0));
                force.set_lane(l, &f);
                summed.0[l] = s;
            }
        }
    }

    /// `engine::rk4_step`: the same stage inputs and the same weighted sum; two derivative call
    /// sites (the state, then y + h k), each large once inlined.
    #[inline(always)]
    fn rk4<const FALLING: bool>(
        &self,
        p: &mut Progress,
        t: f64,
        dt: f64,
        phase_acceleration: f64,
        noisy: bool,
    ) {
        let half = 0.5 * dt;
        let times = [t, t + 0.5 * dt, t + 0.5 * dt, t + dt];
        let weights = [0.0, half, half, dt];
        let noise = (if noisy { Some(&p.noise[..]) } else { None }, &p.forces[..]);
        self.derivative::<FALLING>(times[0], phase_acceleration, &p.y[..], &mut p.k[0], noise);
        for s in 1..4 {
            let (done, rest) = p.k.split_at_mut(s);
            // y + h k is computed where the derivative reads it, not stored first.
            let input = Staged {
                y: &p.y,
                k: &done[s - 1],
                h: Wide::splat(weights[s]),
            };
            self.derivative::<FALLING>(times[s], phase_acceleration, input, &mut rest[0], noise);
        }
        let sixth = dt / 6.0;
        let [k1, k2, k3, k4] = &p.k;
        let (k1, k2, k3, k4) = (flat(k1), flat(k2), flat(k3), flat(k4));
        for ((((yi, &a), &b), &c), &d) in flat_mut(&mut p.y)
            .iter_mut()
            .zip(k1)
            .zip(k2)
            .zip(k3)
            .zip(k4)
        {
            *yi += sixth * (a + 2.0 * b + 2.0 * c + d);
        }
    }

    #[inline(always)]
    fn derivative<const FALLING: bool>(
        &self,
        t: f64,
        acc: f64,
        y: impl Input,
        dy: &mut [Wide],
        (noise, forces): (Option<&[Wide]>, &[(V3, Wide)]),
    ) {
        let stage = self.stage(t, acc, y);
        self.point_derivative(&stage, y, dy);
        // Valves hold their pulses over the step: their force, turned with the body.
        let body = self
            .valves
            .as_ref()
            .map(|v| M3::splat(&Body::at(&v.axis, self.profile.angle_at(t), &v.attitude).matrix));
        // One mean force per spacecraft (`Progress::forces`).
        for (i, &force) in forces.iter().enumerate() {
            let noise = noise.map(|all| noise_of(all, i));
            let pulsed = body.as_ref().map(|b| (b, force));
            self.spacecraft_derivative::<FALLING>(&stage, y, dy, i, (noise, pulsed));
        }
    }

    /// The stage at `t` with phi'' = `acc`.
    #[inline(always)]
    fn stage(&self, t: f64, acc: f64, y: impl Input) -> Stage {
        let z = self.z;
        let (w, dw) = (z * self.profile.rate_at(t), z * acc);
        Stage {
            z: V3::splat(&z),
            w: V3::splat(&w),
            dw: V3::splat(&dw),
            r_r: y.v3(layout::POINT),
            v_r: y.v3(layout::POINT_VELOCITY),
            shared: self.fixed.map(|_| (w, dw)),
        }
    }

    /// `RotationRun::point_derivative` with `centre_of_unavailable_fuel_in_state` per lane.
    #[inline(always)]
    fn point_derivative(&self, stage: &Stage, y: impl Input, dy: &mut [Wide]) {
        let PointMotion::Dynamic(g) = self.motion else {
            V3::ZERO.put(dy, layout::POINT);
            V3::ZERO.put(dy, layout::POINT_VELOCITY);
            return;
        };
        let n = self.spacecraft.len();
        let (mut empty_sum, mut empty) = (V3::ZERO, Wide::ZERO);
        let (mut s, mut w) = (V3::ZERO, Wide::ZERO);
        let one = Wide::splat(1.0);
        for i in 0..n {
            let (p, f) = (y.v3(layout::position(i)), y.at(layout::fuel(i)));
            let dry = f.le(0.0);
            empty_sum = V3::select(dry, empty_sum + p, empty_sum);
            empty = Wide::select(dry, empty + one, empty);
            s = s + p / f;
            w = w + one / f;
        }
        let r_uf = V3::select(empty.gt(0.0), empty_sum / empty, s / w);
        let a = (r_uf - stage.r_r) * Wide::splat(g.kp) - stage.v_r * Wide::splat(g.kd);
        // Motion along z changes nothing (docs/errata.md, item 20): keep the point in its plane.
        let a = a - stage.z * a.dot(stage.z);
        stage.v_r.put(dy, layout::POINT);
        a.put(dy, layout::POINT_VELOCITY);
    }

    /// What spacecraft i's derivative and its controller read in every lane: its state, its
    /// reference, and the controller's and the true 1 / mass. With a falling mass: the
    /// controller's from its fuel gauge, the true one from the true dry mass (the scalar
    /// engine's operations).
    #[inline(always)]
    fn basics<const FALLING: bool>(&self, stage: &Stage, y: impl Input, i: usize) -> Basics {
        let (sc, truth) = (&self.spacecraft[i], &self.truth[i]);
        let p = y.v3(layout::template(i));
        let f = y.at(layout::fuel(i));
        let (v_ref, a_ref) = reference(stage, p);
        // `RotationRun::thrust`: in orbit the reference pays for the relative gravity.
        let a_ref = match self.feedforward {
            Some(n) => a_ref - hill(n, p, v_ref),
            None => a_ref,
        };
        let (mass, inverse_mass) = match truth.dry_mass {
            Some(true_dry) if FALLING => {
                let fuel = f.max(Wide::ZERO);
                let dry = Wide::splat(sc.dry_mass.unwrap_or(0.0));
                (dry + fuel, Wide::splat(1.0) / (true_dry + fuel))
            }
            _ => (Wide::splat(sc.mass), truth.inverse_mass),
        };
        Basics {
            p,
            r: y.v3(layout::position(i)),
            v: y.v3(layout::velocity(i)),
            dry: f.le(0.0),
            v_ref,
            a_ref,
            mass,
            inverse_mass,
        }
    }

    /// The PD tracking law of the measured state (`RotationRun::thrust`, before saturation).
    #[inline(always)]
    fn command(&self, b: &Basics, noise: Option<[V3; 2]>) -> V3 {
        let (rm, vm) = match noise {
            Some([dr, dv]) => (b.r + dr, b.v + dv),
            None => (b.r, b.v),
        };
        let g = self.gains;
        (b.a_ref + (b.p - rm) * Wide::splat(g.kp) + (b.v_ref - vm) * Wide::splat(g.kd)) * b.mass
    }

    /// `RotationRun::thrust`, `motion_derivative` and `fuel_rate` of spacecraft i in every lane;
    /// with valves (`pulsed`: the body frame now, and the step's mean force in the body frame
    /// and summed thrust) their force in place of the command.
    #[inline(always)]
    fn spacecraft_derivative<const FALLING: bool>(
        &self,
        stage: &Stage,
        y: impl Input,
        dy: &mut [Wide],
        i: usize,
        (noise, pulsed): (Option<[V3; 2]>, Option<Valved>),
    ) {
        let (sc, truth) = (&self.spacecraft[i], &self.truth[i]);
        let b = self.basics::<FALLING>(stage, y, i);
        let (u, summed) = match pulsed {
            // PD tracking, saturated at tau_l, none from an empty tank.
            None => {
                let u = saturate(self.command(&b, noise), sc.max_thrust);
                (V3::select(b.dry, V3::ZERO, u), None)
            }
            Some((body, (force, summed))) => {
                (V3::select(b.dry, V3::ZERO, body.mul(force)), Some(summed))
            }
        };
        b.v_ref.put(dy, layout::template(i));
        // The dynamics see the delivered thrust and the true mass.
        let u = truth.delivered(u);
        b.v.put(dy, layout::position(i));
        let a = u * b.inverse_mass;
        let a = match self.dynamics {
            Dynamics::Free => a,
            Dynamics::Hill { mean_motion } => a + hill(mean_motion, b.r, b.v),
            // `fly_batch` refuses these (`flies_in_lanes`): the scalar engine flies them.
            Dynamics::Orbit(_) => a,
        };
        a.put(dy, layout::velocity(i));
        let norm = match (summed, self.norm) {
            (Some(summed), _) => summed,
            (None, FuelNorm::Euclidean) => u.norm(),
            (None, FuelNorm::AxialRadialTransverse) => thrust_norm(u, b.r - stage.r_r, stage.z),
        };
        dy[layout::fuel(i)] = Wide::select(b.dry, Wide::ZERO, truth.burn * norm);
    }

    /// `RotationRun::record_dry` per lane.
    fn record_dry(&self, p: &mut Progress, c: &mut Carry, t: f64, dt: f64) {
        for i in 0..self.spacecraft.len() {
            let fuel = &mut p.y[layout::fuel(i)];
            if !fuel.le(0.0).any() {
                continue;
            }
            for l in 0..LANES {
                let fi = &mut fuel.0[l];
                if !p.was_dry[i].lane(l) && *fi <= 0.0 {
                    let before = p.before[i].0[l];
                    let s = if before > *fi {
                        before / (before - *fi)
                    } else {
                        1.0
                    };
                    *fi = 0.0;
                    p.was_dry[i].set(l, true);
                    c.dry[l].push(DryEvent {
                        spacecraft: i,
                        name: self.spacecraft[i].name.clone(),
                        t: self.t0 + t + s * dt,
                        rotation: self.rotation_index,
                    });
                }
            }
        }
    }
}

/// What [`LaneRotation::basics`] reads for one spacecraft in every lane.
struct Basics {
    p: V3,
    r: V3,
    v: V3,
    dry: Mask,
    v_ref: V3,
    a_ref: V3,
    mass: Wide,
    inverse_mass: Wide,
}

/// `RotationRun::reference`: the template point's velocity and acceleration about the (moving)
/// rotation point (docs/errata.md, item 24). About a fixed point the template, the point and so
/// the reference are the same in every lane (the same operations on the same values): computed
/// once, as the scalar engine computes it, and copied into each lane.
#[inline(always)]
fn reference(stage: &Stage, p: V3) -> (V3, V3) {
    if let Some((w, dw)) = stage.shared {
        let rel = p.lane(0) - stage.r_r.lane(0);
        let v = w.cross(&rel);
        let a = dw.cross(&rel) + w.cross(&(v - stage.v_r.lane(0)));
        return (V3::splat(&v), V3::splat(&a));
    }
    let rel = p - stage.r_r;
    let v = stage.w.cross(rel);
    let a = stage.dw.cross(rel) + stage.w.cross(v - stage.v_r);
    (v, a)
}

/// With valves: the body frame now (splatted), the step's mean force in the body frame and the
/// summed thrust.
type Valved<'m> = (&'m M3, (V3, Wide));
