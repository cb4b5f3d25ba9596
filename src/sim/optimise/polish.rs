//! Nelder-Mead restarted until it no longer improves, finished where J is smooth by Newton
//! steps on quadratic models from central differences (`polish`).

use super::simplex::{Minimum, nelder_mead_until, restarted, ties};

/// Nelder-Mead restarted from its own answer with a fresh simplex until a restart no longer
/// improves: a simplex can collapse against a cusp of J before it reaches the minimum.
///
/// Where J is smooth around the minimum (the usual case) this stops early: Nelder-Mead runs to
/// `POLISH_COARSENING` times `x_tolerance`, then `polish` takes two Newton steps on a quadratic
/// model from central differences, which pins the minimiser down far more tightly than any
/// comparison of values can (near a minimum J varies by ~1 ulp over ~1e-9 of the formation).
/// Where the second step does not confirm the first (a cusp of J, a boundary of the feasible set),
/// the restarted search runs to `x_tolerance` as before, unless J ties with itself to rounding
/// over the whole stencil: no comparison of values can then tell those points apart, and the
/// coarse answer is as precise as J allows.
pub fn nelder_mead_restarted(
    f: &mut impl FnMut([f64; 2]) -> f64,
    x0: [f64; 2],
    step: f64,
    x_tolerance: f64,
) -> Minimum {
    let coarse = nelder_mead_until(f, x0, step, POLISH_COARSENING * x_tolerance, 400, true);
    let mut evaluations = coarse.evaluations;
    let h = POLISH_STEP * x_tolerance;
    match polish(f, &coarse, h, x_tolerance, &mut evaluations) {
        Polished::Smooth(mut m) => {
            m.evaluations = evaluations;
            return m;
        }
        Polished::Flat => {
            return Minimum {
                evaluations,
                ..coarse
            };
        }
        Polished::Rough => {}
    }
    let mut best = restarted(f, coarse.x, step * 1e-3, x_tolerance);
    evaluations += best.evaluations;
    if coarse.value < best.value {
        best = coarse;
    }
    best.evaluations = evaluations;
    best
}

/// Nelder-Mead from x0 until the simplex is smaller than `x_tolerance`, whatever its values: a
/// first look from a start that may lead where another start already has.
pub fn nelder_mead_coarse(
    f: &mut impl FnMut([f64; 2]) -> f64,
    x0: [f64; 2],
    step: f64,
    x_tolerance: f64,
) -> Minimum {
    nelder_mead_until(f, x0, step, x_tolerance, 400, true)
}

/// `nelder_mead_restarted` stops Nelder-Mead at this multiple of `x_tolerance` when `polish`
/// then confirms a smooth minimum.
pub const POLISH_COARSENING: f64 = 1e4;

/// `polish`'s first Newton step may be this many stencil steps long: where J is smooth the step
/// from a point ~1e-6 of the formation away lands within ~1e-12 of it, and the second step
/// confirms or rejects.
pub const POLISH_REACH: f64 = 100.0;

/// `polish`'s second Newton step must be shorter than this multiple of `x_tolerance` (J's
/// rounding noise moves it by about noise / (J'' h); a cusp, by about h = `POLISH_STEP`
/// x_tolerance). It is then taken: the answer is as precise as J's rounding allows.
pub const POLISH_CONFIRM: f64 = 100.0;

/// The central differences of `polish` use steps of this multiple of `x_tolerance`: large enough
/// that J's rounding (a few ulps) hardly moves the gradient, small enough that the third
/// derivative does not (the error is about h^2 / (6 L) for a length scale L of J).
pub const POLISH_STEP: f64 = 1e4;

/// A quadratic model of f: gradient, Hessian, and whether every value of its stencil ties with
/// f(x) to rounding ([`ties`]).
struct Model {
    g: [f64; 2],
    hess: [[f64; 3]; 1],
    flat: bool,
}

