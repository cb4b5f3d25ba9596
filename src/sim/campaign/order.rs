//! `order = "optimised"`: a greedy order, then 2-opt and or-opt moves screened by a
//! fuel-independent surrogate of each leg and confirmed by flying the candidate order
//! (docs/campaigns.md, "Optimised order").

use super::flight::{Flight, Leg};
use super::geometry::{centroid, minimal_rotation};
use super::spec::{CampaignError, CampaignSpec, Order, Retarget, StrategyRun};
use crate::sim::engine::Integration;
use crate::sim::model::Strategy;
use crate::sim::model::{PlanSettings, Rotation, RotationPointChoice, Spacecraft};
use crate::sim::plan::{RotationStart, plan_rotation};

/// At most this many candidate orders are flown to confirm the surrogate's improving moves.
const ORDER_FLIGHTS: usize = 48;

/// Or-opt moves segments of 1 to this many consecutive targets.
const OR_OPT_SEGMENT: usize = 3;

/// The surrogate's tanks: so full that no leg is refused for fuel (the surrogate is the fuel a
/// leg burns, which does not depend on how much is in the tanks).
const SURROGATE_FUEL: f64 = 1e300;

/// A surrogate improvement must exceed this fraction of the surrogate's total to be tried.
const SURROGATE_TOLERANCE: f64 = 1e-12;

/// The strategy that scores a visiting order: `equalised` where the campaign runs it, else its
/// first.
fn scoring_strategy(spec: &CampaignSpec) -> Strategy {
    if spec.strategies.contains(&Strategy::Equalised) {
        Strategy::Equalised
    } else {
        spec.strategies
            .first()
            .copied()
            .unwrap_or(Strategy::Equalised)
    }
}

/// The objective of an order: more retargets before a tank reaches its reserve, then less fuel.
fn beats(a: &StrategyRun, b: &StrategyRun) -> bool {
    a.completed() > b.completed()
        || (a.completed() == b.completed() && a.fuel_used_total() < b.fuel_used_total())
}

/// The visiting order: the given one, or (`order = "optimised"`) the best on the whole campaign's
/// objective (flown with the scoring strategy, `repeat` as the scene says) of the given order,
/// the greedy one and the greedy one improved by `improve`.
pub(super) fn choose_order(
    spacecraft: &[Spacecraft],
    spec: &CampaignSpec,
    settings: &PlanSettings,
    integration: Integration,
) -> Result<Vec<usize>, CampaignError> {
    let given: Vec<usize> = (0..spec.targets.len()).collect();
    if spec.order == Order::Given {
        return Ok(given);
    }
    let strategy = scoring_strategy(spec);
    let fly = |spec: &CampaignSpec, order: &[usize]| {
        Flight::new(spacecraft, spec, settings, integration, strategy)
            .with_order(order.to_vec())
            .run(&|| {})
    };
    let greedy = Flight::new(spacecraft, spec, settings, integration, strategy).greedy_order()?;
    let once = CampaignSpec {
        repeat: false,
        ..spec.clone()
    };
    let surrogate = Surrogate::new(spacecraft, spec, settings, integration);
    let improved = improve(&surrogate, greedy.clone(), &mut |o| fly(&once, o))?;
    let mut best = (fly(spec, &given)?, given);
    for order in [greedy, improved] {
        if order == best.1 {
            continue;
        }
        let run = fly(spec, &order)?;
        if beats(&run, &best.0) {
            best = (run, order);
        }
    }
    Ok(best.1)
}

impl Flight<'_> {
    /// Greedy construction: from the state the visits so far left, the unvisited target whose
    /// leg burns the least fuel in all (the first on a tie); targets no feasible point can reach
    /// when none is left follow in the given order.
    fn greedy_order(mut self) -> Result<Vec<usize>, CampaignError> {
        let mut left: Vec<usize> = (0..self.spec.targets.len()).collect();
        let mut order = Vec::with_capacity(left.len());
        while !left.is_empty() {
            let mut best: Option<(usize, f64, Box<Retarget>)> = None;
            for (j, &index) in left.iter().enumerate() {
                if let Leg::Flown(r) = self.leg(index, order.len())? {
                    let used: f64 = r.fuel_used.iter().sum();
                    if best.as_ref().is_none_or(|b| used < b.1) {
                        best = Some((j, used, r));
                    }
                }
            }
            let Some((j, _, r)) = best else {
                break;
            };
            order.push(left.remove(j));
            self.fly(*r);
        }
        order.extend(left);
        Ok(order)
    }
}

