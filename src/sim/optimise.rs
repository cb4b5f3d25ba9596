//! Minimising J over the plane: Nelder-Mead (JGCD, "Optimization Procedure"), which needs no
//! gradient and passes over the cusps at the boundaries of the regions D_j, plus a coarse scan for
//! the global option (J can have several minima), and for long formations Newton steps that
//! keep J's cusp exact (`cusp_newton`).

use super::cost::{CostSpec, PlanarFormation, PulseHint};

/// The result of a minimisation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Minimum {
    pub x: [f64; 2],
    pub value: f64,
    /// Evaluations of the objective.
    pub evaluations: usize,
}

/// Nelder-Mead in two dimensions from x0 with a first simplex of size `step`; stops when the
/// simplex is smaller than `x_tolerance` and its values agree within `f_tolerance` (relative),
/// or after `max_evaluations`. Infinite values (infeasible points) are simply worse than any
/// finite one.
pub fn nelder_mead(
    f: &mut impl FnMut([f64; 2]) -> f64,
    x0: [f64; 2],
    step: f64,
    x_tolerance: f64,
    max_evaluations: usize,
) -> Minimum {
    nelder_mead_until(f, x0, step, x_tolerance, max_evaluations, false)
}

/// Nelder-Mead as above; with `size_only` it stops as soon as the simplex is smaller than
/// `x_tolerance`, whatever its values (a coarse search that `polish` finishes).
fn nelder_mead_until(
    f: &mut impl FnMut([f64; 2]) -> f64,
    x0: [f64; 2],
    step: f64,
    x_tolerance: f64,
    max_evaluations: usize,
    size_only: bool,
) -> Minimum {
    let stop = Stop {
        x_tolerance2: x_tolerance * x_tolerance,
        max_evaluations,
        size_only,
    };
    let mut simplex = Simplex::new(f, x0, step);
    loop {
        simplex.sort();
        if simplex.converged(&stop) {
            break;
        }
        simplex.iterate(f);
    }
    Minimum {
        x: simplex.x[0],
        value: simplex.values[0],
        evaluations: simplex.evaluations,
    }
}

/// When `nelder_mead_until` stops: the squared size tolerance, the budget of evaluations and
/// whether the size alone decides.
struct Stop {
    x_tolerance2: f64,
    max_evaluations: usize,
    size_only: bool,
}

/// The point a fraction `t` of the way from `a` to `b`; a negative `t` reflects through `a`.
fn lerp(a: [f64; 2], b: [f64; 2], t: f64) -> [f64; 2] {
    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
}

/// The working simplex: three vertices, their values (after `sort`: best, middle, worst) and the
/// evaluations of the objective so far.
struct Simplex {
    x: [[f64; 2]; 3],
    values: [f64; 3],
    evaluations: usize,
}

impl Simplex {
    /// The first simplex: x0 and a step of `step` along each axis.
    fn new(f: &mut impl FnMut([f64; 2]) -> f64, x0: [f64; 2], step: f64) -> Self {
        let mut simplex = Simplex {
            x: [x0, [x0[0] + step, x0[1]], [x0[0], x0[1] + step]],
            values: [0.0; 3],
            evaluations: 0,
        };
        for i in 0..3 {
            simplex.values[i] = simplex.eval(f, simplex.x[i]);
        }
        simplex
    }

    /// The objective at x, counted; NaN (a point where J is undefined) counts as infeasible, so
    /// as +inf: worse than any finite value, and never compared unordered.
    fn eval(&mut self, f: &mut impl FnMut([f64; 2]) -> f64, x: [f64; 2]) -> f64 {
        self.evaluations += 1;
        let v = f(x);
        if v.is_nan() { f64::INFINITY } else { v }
    }

    /// Orders the vertices best, middle, worst.
    fn sort(&mut self) {
        let mut order = [0, 1, 2];
        order.sort_by(|&i, &j| self.values[i].total_cmp(&self.values[j]));
        self.x = order.map(|i| self.x[i]);
        self.values = order.map(|i| self.values[i]);
    }

    /// Whether to stop: out of evaluations, or small enough (squared size against the squared
    /// tolerance: no square root per iteration) with values that agree, or far below the tolerance.
    fn converged(&self, stop: &Stop) -> bool {
        let size2 = (1..3)
            .map(|i| {
                let (du, dv) = (self.x[i][0] - self.x[0][0], self.x[i][1] - self.x[0][1]);
                du * du + dv * dv
            })
            .fold(0.0_f64, f64::max);
        let spread = self.values[2] - self.values[0];
        let f_tolerance = 1e-15 * self.values[0].abs().max(1e-300);
        self.evaluations >= stop.max_evaluations
            || (size2 <= stop.x_tolerance2
                && (stop.size_only || spread <= f_tolerance || !spread.is_finite()))
            || size2 <= stop.x_tolerance2 * 1e-6
    }

