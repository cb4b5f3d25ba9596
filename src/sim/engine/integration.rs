//! The pieces of the integration: RK4 on a phase grid, the fuel norms, the rigid reference, the
//! samples and dry events a flight records, the tracking gains.

use nalgebra::{Rotation3, Unit, Vector3};

use crate::sim::profile::Profile;
use crate::sim::snapshot::Phase;

/// How the fuel rate follows from the thrust vector (eq. 1 of each paper).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FuelNorm {
    /// JGCD eq. 1: |T_a| + |T_r| + |T_t| in the axial, radial, transverse frame of the spacecraft
    /// relative to the rotation axis (docs/errata.md, item 22).
    AxialRadialTransverse,
    /// ACC eq. 1: the 2-norm.
    Euclidean,
}

/// The norm of thrust `u` for a spacecraft at offset `r` from the axis through the rotation point.
/// Inlined: the closed loop evaluates it per spacecraft and RK4 stage, and the spacecraft's
/// independent chains of square root and divisions then overlap.
#[inline(always)]
pub fn thrust_norm(norm: FuelNorm, u: &Vector3<f64>, r: &Vector3<f64>, z: &Vector3<f64>) -> f64 {
    match norm {
        FuelNorm::Euclidean => u.norm(),
        FuelNorm::AxialRadialTransverse => {
            let axial = u.dot(z);
            let d = r - z * r.dot(z);
            let dn = d.norm();
            let rest = u - z * axial;
            if dn > 0.0 {
                // |rest . d/|d|| + |rest . (z x d)/|d||, with one division instead of three.
                let radial = rest.dot(&d);
                let transverse = rest.dot(&z.cross(&d));
                axial.abs() + (radial.abs() + transverse.abs()) / dn
            } else {
                // On the axis radial and transverse are undefined: take any frame, the 2-norm of the
                // in-plane part is the least it can be.
                axial.abs() + rest.norm()
            }
        }
    }
}

/// The rigid-rotation reference of one spacecraft: r = r_R + R(phi) r0, and its derivatives
/// (eq. 18: T = M [phi'' z x r_Rl + phi'^2 z x (z x r_Rl)]).
pub fn rigid_reference(
    point: &Vector3<f64>,
    axis: &Unit<Vector3<f64>>,
    profile: &Profile,
    start: &Vector3<f64>,
    t: f64,
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let z = axis.into_inner();
    let rel = Rotation3::from_axis_angle(axis, profile.angle_at(t)) * (start - point);
    let w = profile.rate_at(t);
    let dw = profile.acceleration_at(t);
    let zr = z.cross(&rel);
    let velocity = zr * w;
    let acceleration = zr * dw + z.cross(&zr) * (w * w);
    (point + rel, velocity, acceleration)
}

/// Knobs of an integration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Integration {
    /// RK4 steps for the whole rotation (split over the three phases in proportion to their length).
    pub steps: usize,
    /// Keep every n-th step as a sample.
    pub sample_every: usize,
}

impl Default for Integration {
    fn default() -> Self {
        Integration {
            steps: 20_000,
            sample_every: 10,
        }
    }
}

/// The step grid of one rotation: [(t_start, t_end, steps)] per phase.
pub fn phase_grid(profile: &Profile, steps: usize) -> Vec<(f64, f64, usize)> {
    let (tw, tf) = (profile.pulse_width, profile.duration);
    let bounds = [0.0, tw, tf - tw, tf];
    let mut grid = Vec::new();
    for i in 0..3 {
        let (a, b) = (bounds[i], bounds[i + 1]);
        if b - a <= 0.0 {
            continue;
        }
        let n = ((steps as f64 * (b - a) / tf).round() as usize).max(1);
        grid.push((a, b, n));
    }
    grid
}

