//! The errors of one Monte Carlo run, drawn from a generator keyed by (seed, run index): thrust
//! scale and misalignment, mass, fuel, burn rate, the initial state and the navigation noise
//! (docs/montecarlo.md).

use nalgebra::{Rotation3, Unit, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::campaign::geometry::uniform_direction;
use super::closed_loop::FlightStart;
use super::engine::{NoiseSource, Truth};
use super::model::{Spacecraft, UnknownName, named_choice};

/// The shape of every drawn error.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Distribution {
    /// Normal, truncated at 4 sigma by rejection.
    Normal,
    /// Uniform with the same sigma: half-width sqrt(3) sigma.
    Uniform,
}

named_choice!(Distribution {
    Normal => "normal",
    Uniform => "uniform",
});

/// Where a normal draw is cut (in sigmas).
pub const TRUNCATION: f64 = 4.0;

/// The 1-sigma errors of `[dispersions]` (every one 0 by default).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dispersions {
    /// Relative error of each spacecraft's thrust magnitude.
    pub thrust_scale: f64,
    /// Pointing error of the thrust vector (degrees).
    pub thrust_misalignment_deg: f64,
    /// Relative error of the true mass against the planned one.
    pub mass: f64,
    /// Relative error of the initial fuel.
    pub fuel: f64,
    /// Relative error of gamma.
    pub burn_rate: f64,
    /// Navigation noise on measured positions (m) and velocities (m/s).
    pub position_noise: f64,
    pub velocity_noise: f64,
    /// Error of the true initial position (m) and velocity (m/s), per axis.
    pub initial_position: f64,
    pub initial_velocity: f64,
    pub distribution: Distribution,
}

impl Dispersions {
    /// No error at all: the nominal run.
    pub const NONE: Dispersions = Dispersions {
        thrust_scale: 0.0,
        thrust_misalignment_deg: 0.0,
        mass: 0.0,
        fuel: 0.0,
        burn_rate: 0.0,
        position_noise: 0.0,
        velocity_noise: 0.0,
        initial_position: 0.0,
        initial_velocity: 0.0,
        distribution: Distribution::Normal,
    };

    fn has_noise(&self) -> bool {
        self.position_noise > 0.0 || self.velocity_noise > 0.0
    }
}

/// The generator of run `run`: ChaCha8 seeded with `seed`, on stream `run`, so that a run's
/// draws depend on nothing but (seed, run), never on threads or shards.
pub fn run_rng(seed: u64, run: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(run);
    rng
}

/// A uniform draw in [0, 1) from the top 53 bits.
fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// The layers of the ziggurat (Marsaglia and Tsang, 2000): 256 of equal area under
/// exp(-x^2 / 2), the base one with the tail beyond [`ZIGGURAT_R`].
const LAYERS: usize = 256;
const ZIGGURAT_R: f64 = 3.654_152_885_361_009;
const ZIGGURAT_V: f64 = 4.928_673_233_99e-3;

/// x_i (the right edge of layer i) and f(x_i), with x_0 = V / f(R) (the base layer's width if it
/// were a rectangle) and x_256 = 0.
struct Ziggurat {
    x: [f64; LAYERS + 1],
    f: [f64; LAYERS + 1],
}

fn density(x: f64) -> f64 {
    (-0.5 * x * x).exp()
}

fn ziggurat() -> &'static Ziggurat {
    static TABLE: std::sync::OnceLock<Ziggurat> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let mut x = [0.0; LAYERS + 1];
        x[0] = ZIGGURAT_V / density(ZIGGURAT_R);
        x[1] = ZIGGURAT_R;
        for i in 2..LAYERS {
            x[i] = (-2.0 * (ZIGGURAT_V / x[i - 1] + density(x[i - 1])).ln()).sqrt();
        }
        x[LAYERS] = 0.0;
        let f = x.map(density);
        Ziggurat { x, f }
    })
}

/// Where the ziggurat takes its 64-bit words: the run's ChaCha8 stream for the drawn errors, a
/// [`SplitMix`] sequence for the navigation noise's rare rejections.
trait Words {
    fn word(&mut self) -> u64;
}

impl Words for ChaCha8Rng {
    #[inline]
    fn word(&mut self) -> u64 {
        self.next_u64()
    }
}

