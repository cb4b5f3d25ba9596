//! Planning with thrusters fixed in the body (JGCD assumption 2 relaxed): the bang-off-bang
//! profile's pulse fraction and t_f,min, and each spacecraft's fuel, when its force is split
//! among its own thrusters by the least-fuel allocation.
//!
//! A spacecraft at offset `d` from the axis (through the rotation point, perpendicular to the
//! axis n) needs `F(t) = M (alpha(t) n x d - omega(t)^2 d)` (the acceleration of JGCD eq. 6 for
//! a fixed axis). In its body frame `P = M n x d` and `Q = -M d` are constant through the
//! rotation, since the spacecraft turns with the formation: `F = alpha P + omega^2 Q`.

use nalgebra::{UnitQuaternion, Vector3};

use super::cost::{PlanarFormation, cost_of_burn};
use super::model::{Cost, Rotation, Spacecraft};
use super::optimise::least_over_half;
use super::profile::{DOUBLE_ROOT_TOLERANCE, Profile, RootCase};
use super::thruster_set::ThrusterSet;
use super::thrusters::LpError;

/// From this many spacecraft one evaluation's fuel is split across threads: each spacecraft
/// integrates its allocated thrust exactly (microseconds), so far fewer than the closed forms'
/// threshold pay for the threads.
const PARALLEL_MIN_THRUSTER_SPACECRAFT: usize = 512;

/// A force component below this part of the demand's size is round-off, not a push.
const PUSH: f64 = 1e-12;

/// Golden-section steps for the least t_f,min over the pulse fraction of a long front: the
/// bracket shrinks to 0.618^90 of 1/2 (1e-19), below a double's resolution of c.
const GOLDEN_STEPS: usize = 90;

/// Fronts of up to this many bounds find t_f,min among their candidate points (each bound's
/// stationary point and each pair's crossing: about k^3 / 2 products); longer ones by golden
/// section (about 90 k).
const CANDIDATE_MAX_BOUNDS: usize = 12;

/// Newton steps of the pulse fraction's root at most: from a start within a factor 2 of the root
/// the steps converge in about six.
const NEWTON_STEPS: usize = 32;

/// Relative tolerance of a linear piece of the least thrust along a ray; well below the 1e-9
/// asked of the quadrature (the pieces are exact up to it).
const PIECE_TOLERANCE: f64 = 1e-12;

/// Subdivisions of one ray at most (each finds a kink of the convex piecewise-linear least
/// thrust; a handful in practice).
const MAX_PIECES: usize = 256;

/// One spacecraft's demand in one rotation, in its body frame: `F = alpha P + omega^2 Q`.
#[derive(Clone, Copy, Debug)]
pub struct Demand<'a> {
    pub set: &'a ThrusterSet,
    /// P = M n x d (N per rad/s^2).
    pub tangential: Vector3<f64>,
    /// Q = -M d (N per (rad/s)^2).
    pub centripetal: Vector3<f64>,
}

impl<'a> Demand<'a> {
    /// The demand of a spacecraft of mass `mass` at in-plane offset `offset` (scene frame) from
    /// the axis `axis`, whose body frame is turned by `attitude` from the scene's.
    pub fn new(
        set: &'a ThrusterSet,
        mass: f64,
        axis: &Vector3<f64>,
        offset: &Vector3<f64>,
        attitude: &UnitQuaternion<f64>,
    ) -> Self {
        let to_body = attitude.inverse();
        Demand {
            set,
            tangential: to_body * (mass * axis.cross(offset)),
            centripetal: to_body * (-mass * offset),
        }
    }

    /// The force (N, body frame) at angular acceleration `alpha` and rate `omega`.
    pub fn force(&self, alpha: f64, omega: f64) -> Vector3<f64> {
        alpha * self.tangential + omega * omega * self.centripetal
    }
}

