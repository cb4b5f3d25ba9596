//! The linearised relative motion about a reference orbit (`Environment::natural_acceleration`)
//! against the full two-body motion of the reference and a deputy, in the orbit frame and in the
//! inertial axes, and against the Clohessy-Wiltshire closed form for a circular orbit.
//!
//! The truth: the reference flies Kepler's closed form (solved here, independently of
//! `pivot::sim::orbit`), the deputy's offset from it is integrated in inertial axes under the
//! exact difference of the two point-mass gravities, by RK4 with a fixed step (converged: see
//! `the_two_body_flights_are_converged_in_the_step`). The deputy starts at s along a fixed
//! direction with radial, along-track and normal parts, with the along-track velocity in the
//! orbit frame that matches the reference's energy to first order (no along-track drift in the
//! linear model, so the separation stays about s).

use std::f64::consts::TAU;

use nalgebra::{Rotation3, SVector, Vector3};
use pivot::sim::orbit::{Environment, Hold, MU_EARTH, Orbit, mean_motion_of_radius};

type State = SVector<f64, 6>;

/// The reference's perigee radius for every eccentricity (m, about 620 km up): a = R_P / (1 - e).
const R_P: f64 = 7.0e6;
const ECCENTRICITIES: [f64; 3] = [0.0, 0.1, 0.7];
/// True anomalies at t = 0 (rad): perigee, past it, near apogee, before perigee.
const STARTS: [f64; 4] = [0.0, 1.0, 3.0, 5.0];
/// The deputy's initial separations (m), each ten times the last.
const SEPARATIONS: [f64; 3] = [100.0, 1_000.0, 10_000.0];
/// The unit direction of the initial separation in the orbit frame (radial, along-track, normal).
const DIRECTION: [f64; 3] = [0.6, 0.64, 0.48];
/// RK4 steps per orbit, and the points of the orbit the flights are compared at.
const STEPS: usize = 10_000;
const SAMPLES: usize = 200;
/// The largest gap between the linear and the two-body motion, in units of s * (s / R_P): the
/// linearisation error is second order in the separation. Over a quarter orbit (in time) one
/// bound for every e; over one orbit one per e in ECCENTRICITIES, since the gap is then mostly
/// the along-track drift of the O(s^2) difference in energy, which grows with a / r_p and e.
const C_QUARTER: f64 = 7.0;
const C_ORBIT: [f64; 3] = [8.0, 11.0, 250.0];
/// error(10 s) / error(s), over the quarter and over the orbit.
const SCALING: std::ops::RangeInclusive<f64> = 70.0..=130.0;

/// One classical RK4 step of y' = f(t, y).
fn rk4<const D: usize>(
    f: &impl Fn(f64, &SVector<f64, D>) -> SVector<f64, D>,
    t: f64,
    y: &SVector<f64, D>,
    h: f64,
) -> SVector<f64, D> {
    let k1 = f(t, y);
    let k2 = f(t + 0.5 * h, &(y + 0.5 * h * k1));
    let k3 = f(t + 0.5 * h, &(y + 0.5 * h * k2));
    let k4 = f(t + h, &(y + h * k3));
    y + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
}

/// y(t) at SAMPLES + 1 equally spaced times over [0, span], `steps` RK4 steps in all.
fn flight<const D: usize>(
    f: impl Fn(f64, &SVector<f64, D>) -> SVector<f64, D>,
    y0: SVector<f64, D>,
    span: f64,
    steps: usize,
) -> Vec<SVector<f64, D>> {
    assert_eq!(steps % SAMPLES, 0);
    let h = span / steps as f64;
    let mut y = y0;
    let mut out = vec![y];
    for i in 0..steps {
        y = rk4(&f, i as f64 * h, &y, h);
        if (i + 1) % (steps / SAMPLES) == 0 {
            out.push(y);
        }
    }
    out
}

fn position(y: &State) -> Vector3<f64> {
    y.fixed_rows::<3>(0).into()
}

fn state(r: Vector3<f64>, v: Vector3<f64>) -> State {
    State::from_iterator(r.iter().chain(v.iter()).copied())
}

/// The reference on its ellipse at one time, in perifocal axes (x to perigee, z its angular
/// momentum): true anomaly, position, velocity and the orbit frame's rate f'.
struct OnOrbit {
    f: f64,
    r: Vector3<f64>,
    v: Vector3<f64>,
    rate: f64,
}