/// SplitMix64 (Steele, Lea and Flood, 2014): word j of the sequence keyed by `key` is the mix of
/// key + (j + 1) gamma, so any word is computed without the ones before it.
#[derive(Clone, Copy, Debug)]
struct SplitMix {
    key: u64,
    next: u64,
}

const SPLITMIX_GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;

/// SplitMix64's output function of `key` advanced by `j + 1` steps.
#[inline(always)]
fn splitmix(key: u64, j: u64) -> u64 {
    let z = key.wrapping_add(j.wrapping_add(1).wrapping_mul(SPLITMIX_GAMMA));
    let z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    let z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl Words for SplitMix {
    #[inline]
    fn word(&mut self) -> u64 {
        let w = splitmix(self.key, self.next);
        self.next += 1;
        w
    }
}

/// A uniform in [0, 1) from the top 53 bits of a word.
#[inline(always)]
fn unit_of(bits: u64) -> f64 {
    (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// The ziggurat's fast path: a layer from the low 8 bits, a signed position in it from the top 53;
/// the value, and whether it lies inside the next layer's width (about 99 % of words), where it
/// is accepted at once.
#[inline(always)]
fn ziggurat_candidate(z: &Ziggurat, bits: u64, unit: fn(u64) -> f64) -> (f64, bool) {
    let i = (bits & 0xff) as usize;
    let x = z.x[i] * (2.0 * unit(bits) - 1.0);
    (x, x.abs() < z.x[i + 1])
}

/// One normal draw by the ziggurat, from the word `bits` on and further words of `w` where the
/// fast path rejects it.
fn ziggurat_from(z: &Ziggurat, w: &mut impl Words, mut bits: u64, unit: fn(u64) -> f64) -> f64 {
    loop {
        let (x, inside) = ziggurat_candidate(z, bits, unit);
        if inside {
            return x;
        }
        let i = (bits & 0xff) as usize;
        if i == 0 {
            return tail(w, x < 0.0);
        }
        let y = z.f[i + 1] + (z.f[i] - z.f[i + 1]) * unit_of(w.word());
        if y < density(x) {
            return x;
        }
        bits = w.word();
    }
}

/// Beyond R (Marsaglia, 1964).
#[cold]
fn tail(w: &mut impl Words, negative: bool) -> f64 {
    loop {
        let x = -(1.0 - unit_of(w.word())).ln() / ZIGGURAT_R;
        let y = -(1.0 - unit_of(w.word())).ln();
        if 2.0 * y >= x * x {
            let v = ZIGGURAT_R + x;
            return if negative { -v } else { v };
        }
    }
}

/// A draw of zero mean and unit sigma: the ziggurat for the normal, rejected beyond
/// [`TRUNCATION`]; or uniform on [-sqrt(3), sqrt(3)].
pub struct Standard {
    rng: ChaCha8Rng,
    distribution: Distribution,
    table: &'static Ziggurat,
}

impl Standard {
    pub fn new(rng: ChaCha8Rng, distribution: Distribution) -> Self {
        Standard {
            rng,
            distribution,
            table: ziggurat(),
        }
    }

    #[inline]
    pub fn draw(&mut self) -> f64 {
        match self.distribution {
            Distribution::Uniform => (2.0 * unit(&mut self.rng) - 1.0) * 3.0_f64.sqrt(),
            Distribution::Normal => loop {
                let bits = self.rng.next_u64();
                let x = ziggurat_from(self.table, &mut self.rng, bits, unit_of);
                if x.abs() <= TRUNCATION {
                    return x;
                }
            },
        }
    }

    #[inline]
    fn vector(&mut self, sigma: f64) -> Vector3<f64> {
        let (x, y, z) = (self.draw(), self.draw(), self.draw());
        Vector3::new(x, y, z) * sigma
    }
}

/// Navigation noise of one run: per step and spacecraft, three position then three velocity
/// draws (per axis, sigma each). Draw j of the run is a function of j alone: SplitMix64 word j of
/// the run's key (itself drawn from the run's ChaCha8 stream), through the ziggurat's fast path;
/// the rare words it rejects continue from a second SplitMix64 sequence, in the order of the
/// draws. So draws are computed many at once (a block of one run, or the same draw of several
/// runs in SIMD lanes), without a generator's serial chain, and equal the draws one by one.
pub struct NavNoise {
    words: NoiseWords,
    /// Draws taken so far.
    next: u64,
    retry: SplitMix,
    position: f64,
    velocity: f64,
}

/// The fast path of the noise draws, shared by every run of a job: the run's key and the draw's
/// index give a value and whether it is final.
#[derive(Clone, Copy)]
pub struct NoiseWords {
    key: u64,
    distribution: Distribution,
    table: &'static Ziggurat,
}

impl NoiseWords {
    /// The run's key, for [`NoiseWords::candidate`].
    pub fn key(&self) -> u64 {
        self.key
    }

    /// Draw `j` of the run keyed `key` if the fast path takes it (`true`), else a value to be
    /// replaced by [`NavNoise::redo`]. Inlined, so that a loop of these is compiled with its
    /// caller's SIMD features.
    #[inline(always)]
    pub fn candidate(&self, key: u64, j: u64) -> (f64, bool) {
        let (mut x, mut taken) = ([0.0], [0]);
        self.candidates(&[key], j, &mut x, &mut taken);
        (x[0], taken[0] != 0)
    }

    /// [`NoiseWords::candidate`] of draw `j` of the runs keyed `keys`, one per lane, `taken`
    /// as all-one bits (all-zero where rejected): the words, their uniforms and the values in
    /// separate loops of the same operation on every lane, so that each loop vectorises (only
    /// the table lookups stay scalar).
    #[inline(always)]
    pub fn candidates<const L: usize>(
        &self,
        keys: &[u64; L],
        j: u64,
        x: &mut [f64; L],
        taken: &mut [u64; L],
    ) {
        let mut bits = [0u64; L];
        for l in 0..L {
            bits[l] = splitmix(keys[l], j);
        }
        let mut u = [0.0; L];
        for l in 0..L {
            u[l] = 2.0 * unit52(bits[l]) - 1.0;
        }
        if self.distribution == Distribution::Uniform {
            for l in 0..L {
                x[l] = u[l] * 3.0_f64.sqrt();
                taken[l] = !0;
            }
            return;
        }
        let mut edge = [0.0; L];
        for l in 0..L {
            let i = (bits[l] & 0xff) as usize;
            x[l] = self.table.x[i];
            edge[l] = self.table.x[i + 1];
        }
        for l in 0..L {
            x[l] *= u[l];
            taken[l] = ((x[l].abs() < edge[l]) as u64).wrapping_neg();
        }
    }
}

#[cfg(target_arch = "x86_64")]
impl NoiseWords {
    /// Whether these are draws of the normal, which [`NoiseWords::normal_candidates_avx512`]
    /// computes.
    pub fn normal(&self) -> bool {
        self.distribution == Distribution::Normal
    }

    /// [`NoiseWords::candidates`] of the normal for eight lanes in AVX-512 registers: the same
    /// integer and IEEE operations on each lane, so the same bits. The words, uniforms and the
    /// test are vector operations; the table is read by eight pairs of scalar loads (two gathers
    /// were slower on Zen 5, and the compiler's own vectorisation of `candidates` split the lanes
    /// over three registers: 8.7 against 11 to 17 ns for eight draws). Bit l of the result is
    /// lane l's `taken`.
    ///
    /// # Safety
    ///
    /// The CPU must have AVX-512 F and DQ.
    #[target_feature(enable = "avx512f,avx512dq")]
    #[inline]
    pub fn normal_candidates_avx512(&self, keys: &[u64; 8], j: u64, x: &mut [f64; 8]) -> u8 {
        use std::arch::x86_64::*;
        debug_assert!(self.normal());
        let word = |v: u64| _mm512_set1_epi64(v as i64);
        // SAFETY: eight u64 are 64 readable bytes.
        let key = unsafe { _mm512_loadu_si512(keys.as_ptr().cast()) };
        // splitmix(key, j), lane by lane.
        let z = _mm512_add_epi64(key, word(j.wrapping_add(1).wrapping_mul(SPLITMIX_GAMMA)));
        let z = _mm512_xor_si512(z, _mm512_srli_epi64::<30>(z));
        let z = _mm512_mullo_epi64(z, word(0xbf58_476d_1ce4_e5b9));
        let z = _mm512_xor_si512(z, _mm512_srli_epi64::<27>(z));
        let z = _mm512_mullo_epi64(z, word(0x94d0_49bb_1331_11eb));
        let bits = _mm512_xor_si512(z, _mm512_srli_epi64::<31>(z));
        // 2 unit52(bits) - 1.
        let mantissa = _mm512_or_si512(_mm512_srli_epi64::<12>(bits), word(0x3ff0_0000_0000_0000));
        let unit = _mm512_sub_pd(_mm512_castsi512_pd(mantissa), _mm512_set1_pd(1.0));
        let u = _mm512_sub_pd(
            _mm512_mul_pd(_mm512_set1_pd(2.0), unit),
            _mm512_set1_pd(1.0),
        );
        let mut layer = [0u64; 8];
        // SAFETY: eight u64 are 64 writable bytes.
        unsafe { _mm512_storeu_si512(layer.as_mut_ptr().cast(), bits) };
        let (mut width, mut edge) = ([0.0; 8], [0.0; 8]);
        for l in 0..8 {
            let i = (layer[l] & 0xff) as usize;
            width[l] = self.table.x[i];
            edge[l] = self.table.x[i + 1];
        }
        // SAFETY: eight f64 are 64 readable bytes.
        let (width, edge) = unsafe {
            (
                _mm512_loadu_pd(width.as_ptr()),
                _mm512_loadu_pd(edge.as_ptr()),
            )
        };
        let v = _mm512_mul_pd(width, u);
        // SAFETY: eight f64 are 64 writable bytes.
        unsafe { _mm512_storeu_pd(x.as_mut_ptr(), v) };
        _mm512_cmp_pd_mask::<_CMP_LT_OQ>(_mm512_abs_pd(v), edge)
    }
}

/// A uniform in [0, 1) from the top 52 bits of a word, put into the mantissa of a number in
/// [1, 2): integer operations and one subtraction, which vectorise where a conversion from a
/// 64-bit integer (none in AVX2) would not.
#[inline(always)]
fn unit52(bits: u64) -> f64 {
    f64::from_bits((bits >> 12) | 0x3ff0_0000_0000_0000) - 1.0
}

impl NavNoise {
    /// The noise of (seed, run) keyed by two words of `rng` (the run's stream after its errors).
    fn new(rng: &mut ChaCha8Rng, d: &Dispersions) -> Self {
        NavNoise {
            words: NoiseWords {
                key: rng.next_u64(),
                distribution: d.distribution,
                table: ziggurat(),
            },
            next: 0,
            retry: SplitMix {
                key: rng.next_u64(),
                next: 0,
            },
            position: d.position_noise,
            velocity: d.velocity_noise,
        }
    }

    /// The 1-sigma noise of a measured position (m) and velocity (m/s).
    pub fn sigmas(&self) -> (f64, f64) {
        (self.position, self.velocity)
    }

    /// The fast path and the key of this run.
    pub fn words(&self) -> NoiseWords {
        self.words
    }

    /// The index of the next draw.
    pub fn drawn(&self) -> u64 {
        self.next
    }

    /// Takes `n` draws computed outside (by [`NoiseWords::candidate`], rejected ones by
    /// [`NavNoise::redo`] in their order).
    pub fn advance(&mut self, n: u64) {
        self.next += n;
    }

    /// The next `out.len()` draws of zero mean and unit sigma.
    #[inline(always)]
    pub fn fill(&mut self, out: &mut [f64]) {
        let (words, base) = (self.words, self.next);
        self.next += out.len() as u64;
        for (j, o) in out.iter_mut().enumerate() {
            let (x, taken) = words.candidate(words.key, base + j as u64);
            *o = x;
            if !taken {
                *o = self.redo(base + j as u64);
            }
        }
    }

    /// Draw `j`, which the fast path rejected: the ziggurat from its word on, further words (and
    /// redraws beyond [`TRUNCATION`]) from the retry sequence. The rejected draws of a run must
    /// come here in the order of j.
    #[cold]
    #[inline(never)]
    pub fn redo(&mut self, j: u64) -> f64 {
        let table = self.words.table;
        let bits = splitmix(self.words.key, j);
        let mut x = ziggurat_from(table, &mut self.retry, bits, unit52);
        while x.abs() > TRUNCATION {
            let bits = self.retry.word();
            x = ziggurat_from(table, &mut self.retry, bits, unit52);
        }
        x
    }
}

impl NoiseSource for NavNoise {
    #[inline]
    fn draw(&mut self) -> (Vector3<f64>, Vector3<f64>) {
        let mut d = [0.0; 6];
        self.fill(&mut d);
        (
            Vector3::new(d[0], d[1], d[2]) * self.position,
            Vector3::new(d[3], d[4], d[5]) * self.velocity,
        )
    }
}

/// Everything one run draws before it flies.
pub struct RunErrors {
    pub truth: Vec<Truth>,
    /// Per spacecraft with thrusters fixed in the body, each thruster's true direction (body
    /// frame), turned by its own misalignment; empty where none is drawn.
    pub thrusters: Vec<Vec<Vector3<f64>>>,
    pub start: FlightStart,
    /// None where both noise sigmas are 0.
    pub noise: Option<NavNoise>,
}

/// The errors of run `run`. Per spacecraft, in this order: thrust scale, misalignment (axis
/// uniform on the sphere, then the angle), mass, fuel, burn rate, initial position (x, y, z),
/// initial velocity (x, y, z); then the two keys of the navigation noise ([`NavNoise`]); then, for
/// thrusters fixed in the body, each thruster's misalignment (axis, then angle), which replaces
/// the spacecraft's own. A sigma of 0 still draws, so that one error's sigma never shifts
/// another's draws.
pub fn draw_run(d: &Dispersions, spacecraft: &[Spacecraft], seed: u64, run: u64) -> RunErrors {
    let mut s = Standard::new(run_rng(seed, run), d.distribution);
    let mut start = FlightStart {
        positions: Vec::with_capacity(spacecraft.len()),
        velocities: Vec::with_capacity(spacecraft.len()),
        fuel: Vec::with_capacity(spacecraft.len()),
    };
    let mut truth: Vec<Truth> = spacecraft
        .iter()
        .map(|sc| {
            let thrust_scale = 1.0 + d.thrust_scale * s.draw();
            let axis = Unit::new_normalize(uniform_direction(&mut s.rng));
            let angle = (d.thrust_misalignment_deg * s.draw()).to_radians();
            let misalignment =
                (angle != 0.0).then(|| *Rotation3::from_axis_angle(&axis, angle).matrix());
            // With a dry mass the error is the dry mass's (the fuel's is its own below).
            let mass = sc.dry_mass.unwrap_or(sc.mass) * (1.0 + d.mass * s.draw());
            start.fuel.push(sc.fuel * (1.0 + d.fuel * s.draw()));
            let burn_rate = 1.0 + d.burn_rate * s.draw();
            start
                .positions
                .push(sc.position + s.vector(d.initial_position));
            start.velocities.push(s.vector(d.initial_velocity));
            Truth {
                mass,
                dry: sc.dry_mass.is_some(),
                thrust_scale,
                misalignment,
                burn_rate,
            }
        })
        .collect();
    let noise = d.has_noise().then(|| NavNoise::new(&mut s.rng, d));
    let mut thrusters = Vec::new();
    if spacecraft.iter().any(|sc| sc.thrusters.is_some()) {
        for (sc, t) in spacecraft.iter().zip(truth.iter_mut()) {
            let set = sc
                .thrusters
                .as_deref()
                .map_or(&[][..], |set| set.thrusters());
            let turned = set
                .iter()
                .map(|thruster| {
                    let axis = Unit::new_normalize(uniform_direction(&mut s.rng));
                    let angle = (d.thrust_misalignment_deg * s.draw()).to_radians();
                    Rotation3::from_axis_angle(&axis, angle) * thruster.direction.into_inner()
                })
                .collect();
            t.misalignment = None;
            thrusters.push(turned);
        }
    }
    RunErrors {
        truth,
        thrusters,
        start,
        noise,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_draws_have_unit_sigma_and_stay_inside_the_truncation() {
        let mut s = Standard::new(run_rng(7, 3), Distribution::Normal);
        let n = 200_000;
        let x: Vec<f64> = (0..n).map(|_| s.draw()).collect();
        assert_truncated_unit_normal(&x);
    }

    /// Draws of the normal truncated at 4 sigma: inside the truncation, mean 0 and variance
    /// 0.998930 (truncation lowers it by 0.0011) within 4 standard errors (of the mean 1/sqrt(n),
    /// of the variance sqrt(2/n)).
    fn assert_truncated_unit_normal(x: &[f64]) {
        let n = x.len();
        let mean = x.iter().sum::<f64>() / n as f64;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        assert!(x.iter().all(|v| v.abs() <= TRUNCATION));
        assert!(mean.abs() < 4.0 / (n as f64).sqrt(), "mean {mean}");
        assert!(
            (var - 0.998930).abs() < 4.0 * (2.0 / n as f64).sqrt(),
            "var {var}"
        );
    }

    #[test]
    fn the_ziggurat_layers_have_equal_area_and_close_at_zero() {
        let z = ziggurat();
        for i in 1..LAYERS - 1 {
            let area = z.x[i] * (z.f[i + 1] - z.f[i]);
            assert!((area - ZIGGURAT_V).abs() < 1e-12, "layer {i}: {area}");
        }
        // The top layer's edge x_255 leaves the area V above it up to f = 1.
        let top = z.x[LAYERS - 1] * (1.0 - z.f[LAYERS - 1]);
        assert!((top - ZIGGURAT_V).abs() < 1e-9, "top {top}");
    }

    #[test]
    fn normal_draws_fill_each_tail_as_the_normal_does() {
        // P(|x| > 2) = 0.0455 and P(|x| > 3.654) = 2.58e-4 (the ziggurat's tail), truncated at 4.
        let mut s = Standard::new(run_rng(9, 1), Distribution::Normal);
        let n = 400_000;
        let x: Vec<f64> = (0..n).map(|_| s.draw()).collect();
        let beyond = |c: f64| x.iter().filter(|v| v.abs() > c).count() as f64 / n as f64;
        let p2 = 0.045_500_263_896_358_4 - 6.334e-5;
        assert!(
            (beyond(2.0) - p2).abs() < 4.0 * (p2 / n as f64).sqrt(),
            "{}",
            beyond(2.0)
        );
        let pr = 2.58e-4 - 6.334e-5;
        assert!((beyond(ZIGGURAT_R) - pr).abs() < 4.0 * (pr / n as f64).sqrt());
    }

    #[test]
    fn uniform_draws_have_unit_sigma_and_half_width_sqrt3() {
        let mut s = Standard::new(run_rng(7, 4), Distribution::Uniform);
        let n = 200_000;
        let x: Vec<f64> = (0..n).map(|_| s.draw()).collect();
        let var = x.iter().map(|v| v * v).sum::<f64>() / n as f64;
        assert!(x.iter().all(|v| v.abs() <= 3.0_f64.sqrt()));
        // The variance of x^2 for uniform x of unit variance is 0.8.
        assert!(
            (var - 1.0).abs() < 4.0 * (0.8 / n as f64).sqrt(),
            "var {var}"
        );
    }

    fn noise(seed: u64, run: u64, distribution: Distribution) -> NavNoise {
        let d = Dispersions {
            position_noise: 1.0,
            velocity_noise: 1.0,
            distribution,
            ..Dispersions::NONE
        };
        NavNoise::new(&mut run_rng(seed, run), &d)
    }

    /// `n` noise draws in blocks of `block`.
    fn noise_draws(mut s: NavNoise, n: usize, block: usize) -> Vec<f64> {
        let mut x = vec![0.0; n];
        x.chunks_mut(block).for_each(|c| s.fill(c));
        x
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_avx512_fast_path_gives_the_portable_ones_bits() {
        use std::arch::is_x86_feature_detected as has;
        if !(has!("avx512f") && has!("avx512dq")) {
            return;
        }
        let words = noise(3, 8, Distribution::Normal).words();
        let keys: [u64; 8] =
            std::array::from_fn(|l| noise(5, l as u64, Distribution::Normal).words().key);
        let mut rejected = 0;
        for j in 0..20_000 {
            let (mut x, mut taken, mut y) = ([0.0; 8], [0; 8], [0.0; 8]);
            words.candidates(&keys, j, &mut x, &mut taken);
            // SAFETY: the CPU has AVX-512 F and DQ, checked above.
            let mask = unsafe { words.normal_candidates_avx512(&keys, j, &mut y) };
            for l in 0..8 {
                assert_eq!(x[l].to_bits(), y[l].to_bits(), "draw {j}, lane {l}");
                assert_eq!(taken[l] != 0, mask & (1 << l) != 0, "draw {j}, lane {l}");
            }
            rejected += (!mask).count_ones();
        }
        // About 1 % of the fast path's words are rejected: both branches are compared.
        assert!(
            (800..2400).contains(&rejected),
            "{rejected} of 160 000 rejected"
        );
    }

    #[test]
    fn noise_drawn_in_blocks_equals_the_draws_one_by_one() {
        for distribution in [Distribution::Normal, Distribution::Uniform] {
            let one = noise_draws(noise(3, 8, distribution), 30_000, 1);
            for block in [6, 24, 97] {
                let blocks = noise_draws(noise(3, 8, distribution), 30_000, block);
                assert!(
                    one.iter()
                        .zip(&blocks)
                        .all(|(a, b)| a.to_bits() == b.to_bits())
                );
            }
            let mut pairs = noise(3, 8, distribution);
            let (r, v) = pairs.draw();
            assert_eq!([r.x, r.y, r.z, v.x, v.y, v.z], one[..6]);
        }
        // Beyond R only the slow path goes: 30 000 draws put about 6 there.
        let a = noise_draws(noise(3, 8, Distribution::Normal), 30_000, 24);
        assert!(a.iter().filter(|x| x.abs() >= ZIGGURAT_R).count() > 0);
    }

    #[test]
    fn noise_draws_have_unit_sigma_the_normals_tails_and_the_truncation() {
        let n = 400_000;
        let x = noise_draws(noise(7, 3, Distribution::Normal), n, 24);
        assert_eq!(x.len(), n);
        assert_truncated_unit_normal(&x);
        let beyond = |c: f64| x.iter().filter(|v| v.abs() > c).count() as f64 / n as f64;
        let p2 = 0.045_500_263_896_358_4 - 6.334e-5;
        assert!((beyond(2.0) - p2).abs() < 4.0 * (p2 / n as f64).sqrt());
        let pr = 2.58e-4 - 6.334e-5;
        assert!((beyond(ZIGGURAT_R) - pr).abs() < 4.0 * (pr / n as f64).sqrt());
        let u = noise_draws(noise(7, 3, Distribution::Uniform), n, 24);
        let var = u.iter().map(|v| v * v).sum::<f64>() / n as f64;
        assert!(u.iter().all(|v| v.abs() <= 3.0_f64.sqrt()));
        assert!((var - 1.0).abs() < 4.0 * (0.8 / n as f64).sqrt(), "{var}");
    }

    #[test]
    fn successive_noise_draws_and_runs_are_uncorrelated() {
        let n = 200_000;
        let x = noise_draws(noise(1, 0, Distribution::Normal), n, 24);
        let y = noise_draws(noise(1, 1, Distribution::Normal), n, 24);
        let lag1 = x.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / n as f64;
        let across = x.iter().zip(&y).map(|(a, b)| a * b).sum::<f64>() / n as f64;
        // Each mean of products of independent unit draws has sigma 1 / sqrt(n).
        for c in [lag1, across] {
            assert!(c.abs() < 4.0 / (n as f64).sqrt(), "{c}");
        }
        assert_eq!(x, noise_draws(noise(1, 0, Distribution::Normal), n, 24));
    }

    #[test]
    fn a_run_depends_on_seed_and_index_only() {
        let a: Vec<u64> = (0..4).map(|_| run_rng(1, 5).next_u64()).collect();
        assert!(a.windows(2).all(|w| w[0] == w[1]));
        assert_ne!(run_rng(1, 5).next_u64(), run_rng(1, 6).next_u64());
        assert_ne!(run_rng(1, 5).next_u64(), run_rng(2, 5).next_u64());
    }
}
