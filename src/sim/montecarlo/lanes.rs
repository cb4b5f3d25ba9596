//! Monte Carlo runs flown [`LANES`] at a time: the RK4 closed loop of `engine::RotationRun`, with
//! every state component held as one value per run ([`Wide`]). The runs share the plan, so the
//! step grid, the axis, phi' and phi'' of each stage are the same in every lane; what differs
//! (drawn errors, noise, dry tanks, saturation) is per lane, the scalar engine's branches taken as
//! masks. Each lane performs exactly the scalar engine's operations in its order, so a run gives
//! the same bits here as in `fly_run` (tests/montecarlo_lanes.rs checks it).

use nalgebra::Vector3;

use super::super::closed_loop::{FlightEnd, SimulationOptions};
use super::super::dispersion::{NavNoise, NoiseWords, RunErrors, draw_run};
use super::super::engine::{
    DryEvent, Dynamics, FuelNorm, PdGains, PointMotion, layout, phase_grid,
};
use super::super::model::{Model, Spacecraft};
use super::super::plan::{ManeuverPlan, RotationPlan, fuel_norm, point_gains};
use super::super::profile::Profile;
use super::record::{RunRecord, record};
use super::spec::MonteCarloSpec;
use super::wide::{LANES, M3, Mask, V3, Wide};

/// One spacecraft's drawn truth (`engine::Truth`) in every lane.
struct LaneTruth {
    thrust_scale: Wide,
    /// Lanes with a misalignment, and its matrix (the identity elsewhere, never used there).
    misaligned: Mask,
    misalignment: M3,
    /// 1 / the true mass, as the scalar engine computes it.
    inverse_mass: Wide,
    /// With a dry mass: the true dry mass (the true mass is this + fuel, `Truth::mass_with`).
    dry_mass: Option<Wide>,
    /// gamma * burn-rate factor, negated: df/dt = burn * |T| (eq. 1).
    burn: Wide,
}

impl LaneTruth {
    fn new(sc: &Spacecraft, i: usize, errors: &[RunErrors]) -> Self {
        let mut t = LaneTruth {
            thrust_scale: Wide::ZERO,
            misaligned: Mask::NONE,
            misalignment: M3([[Wide::ZERO; 3]; 3]),
            inverse_mass: Wide::ZERO,
            dry_mass: sc.dry_mass.map(|_| Wide::ZERO),
            burn: Wide::ZERO,
        };
        for (l, e) in errors.iter().enumerate() {
            let truth = &e.truth[i];
            t.thrust_scale.0[l] = truth.thrust_scale;
            t.inverse_mass.0[l] = 1.0 / truth.mass;
            if let Some(dry) = &mut t.dry_mass {
                dry.0[l] = truth.mass;
            }
            // The scalar engine's -gamma * (burn_rate * factor) * |T|, left to right.
            t.burn.0[l] = -sc.gamma * (sc.burn_rate * truth.burn_rate);
            t.misaligned.set(l, truth.misalignment.is_some());
            let m = truth
                .misalignment
                .unwrap_or_else(nalgebra::Matrix3::identity);
            for r in 0..3 {
                for c in 0..3 {
                    t.misalignment.0[r][c].0[l] = m[(r, c)];
                }
            }
        }
        t
    }

    /// `Truth::delivered`: scaled, then rotated where misaligned.
    #[inline(always)]
    fn delivered(&self, u: V3) -> V3 {
        let u = u * self.thrust_scale;
        if self.misaligned.all() {
            self.misalignment.mul(u)
        } else {
            V3::select(self.misaligned, self.misalignment.mul(u), u)
        }
    }
}

