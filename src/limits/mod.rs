//! Every range a scene field, a command-line flag or the renderer accepts, defined once.
//!
//! The scene validator, the CLI and the renderer all check against these values, so a number
//! that one of them accepts is never refused by another. Each range describes itself in words
//! ("1 to 150 degrees") for the one-line error a user sees.
//!
//! ```
//! use pivot::limits::{FOV_DEG, IMAGE_SIZE};
//! assert!(FOV_DEG.contains(35.0));
//! assert!(!FOV_DEG.contains(160.0));
//! assert_eq!(IMAGE_SIZE.parse("1280x720"), Ok((1280, 720)));
//! assert!(IMAGE_SIZE.parse("8x8").is_err());
//! ```

mod range;

pub use range::{Count, End, OutOfRange, PixelSize, SizeError, Span};

/// Largest side of any picture (the software rasterisers allow 8192 or more).
pub const MAX_SIDE: u32 = 8192;

/// A rendered image (`pivot render`, `[render] size`).
pub const IMAGE_SIZE: PixelSize = PixelSize {
    min: (16, 16),
    max: (MAX_SIDE, MAX_SIDE),
};

/// The viewer's window: smaller windows leave no room for its panels.
pub const WINDOW_SIZE: PixelSize = PixelSize {
    min: (640, 400),
    max: (MAX_SIDE, MAX_SIDE),
};

/// A figure (`pivot figure`): below 160 pixels the axes' labels do not fit.
pub const FIGURE_SIZE: PixelSize = PixelSize {
    min: (160, 160),
    max: (4096, 4096),
};

/// Vertical field of view of the perspective camera.
pub const FOV_DEG: Span = Span::closed(1.0, 150.0, "degrees");

/// Camera elevation above the plane perpendicular to the axis.
pub const ELEVATION_DEG: Span = Span::closed(-90.0, 90.0, "degrees");

/// Frames per second of a rendered sequence.
pub const FPS: Span = Span::open_closed(0.0, 1000.0, "frames per second");

/// A time on the maneuver's clock (`pivot render --at`): from its start to the end of its last
/// rotation, `duration` seconds.
pub fn maneuver_time(duration: f64) -> Span {
    Span::closed(0.0, duration, "seconds (the maneuver's duration)")
}

/// Seconds of video (`pivot render --duration`) at `fps`: at least one frame, at most
/// [`FRAMES`]`.max` frames.
pub fn video_seconds(fps: f64) -> Span {
    Span::open_closed(0.0, FRAMES.max as f64 / fps, "seconds of video")
}

/// Frames of a rendered sequence.
pub const FRAMES: Count = Count {
    min: 1,
    max: 1_000_000,
};

/// Spacecraft in one formation.
pub const SPACECRAFT: Count = Count {
    min: 1,
    max: 1_000_000,
};

/// RK4 steps of one rotation (`[simulation] steps`): fewer cannot resolve the three phases of
/// the profile; more only adds time to a run.
pub const RK4_STEPS: Count = Count {
    min: 30,
    max: 10_000_000,
};

/// Rotations in one sequence.
pub const ROTATIONS: Count = Count {
    min: 1,
    max: 10_000,
};

/// Runs of one Monte Carlo job (`[dispersions] runs`, `pivot montecarlo --runs`).
pub const MC_RUNS: Count = Count {
    min: 1,
    max: 100_000_000,
};

/// Shards of one Monte Carlo job (`--shard K/N`: N).
pub const MC_SHARDS: Count = Count {
    min: 1,
    max: 1_000_000,
};

/// A relative 1-sigma error (thrust scale, mass, fuel, burn rate): at 4 sigma a factor stays
/// at least 0.2, so no mass, thrust or burn rate reaches zero.
pub const DISPERSION_RELATIVE: Span = Span::closed(0.0, 0.2, "(1-sigma, relative)");

/// The 1-sigma pointing error of a thruster.
pub const DISPERSION_MISALIGNMENT_DEG: Span = Span::closed(0.0, 10.0, "degrees (1-sigma)");

/// 1-sigma errors of positions (navigation or initial).
pub const DISPERSION_POSITION: Span = Span::closed(0.0, 1000.0, "m (1-sigma)");

/// 1-sigma errors of velocities (navigation or initial).
pub const DISPERSION_VELOCITY: Span = Span::closed(0.0, 1.0, "m/s (1-sigma)");

/// Mean motion of the reference orbit (`[environment] mean_motion`); 0.0012 rad/s is an orbit
/// at the Earth's surface.
pub const MEAN_MOTION: Span = Span::closed(0.0, 0.01, "rad/s");