    /// Replaces the worst vertex.
    fn replace_worst(&mut self, x: [f64; 2], value: f64) {
        self.x[2] = x;
        self.values[2] = value;
    }

    /// One step of a sorted simplex: reflect the worst vertex through the centroid of the other
    /// two, expand if that is a new best, else contract, else shrink.
    fn iterate(&mut self, f: &mut impl FnMut([f64; 2]) -> f64) {
        let centroid = lerp(self.x[0], self.x[1], 0.5);
        let reflected = lerp(centroid, self.x[2], -1.0);
        let fr = self.eval(f, reflected);
        if fr < self.values[0] {
            let expanded = lerp(centroid, self.x[2], -2.0);
            let fe = self.eval(f, expanded);
            if fe < fr {
                self.replace_worst(expanded, fe);
            } else {
                self.replace_worst(reflected, fr);
            }
        } else if fr < self.values[1] {
            self.replace_worst(reflected, fr);
        } else if !self.contract(f, centroid, fr) {
            self.shrink(f);
        }
    }

    /// Contracts, outside if the reflection (value `fr`) helped a little, inside otherwise;
    /// false where the contracted point is no better than both the worst vertex and the reflection.
    fn contract(
        &mut self,
        f: &mut impl FnMut([f64; 2]) -> f64,
        centroid: [f64; 2],
        fr: f64,
    ) -> bool {
        let t = if fr < self.values[2] { -0.5 } else { 0.5 };
        let contracted = lerp(centroid, self.x[2], t);
        let fc = self.eval(f, contracted);
        if fc < self.values[2].min(fr) {
            self.replace_worst(contracted, fc);
            true
        } else {
            false
        }
    }

    /// Shrinks the two other vertices half-way towards the best one.
    fn shrink(&mut self, f: &mut impl FnMut([f64; 2]) -> f64) {
        for i in 1..3 {
            self.x[i] = lerp(self.x[0], self.x[i], 0.5);
            self.values[i] = self.eval(f, self.x[i]);
        }
    }
}