/// What a batch carries from rotation to rotation, per lane.
struct Carry {
    positions: Vec<V3>,
    velocities: Vec<V3>,
    fuel: Vec<Wide>,
    point: Option<(V3, V3)>,
    dry: Vec<Vec<DryEvent>>,
    worst: Vec<Wide>,
}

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
    assert!(!runs.is_empty() && runs.len() <= LANES);
    assert!(
        Simd::available().contains(&simd),
        "{simd:?} is not on this CPU"
    );
    // Spare lanes fly the last run again; their records are dropped.
    let mut errors: Vec<RunErrors> = (0..LANES)
        .map(|l| {
            let run = runs[l.min(runs.len() - 1)];
            draw_run(&spec.dispersions, &plan.spacecraft, spec.seed, run)
        })
        .collect();
    let n = plan.spacecraft.len();
    let truth: Vec<LaneTruth> = (0..n)
        .map(|i| LaneTruth::new(&plan.spacecraft[i], i, &errors))
        .collect();
    let mut carry = Carry::start(&errors, n);
    // Every lane has noise or none does: the sigmas are the job's.
    let mut sources: Vec<NavNoise> = errors.iter_mut().filter_map(|e| e.noise.take()).collect();
    let mut noise = (sources.len() == LANES).then_some(&mut sources[..]);
    for r in &plan.rotations {
        let rotation = LaneRotation::new(plan, r, options, spec.dynamics, &truth);
        rotation.fly(&mut carry, noise.as_deref_mut(), simd);
    }
    (0..runs.len())
        .map(|l| record(plan, runs[l], &errors[l].start, &carry.end(l)))
        .collect()
}

impl Carry {
    fn start(errors: &[RunErrors], n: usize) -> Self {
        let mut c = Carry {
            positions: vec![V3::ZERO; n],
            velocities: vec![V3::ZERO; n],
            fuel: vec![Wide::ZERO; n],
            point: None,
            dry: vec![Vec::new(); LANES],
            worst: vec![Wide::ZERO; n],
        };
        for (l, e) in errors.iter().enumerate() {
            for i in 0..n {
                c.positions[i].set_lane(l, &e.start.positions[i]);
                c.velocities[i].set_lane(l, &e.start.velocities[i]);
                c.fuel[i].0[l] = e.start.fuel[i];
            }
        }
        c
    }

    /// Lane `l` as the scalar flight's end.
    fn end(&self, l: usize) -> FlightEnd {
        FlightEnd {
            positions: self.positions.iter().map(|p| p.lane(l)).collect(),
            velocities: self.velocities.iter().map(|v| v.lane(l)).collect(),
            fuel: self.fuel.iter().map(|f| f.0[l]).collect(),
            dry: self.dry[l].clone(),
            worst_tracking: self.worst.iter().map(|w| w.0[l].sqrt()).collect(),
            // The lanes fly no thrusters (a scene with them runs on the scalar engine).
            pulses: crate::sim::engine::PulseTally::none(),
        }
    }
}

