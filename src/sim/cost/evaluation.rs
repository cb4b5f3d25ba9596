//! J at a point: the sums over spacecraft in one pass over memory, in two, or one spacecraft
//! after the other, and the parts of J they give.

use rayon::prelude::*;

use super::formation::PlanarFormation;
use super::fuel::{CostSpec, Limit, PulseHint, Totals, fuel_terms};
use super::moments::Moments;
use super::phi::{PHI_SHORT_SERIES_MAX, phi};
use super::terms::entropy_change;
use crate::sim::model::Cost;

/// Above this many spacecraft one evaluation of J is split across threads.
pub(super) const PARALLEL_MIN_SPACECRAFT: usize = 32_768;

/// From this many spacecraft on, J is summed in `LANES` lanes (vectorised);
/// below it, one spacecraft after the other.
const LANES_MIN_SPACECRAFT: usize = 1024;

/// Where the one-pass evaluation cannot give the sums and the two passes must.
pub(super) enum OnePass {
    Sums([f64; 5], Totals),
    Infeasible,
    /// A tank near empty at the end, or every tank empty.
    Fallback,
    /// The entropy's t_l are too large for the moment series: only the relative entropy needs
    /// a second pass, at this beta and xbar; the other sums are known.
    RelativeEntropy {
        sums: [f64; 5],
        totals: Totals,
        beta: f64,
        xbar: f64,
    },
}

/// The parts of J at one point: sum used^2 and the equalising term relative to its value before
/// the rotation (H - H0 for the entropy; the pairwise term itself, which needs no shift).
#[derive(Clone, Copy, Debug)]
pub(super) struct CostParts {
    pub(super) squares: f64,
    pub(super) equalising_change: f64,
}

impl PlanarFormation {
    /// rho(x)^2 = max_l (M_l / tau_l)^2 ||d_l||^2 (eq. 5) and P = sum_l gamma_l M_l ||d_l||.
    pub(super) fn limits(&self, uv: [f64; 2], range: std::ops::Range<usize>) -> (f64, f64) {
        let (u, v) = (uv[0], uv[1]);
        let (mut rho2, mut p) = (0.0_f64, 0.0_f64);
        let a = &self.a[range.clone()];
        let b = &self.b[range.clone()];
        let w = &self.weight[range.clone()];
        let s = &self.burn[range];
        for i in 0..a.len() {
            let d2 = (a[i] - u) * (a[i] - u) + (b[i] - v) * (b[i] - v);
            rho2 = rho2.max(w[i] * w[i] * d2);
            p += s[i] * d2.sqrt();
        }
        (rho2, p)
    }

    /// Sums over spacecraft of (used^2, used g, f0 phi(t), (f - mean)^2, f - mean) (see
    /// `fuel_terms`), or None if a tank would run dry (docs/errata.md, item 23).
    pub(super) fn fuel_sums(
        &self,
        uv: [f64; 2],
        k: f64,
        totals: Totals,
        range: std::ops::Range<usize>,
    ) -> Option<[f64; 5]> {
        let (u, v) = (uv[0], uv[1]);
        let a = &self.a[range.clone()];
        let b = &self.b[range.clone()];
        let s = &self.burn[range.clone()];
        let f0 = &self.fuel[range.clone()];
        let g = &self.entropy_slope[range];
        let mut sums = [0.0_f64; 5];
        let mut dry = false;
        for i in 0..a.len() {
            let d = ((a[i] - u) * (a[i] - u) + (b[i] - v) * (b[i] - v)).sqrt();
            let (terms, is_dry) =
                fuel_terms(k * s[i] * d, f0[i], g[i], self.fuel_mean, totals, phi);
            dry |= is_dry;
            for q in 0..5 {
                sums[q] += terms[q];
            }
        }
        (!dry).then_some(sums)
    }

