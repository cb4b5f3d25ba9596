//! The reference orbit at the origin of the scene's frame: a circular orbit of mean motion n
//! (Hill) or a Keplerian ellipse about the Earth, and the rates of its orbit frame at a time.

use std::f64::consts::{PI, TAU};

/// mu of the Earth (m^3/s^2, EGM96/WGS 84).
pub const MU_EARTH: f64 = 3.986_004_418e14;

/// Newton steps of Kepler's equation at most (quadratic convergence from a start within 1 rad:
/// a handful suffice up to e = 0.99).
const KEPLER_STEPS: usize = 50;

/// The mean motion (rad/s) of a circular Earth orbit of radius `r` (m): n = sqrt(mu / r^3).
pub fn mean_motion_of_radius(r: f64) -> f64 {
    (MU_EARTH / (r * r * r)).sqrt()
}

/// The orbit the scene's origin flies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Orbit {
    /// Circular, of mean motion n (rad/s): the Clohessy-Wiltshire (Hill) frame.
    Circular { mean_motion: f64 },
    /// A Keplerian ellipse about the Earth: semi-major axis (m), eccentricity in [0, 1), and the
    /// true anomaly (rad) at t = 0.
    Elliptic {
        semi_major_axis: f64,
        eccentricity: f64,
        true_anomaly: f64,
    },
}

/// The orbit frame's motion at one time: x radial, y along-track, z orbit normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameRates {
    /// The frame's angle turned since t = 0 about z (rad): f(t) - f(0).
    pub angle: f64,
    /// Its rate f' (rad/s).
    pub rate: f64,
    /// Its rate's derivative f'' (rad/s^2).
    pub rate_dot: f64,
    /// mu / r^3 of the reference (1/s^2): the gravity gradient's scale.
    pub tidal: f64,
    /// The reference's distance from the Earth's centre (m; infinite for a circular orbit given
    /// by its mean motion alone, where only n matters).
    pub radius: f64,
}

impl Orbit {
    /// The mean motion n (rad/s).
    pub fn mean_motion(&self) -> f64 {
        match *self {
            Orbit::Circular { mean_motion } => mean_motion,
            Orbit::Elliptic {
                semi_major_axis: a, ..
            } => mean_motion_of_radius(a),
        }
    }

    /// The period (s; infinite at n = 0).
    pub fn period(&self) -> f64 {
        TAU / self.mean_motion()
    }

    /// The frame's rates at time `t` (s), as [`Reference::rates_at`] gives them.
    pub fn rates_at(&self, t: f64) -> FrameRates {
        self.reference().rates_at(t)
    }

    /// The orbit ready to give its frame's rates at many times.
    pub fn reference(&self) -> Reference {
        Reference {
            orbit: *self,
            kepler: match *self {
                Orbit::Circular { .. } => None,
                Orbit::Elliptic {
                    eccentricity: e,
                    true_anomaly: f0,
                    ..
                } => Some(KeplerFrom::new(e, f0)),
            },
            mean_motion: self.mean_motion(),
        }
    }
}

/// An orbit with what its start alone fixes solved once (Kepler's equation at t = 0), for the
/// planner and the engine, which ask for its rates at thousands of times.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference {
    orbit: Orbit,
    kepler: Option<KeplerFrom>,
    mean_motion: f64,
}

impl Reference {
    /// Whether the orbit is a circle (its frame turns uniformly).
    pub fn is_circular(&self) -> bool {
        self.kepler.is_none()
    }

    /// The frame's rates at time `t` (s): for an ellipse, f' = n (1 + e cos f)^2 / (1 - e^2)^1.5,
    /// mu / r^3 = n^2 (1 + e cos f)^3 / (1 - e^2)^3 and f'' = -2 (mu / r^3) e sin f, with f from
    /// Kepler's equation. With e = 0 these are the circular orbit's numbers exactly.
    pub fn rates_at(&self, t: f64) -> FrameRates {
        let n = self.mean_motion;
        match (self.orbit, self.kepler) {
            (
                Orbit::Elliptic {
                    semi_major_axis: a,
                    eccentricity: e,
                    true_anomaly: f0,
                },
                Some(kepler),
            ) => {
                let (f, cos_f, sin_f) = kepler.true_anomaly_after(n * t);
                ellipse_rates((a, e, f0, n), (f, cos_f, sin_f))
            }
            _ => FrameRates {
                angle: n * t,
                rate: n,
                rate_dot: 0.0,
                tidal: n * n,
                radius: f64::INFINITY,
            },
        }
    }
}

