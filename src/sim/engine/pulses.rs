//! Thrusters that are on or off (a `minimum_impulse_bit`): a sampled controller decides once
//! per control period, turning each thruster's allocated thrust into one pulse at full thrust
//! from the decision on. An impulse below the bit is not fired but carried to the next period,
//! so none is lost; a pulse longer than the period fires the whole period and carries the rest.
//!
//! The controller decides at the start of an integration step, so a period is a whole number
//! of steps. Over a step each thruster contributes its mean thrust (its on-time within the
//! step times its thrust, over the step): the impulse of every pulse is exact, and a pulse that
//! ends inside a step moves the spacecraft by at most a step's share of it.

use nalgebra::Vector3;

use super::body::along;
use crate::sim::model::Spacecraft;
use crate::sim::thrusters::Thruster;

/// How many pulses a flight fired, and how often an impulse below the bit waited instead.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PulseTally {
    pub fired: usize,
    /// Decisions whose impulse, though above zero, stayed below the minimum impulse bit.
    pub carried: usize,
    /// The shortest pulse fired (s); infinite before the first.
    pub shortest: f64,
}

impl PulseTally {
    pub fn none() -> Self {
        PulseTally {
            fired: 0,
            carried: 0,
            shortest: f64::INFINITY,
        }
    }

    /// Both tallies together.
    pub fn add(&mut self, other: &PulseTally) {
        self.fired += other.fired;
        self.carried += other.carried;
        self.shortest = self.shortest.min(other.shortest);
    }
}

/// One thruster's valve: open from `from` to `to` (local time) at `thrust` (N), and the
/// impulse it still owes (N s).
#[derive(Clone, Copy, Debug, Default)]
struct Valve {
    from: f64,
    to: f64,
    thrust: f64,
    carry: f64,
}

impl Valve {
    /// This valve's mean thrust over the step [t, t + dt].
    fn mean(&self, t: f64, dt: f64) -> f64 {
        // Open throughout: the thrust itself, not a ratio that round-off would move each step
        // (so that a steady valve leaves its spacecraft's force as it was).
        if self.from <= t && self.to >= t + dt {
            return self.thrust;
        }
        let open = (self.to.min(t + dt) - self.from.max(t)).max(0.0);
        self.thrust * open / dt
    }
}

/// The valves of every spacecraft with on/off thrusters, and when the controller next decides.
pub(crate) struct Pulses {
    period: f64,
    /// Local time of the next decision.
    next: f64,
    /// Per spacecraft its valves (None: its thrusters throttle, commanded at every stage).
    valves: Vec<Option<Vec<Valve>>>,
    /// Per spacecraft, the body directions its thrusters truly push along.
    directions: Vec<Vec<Vector3<f64>>>,
    /// Per spacecraft, each thruster's mean thrust over the current step (N).
    means: Vec<Vec<f64>>,
    /// Per spacecraft, the current step's mean force (body frame, N) and summed thrust (N).
    forces: Vec<(Vector3<f64>, f64)>,
    /// Per spacecraft, the local time up to which none of its valves shuts (its means stay as
    /// they are) (minus infinity: decided since the last step).
    quiet_until: Vec<f64>,
    pub tally: PulseTally,
}

/// Whether any of `thrusters` is on or off.
pub fn pulsed(thrusters: &[Thruster]) -> bool {
    thrusters.iter().any(|t| t.minimum_impulse_bit.is_some())
}

/// Whether any of `spacecraft` has a thruster that is on or off.
pub fn flies_pulses(spacecraft: &[Spacecraft]) -> bool {
    spacecraft
        .iter()
        .any(|s| s.thrusters.as_ref().is_some_and(|t| pulsed(t.thrusters())))
}