    /// The sums of `fuel_sums` from one pass over memory (`Moments`), for a formation with no
    /// empty tank. With u_l = k s_l ||d_l||, U = k P, S = S0 - U and x_l = s_l ||d_l|| / f0_l:
    ///
    ///   sum u^2 = k^2 sum (s ||d||)^2,  sum u g = k sum s ||d|| g,
    ///   sum (f - m)^2 = sum (f0 - m)^2 - 2 k sum s ||d|| (f0 - m) + k^2 sum (s ||d||)^2,
    ///   t_l = (U f0_l - u_l S0) / (f0_l S) = beta (xbar - x_l), beta = k S0 / S, xbar = P / S0,
    ///   sum f0 phi(t) = sum_{n=2..9} beta^n M_n / ((n - 1) n), M_n = sum f0 (x - xbar)^n,
    ///
    /// the last exact to an ulp when every |t_l| <= 1/64 (phi's 8-term series, as in the two
    /// passes); beyond that the relative entropy takes a second pass. Near a dry tank
    /// (k max x >= 1 - 1e-12), where only the exact f0 - u < 0 decides, the two passes run.
    pub(super) fn one_pass_sums(
        &self,
        uv: [f64; 2],
        spec: &CostSpec,
        limit: Limit,
        hint: &mut PulseHint,
    ) -> OnePass {
        let entropy = spec.cost == Cost::Entropy;
        let moments = |r: std::ops::Range<usize>| {
            if entropy {
                self.range_moments::<true>(uv, r)
            } else {
                self.range_moments::<false>(uv, r)
            }
        };
        let m = self.map_ranges(moments, || Moments::EMPTY, Moments::merge);
        let p = m.burn_sum;
        let Some(k) = spec.model.scale_with_hint(limit.rho(m.rho2), p, hint) else {
            return OnePass::Infeasible;
        };
        let totals = self.totals(k, p);
        // Written so that a NaN falls back too.
        let clear_of_dry = k * m.x_max < 1.0 - 1e-12 && totals.final_ > 0.0;
        if !clear_of_dry {
            return OnePass::Fallback;
        }
        let mut sums = [0.0_f64; 5];
        sums[0] = k * k * m.squares;
        if !entropy {
            sums[3] = self.fuel_dev2_initial - 2.0 * k * m.linear + k * k * m.squares;
            sums[4] = self.fuel_dev_initial - k * p;
            return OnePass::Sums(sums, totals);
        }
        sums[1] = k * m.linear;
        let beta = k * totals.initial / totals.final_;
        let xbar = p / totals.initial;
        let t_max = beta * (m.x_max - xbar).max(xbar - m.x_min);
        let series_is_exact = t_max <= PHI_SHORT_SERIES_MAX;
        if !series_is_exact {
            return OnePass::RelativeEntropy {
                sums,
                totals,
                beta,
                xbar,
            };
        }
        let central = m.central_about(xbar);
        let mut power = beta * beta;
        for (i, c) in central.iter().enumerate().skip(2) {
            sums[2] += power * c / ((i - 1) * i) as f64;
            power *= beta;
        }
        OnePass::Sums(sums, totals)
    }

    /// `f` over the ranges of `ranges`, combined with `op`: on the calling thread when there
    /// is one range, across threads otherwise.
    fn map_ranges<T: Send>(
        &self,
        f: impl Fn(std::ops::Range<usize>) -> T + Sync + Send,
        identity: impl Fn() -> T + Sync + Send,
        op: impl Fn(T, T) -> T + Sync + Send,
    ) -> T {
        let ranges = self.ranges();
        if let [only] = ranges.as_slice() {
            return f(only.clone());
        }
        ranges.par_iter().map(|r| f(r.clone())).reduce(identity, op)
    }

    /// The split of 0..N across threads (one range below `PARALLEL_MIN_SPACECRAFT`).
    fn ranges(&self) -> Vec<std::ops::Range<usize>> {
        let n = self.len();
        if n < PARALLEL_MIN_SPACECRAFT {
            return std::iter::once(0..n).collect();
        }
        let chunk = n.div_ceil(rayon::current_num_threads() * 4).max(4096);
        (0..n)
            .step_by(chunk)
            .map(|s| s..(s + chunk).min(n))
            .collect()
    }

    /// U, S0 and S for a scale k and P = sum gamma M ||d||.
    pub(super) fn totals(&self, k: f64, burn_sum: f64) -> Totals {
        let used = k * burn_sum;
        Totals {
            used,
            initial: self.fuel_total,
            final_: self.fuel_total - used,
        }
    }

    /// The sums of `fuel_sums` in two passes over memory (rho and P first, then the rest at the
    /// scale k they give), vectorised and split across threads where long.
    fn two_pass_sums(
        &self,
        uv: [f64; 2],
        spec: &CostSpec,
        limit: Limit,
        hint: &mut PulseHint,
    ) -> Option<([f64; 5], Totals)> {
        let (rho2, p) = self.map_ranges(
            |r| self.limits_lanes(uv, r),
            || (0.0, 0.0),
            |x, y| (x.0.max(y.0), x.1 + y.1),
        );
        let k = spec.model.scale_with_hint(limit.rho(rho2), p, hint)?;
        let totals = self.totals(k, p);
        let sums = self.map_ranges(
            |r| self.fuel_sums_lanes(uv, k, totals, r),
            || Some([0.0; 5]),
            |x, y| {
                let (x, y) = (x?, y?);
                Some(std::array::from_fn(|i| x[i] + y[i]))
            },
        );
        sums.map(|s| (s, totals))
    }

    /// The parts of J at uv, or None where infeasible.
    fn parts(&self, uv: [f64; 2], spec: &CostSpec, hint: &mut PulseHint) -> Option<CostParts> {
        self.parts_by(uv, spec, Limit::Max, hint, true)
    }

