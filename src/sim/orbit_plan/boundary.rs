//! The rotation point on the boundary t_f = t_f,min. In orbit J often falls towards points that
//! cannot fly the rotation in its duration; its least then lies where the least peak over the
//! pulse fraction is 1, a curve of the plane. There c is the double root, and inside the curve
//! the least root moves away from it as the square root of the distance, so J rises from the
//! curve with an infinite slope: a simplex pressed against it stalls (a third of its points
//! cannot fly, and each needs the least peak over c to say so). Here the least is found along
//! the curve instead, as a minimisation in one variable.

use std::cell::{Cell, RefCell};

use crate::sim::cost::cost_of_burn;
use crate::sim::model::Cost;
use crate::sim::optimise::{Minimum, brent_min_from, regula_falsi};

use super::rotation::OrbitRotation;
use super::timing::{DOUBLE_ROOT_TOLERANCE, Near};

/// The least peak aimed at on the curve: inside the tolerance of the double root, so that J's
/// own evaluation there takes c at the least peak.
const ON_CURVE: f64 = 1.0 - 0.5 * DOUBLE_ROOT_TOLERANCE;

/// A point is on the curve where its least peak is within this of [`ON_CURVE`].
const ON_CURVE_WITHIN: f64 = 0.4 * DOUBLE_ROOT_TOLERANCE;

/// The step of the forward differences for J's and the least peak's gradients, as a part of
/// the formation's size.
const GRADIENT_STEP: f64 = 1e-5;

/// The first step down J's gradient, as a part of the formation's size; each next one doubles.
const FIRST_STEP: f64 = 0.02;

/// Steps down the gradient at most before the curve is reached (the last one 2^7 times the
/// first: far beyond any shift the environment makes).
const MAX_STEPS: usize = 8;

/// The first step along the curve from where the descent reached it, as a part of the
/// formation's size.
const FIRST_ALONG: f64 = 1e-2;

/// The first step along the curve from a least found along it before.
const ALONG_STEP: f64 = 1e-3;

/// Steps along the curve, each twice the last, to bracket J's least on it.
const ALONG_STEPS: usize = 12;

/// J's least along the curve is found to this part of the formation's size: there J varies by
/// parts in 1e13 over it, its own round-off.
const ALONG_TOLERANCE: f64 = 1e-5;

/// The first search along the curve, from where the descent reached it, stops at this part of
/// the formation's size; a finer one from its least follows.
const COARSE_ALONG: f64 = 1e-3;

/// Evaluations of J along the curve at most in Brent's method.
const ALONG_EVALUATIONS: usize = 40;

/// Where along the chord to a known least the curve is asked whether J falls to it.
const LEADS_AT: [f64; 3] = [0.25, 0.5, 0.75];

/// The chord to a known least must cross the curve's normal at least this steeply (the cosine
/// between the chord's normal and the curve's) for the curve to be followed across it.
const LEADS_FACING: f64 = 0.5;

/// A point of the curve across a line is closed to this part of the formation's size where
/// the least peak's band about [`ON_CURVE`] is not reached first.
const ACROSS_TOLERANCE: f64 = 1e-12;

/// Secant steps at most onto the curve across it (a smooth least peak takes two or three).
const ACROSS_STEPS: usize = 8;

/// Fine searches along the curve at most after the coarse one, each from the last one's least
/// with the curve's tangent there (one where the least is near its start).
const RECENTRES: usize = 3;

/// A search along the curve whose least is further than this part of the formation's size from
/// its start is repeated from there, with the curve's tangent there.
const RECENTRE_BEYOND: f64 = 0.05;

type Uv = [f64; 2];

/// The unit gradient of `f` at `p` by forward differences of step `h` from `f0` = f(p), and
/// its length; None where it is zero or not finite.
fn unit_gradient(f: &mut impl FnMut(Uv) -> f64, p: Uv, f0: f64, h: f64) -> Option<(Uv, f64)> {
    let g = [
        (f(along(p, [1.0, 0.0], h)) - f0) / h,
        (f(along(p, [0.0, 1.0], h)) - f0) / h,
    ];
    let norm = g[0].hypot(g[1]);
    (norm > 0.0 && norm.is_finite()).then(|| ([g[0] / norm, g[1] / norm], norm))
}

/// The point `t` times `d` from `p`.
fn along(p: Uv, d: Uv, t: f64) -> Uv {
    [p[0] + t * d[0], p[1] + t * d[1]]
}

