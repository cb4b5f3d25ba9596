//! The pulse fraction and t_f,min in orbit: the least c that keeps every spacecraft's force
//! within its capability at every instant, now with the environment's terms, and J with it.

use crate::sim::cost::cost_of_burn;
use crate::sim::model::Cost;
use crate::sim::optimise::{brent_min_from, regula_falsi};
use crate::sim::profile::{Profile, RootCase};

use super::rotation::{Arm, Instant, OrbitRotation, Phase, Turn, phases};

/// Samples per phase in the search for the largest capability used (the peak is then refined
/// between the samples around the largest).
const PEAK_SAMPLES: usize = 10;

/// A sampled peak whose parabola stays below this part of the largest sample is not refined:
/// refining moves a smooth peak by far less, and a kinked one (thrusters) by a few percent.
const PRUNED_BELOW: f64 = 0.75;

/// Parabolic steps refining a peak at most (each evaluates one vertex; a smooth peak's value
/// settles to round-off in three or four).
const PEAK_STEPS: usize = 6;

/// Doublings of t_f at most in the search for t_f,min: 2^24 t_f leaves the rotation's own
/// terms at 1e-14 of the holding's, so what is still infeasible there is never feasible.
const MAX_DOUBLINGS: usize = 24;

/// The least peak over the pulse fraction is found to this c (absolute; Brent's method adds
/// sqrt(eps) relative, where a smooth least is flat to round-off).
const LEAST_TOLERANCE: f64 = 1e-10;

/// The least of the whole peak over c is first found to this c (absolute) by Brent's method,
/// then at the kink or the smooth least of one term there.
const LOOSE_LEAST: f64 = 1e-5;

/// The terms on top either side of that least are asked this part of c away from it: beyond
/// [`LOOSE_LEAST`] for any c above 1e-2.
const KINK_PROBE: f64 = 1e-3;

/// Evaluations of the peak for its least over c at most (a smooth least takes about ten).
const LEAST_EVALUATIONS: usize = 100;

/// Where the search over the whole of (0, 1/2] starts, as a part of 1/2 (the golden section's).
const GOLDEN_START: f64 = 0.381_966_011_250_105_1;

/// A least over c above this part of 1/2 is the end c = 1/2 (Brent's method never evaluates
/// the end itself), not a start for a nearby point's search.
const EDGE: f64 = 1.0 - 1e-6;

/// The bracket about a nearby point's least, in ln c each way.
const NEAR_BRACKET: f64 = 0.01;

/// A c where the peak is within this of 1 (a few ulps), on the feasible side, is the root:
/// round-off decides the rest.
const ROOT_SETTLED: f64 = 4.0 * f64::EPSILON;

/// Relative width at which a root's bracket is closed.
const ROOT_TOLERANCE: f64 = 1e-13;

/// The first step in ln c from a nearby point's pulse fraction: the simplex's late points
/// move c by less than this.
const NEAR_STEP: f64 = 1e-4;

/// Each step of a bracketing search in ln c is this many times the last.
const STEP_GROWTH: f64 = 4.0;

/// The first step down in ln c from c = 1/2 (to 0.35).
const FROM_HALF: f64 = 0.35;

/// The first step down in ln c from the least peak's c (the root is near it where the least
/// is near 1).
const FROM_LEAST: f64 = 1e-2;

/// Steps up from a nearby point's pulse fraction at most (to 5 [`NEAR_STEP`]): a c further up
/// is searched from the least peak over c, which also tells whether any c flies.
const NEAR_STEPS_UP: usize = 2;

/// Relative tolerance within which t_f = t_f,min is the double root (case 2).
pub(super) const DOUBLE_ROOT_TOLERANCE: f64 = 1e-9;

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

/// What the pulse fraction found at a nearby point, to start from at the next: J's
/// minimiser asks at points near each other.
#[derive(Clone, Copy, Debug, Default)]
pub struct Near {
    /// The pulse fraction.
    pub c: Option<f64>,
    /// Where the peak was least over c (searched only where c = 1/2 does not fly).
    pub least: Option<f64>,
    /// The spacecraft and phase whose peak was the whole peak there.
    pub term: Option<(usize, usize)>,
    /// The spacecraft and phase whose peak bounded the pulse fraction.
    pub root_term: Option<(usize, usize)>,
}

