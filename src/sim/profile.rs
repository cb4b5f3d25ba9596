//! The bang-off-bang rotation profile (JGCD eq. 7) and its pulse fraction c (eqs. 8 to 15).

use serde::Serialize;

use super::snapshot::Phase;

/// The four cases of the roots of Psi(c) in (0, 1/2] (JGCD, Figure 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum RootCase {
    /// No root: t_f is too short for the limiting spacecraft.
    None = 1,
    /// A double root: t_f = t_f,min.
    Double = 2,
    /// Two roots (the smaller is used); at t_f = t_f,4 the larger is exactly 1/2.
    Two = 3,
    /// One root: t_f > t_f,4, the thrust capability is not stressed.
    One = 4,
}

impl RootCase {
    pub fn number(self) -> u8 {
        self as u8
    }
    pub fn describe(self) -> &'static str {
        match self {
            RootCase::None => "no root (t_f too short)",
            RootCase::Double => "double root (t_f = t_f,min)",
            RootCase::Two => "two roots, the smaller taken",
            RootCase::One => "one root",
        }
    }
}

/// Relative tolerance on K = g(c*) within which the double root (case 2) is declared (the
/// thrusters' timing declares it with the same, on t_f^2 against t_f,min^2).
pub(crate) const DOUBLE_ROOT_TOLERANCE: f64 = 1e-12;

/// The left side of eq. 10 as a function of c, for one rotation angle phi-hat:
/// g(c) = phi^2 / (c^2 (1-c)^2) + phi^4 / (1-c)^4, and the constants of its minimum on (0, 1/2].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PulseEquation {
    pub angle: f64,
    /// c*: the minimiser of g on (0, 1/2], root of 2 (1 + phi^2) c^3 - 5 c^2 + 4 c - 1 (docs/errata.md, item 18).
    pub c_star: f64,
    /// g(c*): K at t_f = t_f,min.
    pub g_star: f64,
    /// g(1/2) = 16 phi^2 (1 + phi^2): K at t_f = t_f,4.
    pub g_half: f64,
}

/// Why no pulse fraction exists.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("t_f is shorter than t_f,min: Psi(c) has no root in (0, 1/2] (case 1)")]
pub struct TooShort;

impl PulseEquation {
    pub fn new(angle: f64) -> Self {
        let p2 = angle * angle;
        // The cubic is increasing on (0, 1/2] (its derivative is 2(1-c)(2-3c) + 6 phi^2 c^2 > 0),
        // -1 at 0 and phi^2/4 at 1/2: bisection is safe, Newton polishes.
        let cubic = |c: f64| ((2.0 * (1.0 + p2) * c - 5.0) * c + 4.0) * c - 1.0;
        let dcubic = |c: f64| (6.0 * (1.0 + p2) * c - 10.0) * c + 4.0;
        let (mut lo, mut hi) = (0.0_f64, 0.5_f64);
        let mut c = 0.25;
        for _ in 0..200 {
            let f = cubic(c);
            if f < 0.0 {
                lo = c;
            } else {
                hi = c;
            }
            let newton = c - f / dcubic(c);
            let next = if newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if (next - c).abs() <= 1e-17 + 1e-16 * c {
                c = next;
                break;
            }
            c = next;
        }
        let mut eq = PulseEquation {
            angle,
            c_star: c,
            g_star: 0.0,
            g_half: 16.0 * p2 * (1.0 + p2),
        };
        eq.g_star = eq.g(c);
        eq
    }

    /// g(c), the left side of eq. 10.
    pub fn g(&self, c: f64) -> f64 {
        let p2 = self.angle * self.angle;
        let m = 1.0 - c;
        p2 / (c * c * m * m) + p2 * p2 / (m * m * m * m)
    }