/// The rotation's orbit with what J's least on the curve needs.
pub(super) struct Boundary<'o, 'a> {
    orbit: &'o OrbitRotation<'a>,
    cost: Cost,
    mu: f64,
    scale: f64,
    /// The least peak's last search, to start the next.
    near: RefCell<Near>,
    /// The last points whose least peak was searched: (point, (c, peak)).
    seen: RefCell<Vec<(Uv, (f64, f64))>>,
    /// The points on the curve found so far, by their place along it.
    visited: RefCell<Vec<(f64, OnCurve)>>,
    evaluations: Cell<usize>,
}

/// Points whose least peak is remembered.
const SEEN: usize = 8;

/// Where a start's descent ends.
pub(super) enum Reached {
    /// J's least on the curve t_f = t_f,min.
    Least(Minimum),
    /// The curve, where it leads down to the least known on it.
    Known,
    /// Not the curve: J's least is inside (or the curve could not be followed).
    Inside,
}

/// A point on the curve and J there.
#[derive(Clone, Copy, Debug)]
struct OnCurve {
    uv: Uv,
    value: f64,
}

/// The curve's unit normal at a point (pointing where the least peak rises) and the least
/// peak's slope along it.
#[derive(Clone, Copy, Debug)]
struct Normal {
    n: Uv,
    slope: f64,
}

impl<'o, 'a> Boundary<'o, 'a> {
    pub(super) fn new(orbit: &'o OrbitRotation<'a>, (cost, mu): (Cost, f64), scale: f64) -> Self {
        Boundary {
            orbit,
            cost,
            mu,
            scale,
            near: RefCell::new(Near::default()),
            seen: RefCell::new(Vec::with_capacity(SEEN)),
            visited: RefCell::new(Vec::new()),
            evaluations: Cell::new(0),
        }
    }

    /// Evaluations of J and of the least peak so far.
    pub(super) fn evaluations(&self) -> usize {
        self.evaluations.get()
    }

    fn count(&self, n: usize) {
        self.evaluations.set(self.evaluations.get() + n);
    }

    /// J's least on the curve t_f = t_f,min reached from `start` down J's gradient, as J's own
    /// evaluation `j` gives it there. Where `known` is a least found on the curve before and
    /// the curve leads down from where this descent reached it to that least (J falling at
    /// [`LEADS_AT`] of the way), no search is made: it would find that one.
    pub(super) fn least_from(
        &self,
        j: &mut impl FnMut(Uv) -> f64,
        start: Uv,
        known: Option<&Minimum>,
    ) -> Reached {
        let Some((hit, from)) = self
            .descend(j, start)
            .and_then(|hit| Some((hit, self.on_curve(hit)?)))
        else {
            return Reached::Inside;
        };
        if known.is_some_and(|k| self.leads_down(from, k)) {
            return Reached::Known;
        }
        let found = (|| {
            let coarse = (FIRST_ALONG * self.scale, COARSE_ALONG * self.scale);
            let (mut best, _) = self.least_along(from, self.normal(hit)?, coarse)?;
            let fine = (ALONG_STEP * self.scale, ALONG_TOLERANCE * self.scale);
            for _ in 0..RECENTRES {
                let (found, moved) = self.least_along(best, self.normal(best.uv)?, fine)?;
                best = found;
                if moved <= RECENTRE_BEYOND * self.scale {
                    break;
                }
            }
            Some(best)
        })();
        let Some(best) = found else {
            return Reached::Inside;
        };
        let value = j(best.uv);
        self.count(1);
        if value.is_finite() {
            Reached::Least(Minimum {
                x: best.uv,
                value,
                evaluations: 0,
            })
        } else {
            Reached::Inside
        }
    }

    /// Whether J falls along the curve from `from` to `to` (a least on it): at [`LEADS_AT`] of
    /// the chord between, each point the curve's across the chord.
    fn leads_down(&self, from: OnCurve, to: &Minimum) -> bool {
        let d = [to.x[0] - from.uv[0], to.x[1] - from.uv[1]];
        let length = d[0].hypot(d[1]);
        let Some(outward) = self.normal(from.uv) else {
            return false;
        };
        let across = [-d[1] / length, d[0] / length];
        let facing = across[0] * outward.n[0] + across[1] * outward.n[1];
        if !(from.value > to.value && facing.abs() >= LEADS_FACING) {
            return false;
        }
        let normal = Normal {
            n: across.map(|x| x * facing.signum()),
            slope: outward.slope * facing.abs(),
        };
        let mut last = from.value;
        for s in LEADS_AT {
            match self.onto(along(from.uv, d, s), normal, 0.0) {
                Some(point) if point.value < last => last = point.value,
                _ => return false,
            }
        }
        last > to.value
    }

