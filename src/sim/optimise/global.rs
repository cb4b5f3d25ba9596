//! The local search the planner runs, and the global option: a coarse scan of the plane, then
//! restarted Nelder-Mead from the best cells (J can have several minima).

use super::cusp::{Cusp, cusp_newton};
use super::polish::nelder_mead_restarted;
use super::simplex::{Minimum, ties};
use crate::sim::cost::{CostSpec, PlanarFormation, PulseHint};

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
    if !ties(a.value, b.value) {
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
    let centres = cell_centres(lo, hi);
    let grid: Vec<f64> = centres.iter().copied().map(&mut *f).collect();
    let starts = scan_starts(&grid, &centres, start);
    let step = cell_step(lo, hi);
    let minima = starts
        .iter()
        .map(|&x| nelder_mead_restarted(f, x, step, x_tolerance))
        .collect();
    best_of(minima, grid.len(), start, x_tolerance)
}

/// [`global_minimum`] of a J that is dear to evaluate (thrusters: each evaluation integrates
/// every spacecraft's allocated thrust): the scan's cells and the restarts on rayon's threads.
/// Each value is its own computation and the restarts are compared in the serial order, so the
/// answer is [`global_minimum`]'s, bit for bit.
pub fn global_minimum_parallel(
    f: &(impl Fn([f64; 2]) -> f64 + Sync),
    lo: [f64; 2],
    hi: [f64; 2],
    start: [f64; 2],
    x_tolerance: f64,
) -> Minimum {
    use rayon::prelude::*;
    let centres = cell_centres(lo, hi);
    let grid: Vec<f64> = centres.par_iter().map(|&x| f(x)).collect();
    let starts = scan_starts(&grid, &centres, start);
    let step = cell_step(lo, hi);
    let minima = starts
        .par_iter()
        .map(|&x| nelder_mead_restarted(&mut |p| f(p), x, step, x_tolerance))
        .collect();
    best_of(minima, grid.len(), start, x_tolerance)
}

/// The centres of the scan's cells, row after row (index j n + i).
fn cell_centres(lo: [f64; 2], hi: [f64; 2]) -> Vec<[f64; 2]> {
    let n = SCAN_CELLS;
    let cell = [(hi[0] - lo[0]) / n as f64, (hi[1] - lo[1]) / n as f64];
    (0..n * n)
        .map(|k| {
            let (i, j) = (k % n, k / n);
            [
                lo[0] + (i as f64 + 0.5) * cell[0],
                lo[1] + (j as f64 + 0.5) * cell[1],
            ]
        })
        .collect()
}

/// The first simplex's size of a restart: one cell.
fn cell_step(lo: [f64; 2], hi: [f64; 2]) -> f64 {
    let n = SCAN_CELLS as f64;
    ((hi[0] - lo[0]) / n).max((hi[1] - lo[1]) / n)
}

/// Where the restarts begin: `start`, then the four best cells that no neighbour beats (`grid`:
/// J at the cells' `centres`).
fn scan_starts(grid: &[f64], centres: &[[f64; 2]], start: [f64; 2]) -> Vec<[f64; 2]> {
    let n = SCAN_CELLS;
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
                candidates.push((v, centres[j * n + i]));
            }
        }
    }
    candidates.sort_by(|x, y| x.0.total_cmp(&y.0));
    candidates.truncate(4);
    std::iter::once(start)
        .chain(candidates.into_iter().map(|(_, x)| x))
        .collect()
}

/// The preferred of the restarts' `minima` (the first from `start`), with every evaluation
/// counted (`scanned`: the scan's).
fn best_of(minima: Vec<Minimum>, scanned: usize, start: [f64; 2], x_tolerance: f64) -> Minimum {
    let evaluations = scanned + minima.iter().map(|m| m.evaluations).sum::<usize>();
    let mut minima = minima.into_iter();
    let mut best = minima.next().expect("the restart from the start");
    for m in minima {
        if preferred(&m, &best, start, x_tolerance) {
            best = m;
        }
    }
    best.evaluations = evaluations;
    best
}
