//! The loops over a long formation in `LANES` lanes, compiled for the widest vector unit the
//! CPU has (`simd_dispatch`).

use super::formation::PlanarFormation;
use super::fuel::{Totals, fuel_terms};
use super::moments::{MOMENTS, Moments};
use super::phi::{PHI_SERIES, PHI_SHORT_SERIES_MAX, phi, phi_series};

/// Lanes of the vectorised loops over a long formation.
const LANES: usize = 8;

/// Spacecraft per block of the one-pass evaluation: a block's x_l stay in L1 between its two
/// loops, so memory is read once.
const BLOCK: usize = 512;

/// Defines a method `$name` that runs the `#[inline(always)]` method `$body` compiled for
/// AVX-512 (F, DQ) or AVX2 where the CPU has them (detected at run time), and for the baseline
/// otherwise: the same operations in wider lanes, no FMA, so every result is rounded as in the
/// SSE2 build. (A closure inside `$body` would not inherit the features: write plain loops.)
macro_rules! simd_dispatch {
    ($vis:vis fn $name:ident $(<const $c:ident: $ct:ty>)? ($($arg:ident: $ty:ty),* $(,)?) -> $ret:ty => $body:ident) => {
        $vis fn $name $(<const $c: $ct>)? (&self, $($arg: $ty),*) -> $ret {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f,avx512dq")]
                fn avx512 $(<const $c: $ct>)? (f: &PlanarFormation, $($arg: $ty),*) -> $ret {
                    f.$body $(::<$c>)? ($($arg),*)
                }
                #[target_feature(enable = "avx2")]
                fn avx2 $(<const $c: $ct>)? (f: &PlanarFormation, $($arg: $ty),*) -> $ret {
                    f.$body $(::<$c>)? ($($arg),*)
                }
                if std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512dq")
                {
                    // SAFETY: the CPU has AVX-512 F and DQ, checked just above.
                    return unsafe { avx512 $(::<$c>)? (self, $($arg),*) };
                }
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU has AVX2, checked just above.
                    return unsafe { avx2 $(::<$c>)? (self, $($arg),*) };
                }
            }
            self.$body $(::<$c>)? ($($arg),*)
        }
    };
}

impl PlanarFormation {
    /// `limits` for a long range, in `LANES` independent lanes so that it vectorises (the max is
    /// exact in any order; the sum P is reassociated, as the parallel split already does).
    #[inline(always)]
    fn limits_lanes_body(&self, uv: [f64; 2], range: std::ops::Range<usize>) -> (f64, f64) {
        let (u, v) = (uv[0], uv[1]);
        let a = &self.a[range.clone()];
        let b = &self.b[range.clone()];
        let w = &self.weight[range.clone()];
        let s = &self.burn[range];
        let whole = a.len() / LANES * LANES;
        let (mut rho2, mut p) = ([0.0_f64; LANES], [0.0_f64; LANES]);
        for j in (0..whole).step_by(LANES) {
            let (a, b, w, s) = (
                &a[j..j + LANES],
                &b[j..j + LANES],
                &w[j..j + LANES],
                &s[j..j + LANES],
            );
            for l in 0..LANES {
                let d2 = (a[l] - u) * (a[l] - u) + (b[l] - v) * (b[l] - v);
                let r = w[l] * w[l] * d2;
                rho2[l] = if r > rho2[l] { r } else { rho2[l] };
                p[l] += s[l] * d2.sqrt();
            }
        }
        let mut rho2 = rho2.iter().fold(0.0_f64, |x, &y| x.max(y));
        let mut p = p.iter().sum::<f64>();
        for i in whole..a.len() {
            let d2 = (a[i] - u) * (a[i] - u) + (b[i] - v) * (b[i] - v);
            rho2 = rho2.max(w[i] * w[i] * d2);
            p += s[i] * d2.sqrt();
        }
        (rho2, p)
    }