impl OnOrbit {
    /// The turn from perifocal axes to the orbit frame (x radial, y along-track, z normal).
    fn to_orbit_frame(&self) -> Rotation3<f64> {
        Rotation3::from_axis_angle(&Vector3::z_axis(), -self.f)
    }
}

/// Kepler's closed form for the reference.
struct Kepler {
    a: f64,
    e: f64,
    n: f64,
    m0: f64,
}

impl Kepler {
    fn new(a: f64, e: f64, f0: f64) -> Kepler {
        let e0 = ((1.0 - e * e).sqrt() * f0.sin()).atan2(e + f0.cos());
        Kepler {
            a,
            e,
            n: mean_motion_of_radius(a),
            m0: e0 - e * e0.sin(),
        }
    }

    fn at(&self, t: f64) -> OnOrbit {
        let (a, e) = (self.a, self.e);
        let m = self.m0 + self.n * t;
        let mut big_e = if e < 0.8 { m } else { std::f64::consts::PI };
        for _ in 0..30 {
            let step = (big_e - e * big_e.sin() - m) / (1.0 - e * big_e.cos());
            big_e -= step;
            if step.abs() < 1e-15 {
                break;
            }
        }
        let f = 2.0
            * ((1.0 + e).sqrt() * (0.5 * big_e).sin())
                .atan2((1.0 - e).sqrt() * (0.5 * big_e).cos());
        let p = a * (1.0 - e * e);
        let r = p / (1.0 + e * f.cos());
        let speed = (MU_EARTH / p).sqrt();
        OnOrbit {
            f,
            r: r * Vector3::new(f.cos(), f.sin(), 0.0),
            v: speed * Vector3::new(-f.sin(), e + f.cos(), 0.0),
            rate: (MU_EARTH * p).sqrt() / (r * r),
        }
    }
}

fn gravity(r: &Vector3<f64>) -> Vector3<f64> {
    -MU_EARTH / r.norm().powi(3) * r
}

/// One reference ellipse, start and separation.
#[derive(Clone, Copy, Debug)]
struct Case {
    e: f64,
    f0: f64,
    s: f64,
}

impl Case {
    fn orbit(&self) -> Orbit {
        Orbit::Elliptic {
            semi_major_axis: R_P / (1.0 - self.e),
            eccentricity: self.e,
            true_anomaly: self.f0,
        }
    }

    fn kepler(&self) -> Kepler {
        Kepler::new(R_P / (1.0 - self.e), self.e, self.f0)
    }

    fn period(&self) -> f64 {
        TAU / self.kepler().n
    }

    /// The deputy's relative state at t = 0 in the orbit frame: s along DIRECTION, and the
    /// along-track velocity that zeroes the first-order energy difference
    /// V . (v + f' z x r) + mu (R . r) / R^3 (for a circle, vy = -2 n x).
    fn start(&self) -> State {
        let c = self.kepler().at(0.0);
        let (big_r, w) = (c.r.norm(), c.rate);
        let radial_speed = c.r.dot(&c.v) / big_r;
        let r = self.s * Vector3::from(DIRECTION);
        let vy = radial_speed * r.y / big_r - w * r.x - MU_EARTH * r.x / (big_r.powi(3) * w);
        state(r, Vector3::new(0.0, vy, 0.0))
    }
}

/// The deputy's true relative position at the samples over one orbit: in the orbit frame, and in
/// the inertial axes equal to the orbit frame at t = 0.
fn two_body(case: Case, steps: usize) -> Vec<(Vector3<f64>, Vector3<f64>)> {
    let kepler = case.kepler();
    let c0 = kepler.at(0.0);
    let y0 = case.start();
    let (r0, v0) = (position(&y0), y0.fixed_rows::<3>(3).into_owned());
    // Orbit frame to perifocal axes; the inertial velocity adds f' z x r.
    let back = c0.to_orbit_frame().inverse();
    let start = state(back * r0, back * (v0 + c0.rate * Vector3::z().cross(&r0)));
    let relative = |t: f64, y: &State| {
        let big_r = kepler.at(t).r;
        let r = position(y);
        let a = gravity(&(big_r + r)) - gravity(&big_r);
        state(y.fixed_rows::<3>(3).into(), a)
    };
    let samples = flight(relative, start, case.period(), steps);
    let dt = case.period() / SAMPLES as f64;
    let fixed = c0.to_orbit_frame();
    (samples.iter().enumerate())
        .map(|(i, y)| {
            let frame = kepler.at(i as f64 * dt).to_orbit_frame();
            (frame * position(y), fixed * position(y))
        })
        .collect()
}

