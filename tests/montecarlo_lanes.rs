//! The batched Monte Carlo engine (`fly_runs`, eight runs side by side in SIMD lanes) against the
//! scalar closed loop (`fly_run`, one run alone): every record the same to the last bit, for each
//! model's fuel norm and point motion, Hill dynamics, navigation noise and tanks that run dry,
//! whichever runs share a batch, and with the step loop compiled for each instruction set the CPU
//! has (`Simd`).

mod common;

use std::sync::atomic::AtomicBool;

use pivot::scene::Scene;
use pivot::sim::closed_loop::SimulationOptions;
use pivot::sim::dispersion::Dispersions;
use pivot::sim::montecarlo::wide::LANES;
use pivot::sim::montecarlo::{MonteCarloSpec, RunRecord, Simd, fly_batch, fly_run, fly_runs};
use pivot::sim::plan::ManeuverPlan;

/// Every dispersion of the shipped Table 1 Monte Carlo scene.
fn table1_dispersions() -> Dispersions {
    let scene = Scene::load(&common::scene_path("montecarlo-table1.toml")).unwrap();
    scene.montecarlo.dispersions
}

/// `{:?}` prints the shortest representation that reads back to the same bits (and -0 apart
/// from 0), so equal strings are equal bits.
fn bits(records: &[RunRecord]) -> Vec<String> {
    records.iter().map(|r| format!("{r:?}")).collect()
}

/// Runs `first..end` batched (by `fly_runs`, on the widest instruction set) and by `fly_batch`
/// on each instruction set the CPU has, each against the runs flown alone.
fn assert_batches_equal_alone(
    plan: &ManeuverPlan,
    options: &SimulationOptions,
    spec: &MonteCarloSpec,
    first: u64,
    end: u64,
) -> Vec<RunRecord> {
    let stop = AtomicBool::new(false);
    let batched = fly_runs(plan, options, spec, first..end, &stop, &|| {});
    let alone: Vec<RunRecord> = (first..end)
        .map(|run| fly_run(plan, options, spec, run))
        .collect();
    assert_eq!(batched.len() as u64, end - first);
    assert_eq!(bits(&batched), bits(&alone), "fly_runs");
    let runs: Vec<u64> = (first..end).collect();
    for simd in Simd::available() {
        let on: Vec<RunRecord> = runs
            .chunks(LANES)
            .flat_map(|batch| fly_batch(plan, options, spec, batch, simd))
            .collect();
        assert_eq!(bits(&on), bits(&alone), "{simd:?}");
    }
    alone
}

/// `file` flown with `dispersions` (the scene's own where None) at 2000 RK4 steps: runs
/// `first..end` batched against each flown alone.
fn batched_equals_alone(file: &str, dispersions: Option<Dispersions>, first: u64, end: u64) {
    let scene = Scene::load(&common::scene_path(file)).unwrap();
    let plan = scene.plan(&mut |_| {}).unwrap();
    let mut options = scene.simulation_options();
    options.integration.steps = 2000;
    let spec = MonteCarloSpec {
        dispersions: dispersions.unwrap_or(scene.montecarlo.dispersions),
        ..scene.montecarlo
    };
    assert_batches_equal_alone(&plan, &options, &spec, first, end);
}

#[test]
fn jgcd_runs_with_every_dispersion_and_noise_give_the_bits_of_a_run_alone() {
    // 11 runs: one full batch and one of three spare lanes.
    batched_equals_alone("montecarlo-table1.toml", None, 0, 11);
    // A shard starting mid-batch puts each run in another lane.
    batched_equals_alone("montecarlo-table1.toml", None, 5, 9);
}

#[test]
fn hill_dynamics_give_the_bits_of_a_run_alone() {
    batched_equals_alone("montecarlo-table1-leo.toml", None, 0, 8);
}

#[test]
fn the_dynamic_point_and_the_2_norm_give_the_bits_of_a_run_alone() {
    batched_equals_alone("acc-dynamic-d.toml", Some(table1_dispersions()), 0, 9);
    batched_equals_alone("acc-fixed-mu1000.toml", Some(table1_dispersions()), 0, 9);
}

#[test]
fn tanks_that_run_dry_in_some_lanes_only_give_the_bits_of_runs_alone() {
    // About the fixed point of fault-sc3-runs-dry.toml SC3 of the dispersed Table 1 scene uses
    // 4.03e-4 +- 0.04e-4 kg: with 4.05e-4 in its tank about half of the runs end dry.
    let text = std::fs::read_to_string(common::scene_path("montecarlo-table1.toml")).unwrap();
    let text = text
        .replacen("mass = 50.0", "mass = 50.0\nfuel = 0.000405", 1)
        .replacen(
            "rotation_point = \"optimal\"",
            "rotation_point = [28.879, -91.884, 0.0]",
            1,
        );
    let path = common::temp_dir("lanes-dry").join("dry.toml");
    std::fs::write(&path, text).unwrap();
    let scene = Scene::load(&path).unwrap();
    let plan = scene.plan(&mut |_| {}).unwrap();
    let options = scene.simulation_options();
    let alone = assert_batches_equal_alone(&plan, &options, &scene.montecarlo, 0, 16);
    let dry = alone.iter().filter(|r| r.dry_at[2].is_some()).count();
    assert!((3..=13).contains(&dry), "{dry} of 16 runs ran dry");
}