/// Nelder-Mead restarted from its own answer with a fresh simplex until a restart no longer
/// improves: a simplex can collapse against a cusp of J before it reaches the minimum.
///
/// Where J is smooth around the minimum (the usual case) this stops early: Nelder-Mead runs to
/// `POLISH_COARSENING` times `x_tolerance`, then `polish` takes two Newton steps on a quadratic
/// model from central differences, which pins the minimiser down far more tightly than any
/// comparison of values can (near a minimum J varies by ~1 ulp over ~1e-9 of the formation).
/// Where the second step does not confirm the first (a cusp of J, a boundary of the feasible set),
/// the restarted search runs to `x_tolerance` as before.
pub fn nelder_mead_restarted(
    f: &mut impl FnMut([f64; 2]) -> f64,
    x0: [f64; 2],
    step: f64,
    x_tolerance: f64,
) -> Minimum {
    let coarse = nelder_mead_until(f, x0, step, POLISH_COARSENING * x_tolerance, 400, true);
    let mut evaluations = coarse.evaluations;
    if let Some(mut m) = polish(
        f,
        &coarse,
        POLISH_STEP * x_tolerance,
        x_tolerance,
        &mut evaluations,
    ) {
        m.evaluations = evaluations;
        return m;
    }
    let mut best = restarted(f, coarse.x, step * 1e-3, x_tolerance);
    evaluations += best.evaluations;
    if coarse.value < best.value {
        best = coarse;
    }
    best.evaluations = evaluations;
    best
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

/// Gradient and Hessian of f at x by central differences with step h (6 evaluations besides
/// f(x)), or None if any value is not finite.
fn quadratic_model(
    f: &mut impl FnMut([f64; 2]) -> f64,
    x: [f64; 2],
    fx: f64,
    h: f64,
    evaluations: &mut usize,
) -> Option<([f64; 2], [[f64; 3]; 1])> {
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
    Some((g, [[huu, huv, hvv]]))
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

/// Two Newton steps from a converged simplex's best point on quadratic models from central
/// differences with step h. Accepted only if the first step is shorter than `POLISH_REACH` h and does not
/// make J worse (beyond a few ulps of rounding), and the second, from the new point, is
/// shorter than `POLISH_CONFIRM` x_tolerance: J is then smooth and convex over the stencil and
/// the answer (after the second step) is the minimiser to within J's rounding noise. None otherwise (a cusp of J, say). Adds its
/// evaluations to `evaluations` either way.
fn polish(
    f: &mut impl FnMut([f64; 2]) -> f64,
    start: &Minimum,
    h: f64,
    x_tolerance: f64,
    evaluations: &mut usize,
) -> Option<Minimum> {
    let slack = |v: f64| 8.0 * f64::EPSILON * v.abs();
    let (g, hess) = quadratic_model(f, start.x, start.value, h, evaluations)?;
    let d = newton_step(g, hess)?;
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
    let (g, hess) = quadratic_model(f, x1, f1, h, evaluations)?;
    let d = newton_step(g, hess)?;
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

/// From this many spacecraft on, the local search is `cusp_newton`; below it, the restarted
/// Nelder-Mead of `nelder_mead_restarted`, whose answers the papers' tables pin down (J then costs
/// about a microsecond, and the plan's other work dominates).
pub const CUSP_NEWTON_MIN_SPACECRAFT: usize = 1000;

/// The local minimum of J (`PlanarFormation::shifted_cost`) from `start` with a first simplex of
/// `step`: `cusp_newton` for a long formation, `nelder_mead_restarted` otherwise. The pulse
/// fraction is warm-started from the last evaluation.
pub fn local_minimum(
    formation: &PlanarFormation,
    spec: &CostSpec,
    start: [f64; 2],
    step: f64,
    x_tolerance: f64,
) -> Minimum {
    let mut hint = PulseHint::default();
    if formation.len() < CUSP_NEWTON_MIN_SPACECRAFT {
        let mut f = |uv| formation.shifted_cost_with_hint(uv, spec, &mut hint);
        return nelder_mead_restarted(&mut f, start, step, x_tolerance);
    }
    let mut f = |uv, rho: Option<f64>| match rho {
        None => formation.shifted_cost_with_hint(uv, spec, &mut hint),
        Some(rho) => formation.shifted_cost_at_rho(uv, rho, spec, &mut hint),
    };
    let cusp = Cusp {
        a: &formation.a,
        b: &formation.b,
        weight: &formation.weight,
    };
    cusp_newton(&mut f, &cusp, start, step, x_tolerance)
}

/// The cusp of J: rho(x) = max_i w_i ||x - c_i|| (JGCD eq. 5, w = M/tau), the one max in J. The
/// rest of J is smooth, phi(x, rho) with J(x) = phi(x, rho(x)) (`PlanarFormation::shifted_cost_at_rho`).
#[derive(Clone, Copy, Debug)]
pub struct Cusp<'a> {
    pub a: &'a [f64],
    pub b: &'a [f64],
    pub weight: &'a [f64],
}

/// One piece of rho near a point: w ||x - c||.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Piece {
    centre: [f64; 2],
    weight: f64,
}

impl Piece {
    fn at(&self, x: [f64; 2]) -> f64 {
        self.weight * (x[0] - self.centre[0]).hypot(x[1] - self.centre[1])
    }
}

impl Cusp<'_> {
    /// rho(x) and the weight of the piece that attains it; rho as `PlanarFormation` forms it
    /// (the square root of the max of w^2 ||d||^2), to the bit.
    fn rho(&self, x: [f64; 2]) -> (f64, f64) {
        let (u, v) = (x[0], x[1]);
        let mut best = (0.0, 0.0);
        for i in 0..self.a.len() {
            let (a, b, w) = (self.a[i], self.b[i], self.weight[i]);
            let r2 = w * w * ((a - u) * (a - u) + (b - v) * (b - v));
            if r2 > best.0 {
                best = (r2, w);
            }
        }
        (best.0.sqrt(), best.1)
    }

    /// The pieces that can attain rho somewhere within `radius` of x: w_i ||y - c_i|| moves by at
    /// most w_i radius, so a piece more than (w_i + w_max) radius below rho(x) never does.
    fn pieces_near(&self, x: [f64; 2], radius: f64, rho: f64, w_max: f64) -> Vec<Piece> {
        (0..self.a.len())
            .filter_map(|i| {
                let piece = Piece {
                    centre: [self.a[i], self.b[i]],
                    weight: self.weight[i],
                };
                (piece.at(x) >= rho - (piece.weight + w_max) * radius).then_some(piece)
            })
            .collect()
    }
}

/// `cusp_newton` runs Nelder-Mead to this multiple of `x_tolerance` (a tenth of the formation:
/// its first simplex, a few evaluations) before its first model; the trust radius does the rest.
pub const CUSP_COARSENING: f64 = 1e9;

/// The first trust radius of `cusp_newton`, in multiples of `x_tolerance`.
pub const CUSP_FIRST_RADIUS: f64 = 1e9;