/// The linear model's relative position at the samples over one orbit, in the plan frame of
/// `hold`, from the same initial relative state.
fn linear(case: Case, hold: Hold, steps: usize) -> Vec<Vector3<f64>> {
    let env = Environment {
        orbit: Some(case.orbit()),
        hold,
    };
    let mut y0 = case.start();
    if hold == Hold::Inertial {
        let (r0, w) = (position(&y0), env.rates_at(0.0).rate);
        let v = y0.fixed_rows::<3>(3) + w * Vector3::z().cross(&r0);
        y0 = state(r0, v);
    }
    let dynamics = |t: f64, y: &State| {
        let (r, v) = (position(y), y.fixed_rows::<3>(3).into_owned());
        state(v, env.natural_acceleration(t, &r, &v))
    };
    let samples = flight(dynamics, y0, case.period(), steps);
    samples.iter().map(position).collect()
}

fn largest_gap(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(p, q)| (p - q).norm())
        .fold(0.0, f64::max)
}

/// The linearisation error over the first quarter of the orbit and over the whole orbit, for
/// every separation, in the plan frame of `hold`.
fn errors(e: f64, f0: f64, hold: Hold) -> [[f64; 2]; 3] {
    SEPARATIONS.map(|s| {
        let case = Case { e, f0, s };
        let truth: Vec<_> = (two_body(case, STEPS).into_iter())
            .map(|(lvlh, fixed)| if hold == Hold::Lvlh { lvlh } else { fixed })
            .collect();
        let model = linear(case, hold, STEPS);
        let quarter = SAMPLES / 4 + 1;
        [
            largest_gap(&truth[..quarter], &model[..quarter]),
            largest_gap(&truth, &model),
        ]
    })
}

/// Prints the table, then asserts the bounds and the quadratic growth, for every e and start.
fn check_second_order(hold: Hold) {
    let mut table = format!(
        "{hold:?}, r_p = {R_P:e} m: the largest gap (m) between the linear and the two-body motion, \
         C = gap / s / (s / r_p), ratio = gap(s) / gap(s / 10)\n   e   f0   s (m)    s/r_p | \
         quarter orbit:   gap   gap/s      C  ratio |   one orbit:   gap   gap/s      C  ratio\n"
    );
    let mut failures = Vec::new();
    for (&e, c_orbit) in ECCENTRICITIES.iter().zip(C_ORBIT) {
        for f0 in STARTS {
            let err = errors(e, f0, hold);
            for (i, &s) in SEPARATIONS.iter().enumerate() {
                table += &format!("{e:4.1} {f0:4.1} {s:7.0} {:8.2e} |", s / R_P);
                for (span, bound) in [(0, C_QUARTER), (1, c_orbit)] {
                    let gap = err[i][span];
                    let c = gap / s / (s / R_P);
                    let ratio = if i > 0 { gap / err[i - 1][span] } else { 100.0 };
                    let shown = if i > 0 {
                        format!("{ratio:6.2}")
                    } else {
                        "     -".into()
                    };
                    table += &format!(" {gap:20.3e} {:7.1e} {c:6.2} {shown} |", gap / s);
                    if c >= bound || !SCALING.contains(&ratio) {
                        failures.push(format!(
                            "e {e} f0 {f0} s {s} span {span}: C {c}, ratio {ratio}"
                        ));
                    }
                }
                table += "\n";
            }
        }
    }
    eprintln!("{table}");
    assert!(
        failures.is_empty(),
        "C over {C_QUARTER} / {C_ORBIT:?} or ratio out of {SCALING:?}: {failures:#?}"
    );
}

#[test]
fn the_linear_orbit_frame_motion_follows_two_body_motion_to_second_order_in_the_separation() {
    check_second_order(Hold::Lvlh);
}

