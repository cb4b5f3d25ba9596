//! phi(t) = (1 + t) ln(1 + t) - t, the term of the relative entropy, to a few ulps.

/// Taylor coefficients of phi(t) / t^2 = sum_n (-1)^n t^n / ((n + 1) (n + 2)).
pub(super) const PHI_SERIES: [f64; 16] = [
    1.0 / 2.0,
    -1.0 / 6.0,
    1.0 / 12.0,
    -1.0 / 20.0,
    1.0 / 30.0,
    -1.0 / 42.0,
    1.0 / 56.0,
    -1.0 / 72.0,
    1.0 / 90.0,
    -1.0 / 110.0,
    1.0 / 132.0,
    -1.0 / 156.0,
    1.0 / 182.0,
    -1.0 / 210.0,
    1.0 / 240.0,
    -1.0 / 272.0,
];

/// Below this |t| phi is summed from its series (16 terms: the remainder is below 2^-53 of
/// phi); above it, (1 + t) ln(1 + t) - t cancels by at most a factor 4 / |t| = 32.
pub(super) const PHI_SERIES_MAX: f64 = 0.125;

/// Below this |t| the first 8 terms of the series already reach full precision.
pub(super) const PHI_SHORT_SERIES_MAX: f64 = 1.0 / 64.0;

#[inline(always)]
pub(super) fn phi_series(t: f64, terms: usize) -> f64 {
    let mut s = PHI_SERIES[terms - 1];
    for &c in PHI_SERIES[..terms - 1].iter().rev() {
        s = s * t + c;
    }
    t * t * s
}

/// phi(t) = (1 + t) ln(1 + t) - t >= 0 for t >= -1 (phi(-1) = 1, the limit), to a few ulps of
/// itself: the relative entropy of the final fuel against the initial one is sum p0 phi(t).
/// Near 0 phi ~ t^2/2 and the closed form would lose the digits that pin the optimum down.
///
/// ```
/// use pivot::sim::cost::phi;
/// // An empty tank (t = -1) and a doubled one (t = 1, 2 ln 2 - 1).
/// assert_eq!(phi(-1.0), 1.0);
/// assert!((phi(1.0) - (2.0 * 2f64.ln() - 1.0)).abs() < 1e-15);
/// // JGCD Table 1's plan burns about 3e-4 of each 1 kg tank, where phi is t^2/2 - t^3/6 +
/// // t^4/12 - ... (the closed form would keep only the first few digits of it).
/// let t = -3.17235e-4;
/// let series = t * t / 2.0 - t * t * t / 6.0 + t * t * t * t / 12.0;
/// assert!((phi(t) / series - 1.0).abs() < 1e-10);
/// ```
#[inline]
pub fn phi(t: f64) -> f64 {
    let a = t.abs();
    if a <= PHI_SHORT_SERIES_MAX {
        phi_series(t, 8)
    } else if a <= PHI_SERIES_MAX {
        phi_series(t, 16)
    } else if t <= -1.0 {
        1.0
    } else {
        (1.0 + t) * t.ln_1p() - t
    }
}
