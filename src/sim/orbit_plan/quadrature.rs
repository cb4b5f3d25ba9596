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

/// Subintervals at most per integral (a kink costs a few; a smooth integrand needs one).
const MAX_INTERVALS: usize = 200;

/// The 15-point Kronrod estimate over [a, b] and its difference from the 7-point Gauss one.
fn kronrod<F: FnMut(f64) -> f64>(f: &mut F, a: f64, b: f64) -> (f64, f64) {
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    let centre = f(mid);
    let (mut k, mut g) = (KRONROD[7] * centre, GAUSS[3] * centre);
    for (j, &x) in NODES[..7].iter().enumerate() {
        let sum = f(mid - half * x) + f(mid + half * x);
        k += KRONROD[j] * sum;
        if j % 2 == 1 {
            g += GAUSS[j / 2] * sum;
        }
    }
    (k * half, (k - g).abs() * half)
}

/// The integral of `f` over [a, b], to `rel` of its absolute integral (bisecting the interval
/// of largest error estimate until the summed estimate is below the tolerance).
pub fn integrate<F: FnMut(f64) -> f64>(mut f: F, a: f64, b: f64, rel: f64) -> f64 {
    if b <= a {
        return 0.0;
    }
    let (value, error) = kronrod(&mut f, a, b);
    let mut parts = vec![(a, b, value, error)];
    let (mut total, mut error) = (value, error);
    while error > rel * total.abs() && parts.len() < MAX_INTERVALS {
        let worst = (0..parts.len())
            .max_by(|&i, &j| parts[i].3.total_cmp(&parts[j].3))
            .expect("at least one part");
        let (lo, hi, v, e) = parts.swap_remove(worst);
        let mid = 0.5 * (lo + hi);
        let left = kronrod(&mut f, lo, mid);
        let right = kronrod(&mut f, mid, hi);
        total += left.0 + right.0 - v;
        error += left.1 + right.1 - e;
        parts.push((lo, mid, left.0, left.1));
        parts.push((mid, hi, right.0, right.1));
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