/// The least c in (lo, hi] with `h(c) <= 0`, given h(lo) > 0 >= h(hi): regula falsi on
/// ln c, kept on the feasible side.
fn root_in(h: &dyn Fn(f64) -> f64, lo: (f64, f64), hi: (f64, f64)) -> f64 {
    let g = |x: f64| h(x.exp());
    let (a, b) = ((lo.0.ln(), lo.1), (hi.0.ln(), hi.1));
    regula_falsi(&g, a, b, (ROOT_TOLERANCE, ROOT_SETTLED)).exp()
}

/// The least c with `h(c) <= 0`, bracketed from `c0`, a nearby point's pulse fraction: down
/// from it where it flies with margin ([`root_down`]), else at most [`NEAR_STEPS_UP`] steps up.
/// The feasible c being one interval, the root found is the least; None where the steps
/// up reach no c that flies with margin (c0 above the interval, none, a double root, or a c
/// further up: the whole search decides).
fn root_near(h: &dyn Fn(f64) -> f64, c0: f64) -> Option<f64> {
    let h0 = h(c0);
    if h0 <= 0.0 {
        return (h0 < -DOUBLE_ROOT_TOLERANCE).then(|| root_down(h, (c0, h0), NEAR_STEP));
    }
    let (mut from, mut step) = ((c0, h0), NEAR_STEP);
    for _ in 0..NEAR_STEPS_UP {
        let c = c0 * step.exp();
        if c > 0.5 {
            return None;
        }
        let hc = h(c);
        if hc <= 0.0 {
            return (hc < -DOUBLE_ROOT_TOLERANCE).then(|| root_in(h, from, (c, hc)));
        }
        (from, step) = ((c, hc), STEP_GROWTH * step);
    }
    None
}

/// The least c with `h(c) <= 0` below `hi` = (c, h(c)) with h(c) <= 0: steps down in ln c
/// from `first`, each [`STEP_GROWTH`] times the last, until h(c) > 0 (h grows without bound
/// as c -> 0), then the root between.
fn root_down(h: &dyn Fn(f64) -> f64, hi: (f64, f64), first: f64) -> f64 {
    let (mut from, mut step) = (hi, first);
    loop {
        let c = hi.0 * (-step).exp();
        let hc = h(c);
        if hc > 0.0 {
            return root_in(h, (c, hc), from);
        }
        if c < 1e-12 {
            return c;
        }
        (from, step) = ((c, hc), STEP_GROWTH * step);
    }
}

/// The least of `f` over (0, 1/2] with `half` = f(1/2): (c, f(c)), 1/2 itself if no lower
/// value is found. Brent's method inside [`NEAR_BRACKET`] of `near`, a nearby point's least,
/// where the least lies inside that bracket, else over the whole of (0, 1/2).
fn least_over_c(f: &dyn Fn(f64) -> f64, half: f64, near: Option<f64>) -> (f64, f64) {
    least_over_c_to(f, half, near, LEAST_TOLERANCE)
}

/// [`least_over_c`] to `tolerance` in c.
fn least_over_c_to(
    f: &dyn Fn(f64) -> f64,
    half: f64,
    near: Option<f64>,
    tolerance: f64,
) -> (f64, f64) {
    let whole =
        |start: [(f64, f64); 3]| brent_min_from(f, (0.0, 0.5), start, tolerance, LEAST_EVALUATIONS);
    let least = match near {
        Some(c0) => {
            let at = |c: f64| (c, f(c));
            let (lo, mid, hi) = (
                at(c0 * (-NEAR_BRACKET).exp()),
                at(c0),
                at((c0 * NEAR_BRACKET.exp()).min(0.5)),
            );
            let mut three = [mid, lo, hi];
            three.sort_by(|p, q| p.1.total_cmp(&q.1));
            if three[0] == mid {
                let bracket = (lo.0, hi.0);
                brent_min_from(f, bracket, three, tolerance, LEAST_EVALUATIONS)
            } else {
                whole(three)
            }
        }
        None => {
            let c = 0.5 * GOLDEN_START;
            whole([(c, f(c)); 3])
        }
    };
    if half <= least.1 { (0.5, half) } else { least }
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

/// The largest fraction of its capability a force uses over a profile: how much, by which
/// spacecraft and in which phase.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Peak {
    value: f64,
    spacecraft: usize,
    phase: usize,
}

