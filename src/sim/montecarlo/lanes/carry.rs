//! What a batch of lanes holds for the whole flight: each spacecraft's drawn truth in every lane,
//! and the state carried from rotation to rotation.

use super::super::super::closed_loop::FlightEnd;
use super::super::super::dispersion::RunErrors;
use super::super::super::engine::DryEvent;
use super::super::super::engine::pulses::PulseTally;
use super::super::super::model::Spacecraft;
use super::super::wide::{LANES, M3, Mask, V3, Wide};

/// One spacecraft's drawn truth (`engine::Truth`) in every lane.
pub(super) struct LaneTruth {
    pub(super) thrust_scale: Wide,
    /// Lanes with a misalignment, and its matrix (the identity elsewhere, never used there).
    pub(super) misaligned: Mask,
    pub(super) misalignment: M3,
    /// 1 / the true mass, as the scalar engine computes it.
    pub(super) inverse_mass: Wide,
    /// With a dry mass: the true dry mass (the true mass is this + fuel, `Truth::mass_with`).
    pub(super) dry_mass: Option<Wide>,
    /// gamma * burn-rate factor, negated: df/dt = burn * |T| (eq. 1).
    pub(super) burn: Wide,
}

impl LaneTruth {
    pub(super) fn new(sc: &Spacecraft, i: usize, errors: &[RunErrors]) -> Self {
        let mut t = LaneTruth {
            thrust_scale: Wide::ZERO,
            misaligned: Mask::NONE,
            misalignment: M3([[Wide::ZERO; 3]; 3]),
            inverse_mass: Wide::ZERO,
            dry_mass: sc.dry_mass.map(|_| Wide::ZERO),
            burn: Wide::ZERO,
        };
        for (l, e) in errors.iter().enumerate() {
            let truth = &e.truth[i];
            t.thrust_scale.0[l] = truth.thrust_scale;
            t.inverse_mass.0[l] = 1.0 / truth.mass;
            if let Some(dry) = &mut t.dry_mass {
                dry.0[l] = truth.mass;
            }
            // The scalar engine's -gamma * (burn_rate * factor) * |T|, left to right.
            t.burn.0[l] = -sc.gamma * (sc.burn_rate * truth.burn_rate);
            t.misaligned.set(l, truth.misalignment.is_some());
            let m = truth
                .misalignment
                .unwrap_or_else(nalgebra::Matrix3::identity);
            for r in 0..3 {
                for c in 0..3 {
                    t.misalignment.0[r][c].0[l] = m[(r, c)];
                }
            }
        }
        t
    }

    /// `Truth::delivered`: scaled, then rotated where misaligned.
    #[inline(always)]
    pub(super) fn delivered(&self, u: V3) -> V3 {
        let u = u * self.thrust_scale;
        if self.misaligned.all() {
            self.misalignment.mul(u)
        } else {
            V3::select(self.misaligned, self.misalignment.mul(u), u)
        }
    }
}

/// What a batch carries from rotation to rotation, per lane.
pub(super) struct Carry {
    pub(super) positions: Vec<V3>,
    pub(super) velocities: Vec<V3>,
    pub(super) fuel: Vec<Wide>,
    pub(super) point: Option<(V3, V3)>,
    pub(super) dry: Vec<Vec<DryEvent>>,
    pub(super) worst: Vec<Wide>,
    pub(super) pulses: [PulseTally; LANES],
}

impl Carry {
    pub(super) fn start(errors: &[RunErrors], n: usize) -> Self {
        let mut c = Carry {
            positions: vec![V3::ZERO; n],
            velocities: vec![V3::ZERO; n],
            fuel: vec![Wide::ZERO; n],
            point: None,
            dry: vec![Vec::new(); LANES],
            worst: vec![Wide::ZERO; n],
            pulses: [PulseTally::none(); LANES],
        };
        for (l, e) in errors.iter().enumerate() {
            for i in 0..n {
                c.positions[i].set_lane(l, &e.start.positions[i]);
                c.velocities[i].set_lane(l, &e.start.velocities[i]);
                c.fuel[i].0[l] = e.start.fuel[i];
            }
        }
        c
    }

    /// Lane `l` as the scalar flight's end.
    pub(super) fn end(&self, l: usize) -> FlightEnd {
        FlightEnd {
            positions: self.positions.iter().map(|p| p.lane(l)).collect(),
            velocities: self.velocities.iter().map(|v| v.lane(l)).collect(),
            fuel: self.fuel.iter().map(|f| f.0[l]).collect(),
            dry: self.dry[l].clone(),
            worst_tracking: self.worst.iter().map(|w| w.0[l].sqrt()).collect(),
            pulses: self.pulses[l],
        }
    }
}