    /// `parts`, with the one-pass evaluation allowed or not (benchmarks and tests compare).
    pub(super) fn parts_by(
        &self,
        uv: [f64; 2],
        spec: &CostSpec,
        limit: Limit,
        hint: &mut PulseHint,
        one_pass: bool,
    ) -> Option<CostParts> {
        let n = self.len();
        let sums = if n >= LANES_MIN_SPACECRAFT && one_pass && !self.any_empty_tank {
            match self.one_pass_sums(uv, spec, limit, hint) {
                OnePass::Sums(sums, totals) => Some((sums, totals)),
                OnePass::Infeasible => None,
                OnePass::Fallback => self.two_pass_sums(uv, spec, limit, hint),
                OnePass::RelativeEntropy {
                    mut sums,
                    totals,
                    beta,
                    xbar,
                } => {
                    sums[2] = self.map_ranges(
                        |r| self.relative_entropy(uv, beta, xbar, r),
                        || 0.0,
                        |x, y| x + y,
                    );
                    Some((sums, totals))
                }
            }
        } else if n >= LANES_MIN_SPACECRAFT {
            self.two_pass_sums(uv, spec, limit, hint)
        } else {
            let (rho2, p) = self.limits(uv, 0..n);
            let k = spec.model.scale_with_hint(limit.rho(rho2), p, hint)?;
            let totals = self.totals(k, p);
            self.fuel_sums(uv, k, totals, 0..n).map(|s| (s, totals))
        };
        let ([squares, used_slope, relative, dev2, dev], totals) = sums?;
        let equalising_change = match spec.cost {
            Cost::Entropy => entropy_change(totals, used_slope, relative, self.entropy_initial),
            Cost::Pairwise => 2.0 * n as f64 * dev2 - 2.0 * dev * dev,
        };
        Some(CostParts {
            squares,
            equalising_change,
        })
    }

    /// J at plane coordinates uv: eq. 2 (entropy) or eq. 2 with eq. 3 (pairwise), keeping the
    /// squares of the first term (docs/errata.md, item 7). +infinity where infeasible. This is the paper's
    /// value; the optimiser minimises `shifted_cost`, which differs from it by the constant
    /// mu H0 and is far better conditioned.
    pub fn cost(&self, uv: [f64; 2], spec: &CostSpec) -> f64 {
        match self.parts(uv, spec, &mut PulseHint::default()) {
            Some(p) => {
                let shift = match spec.cost {
                    Cost::Entropy => self.entropy_initial,
                    Cost::Pairwise => 0.0,
                };
                p.squares + spec.mu * (shift + p.equalising_change)
            }
            None => f64::INFINITY,
        }
    }

    /// J - mu H0 (entropy) or J (pairwise): `cost` less a constant of the rotation, so it has
    /// the same minimiser. Every term is proportional to the fuel used and is computed without
    /// cancelling the large constant H0 ~ -ln N: J's point-dependent part is resolved to the
    /// rounding of the fuel used, not to 1e-16 of ln N. +infinity where infeasible.
    pub fn shifted_cost(&self, uv: [f64; 2], spec: &CostSpec) -> f64 {
        self.shifted_cost_with_hint(uv, spec, &mut PulseHint::default())
    }

    /// `shifted_cost` with the pulse fraction warm-started from `hint` (see `PulseHint`).
    pub fn shifted_cost_with_hint(
        &self,
        uv: [f64; 2],
        spec: &CostSpec,
        hint: &mut PulseHint,
    ) -> f64 {
        match self.parts(uv, spec, hint) {
            Some(p) => p.squares + spec.mu * p.equalising_change,
            None => f64::INFINITY,
        }
    }

    /// `shifted_cost_with_hint` with eq. 5's rho = max_l (M_l / tau_l) ||d_l|| replaced by a given
    /// `rho`: J's smooth part phi(x, rho), so that J(x) = phi(x, rho(x)). The max over spacecraft
    /// is J's cusp; phi has none there, so a quadratic model of it in (x, rho) is accurate across
    /// the boundaries of the regions D_j (`optimise::cusp_newton`). +infinity where infeasible.
    pub fn shifted_cost_at_rho(
        &self,
        uv: [f64; 2],
        rho: f64,
        spec: &CostSpec,
        hint: &mut PulseHint,
    ) -> f64 {
        match self.parts_by(uv, spec, Limit::Given(rho), hint, true) {
            Some(p) => p.squares + spec.mu * p.equalising_change,
            None => f64::INFINITY,
        }
    }

    /// `shifted_cost` by the two passes over memory only, never the one-pass evaluation (which
    /// benchmarks and tests compare with it).
    #[doc(hidden)]
    pub fn shifted_cost_two_pass(&self, uv: [f64; 2], spec: &CostSpec) -> f64 {
        match self.parts_by(uv, spec, Limit::Max, &mut PulseHint::default(), false) {
            Some(p) => p.squares + spec.mu * p.equalising_change,
            None => f64::INFINITY,
        }
    }
}
