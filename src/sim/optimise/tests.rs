use super::cusp::{Cusp, cusp_newton};
use super::global::global_minimum;
use super::polish::{POLISH_COARSENING, nelder_mead_coarse, nelder_mead_restarted};

#[test]
fn finds_the_minimum_of_a_quadratic() {
    let mut f = |x: [f64; 2]| (x[0] - 3.0).powi(2) + 10.0 * (x[1] + 1.0).powi(2) + 2.0;
    let m = nelder_mead_restarted(&mut f, [0.0, 0.0], 1.0, 1e-10);
    assert!(
        (m.x[0] - 3.0).abs() < 1e-8 && (m.x[1] + 1.0).abs() < 1e-8,
        "{m:?}"
    );
}

/// A J whose variation near its minimum is below its own rounding (a large constant term): the
/// coarse simplex's point is kept after one stencil finds every value tied, instead of a
/// restarted search that no comparison of values can guide.
#[test]
fn keeps_the_coarse_point_where_j_ties_with_itself() {
    let q = [0.3, -0.2];
    let mut f = |x: [f64; 2]| 1e3 + 1e-9 * ((x[0] - q[0]).powi(2) + (x[1] - q[1]).powi(2));
    let m = nelder_mead_restarted(&mut f, [0.0, 0.0], 1.0, 1e-10);
    let coarse = nelder_mead_coarse(&mut f, [0.0, 0.0], 1.0, POLISH_COARSENING * 1e-10);
    assert_eq!(m.x, coarse.x);
    assert_eq!(m.evaluations, coarse.evaluations + 6, "{m:?} {coarse:?}");
    // Within J's resolution of the minimiser: 64 ulps of 1e3 over a curvature of 1e-9.
    assert!((m.x[0] - q[0]).hypot(m.x[1] - q[1]) < 0.1, "{m:?}");
    assert!(m.value - f(q) <= 64.0 * f64::EPSILON * 1e3, "{m:?}");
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
