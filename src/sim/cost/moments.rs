//! The f0-weighted moments of x_l over a range of spacecraft, from which the one-pass
//! evaluation forms every sum of J.

/// Moments 0..=9 of x_l: the 8 series terms of phi (t^2 .. t^9) that are exact for |t| <= 1/64.
pub(super) const MOMENTS: usize = 10;

/// Binomial coefficients C(n, j) for n, j < MOMENTS (moving moments to another centre).
const BINOMIAL: [[f64; MOMENTS]; MOMENTS] = {
    let mut t = [[0.0; MOMENTS]; MOMENTS];
    let mut n = 0;
    while n < MOMENTS {
        t[n][0] = 1.0;
        let mut j = 1;
        while j <= n {
            t[n][j] = t[n - 1][j - 1] + if j < n { t[n - 1][j] } else { 0.0 };
            j += 1;
        }
        n += 1;
    }
    t
};

/// What one pass over a range of spacecraft gives at a point, with s_l = gamma_l M_l,
/// x_l = q_l ||d_l|| = s_l ||d_l|| / f0_l and the moments of x weighted by f0 about the range's
/// own mean (so that they do not cancel). Every sum of `fuel_sums` follows from these once k is
/// known, without a second pass: the fuel used is u_l = k s_l ||d_l||, linear in k, and the
/// relative entropy's t_l = beta (xbar - x_l) (see `PlanarFormation::one_pass_sums`).
#[derive(Clone, Copy, Debug)]
pub(super) struct Moments {
    /// max_l (M_l / tau_l)^2 ||d_l||^2.
    pub(super) rho2: f64,
    /// P = sum s ||d||.
    pub(super) burn_sum: f64,
    /// sum (s ||d||)^2.
    pub(super) squares: f64,
    /// sum s ||d|| g (entropy) or sum s ||d|| (f0 - mean fuel) (pairwise).
    pub(super) linear: f64,
    /// sum f0 (x - xbar_range)^n for n = 0..MOMENTS (n = 0: sum f0; n = 1: 0 up to rounding).
    pub(super) central: [f64; MOMENTS],
    pub(super) x_min: f64,
    pub(super) x_max: f64,
}

impl Moments {
    /// The f0-weighted mean of x over the range: P / sum f0.
    pub(super) fn mean(&self) -> f64 {
        self.burn_sum / self.central[0]
    }

    /// The moments about `to` (a shift of the binomial expansion: (y + d)^n).
    pub(super) fn central_about(&self, to: f64) -> [f64; MOMENTS] {
        let d = self.mean() - to;
        let mut power = [1.0_f64; MOMENTS];
        for i in 1..MOMENTS {
            power[i] = power[i - 1] * d;
        }
        std::array::from_fn(|n| {
            (0..=n)
                .map(|j| BINOMIAL[n][j] * self.central[j] * power[n - j])
                .sum()
        })
    }

    /// The moments of two disjoint ranges together (Pebay's pairwise update, any order).
    pub(super) fn merge(self, other: Moments) -> Moments {
        if other.central[0] == 0.0 {
            return self;
        }
        if self.central[0] == 0.0 {
            return other;
        }
        let burn_sum = self.burn_sum + other.burn_sum;
        let mean = burn_sum / (self.central[0] + other.central[0]);
        let (a, b) = (self.central_about(mean), other.central_about(mean));
        Moments {
            rho2: self.rho2.max(other.rho2),
            burn_sum,
            squares: self.squares + other.squares,
            linear: self.linear + other.linear,
            central: std::array::from_fn(|n| a[n] + b[n]),
            x_min: self.x_min.min(other.x_min),
            x_max: self.x_max.max(other.x_max),
        }
    }

    pub(super) const EMPTY: Moments = Moments {
        rho2: 0.0,
        burn_sum: 0.0,
        squares: 0.0,
        linear: 0.0,
        central: [0.0; MOMENTS],
        x_min: f64::INFINITY,
        x_max: f64::NEG_INFINITY,
    };
}