impl Pulses {
    /// The valves of `spacecraft` decided every `period` seconds, their thrusters pushing along
    /// `truly` (per spacecraft, each thruster's true direction; None: as built); None where no
    /// thruster is on or off. A spacecraft with one on/off thruster is controlled in periods as
    /// a whole: its throttled thrusters hold their allocated thrust through the period.
    pub fn new(
        spacecraft: &[Spacecraft],
        period: f64,
        truly: Option<&[Vec<Vector3<f64>>]>,
    ) -> Option<Self> {
        let valves: Vec<Option<Vec<Valve>>> = spacecraft
            .iter()
            .map(|s| {
                let set = s.thrusters.as_ref()?;
                pulsed(set.thrusters()).then(|| vec![Valve::default(); set.thrusters().len()])
            })
            .collect();
        let directions = spacecraft
            .iter()
            .enumerate()
            .map(|(i, s)| match (truly, &s.thrusters) {
                (Some(t), _) => t[i].clone(),
                (None, Some(set)) => set.thrusters().iter().map(|t| *t.direction).collect(),
                (None, None) => Vec::new(),
            })
            .collect();
        valves.iter().any(Option::is_some).then(|| Pulses {
            period,
            next: 0.0,
            directions,
            forces: vec![(Vector3::zeros(), 0.0); spacecraft.len()],
            means: valves
                .iter()
                .map(|v| vec![0.0; v.as_ref().map_or(0, Vec::len)])
                .collect(),
            valves,
            quiet_until: vec![f64::NEG_INFINITY; spacecraft.len()],
            tally: PulseTally::none(),
        })
    }

    /// Whether the controller decides at the step starting at `t`.
    pub fn decides_at(&self, t: f64, dt: f64) -> bool {
        // Half a step of slack: the step starts are sums of dt, not exact multiples.
        t + 0.5 * dt >= self.next
    }

    /// Whether spacecraft `i` has valves.
    pub fn has_valves(&self, i: usize) -> bool {
        matches!(self.valves.get(i), Some(Some(_)))
    }

    /// Opens the valves of spacecraft `i` for the period from `t` (steps of `dt`), given each
    /// thruster's allocated thrust (N) in `thrusts`.
    pub fn decide(
        &mut self,
        i: usize,
        thrusters: &[Thruster],
        thrusts: &[f64],
        (t, dt): (f64, f64),
    ) {
        let hold = self.hold(dt);
        let Some(Some(valves)) = self.valves.get_mut(i) else {
            return;
        };
        self.quiet_until[i] = f64::NEG_INFINITY;
        for ((v, thruster), &u) in valves.iter_mut().zip(thrusters).zip(thrusts) {
            let owed = u.max(0.0) * hold + v.carry;
            let (on, carry) = match thruster.minimum_impulse_bit {
                None => ((u.max(0.0), hold), 0.0),
                Some(bit) if owed >= bit && owed > 0.0 => {
                    let f = thruster.max_thrust;
                    let on = (owed / f).min(hold);
                    self.tally.fired += 1;
                    self.tally.shortest = self.tally.shortest.min(on);
                    ((f, on), owed - f * on)
                }
                Some(_) => {
                    self.tally.carried += usize::from(owed > 0.0);
                    ((0.0, 0.0), owed)
                }
            };
            *v = Valve {
                from: t,
                to: t + on.1,
                thrust: on.0,
                carry,
            };
        }
    }

    /// The decisions at `t` are made: the next comes a period later.
    pub fn decided(&mut self, t: f64, dt: f64) {
        self.next = t + self.hold(dt);
    }

    /// The period as a whole number of steps (at least one).
    fn hold(&self, dt: f64) -> f64 {
        let steps = (self.period / dt - 1e-9).ceil().max(1.0);
        steps * dt
    }

    /// Each valve's mean thrust over the step [t, t + dt], and each spacecraft's force; whether
    /// any force changed since the last step (most steps of a period change none).
    pub fn step(&mut self, t: f64, dt: f64) -> bool {
        let each = self
            .valves
            .iter()
            .zip(&mut self.means)
            .zip(&self.directions);
        let mut any = false;
        for ((((valves, means), directions), force), quiet) in
            each.zip(&mut self.forces).zip(&mut self.quiet_until)
        {
            // Valves open throughout stay so up to the first one's shutting; shut ones stay
            // shut (minus infinity: just decided).
            let Some(valves) = valves.as_ref().filter(|_| t + dt > *quiet) else {
                continue;
            };
            let mut moved = false;
            *quiet = f64::INFINITY;
            for (m, v) in means.iter_mut().zip(valves) {
                let mean = if v.to <= t {
                    0.0
                } else {
                    *quiet = quiet.min(v.to);
                    v.mean(t, dt)
                };
                moved |= mean != *m;
                *m = mean;
            }
            if moved {
                *force = along(means, directions.iter().copied());
            }
            any |= moved;
        }
        any
    }