    /// `fuel_sums` for a long range, in `LANES` lanes so that it vectorises (phi from its series;
    /// the logarithm only in the rare chunk that needs the closed form).
    #[inline(always)]
    fn fuel_sums_lanes_body(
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
        let mean = self.fuel_mean;
        let whole = a.len() / LANES * LANES;
        let mut lanes = [[0.0_f64; LANES]; 5];
        let mut dry = [false; LANES];
        let (used_total, initial, final_) = (totals.used, totals.initial, totals.final_);
        for j in (0..whole).step_by(LANES) {
            let (a, b, s, f0, g) = (
                &a[j..j + LANES],
                &b[j..j + LANES],
                &s[j..j + LANES],
                &f0[j..j + LANES],
                &g[j..j + LANES],
            );
            // The operations of `fuel_terms`, fused in one loop over the lanes (the shape the
            // vectoriser handles, with few live registers). phi comes from its first 8 series
            // terms at t clamped to +-1/64, exact there; a chunk where some lane has a larger
            // |t| (rare: a usage that differs from the mean by more than 1/64 of the fuel left)
            // is corrected afterwards with the exact `phi`.
            let mut long = false;
            for l in 0..LANES {
                let d = ((a[l] - u) * (a[l] - u) + (b[l] - v) * (b[l] - v)).sqrt();
                let used = k * s[l] * d;
                let t = (used_total * f0[l] - used * initial) / (f0[l] * final_);
                long |= t.abs() > PHI_SHORT_SERIES_MAX;
                let tc = t.clamp(-PHI_SHORT_SERIES_MAX, PHI_SHORT_SERIES_MAX);
                let mut p = PHI_SERIES[7];
                p = p * tc + PHI_SERIES[6];
                p = p * tc + PHI_SERIES[5];
                p = p * tc + PHI_SERIES[4];
                p = p * tc + PHI_SERIES[3];
                p = p * tc + PHI_SERIES[2];
                p = p * tc + PHI_SERIES[1];
                p = p * tc + PHI_SERIES[0];
                let phi = tc * tc * p;
                let f = f0[l] - used;
                dry[l] |= f < 0.0;
                lanes[0][l] += used * used;
                lanes[1][l] += used * g[l];
                lanes[2][l] += if f0[l] > 0.0 { f0[l] * phi } else { 0.0 };
                let dev = f - mean;
                lanes[3][l] += dev * dev;
                lanes[4][l] += dev;
            }
            if long {
                for l in 0..LANES {
                    let d = ((a[l] - u) * (a[l] - u) + (b[l] - v) * (b[l] - v)).sqrt();
                    let used = k * s[l] * d;
                    let t = (used_total * f0[l] - used * initial) / (f0[l] * final_);
                    if f0[l] > 0.0 && t.abs() > PHI_SHORT_SERIES_MAX {
                        let tc = t.clamp(-PHI_SHORT_SERIES_MAX, PHI_SHORT_SERIES_MAX);
                        lanes[2][l] += f0[l] * phi(t) - f0[l] * phi_series(tc, 8);
                    }
                }
            }
        }
        let mut sums: [f64; 5] = std::array::from_fn(|q| lanes[q].iter().sum::<f64>());
        let mut dry = dry.iter().any(|&d| d);
        for i in whole..a.len() {
            let d = ((a[i] - u) * (a[i] - u) + (b[i] - v) * (b[i] - v)).sqrt();
            let (terms, is_dry) = fuel_terms(k * s[i] * d, f0[i], g[i], mean, totals, phi);
            dry |= is_dry;
            for q in 0..5 {
                sums[q] += terms[q];
            }
        }
        (!dry).then_some(sums)
    }

    simd_dispatch! {
        pub(super) fn limits_lanes(uv: [f64; 2], range: std::ops::Range<usize>) -> (f64, f64) => limits_lanes_body
    }

    simd_dispatch! {
        pub(super) fn fuel_sums_lanes(
            uv: [f64; 2],
            k: f64,
            totals: Totals,
            range: std::ops::Range<usize>,
        ) -> Option<[f64; 5]> => fuel_sums_lanes_body
    }