/// Why no profile flies the rotation.
#[derive(Clone, Debug, PartialEq)]
pub enum ThrustError {
    /// Spacecraft `spacecraft` would have to push towards `direction` (body frame, unit), where
    /// none of its thrusters pushes.
    Blocked {
        spacecraft: usize,
        direction: Vector3<f64>,
    },
    /// The duration is below t_f,min (s) here.
    TooShort { tf_min: f64 },
}

/// The profile's numbers with thrusters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThrustTiming {
    /// The pulse fraction c: the least that keeps every spacecraft's force feasible throughout.
    pub c: f64,
    pub root_case: RootCase,
    /// The least t_f for which a feasible c exists (s).
    pub tf_min: f64,
    /// The least t_f for which c = 1/2 is feasible (s).
    pub tf4: f64,
    /// The spacecraft whose thrusters bound c.
    pub limiting: usize,
}

/// One face's bound on the profile: `a / (c (1-c)) + b / (1-c)^2 <= t_f^2`.
#[derive(Clone, Copy, Debug)]
struct Bound {
    a: f64,
    b: f64,
    spacecraft: usize,
}

impl Bound {
    /// The bound at the pulse fraction whose `[1 / (c (1-c)), 1 / (1-c)^2]` are `weights`.
    fn at(&self, [p, q]: [f64; 2]) -> f64 {
        self.a * p + self.b * q
    }
}

/// `[1 / (c (1-c)), 1 / (1-c)^2]`: computed once per pulse fraction, so that the bounds of the
/// front cost no division each (the timing evaluates the front about 140 times).
fn weights(c: f64) -> [f64; 2] {
    let m = 1.0 - c;
    [1.0 / (c * m), 1.0 / (m * m)]
}

/// The bounds of every spacecraft's faces on the profile of angle `angle`.
///
/// With alpha = phi / (c (1-c) t_f^2) and omega_max^2 = phi^2 / ((1-c) t_f)^2, the force runs
/// along two segments (accelerating: alpha P + w Q, w from 0 to omega_max^2; braking: -alpha P +
/// w Q). The feasible set is convex, so the segments' ends decide: for each face `a . F <= h`,
/// `alpha |a . P| + omega_max^2 max(a . Q, 0) <= h`. Only the bounds no other one dominates are
/// kept.
fn bounds(demands: &[Demand], angle: f64) -> Result<Vec<Bound>, ThrustError> {
    // Most bounds lie under one of three (the largest a, the largest b, the largest a + b),
    // found as the bounds are made: one pass drops the rest before the sort (a swarm has tens
    // of thousands). Which of equal leaders is kept does not change the front.
    let keys = |b: &Bound| [b.a, b.b, b.a + b.b];
    let mut all = Vec::new();
    let mut leaders: [Option<Bound>; 3] = [None; 3];
    for (i, d) in demands.iter().enumerate() {
        let size = d.tangential.norm().max(d.centripetal.norm());
        for face in d.set.faces() {
            let s = face.normal.dot(&d.tangential).abs();
            let q = face.normal.dot(&d.centripetal).max(0.0);
            if s <= PUSH * size && q <= PUSH * size {
                continue;
            }
            if d.set.is_blocked(face) {
                return Err(ThrustError::Blocked {
                    spacecraft: i,
                    direction: face.normal,
                });
            }
            let bound = Bound {
                a: s * angle / face.support,
                b: q * angle * angle / face.support,
                spacecraft: i,
            };
            let k = keys(&bound);
            for (n, l) in leaders.iter_mut().enumerate() {
                if l.is_none_or(|l| keys(&l)[n] <= k[n]) {
                    *l = Some(bound);
                }
            }
            all.push(bound);
        }
    }
    let leaders: Vec<Bound> = leaders.into_iter().flatten().collect();
    all.retain(|x| {
        leaders
            .iter()
            .all(|l| !(x.a <= l.a && x.b <= l.b) || (x.a == l.a && x.b == l.b))
    });
    // The Pareto front: by a falling, each kept bound has a larger b than all before it.
    all.sort_unstable_by(|x, y| y.a.total_cmp(&x.a).then(y.b.total_cmp(&x.b)));
    let mut front: Vec<Bound> = Vec::new();
    for b in all {
        if front.last().is_none_or(|f| b.b > f.b) {
            front.push(b);
        }
    }
    Ok(front)
}