    /// Spacecraft `i`'s mean force over the current step (body frame, N) and its thrusters'
    /// summed thrust (None: it throttles).
    #[inline(always)]
    pub fn force(&self, i: usize) -> Option<(Vector3<f64>, f64)> {
        self.has_valves(i).then(|| self.forces[i])
    }

    #[cfg(test)]
    fn means(&self, i: usize) -> Option<&[f64]> {
        self.has_valves(i).then(|| &self.means[i][..])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Unit;

    fn thruster(bit: Option<f64>) -> Thruster {
        Thruster {
            direction: Unit::new_normalize(Vector3::x()),
            max_thrust: 1e-3,
            minimum_impulse_bit: bit,
        }
    }

    fn pulses(bit: Option<f64>) -> (Pulses, Vec<Thruster>) {
        let set = vec![thruster(bit)];
        let p = Pulses {
            period: 10.0,
            next: 0.0,
            valves: vec![Some(vec![Valve::default()])],
            directions: vec![vec![Vector3::x()]],
            means: vec![vec![0.0]],
            forces: vec![(Vector3::zeros(), 0.0)],
            quiet_until: vec![f64::NEG_INFINITY],
            tally: PulseTally::none(),
        };
        (p, set)
    }

    /// The impulse of a period is its allocated thrust times the period, fired from its start.
    #[test]
    fn a_pulse_gives_the_periods_impulse_at_full_thrust() {
        let (mut p, set) = pulses(Some(1e-4));
        p.decide(0, &set, &[2.5e-4], (0.0, 0.5));
        let means: Vec<f64> = (0..20)
            .map(|k| {
                p.step(k as f64 * 0.5, 0.5);
                p.means(0).unwrap()[0]
            })
            .collect();
        let impulse: f64 = means.iter().map(|m| m * 0.5).sum();
        assert!((impulse - 2.5e-3).abs() < 1e-15, "{impulse}");
        assert_eq!(means[0], 1e-3, "on at full thrust");
        assert_eq!(means[5], 0.0, "off after 2.5 s");
        assert_eq!(p.tally.fired, 1);
        assert_eq!(p.tally.shortest, 2.5);
    }

    /// Below the bit nothing fires, and the impulse waits until the sum reaches the bit.
    #[test]
    fn an_impulse_below_the_bit_is_carried_not_lost() {
        let (mut p, set) = pulses(Some(1e-3));
        let (mut fired, mut periods) = (0.0, 0);
        for k in 0..4 {
            p.decide(0, &set, &[4e-5], (10.0 * k as f64, 1.0));
            for s in 0..10 {
                p.step(10.0 * k as f64 + s as f64, 1.0);
                fired += p.means(0).unwrap()[0];
            }
            periods += 1;
        }
        // 4e-4 N s owed per period: the third fires 1.2e-3 N s.
        assert_eq!(periods, 4);
        assert!((fired - 1.2e-3).abs() < 1e-15, "{fired}");
        // Carried in the first, second and fourth; the fourth's waits.
        assert_eq!(p.tally.carried, 3);
        assert_eq!(p.tally.fired, 1);
        assert!((p.valves[0].as_ref().unwrap()[0].carry - 4e-4).abs() < 1e-15);
    }

    /// A throttled thruster of a pulsed spacecraft holds its thrust through the period.
    #[test]
    fn a_throttled_thruster_holds_its_thrust() {
        let (mut p, set) = pulses(None);
        p.decide(0, &set, &[3e-4], (0.0, 0.3));
        p.step(9.6, 0.3);
        assert!((p.means(0).unwrap()[0] - 3e-4).abs() < 1e-18);
        assert_eq!(p.tally.fired, 0);
    }

    /// A period that is not a whole number of steps lasts the next whole number.
    #[test]
    fn the_period_is_whole_steps() {
        let (mut p, _) = pulses(None);
        p.decided(0.0, 3.0);
        assert!(!p.decides_at(9.0, 3.0));
        assert!(p.decides_at(12.0, 3.0));
        assert_eq!(p.hold(2.5), 10.0);
        assert_eq!(p.hold(20.0), 20.0);
    }
}
