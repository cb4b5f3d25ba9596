//! The formation projected on the plane perpendicular to the axis, and its construction.

use nalgebra::{Unit, Vector3};

use crate::sim::model::{Cost, Spacecraft};

/// An orthonormal basis (e1, e2) of the plane perpendicular to z.
pub fn plane_basis(axis: &Unit<Vector3<f64>>) -> (Vector3<f64>, Vector3<f64>) {
    let z = axis.into_inner();
    let helper = if z.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let e1 = (helper - z * z.dot(&helper)).normalize();
    let e2 = z.cross(&e1);
    (e1, e2)
}

/// The formation projected on the plane perpendicular to z, in structure-of-arrays form.
#[derive(Clone, Debug)]
pub struct PlanarFormation {
    /// Origin of the plane coordinates: the formation's centroid.
    pub origin: Vector3<f64>,
    pub axis: Unit<Vector3<f64>>,
    pub e1: Vector3<f64>,
    pub e2: Vector3<f64>,
    pub a: Vec<f64>,
    pub b: Vec<f64>,
    /// M_l / tau_l.
    pub weight: Vec<f64>,
    /// gamma_l M_l as the planner knows it (no fault factor).
    pub burn: Vec<f64>,
    /// f_l(t_0).
    pub fuel: Vec<f64>,
    /// q_l = gamma_l M_l / f_l(t_0) (0 for an empty tank): x_l = q_l ||d_l|| is the fraction of
    /// its tank a spacecraft burns per unit scale k.
    pub(super) burn_per_fuel: Vec<f64>,
    /// Some tank is empty at the start: the one-pass evaluation does not apply.
    pub(super) any_empty_tank: bool,
    /// sum (f_l(t_0) - mean) and sum (f_l(t_0) - mean)^2, for the pairwise term.
    pub(super) fuel_dev_initial: f64,
    pub(super) fuel_dev2_initial: f64,
    /// g_l = ln f_l(t_0) - C0 / S0 = ln p0_l - H0 (0 for an empty tank): the slope of the
    /// entropy in the fuel used (C0 = sum f0 ln f0, S0 = sum f0).
    pub(super) entropy_slope: Vec<f64>,
    pub(super) fuel_mean: f64,
    /// S0 = sum f_l(t_0).
    pub(super) fuel_total: f64,
    /// H0 = sum p0 ln p0 of the initial fuel (eq. 2's term before the rotation).
    pub(super) entropy_initial: f64,
}

impl PlanarFormation {
    pub fn new(spacecraft: &[Spacecraft], axis: &Unit<Vector3<f64>>) -> Self {
        let n = spacecraft.len().max(1) as f64;
        let origin = spacecraft
            .iter()
            .fold(Vector3::zeros(), |s, sc| s + sc.position)
            / n;
        let (e1, e2) = plane_basis(axis);
        let rel = |sc: &Spacecraft| sc.position - origin;
        let fuel: Vec<f64> = spacecraft.iter().map(|s| s.fuel).collect();
        let fuel_total = fuel.iter().sum::<f64>();
        let fuel_mean = fuel_total / n;
        let f_ln_f: f64 = fuel
            .iter()
            .map(|&f| if f > 0.0 { f * f.ln() } else { 0.0 })
            .sum();
        let (entropy_initial, mean_ln) = if fuel_total > 0.0 {
            (f_ln_f / fuel_total - fuel_total.ln(), f_ln_f / fuel_total)
        } else {
            (0.0, 0.0)
        };
        let burn: Vec<f64> = spacecraft.iter().map(|s| s.gamma * s.mass).collect();
        let burn_per_fuel = burn
            .iter()
            .zip(&fuel)
            .map(|(&s, &f)| if f > 0.0 { s / f } else { 0.0 })
            .collect();
        PlanarFormation {
            origin,
            axis: *axis,
            e1,
            e2,
            a: spacecraft.iter().map(|s| rel(s).dot(&e1)).collect(),
            b: spacecraft.iter().map(|s| rel(s).dot(&e2)).collect(),
            weight: spacecraft
                .iter()
                .map(|s| s.inverse_acceleration())
                .collect(),
            burn,
            entropy_slope: fuel
                .iter()
                .map(|&f| if f > 0.0 { f.ln() - mean_ln } else { 0.0 })
                .collect(),
            burn_per_fuel,
            any_empty_tank: fuel.iter().any(|&f| f <= 0.0),
            fuel_dev_initial: fuel.iter().map(|&f| f - fuel_mean).sum(),
            fuel_dev2_initial: fuel
                .iter()
                .map(|&f| (f - fuel_mean) * (f - fuel_mean))
                .sum(),
            fuel,
            fuel_mean,
            fuel_total,
            entropy_initial,
        }
    }

    pub fn len(&self) -> usize {
        self.a.len()
    }

    pub fn is_empty(&self) -> bool {
        self.a.is_empty()
    }

    /// The point r_R = origin + u e1 + v e2: on the axis, the one nearest the centroid.
    pub fn point(&self, uv: [f64; 2]) -> Vector3<f64> {
        self.origin + self.e1 * uv[0] + self.e2 * uv[1]
    }

    /// Plane coordinates of a point (its projection).
    pub fn coordinates(&self, p: &Vector3<f64>) -> [f64; 2] {
        let r = p - self.origin;
        [r.dot(&self.e1), r.dot(&self.e2)]
    }

    /// The per-spacecraft arrays one evaluation of J reads from memory for a long formation with
    /// no empty tank (the one-pass path): what the benchmark's floor reads.
    pub fn arrays_read(&self, cost: Cost) -> Vec<&[f64]> {
        let mut arrays: Vec<&[f64]> = vec![
            &self.a,
            &self.b,
            &self.weight,
            &self.burn_per_fuel,
            &self.fuel,
        ];
        if cost == Cost::Entropy {
            arrays.push(&self.entropy_slope);
        }
        arrays
    }

    /// H0 = sum p0 ln p0, the entropy term of the initial fuel (0 when every tank is empty).
    pub fn initial_entropy(&self) -> f64 {
        self.entropy_initial
    }

    /// The centre of inverse fuel mass (eq. 17), in plane coordinates. Empty tanks pull it onto
    /// themselves (the limit of 1/f -> infinity).
    pub fn centre_of_inverse_fuel_mass(&self) -> [f64; 2] {
        let empty: Vec<usize> = (0..self.len()).filter(|&i| self.fuel[i] <= 0.0).collect();
        let (mut su, mut sv, mut sw) = (0.0, 0.0, 0.0);
        if empty.is_empty() {
            for i in 0..self.len() {
                let w = 1.0 / self.fuel[i];
                su += w * self.a[i];
                sv += w * self.b[i];
                sw += w;
            }
        } else {
            for &i in &empty {
                su += self.a[i];
                sv += self.b[i];
                sw += 1.0;
            }
        }
        [su / sw, sv / sw]
    }
}