/// t_f^2 needed at pulse fraction c (the largest bound), and the spacecraft it belongs to.
fn needed(front: &[Bound], c: f64) -> (f64, usize) {
    let w = weights(c);
    front
        .iter()
        .map(|b| (b.at(w), b.spacecraft))
        .fold((0.0, 0), |m, v| if v.0 > m.0 { v } else { m })
}

/// The pulse fraction, root case, t_f,min and t_f,4 of a rotation of `angle` in `duration` with
/// the spacecraft's `demands`.
///
/// The needed t_f^2 is a maximum of convex functions of c, so convex: its least value over
/// (0, 1/2] is t_f,min^2 (`least_need`), and c is the root of needed = t_f^2 left of that
/// minimum (Newton's method, kept on the feasible side).
pub fn timing(demands: &[Demand], angle: f64, duration: f64) -> Result<ThrustTiming, ThrustError> {
    timing_of(&bounds(demands, angle)?, duration)
}

/// [`timing`] of the bounds' front.
fn timing_of(front: &[Bound], duration: f64) -> Result<ThrustTiming, ThrustError> {
    let (c_min, need_min) = least_need(front);
    let half = needed(front, 0.5).0;
    let tf2 = duration * duration;
    let tf_min = need_min.sqrt();
    if need_min > tf2 * (1.0 + DOUBLE_ROOT_TOLERANCE) {
        return Err(ThrustError::TooShort { tf_min });
    }
    let (c, root_case) = if need_min >= tf2 * (1.0 - DOUBLE_ROOT_TOLERANCE) {
        (c_min, RootCase::Double)
    } else if half <= tf2 {
        (root_below(front, tf2, 0.5), RootCase::One)
    } else {
        (root_below(front, tf2, c_min), RootCase::Two)
    };
    Ok(ThrustTiming {
        c,
        root_case,
        tf_min,
        tf4: half.sqrt(),
        limiting: needed(front, c).1,
    })
}

/// t_f,min alone (s), as [`timing`] gives it, without the pulse fraction: what the plan's
/// least t_f,min over the plane evaluates.
pub fn tf_min(demands: &[Demand], angle: f64) -> Result<f64, ThrustError> {
    Ok(least_need(&bounds(demands, angle)?).1.sqrt())
}

/// The least needed t_f^2 over (0, 1/2], and its c: the largest of convex bounds is least where
/// one bound is stationary, where two cross, or at 1/2, so the least of it among those points
/// is its least (to round-off). With `p = 1/(c (1-c))` and `q = 1/(1-c)^2`, the bound `a p + b q`
/// is stationary where `2 (a - b) c^2 - 3 a c + a = 0`, at `c = 2a / (3a + sqrt(a^2 + 8ab))`,
/// and two bounds cross where `(a_i - a_j) (1-c) = (b_j - b_i) c`. A long front (a swarm's) or
/// one with a purely centripetal bound is searched by golden section.
fn least_need(front: &[Bound]) -> (f64, f64) {
    if front.len() > CANDIDATE_MAX_BOUNDS || front.iter().any(|b| b.a <= 0.0) {
        return least_over_half(&|c| needed(front, c).0, GOLDEN_STEPS);
    }
    let stationary = front
        .iter()
        .map(|b| 2.0 * b.a / (3.0 * b.a + (b.a * b.a + 8.0 * b.a * b.b).sqrt()));
    let crossings = front.iter().enumerate().flat_map(|(i, x)| {
        front[i + 1..].iter().map(move |y| {
            let (da, db) = (x.a - y.a, y.b - x.b);
            da / (da + db)
        })
    });
    // 1/2 first: where it ties with another point, 1/2 is the least's c.
    std::iter::once(0.5)
        .chain(stationary)
        .chain(crossings)
        .filter(|c| *c > 0.0 && *c <= 0.5)
        .map(|c| (c, needed(front, c).0))
        .fold((0.5, f64::INFINITY), |m, v| if v.1 < m.1 { v } else { m })
}

