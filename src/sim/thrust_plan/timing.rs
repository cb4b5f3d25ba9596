//! The profile's timing with thrusters fixed in the body: each face's bound on the pulse
//! fraction, the least t_f (t_f,min) and the pulse fraction's root.

use super::demand::{Demand, ThrustError, ThrustTiming};
use crate::sim::optimise::least_over_half;
use crate::sim::profile::{DOUBLE_ROOT_TOLERANCE, RootCase};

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

/// One face's bound on the profile: `a / (c (1-c)) + b / (1-c)^2 <= t_f^2`.
#[derive(Clone, Copy, Debug)]
struct Bound {
    a: f64,
    b: f64,
    spacecraft: usize,
}

impl Bound {
    /// Whether the two are the same point (a, b).
    fn same(&self, other: &Bound) -> bool {
        self.a == other.a && self.b == other.b
    }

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
/// `alpha |a . P| + omega_max^2 max(a . Q, 0) <= h`. Only the bounds that can be the largest
/// are kept (`front_of`).
///
/// A section's faces give the same front, and so do the spacecraft skipped whole; where a face
/// is blocked, the error is the one the whole set's faces name in the spacecraft's order (the
/// first blocked face met).
fn bounds(demands: &[Demand], angle: f64) -> Result<Vec<Bound>, ThrustError> {
    match bounds_on(demands, angle, Walk::Front) {
        Err(ThrustError::Blocked { .. }) => bounds_on(demands, angle, Walk::Every),
        front => front,
    }
}

/// How [`bounds_on`] walks the demands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Walk {
    /// Each demand's faces (its section's, where it has one), the spacecraft that reaches
    /// furthest first, and a spacecraft whose bounds all lie under the chain through the
    /// leaders so far skipped ([`Chain::hides`]): the front, for less work.
    Front,
    /// Every face of every set, the spacecraft in order, none skipped: the first blocked face
    /// met names the error.
    Every,
}

/// [`bounds`] over the faces and in the order `walk` says.
fn bounds_on<'a>(
    demands: &[Demand<'a>],
    angle: f64,
    walk: Walk,
) -> Result<Vec<Bound>, ThrustError> {
    let faces = |d: &Demand<'a>| match walk {
        Walk::Front => d.faces(),
        Walk::Every => d.set.faces(),
    };
    let sizes: Vec<(f64, f64)> = demands.iter().map(|d| size_and_reach(d, angle)).collect();
    let widest = match walk {
        Walk::Front => (0..demands.len())
            .max_by(|&i, &j| sizes[i].1.total_cmp(&sizes[j].1))
            .unwrap_or(0),
        Walk::Every => 0,
    };
    let order = std::iter::once(widest).chain((0..demands.len()).filter(|&i| i != widest));
    // The three leaders of `front_of` (largest a, a + b, b, in the chain's order) are found
    // as the bounds are made. Which of equal leaders is kept does not change the front.
    let mut all: Vec<Bound> = Vec::with_capacity(demands.iter().map(|d| faces(d).len()).sum());
    // Each leader's key and its index in `all`, and the chain through them (made again only
    // after a leader changed).
    let mut leaders = [(f64::NEG_INFINITY, usize::MAX); 3];
    let mut chain: Option<Chain> = None;
    let mut moved = true;
    for i in order.take(demands.len()) {
        let d = &demands[i];
        let (size, reach) = sizes[i];
        if walk == Walk::Front {
            if moved {
                chain = Chain::of(leaders.map(|(_, k)| all.get(k).copied()));
                moved = false;
            }
            if chain
                .as_ref()
                .is_some_and(|c| c.hides(reach, reach * angle))
            {
                continue;
            }
        }
        for face in faces(d) {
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
            for (l, key) in leaders
                .iter_mut()
                .zip([bound.a, bound.a + bound.b, bound.b])
            {
                if l.0 <= key {
                    *l = (key, all.len());
                    moved = true;
                }
            }
            all.push(bound);
        }
    }
    let leaders = leaders.map(|(_, i)| all.get(i).copied());
    Ok(front_of(all, leaders))
}

/// A demand's size (the longer of P and Q), and the largest a any of its faces can give, with
/// room for round-off (its largest b is that times the angle): what [`Chain::hides`] is asked.
fn size_and_reach(d: &Demand, angle: f64) -> (f64, f64) {
    let size = d.tangential.norm().max(d.centripetal.norm());
    (size, size * angle * d.reach() * (1.0 + UNDER_HULL))
}

/// The chain through the leaders (largest a, a + b, b): its corner and its two lines.
struct Chain {
    corner: [f64; 2],
    lines: [Line; 2],
}