/// The frame's rates on the ellipse (a, e, f0, n) at true anomaly f (with its cosine and sine).
fn ellipse_rates(
    (a, e, f0, n): (f64, f64, f64, f64),
    (f, cos_f, sin_f): (f64, f64, f64),
) -> FrameRates {
    let q = 1.0 - e * e;
    let w = 1.0 + e * cos_f;
    let tidal = n * n * (w * w * w) / (q * q * q);
    FrameRates {
        angle: f - f0,
        rate: n * (w * w) / (q * q.sqrt()),
        rate_dot: -2.0 * tidal * e * sin_f,
        tidal,
        radius: a * q / w,
    }
}

/// Chebyshev terms of the true anomaly over a window (an ellipse's anomaly is analytic in
/// time; away from perigee a few dozen give it to round-off).
const WINDOW_TERMS: usize = 40;

/// A window's series is kept only where it gives f within this (rad) of Kepler's equation at
/// the midpoints between its nodes.
const WINDOW_TOLERANCE: f64 = 1e-13;

/// An ellipse's true anomaly over [t0, t1] as a Chebyshev series fitted to Kepler's equation:
/// the planner asks for the frame's rates at thousands of instants of one rotation, and the
/// series gives each for a sine and a cosine instead of Newton's iterations and two
/// arctangents.
#[derive(Clone, Debug)]
pub struct AnomalyWindow {
    orbit: (f64, f64, f64, f64),
    /// The sine and cosine of the true anomaly at t = 0.
    start_turn: (f64, f64),
    mid: f64,
    half: f64,
    terms: Vec<f64>,
}

impl AnomalyWindow {
    /// The series of `reference` over [t0, t1] (s), None for a circle or where the series
    /// misses [`WINDOW_TOLERANCE`] (a window across a sharp perigee pass).
    pub fn over(reference: &Reference, (t0, t1): (f64, f64)) -> Option<Self> {
        let (
            Orbit::Elliptic {
                semi_major_axis: a,
                eccentricity: e,
                true_anomaly: f0,
            },
            Some(kepler),
        ) = (reference.orbit, reference.kepler)
        else {
            return None;
        };
        let n = reference.mean_motion;
        let anomaly = |t: f64| kepler.true_anomaly_after(n * t).0;
        let (mid, half) = (0.5 * (t0 + t1), 0.5 * (t1 - t0));
        let node = |k: f64| (std::f64::consts::PI * (k + 0.5) / WINDOW_TERMS as f64).cos();
        let values: Vec<f64> = (0..WINDOW_TERMS)
            .map(|k| anomaly(mid + half * node(k as f64)))
            .collect();
        let terms = (0..WINDOW_TERMS)
            .map(|j| {
                let sum: f64 = values
                    .iter()
                    .enumerate()
                    .map(|(k, v)| {
                        v * (std::f64::consts::PI * j as f64 * (k as f64 + 0.5)
                            / WINDOW_TERMS as f64)
                            .cos()
                    })
                    .sum();
                2.0 * sum / WINDOW_TERMS as f64
            })
            .collect();
        let window = AnomalyWindow {
            orbit: (a, e, f0, n),
            start_turn: f0.sin_cos(),
            mid,
            half,
            terms,
        };
        let worst = (0..WINDOW_TERMS - 1)
            .map(|k| {
                let t = mid + half * node(k as f64 + 0.5);
                (window.anomaly(t) - anomaly(t)).abs()
            })
            .fold(0.0, f64::max);
        (half > 0.0 && worst <= WINDOW_TOLERANCE).then_some(window)
    }

    /// The true anomaly at `t` by Clenshaw's recurrence.
    fn anomaly(&self, t: f64) -> f64 {
        let x = (t - self.mid) / self.half;
        let (mut b1, mut b2) = (0.0, 0.0);
        for &c in self.terms[1..].iter().rev() {
            (b1, b2) = (2.0 * x * b1 - b2 + c, b1);
        }
        x * b1 - b2 + 0.5 * self.terms[0]
    }

    /// The frame's rates at `t` (s), None outside the window.
    pub fn rates_at(&self, t: f64) -> Option<FrameRates> {
        self.rates_and_turn_at(t).map(|(rates, _)| rates)
    }

