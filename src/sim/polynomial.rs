//! Real roots of a polynomial in an interval: eigenvalues of the companion matrix, polished.

use nalgebra::DMatrix;

/// Real roots in [lo, hi] of sum_k coefficients[k] x^k (lowest degree first), sorted.
pub fn real_roots_in(coefficients: &[f64], lo: f64, hi: f64) -> Vec<f64> {
    let mut coeffs = coefficients.to_vec();
    while coeffs.len() > 1 && coeffs.last() == Some(&0.0) {
        coeffs.pop();
    }
    let degree = coeffs.len() - 1;
    if degree == 0 {
        return Vec::new();
    }
    let lead = coeffs[degree];
    let mut companion = DMatrix::<f64>::zeros(degree, degree);
    for i in 1..degree {
        companion[(i, i - 1)] = 1.0;
    }
    for i in 0..degree {
        companion[(i, degree - 1)] = -coeffs[i] / lead;
    }
    let eval = |x: f64| {
        let (mut p, mut dp) = (0.0, 0.0);
        for &c in coeffs.iter().rev() {
            dp = dp * x + p;
            p = p * x + c;
        }
        (p, dp)
    };
    let mut roots: Vec<f64> = companion
        .complex_eigenvalues()
        .iter()
        .filter(|z| z.im.abs() <= 1e-7 * (1.0 + z.re.abs()))
        .map(|z| {
            let mut x = z.re;
            for _ in 0..4 {
                let (p, dp) = eval(x);
                if dp == 0.0 {
                    break;
                }
                let next = x - p / dp;
                if !next.is_finite() || (next - x).abs() > 1e-3 * (1.0 + x.abs()) {
                    break;
                }
                x = next;
            }
            x
        })
        .filter(|x| *x >= lo && *x <= hi)
        .collect();
    roots.sort_by(f64::total_cmp);
    roots
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_roots_of_a_cubic() {
        // (x - 0.1)(x - 0.3)(x - 2) = x^3 - 2.4 x^2 + 0.83 x - 0.06
        let r = real_roots_in(&[-0.06, 0.83, -2.4, 1.0], 0.0, 1.0);
        assert_eq!(r.len(), 2);
        assert!((r[0] - 0.1).abs() < 1e-12 && (r[1] - 0.3).abs() < 1e-12);
    }
}