/// One rotation of the plan, as `closed_loop::fly_rotations` sets it up.
struct LaneRotation<'a> {
    spacecraft: &'a [Spacecraft],
    truth: &'a [LaneTruth],
    z: Vector3<f64>,
    profile: Profile,
    motion: PointMotion,
    norm: FuelNorm,
    gains: PdGains,
    dynamics: Dynamics,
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
        let gains = PdGains::tracking(duration).with(options.tracking_kp, options.tracking_kd);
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
            spacecraft: &plan.spacecraft,
            truth,
            z: r.rotation.axis.into_inner(),
            profile: r.profile,
            motion,
            norm: fuel_norm(plan.settings.model),
            gains,
            dynamics,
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
        }
    }

    /// Integrates the rotation and leaves its end in `c` (`RotationRun::outcome`).
    fn fly(&self, c: &mut Carry, noise: Option<&mut [NavNoise]>, simd: Simd) {
        let mut p = self.start(c);
        self.integrate(&mut p, c, noise, simd);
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
                self.rk4::<FALLING>(p, t, dt, phase_acceleration, noise.is_some());
                self.record_dry(p, c, t, dt);
                self.track(p, c);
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
        let noise = if noisy { Some(&p.noise[..]) } else { None };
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
        noise: Option<&[Wide]>,
    ) {
        let z = self.z;
        let (w, dw) = (z * self.profile.rate_at(t), z * acc);
        let stage = Stage {
            z: V3::splat(&z),
            w: V3::splat(&w),
            dw: V3::splat(&dw),
            r_r: y.v3(layout::POINT),
            v_r: y.v3(layout::POINT_VELOCITY),
            shared: self.fixed.map(|_| (w, dw)),
        };
        self.point_derivative(&stage, y, dy);
        for i in 0..self.spacecraft.len() {
            let noise = noise.map(|all| noise_of(all, i));
            self.spacecraft_derivative::<FALLING>(&stage, y, dy, i, noise);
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

    /// `RotationRun::thrust`, `motion_derivative` and `fuel_rate` of spacecraft i in every lane.
    #[inline(always)]
    fn spacecraft_derivative<const FALLING: bool>(
        &self,
        stage: &Stage,
        y: impl Input,
        dy: &mut [Wide],
        i: usize,
        noise: Option<[V3; 2]>,
    ) {
        let (sc, truth) = (&self.spacecraft[i], &self.truth[i]);
        let p = y.v3(layout::template(i));
        let (r, v, f) = (
            y.v3(layout::position(i)),
            y.v3(layout::velocity(i)),
            y.at(layout::fuel(i)),
        );
        let (v_ref, a_ref) = reference(stage, p);
        // PD tracking of the measured state, saturated at tau_l, none from an empty tank.
        let (rm, vm) = match noise {
            Some([dr, dv]) => (r + dr, v + dv),
            None => (r, v),
        };
        let g = self.gains;
        // The controller's mass from its fuel gauge; the true one from the true dry mass.
        // With a falling mass: the controller's from its fuel gauge, the true one from the
        // true dry mass (the scalar engine's operations).
        let (mass, inverse_mass) = match truth.dry_mass {
            Some(true_dry) if FALLING => {
                let fuel = f.max(Wide::ZERO);
                let dry = Wide::splat(sc.dry_mass.unwrap_or(0.0));
                (dry + fuel, Wide::splat(1.0) / (true_dry + fuel))
            }
            _ => (Wide::splat(sc.mass), truth.inverse_mass),
        };
        let u = (a_ref + (p - rm) * Wide::splat(g.kp) + (v_ref - vm) * Wide::splat(g.kd)) * mass;
        let u = saturate(u, sc.max_thrust);
        let dry = f.le(0.0);
        let u = V3::select(dry, V3::ZERO, u);
        v_ref.put(dy, layout::template(i));
        // The dynamics see the delivered thrust and the true mass.
        let u = truth.delivered(u);
        v.put(dy, layout::position(i));
        let a = u * inverse_mass;
        let a = match self.dynamics {
            Dynamics::Free => a,
            Dynamics::Hill { mean_motion } => a + hill(mean_motion, r, v),
        };
        a.put(dy, layout::velocity(i));
        let norm = match self.norm {
            FuelNorm::Euclidean => u.norm(),
            FuelNorm::AxialRadialTransverse => thrust_norm(u, r - stage.r_r, stage.z),
        };
        dy[layout::fuel(i)] = Wide::select(dry, Wide::ZERO, truth.burn * norm);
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

/// What a derivative reads: a state, or an RK4 stage's input y + h k computed entry by entry as
/// it is read (the operations of `engine::rk4_step`'s stage input).
trait Input: Copy {
    fn at(self, i: usize) -> Wide;

    #[inline(always)]
    fn v3(self, i: usize) -> V3 {
        V3 {
            x: self.at(i),
            y: self.at(i + 1),
            z: self.at(i + 2),
        }
    }
}

impl Input for &[Wide] {
    #[inline(always)]
    fn at(self, i: usize) -> Wide {
        self[i]
    }
}

/// y + h k.
#[derive(Clone, Copy)]
struct Staged<'a> {
    y: &'a [Wide],
    k: &'a [Wide],
    h: Wide,
}

impl Input for Staged<'_> {
    #[inline(always)]
    fn at(self, i: usize) -> Wide {
        self.y[i] + self.h * self.k[i]
    }
}

/// A state as plain doubles, lane after lane of each entry.
#[inline(always)]
fn flat(y: &[Wide]) -> &[f64] {
    bytemuck::cast_slice(y)
}

#[inline(always)]
fn flat_mut(y: &mut [Wide]) -> &mut [f64] {
    bytemuck::cast_slice_mut(y)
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

/// The step's navigation noise of every lane: the scalar engine's draws (spacecraft after
/// spacecraft, position then velocity, each times its sigma). The lanes' keys differ but the
/// draw's index is the same, so each draw is computed in every lane at once, without moving
/// values between lanes: first every draw's fast path, without a branch, then the rare draws it
/// rejects, redone in their lane in the lane's order, then the sigmas.
#[inline(always)]
fn draw_noise<const AVX512: bool>(sources: &mut [NavNoise], out: &mut [Wide], rejected: &mut [u8]) {
    let (words, base) = (sources[0].words(), sources[0].drawn());
    let (position, velocity) = sources[0].sigmas();
    let mut keys = [0u64; LANES];
    for l in 0..LANES {
        keys[l] = sources[l].words().key();
    }
    let sigma = |d: usize| if d % 6 < 3 { position } else { velocity };
    let mut any = 0u8;
    for (d, (o, r)) in out.iter_mut().zip(rejected.iter_mut()).enumerate() {
        let j = base + d as u64;
        let mut x = Wide::ZERO;
        *r = !candidates::<AVX512>(&words, &keys, j, &mut x);
        *o = x * Wide::splat(sigma(d));
        any |= *r;
    }
    if any != 0 {
        for (d, (o, &r)) in out.iter_mut().zip(rejected.iter()).enumerate() {
            let mut r = r;
            while r != 0 {
                let l = r.trailing_zeros() as usize;
                o.0[l] = sources[l].redo(base + d as u64) * sigma(d);
                r &= r - 1;
            }
        }
    }
    for source in sources.iter_mut() {
        source.advance(out.len() as u64);
    }
}

/// The fast path of draw `j` in every lane, and the lanes it took as bits: in AVX-512 registers
/// where the step loop is compiled for AVX-512, else by the compiler's own vectorisation.
#[inline(always)]
fn candidates<const AVX512: bool>(
    words: &NoiseWords,
    keys: &[u64; LANES],
    j: u64,
    x: &mut Wide,
) -> u8 {
    #[cfg(target_arch = "x86_64")]
    if AVX512 && words.normal() {
        // SAFETY: AVX512 is set only in the step loop compiled for AVX-512 (`Simd::Avx512`).
        return unsafe { words.normal_candidates_avx512(keys, j, &mut x.0) };
    }
    let mut taken = Mask::NONE;
    words.candidates(keys, j, &mut x.0, &mut taken.0);
    taken.bits()
}

/// Spacecraft i's measured-minus-true position and velocity in this step's noise.
#[inline(always)]
fn noise_of(noise: &[Wide], i: usize) -> [V3; 2] {
    [V3::at(noise, 6 * i), V3::at(noise, 6 * i + 3)]
}

/// `Dynamics::acceleration` of Hill's equations, lane by lane.
#[inline(always)]
fn hill(n: f64, r: V3, v: V3) -> V3 {
    let n2 = n * n;
    V3 {
        x: Wide::splat(3.0 * n2) * r.x + Wide::splat(2.0 * n) * v.y,
        y: Wide::splat(-2.0 * n) * v.x,
        z: Wide::splat(-n2) * r.z,
    }
}

/// The engine's saturation at tau_l: `u * (tau_l / |u|)` where |u| > tau_l. The square root and
/// the division keep the divider busy (it is what bounds this loop), so where every lane is
/// clearly below tau_l (|u|^2 < 0.999 tau_l^2: sqrt is monotonic and correctly rounded, so no
/// lane can round above tau_l) neither is computed; u * 1 would be u, bit for bit.
#[inline(always)]
fn saturate(u: V3, cap: f64) -> V3 {
    let square = u.dot(u);
    if !square.gt(0.999 * (cap * cap)).any() {
        return u;
    }
    let norm = square.sqrt();
    u * Wide::select(norm.gt(cap), Wide::splat(cap) / norm, Wide::splat(1.0))
}

/// `engine::thrust_norm` for JGCD's frame (eq. 1); the on-axis branch (one more square root)
/// only where some lane is on the axis.
#[inline(always)]
fn thrust_norm(u: V3, r: V3, z: V3) -> Wide {
    let axial = u.dot(z);
    let d = r - z * r.dot(z);
    let dn = d.norm();
    let rest = u - z * axial;
    let radial = rest.dot(d);
    let transverse = rest.dot(z.cross(d));
    let framed = axial.abs() + (radial.abs() + transverse.abs()) / dn;
    let off_axis = dn.gt(0.0);
    if off_axis.all() {
        return framed;
    }
    let on_axis = axial.abs() + rest.norm();
    Wide::select(off_axis, framed, on_axis)
}