impl Chain {
    fn of(leaders: [Option<Bound>; 3]) -> Option<Chain> {
        let [Some(la), Some(ls), Some(lb)] = leaders else {
            return None;
        };
        Some(Chain {
            corner: [la.a, lb.b],
            lines: [Line::through(&la, &ls), Line::through(&ls, &lb)],
        })
    }

    /// Whether `x` lies under both lines (by more than [`UNDER_HULL`]).
    fn under(&self, x: &Bound) -> bool {
        self.lines.iter().all(|l| l.under(x))
    }

    /// Whether every point of the quarter ellipse of half-axes `a` and `b` lies under the
    /// chain, within its leaders' box: a spacecraft's bounds lie in that ellipse when `a` is
    /// its size times the angle times its faces' largest `|normal| / support` (P and Q are
    /// orthogonal and no longer than the size, so `(a_f / a)^2 + (b_f / b)^2 <= 1`), and are
    /// then none of them on the hull.
    fn hides(&self, a: f64, b: f64) -> bool {
        // The ellipse's highest point along a line's normal n is |(n0 a, n1 b)|; squared.
        a < self.corner[0]
            && b < self.corner[1]
            && self.lines.iter().all(|l| {
                let (x, y) = (l.normal[0] * a, l.normal[1] * b);
                l.threshold > 0.0 && x * x + y * y < l.threshold * l.threshold
            })
    }
}

/// A bound under the hull of the others by this part of the hull's level can never be the
/// largest at any pulse fraction (the weights of `weights` are positive), so it leaves the
/// front; nearer ones stay (round-off could make them the largest).
const UNDER_HULL: f64 = 1e-9;

/// The bounds that can be the largest at some pulse fraction: the upper-right convex hull of
/// `all`, by a falling (b rising). `leaders` are the bounds of largest a, of largest a + b and
/// of largest b, in that order: most bounds lie under the chain through them and leave before
/// the sort (a swarm has tens of thousands).
fn front_of(mut all: Vec<Bound>, leaders: [Option<Bound>; 3]) -> Vec<Bound> {
    if let [Some(la), Some(ls), Some(lb)] = leaders
        && la.same(&ls)
        && ls.same(&lb)
    {
        // One bound has both the largest a and the largest b.
        return vec![la];
    }
    if let Some(chain) = Chain::of(leaders) {
        all.retain(|x| !chain.under(x));
    }
    all.sort_unstable_by(|x, y| y.a.total_cmp(&x.a).then(y.b.total_cmp(&x.b)));
    // Monotone chain: each bound joins the hull after those it hides are popped; one with no
    // larger b than a bound before it is hidden already.
    let mut highest = f64::NEG_INFINITY;
    let mut kept = 0;
    for i in 0..all.len() {
        let x = all[i];
        if x.b <= highest {
            continue;
        }
        highest = x.b;
        while kept >= 2 && Line::through(&all[kept - 2], &x).under(&all[kept - 1]) {
            kept -= 1;
        }
        all[kept] = x;
        kept += 1;
    }
    all.truncate(kept);
    all
}

/// The line through two bounds, as `normal . (a, b) = level`, and how far under it a bound
/// must lie to be hidden ([`UNDER_HULL`]).
struct Line {
    normal: [f64; 2],
    threshold: f64,
}

impl Line {
    /// Through `p` and `q` (`p.a >= q.a`, `p.b <= q.b`: the normal is not negative); where they
    /// are one point, no line: every bound is under it.
    fn through(p: &Bound, q: &Bound) -> Line {
        if p.same(q) {
            return Line {
                normal: [0.0; 2],
                threshold: f64::INFINITY,
            };
        }
        let normal = [q.b - p.b, p.a - q.a];
        let level = normal[0] * p.a + normal[1] * p.b;
        Line {
            normal,
            threshold: level - UNDER_HULL * level.abs(),
        }
    }

