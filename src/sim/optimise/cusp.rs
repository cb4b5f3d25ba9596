//! Newton steps across J's cusp for long formations: a quadratic model of J's smooth part
//! composed with the exact max of eq. 5 (`cusp_newton`).

use super::polish::{POLISH_CONFIRM, POLISH_STEP, nelder_mead_restarted};
use super::simplex::{Minimum, nelder_mead_until, restarted};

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
    pub(super) fn rho(&self, x: [f64; 2]) -> (f64, f64) {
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