    /// h(c) = g(c)^(-1/2) = c (1-c)^2 / sqrt(phi^2 (1-c)^2 + phi^4 c^2) and dh/dc: increasing on
    /// (0, c*), nearly linear for small c, so Newton on it converges in a few steps.
    fn h_and_slope(&self, c: f64) -> (f64, f64) {
        let p2 = self.angle * self.angle;
        let m = 1.0 - c;
        let q = p2 * m * m + p2 * p2 * c * c;
        let sq = q.sqrt();
        let num = c * m * m;
        let dnum = m * m - 2.0 * c * m;
        let dq = -2.0 * p2 * m + 2.0 * p2 * p2 * c;
        (num / sq, dnum / sq - num * dq / (2.0 * q * sq))
    }

    /// The root case of eq. 12 for a given K = (tau_beta t_f^2 / (||d_beta|| M_beta))^2.
    pub fn root_case(&self, k: f64) -> RootCase {
        if k < self.g_star * (1.0 - DOUBLE_ROOT_TOLERANCE) {
            RootCase::None
        } else if k <= self.g_star * (1.0 + DOUBLE_ROOT_TOLERANCE) {
            RootCase::Double
        } else if k <= self.g_half * (1.0 + DOUBLE_ROOT_TOLERANCE) {
            RootCase::Two
        } else {
            RootCase::One
        }
    }

    /// The pulse fraction c: the smallest real root of Psi (eq. 12, corrected) in (0, 1/2], found as
    /// the root of g(c) = K on (0, c*] where g decreases, by safeguarded Newton on h = g^(-1/2).
    ///
    /// ```
    /// use pivot::sim::profile::{PulseEquation, RootCase};
    /// // JGCD Table 1, 90 degrees in t_f = 40000 s: the limiting SC3 (M = 50 kg, tau = 700 uN)
    /// // is 623.301 m from the best rotation point for mu = 100 (`pivot plan scenes/default.toml`).
    /// let eq = PulseEquation::new(std::f64::consts::FRAC_PI_2);
    /// let rho = 50.0 * 623.301 / 700e-6;
    /// let (c, case) = eq.pulse_fraction(PulseEquation::k(40000.0, rho)).unwrap();
    /// assert!((c - 0.045944661).abs() < 1e-7, "{c}");
    /// assert_eq!(case, RootCase::One);
    /// // Below t_f,min there is no root.
    /// assert!(eq.pulse_fraction(PulseEquation::k(19000.0, rho)).is_err());
    /// ```
    pub fn pulse_fraction(&self, k: f64) -> Result<(f64, RootCase), TooShort> {
        // g >= phi^2 / c^2, so c = phi / sqrt(K) lies left of the root.
        self.pulse_fraction_with(k, |target| self.angle * target)
    }

    /// `pulse_fraction` with Newton started at `guess` (the root for a nearby K) instead of
    /// phi / sqrt(K): the same bracket [0, c*], safeguard and stopping rule, so the root is the
    /// same to within a few ulps; only the number of steps changes.
    pub fn pulse_fraction_from(&self, k: f64, guess: f64) -> Result<(f64, RootCase), TooShort> {
        self.pulse_fraction_with(k, |target| {
            if guess > 0.0 && guess < self.c_star {
                guess
            } else {
                self.angle * target
            }
        })
    }

    #[inline(always)]
    fn pulse_fraction_with(
        &self,
        k: f64,
        start: impl FnOnce(f64) -> f64,
    ) -> Result<(f64, RootCase), TooShort> {
        let case = self.root_case(k);
        match case {
            RootCase::None => return Err(TooShort),
            RootCase::Double => return Ok((self.c_star, case)),
            _ => {}
        }
        let target = 1.0 / k.sqrt();
        let (mut lo, mut hi) = (0.0_f64, self.c_star);
        let mut c = start(target).min(self.c_star);
        for _ in 0..100 {
            let (h, dh) = self.h_and_slope(c);
            let f = h - target;
            if f == 0.0 {
                // c is the root; going on would bisect away from it (hi = c rejects Newton's c).
                break;
            }
            if f < 0.0 {
                lo = c;
            } else {
                hi = c;
            }
            let newton = if dh > 0.0 { c - f / dh } else { f64::NAN };
            let next = if newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if (next - c).abs() <= 4.0 * f64::EPSILON * c {
                c = next;
                break;
            }
            c = next;
        }
        Ok((c, case))
    }

