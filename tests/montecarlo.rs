//! Monte Carlo robustness: the engine's hooks (truth, navigation noise, Hill dynamics) against
//! today's closed loop and the closed-form CW solution, the draws' statistics, and the
//! `pivot montecarlo` command (determinism over threads and shards, merge, bad input).

mod common;

use std::path::PathBuf;

use nalgebra::{Unit, Vector3};
use pivot::scene::Scene;
use pivot::sim::closed_loop::{FlightStart, simulate};
use pivot::sim::dispersion::Dispersions;
use pivot::sim::engine::{
    Dynamics, FuelNorm, Hooks, Integration, NoNoise, PointMotion, RotationRun, Truth,
};
use pivot::sim::model::Spacecraft;
use pivot::sim::montecarlo::{MonteCarloSpec, fly_nominal, fly_run};
use pivot::sim::plan::ManeuverPlan;
use pivot::sim::profile::Profile;

fn repo(path: &str) -> PathBuf {
    common::root().join(path)
}

fn table1_scene() -> (Scene, ManeuverPlan) {
    let scene = Scene::load(&repo("scenes/jgcd-simulation-90deg-mu100.toml")).unwrap();
    let plan = scene.plan(&mut |_| {}).unwrap();
    (scene, plan)
}

fn spec(dispersions: Dispersions, dynamics: Dynamics) -> MonteCarloSpec {
    MonteCarloSpec {
        dispersions,
        runs: 1,
        seed: 1,
        dynamics,
    }
}

#[test]
fn with_every_error_zero_each_run_uses_the_fuel_of_pivot_simulate_to_the_last_digit() {
    for file in [
        "scenes/jgcd-simulation-90deg-mu100.toml",
        "scenes/acc-dynamic-d.toml",
        "scenes/fault-sc3-runs-dry.toml",
    ] {
        let scene = Scene::load(&repo(file)).unwrap();
        let plan = scene.plan(&mut |_| {}).unwrap();
        let options = scene.simulation_options();
        let simulated = simulate(&plan, &options, &mut |_| {});
        let zero = spec(Dispersions::NONE, Dynamics::Free);
        for run in [0, 7] {
            let r = fly_run(&plan, &options, &zero, run);
            for (i, s) in simulated.summary().iter().enumerate() {
                assert_eq!(
                    r.fuel_used[i], s.fuel_used,
                    "{file} run {run} spacecraft {i}"
                );
                assert_eq!(r.dry_at[i], s.ran_dry_at, "{file} run {run} spacecraft {i}");
            }
        }
        let nominal = fly_nominal(&plan, &options, Dynamics::Free);
        assert_eq!(
            nominal.fuel_used,
            fly_run(&plan, &options, &zero, 3).fuel_used
        );
    }
}

#[test]
fn hill_dynamics_with_zero_mean_motion_equal_free_space() {
    let (scene, plan) = table1_scene();
    let options = scene.simulation_options();
    let mut d = Dispersions::NONE;
    d.thrust_scale = 0.02;
    d.position_noise = 0.01;
    d.initial_velocity = 1e-5;
    let free = fly_run(&plan, &options, &spec(d, Dynamics::Free), 4);
    let hill = fly_run(
        &plan,
        &options,
        &spec(d, Dynamics::Hill { mean_motion: 0.0 }),
        4,
    );
    assert_eq!(free, hill);
    assert!(free.fuel_used_total > 0.0);
}

/// The closed-form CW solution of an unforced drift from (r0, v0) after time t.
fn cw_closed_form(n: f64, r0: Vector3<f64>, v0: Vector3<f64>, t: f64) -> Vector3<f64> {
    let (s, c) = (n * t).sin_cos();
    let x = (4.0 - 3.0 * c) * r0.x + s / n * v0.x + 2.0 / n * (1.0 - c) * v0.y;
    let y = 6.0 * (s - n * t) * r0.x + r0.y - 2.0 / n * (1.0 - c) * v0.x
        + (4.0 * s - 3.0 * n * t) / n * v0.y;
    let z = c * r0.z + s / n * v0.z;
    Vector3::new(x, y, z)
}

