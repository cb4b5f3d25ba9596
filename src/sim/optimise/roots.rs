//! A bracketed root of a function of one variable: regula falsi with the Anderson-Bjorck
//! scaling (N. Anderson and A. Bjorck, A new high order method of regula falsi type for
//! computing a root of an equation, BIT 13, 1973), which keeps the bracket closing from both
//! sides, and an answer always on the side the caller asks for.

/// Steps at most (a bracket closes in a handful; bisection, the fallback, in 60).
const MAX_STEPS: usize = 100;

/// A root of `g` between `a` and `b`, given with g(a) > 0 >= g(b): regula falsi with the
/// Anderson-Bjorck scaling of the end kept twice, until the bracket is within `tolerance` or
/// g <= 0 within `settled` of zero (where round-off decides the root's place), the end where
/// g <= 0 returned.
///
/// ```
/// use pivot::sim::optimise::regula_falsi;
/// let g = |x: f64| 2.0 - x * x;
/// let x = regula_falsi(&g, (0.0, g(0.0)), (2.0, g(2.0)), (1e-14, 0.0));
/// assert!(g(x) <= 0.0 && (x - 2f64.sqrt()).abs() < 1e-14);
/// ```
pub fn regula_falsi(
    g: &dyn Fn(f64) -> f64,
    (mut a, mut fa): (f64, f64),
    (mut b, mut fb): (f64, f64),
    (tolerance, settled): (f64, f64),
) -> f64 {
    // The end replaced last: +1 for a, -1 for b.
    let mut side = 0;
    // The factor by which the end kept twice is scaled (Anderson-Bjorck; 1/2 is Illinois).
    let scale = |fx: f64, f_old: f64| {
        let m = 1.0 - fx / f_old;
        if m > 0.0 { m } else { 0.5 }
    };
    if fb >= -settled {
        return b;
    }
    for _ in 0..MAX_STEPS {
        if (b - a).abs() <= tolerance {
            break;
        }
        let (lo, hi) = (a.min(b), a.max(b));
        let x = (b - fb * (b - a) / (fb - fa)).clamp(lo, hi);
        // Next to the end where g > 0, settled there within round-off, the step goes the
        // tolerance across it (to close the bracket from the other side); else one that lands
        // on an end (a flat or huge g) bisects, and one within half the tolerance of an end
        // moves that far in.
        let x = if (x - a).abs() <= 0.5 * tolerance && fa <= settled {
            a + tolerance.copysign(b - a)
        } else if x == a || x == b {
            0.5 * (a + b)
        } else {
            x
        };
        let x = x.clamp(lo + 0.5 * tolerance, hi - 0.5 * tolerance);
        let fx = g(x);
        if fx > 0.0 {
            if side == 1 {
                fb *= scale(fx, fa);
            }
            (a, fa, side) = (x, fx, 1);
        } else if fx >= -settled {
            return x;
        } else {
            if side == -1 {
                fa *= scale(fx, fb);
            }
            (b, fb, side) = (x, fx, -1);
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    #[test]
    fn regula_falsi_closes_on_the_root_from_the_feasible_side() {
        // A root at 0.3 of a steep convex g: Anderson-Bjorck keeps the bracket shrinking from
        // both sides, and the answer is where g <= 0.
        let calls = Cell::new(0);
        let g = |x: f64| {
            calls.set(calls.get() + 1);
            (0.3 - x) * (1.0 + 50.0 * (0.3 - x).powi(2))
        };
        let x = regula_falsi(
            &g,
            (0.0, g(0.0)),
            (1.0, g(1.0)),
            (1e-13, 4.0 * f64::EPSILON),
        );
        assert!(g(x) <= 0.0 && (x - 0.3).abs() < 1e-13, "{x}");
        assert!(calls.get() < 20, "{} evaluations", calls.get());
        // Where g is within `settled` of zero on its feasible side, that point is the root.
        let x = regula_falsi(&|x: f64| 0.3 - x, (0.0, 0.3), (1.0, -0.7), (1e-13, 1e-3));
        assert!((0.3..=0.301).contains(&x), "{x}");
    }
}