    /// t_f,min = [rho^2 g(c*)]^(1/4) with rho = M_beta ||d_beta|| / tau_beta (docs/errata.md,
    /// item 18).
    ///
    /// ```
    /// use pivot::sim::profile::{PulseEquation, tf_min_by_recursion};
    /// // JGCD Table 1, 90 degrees, the limiting SC3 (M = 50 kg, tau = 700 uN) 623.301 m from the
    /// // rotation point: t_f,min = 19991.317 s, as the recursion of eqs. 14-15 finds it; t_f,4 is
    /// // where that recursion starts.
    /// let angle = std::f64::consts::FRAC_PI_2;
    /// let eq = PulseEquation::new(angle);
    /// let rho = 50.0 * 623.301 / 700e-6;
    /// assert!((eq.tf_min(rho) - 19991.317).abs() < 0.01, "{}", eq.tf_min(rho));
    /// assert!((tf_min_by_recursion(angle, rho).0 / eq.tf_min(rho) - 1.0).abs() < 1e-9);
    /// assert!((eq.tf4(rho) - 22823.162).abs() < 0.01, "{}", eq.tf4(rho));
    /// ```
    pub fn tf_min(&self, rho: f64) -> f64 {
        (rho * rho * self.g_star).sqrt().sqrt()
    }

    /// t_f,4 = 2 sqrt(rho phi sqrt(1 + phi^2)) (JGCD, corrected as in docs/errata.md, item 6): one
    /// root is 1/2.
    pub fn tf4(&self, rho: f64) -> f64 {
        2.0 * (rho * self.angle * (1.0 + self.angle * self.angle).sqrt()).sqrt()
    }

    /// K of eq. 12 for t_f and rho = M_beta ||d_beta|| / tau_beta.
    pub fn k(duration: f64, rho: f64) -> f64 {
        let r = duration * duration / rho;
        r * r
    }
}

/// t_f,min by the paper's recursion of eqs. 14 and 15, from t_f = t_f,4. Returns the value and the
/// number of recursions. Kept as a cross-check of the closed form.
pub fn tf_min_by_recursion(angle: f64, rho: f64) -> (f64, usize) {
    let eq = PulseEquation::new(angle);
    let p2 = angle * angle;
    let p4 = p2 * p2;
    let mut tf = eq.tf4(rho);
    let mut c0 = eq.c_star;
    for iteration in 1..=200 {
        let k = PulseEquation::k(tf, rho);
        // Eq. 14 = Psi - dPsi/dc.
        let coefficients = [
            -3.0 * p2 / k,
            2.0 * (p4 + 2.0 * p2 - k) / k,
            -(p4 + p2 - 13.0 * k) / k,
            -28.0,
            26.0,
            -10.0,
            1.0,
        ];
        let mut roots = [0.0; 8];
        let count = real_roots_of_sextic(&coefficients, 0.0, 0.5, &mut roots);
        // The root nearest the last estimate: the recursion follows one branch.
        if let Some(&c) = roots[..count]
            .iter()
            .min_by(|a, b| (*a - c0).abs().total_cmp(&(*b - c0).abs()))
        {
            c0 = c;
        } else {
            break;
        }
        // Eq. 15.
        let next = (rho * rho * eq.g(c0)).sqrt().sqrt();
        if (next - tf).abs() <= 1e-14 * tf {
            return (next, iteration);
        }
        tf = next;
    }
    (tf, 200)
}

/// p(x) = sum_k coefficients[k] x^k and p'(x), by Horner.
fn horner(coefficients: &[f64], x: f64) -> (f64, f64) {
    let (mut p, mut dp) = (0.0, 0.0);
    for &c in coefficients.iter().rev() {
        dp = dp * x + p;
        p = p * x + c;
    }
    (p, dp)
}

