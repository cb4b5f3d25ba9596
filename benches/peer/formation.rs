//! The seeded random formations of the planner benches (`benches/planner.rs`), shared with
//! `tests/optimiser.rs`, which writes one of them for the numpy/scipy peer
//! (`benches/peer/nelder_mead_peer.py`): the same spacecraft, rotation and settings everywhere.

// The bench and the test each use a part of it.
#![allow(dead_code)]

use std::io::Write;

use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};

use pivot::sim::model::{Cost, Model, PlanSettings, Rotation, Search, Spacecraft};

/// The rotation's duration (s): 90 degrees about z.
pub const DURATION: f64 = 40_000.0;

/// The weight mu of the entropy term (JGCD eq. 2).
pub const MU: f64 = 100.0;

/// The sizes of the scaling benches and their seeds (N = 10^4 and 10^6 keep the seeds they had).
pub const SIZES: [(usize, u64, &str); 4] = [
    (1_000, 3, "n1k"),
    (10_000, 7, "n10k"),
    (100_000, 9, "n100k"),
    (1_000_000, 11, "n1m"),
];

pub fn spacecraft(i: usize, position: [f64; 3], mass: f64, fuel: f64) -> Spacecraft {
    Spacecraft {
        name: format!("SC{}", i + 1),
        position: Vector3::from(position),
        mass,
        max_thrust: 700e-6,
        fuel,
        gamma: 0.000088673,
        burn_rate: 1.0,
        dry_mass: None,
        thrusters: None,
    }
}

/// A seeded random formation of n spacecraft in a 500 m square of the x-y plane (100 m deep),
/// masses 50 to 200 kg, fuel 0.5 to 1.5 kg.
pub fn random_formation(n: usize, seed: u64) -> Vec<Spacecraft> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|i| {
            let x = 500.0 * rng.random::<f64>() - 250.0;
            let y = 500.0 * rng.random::<f64>() - 250.0;
            let z = 100.0 * rng.random::<f64>() - 50.0;
            let mass = 50.0 + 150.0 * rng.random::<f64>();
            let fuel = 0.5 + rng.random::<f64>();
            spacecraft(i, [x, y, z], mass, fuel)
        })
        .collect()
}

pub fn rotation() -> Rotation {
    Rotation::from_axis_angle(Vector3::z(), 90.0, DURATION).expect("90 degrees about z")
}

pub fn settings(search: Search) -> PlanSettings {
    PlanSettings {
        model: Model::Jgcd,
        mu: MU,
        cost: Cost::Entropy,
        search,
        ..Default::default()
    }
}

/// What the peer compares with: pivot's optimum in plane coordinates (origin at the centroid,
/// the basis of `plane_basis`), its J (eq. 2) and the evaluations it took.
pub struct PivotOptimum {
    pub point: [f64; 2],
    pub cost: f64,
    pub evaluations: usize,
}

/// Writes the formation for the peer: `# key = numbers` header lines (angle, duration, mu, axis
/// and pivot's optimum), then one `x,y,z,mass,max_thrust,fuel,gamma` line per spacecraft, every
/// number in the shortest form that reads back to the same f64.
pub fn write_for_peer(
    path: &std::path::Path,
    spacecraft: &[Spacecraft],
    rotation: &Rotation,
    optimum: &PivotOptimum,
) -> std::io::Result<()> {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    let z = rotation.axis.into_inner();
    writeln!(w, "# angle = {:e}", rotation.angle)?;
    writeln!(w, "# duration = {:e}", rotation.duration)?;
    writeln!(w, "# mu = {MU:e}")?;
    writeln!(w, "# axis = {:e} {:e} {:e}", z.x, z.y, z.z)?;
    writeln!(
        w,
        "# pivot_point = {:e} {:e}",
        optimum.point[0], optimum.point[1]
    )?;
    writeln!(w, "# pivot_cost = {:e}", optimum.cost)?;
    writeln!(w, "# pivot_evaluations = {}", optimum.evaluations)?;
    writeln!(w, "# x,y,z,mass,max_thrust,fuel,gamma")?;
    for s in spacecraft {
        let p = s.position;
        writeln!(
            w,
            "{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
            p.x, p.y, p.z, s.mass, s.max_thrust, s.fuel, s.gamma
        )?;
    }
    w.flush()
}
