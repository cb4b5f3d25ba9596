//! Thrusters fixed in a spacecraft's body, and the least-fuel allocation of a force among them
//! (JGCD assumption 2, "the thrusters together push in any direction", relaxed).
//!
//! The allocation is a linear programme: minimise the sum of the thrusts `u_j` subject to
//! `sum_j u_j d_j = F` and `0 <= u_j <= max_thrust_j`. It is solved exactly, by the simplex
//! method with bounded variables (two phases, Bland's rule, so it ends in a finite number of
//! pivots): an optimal vertex, not a penalty or an iteration stopped early. The fuel rate is
//! `gamma` times the sum.

use nalgebra::{Unit, Vector3};

/// One thruster: the direction it pushes the spacecraft, in the body frame, and its largest
/// thrust.
#[derive(Clone, Debug, PartialEq)]
pub struct Thruster {
    pub direction: Unit<Vector3<f64>>,
    /// N.
    pub max_thrust: f64,
    /// N s: with it the thruster is on or off, firing pulses of at least this impulse.
    pub minimum_impulse_bit: Option<f64>,
}

impl Thruster {
    /// Six thrusters of `max_thrust` (N), one along each body axis each way: the set whose least
    /// summed thrust is the 1-norm of the force in body axes.
    ///
    /// ```
    /// use pivot::sim::thrusters::Thruster;
    /// let six = Thruster::along_body_axes(1e-2);
    /// assert_eq!(six.len(), 6);
    /// assert_eq!(six[1].direction.into_inner(), -nalgebra::Vector3::x());
    /// ```
    pub fn along_body_axes(max_thrust: f64) -> Vec<Thruster> {
        [Vector3::x(), Vector3::y(), Vector3::z()]
            .iter()
            .flat_map(|a| [*a, -a])
            .map(|d| Thruster {
                direction: Unit::new_normalize(d),
                max_thrust,
                minimum_impulse_bit: None,
            })
            .collect()
    }

    /// Twelve throttled thrusters, two on each face of a cube, a face's two tilted by `cant`
    /// (rad) either way from its axis about a line across the face that lies in no body plane
    /// (the axis crossed with (0.3, 0.5, 0.7)): a canted layout with no thruster along a body
    /// axis, the planner's bench case (each thruster has its opposite, so the set is
    /// symmetric).
    ///
    /// ```
    /// use pivot::sim::thrusters::Thruster;
    /// let twelve = Thruster::canted_pairs(20f64.to_radians(), 350e-6);
    /// assert_eq!(twelve.len(), 12);
    /// let along_x = twelve[0].direction.x;
    /// assert!((along_x - 20f64.to_radians().cos()).abs() < 1e-15);
    /// ```
    pub fn canted_pairs(cant: f64, max_thrust: f64) -> Vec<Thruster> {
        let mut twelve = Vec::with_capacity(12);
        for axis in [Vector3::x(), Vector3::y(), Vector3::z()] {
            let side = axis.cross(&Vector3::new(0.3, 0.5, 0.7)).normalize();
            for sign in [1.0, -1.0] {
                for tilt in [1.0, -1.0] {
                    twelve.push(Thruster {
                        direction: Unit::new_normalize(
                            axis * sign * cant.cos() + side * tilt * cant.sin(),
                        ),
                        max_thrust,
                        minimum_impulse_bit: None,
                    });
                }
            }
        }
        twelve
    }
}

/// The least-fuel thrusts (N, one per thruster, in order) that give a force, and their sum.
#[derive(Clone, Debug, PartialEq)]
pub struct Allocation {
    pub thrusts: Vec<f64>,
    pub total: f64,
}

/// Why the simplex found no vertex.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum LpError {
    /// No thrusts within their bounds give the force.
    #[error("the thrusters cannot give this force")]
    Infeasible,
    /// The objective has no bound (only with an unbounded column).
    #[error("the objective is unbounded")]
    Unbounded,
}

/// The least-fuel allocation of `force` (N, body frame) among `thrusters`; Infeasible where the
/// force lies outside what they can give together.
///
/// ```
/// # use nalgebra::{Unit, Vector3};
/// # use pivot::sim::thrusters::{Thruster, allocate};
/// // Six thrusters along the body axes: the least sum of thrusts is the force's 1-norm.
/// let axes = [Vector3::x(), -Vector3::x(), Vector3::y(), -Vector3::y(), Vector3::z(), -Vector3::z()];
/// let six: Vec<Thruster> = axes.iter().map(|d| Thruster {
///     direction: Unit::new_normalize(*d), max_thrust: 1e-3, minimum_impulse_bit: None,
/// }).collect();
/// let a = allocate(&six, &Vector3::new(3e-4, -2e-4, 1e-4)).unwrap();
/// assert!((a.total - 6e-4).abs() < 1e-18);
/// ```
pub fn allocate(thrusters: &[Thruster], force: &Vector3<f64>) -> Result<Allocation, LpError> {
    let (columns, upper) = columns_and_bounds(thrusters);
    let cost = vec![1.0; thrusters.len()];
    let (thrusts, _) = bounded_simplex_with_dual(&columns, &upper, &cost, (*force).into())?;
    Ok(Allocation {
        total: thrusts.iter().sum(),
        thrusts,
    })
}