    /// One block (at most `BLOCK` spacecraft) of the one-pass evaluation, in `LANES` lanes: a
    /// first loop for the distances and the sums linear in k, a second over the block's x_l
    /// (still in L1) for their central moments (entropy only).
    #[inline(always)]
    fn block_moments<const ENTROPY: bool>(
        &self,
        uv: [f64; 2],
        range: std::ops::Range<usize>,
    ) -> Moments {
        let (u, v) = (uv[0], uv[1]);
        let a = &self.a[range.clone()];
        let b = &self.b[range.clone()];
        let w = &self.weight[range.clone()];
        let q = &self.burn_per_fuel[range.clone()];
        let f0 = &self.fuel[range.clone()];
        let g = &self.entropy_slope[range];
        let n = a.len();
        debug_assert!(n <= BLOCK);
        let mean_fuel = self.fuel_mean;
        let mut xs = [0.0_f64; BLOCK];
        let whole = n / LANES * LANES;
        let (mut rho2, mut p, mut sq) = ([0.0_f64; LANES], [0.0_f64; LANES], [0.0_f64; LANES]);
        let (mut lin, mut wsum) = ([0.0_f64; LANES], [0.0_f64; LANES]);
        let (mut x_min, mut x_max) = ([f64::INFINITY; LANES], [f64::NEG_INFINITY; LANES]);
        for j in (0..whole).step_by(LANES) {
            let (a, b, w, q, f0, g) = (
                &a[j..j + LANES],
                &b[j..j + LANES],
                &w[j..j + LANES],
                &q[j..j + LANES],
                &f0[j..j + LANES],
                &g[j..j + LANES],
            );
            let xs = &mut xs[j..j + LANES];
            for l in 0..LANES {
                let d2 = (a[l] - u) * (a[l] - u) + (b[l] - v) * (b[l] - v);
                let r = w[l] * w[l] * d2;
                rho2[l] = if r > rho2[l] { r } else { rho2[l] };
                let x = q[l] * d2.sqrt();
                let sd = f0[l] * x;
                xs[l] = x;
                p[l] += sd;
                sq[l] += sd * sd;
                lin[l] += if ENTROPY {
                    sd * g[l]
                } else {
                    sd * (f0[l] - mean_fuel)
                };
                wsum[l] += f0[l];
                x_min[l] = if x < x_min[l] { x } else { x_min[l] };
                x_max[l] = if x > x_max[l] { x } else { x_max[l] };
            }
        }
        let mut m = Moments {
            rho2: rho2.iter().fold(0.0_f64, |x, &y| x.max(y)),
            burn_sum: p.iter().sum(),
            squares: sq.iter().sum(),
            linear: lin.iter().sum(),
            central: [0.0; MOMENTS],
            x_min: x_min.iter().fold(f64::INFINITY, |x, &y| x.min(y)),
            x_max: x_max.iter().fold(f64::NEG_INFINITY, |x, &y| x.max(y)),
        };
        m.central[0] = wsum.iter().sum();
        for i in whole..n {
            let d2 = (a[i] - u) * (a[i] - u) + (b[i] - v) * (b[i] - v);
            m.rho2 = m.rho2.max(w[i] * w[i] * d2);
            let x = q[i] * d2.sqrt();
            let sd = f0[i] * x;
            xs[i] = x;
            m.burn_sum += sd;
            m.squares += sd * sd;
            m.linear += if ENTROPY {
                sd * g[i]
            } else {
                sd * (f0[i] - mean_fuel)
            };
            m.central[0] += f0[i];
            m.x_min = m.x_min.min(x);
            m.x_max = m.x_max.max(x);
        }
        if !ENTROPY || n == 0 {
            return m;
        }
        let mean = m.mean();
        central_moments(f0, &xs[..n], mean, &mut m.central);
        m
    }

    /// `block_moments` over a range, block by block (a plain loop: a closure would not inherit
    /// the caller's target features, and would not vectorise).
    #[inline(always)]
    fn range_moments_body<const ENTROPY: bool>(
        &self,
        uv: [f64; 2],
        range: std::ops::Range<usize>,
    ) -> Moments {
        let mut m = Moments::EMPTY;
        let mut start = range.start;
        while start < range.end {
            let end = (start + BLOCK).min(range.end);
            m = m.merge(self.block_moments::<ENTROPY>(uv, start..end));
            start = end;
        }
        m
    }

    simd_dispatch! {
        pub(super) fn range_moments<const ENTROPY: bool>(
            uv: [f64; 2],
            range: std::ops::Range<usize>,
        ) -> Moments => range_moments_body
    }