/// The least c in (0, `hi`] with needed(c) <= `tf2`, found feasible. With needed(hi) <= tf2,
/// the needed t_f^2 being convex and infinite at 0, the feasible c of (0, hi] are one interval
/// ending at hi, and needed falls towards its left end. Newton's method from the infeasible
/// side: each tangent lies under the convex needed, so its zero lies left of the root and the
/// steps climb to it; the first step found feasible is the root to round-off. Bisection where a
/// step makes no progress. `hi` is 1/2 wherever 1/2 is feasible, in the plan's timing and in J's
/// alike, so that both find the same c.
fn root_below(front: &[Bound], tf2: f64, hi: f64) -> f64 {
    // A start on the infeasible side: halve from hi.
    let mut lo = hi;
    loop {
        lo *= 0.5;
        if lo < f64::MIN_POSITIVE {
            return bisect(front, tf2, 0.0, hi);
        }
        if needed(front, lo).0 > tf2 {
            break;
        }
    }
    for _ in 0..NEWTON_STEPS {
        let (need, slope) = need_and_slope(front, lo);
        let next = lo - (need - tf2) / slope;
        if !(next > lo && next <= hi) {
            break;
        }
        if needed(front, next).0 <= tf2 {
            return next;
        }
        lo = next;
    }
    bisect(front, tf2, lo, hi)
}