    /// The least peak over c at `uv`: (c, peak), remembered for the last few points.
    fn least_peak(&self, uv: Uv) -> (f64, f64) {
        if let Some(&(_, known)) = self.seen.borrow().iter().rev().find(|s| s.0 == uv) {
            return known;
        }
        self.count(1);
        let least = self
            .orbit
            .least_peak_inside(uv, &mut self.near.borrow_mut());
        let mut seen = self.seen.borrow_mut();
        if seen.len() == SEEN {
            seen.remove(0);
        }
        seen.push((uv, least));
        least
    }

    /// The least peak at `uv` less [`ON_CURVE`]: zero on the curve.
    fn off_curve(&self, uv: Uv) -> f64 {
        self.least_peak(uv).1 - ON_CURVE
    }

    /// J at `uv` on the curve, c the least peak's there; None where that c is 1/2 (the edge of
    /// the pulse fractions, not the curve).
    fn on_curve(&self, uv: Uv) -> Option<OnCurve> {
        let c = self.least_peak(uv).0;
        if c >= 0.5 {
            return None;
        }
        let o = self.orbit;
        self.count(1);
        let fuel = o.constant_mass_fuel(uv, &o.profile_of(c));
        Some(OnCurve {
            uv,
            value: cost_of_burn(o.spacecraft, &fuel, self.cost, self.mu),
        })
    }

    /// From `start` down J's gradient (forward differences) in doubling steps, to the first
    /// point that cannot fly; the curve between it and the last point that can, where J fell
    /// all the way.
    fn descend(&self, j: &mut impl FnMut(Uv) -> f64, start: Uv) -> Option<Uv> {
        let j0 = j(start);
        let up = unit_gradient(j, start, j0, GRADIENT_STEP * self.scale);
        self.count(3);
        let down = up.map(|(u, _)| [-u[0], -u[1]])?;
        let (mut last, mut step) = ((0.0, j0), FIRST_STEP * self.scale);
        for _ in 0..MAX_STEPS {
            let t = last.0 + step;
            let value = j(along(start, down, t));
            self.count(1);
            if value.is_infinite() {
                return self.crossing(start, down, (last.0, t));
            }
            if value.is_nan() || value >= last.1 {
                return None;
            }
            (last, step) = ((t, value), 2.0 * step);
        }
        None
    }

    /// The curve where it crosses the line from `p` along `d` between `t` = `inside` (a point
    /// that flies) and `outside` (one that does not); None where the least peak at `outside`
    /// does not say so (a tank run dry).
    fn crossing(&self, p: Uv, d: Uv, (inside, outside): (f64, f64)) -> Option<Uv> {
        let g = |t: f64| self.off_curve(along(p, d, t));
        let (g_in, g_out) = (g(inside), g(outside));
        if !(g_out > 0.0 && g_in <= 0.0) {
            return None;
        }
        Some(along(
            p,
            d,
            self.root_across(&g, (outside, g_out), (inside, g_in)),
        ))
    }

    /// The curve's normal at `uv`, from the least peak's gradient by forward differences.
    fn normal(&self, uv: Uv) -> Option<Normal> {
        let l0 = self.least_peak(uv).1;
        let peak = &mut |p: Uv| self.least_peak(p).1;
        let (n, slope) = unit_gradient(peak, uv, l0, GRADIENT_STEP * self.scale)?;
        Some(Normal { n, slope })
    }

    /// The root of `g`, the least peak off the curve along a line, between `outside` (g > 0)
    /// and `inside`: regula falsi, ended on the curve's band or at [`ACROSS_TOLERANCE`].
    fn root_across(&self, g: &dyn Fn(f64) -> f64, outside: (f64, f64), inside: (f64, f64)) -> f64 {
        let tolerance = ACROSS_TOLERANCE * self.scale;
        regula_falsi(g, outside, inside, (tolerance, ON_CURVE_WITHIN))
    }

