//! Minimising J over the plane: Nelder-Mead (JGCD, "Optimization Procedure"), which needs no
//! gradient and passes over the cusps at the boundaries of the regions D_j, plus a coarse scan for
//! the global option (J can have several minima).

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
}