/// The fraction of the thrusters' capability that `force` needs: the least `lambda` with the
/// force inside `lambda` times the set they can give (the gauge of that set; 1 on its boundary,
/// above 1 outside it, infinite where no combination of them pushes that way at all).
pub fn capability_used(thrusters: &[Thruster], force: &Vector3<f64>) -> f64 {
    if force.norm() == 0.0 {
        return 0.0;
    }
    // Maximise s subject to sum u_j d_j - s F = 0, 0 <= u_j <= max_j: lambda = 1 / s.
    let (mut columns, mut upper) = columns_and_bounds(thrusters);
    columns.push((-force).into());
    upper.push(f64::INFINITY);
    let mut cost = vec![0.0; thrusters.len()];
    cost.push(-1.0);
    match bounded_simplex(&columns, &upper, &cost, [0.0; 3]) {
        Ok(x) if x[thrusters.len()] > 0.0 => 1.0 / x[thrusters.len()],
        _ => f64::INFINITY,
    }
}

/// The thrusters as the programme's columns (their directions) and upper bounds.
pub(super) fn columns_and_bounds(thrusters: &[Thruster]) -> (Vec<[f64; 3]>, Vec<f64>) {
    thrusters
        .iter()
        .map(|t| (<[f64; 3]>::from(t.direction.into_inner()), t.max_thrust))
        .unzip()
}

/// Where a non-basic column sits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Bound {
    Lower,
    Upper,
}

/// The tableau of the bounded simplex with three rows: `b_inv_a` (rows x columns, row-major) is
/// B^-1 A, `values` the basic variables' values, `basic` their columns.
struct Tableau {
    cols: usize,
    b_inv_a: Vec<f64>,
    values: [f64; 3],
    basic: [usize; 3],
    status: Vec<Option<Bound>>,
    upper: Vec<f64>,
    /// The sign each row was multiplied by so that its right side is >= 0.
    signs: [f64; 3],
}

/// Minimises `cost . x` subject to `sum_j x_j columns_j = b`, `0 <= x_j <= upper_j` (an upper
/// bound may be infinite), exactly: phase 1 from the artificial basis, then phase 2.
pub fn bounded_simplex(
    columns: &[[f64; 3]],
    upper: &[f64],
    cost: &[f64],
    b: [f64; 3],
) -> Result<Vec<f64>, LpError> {
    bounded_simplex_with_dual(columns, upper, cost, b).map(|(x, _)| x)
}

/// [`bounded_simplex`], with the optimal dual `y = c_B B^-1` of the three rows: the least cost
/// as a function of `b` lies above the plane through `b` with slope `y` (LP duality), so `y` is
/// a subgradient of it there.
pub fn bounded_simplex_with_dual(
    columns: &[[f64; 3]],
    upper: &[f64],
    cost: &[f64],
    b: [f64; 3],
) -> Result<(Vec<f64>, [f64; 3]), LpError> {
    let n = columns.len();
    let scale = b
        .iter()
        .chain(upper.iter().filter(|u| u.is_finite()))
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    let mut t = Tableau::artificial(columns, upper, b);
    // Phase 1: the artificials' sum to zero.
    let mut phase1 = vec![0.0; n + 3];
    phase1[n..].iter_mut().for_each(|c| *c = 1.0);
    t.optimise(&phase1)?;
    let infeasibility: f64 = (0..3)
        .filter(|&i| t.basic[i] >= n)
        .map(|i| t.values[i])
        .sum();
    if infeasibility > 1e-9 * scale.max(f64::MIN_POSITIVE) {
        return Err(LpError::Infeasible);
    }
    // Phase 2: the artificials held at zero.
    t.upper[n..].iter_mut().for_each(|u| *u = 0.0);
    let mut phase2 = cost.to_vec();
    phase2.extend([0.0; 3]);
    t.optimise(&phase2)?;
    Ok((t.solution(n), t.dual(&phase2)))
}

impl Tableau {
    /// The first basis: one artificial per row, each row signed so that its right side is >= 0.
    fn artificial(columns: &[[f64; 3]], upper: &[f64], b: [f64; 3]) -> Self {
        let n = columns.len();
        let cols = n + 3;
        let mut b_inv_a = vec![0.0; 3 * cols];
        let mut values = [0.0; 3];
        let mut signs = [1.0; 3];
        for i in 0..3 {
            let sign = if b[i] < 0.0 { -1.0 } else { 1.0 };
            signs[i] = sign;
            for (j, c) in columns.iter().enumerate() {
                b_inv_a[i * cols + j] = sign * c[i];
            }
            b_inv_a[i * cols + n + i] = 1.0;
            values[i] = sign * b[i];
        }
        let mut status = vec![Some(Bound::Lower); cols];
        status[n..].iter_mut().for_each(|s| *s = None);
        let mut up = upper.to_vec();
        up.extend([f64::INFINITY; 3]);
        Tableau {
            cols,
            b_inv_a,
            values,
            basic: [n, n + 1, n + 2],
            status,
            upper: up,
            signs,
        }
    }