#[test]
fn zero_dispersion_batches_equal_the_nominal_flight() {
    batched_equals_alone(
        "jgcd-simulation-90deg-mu100.toml",
        Some(Dispersions::NONE),
        0,
        3,
    );
}

#[test]
fn a_falling_mass_gives_the_bits_of_a_run_alone() {
    // The Table 1 Monte Carlo scene with dry masses (the mass dispersion is then the dry
    // mass's) and a poor specific impulse, so that the mass falls measurably.
    let text = std::fs::read_to_string(common::scene_path("montecarlo-table1.toml")).unwrap();
    let dir = common::temp_dir("lanes-dry-mass");
    let write = |name: &str, text: &str| {
        let text = text.replace("gamma = 0.000088673", "gamma = 0.05");
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        Scene::load(&path).unwrap()
    };
    let rocket = write(
        "rocket.toml",
        &["200.0", "100.0", "50.0"]
            .iter()
            .fold(text.clone(), |t, m| {
                t.replace(&format!("\nmass = {m}"), &format!("\ndry_mass = {m}"))
            })
            .replace("fuel = 1.0 ", "fuel = 10.0 "),
    );
    assert!(rocket.spacecraft.iter().all(|s| s.dry_mass.is_some()));
    let plan = rocket.plan(&mut |_| {}).unwrap();
    let mut options = rocket.simulation_options();
    options.integration.steps = 2000;
    assert_batches_equal_alone(&plan, &options, &rocket.montecarlo, 0, 9);
}

#[test]
fn on_off_thrusters_give_the_bits_of_a_run_alone() {
    // Every dispersion, each thruster misaligned on its own; the valves decided lane by lane.
    batched_equals_alone("hardware-onoff.toml", None, 0, 11);
    // With dry masses: the controller's mass falls with its fuel gauge.
    let text = std::fs::read_to_string(common::scene_path("hardware-onoff.toml")).unwrap();
    let text = ["200.0", "100.0", "50.0"].iter().fold(text, |t, m| {
        t.replace(&format!("\nmass = {m}"), &format!("\ndry_mass = {m}"))
    });
    let scene = Scene::parse(&text, "onoff-rocket.toml").unwrap();
    let plan = scene.plan(&mut |_| {}).unwrap();
    let mut options = scene.simulation_options();
    options.integration.steps = 2000;
    let free = pivot::sim::engine::Dynamics::Free;
    assert!(pivot::sim::montecarlo::flies_in_lanes(
        &plan, &options, free
    ));
    assert!(!pivot::sim::montecarlo::flies_in_lanes(
        &plan,
        &options.throttled(),
        free
    ));
    assert_batches_equal_alone(&plan, &options, &scene.montecarlo, 0, 9);
}

/// A campaign's Monte Carlo runs flown in lanes (`fly_campaign_runs`, a batch of runs retarget
/// after retarget, lanes whose campaign ended flying on beside the others) against each run
/// flown alone (`fly_campaign_run`): every strategy's lifetime and fuel the same to the bit,
/// with the shipped scene's dispersions and noise, whichever runs share a batch.
#[test]
fn campaign_runs_in_lanes_give_the_bits_of_a_run_alone() {
    use pivot::sim::montecarlo::campaign::{
        CampaignFlights, campaign_flies_in_lanes, fly_campaign_run, fly_campaign_runs,
    };
    let scene = Scene::load(&common::scene_path("montecarlo-campaign-acc-planar.toml")).unwrap();
    let result = scene.run_campaign(None, &|| {}).unwrap();
    let flights = CampaignFlights::new(&result, &scene.plan);
    let options = scene.simulation_options();
    let spec = scene.montecarlo;
    assert!(campaign_flies_in_lanes(&flights, &options, spec.dynamics));
    let go = AtomicBool::new(false);
    let debug = |r: &pivot::sim::montecarlo::campaign::CampaignRun| format!("{r:?}");
    for (first, end) in [(0, 11), (5, 9)] {
        let batched = fly_campaign_runs(&flights, &options, &spec, first..end, &go, &|| {});
        let alone: Vec<String> = (first..end)
            .map(|run| debug(&fly_campaign_run(&flights, &options, &spec, (run, &go)).unwrap()))
            .collect();
        assert_eq!(batched.iter().map(debug).collect::<Vec<_>>(), alone);
    }
    // The runs differ from one another: the test sees dispersed campaigns, not one repeated.
    let runs = fly_campaign_runs(&flights, &options, &spec, 0..8, &go, &|| {});
    let fuel: Vec<String> = runs
        .iter()
        .map(|r| format!("{:?}", r.strategies[0].fuel_used))
        .collect();
    assert!(fuel.windows(2).any(|w| w[0] != w[1]));
    // A stop set before a batch drops its runs.
    let stopped = AtomicBool::new(true);
    assert!(fly_campaign_runs(&flights, &options, &spec, 0..8, &stopped, &|| {}).is_empty());
}