    /// sum f0_l phi(t_l) with t_l = beta (xbar - x_l), element by element (the second pass of
    /// the one-pass evaluation where the moment series does not reach: some |t_l| > 1/64).
    #[inline(always)]
    fn relative_entropy_body(
        &self,
        uv: [f64; 2],
        beta: f64,
        xbar: f64,
        range: std::ops::Range<usize>,
    ) -> f64 {
        let (u, v) = (uv[0], uv[1]);
        let a = &self.a[range.clone()];
        let b = &self.b[range.clone()];
        let q = &self.burn_per_fuel[range.clone()];
        let f0 = &self.fuel[range];
        let whole = a.len() / LANES * LANES;
        let mut rel = [0.0_f64; LANES];
        for j in (0..whole).step_by(LANES) {
            let (a, b, q, f0) = (
                &a[j..j + LANES],
                &b[j..j + LANES],
                &q[j..j + LANES],
                &f0[j..j + LANES],
            );
            let mut long = false;
            let mut ts = [0.0_f64; LANES];
            for l in 0..LANES {
                let x = q[l] * ((a[l] - u) * (a[l] - u) + (b[l] - v) * (b[l] - v)).sqrt();
                let t = beta * (xbar - x);
                ts[l] = t;
                long |= t.abs() > PHI_SHORT_SERIES_MAX;
                let tc = t.clamp(-PHI_SHORT_SERIES_MAX, PHI_SHORT_SERIES_MAX);
                rel[l] += f0[l] * phi_series(tc, 8);
            }
            if long {
                for (l, &t) in ts.iter().enumerate() {
                    if t.abs() > PHI_SHORT_SERIES_MAX {
                        let tc = t.clamp(-PHI_SHORT_SERIES_MAX, PHI_SHORT_SERIES_MAX);
                        rel[l] += f0[l] * phi(t) - f0[l] * phi_series(tc, 8);
                    }
                }
            }
        }
        let tail: f64 = (whole..a.len())
            .map(|i| {
                let x = q[i] * ((a[i] - u) * (a[i] - u) + (b[i] - v) * (b[i] - v)).sqrt();
                f0[i] * phi(beta * (xbar - x))
            })
            .sum();
        rel.iter().sum::<f64>() + tail
    }

    simd_dispatch! {
        pub(super) fn relative_entropy(
            uv: [f64; 2],
            beta: f64,
            xbar: f64,
            range: std::ops::Range<usize>,
        ) -> f64 => relative_entropy_body
    }
}

/// The central moments sum f0_l (x_l - mean)^o, o = 1..9, of one block's x_l (entropy only):
/// `LANES` lanes, one local accumulator per moment (see `block_moments`).
#[inline(always)]
fn central_moments(f0: &[f64], xs: &[f64], mean: f64, central: &mut [f64; MOMENTS]) {
    let n = xs.len();
    let whole = n / LANES * LANES;
    // One accumulator per moment and lane, each its own local so that they stay in
    // registers (an array of them is kept in memory, and the loop does not vectorise).
    let z = [0.0_f64; LANES];
    let (mut m1, mut m2, mut m3, mut m4, mut m5) = (z, z, z, z, z);
    let (mut m6, mut m7, mut m8, mut m9) = (z, z, z, z);
    for j in (0..whole).step_by(LANES) {
        let f0: &[f64; LANES] = f0[j..j + LANES].try_into().unwrap();
        let xs: &[f64; LANES] = xs[j..j + LANES].try_into().unwrap();
        for l in 0..LANES {
            let y = xs[l] - mean;
            let p1 = f0[l] * y;
            let p2 = p1 * y;
            let p3 = p2 * y;
            let p4 = p3 * y;
            let p5 = p4 * y;
            let p6 = p5 * y;
            let p7 = p6 * y;
            let p8 = p7 * y;
            let p9 = p8 * y;
            m1[l] += p1;
            m2[l] += p2;
            m3[l] += p3;
            m4[l] += p4;
            m5[l] += p5;
            m6[l] += p6;
            m7[l] += p7;
            m8[l] += p8;
            m9[l] += p9;
        }
    }
    for (o, lanes) in [m1, m2, m3, m4, m5, m6, m7, m8, m9].iter().enumerate() {
        central[o + 1] = lanes.iter().sum();
    }
    for i in whole..n {
        let y = xs[i] - mean;
        let mut power = f0[i] * y;
        for c in &mut central[1..] {
            *c += power;
            power *= y;
        }
    }
}
