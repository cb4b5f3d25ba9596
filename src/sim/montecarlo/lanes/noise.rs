//! Each step's navigation noise, drawn in every lane at once.

use super::super::super::dispersion::{NavNoise, NoiseWords};
use super::super::wide::{LANES, Mask, V3, Wide};

/// The step's navigation noise of every lane: the scalar engine's draws (spacecraft after
/// spacecraft, position then velocity, each times its sigma). The lanes' keys differ but the
/// draw's index is the same, so each draw is computed in every lane at once, without moving
/// values between lanes: first every draw's fast path, without a branch, then the rare draws it
/// rejects, redone in their lane in the lane's order, then the sigmas.
#[inline(always)]
pub(super) fn draw_noise<const AVX512: bool>(
    sources: &mut [NavNoise],
    out: &mut [Wide],
    rejected: &mut [u8],
) {
    let (words, base) = (sources[0].words(), sources[0].drawn());
    let (position, velocity) = sources[0].sigmas();
    let mut keys = [0u64; LANES];
    for l in 0..LANES {
        keys[l] = sources[l].words().key();
    }
    let sigma = |d: usize| if d % 6 < 3 { position } else { velocity };
    let mut any = 0u8;
    for (d, (o, r)) in out.iter_mut().zip(rejected.iter_mut()).enumerate() {
        let j = base + d as u64;
        let mut x = Wide::ZERO;
        *r = !candidates::<AVX512>(&words, &keys, j, &mut x);
        *o = x * Wide::splat(sigma(d));
        any |= *r;
    }
    if any != 0 {
        for (d, (o, &r)) in out.iter_mut().zip(rejected.iter()).enumerate() {
            let mut r = r;
            while r != 0 {
                let l = r.trailing_zeros() as usize;
                o.0[l] = sources[l].redo(base + d as u64) * sigma(d);
                r &= r - 1;
            }
        }
    }
    for source in sources.iter_mut() {
        source.advance(out.len() as u64);
    }
}

/// The fast path of draw `j` in every lane, and the lanes it took as bits: in AVX-512 registers
/// where the step loop is compiled for AVX-512, else by the compiler's own vectorisation.
#[inline(always)]
fn candidates<const AVX512: bool>(
    words: &NoiseWords,
    keys: &[u64; LANES],
    j: u64,
    x: &mut Wide,
) -> u8 {
    #[cfg(target_arch = "x86_64")]
    if AVX512 && words.normal() {
        // SAFETY: AVX512 is set only in the step loop compiled for AVX-512 (`Simd::Avx512`).
        return unsafe { words.normal_candidates_avx512(keys, j, &mut x.0) };
    }
    let mut taken = Mask::NONE;
    words.candidates(keys, j, &mut x.0, &mut taken.0);
    taken.bits()
}

/// Spacecraft i's measured-minus-true position and velocity in this step's noise.
#[inline(always)]
pub(super) fn noise_of(noise: &[Wide], i: usize) -> [V3; 2] {
    [V3::at(noise, 6 * i), V3::at(noise, 6 * i + 3)]
}
