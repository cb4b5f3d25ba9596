//! The errors of one Monte Carlo run, drawn from a generator keyed by (seed, run index): thrust
//! scale and misalignment, mass, fuel, burn rate, the initial state and the navigation noise
//! (docs/montecarlo.md).

use nalgebra::{Rotation3, Unit, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::campaign::uniform_direction;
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
                let x = self.gaussian();
                if x.abs() <= TRUNCATION {
                    return x;
                }
            },
        }
    }

    /// One normal draw: a layer from the low 8 bits, a signed position in it from the top 53;
    /// inside the next layer's width it is accepted at once (about 99 % of draws).
    #[inline]
    fn gaussian(&mut self) -> f64 {
        let z = self.table;
        loop {
            let bits = self.rng.next_u64();
            let i = (bits & 0xff) as usize;
            let u = 2.0 * ((bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)) - 1.0;
            let x = u * z.x[i];
            if x.abs() < z.x[i + 1] {
                return x;
            }
            if i == 0 {
                return self.tail(u < 0.0);
            }
            let y = z.f[i + 1] + (z.f[i] - z.f[i + 1]) * unit(&mut self.rng);
            if y < density(x) {
                return x;
            }
        }
    }

    /// Beyond R (Marsaglia, 1964).
    #[cold]
    fn tail(&mut self, negative: bool) -> f64 {
        loop {
            let x = -(1.0 - unit(&mut self.rng)).ln() / ZIGGURAT_R;
            let y = -(1.0 - unit(&mut self.rng)).ln();
            if 2.0 * y >= x * x {
                let v = ZIGGURAT_R + x;
                return if negative { -v } else { v };
            }
        }
    }

    #[inline]
    fn vector(&mut self, sigma: f64) -> Vector3<f64> {
        let (x, y, z) = (self.draw(), self.draw(), self.draw());
        Vector3::new(x, y, z) * sigma
    }
}

/// Navigation noise of one run: per step and spacecraft, three position then three velocity
/// draws (per axis, sigma each).
pub struct NavNoise {
    standard: Standard,
    position: f64,
    velocity: f64,
}

impl NoiseSource for NavNoise {
    #[inline]
    fn draw(&mut self) -> (Vector3<f64>, Vector3<f64>) {
        let r = self.standard.vector(self.position);
        (r, self.standard.vector(self.velocity))
    }
}

/// Everything one run draws before it flies.
pub struct RunErrors {
    pub truth: Vec<Truth>,
    pub start: FlightStart,
    /// None where both noise sigmas are 0.
    pub noise: Option<NavNoise>,
}

/// The errors of run `run`. Per spacecraft, in this order: thrust scale, misalignment (axis
/// uniform on the sphere, then the angle), mass, fuel, burn rate, initial position (x, y, z),
/// initial velocity (x, y, z); then the navigation noise continues on the same stream. A sigma of
/// 0 still draws, so that one error's sigma never shifts another's draws.
pub fn draw_run(d: &Dispersions, spacecraft: &[Spacecraft], seed: u64, run: u64) -> RunErrors {
    let mut s = Standard::new(run_rng(seed, run), d.distribution);
    let mut start = FlightStart {
        positions: Vec::with_capacity(spacecraft.len()),
        velocities: Vec::with_capacity(spacecraft.len()),
        fuel: Vec::with_capacity(spacecraft.len()),
    };
    let truth = spacecraft
        .iter()
        .map(|sc| {
            let thrust_scale = 1.0 + d.thrust_scale * s.draw();
            let axis = Unit::new_normalize(uniform_direction(&mut s.rng));
            let angle = (d.thrust_misalignment_deg * s.draw()).to_radians();
            let misalignment =
                (angle != 0.0).then(|| *Rotation3::from_axis_angle(&axis, angle).matrix());
            let mass = sc.mass * (1.0 + d.mass * s.draw());
            start.fuel.push(sc.fuel * (1.0 + d.fuel * s.draw()));
            let burn_rate = 1.0 + d.burn_rate * s.draw();
            start
                .positions
                .push(sc.position + s.vector(d.initial_position));
            start.velocities.push(s.vector(d.initial_velocity));
            Truth {
                mass,
                thrust_scale,
                misalignment,
                burn_rate,
            }
        })
        .collect();
    let noise = d.has_noise().then(|| NavNoise {
        position: d.position_noise,
        velocity: d.velocity_noise,
        standard: s,
    });
    RunErrors {
        truth,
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
        let mean = x.iter().sum::<f64>() / n as f64;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        assert!(x.iter().all(|v| v.abs() <= TRUNCATION));
        // 4 standard errors: of the mean 1/sqrt(n), of the variance sqrt(2/n).
        assert!(mean.abs() < 4.0 / (n as f64).sqrt(), "mean {mean}");
        // Truncation at 4 sigma lowers the variance by 0.0011.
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

    #[test]
    fn a_run_depends_on_seed_and_index_only() {
        let a: Vec<u64> = (0..4).map(|_| run_rng(1, 5).next_u64()).collect();
        assert!(a.windows(2).all(|w| w[0] == w[1]));
        assert_ne!(run_rng(1, 5).next_u64(), run_rng(1, 6).next_u64());
        assert_ne!(run_rng(1, 5).next_u64(), run_rng(2, 5).next_u64());
    }
}
