//! Adaptive Gauss-Kronrod (7-15) quadrature: the orbit planner's fuel is the integral of a
//! thrust norm with kinks (a component through zero) and no closed form.
//!
//! Written here rather than taken from a crate (docs/performance.md, "Plans in orbit"): the
//! integrands are closures that borrow the rotation, called thousands of times per plan;
//! `quad_gk` takes only `'static` integrands behind an `Arc`, and `quad-rs` one type per
//! integrand with its own runner's dependencies.

/// Kronrod nodes on [-1, 1] (the non-negative half; odd indices are the Gauss nodes).
const NODES: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];

/// Kronrod weights of [`NODES`].
const KRONROD: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_728,
];

/// Gauss weights of the odd nodes (and the centre).
const GAUSS: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// Subintervals at most per integral and component (a kink costs a few; a smooth integrand
/// needs one).
const MAX_INTERVALS: usize = 200;

/// One subinterval: its ends, and per component the Kronrod estimate and its error.
struct Part {
    lo: f64,
    hi: f64,
    values: Vec<f64>,
    errors: Vec<f64>,
}

/// The 15-point Kronrod estimates over [lo, hi] of the `n` components `f` writes, and their
/// differences from the 7-point Gauss ones.
fn kronrod<F: FnMut(f64, &mut [f64])>(f: &mut F, n: usize, lo: f64, hi: f64) -> Part {
    let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
    let mut at = vec![0.0; 2 * n];
    let (left, right) = at.split_at_mut(n);
    f(mid, left);
    let mut k: Vec<f64> = left.iter().map(|v| KRONROD[7] * v).collect();
    let mut g: Vec<f64> = left.iter().map(|v| GAUSS[3] * v).collect();
    for (j, &x) in NODES[..7].iter().enumerate() {
        f(mid - half * x, left);
        f(mid + half * x, right);
        for c in 0..n {
            let sum = left[c] + right[c];
            k[c] += KRONROD[j] * sum;
            if j % 2 == 1 {
                g[c] += GAUSS[j / 2] * sum;
            }
        }
    }
    let errors = k
        .iter()
        .zip(&g)
        .map(|(k, g)| (k - g).abs() * half)
        .collect();
    let values = k.iter().map(|k| k * half).collect();
    Part {
        lo,
        hi,
        values,
        errors,
    }
}

/// The integrals over [a, b] of the `n` components that `f(t, out)` writes into `out`, each to
/// `rel` of its absolute integral: the components share every node (what they have in common
/// at an instant is computed once), and the interval whose worst component is furthest from
/// its tolerance is bisected until every summed estimate is within it.
pub fn integrate_each<F: FnMut(f64, &mut [f64])>(
    mut f: F,
    n: usize,
    a: f64,
    b: f64,
    rel: f64,
) -> Vec<f64> {
    if b <= a {
        return vec![0.0; n];
    }
    let first = kronrod(&mut f, n, a, b);
    let (mut total, mut error) = (first.values.clone(), first.errors.clone());
    let mut parts = vec![first];
    let unsettled = |total: &[f64], error: &[f64]| (0..n).any(|c| error[c] > rel * total[c].abs());
    while unsettled(&total, &error) && parts.len() < MAX_INTERVALS * n {
        // Each part's worst error against its component's total (the tolerance's scale).
        let badness = |p: &Part| {
            (0..n)
                .map(|c| p.errors[c] / total[c].abs().max(f64::MIN_POSITIVE))
                .fold(0.0, f64::max)
        };
        let worst = (0..parts.len())
            .max_by(|&i, &j| badness(&parts[i]).total_cmp(&badness(&parts[j])))
            .expect("at least one part");
        let old = parts.swap_remove(worst);
        let mid = 0.5 * (old.lo + old.hi);
        let left = kronrod(&mut f, n, old.lo, mid);
        let right = kronrod(&mut f, n, mid, old.hi);
        for c in 0..n {
            total[c] += left.values[c] + right.values[c] - old.values[c];
            error[c] += left.errors[c] + right.errors[c] - old.errors[c];
        }
        parts.push(left);
        parts.push(right);
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One component's integral.
    fn integrate(mut f: impl FnMut(f64) -> f64, a: f64, b: f64, rel: f64) -> f64 {
        integrate_each(|t, out| out[0] = f(t), 1, a, b, rel)[0]
    }

    #[test]
    fn polynomials_to_degree_13_take_one_interval_and_kinks_converge() {
        // Gauss (7) is exact to degree 13 and Kronrod (15) to 22: a degree-13 polynomial has no
        // error estimate, so 15 evaluations settle it; degree 22 is exact once refined.
        let mut calls = 0;
        let v = integrate(
            |x| {
                calls += 1;
                x.powi(13)
            },
            0.0,
            1.0,
            1e-13,
        );
        assert!((v - 1.0 / 14.0).abs() < 1e-15, "{v}");
        assert_eq!(calls, 15);
        let v = integrate(|x: f64| x.powi(22), 0.0, 1.0, 1e-13);
        assert!((v - 1.0 / 23.0).abs() < 1e-15, "{v}");
        // |x - 1/3| on [0, 1]: 1/18 + 2/9 = 5/18.
        let v = integrate(|x: f64| (x - 1.0 / 3.0).abs(), 0.0, 1.0, 1e-12);
        assert!((v - 5.0 / 18.0).abs() < 1e-12, "{v}");
        let v = integrate(|x: f64| x.sin(), 0.0, std::f64::consts::PI, 1e-12);
        assert!((v - 2.0).abs() < 1e-12, "{v}");
    }

    #[test]
    fn components_share_their_nodes_and_each_meets_its_own_tolerance() {
        // A smooth component, a kinked one a million times smaller and a zero one: each to its
        // own relative tolerance, the kink's refinement not spoiling the smooth one.
        let v = integrate_each(
            |t, out| {
                out[0] = t.exp();
                out[1] = 1e-6 * (t - 1.0 / 3.0).abs();
                out[2] = 0.0;
            },
            3,
            0.0,
            1.0,
            1e-12,
        );
        assert!((v[0] - (1f64.exp() - 1.0)).abs() < 1e-14, "{}", v[0]);
        assert!((v[1] - 1e-6 * 5.0 / 18.0).abs() < 1e-18, "{}", v[1]);
        assert_eq!(v[2], 0.0);
        // One component gives what the scalar form gives, bit for bit.
        let one = integrate_each(|t, out| out[0] = (t - 0.3).abs().sqrt(), 1, 0.0, 1.0, 1e-10);
        assert_eq!(
            one[0],
            integrate(|t| (t - 0.3).abs().sqrt(), 0.0, 1.0, 1e-10)
        );
    }
}