/// The least c in (`lo`, `hi`] with needed(c) <= `tf2` (needed(lo) > tf2 >= needed(hi)), by
/// bisection kept on the feasible side.
fn bisect(front: &[Bound], tf2: f64, mut lo: f64, mut hi: f64) -> f64 {
    while hi - lo > 4.0 * f64::EPSILON * hi {
        let mid = 0.5 * (lo + hi);
        if needed(front, mid).0 > tf2 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// The needed t_f^2 at c and its slope in c (the largest bound's): with `p = 1/(c (1-c))`,
/// `dp/dc = -(1 - 2c) p^2`, and with `q = 1/(1-c)^2`, `dq/dc = 2 q / (1-c)`.
fn need_and_slope(front: &[Bound], c: f64) -> (f64, f64) {
    let [p, q] = weights(c);
    let (dp, dq) = (-(1.0 - 2.0 * c) * p * p, 2.0 * q / (1.0 - c));
    front
        .iter()
        .map(|b| (b.at([p, q]), b.a * dp + b.b * dq))
        .fold((0.0, 0.0), |m, v| if v.0 > m.0 { v } else { m })
}

/// The pulse fraction alone, as [`timing`] gives it: where 1/2 is feasible with room (case 4,
/// the usual one) without the search for t_f,min, which J does not need.
pub fn pulse_fraction(demands: &[Demand], angle: f64, duration: f64) -> Result<f64, ThrustError> {
    let tf2 = duration * duration;
    let front = bounds(demands, angle)?;
    if needed(&front, 0.5).0 <= tf2 * (1.0 - DOUBLE_ROOT_TOLERANCE) {
        return Ok(root_below(&front, tf2, 0.5));
    }
    timing_of(&front, duration).map(|t| t.c)
}

/// One spacecraft's summed thrust integrated over each phase of `profile` (N s): the fuel at
/// constant mass is gamma times their sum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impulse {
    pub accelerating: f64,
    pub coasting: f64,
    pub braking: f64,
}

impl Impulse {
    pub fn total(&self) -> f64 {
        self.accelerating + self.coasting + self.braking
    }
}

/// The least summed thrust of `demand` integrated over `profile`, exactly: along each pulse the
/// force is `+-alpha P + w Q` with w = omega^2 = (alpha t)^2, and the least thrust is convex and
/// piecewise linear in w, so it is integrated piece by piece in closed form (`ray_integral`).
pub fn impulse(demand: &Demand, profile: &Profile) -> Result<Impulse, LpError> {
    let alpha = profile.angular_acceleration;
    let tw = profile.pulse_width;
    let omega = alpha * tw;
    let coast = (profile.duration - 2.0 * tw).max(0.0);
    let set = demand.set;
    let (q, p) = (demand.centripetal, demand.tangential);
    Ok(Impulse {
        accelerating: ray_integral(set, alpha * p, q, alpha, tw)?,
        coasting: coast * set.least_thrust(&(omega * omega * q))?.0,
        braking: ray_integral(set, -alpha * p, q, alpha, tw)?,
    })
}

/// The integral over t in [0, t_end] of the least thrust of `base + (alpha t)^2 dir`.
///
/// The least thrust g(w) of `base + w dir` is convex and piecewise linear in w. Its pieces are
/// found by tangents: the programme's dual at each end of an interval gives a supporting line;
/// where either line reaches the other end, g is linear there; otherwise the lines meet at w*,
/// and if g(w*) lies on them the interval is two pieces, else both halves are searched again.
/// On a piece g = g1 + m (w - w1), and t = sqrt(w) / alpha turns it into a polynomial in t.
fn ray_integral(
    set: &ThrusterSet,
    base: Vector3<f64>,
    dir: Vector3<f64>,
    alpha: f64,
    t_end: f64,
) -> Result<f64, LpError> {
    let eval = |w: f64| -> Result<(f64, f64), LpError> {
        let (g, y) = set.least_thrust(&(base + w * dir))?;
        Ok((g, y.dot(&dir)))
    };
    let w_end = (alpha * t_end).powi(2);
    let start = (0.0, eval(0.0)?);
    let end = (w_end, eval(w_end)?);
    let mut stack = vec![(start, end)];
    let mut total = 0.0;
    let mut pieces = 0;
    while let Some(((w1, (g1, s1)), (w2, (g2, s2)))) = stack.pop() {
        let tol = PIECE_TOLERANCE * (g1.abs() + g2.abs()).max(f64::MIN_POSITIVE);
        let span = w2 - w1;
        let linear = (g1 + s1 * span - g2).abs() <= tol || (g2 - s2 * span - g1).abs() <= tol;
        pieces += 1;
        if linear || span <= 0.0 || s2 <= s1 || pieces >= MAX_PIECES {
            total += piece(w1, g1, w2, g2, alpha);
            continue;
        }
        let w = ((g2 - s2 * w2) - (g1 - s1 * w1)) / (s1 - s2);
        let w = w.clamp(w1, w2);
        let (g, s) = eval(w)?;
        if (g - (g1 + s1 * (w - w1))).abs() <= tol {
            total += piece(w1, g1, w, g, alpha) + piece(w, g, w2, g2, alpha);
        } else {
            stack.push(((w1, (g1, s1)), (w, (g, s))));
            stack.push(((w, (g, s)), (w2, (g2, s2))));
        }
    }
    Ok(total)
}

/// The integral over the times of w in [w1, w2] (w = (alpha t)^2) of the line through
/// (w1, g1) and (w2, g2).
fn piece(w1: f64, g1: f64, w2: f64, g2: f64, alpha: f64) -> f64 {
    let (t1, t2) = (w1.sqrt() / alpha, w2.sqrt() / alpha);
    if w2 <= w1 {
        return 0.0;
    }
    let m = (g2 - g1) / (w2 - w1);
    (g1 - m * w1) * (t2 - t1) + m * alpha * alpha * (t2.powi(3) - t1.powi(3)) / 3.0
}

/// The largest fraction of its capability a spacecraft uses over the profile, at constant mass:
/// at the ends of the two pulses (the force's path is two segments and the gauge is convex).
pub fn capability_used(demand: &Demand, profile: &Profile) -> f64 {
    let alpha = profile.angular_acceleration;
    let omega = alpha * profile.pulse_width;
    [
        demand.force(alpha, 0.0),
        demand.force(alpha, omega),
        demand.force(-alpha, omega),
        demand.force(-alpha, 0.0),
    ]
    .iter()
    .map(|f| demand.set.capability_used(f))
    .fold(0.0, f64::max)
}

/// One rotation of a formation whose spacecraft all have thrusters: the demands at a rotation
/// point, the timing, the fuel and J there.
pub struct ThrustRotation<'a> {
    spacecraft: &'a [Spacecraft],
    formation: &'a PlanarFormation,
    /// Body frame to scene frame at the rotation's start.
    attitude: UnitQuaternion<f64>,
    angle: f64,
    duration: f64,
}