    /// The dual of the rows at the current basis: the artificial columns hold B^-1 of the
    /// signed rows, so `y_k = sign_k sum_i c_(basic i) (B^-1)_(i,k)`.
    fn dual(&self, cost: &[f64]) -> [f64; 3] {
        let n = self.cols - 3;
        std::array::from_fn(|k| {
            self.signs[k]
                * (0..3)
                    .map(|i| cost[self.basic[i]] * self.at(i, n + k))
                    .sum::<f64>()
        })
    }

    fn at(&self, i: usize, j: usize) -> f64 {
        self.b_inv_a[i * self.cols + j]
    }

    /// Simplex iterations on `cost` until no non-basic column improves it (Bland's rule: the
    /// first improving column enters, ties in the ratio test leave by the lowest basic column).
    fn optimise(&mut self, cost: &[f64]) -> Result<(), LpError> {
        // Bland's rule visits no basis twice; the bound is a guard, far above any real count.
        let limit = 1000 * self.cols;
        for _ in 0..limit {
            let Some((j, dir)) = self.entering(cost) else {
                return Ok(());
            };
            self.step(j, dir)?;
        }
        Ok(())
    }

    /// The first non-basic column whose move off its bound lowers the cost, and the direction
    /// (+1: up from its lower bound, -1: down from its upper one).
    fn entering(&self, cost: &[f64]) -> Option<(usize, f64)> {
        // Reduced costs are differences of costs of order 1: a tolerance of 1e-12 on them.
        const REDUCED: f64 = 1e-12;
        (0..self.cols).find_map(|j| {
            let status = self.status[j]?;
            // A column with no room (an artificial of phase 2) is fixed at zero.
            if self.upper[j] <= 0.0 {
                return None;
            }
            let reduced = cost[j]
                - (0..3)
                    .map(|i| cost[self.basic[i]] * self.at(i, j))
                    .sum::<f64>();
            match status {
                Bound::Lower if reduced < -REDUCED => Some((j, 1.0)),
                Bound::Upper if reduced > REDUCED => Some((j, -1.0)),
                _ => None,
            }
        })
    }

    /// Moves column `j` in direction `dir` as far as the bounds allow: a bound flip, or a pivot
    /// where a basic variable reaches one of its bounds first.
    fn step(&mut self, j: usize, dir: f64) -> Result<(), LpError> {
        let mut theta = self.upper[j];
        let mut leave: Option<(usize, Bound)> = None;
        // Entries below this part of the column's largest are round-off, not a pivot.
        let pivot_tol = 1e-11 * (0..3).map(|i| self.at(i, j).abs()).fold(0.0, f64::max);
        for i in 0..3 {
            let alpha = self.at(i, j) * dir;
            let (limit, bound) = if alpha > pivot_tol {
                (self.values[i] / alpha, Bound::Lower)
            } else if alpha < -pivot_tol && self.upper[self.basic[i]].is_finite() {
                (
                    (self.upper[self.basic[i]] - self.values[i]) / -alpha,
                    Bound::Upper,
                )
            } else {
                continue;
            };
            let limit = limit.max(0.0);
            let better = match leave {
                None => limit < theta,
                Some((r, _)) => limit < theta || (limit == theta && self.basic[i] < self.basic[r]),
            };
            if better {
                theta = limit;
                leave = Some((i, bound));
            }
        }
        if theta.is_infinite() {
            return Err(LpError::Unbounded);
        }
        for i in 0..3 {
            self.values[i] -= self.at(i, j) * dir * theta;
        }
        let Some((r, bound)) = leave else {
            self.status[j] = Some(if dir > 0.0 {
                Bound::Upper
            } else {
                Bound::Lower
            });
            return Ok(());
        };
        let entering_value = if dir > 0.0 {
            theta
        } else {
            self.upper[j] - theta
        };
        let leaving = self.basic[r];
        self.status[leaving] = Some(bound);
        self.status[j] = None;
        self.basic[r] = j;
        self.values[r] = entering_value;
        self.pivot(r, j);
        Ok(())
    }

    /// Gauss-Jordan on the pivot (r, j): column j becomes the r-th unit vector.
    fn pivot(&mut self, r: usize, j: usize) {
        let cols = self.cols;
        let p = self.at(r, j);
        for c in 0..cols {
            self.b_inv_a[r * cols + c] /= p;
        }
        for i in (0..3).filter(|&i| i != r) {
            let f = self.at(i, j);
            if f != 0.0 {
                for c in 0..cols {
                    self.b_inv_a[i * cols + c] -= f * self.b_inv_a[r * cols + c];
                }
            }
        }
    }

    /// The structural variables' values, each within its bounds.
    fn solution(&self, n: usize) -> Vec<f64> {
        let mut x: Vec<f64> = (0..n)
            .map(|j| match self.status[j] {
                Some(Bound::Upper) => self.upper[j],
                _ => 0.0,
            })
            .collect();
        for i in 0..3 {
            if self.basic[i] < n {
                let j = self.basic[i];
                x[j] = self.values[i].clamp(0.0, self.upper[j]);
            }
        }
        x
    }
}