/// The Earth's equatorial radius (m, WGS 84): no reference orbit comes closer to its centre.
pub const EARTH_RADIUS: f64 = 6_378_137.0;

/// The farthest reference orbit (m from the Earth's centre): 1e10 m, some 26 times the Moon's
/// distance, beyond which the Earth is no longer what the orbit is about.
pub const ORBIT_RADIUS_MAX: f64 = 1.0e10;

/// Radius of a circular Earth reference orbit (`[environment] orbit_radius`), from the Earth's
/// surface out.
pub const ORBIT_RADIUS: Span =
    Span::closed(EARTH_RADIUS, ORBIT_RADIUS_MAX, "m from the Earth's centre");

/// Semi-major axis of an elliptic reference orbit (`[environment] semi_major_axis`); its perigee
/// a (1 - e) must also lie at or above [`EARTH_RADIUS`].
pub const SEMI_MAJOR_AXIS: Span = Span::closed(EARTH_RADIUS, ORBIT_RADIUS_MAX, "m");

/// Eccentricity of an elliptic reference orbit (`[environment] eccentricity`): an ellipse, not a
/// parabola.
pub const ECCENTRICITY: Span = Span::closed_open(0.0, 1.0, "");

/// The reference's true anomaly at t = 0 (`[environment] true_anomaly_deg`): up to a turn either
/// way.
pub const TRUE_ANOMALY_DEG: Span = Span::closed(-360.0, 360.0, "degrees");

// The numbers of a scene: the ranges in which pivot computes correctly (docs/reliability.md,
// "Ranges of the scene's numbers", derives them). Each input stays within a factor of about
// 1e9 to 1e12 of its everyday unit, so that every product the planner and the engine form (rho =
// M d / tau, K = (t_f^2 / rho)^2, the fuel u = k gamma M d, the sum of u^2 over a million
// spacecraft, mu times the equalising term, the engine's tau / M) lies within 1e-80 to 1e80,
// far from f64's overflow and underflow.

/// A spacecraft's mass M.
pub const MASS_KG: Span = Span::closed(1e-3, 1e9, "kg");

/// A thruster's limit tau.
pub const THRUST_N: Span = Span::closed(1e-9, 1e6, "N");

/// Thrusters fixed in one spacecraft's body.
pub const THRUSTERS: Span = Span::closed(1.0, 64.0, "thrusters per spacecraft");

/// An on/off thruster's minimum impulse bit.
pub const IMPULSE_BIT_NS: Span = Span::closed(1e-12, 1e6, "N s");

/// The on/off thrusters' control period (`[simulation] control_period`).
pub const CONTROL_PERIOD_S: Span = Span::closed(1e-3, 3600.0, "s");

/// The control period when a scene gives none (s).
pub const DEFAULT_CONTROL_PERIOD_S: f64 = 10.0;

/// Fuel in a tank (and a campaign's reserve).
pub const FUEL_KG: Span = Span::closed(0.0, 1e9, "kg");

/// gamma, the fuel per unit impulse (1 / exhaust velocity).
pub const GAMMA_S_PER_M: Span = Span::closed(1e-9, 1e3, "s/m");

/// A spacecraft's factor on gamma.
pub const BURN_RATE: Span = Span::closed(1e-6, 1e6, "(a factor on gamma)");

/// Each coordinate of a position (and of a fixed rotation point or a swarm's centre).
pub const COORDINATE_M: Span = Span::closed(-1e9, 1e9, "m");

/// The formation's size (the largest extent of its bounding box) must be at least this fraction
/// of its largest coordinate: the distances the planner forms then keep 1e-10 of their value
/// (a coordinate's rounding is 1.1e-16 of it).
pub const FORMATION_SIZE_RELATIVE: f64 = 1e-6;

/// The formation's least size (m): the limiting distance d of eq. 5 is then at least half of it,
/// so rho and K (eq. 12) stay finite.
pub const FORMATION_SIZE_MIN_M: f64 = 1e-3;

/// Two spacecraft closer than this fraction of the larger of their distances from the origin are
/// at one position as far as f64 coordinates and the planner's distances can tell.
pub const COINCIDENT_RELATIVE: f64 = 1e-12;

/// t_f of a rotation, a random rotation or a campaign's retarget.
pub const DURATION_S: Span = Span::closed(1e-3, 1e9, "s");

/// A campaign's observation after each retarget (`[campaign] dwell`).
pub const DWELL_S: Span = Span::closed(0.0, 1e9, "s");