/// The [`Model`] of f at x by central differences with step h (6 evaluations besides f(x)), or
/// None if any value is not finite.
fn quadratic_model(
    f: &mut impl FnMut([f64; 2]) -> f64,
    x: [f64; 2],
    fx: f64,
    h: f64,
    evaluations: &mut usize,
) -> Option<Model> {
    let mut at = |du: f64, dv: f64| {
        *evaluations += 1;
        f([x[0] + du, x[1] + dv])
    };
    let (fpu, fmu, fpv, fmv) = (at(h, 0.0), at(-h, 0.0), at(0.0, h), at(0.0, -h));
    let (fpp, fmm) = (at(h, h), at(-h, -h));
    if ![fx, fpu, fmu, fpv, fmv, fpp, fmm]
        .iter()
        .all(|v| v.is_finite())
    {
        return None;
    }
    let g = [(fpu - fmu) / (2.0 * h), (fpv - fmv) / (2.0 * h)];
    let huu = (fpu - 2.0 * fx + fmu) / (h * h);
    let hvv = (fpv - 2.0 * fx + fmv) / (h * h);
    let huv = (fpp - fpu - fpv + 2.0 * fx - fmu - fmv + fmm) / (2.0 * h * h);
    let flat = [fpu, fmu, fpv, fmv, fpp, fmm].iter().all(|&v| ties(v, fx));
    Some(Model {
        g,
        hess: [[huu, huv, hvv]],
        flat,
    })
}

/// The Newton step -H^-1 g of a quadratic model, or None unless H is positive definite.
fn newton_step(g: [f64; 2], hess: [[f64; 3]; 1]) -> Option<[f64; 2]> {
    let [[huu, huv, hvv]] = hess;
    let det = huu * hvv - huv * huv;
    if !(huu > 0.0 && hvv > 0.0 && det > 0.0) {
        return None;
    }
    Some([
        -(hvv * g[0] - huv * g[1]) / det,
        -(huu * g[1] - huv * g[0]) / det,
    ])
}

/// What `polish` made of a converged simplex.
enum Polished {
    /// J is smooth and convex over the stencil: the minimiser to within J's rounding noise.
    Smooth(Minimum),
    /// Not confirmed, and J ties with itself over the first stencil: no comparison of values
    /// can improve on the simplex's point.
    Flat,
    /// Not confirmed (a cusp of J, a boundary of the feasible set).
    Rough,
}

/// Two Newton steps from a converged simplex's best point on quadratic models from central
/// differences with step h. Accepted only if the first step is shorter than `POLISH_REACH` h and
/// does not make J worse (beyond a few ulps of rounding), and the second, from the new point, is
/// shorter than `POLISH_CONFIRM` x_tolerance: J is then smooth and convex over the stencil and
/// the answer (after the second step) is the minimiser to within J's rounding noise. Adds its
/// evaluations to `evaluations` either way.
fn polish(
    f: &mut impl FnMut([f64; 2]) -> f64,
    start: &Minimum,
    h: f64,
    x_tolerance: f64,
    evaluations: &mut usize,
) -> Polished {
    let Some(first) = quadratic_model(f, start.x, start.value, h, evaluations) else {
        return Polished::Rough;
    };
    let unconfirmed = if first.flat {
        Polished::Flat
    } else {
        Polished::Rough
    };
    match newton_steps(f, start, &first, h, x_tolerance, evaluations) {
        Some(m) => Polished::Smooth(m),
        None => unconfirmed,
    }
}

/// `polish`'s two Newton steps from `start`, whose model is `first`; None where a step is
/// refused.
fn newton_steps(
    f: &mut impl FnMut([f64; 2]) -> f64,
    start: &Minimum,
    first: &Model,
    h: f64,
    x_tolerance: f64,
    evaluations: &mut usize,
) -> Option<Minimum> {
    let slack = |v: f64| 8.0 * f64::EPSILON * v.abs();
    let d = newton_step(first.g, first.hess)?;
    // The second step checks the first, so the first may reach past the stencil.
    if d[0].hypot(d[1]) > POLISH_REACH * h {
        return None;
    }
    let x1 = [start.x[0] + d[0], start.x[1] + d[1]];
    let f1 = f(x1);
    *evaluations += 1;
    if f1.is_nan() || f1 > start.value + slack(start.value) {
        return None;
    }
    let second = quadratic_model(f, x1, f1, h, evaluations)?;
    let d = newton_step(second.g, second.hess)?;
    if d[0].hypot(d[1]) > POLISH_CONFIRM * x_tolerance {
        return None;
    }
    let x2 = [x1[0] + d[0], x1[1] + d[1]];
    let f2 = f(x2);
    *evaluations += 1;
    let (x, value) = if f2 <= f1 + slack(f1) {
        (x2, f2)
    } else {
        (x1, f1)
    };
    Some(Minimum {
        x,
        value,
        evaluations: *evaluations,
    })
}