/// One spacecraft's samples over one phase: the largest, and where it is inside the phase its
/// neighbours with the peak of the parabola through the three.
struct Sampled {
    phase: Phase,
    phase_index: usize,
    spacecraft: usize,
    top: f64,
    around: Option<[(f64, f64); 3]>,
    estimate: f64,
}

impl Sampled {
    fn of(
        phase: Phase,
        step: f64,
        (spacecraft, phase_index): (usize, usize),
        samples: [f64; PEAK_SAMPLES],
    ) -> Self {
        let k = (0..PEAK_SAMPLES)
            .max_by(|&a, &b| samples[a].total_cmp(&samples[b]))
            .expect("samples");
        let at = |k: usize| phase.start + k as f64 * step;
        let around =
            (k > 0 && k + 1 < PEAK_SAMPLES).then(|| [k - 1, k, k + 1].map(|j| (at(j), samples[j])));
        // The vertex of the parabola through equally spaced neighbours (f0, f1, f2).
        let estimate = around.map_or(samples[k], |[(_, f0), (_, f1), (_, f2)]| {
            let curvature = f0 - 2.0 * f1 + f2;
            if curvature < 0.0 {
                f1 - (f2 - f0) * (f2 - f0) / (8.0 * curvature)
            } else {
                f1
            }
        });
        Sampled {
            phase,
            phase_index,
            spacecraft,
            top: samples[k],
            around,
            estimate,
        }
    }
}

