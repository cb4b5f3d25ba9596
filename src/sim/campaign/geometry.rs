//! The geometry of retargeting: the rotation that turns the boresight onto a target, the
//! formation's centroid, random target directions.

use nalgebra::{Unit, Vector3};

use crate::sim::model::Spacecraft;

/// Below this |b x t| with b . t < 0 the target is the boresight's antipode.
const ANTIPODE_SINE: f64 = 1e-12;

/// Below this angle (rad) a retarget is empty: the boresight already points at the target.
pub(crate) const EMPTY_ANGLE: f64 = 1e-12;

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