    /// The frame's rates at `t` (s) and the cosine and sine of its angle f - f0 (from f's by
    /// the difference formula), None outside the window.
    pub fn rates_and_turn_at(&self, t: f64) -> Option<(FrameRates, (f64, f64))> {
        if (t - self.mid).abs() > self.half {
            return None;
        }
        let f = self.anomaly(t);
        let (sin_f, cos_f) = f.sin_cos();
        let (sin_0, cos_0) = self.start_turn;
        let turn = (cos_f * cos_0 + sin_f * sin_0, sin_f * cos_0 - cos_f * sin_0);
        Some((ellipse_rates(self.orbit, (f, cos_f, sin_f)), turn))
    }
}

/// Kepler's equation from one true anomaly on one ellipse, what the start fixes computed once.
#[derive(Clone, Copy, Debug, PartialEq)]
struct KeplerFrom {
    e: f64,
    /// The mean anomaly at the start (rad).
    m0: f64,
    /// The whole revolutions of the start (rad).
    f0_rev: f64,
    /// sqrt(1 - e^2).
    sqrt_1me2: f64,
}

impl KeplerFrom {
    fn new(e: f64, f0: f64) -> Self {
        let e0 = (q_sqrt(e) * f0.sin()).atan2(e + f0.cos());
        KeplerFrom {
            e,
            m0: e0 - e * e0.sin(),
            // f0 itself may lie outside (-pi, pi]: count from its own revolution.
            f0_rev: TAU * ((f0 - f0.sin().atan2(f0.cos())) / TAU).round(),
            sqrt_1me2: q_sqrt(e),
        }
    }

    /// The true anomaly (rad, continuous in time) a mean-anomaly advance `dm` (rad) on, with
    /// its cosine and sine (from E's: cos f = (cos E - e) / (1 - e cos E), sin f =
    /// sqrt(1 - e^2) sin E / (1 - e cos E)).
    fn true_anomaly_after(&self, dm: f64) -> (f64, f64, f64) {
        let m = self.m0 + dm;
        // M = m_red + 2 pi k with m_red in [-pi, pi): E and f agree with M at 0 and +-pi, so
        // adding the whole revolutions back keeps f continuous.
        let k = ((m + PI) / TAU).floor();
        let m_red = m - TAU * k;
        let (_, sin_e, cos_e) = eccentric_anomaly(self.e, m_red);
        let (y, x) = (self.sqrt_1me2 * sin_e, cos_e - self.e);
        let w = 1.0 - self.e * cos_e;
        (y.atan2(x) + TAU * k + self.f0_rev, x / w, y / w)
    }
}

/// The true anomaly (rad, continuous in time: it gains 2 pi per revolution) a mean-anomaly
/// advance `dm` (rad) after true anomaly `f0` on an ellipse of eccentricity `e`.
pub fn true_anomaly_after(e: f64, f0: f64, dm: f64) -> f64 {
    KeplerFrom::new(e, f0).true_anomaly_after(dm).0
}

fn q_sqrt(e: f64) -> f64 {
    (1.0 - e * e).sqrt()
}