    /// Whether `x` lies under the line (on the origin's side) by more than [`UNDER_HULL`].
    fn under(&self, x: &Bound) -> bool {
        self.normal[0] * x.a + self.normal[1] * x.b < self.threshold
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A seeded stream of uniform numbers in [0, 1) (a linear congruential generator).
    fn uniform(mut state: u64) -> impl FnMut() -> f64 {
        move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Random fronts of 1 to 12 bounds, as `bounds` leaves them (a falling, b rising).
    fn fronts() -> Vec<Vec<Bound>> {
        let mut next = uniform(0x5eed_0023_u64);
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

    /// Random bounds, few (one spacecraft's faces) to many (a swarm's), some of equal a or b.
    fn bound_sets() -> Vec<Vec<Bound>> {
        let mut next = uniform(0x5eed_0024_u64);
        (0..300)
            .map(|k| {
                let n = [1, 3, 18, 72, 2000][k % 5];
                (0..n)
                    .map(|i| {
                        let (r, t) = (1e6 * next(), std::f64::consts::FRAC_PI_2 * next());
                        let round = |v: f64| {
                            if k % 7 == 0 {
                                (v / 1e5).round() * 1e5
                            } else {
                                v
                            }
                        };
                        Bound {
                            a: round(r * t.cos()),
                            b: round(r * t.sin()),
                            spacecraft: i,
                        }
                    })
                    .collect()
            })
            .collect()
    }

    /// The front is the hull: at every pulse fraction its largest bound is the largest of all
    /// the bounds, to the bit, and no bound of it lies under the line through its neighbours.
    #[test]
    fn the_front_gives_every_bounds_largest() {
        for all in bound_sets() {
            let mut leaders = [(f64::NEG_INFINITY, usize::MAX); 3];
            for (k, b) in all.iter().enumerate() {
                for (l, key) in leaders.iter_mut().zip([b.a, b.a + b.b, b.b]) {
                    if l.0 <= key {
                        *l = (key, k);
                    }
                }
            }
            let front = front_of(all.clone(), leaders.map(|(_, i)| all.get(i).copied()));
            assert!(front.len() <= all.len().min(40), "{}", front.len());
            for i in 1..=999 {
                let c = 0.5 * i as f64 / 1000.0;
                let w = weights(c);
                let largest = all.iter().map(|b| b.at(w)).fold(0.0, f64::max);
                assert_eq!(needed(&front, c).0, largest, "c = {c}");
            }
            for k in 1..front.len().saturating_sub(1) {
                assert!(!Line::through(&front[k - 1], &front[k + 1]).under(&front[k]));
                assert!(front[k].a < front[k - 1].a && front[k].b > front[k - 1].b);
            }
        }
    }

    /// Skipping the spacecraft whose bounds the chain hides leaves the front's largest that of
    /// every face of every spacecraft, to the bit: random formations of 1 to 30 spacecraft with
    /// the canted twelve or the six along the axes, at random axes, attitudes and offsets.
    #[test]
    fn the_spacecraft_the_chain_hides_change_no_front() {
        use crate::sim::thruster_set::ThrusterSet;
        use crate::sim::thrusters::Thruster;
        use nalgebra::{UnitQuaternion, Vector3};
        let sets = [
            ThrusterSet::new(Thruster::canted_pairs(20f64.to_radians(), 350e-6)),
            ThrusterSet::new(Thruster::along_body_axes(1e-2)),
        ];
        let mut next = uniform(0x5eed_0025_u64);
        let angle = std::f64::consts::FRAC_PI_2;
        let mut hidden = 0;
        for k in 0..200 {
            let axis = Vector3::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize();
            let attitude = UnitQuaternion::from_euler_angles(6.0 * next(), 3.0 * next(), next());
            let demands: Vec<Demand> = (0..1 + k % 30)
                .map(|i| {
                    let r = Vector3::new(next() - 0.5, next() - 0.5, next() - 0.5);
                    let offset = (r - axis * axis.dot(&r)) * 1e3 * next();
                    let mass = 50.0 + 150.0 * next();
                    Demand::new(&sets[(i + k) % 2], mass, &axis, &offset, &attitude)
                })
                .collect();
            let front = bounds_on(&demands, angle, Walk::Front).unwrap();
            let every = bounds_on(&demands, angle, Walk::Every).unwrap();
            for i in 1..=999 {
                let c = 0.5 * i as f64 / 1000.0;
                assert_eq!(
                    needed(&front, c).0,
                    needed(&every, c).0,
                    "case {k}, c = {c}"
                );
            }
            // How many spacecraft the final chain hides: the walk meets at least as strong a
            // chain for most of them, so the test sees skips.
            let leaders = [
                every.first().copied(),
                every
                    .iter()
                    .copied()
                    .max_by(|x, y| (x.a + x.b).total_cmp(&(y.a + y.b))),
                every.last().copied(),
            ];
            let chain = Chain::of(leaders).unwrap();
            hidden += demands
                .iter()
                .filter(|d| {
                    let (_, reach) = size_and_reach(d, angle);
                    chain.hides(reach, reach * angle)
                })
                .count();
        }
        assert!(hidden > 1000, "{hidden}");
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