/// The real roots in [lo, hi] of a polynomial of degree at most 7 (lowest degree first), sorted,
/// written to `out`; returns how many. The roots of p' split [lo, hi] into pieces where p is
/// monotone, so each piece holds at most one root, found by safeguarded Newton to full precision.
/// Allocation-free (eq. 14 is solved on every step of the recursion); the same roots as
/// `polynomial::real_roots_in` except where that one reads a pair of nearly real complex roots
/// (a double root touching zero) as real.
fn real_roots_of_sextic(coefficients: &[f64], lo: f64, hi: f64, out: &mut [f64; 8]) -> usize {
    let mut degree = coefficients.len().min(8) - 1;
    while degree > 0 && coefficients[degree] == 0.0 {
        degree -= 1;
    }
    let p = &coefficients[..=degree];
    match degree {
        0 => return 0,
        1 => {
            let x = -p[0] / p[1];
            if x >= lo && x <= hi {
                out[0] = x;
                return 1;
            }
            return 0;
        }
        _ => {}
    }
    let mut derivative = [0.0; 8];
    for k in 1..=degree {
        derivative[k - 1] = k as f64 * p[k];
    }
    let mut critical = [0.0; 8];
    let n_critical = real_roots_of_sextic(&derivative[..degree], lo, hi, &mut critical);
    let mut count = 0;
    let mut a = lo;
    let mut pa = horner(p, a).0;
    if pa == 0.0 {
        out[0] = a;
        count = 1;
    }
    for &b in critical[..n_critical].iter().chain(std::iter::once(&hi)) {
        let pb = horner(p, b).0;
        if pb == 0.0 {
            if count == 0 || out[count - 1] != b {
                out[count] = b;
                count += 1;
            }
        } else if pa != 0.0 && (pa < 0.0) != (pb < 0.0) {
            out[count] = monotone_root(p, a, b, pa < 0.0);
            count += 1;
        }
        a = b;
        pa = pb;
    }
    count
}

/// The root of p in (a, b) where p is monotone and changes sign (negative at a if `rising`).
fn monotone_root(p: &[f64], a: f64, b: f64, rising: bool) -> f64 {
    let (mut lo, mut hi) = (a, b);
    let mut x = 0.5 * (a + b);
    for _ in 0..200 {
        let (v, dv) = horner(p, x);
        if v == 0.0 {
            return x;
        }
        if (v < 0.0) == rising {
            lo = x;
        } else {
            hi = x;
        }
        let newton = if dv != 0.0 { x - v / dv } else { f64::NAN };
        let next = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - x).abs() <= 2.0 * f64::EPSILON * x.abs() || next == lo || next == hi {
            return next;
        }
        x = next;
    }
    x
}

/// A planned bang-off-bang rotation phi(t) (JGCD eq. 7; ACC eq. 6 with theta and A).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Profile {
    /// phi-hat (rad).
    pub angle: f64,
    /// t_f (s).
    pub duration: f64,
    /// t_w (s), eq. 11.
    pub pulse_width: f64,
    /// alpha (rad/s^2), eq. 9.
    pub angular_acceleration: f64,
}

impl Profile {
    /// From t_f and t_w; alpha from eq. 9: alpha = phi / (t_w (t_f - t_w)).
    pub fn new(angle: f64, duration: f64, pulse_width: f64) -> Self {
        Profile {
            angle,
            duration,
            pulse_width,
            angular_acceleration: angle / (pulse_width * (duration - pulse_width)),
        }
    }

    /// c = t_w / t_f (eq. 11).
    pub fn pulse_fraction(&self) -> f64 {
        self.pulse_width / self.duration
    }

    /// Time clamped to the rotation.
    fn clamp(&self, t: f64) -> f64 {
        t.clamp(0.0, self.duration)
    }

    pub fn phase(&self, t: f64) -> Phase {
        if t >= self.duration {
            Phase::Done
        } else if t < self.pulse_width {
            Phase::SpinUp
        } else if t < self.duration - self.pulse_width {
            Phase::Coast
        } else {
            Phase::SpinDown
        }
    }