/// `cusp_newton` builds at most this many models.
pub const CUSP_ITERATIONS: usize = 12;

/// `cusp_newton` gives up (and restarts Nelder-Mead) where more pieces than this may be active.
pub const CUSP_MAX_PIECES: usize = 64;

/// A quadratic model of phi in (u, v, rho) about (x, rho0): value, gradient and Hessian (upper
/// triangle by rows: uu, uv, ur, vv, vr, rr).
#[derive(Clone, Copy, Debug)]
struct CuspModel {
    x: [f64; 2],
    rho: f64,
    value: f64,
    gradient: [f64; 3],
    hessian: [f64; 6],
}

impl CuspModel {
    /// The model at y, with rho(y) from the pieces (the cusp kept exact).
    fn at(&self, y: [f64; 2], pieces: &[Piece]) -> f64 {
        // One square root for the max, none per piece: this runs thousands of times per model.
        let r2 = pieces.iter().fold(0.0_f64, |m, p| {
            let (du, dv) = (y[0] - p.centre[0], y[1] - p.centre[1]);
            m.max(p.weight * p.weight * (du * du + dv * dv))
        });
        let r = r2.sqrt();
        let d = [y[0] - self.x[0], y[1] - self.x[1], r - self.rho];
        let [huu, huv, hur, hvv, hvr, hrr] = self.hessian;
        let quad = huu * d[0] * d[0]
            + hvv * d[1] * d[1]
            + hrr * d[2] * d[2]
            + 2.0 * (huv * d[0] * d[1] + hur * d[0] * d[2] + hvr * d[1] * d[2]);
        self.value
            + self
                .gradient
                .iter()
                .zip(&d)
                .map(|(g, d)| g * d)
                .sum::<f64>()
            + 0.5 * quad
    }
}