#[test]
fn the_linear_motion_in_inertial_axes_follows_two_body_motion_and_the_orbit_frames_motion() {
    check_second_order(Hold::Inertial);
    // The two linear models are one model in two frames: they agree to the integration's error
    // (largest at e = 0.7, where the gradient's direction turns fast at perigee: 6e-10 s).
    for e in ECCENTRICITIES {
        let case = Case {
            e,
            f0: 1.0,
            s: 1_000.0,
        };
        let env = Environment {
            orbit: Some(case.orbit()),
            hold: Hold::Inertial,
        };
        let dt = case.period() / SAMPLES as f64;
        let fixed: Vec<_> = (linear(case, Hold::Inertial, STEPS).iter().enumerate())
            .map(|(i, p)| env.to_orbit_frame(i as f64 * dt) * p)
            .collect();
        let gap = largest_gap(&fixed, &linear(case, Hold::Lvlh, STEPS));
        eprintln!("e {e}: linear in inertial axes against the orbit frame: {gap:.1e} m");
        assert!(gap < 1e-8 * case.s, "e {e}: {gap:e} m");
    }
}

#[test]
fn the_two_body_flights_are_converged_in_the_step() {
    // Halving the step moves the flights by far less than the smallest gap measured (s = 100 m,
    // over the quarter orbit), so the gaps are the model's, not the integrator's.
    for e in ECCENTRICITIES {
        for f0 in STARTS {
            let case = Case {
                e,
                f0,
                s: SEPARATIONS[0],
            };
            let truth = |steps| -> Vec<_> { two_body(case, steps).iter().map(|p| p.0).collect() };
            let (truth, truth_fine) = (truth(STEPS), truth(2 * STEPS));
            let (model, model_fine) = (
                linear(case, Hold::Lvlh, STEPS),
                linear(case, Hold::Lvlh, 2 * STEPS),
            );
            let quarter = SAMPLES / 4 + 1;
            let gap = largest_gap(&truth[..quarter], &model[..quarter]);
            let moved = largest_gap(&truth, &truth_fine).max(largest_gap(&model, &model_fine));
            eprintln!(
                "e {e} f0 {f0}: halving the step moves the flights {moved:.1e} m, gap {gap:.3e} m"
            );
            assert!(
                moved < 1e-3 * gap,
                "e {e} f0 {f0}: {moved:e} m against {gap:e} m"
            );
        }
    }
}

#[test]
fn a_circular_orbit_gives_the_clohessy_wiltshire_closed_form() {
    let n = mean_motion_of_radius(R_P);
    let env = Environment {
        orbit: Some(Orbit::Circular { mean_motion: n }),
        hold: Hold::Lvlh,
    };
    let [x0, y0, z0, vx0, vy0, vz0] = [120.0, -300.0, 50.0, 0.05, -0.2, 0.03];
    let closed_form = |t: f64| {
        let (s, c, nt) = ((n * t).sin(), (n * t).cos(), n * t);
        State::from([
            (4.0 - 3.0 * c) * x0 + s / n * vx0 + 2.0 / n * (1.0 - c) * vy0,
            6.0 * (s - nt) * x0 + y0 - 2.0 / n * (1.0 - c) * vx0 + (4.0 * s - 3.0 * nt) / n * vy0,
            c * z0 + s / n * vz0,
            3.0 * n * s * x0 + c * vx0 + 2.0 * s * vy0,
            6.0 * n * (c - 1.0) * x0 - 2.0 * s * vx0 + (4.0 * c - 3.0) * vy0,
            -n * s * z0 + c * vz0,
        ])
    };
    let dynamics = |t: f64, y: &State| {
        let (r, v) = (position(y), y.fixed_rows::<3>(3).into_owned());
        state(v, env.natural_acceleration(t, &r, &v))
    };
    let period = TAU / n;
    let numeric = flight(dynamics, closed_form(0.0), period, 4_000);
    let exact: Vec<_> = (0..=SAMPLES)
        .map(|i| closed_form(i as f64 * period / SAMPLES as f64))
        .collect();
    for (part, rows) in [("position", 0), ("velocity", 3)] {
        let scale = exact
            .iter()
            .map(|y| y.fixed_rows::<3>(rows).norm())
            .fold(0.0, f64::max);
        let gap = (numeric.iter().zip(&exact))
            .map(|(a, b)| (a - b).fixed_rows::<3>(rows).norm())
            .fold(0.0, f64::max);
        eprintln!(
            "Clohessy-Wiltshire {part}: {:e} of the largest",
            gap / scale
        );
        assert!(gap < 1e-9 * scale, "{part}: {gap:e} against {scale:e}");
    }
}
