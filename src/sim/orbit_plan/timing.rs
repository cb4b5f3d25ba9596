//! The pulse fraction and t_f,min in orbit: the least c that keeps every spacecraft's force
//! within its capability at every instant, now with the environment's terms, and J with it.

use crate::sim::cost::cost_of_burn;
use crate::sim::model::Cost;
use crate::sim::optimise::least_over_half;
use crate::sim::profile::{Profile, RootCase};

use super::rotation::{Arm, OrbitRotation, phases};

/// Samples per phase in the search for the largest capability used (the peak is then refined
/// between the samples around the largest).
const PEAK_SAMPLES: usize = 10;

/// Parabolic steps refining a peak at most (each evaluates one vertex; a smooth peak's value
/// settles to round-off in three or four).
const PEAK_STEPS: usize = 6;

/// Doublings of t_f at most in the search for t_f,min: 2^24 t_f leaves the rotation's own
/// terms at 1e-14 of the holding's, so what is still infeasible there is never feasible.
const MAX_DOUBLINGS: usize = 24;

/// Golden-section steps for the least peak over the pulse fraction: the bracket shrinks to
/// 0.618^40 (4e-9) of 1/2, where the peak is flat to round-off.
const GOLDEN_STEPS: usize = 40;

/// Steps of the bracketed root searches (Illinois), at most.
const ROOT_STEPS: usize = 100;

/// Relative width at which a root's bracket is closed.
const ROOT_TOLERANCE: f64 = 1e-13;

/// Relative tolerance within which t_f = t_f,min is the double root (case 2).
const DOUBLE_ROOT_TOLERANCE: f64 = 1e-9;

/// The profile's numbers in orbit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitTiming {
    pub c: f64,
    pub root_case: RootCase,
    /// The least t_f for which some pulse fraction keeps every force within its capability (s).
    pub tf_min: f64,
    /// The least t_f for which c = 1/2 does (s).
    pub tf4: f64,
    /// The spacecraft that bounds c.
    pub limiting: usize,
}

/// Why no profile flies the rotation in orbit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TimingError {
    /// The duration is below t_f,min (s) here.
    TooShort { tf_min: f64 },
    /// No duration keeps every force within its capability: the environment alone asks more
    /// of spacecraft `spacecraft` somewhere along its path than it gives.
    Never { spacecraft: usize },
}