/// The surrogate cost of a leg between two directions: the fuel the centroid burns for the
/// minimal rotation from one to the other, the formation as it starts (positions, masses, thrusts)
/// with tanks that never run short. It is symmetric, and independent of the fuel state and of the
/// path taken, so a move's change of the total is a few table look-ups.
struct Surrogate {
    /// Targets; index `n` is the starting boresight.
    n: usize,
    /// (n + 1) x (n + 1), row-major; +infinity where the centroid cannot do the leg in time.
    cost: Vec<f64>,
}

/// One place of a path: the starting boresight, a target, or past the last target (no leg).
#[derive(Clone, Copy)]
enum Stop {
    Start,
    Target(usize),
    End,
}

impl Surrogate {
    fn new(
        spacecraft: &[Spacecraft],
        spec: &CampaignSpec,
        settings: &PlanSettings,
        integration: Integration,
    ) -> Self {
        let n = spec.targets.len();
        let mut dirs = spec.targets.clone();
        dirs.push(spec.boresight);
        let full: Vec<Spacecraft> = spacecraft
            .iter()
            .map(|s| Spacecraft {
                fuel: SURROGATE_FUEL,
                // The order compares legs' fuel at the start's mass.
                dry_mass: None,
                thrusters: None,
                ..s.clone()
            })
            .collect();
        let settings = PlanSettings {
            mu: 0.0,
            rotation_point: RotationPointChoice::Fixed(centroid(spacecraft)),
            ..settings.clone()
        };
        let leg = |i: usize, j: usize| {
            let Some((axis, angle)) = minimal_rotation(&dirs[i], &dirs[j]) else {
                return 0.0;
            };
            let duration = spec.slew_duration;
            let rotation = Rotation {
                axis,
                angle,
                duration,
            };
            plan_rotation(
                &full,
                &rotation,
                &settings,
                0,
                RotationStart::first(),
                integration,
            )
            .map_or(f64::INFINITY, |p| p.fuel_used.iter().sum())
        };
        let m = n + 1;
        let mut cost = vec![0.0; m * m];
        for i in 0..m {
            for j in i + 1..m {
                let c = leg(i, j);
                cost[i * m + j] = c;
                cost[j * m + i] = c;
            }
        }
        Surrogate { n, cost }
    }

    /// The leg from `a` to `b` (nothing into `End`).
    fn leg(&self, a: Stop, b: Stop) -> f64 {
        let index = |s: Stop| match s {
            Stop::Start => Some(self.n),
            Stop::Target(t) => Some(t),
            Stop::End => None,
        };
        match (index(a), index(b)) {
            (Some(i), Some(j)) => self.cost[i * (self.n + 1) + j],
            _ => 0.0,
        }
    }

    /// One pass of `order` from the starting boresight.
    fn total(&self, order: &[usize]) -> f64 {
        (0..order.len())
            .map(|i| self.leg(at(order, i as isize - 1), Stop::Target(order[i])))
            .sum()
    }
}

/// The stop at position `i` of `order`: `Start` before it, `End` past it.
fn at(order: &[usize], i: isize) -> Stop {
    if i < 0 {
        Stop::Start
    } else if (i as usize) < order.len() {
        Stop::Target(order[i as usize])
    } else {
        Stop::End
    }
}

/// A change of a visiting order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Move {
    /// 2-opt: reverse positions i..=j.
    Reverse { i: usize, j: usize },
    /// Or-opt: take the `len` targets from position i and put them back at position `to` of the
    /// order without them.
    Shift { i: usize, len: usize, to: usize },
}

impl Move {
    fn apply(self, order: &[usize]) -> Vec<usize> {
        let mut out = order.to_vec();
        match self {
            Move::Reverse { i, j } => out[i..=j].reverse(),
            Move::Shift { i, len, to } => {
                let segment: Vec<usize> = out.drain(i..i + len).collect();
                out.splice(to..to, segment);
            }
        }
        out
    }