#[test]
fn an_unforced_hill_drift_follows_the_closed_form_cw_solution_over_one_orbit() {
    // An empty tank: the engine integrates the dynamics alone, through its RK4 steps.
    let n = 1.1e-3;
    let period = std::f64::consts::TAU / n;
    let sc = vec![Spacecraft {
        name: "SC1".into(),
        position: Vector3::new(100.0, -50.0, 20.0),
        mass: 100.0,
        max_thrust: 1e-3,
        fuel: 0.0,
        gamma: 1e-4,
        burn_rate: 1.0,
    }];
    let r0 = sc[0].position;
    let v0 = Vector3::new(0.01, -0.02, 0.005);
    let run = RotationRun {
        spacecraft: &sc,
        template: &[r0],
        positions: &[r0],
        velocities: &[v0],
        fuel: &[0.0],
        axis: Unit::new_normalize(Vector3::z()),
        profile: Profile::new(1.0, period, 0.25 * period),
        point: Vector3::zeros(),
        point_velocity: Vector3::zeros(),
        motion: PointMotion::Fixed,
        norm: FuelNorm::Euclidean,
        tracking: Some(pivot::sim::engine::PdGains::tracking(period)),
        integration: Integration {
            steps: 20_000,
            sample_every: 1,
        },
        t0: 0.0,
        rotation_index: 0,
    };
    let hooks = Hooks {
        truth: None,
        dynamics: Dynamics::Hill { mean_motion: n },
        record_samples: true,
    };
    let out = run.run_with::<NoNoise>(&hooks, None);
    let mut worst = 0.0_f64;
    for s in &out.samples {
        let exact = cw_closed_form(n, r0, v0, s.t);
        worst = worst.max((s.spacecraft[0].position - exact).norm() / exact.norm());
    }
    assert!(out.samples.len() > 20_000);
    assert!(worst < 1e-9, "largest relative error {worst:e}");
    let exact = cw_closed_form(n, r0, v0, period);
    assert!(((out.positions[0] - exact).norm() / exact.norm()) < 1e-9);
}

#[test]
fn truth_hooks_change_the_flight_as_the_physics_says() {
    let (scene, plan) = table1_scene();
    let options = scene.simulation_options();
    let start = FlightStart::planned(&plan);
    let fly = |truth: &[Truth]| {
        let hooks = Hooks {
            truth: Some(truth),
            dynamics: Dynamics::Free,
            record_samples: false,
        };
        pivot::sim::closed_loop::fly_rotations::<NoNoise>(
            &plan,
            &options,
            &start,
            &hooks,
            None,
            &mut |_, _| {},
        )
    };
    let exact: Vec<Truth> = plan.spacecraft.iter().map(Truth::exact).collect();
    let base = fly(&exact);
    // Twice the burn rate: the same thrust, twice the fuel.
    let doubled: Vec<Truth> = exact
        .iter()
        .map(|t| Truth {
            burn_rate: 2.0,
            ..*t
        })
        .collect();
    let twice = fly(&doubled);
    for i in 0..plan.spacecraft.len() {
        let (u0, u1) = (1.0 - base.fuel[i], 1.0 - twice.fuel[i]);
        // Rounding of 20 000 RK4 sums on tanks of 1 kg: 1e-7 relative to a few 1e-4 kg.
        assert!((u1 / u0 - 2.0).abs() < 1e-7, "spacecraft {i}: {u0} {u1}");
        assert_eq!(base.positions[i], twice.positions[i]);
    }
    // Heavier than planned: the formation lags its reference more.
    let heavy: Vec<Truth> = exact
        .iter()
        .map(|t| Truth {
            mass: t.mass * 1.1,
            ..*t
        })
        .collect();
    let lag = fly(&heavy);
    for i in 0..plan.spacecraft.len() {
        assert!(
            lag.worst_tracking[i] > base.worst_tracking[i],
            "spacecraft {i}"
        );
    }
}

/// CPU time of this thread (s): steadier than the wall clock on a shared machine.
fn thread_cpu() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // Sound: a plain system call writing into a local.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

#[test]
#[ignore]
fn time_one_run() {
    let (scene, plan) = table1_scene();
    let options = scene.simulation_options();
    let k = 40;
    let t = thread_cpu();
    for _ in 0..k {
        simulate(&plan, &options, &mut |_| {});
    }
    eprintln!("simulate: {:.3} ms", (thread_cpu() - t) * 1e3 / k as f64);
    let full = Dispersions {
        thrust_scale: 0.02,
        thrust_misalignment_deg: 0.5,
        mass: 0.01,
        fuel: 0.01,
        burn_rate: 0.02,
        position_noise: 0.01,
        velocity_noise: 1e-5,
        initial_position: 0.1,
        initial_velocity: 1e-5,
        ..Dispersions::NONE
    };
    let quiet = Dispersions {
        position_noise: 0.0,
        velocity_noise: 0.0,
        ..full
    };
    for (what, d) in [("zero", Dispersions::NONE), ("no noise", quiet), ("dispersed", full)] {
        let t = thread_cpu();
        for run in 0..k {
            fly_run(&plan, &options, &spec(d, Dynamics::Free), run);
        }
        eprintln!("fly_run {what}: {:.3} ms", (thread_cpu() - t) * 1e3 / k as f64);
    }
}