    /// phi(t) (eq. 7).
    pub fn angle_at(&self, t: f64) -> f64 {
        let (a, tw, tf) = (self.angular_acceleration, self.pulse_width, self.duration);
        let t = self.clamp(t);
        if t <= tw {
            0.5 * a * t * t
        } else if t <= tf - tw {
            a * (tw * t - 0.5 * tw * tw)
        } else {
            let s = tf - t;
            a * (tw * (tf - tw) - 0.5 * s * s)
        }
    }

    /// d phi / dt (eq. 7).
    pub fn rate_at(&self, t: f64) -> f64 {
        let (a, tw, tf) = (self.angular_acceleration, self.pulse_width, self.duration);
        let t = self.clamp(t);
        if t <= tw {
            a * t
        } else if t <= tf - tw {
            a * tw
        } else {
            a * (tf - t)
        }
    }

    /// d^2 phi / dt^2 (eq. 7); zero outside the maneuver.
    pub fn acceleration_at(&self, t: f64) -> f64 {
        if !(0.0..self.duration).contains(&t) {
            0.0
        } else if t < self.pulse_width {
            self.angular_acceleration
        } else if t < self.duration - self.pulse_width {
            0.0
        } else {
            -self.angular_acceleration
        }
    }

    /// The integral of |phi''| + phi'^2 from 0 to t: the 1-norm fuel of eq. 16 per unit gamma M ||d||.
    pub fn jgcd_fuel_integral(&self, t: f64) -> f64 {
        let (a, tw, tf) = (self.angular_acceleration, self.pulse_width, self.duration);
        let up = |s: f64| a * s + a * a * s * s * s / 3.0;
        let t = self.clamp(t);
        if t <= tw {
            up(t)
        } else if t <= tf - tw {
            up(tw) + a * a * tw * tw * (t - tw)
        } else {
            let total = up(tw) * 2.0 + a * a * tw * tw * (tf - 2.0 * tw);
            total - up(tf - t)
        }
    }

    /// Eq. 16 (corrected) per unit gamma M ||d||: alpha (2 t_w + alpha t_w^2 t_f - 4/3 alpha t_w^3),
    /// in the form of the proof of Theorem 1: (2 phi (1-c) + phi^2 (1 - 4c/3)) / (t_f (1-c)^2).
    pub fn jgcd_fuel_per_unit(&self) -> f64 {
        let c = self.pulse_fraction();
        let m = 1.0 - c;
        (2.0 * self.angle * m + self.angle * self.angle * (1.0 - 4.0 * c / 3.0))
            / (self.duration * m * m)
    }

    /// Time spent thrusting up to t (the two pulses): ACC eq. 8 burns gamma alpha_i per second of it.
    pub fn pulse_time(&self, t: f64) -> f64 {
        let (tw, tf) = (self.pulse_width, self.duration);
        let t = self.clamp(t);
        t.min(tw) + (t - (tf - tw)).max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_warm_started_pulse_fraction_is_the_same_root() {
        let mut state = 0x9e3779b97f4a7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut worst = 0u64;
        for _ in 0..20_000 {
            let eq = PulseEquation::new(0.05 + 6.2 * next());
            let k = eq.g_star * 10f64.powf(6.0 * next()) * (1.0 + 1e-9);
            let (cold, case) = eq.pulse_fraction(k).unwrap();
            // Guesses near the root (the optimiser's case), far from it, and outside (0, c*).
            let near = cold * (1.0 + 1e-3 * (next() - 0.5));
            for guess in [near, cold, eq.c_star * next(), 0.0, 2.0] {
                let (warm, warm_case) = eq.pulse_fraction_from(k, guess).unwrap();
                assert_eq!(case, warm_case);
                let ulps = (warm.to_bits() as i64 - cold.to_bits() as i64).unsigned_abs();
                if k > 1.2 * eq.g_star {
                    worst = worst.max(ulps);
                } else {
                    // Near the double root h' -> 0 and the root itself is ill-conditioned.
                    assert!((warm - cold).abs() <= 1e-13 * cold, "{warm} vs {cold}");
                }
            }
        }
        assert!(worst <= 8, "{worst} ulps");
    }
}
