//! A rotation's timing as the plan reports it, from each planner's own: the papers' closed
//! forms (ACC), thrusters fixed in the body and the orbit's.

use super::orbit_plan::{OrbitRotation, OrbitTiming};
use super::profile::{Profile, PulseEquation, RootCase};
use super::thrust_plan::{ThrustRotation, ThrustTiming};

/// The timing of one rotation: its profile and the numbers eq. 12 and t_f,min give.
pub struct Timing {
    pub profile: Profile,
    /// K of eq. 12 (the acceleration bound of the model in use).
    pub k: f64,
    pub root_case: RootCase,
    pub tf_min: f64,
    pub tf_min_recursion: f64,
    pub tf4: f64,
    /// The spacecraft that bounds the profile where it is not eq. 5's beta (thrusters).
    pub limiting: Option<usize>,
}

/// A thruster timing as the plan's: K is eq. 12's generalised as g(c*) (t_f / t_f,min)^4 (the
/// same number where the thrust is a ball), and the paper's recursion is not defined, so its
/// t_f,min is the exact one.
pub fn thrust_timing(t: &ThrustRotation, timing: &ThrustTiming) -> Timing {
    let (tf_min, tf4) = (timing.tf_min, timing.tf4);
    exact_timing(
        t.profile(timing),
        timing.root_case,
        (tf_min, tf4),
        timing.limiting,
    )
}

/// An orbit timing as the plan's, as a thruster one.
pub fn orbit_timing(o: &OrbitRotation, timing: &OrbitTiming) -> Timing {
    let (tf_min, tf4) = (timing.tf_min, timing.tf4);
    exact_timing(
        o.profile_of(timing.c),
        timing.root_case,
        (tf_min, tf4),
        timing.limiting,
    )
}

/// A timing whose t_f,min is found numerically (no recursion of eqs. 14-15), with K of eq. 12
/// generalised as g(c*) (t_f / t_f,min)^4 and the spacecraft that bounds it.
fn exact_timing(
    profile: Profile,
    root_case: RootCase,
    (tf_min, tf4): (f64, f64),
    limiting: usize,
) -> Timing {
    let g_star = PulseEquation::new(profile.angle).g_star;
    Timing {
        k: g_star * (profile.duration / tf_min).powi(4),
        profile,
        root_case,
        tf_min,
        tf_min_recursion: tf_min,
        tf4,
        limiting: Some(limiting),
    }
}

/// t_f,min of the ACC bang-bang profile: 2 sqrt(phi-hat rho).
pub fn acc_tf_min(angle: f64, rho: f64) -> f64 {
    2.0 * (angle * rho).sqrt()
}

/// An ACC profile's timing (t_f,min has one closed form there, so all three agree).
pub fn acc_timing(angle: f64, tf: f64, tw: f64, rho: f64) -> Timing {
    let tf_min = acc_tf_min(angle, rho);
    Timing {
        profile: Profile::new(angle, tf, tw),
        k: (tf * tf / rho).powi(2),
        root_case: acc_case(tw, tf),
        tf_min,
        tf_min_recursion: tf_min,
        tf4: tf_min,
        limiting: None,
    }
}

/// The root case an ACC profile corresponds to: t_w < t_f / 2 is one pulse fraction below 1/2.
fn acc_case(tw: f64, tf: f64) -> RootCase {
    if tw >= 0.5 * tf * (1.0 - 1e-12) {
        RootCase::Double
    } else {
        RootCase::One
    }
}