/// E with E - e sin E = m, m in [-pi, pi) (Newton from E = m + e sin m, kept in [-pi, pi]),
/// and its sine and cosine.
fn eccentric_anomaly(e: f64, m: f64) -> (f64, f64, f64) {
    let mut big_e = if e > 0.8 {
        PI.copysign(m)
    } else {
        m + e * m.sin()
    };
    let (mut sin, mut cos) = big_e.sin_cos();
    for _ in 0..KEPLER_STEPS {
        let step = (big_e - e * sin - m) / (1.0 - e * cos);
        let next = (big_e - step).clamp(-PI, PI);
        let moved = next - big_e;
        big_e = next;
        if step.abs() <= 1e-15 * (1.0 + big_e.abs()) {
            // A last step below E's round-off: its sine and cosine to first order (the
            // second order is below 1e-30).
            (sin, cos) = (sin + moved * cos, cos - moved * sin);
            break;
        }
        (sin, cos) = big_e.sin_cos();
    }
    (big_e, sin, cos)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ellipse(e: f64, f0: f64) -> Orbit {
        Orbit::Elliptic {
            semi_major_axis: 4.2164e7,
            eccentricity: e,
            true_anomaly: f0,
        }
    }

    #[test]
    fn a_circular_earth_orbit_of_42164_km_turns_once_a_sidereal_day() {
        let n = mean_motion_of_radius(42_164_000.0);
        let day = std::f64::consts::TAU / n;
        assert!((day - 86_164.1).abs() < 5.0, "{day}");
    }

    #[test]
    fn a_circle_as_an_ellipse_has_the_circular_rates_exactly() {
        let circle = Orbit::Circular {
            mean_motion: mean_motion_of_radius(4.2164e7),
        };
        for t in [0.0, 1234.5, 86400.0] {
            let (c, e) = (circle.rates_at(t), ellipse(0.0, 0.0).rates_at(t));
            assert_eq!(
                (c.rate, c.rate_dot, c.tidal),
                (e.rate, e.rate_dot.abs(), e.tidal)
            );
            assert!((c.angle - e.angle).abs() < 1e-12 * (1.0 + c.angle));
        }
    }

    #[test]
    fn kepler_gives_back_the_anomaly_after_whole_revolutions_and_is_continuous() {
        for e in [0.1, 0.7, 0.81, 0.95] {
            for f0 in [0.0, 1.0, 3.0, -2.5] {
                let f = true_anomaly_after(e, f0, 2.0 * TAU);
                assert!((f - f0 - 2.0 * TAU).abs() < 1e-9, "e {e} f0 {f0}: {f}");
                let mut last = f0;
                for k in 1..=400 {
                    let f = true_anomaly_after(e, f0, k as f64 * TAU / 200.0);
                    assert!(f > last, "f must rise: {last} then {f}");
                    last = f;
                }
            }
        }
    }

    #[test]
    fn the_rate_is_the_derivative_of_the_angle_and_the_angular_momentum_is_kept() {
        let orbit = ellipse(0.81, PI);
        let h = 0.05;
        for t in [0.0, 5000.0, 40000.0, 70000.0] {
            let (lo, hi, mid) = (
                orbit.rates_at(t - h),
                orbit.rates_at(t + h),
                orbit.rates_at(t),
            );
            let rate = (hi.angle - lo.angle) / (2.0 * h);
            assert!(
                (rate - mid.rate).abs() < 1e-8 * mid.rate,
                "{rate} against {}",
                mid.rate
            );
            let rate_dot = (hi.rate - lo.rate) / (2.0 * h);
            assert!((rate_dot - mid.rate_dot).abs() < 1e-6 * mid.rate * mid.rate + 1e-20);
            // r^2 f' = sqrt(mu a (1 - e^2)).
            let momentum = mid.radius * mid.radius * mid.rate;
            let expected = (MU_EARTH * 4.2164e7 * (1.0 - 0.81 * 0.81)).sqrt();
            assert!((momentum / expected - 1.0).abs() < 1e-12);
            assert!((mid.tidal / (MU_EARTH / mid.radius.powi(3)) - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn an_anomaly_window_gives_kepler_s_rates_to_round_off_or_is_not_made() {
        let semi_major_axis = 36_943_000.0;
        let elliptic = |e: f64, f0: f64| Orbit::Elliptic {
            semi_major_axis,
            eccentricity: e,
            true_anomaly: f0.to_radians(),
        };
        let circle = Orbit::Circular { mean_motion: 7e-5 };
        assert!(AnomalyWindow::over(&circle.reference(), (0.0, 3e4)).is_none());
        let mut made = 0;
        // Near apogee, through perigee, a whole orbit, a mild ellipse.
        for (e, f0, t1) in [
            (0.81, 165.0, 3e4),
            (0.81, -40.0, 3e4),
            (0.81, 0.0, 7.1e4),
            (0.1, 20.0, 6e4),
        ] {
            let reference = elliptic(e, f0).reference();
            let Some(window) = AnomalyWindow::over(&reference, (100.0, 100.0 + t1)) else {
                continue;
            };
            made += 1;
            for k in 0..=1000 {
                let t = 100.0 + t1 * k as f64 / 1000.0;
                let (a, b) = (window.rates_at(t).unwrap(), reference.rates_at(t));
                assert!((a.angle - b.angle).abs() < 1e-12, "e {e} f0 {f0} t {t}");
                for (x, y) in [(a.rate, b.rate), (a.tidal, b.tidal), (a.radius, b.radius)] {
                    assert!((x / y - 1.0).abs() < 1e-12, "e {e} f0 {f0} t {t}: {x} {y}");
                }
                assert!((a.rate_dot - b.rate_dot).abs() < 1e-12 * b.tidal);
            }
            assert!(window.rates_at(99.0).is_none() && window.rates_at(101.0 + t1).is_none());
        }
        // The shipped apogee scene's window at least is made.
        assert!(made >= 2, "{made}");
        assert!(AnomalyWindow::over(&elliptic(0.81, 165.0).reference(), (0.0, 3e4)).is_some());
    }
}