/// The quadratic model of phi about (x, rho0) from central differences with steps h in u and v and
/// `h_rho` in rho (12 evaluations besides `value` = phi(x, rho0)), or None if any is not finite.
fn cusp_model(
    f: &mut impl FnMut([f64; 2], Option<f64>) -> f64,
    x: [f64; 2],
    rho: f64,
    value: f64,
    steps: [f64; 3],
    evaluations: &mut usize,
) -> Option<CuspModel> {
    let mut at = |d: [f64; 3]| {
        *evaluations += 1;
        f([x[0] + d[0], x[1] + d[1]], Some(rho + d[2]))
    };
    let unit = |i: usize, s: f64| {
        std::array::from_fn::<f64, 3, _>(|j| if j == i { s * steps[i] } else { 0.0 })
    };
    let plus: [f64; 3] = std::array::from_fn(|i| at(unit(i, 1.0)));
    let minus: [f64; 3] = std::array::from_fn(|i| at(unit(i, -1.0)));
    let pair = |i: usize, j: usize, s: f64| {
        let (a, b) = (unit(i, s), unit(j, s));
        [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
    };
    let pairs = [(0, 1), (0, 2), (1, 2)];
    let both_plus: [f64; 3] = std::array::from_fn(|k| at(pair(pairs[k].0, pairs[k].1, 1.0)));
    let both_minus: [f64; 3] = std::array::from_fn(|k| at(pair(pairs[k].0, pairs[k].1, -1.0)));
    let all = plus
        .iter()
        .chain(&minus)
        .chain(&both_plus)
        .chain(&both_minus);
    if !value.is_finite() || !all.clone().all(|v| v.is_finite()) {
        return None;
    }
    let gradient = std::array::from_fn(|i| (plus[i] - minus[i]) / (2.0 * steps[i]));
    let diagonal: [f64; 3] =
        std::array::from_fn(|i| (plus[i] - 2.0 * value + minus[i]) / (steps[i] * steps[i]));
    let mixed: [f64; 3] = std::array::from_fn(|k| {
        let (i, j) = pairs[k];
        (both_plus[k] - plus[i] - plus[j] + 2.0 * value - minus[i] - minus[j] + both_minus[k])
            / (2.0 * steps[i] * steps[j])
    });
    Some(CuspModel {
        x,
        rho,
        value,
        gradient,
        hessian: [
            diagonal[0],
            mixed[0],
            mixed[1],
            diagonal[1],
            mixed[2],
            diagonal[2],
        ],
    })
}

/// Minimisation of J(x) = phi(x, rho(x)) across its cusp, the max over spacecraft of eq. 5 where
/// the limiting spacecraft changes (docs/errata.md, item 8: J's gradient jumps there). `f(x, None)`
/// is J, `f(x, Some(rho))` is phi: J with rho given, smooth in both.
///
/// Nelder-Mead first, to `CUSP_COARSENING` x_tolerance; then Newton steps on a model that keeps
/// the cusp exact: a quadratic model of phi in (x, rho) (central differences, 12 evaluations)
/// composed with the exact max over the pieces that can be active within a trust radius,
/// minimised over the disc of that radius (`model_minimum`: no evaluation of J). Where the
/// optimum is a kink (two pieces) or a vertex (three) this converges like Newton along it, as on
/// a smooth minimum. A step that does not lower J shrinks the radius; where the model cannot be
/// built (an infeasible stencil point, too many pieces) or the steps do not settle,
/// `nelder_mead_restarted` searches again from the best point with a first simplex of `step`.
pub fn cusp_newton(
    f: &mut impl FnMut([f64; 2], Option<f64>) -> f64,
    cusp: &Cusp,
    x0: [f64; 2],
    step: f64,
    x_tolerance: f64,
) -> Minimum {
    let coarse = nelder_mead_until(
        &mut |x| f(x, None),
        x0,
        step,
        CUSP_COARSENING * x_tolerance,
        400,
        true,
    );
    let mut evaluations = coarse.evaluations;
    let reached = match newton_across_cusp(f, cusp, &coarse, x_tolerance, &mut evaluations) {
        Ok(mut m) => {
            m.evaluations = evaluations;
            return m;
        }
        Err(reached) => reached,
    };
    // The whole search of before, from the best point so far with a first simplex of full size
    // (a small one could stall where a coarse start left it).
    let mut best = nelder_mead_restarted(&mut |x| f(x, None), reached.x, step, x_tolerance);
    evaluations += best.evaluations;
    if reached.value < best.value {
        best = reached;
    }
    best.evaluations = evaluations;
    best
}

/// The Newton iterations of `cusp_newton` from a coarse minimum; Err with the best point reached
/// where they cannot finish. Adds its evaluations to `evaluations` either way.
fn newton_across_cusp(
    f: &mut impl FnMut([f64; 2], Option<f64>) -> f64,
    cusp: &Cusp,
    start: &Minimum,
    x_tolerance: f64,
    evaluations: &mut usize,
) -> Result<Minimum, Minimum> {
    let slack = |v: f64| 8.0 * f64::EPSILON * v.abs();
    let w_max = cusp.weight.iter().fold(0.0_f64, |m, &w| m.max(w));
    let h = POLISH_STEP * x_tolerance;
    let confirm = POLISH_CONFIRM * x_tolerance;
    let (mut x, mut value) = (start.x, start.value);
    let mut radius = CUSP_FIRST_RADIUS * x_tolerance;
    let mut model = None;
    let mut last_move = f64::INFINITY;
    for _ in 0..CUSP_ITERATIONS {
        let (rho, w) = cusp.rho(x);
        // phi(x, rho(x)) is J(x) itself: the same rho to the bit, so `value` is the centre.
        let m = match model {
            Some(m) => m,
            None => match cusp_model(f, x, rho, value, [h, h, w * h], evaluations) {
                Some(m) => m,
                None => {
                    return Err(Minimum {
                        x,
                        value,
                        evaluations: *evaluations,
                    });
                }
            },
        };
        model = Some(m);
        let pieces = loop {
            let pieces = cusp.pieces_near(x, radius, rho, w_max);
            if pieces.len() <= CUSP_MAX_PIECES {
                break pieces;
            }
            // A dense formation: fewer pieces within a smaller disc.
            radius *= 0.25;
            if radius < confirm {
                return Err(Minimum {
                    x,
                    value,
                    evaluations: *evaluations,
                });
            }
        };
        let y = model_minimum(&m, &pieces, radius, x_tolerance);
        let moved = (y[0] - x[0]).hypot(y[1] - x[1]);
        if moved <= confirm {
            return Ok(Minimum {
                x,
                value,
                evaluations: *evaluations,
            });
        }
        let fy = f(y, None);
        *evaluations += 1;
        if fy.is_nan() || fy > value + slack(value) {
            // The model reached too far: the same model over a smaller disc.
            radius = 0.25 * moved;
            continue;
        }
        (x, value, model) = (y, fy, None);
        // Newton's steps shrink at least as fast as their ratio: where the next is predicted
        // below `confirm`, the point is the minimiser to J's resolution and needs no new model.
        if last_move.is_finite() && moved * moved <= confirm * last_move {
            return Ok(Minimum {
                x,
                value,
                evaluations: *evaluations,
            });
        }
        last_move = moved;
        radius = (4.0 * moved).min(CUSP_FIRST_RADIUS * x_tolerance);
    }
    Err(Minimum {
        x,
        value,
        evaluations: *evaluations,
    })
}

/// The minimiser of a cusp model over the disc of `radius` about its centre: restarted
/// Nelder-Mead on the model (cheap: a few pieces, no evaluation of J), then, where that ends on
/// a kink of two pieces, a one-dimensional Newton search along the kink (`along_kink`), which
/// Nelder-Mead approaches only slowly.
fn model_minimum(model: &CuspModel, pieces: &[Piece], radius: f64, x_tolerance: f64) -> [f64; 2] {
    let r2 = radius * radius;
    let inside = |y: [f64; 2]| (y[0] - model.x[0]).powi(2) + (y[1] - model.x[1]).powi(2) <= r2;
    let mut m = |y: [f64; 2]| {
        if inside(y) {
            model.at(y, pieces)
        } else {
            f64::INFINITY
        }
    };
    let found = restarted(&mut m, model.x, 0.5 * radius, x_tolerance);
    let mut y = if found.value <= model.value {
        found.x
    } else {
        model.x
    };
    if let Some(k) = along_kink(model, pieces, y, x_tolerance)
        && inside(k)
        && model.at(k, pieces) <= model.at(y, pieces)
    {
        y = k;
    }
    y
}

/// The model's minimiser along the kink where the two largest pieces at y are equal, by Newton
/// steps on the model as a function of the arc (central differences), each point projected
/// back onto the kink; None unless y lies on such a kink (within `KINK_GAP` of rho, the third
/// piece clear of it: a vertex needs no search).
fn along_kink(
    model: &CuspModel,
    pieces: &[Piece],
    y: [f64; 2],
    x_tolerance: f64,
) -> Option<[f64; 2]> {
    let mut order: Vec<(f64, usize)> = pieces
        .iter()
        .enumerate()
        .map(|(i, p)| (p.at(y), i))
        .collect();
    order.sort_by(|a, b| b.0.total_cmp(&a.0));
    let (rho, (p, q)) = (
        order.first()?.0,
        (pieces[order.first()?.1], pieces[order.get(1)?.1]),
    );
    let on_kink = rho - order[1].0 <= KINK_GAP * rho;
    if !on_kink || order.get(2).is_some_and(|r| rho - r.0 <= KINK_GAP * rho) {
        return None;
    }
    // g(y) = (w_p ||y - c_p||)^2 - (w_q ||y - c_q||)^2 vanishes on the kink; its gradient.
    let gradient = |y: [f64; 2]| -> ([f64; 2], f64) {
        let (dp, dq) = (
            [y[0] - p.centre[0], y[1] - p.centre[1]],
            [y[0] - q.centre[0], y[1] - q.centre[1]],
        );
        let (wp, wq) = (p.weight * p.weight, q.weight * q.weight);
        let g = wp * (dp[0] * dp[0] + dp[1] * dp[1]) - wq * (dq[0] * dq[0] + dq[1] * dq[1]);
        (
            [
                2.0 * (wp * dp[0] - wq * dq[0]),
                2.0 * (wp * dp[1] - wq * dq[1]),
            ],
            g,
        )
    };
    let project = |mut y: [f64; 2]| {
        for _ in 0..3 {
            let (n, g) = gradient(y);
            let n2 = n[0] * n[0] + n[1] * n[1];
            if n2 == 0.0 {
                break;
            }
            y = [y[0] - g * n[0] / n2, y[1] - g * n[1] / n2];
        }
        y
    };
    let mut y = project(y);
    let h = POLISH_STEP * x_tolerance;
    for _ in 0..KINK_STEPS {
        let (n, _) = gradient(y);
        let norm = n[0].hypot(n[1]);
        let t = [-n[1] / norm, n[0] / norm];
        let at = |s: f64| model.at(project([y[0] + s * t[0], y[1] + s * t[1]]), pieces);
        let (fm, f0, fp) = (at(-h), at(0.0), at(h));
        let curvature = (fp - 2.0 * f0 + fm) / (h * h);
        // Not convex along the kink (or NaN): leave the point to Nelder-Mead's answer.
        if curvature.is_nan() || curvature <= 0.0 {
            return None;
        }
        let s = -(fp - fm) / (2.0 * h) / curvature;
        y = project([y[0] + s * t[0], y[1] + s * t[1]]);
        if s.abs() <= x_tolerance {
            break;
        }
    }
    Some(y)
}

/// `along_kink` treats two pieces within this fraction of rho as equal.
const KINK_GAP: f64 = 1e-9;

/// The most Newton steps of `along_kink`.
const KINK_STEPS: usize = 8;

/// Nelder-Mead from x0, restarted from its own answer with a smaller simplex until a restart no
/// longer improves.
fn restarted(
    f: &mut impl FnMut([f64; 2]) -> f64,
    x0: [f64; 2],
    step: f64,
    x_tolerance: f64,
) -> Minimum {
    let mut best = nelder_mead(f, x0, step, x_tolerance, 400);
    let mut evaluations = best.evaluations;
    let mut restart_step = step * 0.1;
    for _ in 0..4 {
        let again = nelder_mead(f, best.x, restart_step, x_tolerance, 400);
        evaluations += again.evaluations;
        let improved = again.value < best.value;
        let better = improved && (best.value - again.value) > 1e-13 * best.value.abs();
        if improved {
            best = again;
        }
        if !better {
            break;
        }
        restart_step *= 0.5;
    }
    best.evaluations = evaluations;
    best
}

/// The box scanned by the global option, in plane coordinates: the formation's bounding box
/// grown by a quarter of its size on each side.
pub fn scan_box(a: &[f64], b: &[f64]) -> ([f64; 2], [f64; 2]) {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for (&x, &y) in a.iter().zip(b) {
        lo = [lo[0].min(x), lo[1].min(y)];
        hi = [hi[0].max(x), hi[1].max(y)];
    }
    let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-9);
    let margin = 0.25 * span;
    (
        [lo[0] - margin, lo[1] - margin],
        [hi[0] + margin, hi[1] + margin],
    )
}

