//! The least of a smooth function of one variable by Brent's method: parabolic steps through
//! the three best points, golden-section steps where a parabola cannot be trusted (R. P. Brent,
//! Algorithms for Minimization without Derivatives, Prentice-Hall, 1973, ch. 5).

/// The golden section's smaller part, 1 - 0.618...
const GOLDEN: f64 = 0.381_966_011_250_105_1;

/// sqrt(machine epsilon): a smooth minimum is flat to round-off within this part of x.
const SQRT_EPS: f64 = 1.490_116_119_384_765_6e-8;

/// The least of `f` over (a, b), unimodal there, from `x` inside: (x, f(x)) once the bracket
/// is within `x_tolerance` (absolute, plus [`SQRT_EPS`] relative) of the best point, or after
/// `max_evaluations`. The ends themselves are never evaluated.
///
/// ```
/// use pivot::sim::optimise::brent_min;
/// let (x, fx) = brent_min(&|x: f64| (x - 0.3).powi(2) + 1.0, (0.0, 0.5), 0.1, 1e-12, 100);
/// assert!((x - 0.3).abs() < 1e-8 && (fx - 1.0).abs() < 1e-15);
/// ```
pub fn brent_min(
    f: &dyn Fn(f64) -> f64,
    bracket: (f64, f64),
    x: f64,
    x_tolerance: f64,
    max_evaluations: usize,
) -> (f64, f64) {
    let start = (x, f(x));
    brent_min_from(f, bracket, [start; 3], x_tolerance, max_evaluations - 1)
}

/// [`brent_min`] from three points already evaluated inside (a, b), the best first: where they
/// are distinct the first step is the parabola through them.
pub fn brent_min_from(
    f: &dyn Fn(f64) -> f64,
    (mut a, mut b): (f64, f64),
    [(mut x, mut fx), (mut w, mut fw), (mut v, mut fv)]: [(f64, f64); 3],
    x_tolerance: f64,
    max_evaluations: usize,
) -> (f64, f64) {
    // The last step and the one before (a distinct start lets the parabola be tried at once).
    let wide = if w == x { 0.0 } else { b - a };
    let (mut d, mut e) = (wide, wide);
    for _ in 0..max_evaluations {
        let mid = 0.5 * (a + b);
        let tol1 = SQRT_EPS * x.abs() + x_tolerance / 3.0;
        let tol2 = 2.0 * tol1;
        if (x - mid).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let parabola = (e.abs() > tol1).then(|| {
            let r = (x - w) * (fx - fv);
            let q = (x - v) * (fx - fw);
            let p = (x - v) * q - (x - w) * r;
            let q = 2.0 * (q - r);
            if q > 0.0 { (-p, q) } else { (p, -q) }
        });
        match parabola {
            // Accepted only if it falls inside the bracket and moves less than half the step
            // before last (else it may be cycling).
            Some((p, q)) if p.abs() < (0.5 * q * e).abs() && p > q * (a - x) && p < q * (b - x) => {
                e = d;
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = tol1.copysign(mid - x);
                }
            }
            _ => {
                e = if x >= mid { a - x } else { b - x };
                d = GOLDEN * e;
            }
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + tol1.copysign(d)
        };
        let fu = f(u);
        if fu <= fx {
            if u >= x {
                a = x
            } else {
                b = x
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                a = u
            } else {
                b = u
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    (x, fx)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    #[test]
    fn a_smooth_least_takes_a_few_parabolas_and_a_kink_the_golden_steps() {
        let calls = Cell::new(0);
        let smooth = |x: f64| {
            calls.set(calls.get() + 1);
            1.0 + (x - 0.09).powi(2) * (3.0 + x)
        };
        let (x, fx) = brent_min(&smooth, (0.0, 0.5), 0.19, 1e-10, 100);
        assert!(
            (x - 0.09).abs() < 1e-8 && (fx - 1.0).abs() < 1e-15,
            "{x} {fx}"
        );
        // Fewer than the 41 of a golden section to the same bracket.
        assert!(calls.get() <= 30, "{} evaluations", calls.get());
        // Started from three points about the least, the first step is their parabola.
        calls.set(0);
        let three = [0.0899, 0.0890, 0.0910].map(|x| (x, smooth(x)));
        let (x, _) = brent_min_from(&smooth, (0.0890, 0.0910), three, 1e-10, 100);
        assert!((x - 0.09).abs() < 1e-8, "{x}");
        assert!(calls.get() <= 14, "{} evaluations", calls.get());
        // A V: no parabola is trusted for long, and the golden steps still close in.
        let (x, fx) = brent_min(&|x: f64| (x - 0.2).abs(), (0.0, 0.5), 0.4, 1e-12, 200);
        assert!((x - 0.2).abs() < 1e-8 && fx < 1e-8, "{x} {fx}");
    }
}