/// Spacecraft `spacecraft`'s force left its thrusters' set along the profile (round-off at the
/// boundary of the set): no allocation gives it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AllocationError {
    pub spacecraft: usize,
}

impl<'a> ThrustRotation<'a> {
    /// The rotation `rotation` of `spacecraft`, if they all have thrusters (in the plane of
    /// `formation`), the body frames turned by `attitude` from the scene's at its start.
    pub fn of(
        spacecraft: &'a [Spacecraft],
        formation: &'a PlanarFormation,
        attitude: UnitQuaternion<f64>,
        rotation: &Rotation,
    ) -> Option<Self> {
        spacecraft
            .iter()
            .all(|s| s.thrusters.is_some())
            .then_some(ThrustRotation {
                spacecraft,
                formation,
                attitude,
                angle: rotation.angle,
                duration: rotation.duration,
            })
    }

    /// Every spacecraft's demand with the rotation point at plane coordinates `uv`.
    pub fn demands(&self, uv: [f64; 2]) -> Vec<Demand<'a>> {
        let f = self.formation;
        let axis = f.axis.into_inner();
        self.spacecraft
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let offset = f.e1 * (f.a[i] - uv[0]) + f.e2 * (f.b[i] - uv[1]);
                let set = s
                    .thrusters
                    .as_deref()
                    .expect("every spacecraft has thrusters");
                Demand::new(set, s.mass, &axis, &offset, &self.attitude)
            })
            .collect()
    }

    /// The timing at `uv`.
    pub fn timing(&self, uv: [f64; 2]) -> Result<ThrustTiming, ThrustError> {
        timing(&self.demands(uv), self.angle, self.duration)
    }

    /// t_f,min at `uv` (s), without the rest of the timing.
    pub fn tf_min(&self, uv: [f64; 2]) -> Result<f64, ThrustError> {
        tf_min(&self.demands(uv), self.angle)
    }

    /// The profile of a timing.
    pub fn profile(&self, t: &ThrustTiming) -> Profile {
        self.profile_of(t.c)
    }

    /// The profile of pulse fraction `c`.
    fn profile_of(&self, c: f64) -> Profile {
        Profile::new(self.angle, self.duration, c * self.duration)
    }

    /// Each spacecraft's constant-mass fuel (kg) for `profile` at `uv`: gamma times its
    /// impulse.
    pub fn constant_mass_fuel(
        &self,
        uv: [f64; 2],
        profile: &Profile,
    ) -> Result<Vec<f64>, AllocationError> {
        self.fuel_of(&self.demands(uv), profile)
    }

    /// [`ThrustRotation::constant_mass_fuel`] of demands already made.
    ///
    /// Across threads from [`PARALLEL_MIN_THRUSTER_SPACECRAFT`] on; each spacecraft's fuel is its own
    /// computation, so the bits do not depend on the split.
    fn fuel_of(&self, demands: &[Demand], profile: &Profile) -> Result<Vec<f64>, AllocationError> {
        use rayon::prelude::*;
        let one = |(i, d): (usize, &Demand)| {
            impulse(d, profile)
                .map(|imp| self.spacecraft[i].gamma * imp.total())
                .map_err(|_| AllocationError { spacecraft: i })
        };
        if demands.len() < PARALLEL_MIN_THRUSTER_SPACECRAFT {
            return demands.iter().enumerate().map(one).collect();
        }
        demands.par_iter().enumerate().map(one).collect()
    }

    /// J (eq. 2 or 3 with this fuel) at `uv`; infinite where the point cannot fly the rotation
    /// or a tank would run dry.
    pub fn cost(&self, uv: [f64; 2], cost: Cost, mu: f64) -> f64 {
        let demands = self.demands(uv);
        let Ok(c) = pulse_fraction(&demands, self.angle, self.duration) else {
            return f64::INFINITY;
        };
        let Ok(u) = self.fuel_of(&demands, &self.profile_of(c)) else {
            return f64::INFINITY;
        };
        cost_of_burn(self.spacecraft, &u, cost, mu)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Random fronts of 1 to 12 bounds, as `bounds` leaves them (a falling, b rising).
    fn fronts() -> Vec<Vec<Bound>> {
        let mut state = 0x5eed_0023_u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..400)
            .map(|k| {
                let mut all: Vec<Bound> = (0..1 + k % 12)
                    .map(|i| Bound {
                        a: 1e6 * (0.05 + next()),
                        b: 1e6 * next() * next(),
                        spacecraft: i,
                    })
                    .collect();
                all.sort_by(|x, y| y.a.total_cmp(&x.a));
                let mut front: Vec<Bound> = Vec::new();
                for b in all {
                    if front.last().is_none_or(|f| b.b > f.b) {
                        front.push(b);
                    }
                }
                front
            })
            .collect()
    }

    /// The candidates' least is the golden section's (90 steps, to 1e-19 in c) to round-off.
    #[test]
    fn the_candidates_least_need_is_the_golden_sections() {
        for front in fronts() {
            let (c, need) = least_need(&front);
            let (c_golden, golden) = least_over_half(&|c| needed(&front, c).0, GOLDEN_STEPS);
            assert!(need <= golden * (1.0 + 4.0 * f64::EPSILON), "{front:?}");
            assert!(golden <= need * (1.0 + 4.0 * f64::EPSILON), "{front:?}");
            assert!(
                (needed(&front, c).0 - need).abs() <= 0.0,
                "the value is at its c"
            );
            // Where the least is sharp (a crossing) the two c agree closely; where it is flat,
            // only the value is pinned down.
            assert!((c - c_golden).abs() < 1e-6, "{c} {c_golden}");
        }
    }

    /// Newton's root is feasible and the bisection's to round-off (four ulps, or the root's own
    /// conditioning near the double root), from 1/2 and from the least's c, for durations from
    /// just above t_f,min to ten times it.
    #[test]
    fn newtons_root_is_the_bisections_to_round_off() {
        for front in fronts() {
            let (c_min, need_min) = least_need(&front);
            for factor in [1.000_001, 1.01, 1.3, 2.0, 10.0] {
                let tf2 = need_min * factor * factor;
                let hi = if needed(&front, 0.5).0 <= tf2 {
                    0.5
                } else {
                    c_min
                };
                let c = root_below(&front, tf2, hi);
                let reference = bisect(&front, tf2, 0.0, hi);
                assert!(needed(&front, c).0 <= tf2, "infeasible");
                // Round-off of needed moves its root by eps tf2 / |slope|: near the double root
                // (t_f just above t_f,min) the slope is small and either answer is that uncertain.
                let (_, slope) = need_and_slope(&front, reference);
                let conditioning = f64::EPSILON * tf2 / slope.abs();
                let tolerance = 4.0 * f64::EPSILON * hi + 4.0 * conditioning;
                assert!(
                    (c - reference).abs() <= tolerance,
                    "{c} {reference} {factor}"
                );
            }
        }
    }
}