    /// The change of the surrogate's total, from the legs the move removes and adds (the legs
    /// inside a reversed run only change direction, which the symmetric surrogate ignores).
    fn delta(self, s: &Surrogate, order: &[usize]) -> f64 {
        let p = |i: isize| at(order, i);
        match self {
            Move::Reverse { i, j } => {
                let (i, j) = (i as isize, j as isize);
                s.leg(p(i - 1), p(j)) + s.leg(p(i), p(j + 1))
                    - s.leg(p(i - 1), p(i))
                    - s.leg(p(j), p(j + 1))
            }
            Move::Shift { i, len, to } => {
                let (first, last) = (p(i as isize), p((i + len) as isize - 1));
                let (before, after) = (p(i as isize - 1), p((i + len) as isize));
                // Position k of the order without the segment.
                let rest = |k: isize| p(if k >= i as isize { k + len as isize } else { k });
                let (x, y) = (rest(to as isize - 1), rest(to as isize));
                s.leg(before, after) - s.leg(before, first) - s.leg(last, after) - s.leg(x, y)
                    + s.leg(x, first)
                    + s.leg(last, y)
            }
        }
    }
}

/// Every 2-opt and or-opt move of an order of `n` targets, in a fixed order.
fn moves(n: usize) -> impl Iterator<Item = Move> {
    let reversals = (0..n).flat_map(move |i| (i + 1..n).map(move |j| Move::Reverse { i, j }));
    let shifts = (1..=OR_OPT_SEGMENT.min(n.saturating_sub(1))).flat_map(move |len| {
        (0..=n - len).flat_map(move |i| {
            (0..=n - len)
                .filter(move |&to| to != i)
                .map(move |to| Move::Shift { i, len, to })
        })
    });
    reversals.chain(shifts)
}

/// The `keep` moves of largest surrogate gain (beyond `tolerance`), largest first, ties in the
/// moves' own order; never more than 2 `keep` held at once, whatever the number of moves.
fn best_moves(s: &Surrogate, order: &[usize], tolerance: f64, keep: usize) -> Vec<Move> {
    let mut gains: Vec<(f64, usize, Move)> = Vec::new();
    let trim = |g: &mut Vec<(f64, usize, Move)>| {
        g.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        g.truncate(keep);
    };
    for (k, m) in moves(order.len()).enumerate() {
        let d = m.delta(s, order);
        if d < -tolerance {
            gains.push((d, k, m));
            if gains.len() >= 2 * keep.max(1) {
                trim(&mut gains);
            }
        }
    }
    trim(&mut gains);
    gains.into_iter().map(|g| g.2).collect()
}

/// Local search from `order`: each round, the moves that lower the surrogate's total are tried
/// from the largest gain down, each flown (`fly`, one pass), and the first whose flight beats the
/// current order's is taken; it stops when a round takes none or after `ORDER_FLIGHTS` flights.
/// Sequential, so the answer is the same on any thread count.
fn improve(
    surrogate: &Surrogate,
    mut order: Vec<usize>,
    fly: &mut dyn FnMut(&[usize]) -> Result<StrategyRun, CampaignError>,
) -> Result<Vec<usize>, CampaignError> {
    let mut current = fly(&order)?;
    let mut flights = 1;
    'rounds: while flights < ORDER_FLIGHTS {
        let tolerance = SURROGATE_TOLERANCE * surrogate.total(&order).abs();
        for m in best_moves(surrogate, &order, tolerance, ORDER_FLIGHTS - flights) {
            let candidate = m.apply(&order);
            let run = fly(&candidate)?;
            flights += 1;
            if beats(&run, &current) {
                (order, current) = (candidate, run);
                continue 'rounds;
            }
        }
        break;
    }
    Ok(order)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A symmetric surrogate of random legs (a fixed linear congruential sequence).
    fn random_surrogate(n: usize) -> Surrogate {
        let m = n + 1;
        let mut cost = vec![0.0; m * m];
        let mut x: u64 = 12345;
        for i in 0..m {
            for j in i + 1..m {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let c = (x >> 11) as f64 / (1u64 << 53) as f64;
                cost[i * m + j] = c;
                cost[j * m + i] = c;
            }
        }
        Surrogate { n, cost }
    }

    #[test]
    fn every_moves_delta_is_the_change_of_the_total() {
        for n in [2, 3, 5, 9] {
            let s = random_surrogate(n);
            let order: Vec<usize> = (0..n).rev().collect();
            let total = s.total(&order);
            for m in moves(n) {
                let moved = m.apply(&order);
                let mut sorted = moved.clone();
                sorted.sort();
                assert_eq!(sorted, (0..n).collect::<Vec<_>>(), "{m:?}");
                let exact = s.total(&moved) - total;
                assert!((m.delta(&s, &order) - exact).abs() < 1e-12, "{n} {m:?}");
            }
        }
    }
}