/// The least c in (lo, hi] with `h(c) <= 0`, h(lo) > 0 >= h(hi): Illinois steps on ln c, kept
/// on the feasible side.
fn root_in(h: &dyn Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    let (mut a, mut b) = (lo.ln(), hi.ln());
    let (mut fa, mut fb) = (h(lo), h(hi));
    let mut side = 0;
    for _ in 0..ROOT_STEPS {
        if (b - a).abs() <= ROOT_TOLERANCE {
            break;
        }
        let x = (b - fb * (b - a) / (fb - fa)).clamp(a.min(b), a.max(b));
        // A step that lands on an end (a flat or huge h) bisects instead.
        let x = if x == a || x == b { 0.5 * (a + b) } else { x };
        let fx = h(x.exp());
        if fx > 0.0 {
            (a, fa) = (x, fx);
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            (b, fb) = (x, fx);
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
    }
    b.exp()
}

/// The least of `f` over (0, 1/2]: (c, f(c)).
fn least_over_c(f: &dyn Fn(f64) -> f64) -> (f64, f64) {
    least_over_half(f, GOLDEN_STEPS)
}

/// The largest of `f` near an interior peak bracketed by `around` (three instants, the middle
/// one the largest): successive parabolic interpolation, each vertex evaluated and kept with
/// its two best neighbours. The largest value evaluated is returned.
fn largest_near(f: &dyn Fn(f64) -> f64, mut around: [(f64, f64); 3]) -> f64 {
    let mut top = around[1].1;
    for _ in 0..PEAK_STEPS {
        let [(a, fa), (b, fb), (c, fc)] = around;
        let (p, q) = ((b - a) * (fb - fc), (b - c) * (fb - fa));
        let denominator = 2.0 * (p - q);
        if denominator == 0.0 {
            break;
        }
        let x = b - ((b - a) * p - (b - c) * q) / denominator;
        if !(x > a && x < c) || (x - b).abs() <= 1e-12 * (c - a) {
            break;
        }
        let fx = f(x);
        top = top.max(fx);
        around = match (x < b, fx >= fb) {
            (true, true) => [(a, fa), (x, fx), (b, fb)],
            (true, false) => [(x, fx), (b, fb), (c, fc)],
            (false, true) => [(b, fb), (x, fx), (c, fc)],
            (false, false) => [(a, fa), (b, fb), (x, fx)],
        };
    }
    top
}

impl OrbitRotation<'_> {
    /// The largest fraction of its capability any spacecraft uses over `profile`, and which.
    ///
    /// Each phase is sampled at [`PEAK_SAMPLES`] instants shared by every spacecraft (the turn
    /// and the reference orbit solved once per instant); a spacecraft's largest sample inside a
    /// phase is refined by successive parabolas through it and its neighbours.
    fn peak(&self, arms: &[Arm], profile: &Profile) -> (f64, usize) {
        let mut best = (0.0_f64, 0);
        for ph in phases(profile) {
            if ph.end <= ph.start {
                continue;
            }
            let step = (ph.end - ph.start) / (PEAK_SAMPLES - 1) as f64;
            let at = |k: usize| ph.start + k as f64 * step;
            let instants: [_; PEAK_SAMPLES] =
                std::array::from_fn(|k| self.instant(profile, ph.alpha, at(k)));
            for (i, arm) in arms.iter().enumerate() {
                let samples: [f64; PEAK_SAMPLES] = std::array::from_fn(|k| {
                    self.capability_used(arm, &self.push(arm, &instants[k]))
                });
                let k = (0..PEAK_SAMPLES)
                    .max_by(|&a, &b| samples[a].total_cmp(&samples[b]))
                    .expect("samples");
                let top = if k > 0 && k + 1 < PEAK_SAMPLES {
                    let used = |t: f64| {
                        self.capability_used(
                            arm,
                            &self.push(arm, &self.instant(profile, ph.alpha, t)),
                        )
                    };
                    let around = [
                        (at(k - 1), samples[k - 1]),
                        (at(k), samples[k]),
                        (at(k + 1), samples[k + 1]),
                    ];
                    largest_near(&used, around)
                } else {
                    samples[k]
                };
                if top > best.0 || top.is_nan() {
                    best = (top, i);
                }
            }
        }
        best
    }

    /// The peak at pulse fraction `c` and duration `tf`.
    fn peak_at(&self, arms: &[Arm], c: f64, tf: f64) -> f64 {
        self.peak(arms, &Profile::new(self.angle, tf, c * tf)).0
    }

    /// The pulse fraction at `uv`, as [`OrbitRotation::timing`] gives it, without t_f,min and
    /// t_f,4 (what J needs); None where no pulse fraction flies the rotation in its duration.
    pub fn pulse_fraction(&self, uv: [f64; 2]) -> Option<f64> {
        let arms = self.arms(uv);
        let tf = self.duration;
        let h = |c: f64| self.peak_at(&arms, c, tf) - 1.0;
        if h(0.5) <= 0.0 {
            return Some(self.root_below(&h, 0.5));
        }
        let (c_min, least) = least_over_c(&|c| self.peak_at(&arms, c, tf));
        if least > 1.0 + DOUBLE_ROOT_TOLERANCE {
            return None;
        }
        Some(if least >= 1.0 - DOUBLE_ROOT_TOLERANCE {
            c_min
        } else {
            self.root_below(&h, c_min)
        })
    }

    /// The least c in (0, hi] with h(c) <= 0 (h(hi) <= 0; h grows without bound as c -> 0).
    fn root_below(&self, h: &dyn Fn(f64) -> f64, hi: f64) -> f64 {
        let mut lo = 0.5 * hi;
        while h(lo) <= 0.0 {
            if lo < 1e-12 {
                return lo;
            }
            lo *= 0.25;
        }
        root_in(h, lo, hi)
    }

    /// The pulse fraction, root case, t_f,min and t_f,4 at `uv`.
    pub fn timing(&self, uv: [f64; 2]) -> Result<OrbitTiming, TimingError> {
        let arms = self.arms(uv);
        let tf = self.duration;
        let least_at = |tf: f64| least_over_c(&|c| self.peak_at(&arms, c, tf));
        // Never: the spacecraft that asks the most of its thrust at the longest t_f tried.
        let never = |_| {
            let longest = tf * (1u64 << MAX_DOUBLINGS) as f64;
            let spacecraft = self
                .peak(&arms, &Profile::new(self.angle, longest, 0.5 * longest))
                .1;
            TimingError::Never { spacecraft }
        };
        let tf_min = self
            .least_duration(&|tf| least_at(tf).1 - 1.0, tf)
            .map_err(never)?;
        let tf4 = self
            .least_duration(&|tf| self.peak_at(&arms, 0.5, tf) - 1.0, tf)
            .map_err(never)?;
        let (c_min, least) = least_at(tf);
        if least > 1.0 + DOUBLE_ROOT_TOLERANCE {
            return Err(TimingError::TooShort { tf_min });
        }
        let h = |c: f64| self.peak_at(&arms, c, tf) - 1.0;
        let (c, root_case) = if least >= 1.0 - DOUBLE_ROOT_TOLERANCE {
            (c_min, RootCase::Double)
        } else if h(0.5) <= 0.0 {
            (self.root_below(&h, 0.5), RootCase::One)
        } else {
            (self.root_below(&h, c_min), RootCase::Two)
        };
        let limiting = self.peak(&arms, &self.profile_of(c)).1;
        Ok(OrbitTiming {
            c,
            root_case,
            tf_min,
            tf4,
            limiting,
        })
    }

    /// The least t_f with `h(t_f) <= 0`, from a guess: the bracket grows by factors of two
    /// (the peak falls as 1 / t_f^2 in free space, towards the holding's as t_f grows in orbit).
    fn least_duration(&self, h: &dyn Fn(f64) -> f64, guess: f64) -> Result<f64, ()> {
        let (mut lo, mut hi) = (guess, guess);
        if h(guess) <= 0.0 {
            while h(lo) <= 0.0 {
                hi = lo;
                lo *= 0.5;
                if lo < 1e-9 * guess {
                    return Ok(hi);
                }
            }
        } else {
            let mut grown = 0;
            while h(hi) > 0.0 {
                lo = hi;
                hi *= 2.0;
                grown += 1;
                if grown > MAX_DOUBLINGS {
                    return Err(());
                }
            }
        }
        Ok(root_in(h, lo, hi))
    }
    /// J (eq. 2 or 3 with this fuel) at `uv`; infinite where the point cannot fly the rotation
    /// or a tank would run dry.
    pub fn cost(&self, uv: [f64; 2], cost: Cost, mu: f64) -> f64 {
        let Some(c) = self.pulse_fraction(uv) else {
            return f64::INFINITY;
        };
        cost_of_burn(
            self.spacecraft,
            &self.constant_mass_fuel(uv, &self.profile_of(c)),
            cost,
            mu,
        )
    }
}