/// mu, the weight of the equalising term (eq. 2).
pub const MU: Span = Span::closed(0.0, 1e12, "(weight of the equalising term)");

/// lambda of the ACC trade-off J2 = F + lambda t_f.
pub const LAMBDA: Span = Span::open_closed(0.0, 1e9, "kg/s");

/// A proportional gain (the dynamic point's or the tracking loop's).
pub const GAIN_KP: Span = Span::closed(0.0, 1e6, "1/s^2");

/// A derivative gain.
pub const GAIN_KD: Span = Span::closed(0.0, 1e6, "1/s");

/// Campaign targets (given and random together).
pub const CAMPAIGN_TARGETS: Count = Count {
    min: 1,
    max: 10_000,
};

// The text report of `pivot plan`: beyond this many spacecraft it prints a summary and only the
// most limiting ones (`--json` still lists all).
/// Spacecraft listed one per line in the text report of a plan.
pub const TEXT_REPORT_SPACECRAFT_MAX: usize = 100;
/// Spacecraft with the least fuel left that a summarised text report still lists.
pub const TEXT_REPORT_LIMITING_LISTED: usize = 10;

/// `pivot export --step`: the sampling interval (s).
pub const EXPORT_STEP: Span = Span::closed(1.0e-3, 1.0e9, "s");

/// `pivot export`: at most this many sample times (a `--step` that would need more is refused).
pub const EXPORT_SAMPLES: Count = Count {
    min: 2,
    max: 1_000_000,
};

/// `pivot export`: at most this many spacecraft states (sample times x spacecraft), about 1.2 GB
/// held while writing; the swarm of 10 000 at its own 2001 samples is 20 million.
pub const EXPORT_STATES: u64 = 25_000_000;

/// `[export].origin`: at most this far from the frame's centre (m), where f64 still resolves a
/// tenth of a millimetre.
pub const EXPORT_ORIGIN: Span = Span::closed(0.0, 1.0e12, "m from the frame's centre");

/// `[export].center_name`: at most this many characters.
pub const EXPORT_NAME_LEN: usize = 64;

// A closed-loop flight keeps a sample of every spacecraft every `sample_every` steps (88 bytes
// each, more again in a CSV row). Past this many the memory is the machine's, not the scene's.
/// Samples times spacecraft a closed-loop flight may keep at once (about 4.4 GB).
pub const SIMULATION_SAMPLE_ROWS_MAX: u64 = 50_000_000;

/// More spacecraft than this are drawn as a point cloud: positions uploaded once and moved on the
/// GPU, a sphere, trail and arrow for every k-th spacecraft and the limiting one, fuel as a summary.
pub const SWARM_POINT_CLOUD: usize = 50_000;
/// A point cloud marks at most this many dry tanks with a sphere of their own (the fuel panel
/// counts them all).
pub const SWARM_DRY_MARKERS: usize = 1_000;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_of_each_kind_of_range() {
        assert_eq!(FOV_DEG.to_string(), "1 to 150 degrees");
        assert_eq!(FPS.to_string(), "(0, 1000] frames per second");
        assert_eq!(FRAMES.to_string(), "1 to 1000000");
        assert_eq!(ECCENTRICITY.to_string(), "[0, 1)");
        assert_eq!(WINDOW_SIZE.to_string(), "640x400 to 8192x8192 pixels");
        let computed = Span::open_closed(0.0, 1e6 / 30.0, "seconds");
        assert_eq!(computed.to_string(), "(0, 33333.3333] seconds");
        assert_eq!(
            Span::closed(0.25, 1e-3 / 3.0, "").to_string(),
            "0.25 to 0.000333333333"
        );
    }

    #[test]
    fn ends_are_respected() {
        assert!(FPS.contains(1000.0) && !FPS.contains(0.0));
        assert!(FOV_DEG.contains(1.0) && FOV_DEG.contains(150.0));
        assert!(!FOV_DEG.contains(f64::NAN) && !FPS.contains(f64::INFINITY));
        assert!(ECCENTRICITY.contains(0.0) && !ECCENTRICITY.contains(1.0));
    }

    #[test]
    fn sizes_tell_form_from_range() {
        assert_eq!(WINDOW_SIZE.parse("640X400"), Ok((640, 400)));
        assert_eq!(
            WINDOW_SIZE.parse("600x400"),
            Err(SizeError::Range(WINDOW_SIZE))
        );
        assert_eq!(WINDOW_SIZE.parse("wide"), Err(SizeError::Form));
        assert_eq!(IMAGE_SIZE.parse("-5x10"), Err(SizeError::Form));
    }
}
