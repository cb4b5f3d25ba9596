//! Nelder-Mead in two dimensions (JGCD, "Optimization Procedure"): no gradient, so it passes
//! over the cusps of J at the boundaries of the regions D_j.

/// The result of a minimisation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Minimum {
    pub x: [f64; 2],
    pub value: f64,
    /// Evaluations of the objective.
    pub evaluations: usize,
}

/// Values of J this many ulps apart (of the larger) are a tie: J's own rounding, summed over
/// its terms, reaches a few ulps.
const TIE_ULPS: f64 = 64.0;

/// Whether `a` and `b` tie to J's rounding ([`TIE_ULPS`]); never for a value that is not finite.
pub(super) fn ties(a: f64, b: f64) -> bool {
    a.is_finite()
        && b.is_finite()
        && (a - b).abs() <= TIE_ULPS * f64::EPSILON * a.abs().max(b.abs())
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
pub(super) fn nelder_mead_until(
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

/// Nelder-Mead from x0, restarted from its own answer with a smaller simplex until a restart no
/// longer improves.
pub(super) fn restarted(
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