    /// The point of the curve on the line through `p` along `normal`, started `r0` along it
    /// (secant steps from the normal's slope, then regula falsi once bracketed), and J there.
    fn onto(&self, p: Uv, normal: Normal, r0: f64) -> Option<OnCurve> {
        let at = |r: f64| along(p, normal.n, r);
        let g = |r: f64| self.off_curve(at(r));
        let settled = |x: (f64, f64)| x.1 <= 0.0 && x.1 >= -ON_CURVE_WITHIN;
        // Aimed at the middle of the band that counts as on the curve.
        let aim = |x: (f64, f64), slope: f64| x.0 - (x.1 + 0.5 * ON_CURVE_WITHIN) / slope;
        let mut a = (r0, g(r0));
        if settled(a) {
            return self.on_curve(at(a.0));
        }
        let mut b = (aim(a, normal.slope), f64::NAN);
        for _ in 0..ACROSS_STEPS {
            b.1 = g(b.0);
            if !(a.1.is_finite() && b.1.is_finite()) {
                return None;
            }
            if settled(b) {
                return self.on_curve(at(b.0));
            }
            if (a.1 > 0.0) != (b.1 > 0.0) {
                let (out, inn) = if a.1 > 0.0 { (a, b) } else { (b, a) };
                return self.on_curve(at(self.root_across(&g, out, inn)));
            }
            let slope = (b.1 - a.1) / (b.0 - a.0);
            let next = aim(b, slope);
            if !next.is_finite() {
                return None;
            }
            (a, b) = (b, (next, f64::NAN));
        }
        None
    }

    /// J's least along the curve from `from`, the curve parametrised by its tangent there (each
    /// point the curve's across the tangent, along `normal`): steps out each way from `first`,
    /// twice the last, until J rises, then Brent's method. The least found, and how far it is
    /// from `from`.
    fn least_along(
        &self,
        from: OnCurve,
        normal: Normal,
        (first, tolerance): (f64, f64),
    ) -> Option<(OnCurve, f64)> {
        let tangent = [-normal.n[1], normal.n[0]];
        self.visited.borrow_mut().clear();
        let value = |s: f64| {
            let r0 = self.across_at(s, from.uv, normal.n);
            match self.onto(along(from.uv, tangent, s), normal, r0) {
                Some(point) => {
                    self.visited.borrow_mut().push((s, point));
                    point.value
                }
                None => f64::INFINITY,
            }
        };
        let (plus, minus) = ((first, value(first)), (-first, value(-first)));
        let centre = (0.0, from.value);
        // Downhill: the side whose first step is lower.
        let (sign, mut far, mut behind) = if plus.1 < minus.1 {
            (1.0, plus, minus)
        } else {
            (-1.0, minus, plus)
        };
        let mut near = centre;
        let mut step = first;
        for _ in 0..ALONG_STEPS {
            if far.1.is_nan() || far.1 >= near.1 {
                break;
            }
            step *= 2.0;
            let s = far.0 + sign * step;
            (behind, near, far) = (near, far, (s, value(s)));
        }
        if far.1 < near.1 {
            return None;
        }
        // `near` is the least so far, between `behind` and `far`.
        let bracket = (behind.0.min(far.0), behind.0.max(far.0));
        let mut three = [near, behind, far];
        three.sort_by(|x, y| x.1.total_cmp(&y.1));
        let (s, _) = brent_min_from(&value, bracket, three, tolerance, ALONG_EVALUATIONS);
        if s == 0.0 {
            return Some((from, 0.0));
        }
        let best = self
            .visited
            .borrow()
            .iter()
            .rev()
            .find(|v| v.0 == s)
            .map(|v| v.1)?;
        Some((best, s.abs()))
    }

    /// Where the curve is expected across the tangent at `s`: the parabola through the three
    /// points found nearest `s` (`from` itself at 0), a line or 0 with fewer.
    fn across_at(&self, s: f64, from: Uv, n: Uv) -> f64 {
        let mut known: Vec<(f64, f64)> = self
            .visited
            .borrow()
            .iter()
            .map(|(t, p)| (*t, (p.uv[0] - from[0]) * n[0] + (p.uv[1] - from[1]) * n[1]))
            .collect();
        known.push((0.0, 0.0));
        known.sort_by(|a, b| (a.0 - s).abs().total_cmp(&(b.0 - s).abs()));
        known.truncate(3);
        // Lagrange's interpolation through the points kept.
        known
            .iter()
            .enumerate()
            .map(|(i, &(si, ri))| {
                let weight: f64 = known
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| j != i)
                    .map(|(_, &(sj, _))| (s - sj) / (si - sj))
                    .product();
                weight * ri
            })
            .sum()
    }
}
