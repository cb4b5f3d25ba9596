//! The local search of long formations (`optimise::cusp_newton`) against the restarted
//! Nelder-Mead it replaced there, on the planner benches' formations and the shipped swarm.

#[path = "../benches/peer/formation.rs"]
mod formation;

use std::path::Path;

use pivot::sim::cost::{CostSpec, FuelModel, PlanarFormation, PulseHint};
use pivot::sim::engine::Integration;
use pivot::sim::model::{Cost, Search, Spacecraft};
use pivot::sim::optimise::{Minimum, local_minimum, nelder_mead_restarted, scan_box};
use pivot::sim::plan::plan_rotation;
use pivot::sim::profile::PulseEquation;

use formation::{PivotOptimum, SIZES, random_formation, rotation, settings, write_for_peer};

/// Both searches from eq. 17 with the planner's first simplex and tolerance; (new, old, size).
fn both(
    sc: &[Spacecraft],
    spec: &CostSpec,
    axis: &pivot::sim::model::Rotation,
) -> (Minimum, Minimum, f64) {
    let f = PlanarFormation::new(sc, &axis.axis);
    let (lo, hi) = scan_box(&f.a, &f.b);
    let scale = (hi[0] - lo[0]).max(hi[1] - lo[1]) / 1.5;
    let start = f.centre_of_inverse_fuel_mass();
    let new = local_minimum(&f, spec, start, 0.1 * scale, 1e-10 * scale);
    let mut hint = PulseHint::default();
    let mut j = |uv| f.shifted_cost_with_hint(uv, spec, &mut hint);
    let old = nelder_mead_restarted(&mut j, start, 0.1 * scale, 1e-10 * scale);
    // Both values from the same evaluation (the search's own may carry another pulse hint).
    let value = |m: Minimum| Minimum {
        value: f.shifted_cost(m.x, spec),
        ..m
    };
    (value(new), value(old), scale)
}

fn spec_of(rot: &pivot::sim::model::Rotation, mu: f64) -> CostSpec {
    spec_with(rot, mu, Cost::Entropy)
}

fn spec_with(rot: &pivot::sim::model::Rotation, mu: f64, cost: Cost) -> CostSpec {
    CostSpec {
        model: FuelModel::Jgcd {
            equation: PulseEquation::new(rot.angle),
            duration: rot.duration,
        },
        cost,
        mu,
    }
}

/// The new optimum is at least as good as the old one (J's own rounding aside: the one-pass J
/// resolves a few ulps), near it, and found with fewer evaluations: at most a quarter of them
/// where the old search was rejected by its polish (a cusp optimum: several hundred).
fn check(name: &str, new: &Minimum, old: &Minimum, scale: f64) {
    let slack = 16.0 * f64::EPSILON * old.value.abs();
    assert!(new.value <= old.value + slack, "{name}: {new:?} vs {old:?}");
    let moved = (new.x[0] - old.x[0]).hypot(new.x[1] - old.x[1]);
    assert!(
        moved <= 2e-8 * scale,
        "{name}: moved {moved:e} m of {scale} m"
    );
    assert!(
        new.evaluations < old.evaluations,
        "{name}: {new:?} vs {old:?}"
    );
    if old.evaluations > 200 {
        assert!(
            4 * new.evaluations <= old.evaluations,
            "{name}: {new:?} vs {old:?}"
        );
    }
}

#[test]
fn the_cusp_search_matches_the_restarted_search_with_fewer_evaluations() {
    let rot = rotation();
    let spec = spec_of(&rot, formation::MU);
    for (n, seed, name) in SIZES.into_iter().filter(|s| s.0 <= 100_000) {
        let (new, old, scale) = both(&random_formation(n, seed), &spec, &rot);
        check(name, &new, &old, scale);
    }
}

#[test]
fn the_cusp_search_is_no_worse_over_weights_costs_and_seeds() {
    // mu = 0 (fuel only), 100 and 1e5 (equalising), both costs, angles and durations that
    // range from a relaxed to a nearly limiting rotation.
    let cases = [
        (1500, 21, 0.0, Cost::Entropy, 90.0, 40_000.0),
        (2500, 22, 1e5, Cost::Entropy, 90.0, 40_000.0),
        (1200, 23, 100.0, Cost::Pairwise, 45.0, 30_000.0),
        (3000, 24, 1e3, Cost::Pairwise, 180.0, 60_000.0),
        (2000, 25, 100.0, Cost::Entropy, 120.0, 45_000.0),
    ];
    for (n, seed, mu, cost, angle, duration) in cases {
        let rot = pivot::sim::model::Rotation::from_axis_angle(
            nalgebra::Vector3::new(0.3, -0.2, 1.0),
            angle,
            duration,
        )
        .expect("a rotation");
        let (new, old, scale) = both(&random_formation(n, seed), &spec_with(&rot, mu, cost), &rot);
        let name = format!("{n} {seed} {mu} {cost:?}");
        if cost == Cost::Entropy {
            check(&name, &new, &old, scale);
        } else {
            // The pairwise J carries the constant 2 N sum (f0 - m)^2 (eq. 3), 1e5 times its
            // point-dependent part for fuel spread over 0.5 to 1.5 kg: both searches stop where
            // J is flat to its rounding, the new one after falling back to the old.
            let slack = 16.0 * f64::EPSILON * old.value.abs();
            assert!(new.value <= old.value + slack, "{name}: {new:?} vs {old:?}");
        }
    }
}

#[test]
fn the_swarm_scene_gets_an_optimum_no_worse_than_before() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/swarm-10000.toml");
    let scene = pivot::scene::Scene::load(&path).expect("the shipped swarm");
    let rot = &scene.rotations[0];
    let (new, old, scale) = both(&scene.spacecraft, &spec_of(rot, scene.plan.mu), rot);
    check("swarm-10000", &new, &old, scale);
    // Identical spacecraft: the optimum is a vertex of the cusp, three of them at the same
    // largest distance.
    let f = PlanarFormation::new(&scene.spacecraft, &rot.axis);
    let d: Vec<f64> = (0..f.len())
        .map(|i| (f.a[i] - new.x[0]).hypot(f.b[i] - new.x[1]))
        .collect();
    let largest = d.iter().cloned().fold(0.0, f64::max);
    let tied = d.iter().filter(|&&x| x >= largest * (1.0 - 1e-12)).count();
    assert_eq!(tied, 3, "{largest}");
}

/// The plan of the N = 10^4 bench formation, and (with `PIVOT_PEER_FORMATION=FILE`) that
/// formation and pivot's optimum written for `benches/peer/nelder_mead_peer.py`.
#[test]
fn peer_formation() {
    let (n, seed, _) = SIZES[1];
    let sc = random_formation(n, seed);
    let rot = rotation();
    let plan = plan_rotation(
        &sc,
        &rot,
        &settings(Search::Local),
        0,
        pivot::sim::plan::RotationStart::first(),
        Integration::default(),
    )
    .expect("the bench formation plans");
    assert!(plan.evaluations <= 100, "{}", plan.evaluations);
    let f = PlanarFormation::new(&sc, &rot.axis);
    let point = f.coordinates(&plan.rotation_point);
    assert!(
        (f.cost(point, &spec_of(&rot, formation::MU)) - plan.cost).abs() <= 1e-12 * plan.cost.abs()
    );
    if let Ok(out) = std::env::var("PIVOT_PEER_FORMATION") {
        let optimum = PivotOptimum {
            point,
            cost: plan.cost,
            evaluations: plan.evaluations,
        };
        write_for_peer(Path::new(&out), &sc, &rot, &optimum).expect("the peer's file");
    }
}