/// Whether minimum `a` beats `b`. Values within a few ulps are a tie (J can have mirror minima,
/// as the ACC constellation at mu = 1e5): then the one nearer `start` wins, and between points
/// as near as each other the one with the smaller second, then first, coordinate, so the answer
/// does not depend on the order the candidates were searched in.
fn preferred(a: &Minimum, b: &Minimum, start: [f64; 2], x_tolerance: f64) -> bool {
    let tie = 64.0 * f64::EPSILON * a.value.abs().max(b.value.abs());
    if !(a.value.is_finite() && b.value.is_finite()) || (a.value - b.value).abs() > tie {
        return a.value < b.value;
    }
    let dist = |m: &Minimum| (m.x[0] - start[0]).hypot(m.x[1] - start[1]);
    let (da, db) = (dist(a), dist(b));
    if (da - db).abs() > 1e3 * x_tolerance {
        return da < db;
    }
    if (a.x[1] - b.x[1]).abs() > 1e3 * x_tolerance {
        return a.x[1] < b.x[1];
    }
    a.x[0] < b.x[0] - 1e3 * x_tolerance
}

/// Cells per side of the global scan.
pub const SCAN_CELLS: usize = 24;

/// Global minimisation: J at the centres of a `SCAN_CELLS`^2 grid over `scan_box`, then restarted
/// Nelder-Mead from the best local-minimum cells and from `start` (eq. 17); the best answer wins.
pub fn global_minimum(
    f: &mut impl FnMut([f64; 2]) -> f64,
    lo: [f64; 2],
    hi: [f64; 2],
    start: [f64; 2],
    x_tolerance: f64,
) -> Minimum {
    let n = SCAN_CELLS;
    let cell = [(hi[0] - lo[0]) / n as f64, (hi[1] - lo[1]) / n as f64];
    let centre = |i: usize, j: usize| {
        [
            lo[0] + (i as f64 + 0.5) * cell[0],
            lo[1] + (j as f64 + 0.5) * cell[1],
        ]
    };
    let mut grid = vec![f64::INFINITY; n * n];
    for j in 0..n {
        for i in 0..n {
            grid[j * n + i] = f(centre(i, j));
        }
    }
    let mut evaluations = n * n;
    let mut candidates: Vec<(f64, [f64; 2])> = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let v = grid[j * n + i];
            if !v.is_finite() {
                continue;
            }
            let mut is_local_min = true;
            for dj in -1i64..=1 {
                for di in -1i64..=1 {
                    let (ii, jj) = (i as i64 + di, j as i64 + dj);
                    if (di, dj) == (0, 0) || ii < 0 || jj < 0 || ii >= n as i64 || jj >= n as i64 {
                        continue;
                    }
                    if grid[jj as usize * n + ii as usize] < v {
                        is_local_min = false;
                    }
                }
            }
            if is_local_min {
                candidates.push((v, centre(i, j)));
            }
        }
    }
    candidates.sort_by(|x, y| x.0.total_cmp(&y.0));
    candidates.truncate(4);
    let step = cell[0].max(cell[1]);
    let mut best = nelder_mead_restarted(f, start, step, x_tolerance);
    evaluations += best.evaluations;
    for (_, x) in candidates {
        let m = nelder_mead_restarted(f, x, step, x_tolerance);
        evaluations += m.evaluations;
        if preferred(&m, &best, start, x_tolerance) {
            best = m;
        }
    }
    best.evaluations = evaluations;
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_minimum_of_a_quadratic() {
        let mut f = |x: [f64; 2]| (x[0] - 3.0).powi(2) + 10.0 * (x[1] + 1.0).powi(2) + 2.0;
        let m = nelder_mead_restarted(&mut f, [0.0, 0.0], 1.0, 1e-10);
        assert!(
            (m.x[0] - 3.0).abs() < 1e-8 && (m.x[1] + 1.0).abs() < 1e-8,
            "{m:?}"
        );
    }

    #[test]
    fn finds_the_minimum_of_a_cusp() {
        let mut f = |x: [f64; 2]| (x[0] - 1.0).abs().max(2.0 * (x[1] - 2.0).abs()) + 0.1 * x[0];
        let g = global_minimum(&mut f, [-5.0, -5.0], [5.0, 5.0], [0.0, 0.0], 1e-10);
        let mut grid_best = f64::INFINITY;
        for i in 0..=400 {
            for j in 0..=400 {
                grid_best = grid_best.min(f([-5.0 + i as f64 * 0.025, -5.0 + j as f64 * 0.025]));
            }
        }
        assert!(g.value <= grid_best + 1e-12, "{g:?} vs {grid_best}");
    }

    /// J(x) = rho(x)^2 + c ||x - q||^2 with rho the max of the pieces: phi is smooth, the max is
    /// the cusp.
    fn cusp_case(cusp: &Cusp, c: f64, q: [f64; 2]) -> impl FnMut([f64; 2], Option<f64>) -> f64 {
        let cusp = *cusp;
        move |x, rho| {
            let r = rho.unwrap_or_else(|| cusp.rho(x).0);
            r * r + c * ((x[0] - q[0]).powi(2) + (x[1] - q[1]).powi(2))
        }
    }

    #[test]
    fn cusp_newton_lands_on_a_vertex_and_on_a_kink() {
        // Three equal pieces at the corners of an equilateral triangle about 0: the minimum is
        // the vertex 0, where all three are equal, for a weak pull towards q.
        let s = 3f64.sqrt() / 2.0;
        let (a, b, w) = ([1.0, -0.5, -0.5], [0.0, s, -s], [2.0, 2.0, 2.0]);
        let vertex = Cusp {
            a: &a,
            b: &b,
            weight: &w,
        };
        // Two pieces at (+-1, 0): on the kink x = 0, J = 4 (1 + y^2) + c (y - 3)^2 + c x^2,
        // least at y = 3c / (4 + c) = 1 for c = 2.
        let (a2, b2, w2) = ([-1.0, 1.0], [0.0, 0.0], [2.0, 2.0]);
        let kink = Cusp {
            a: &a2,
            b: &b2,
            weight: &w2,
        };
        for (cusp, c, q, expected) in [
            (&vertex, 0.1, [0.3, 0.2], [0.0, 0.0]),
            (&kink, 2.0, [0.0, 3.0], [0.0, 1.0]),
        ] {
            let mut f = cusp_case(cusp, c, q);
            let m = cusp_newton(&mut f, cusp, [0.4, -0.3], 0.5, 1e-10);
            let error = (m.x[0] - expected[0]).hypot(m.x[1] - expected[1]);
            assert!(error < 1e-8, "{m:?} vs {expected:?}");
            // The plain restarted search on the same J: no better (to rounding), and it needs more
            // evaluations.
            let mut j = |x| f(x, None);
            let plain = nelder_mead_restarted(&mut j, [0.4, -0.3], 0.5, 1e-10);
            assert!(m.value <= plain.value * (1.0 + 1e-12), "{m:?} vs {plain:?}");
            assert!(m.evaluations < plain.evaluations, "{m:?} vs {plain:?}");
        }
    }

    #[test]
    fn cusp_newton_finds_a_smooth_minimum_inside_one_piece() {
        // One far piece dominates everywhere near q: J is smooth there, least at
        // x = c q / (w^2 + c) along the line to the piece's centre (here at the origin).
        let (a, b, w) = ([0.0], [0.0], [1.0]);
        let cusp = Cusp {
            a: &a,
            b: &b,
            weight: &w,
        };
        let mut f = cusp_case(&cusp, 3.0, [4.0, -2.0]);
        let m = cusp_newton(&mut f, &cusp, [1.0, 1.0], 1.0, 1e-10);
        let expected = [3.0, -1.5];
        assert!(
            (m.x[0] - expected[0]).hypot(m.x[1] - expected[1]) < 1e-8,
            "{m:?}"
        );
    }
}