/// One RK4 step of y' = f(t, y) on a flat state.
pub fn rk4_step(
    f: &mut impl FnMut(f64, &[f64], &mut [f64]),
    t: f64,
    dt: f64,
    y: &mut [f64],
    scratch: &mut [Vec<f64>; 5],
) {
    let n = y.len();
    let [k1, k2, k3, k4, tmp] = scratch;
    for v in [&mut *k1, &mut *k2, &mut *k3, &mut *k4, &mut *tmp] {
        v.resize(n, 0.0);
    }
    // The same expressions in the same order as y[i] + 0.5 * dt * k[i], over zipped slices so
    // that the loops vectorise (no bounds checks, no reloads of the vectors' pointers).
    let half = 0.5 * dt;
    let stage_input = |tmp: &mut [f64], y: &[f64], k: &[f64], h: f64| {
        for ((t, &yi), &ki) in tmp.iter_mut().zip(y).zip(k) {
            *t = yi + h * ki;
        }
    };
    f(t, y, k1);
    stage_input(tmp, y, k1, half);
    f(t + 0.5 * dt, tmp, k2);
    stage_input(tmp, y, k2, half);
    f(t + 0.5 * dt, tmp, k3);
    stage_input(tmp, y, k3, dt);
    f(t + dt, tmp, k4);
    let sixth = dt / 6.0;
    for ((((yi, &a), &b), &c), &d) in y.iter_mut().zip(&*k1).zip(&*k2).zip(&*k3).zip(&*k4) {
        *yi += sixth * (a + 2.0 * b + 2.0 * c + d);
    }
}

/// One spacecraft in a sample of a time series.
#[derive(Clone, Debug, PartialEq)]
pub struct SampleSpacecraft {
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
    pub thrust: Vector3<f64>,
    pub fuel: f64,
    pub dry: bool,
}

/// The state of a maneuver at one sampled instant (absolute time of the sequence).
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub spacecraft: Vec<SampleSpacecraft>,
    pub rotation_point: Vector3<f64>,
    pub rotation_point_velocity: Vector3<f64>,
    pub angle_turned: f64,
    pub phase: Phase,
}

/// A spacecraft whose tank ran empty.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct DryEvent {
    pub spacecraft: usize,
    pub name: String,
    /// Time since the start of the maneuver (s).
    pub t: f64,
    /// Which rotation of the sequence.
    pub rotation: usize,
}

/// The centre of unavailable fuel mass r_uf = sum(r_i / f_i) / sum(1 / f_i) (ACC section 4,
/// corrected as in docs/errata.md, item 16); an empty tank pulls it onto that spacecraft.
pub fn centre_of_unavailable_fuel(positions: &[Vector3<f64>], fuel: &[f64]) -> Vector3<f64> {
    let empty: Vec<usize> = (0..fuel.len()).filter(|&i| fuel[i] <= 0.0).collect();
    if !empty.is_empty() {
        return empty.iter().map(|&i| positions[i]).sum::<Vector3<f64>>() / empty.len() as f64;
    }
    let (mut s, mut w) = (Vector3::zeros(), 0.0);
    for (p, &f) in positions.iter().zip(fuel) {
        s += p / f;
        w += 1.0 / f;
    }
    s / w
}

/// Gains of a critically damped PD law: the spacecraft's tracking (closed loop) and the dynamic
/// rotation point a_R = k_p (r_uf - r_R) - k_d v_R (ACC section 4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PdGains {
    pub kp: f64,
    pub kd: f64,
}

impl PdGains {
    /// k_p = omega^2, k_d = 2 omega.
    pub fn critically_damped(omega: f64) -> Self {
        PdGains {
            kp: omega * omega,
            kd: 2.0 * omega,
        }
    }

    /// Tracking: critically damped at 20 rad per maneuver, fast against the rotation, slow
    /// against a step.
    pub fn tracking(duration: f64) -> Self {
        Self::critically_damped(20.0 / duration)
    }

    /// Tracking in an orbit whose frame turns at most at `rate` (rad/s): no slower than
    /// omega_n = 10 rate, so that kp = 100 rate^2 stays far above the relative gravity's
    /// 3 n^2, which would otherwise pull a spacecraft off its path faster than the loop brings
    /// it back (in LEO 20 / t_f is ~1/2 of n).
    pub fn tracking_in(duration: f64, rate: f64) -> Self {
        Self::critically_damped((20.0 / duration).max(10.0 * rate))
    }

    /// The dynamic rotation point: omega_n = 16 / t_f, settles (2 %) in about 0.36 t_f.
    pub fn rotation_point(duration: f64) -> Self {
        Self::critically_damped(16.0 / duration)
    }

    /// These gains with each given one in its place.
    pub fn with(self, kp: Option<f64>, kd: Option<f64>) -> Self {
        PdGains {
            kp: kp.unwrap_or(self.kp),
            kd: kd.unwrap_or(self.kd),
        }
    }
}

/// What moves the rotation point during one rotation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PointMotion {
    Fixed,
    Dynamic(PdGains),
}