impl OrbitRotation<'_> {
    /// The largest fraction of its capability any spacecraft uses over `profile`, and which.
    ///
    /// Each phase is sampled at [`PEAK_SAMPLES`] instants shared by every spacecraft (the turn
    /// and the reference orbit solved once per instant); a spacecraft's largest sample inside a
    /// phase is refined by successive parabolas through it and its neighbours, unless the
    /// parabola through them peaks below [`PRUNED_BELOW`] of the largest sample: it cannot win.
    fn peak(&self, arms: &[Arm], profile: &Profile) -> Peak {
        let mut sampled = Vec::with_capacity(3 * arms.len());
        for (k, ph) in phases(profile).into_iter().enumerate() {
            if ph.end <= ph.start {
                continue;
            }
            let instants = self.sample_instants(profile, &ph);
            for (i, arm) in arms.iter().enumerate() {
                sampled.push(self.sampled(arm, (i, k), &ph, &instants));
            }
        }
        let largest = sampled.iter().map(|s| s.top).fold(0.0, f64::max);
        let mut best = Peak {
            value: 0.0,
            spacecraft: 0,
            phase: 0,
        };
        for s in &sampled {
            let top = if s.estimate >= PRUNED_BELOW * largest || s.estimate.is_nan() {
                self.refined(&arms[s.spacecraft], profile, s)
            } else {
                s.top
            };
            if top > best.value || top.is_nan() {
                best = Peak {
                    value: top,
                    spacecraft: s.spacecraft,
                    phase: s.phase_index,
                };
            }
        }
        best
    }

    /// Spacecraft `i`'s largest capability used over phase `k` of `profile`, as
    /// [`OrbitRotation::peak`] finds it where that is the largest (0 for an empty phase).
    fn phase_peak(&self, arms: &[Arm], profile: &Profile, (i, k): (usize, usize)) -> f64 {
        let ph = phases(profile)[k];
        if ph.end <= ph.start {
            return 0.0;
        }
        let instants = self.sample_instants(profile, &ph);
        let s = self.sampled(&arms[i], (i, k), &ph, &instants);
        self.refined(&arms[i], profile, &s)
    }

    /// The [`PEAK_SAMPLES`] instants shared by every spacecraft over phase `ph`. The angle is
    /// quadratic in time inside a phase, theta0 + omega0 t + alpha t^2 / 2, so each step turns
    /// by alpha h^2 more than the last: the turns by two products each instead of a sine and
    /// cosine (they drift from those by a few ulps over the phase). The gravity is taken once
    /// where it is the same at every time.
    fn sample_instants(&self, profile: &Profile, ph: &Phase) -> [Instant; PEAK_SAMPLES] {
        let (h, alpha) = ((ph.end - ph.start) / (PEAK_SAMPLES - 1) as f64, ph.alpha);
        let omega0 = profile.rate_at(ph.start);
        let mut turn = Turn::by(profile.angle_at(ph.start));
        let mut step = Turn::by(omega0 * h + 0.5 * alpha * h * h);
        let more = Turn::by(alpha * h * h);
        let steady = self
            .gravitation
            .is_steady()
            .then(|| self.gravity_at(self.start_time + ph.start));
        std::array::from_fn(|k| {
            let t = ph.start + k as f64 * h;
            let instant = Instant {
                turn,
                omega: omega0 + alpha * (k as f64 * h),
                alpha,
                gravity: steady.unwrap_or_else(|| self.gravity_at(self.start_time + t)),
            };
            (turn, step) = (turn.then(step), step.then(more));
            instant
        })
    }

    /// `arm`'s capability used at `instants` of phase `ph` (spacecraft and phase `at`).
    fn sampled(
        &self,
        arm: &Arm,
        at: (usize, usize),
        ph: &Phase,
        instants: &[Instant; PEAK_SAMPLES],
    ) -> Sampled {
        let samples: [f64; PEAK_SAMPLES] =
            std::array::from_fn(|k| self.capability_used(arm, &self.push(arm, &instants[k])));
        let step = (ph.end - ph.start) / (PEAK_SAMPLES - 1) as f64;
        Sampled::of(*ph, step, at, samples)
    }

    /// A sampled peak refined by successive parabolas where it lies inside its phase.
    fn refined(&self, arm: &Arm, profile: &Profile, s: &Sampled) -> f64 {
        match s.around {
            Some(around) => {
                let used = |t: f64| {
                    self.capability_used(
                        arm,
                        &self.push(arm, &self.instant(profile, s.phase.alpha, t)),
                    )
                };
                largest_near(&used, around)
            }
            None => s.top,
        }
    }

    /// The peak at pulse fraction `c` and duration `tf`.
    fn peak_at(&self, arms: &[Arm], c: f64, tf: f64) -> f64 {
        self.peak(arms, &Profile::new(self.angle, tf, c * tf)).value
    }

    /// The pulse fraction at `uv`, as [`OrbitRotation::timing`] gives it, without t_f,min and
    /// t_f,4 (what J needs); None where no pulse fraction flies the rotation in its duration.
    /// `near` holds what a nearby point found, and gets what this one finds: the least
    /// feasible c is then bracketed from the nearby one in a few peaks (see [`root_near`]),
    /// and the least peak over c searched about the nearby least.
    pub fn pulse_fraction(&self, uv: [f64; 2], near: &mut Near) -> Option<f64> {
        let arms = self.arms(uv);
        let tf = self.duration;
        let h = |c: f64| self.peak_at(&arms, c, tf) - 1.0;
        if let Some(c) = near
            .c
            .and_then(|c0| self.root_from(&arms, c0, &mut near.root_term))
        {
            near.c = Some(c);
            return Some(c);
        }
        let half = h(0.5);
        let c = if half <= 0.0 {
            Some(self.root_below(&arms, (0.5, half), FROM_HALF, &mut near.root_term))
        } else {
            let (c_min, least) = self.least_peak(&arms, half + 1.0, near, true);
            if least > 1.0 + DOUBLE_ROOT_TOLERANCE {
                None
            } else if least >= 1.0 - DOUBLE_ROOT_TOLERANCE {
                Some(c_min)
            } else {
                let hi = (c_min, least - 1.0);
                Some(self.root_below(&arms, hi, FROM_LEAST, &mut near.root_term))
            }
        };
        near.c = c.or(near.c);
        c
    }

    /// The least feasible c below `hi` = (c, peak - 1 <= 0) by [`root_down`] from a first step
    /// of `first`. As in [`OrbitRotation::root_from`], one term's root is found alone (the
    /// term that bounded a nearby point's c, or that makes the peak a step below `hi`) and
    /// kept where it is the whole peak there; else the whole peak's root, its term kept.
    fn root_below(
        &self,
        arms: &[Arm],
        hi: (f64, f64),
        first: f64,
        term: &mut Option<(usize, usize)>,
    ) -> f64 {
        let t = term.unwrap_or_else(|| {
            let at = self.peak(arms, &self.profile_of(hi.0 * (-first).exp()));
            (at.spacecraft, at.phase)
        });
        let alone = |c: f64| self.phase_peak(arms, &self.profile_of(c), t) - 1.0;
        let a_hi = alone(hi.0);
        if a_hi <= 0.0 {
            let c = root_down(&alone, (hi.0, a_hi), first);
            if self.peak(arms, &self.profile_of(c)).value - 1.0 == alone(c) {
                *term = Some(t);
                return c;
            }
        }
        let h = |c: f64| self.peak_at(arms, c, self.duration) - 1.0;
        let c = root_down(&h, hi, first);
        let at = self.peak(arms, &self.profile_of(c));
        *term = Some((at.spacecraft, at.phase));
        c
    }

    /// The least feasible c by [`root_near`] from `c0`, a nearby point's. Where `term` names
    /// the spacecraft and phase that bounded the nearby c, the root of that term alone is
    /// found (about a sixth of the work: one spacecraft in one phase) and kept if the term is
    /// the whole peak there: the peak is never below its terms, so no smaller c flies. Else
    /// the whole peak's root, its term kept.
    fn root_from(&self, arms: &[Arm], c0: f64, term: &mut Option<(usize, usize)>) -> Option<f64> {
        if let Some(t) = *term {
            let alone = |c: f64| self.phase_peak(arms, &self.profile_of(c), t) - 1.0;
            if let Some(c) = root_near(&alone, c0)
                && self.peak(arms, &self.profile_of(c)).value - 1.0 == alone(c)
            {
                return Some(c);
            }
        }
        let c = root_near(&|c: f64| self.peak_at(arms, c, self.duration) - 1.0, c0)?;
        let at = self.peak(arms, &self.profile_of(c));
        *term = Some((at.spacecraft, at.phase));
        Some(c)
    }

    /// The least peak over c at the rotation's duration, `half` the peak at c = 1/2: (c, peak),
    /// searched from `near` ([`OrbitRotation::least_peak_near`]). Where that finds no c flying
    /// (a least above 1) and `confirm` is set, the whole peak is searched again from scratch,
    /// as `timing` searches it: the peak can have more than one least over c, and a start from
    /// far off can lead to the wrong one. Whether a point flies then never depends on the
    /// points asked before it.
    fn least_peak(&self, arms: &[Arm], half: f64, near: &mut Near, confirm: bool) -> (f64, f64) {
        let least = self.least_peak_near(arms, half, near);
        if confirm && least.1 > 1.0 + DOUBLE_ROOT_TOLERANCE {
            let full = |c: f64| self.peak_at(arms, c, self.duration);
            (near.least, near.term) = (None, None);
            return least_over_c(&full, half, None);
        }
        least
    }

    /// The least peak over c, searched about `near`'s least where it has one. One term of the
    /// peak (a spacecraft in a phase: the one that made a nearby point's least, or from scratch
    /// the one that makes the peak where the search starts) is minimised alone (about a sixth
    /// of the work) and kept if it is the whole peak at its least: the peak is never below any
    /// of its terms, so that is the peak's least too. Else the whole peak is minimised, and its
    /// term at the least kept in `near`. A least at the end c = 1/2 is not kept as a start (it is
    /// not a least of the peak's own).
    fn least_peak_near(&self, arms: &[Arm], half: f64, near: &mut Near) -> (f64, f64) {
        // From scratch, the term is the one that makes the peak where the search starts.
        let term = near.term.unwrap_or_else(|| {
            let at = self.peak(arms, &self.profile_of(0.5 * GOLDEN_START));
            (at.spacecraft, at.phase)
        });
        if let Some((c, value, _)) = self.least_of_terms(arms, term, near.least) {
            (near.least, near.term) = (Some(c), Some(term));
            return if half <= value {
                (0.5, half)
            } else {
                (c, value)
            };
        }
        let (c, value, top) = self.least_whole(arms, half, near.least);
        (near.least, near.term) = if c < EDGE * 0.5 {
            let top = top.unwrap_or_else(|| {
                let at = self.peak(arms, &self.profile_of(c));
                (at.spacecraft, at.phase)
            });
            (Some(c), Some(top))
        } else {
            (None, None)
        };
        (c, value)
    }

    /// The least peak over c inside (0, 1/2) at `uv` and the rotation's duration: (c, peak),
    /// c = 1/2 itself not compared (J's own evaluation does). `near` as for
    /// [`OrbitRotation::pulse_fraction`].
    pub fn least_peak_inside(&self, uv: [f64; 2], near: &mut Near) -> (f64, f64) {
        self.least_peak(&self.arms(uv), f64::INFINITY, near, false)
    }

    /// The least peak over c from one of its terms alone (a spacecraft in a phase), started
    /// from `term` about `c0`: that term's least, kept where the whole peak equals it there
    /// (the peak is never below its terms, so no c has a lower peak): (c, peak, the term on
    /// top of the whole peak there). None where another term is above it there (a least where
    /// two terms cross, say), or at the end c = 1/2.
    fn least_of_terms(
        &self,
        arms: &[Arm],
        term: (usize, usize),
        c0: Option<f64>,
    ) -> Option<(f64, f64, (usize, usize))> {
        let alone = |c: f64| self.phase_peak(arms, &self.profile_of(c), term);
        let (c, value) = least_over_c(&alone, f64::INFINITY, c0);
        let whole = self.peak(arms, &self.profile_of(c));
        (c < EDGE * 0.5 && whole.value == value).then_some((
            c,
            value,
            (whole.spacecraft, whole.phase),
        ))
    }

    /// The least of the whole peak over c, `half` its value at c = 1/2, about `c0`: Brent's
    /// method to [`LOOSE_LEAST`] first, then the terms on top a little either side of that
    /// least. Two different ones make a kink there (the usual least of a peak over c: one
    /// spacecraft's acceleration phase against another's coast, say), and the least is where
    /// they cross (regula falsi on their difference, each term alone); one, its own least
    /// (see [`OrbitRotation::least_of_terms`]). Each kept only where the whole peak equals it
    /// there and it is no higher than Brent's; else Brent's method on to [`LEAST_TOLERANCE`]
    /// (golden sections, on a kink). (c, peak, the term on top there where it is known.)
    fn least_whole(
        &self,
        arms: &[Arm],
        half: f64,
        c0: Option<f64>,
    ) -> (f64, f64, Option<(usize, usize)>) {
        let full = |c: f64| self.peak_at(arms, c, self.duration);
        let (c, value) = least_over_c_to(&full, f64::INFINITY, c0, LOOSE_LEAST);
        let found = if c < EDGE * 0.5 {
            self.least_at_kink(arms, c)
        } else {
            None
        };
        let (c, value, top) = match found {
            Some((x, v, top)) if v <= value => (x, v, Some(top)),
            _ => {
                let (x, v) = least_over_c(&full, f64::INFINITY, Some(c));
                (x, v, None)
            }
        };
        if half <= value {
            (0.5, half, None)
        } else {
            (c, value, top)
        }
    }

    /// The least of the peak over c within [`KINK_PROBE`] of `c` (see
    /// [`OrbitRotation::least_whole`]) and the term on top there, None where neither way
    /// finds it.
    fn least_at_kink(&self, arms: &[Arm], c: f64) -> Option<(f64, f64, (usize, usize))> {
        let top = |c: f64| {
            let p = self.peak(arms, &self.profile_of(c));
            ((p.spacecraft, p.phase), p.value)
        };
        let (lo, hi) = (c * (1.0 - KINK_PROBE), c * (1.0 + KINK_PROBE));
        let ((below, _), (above, _)) = (top(lo), top(hi));
        if below == above {
            return self.least_of_terms(arms, below, Some(c));
        }
        let term = |t: (usize, usize), x: f64| self.phase_peak(arms, &self.profile_of(x), t);
        // `below` is on top at lo, `above` at hi: their difference changes sign between.
        let d = |x: f64| term(below, x) - term(above, x);
        let (d_lo, d_hi) = (d(lo), d(hi));
        if !(d_lo > 0.0 && d_hi <= 0.0) {
            return None;
        }
        let x = regula_falsi(&d, (lo, d_lo), (hi, d_hi), (ROOT_TOLERANCE * c, 0.0));
        let v = term(below, x).max(term(above, x));
        let (on_top, whole) = top(x);
        (whole == v).then_some((x, v, on_top))
    }

    /// The pulse fraction, root case, t_f,min and t_f,4 at `uv`.
    pub fn timing(&self, uv: [f64; 2]) -> Result<OrbitTiming, TimingError> {
        let arms = self.arms(uv);
        let tf = self.duration;
        let least_at = |tf: f64| {
            let f = |c: f64| self.peak_at(&arms, c, tf);
            least_over_c(&f, f(0.5), None)
        };
        // Never: the spacecraft that asks the most of its thrust at the longest t_f tried.
        let never = |_| {
            let longest = tf * (1u64 << MAX_DOUBLINGS) as f64;
            let spacecraft = self
                .peak(&arms, &Profile::new(self.angle, longest, 0.5 * longest))
                .spacecraft;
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
        let half = h(0.5);
        let (c, root_case) = if least >= 1.0 - DOUBLE_ROOT_TOLERANCE {
            (c_min, RootCase::Double)
        } else if half <= 0.0 {
            (root_down(&h, (0.5, half), FROM_HALF), RootCase::One)
        } else {
            (
                root_down(&h, (c_min, least - 1.0), FROM_LEAST),
                RootCase::Two,
            )
        };
        let limiting = self.peak(&arms, &self.profile_of(c)).spacecraft;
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
        let h0 = h(guess);
        let (lo, hi) = if h0 <= 0.0 {
            let mut hi = (guess, h0);
            loop {
                let lo = 0.5 * hi.0;
                if lo < 1e-9 * guess {
                    return Ok(hi.0);
                }
                let h_lo = h(lo);
                if h_lo > 0.0 {
                    break ((lo, h_lo), hi);
                }
                hi = (lo, h_lo);
            }
        } else {
            let mut lo = (guess, h0);
            let mut doublings = 0;
            loop {
                if doublings == MAX_DOUBLINGS {
                    return Err(());
                }
                let hi = 2.0 * lo.0;
                let h_hi = h(hi);
                if h_hi <= 0.0 {
                    break (lo, (hi, h_hi));
                }
                (lo, doublings) = ((hi, h_hi), doublings + 1);
            }
        };
        Ok(root_in(h, lo, hi))
    }

    /// J (eq. 2 or 3 with this fuel) at `uv`; infinite where the point cannot fly the rotation
    /// or a tank would run dry.
    /// `near` as for [`OrbitRotation::pulse_fraction`].
    pub fn cost(&self, uv: [f64; 2], cost: Cost, mu: f64, near: &mut Near) -> f64 {
        let Some(c) = self.pulse_fraction(uv, near) else {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_least_over_c_started_near_is_the_least_from_scratch() {
        let f = |c: f64| 1.0 + 0.07 * (c.ln() - 0.09_f64.ln()).powi(2) + 1e-3 / c;
        let cold = least_over_c(&f, f(0.5), None);
        for near in [0.0905, 0.1, 0.03] {
            let warm = least_over_c(&f, f(0.5), Some(near));
            assert!(
                (warm.0 - cold.0).abs() < 1e-7 * cold.0,
                "{near}: {warm:?} {cold:?}"
            );
            assert!((warm.1 - cold.1).abs() < 1e-14, "{near}: {warm:?} {cold:?}");
        }
    }
}
