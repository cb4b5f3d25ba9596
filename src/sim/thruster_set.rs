//! One spacecraft's thrusters as the planner and the closed loop use them: the least-fuel
//! allocation (`thrusters`) and the faces of the set of forces they give together.
//!
//! That set is a zonotope, `{sum_j u_j d_j : 0 <= u_j <= max_j}`. Each face lies across a pair
//! of thruster directions, so its normal is one of their cross products; with the support
//! `h(a) = sum_j max_j max(0, a . d_j)` every such normal gives an inequality `a . F <= h(a)`,
//! and together they are the set exactly. A force is feasible, and a fraction of the capability
//! is used, by dot products instead of a linear programme (tested against the programme).

use nalgebra::Vector3;

use super::thrusters::{
    Allocation, LpError, Thruster, bounded_simplex_with_dual, columns_and_bounds,
};

/// A face's support below this part of the thrusters' summed thrust is zero: no thruster pushes
/// that way at all (a blocked side).
const BLOCKED: f64 = 1e-12;

/// A thruster whose direction's dot product with a dual vertex is within this of 1 lies on
/// the vertex's plane (the vertices are solved from three planes: round-off is ~1e-15).
const ON_PLANE: f64 = 1e-9;

/// Three unit directions whose triple product is below this are (nearly) in one plane: their
/// 3 x 3 split is left to the simplex.
const COPLANAR: f64 = 1e-9;

/// Directions whose cross product is shorter than this are parallel.
const PARALLEL: f64 = 1e-9;

/// Three directions whose determinant is below this meet at no vertex of the dual (their planes
/// are parallel to a line, or so nearly that the vertex would be far and ill-conditioned).
const DEGENERATE: f64 = 1e-9;

/// Sets of up to this many thrusters keep the dual's vertices (at most 2024); larger ones solve
/// the programme.
const MAX_VERTEX_THRUSTERS: usize = 24;

/// One face of the set of forces: `normal . F <= support` (N).
#[derive(Clone, Debug, PartialEq)]
pub struct Face {
    pub normal: Vector3<f64>,
    pub support: f64,
}

/// A spacecraft's thrusters, in its body frame.
#[derive(Clone, Debug, PartialEq)]
pub struct ThrusterSet {
    thrusters: Vec<Thruster>,
    columns: Vec<[f64; 3]>,
    upper: Vec<f64>,
    /// The programme's cost: one per thruster (the sum of thrusts).
    ones: Vec<f64>,
    faces: Vec<Face>,
    /// The programme's dual vertices `y` and `h(y) = sum_j U_j max(0, y . d_j - 1)`: the least
    /// summed thrust of a force the set can give is `max_y (y . F - h(y))` (empty: solve the
    /// programme instead).
    vertices: Vec<([f64; 3], f64)>,
    /// The summed largest thrusts (N): the scale of a face's support.
    total: f64,
}

impl ThrusterSet {
    /// The set of `thrusters` (at least one).
    pub fn new(thrusters: Vec<Thruster>) -> Self {
        let (columns, upper) = columns_and_bounds(&thrusters);
        let total = upper.iter().sum();
        let faces = face_normals(&thrusters)
            .into_iter()
            .map(|normal| Face {
                support: thrusters
                    .iter()
                    .map(|t| t.max_thrust * normal.dot(&t.direction).max(0.0))
                    .sum(),
                normal,
            })
            .collect();
        let vertices = dual_vertices(&thrusters);
        ThrusterSet {
            vertices,
            ones: vec![1.0; thrusters.len()],
            thrusters,
            columns,
            upper,
            faces,
            total,
        }
    }

    pub fn thrusters(&self) -> &[Thruster] {
        &self.thrusters
    }

    pub fn faces(&self) -> &[Face] {
        &self.faces
    }

    /// Whether no thruster pushes towards `face.normal`.
    pub fn is_blocked(&self, face: &Face) -> bool {
        face.support <= BLOCKED * self.total
    }

    /// The least summed thrust (N) that gives `force`, and a subgradient of it in the force
    /// (the programme's dual): the fuel rate is gamma times the sum.
    ///
    /// For a force the set can give, from the dual's vertices: the programme's dual is
    /// `max_y y . F - sum_j U_j max(0, y . d_j - 1)`, concave and piecewise linear in `y` with its
    /// pieces cut by the planes `y . d_j = 1`, so its maximum lies where three of them meet.
    /// Feasibility is the caller's (`capability_used` <= 1): outside the set this is no bound.
    pub fn least_thrust(&self, force: &Vector3<f64>) -> Result<(f64, Vector3<f64>), LpError> {
        match self.best_vertex(force) {
            Some((value, y)) => Ok((value.max(0.0), Vector3::from(y))),
            None => self.least_thrust_by_simplex(force),
        }
    }

    /// The least summed thrust by the simplex method, whatever the set's size.
    pub fn least_thrust_by_simplex(
        &self,
        force: &Vector3<f64>,
    ) -> Result<(f64, Vector3<f64>), LpError> {
        let (u, y) =
            bounded_simplex_with_dual(&self.columns, &self.upper, &self.ones, (*force).into())?;
        Ok((u.iter().sum(), Vector3::from(y)))
    }

    /// The least-fuel thrust of each thruster for `force`: from the dual's best vertex where it
    /// fixes the split ([`ThrusterSet::allocate_by_dual`]), else by the simplex method.
    pub fn allocate(&self, force: &Vector3<f64>) -> Result<Allocation, LpError> {
        if let Some(a) = self.allocate_by_dual(force) {
            return Ok(a);
        }
        self.allocate_by_simplex(force)
    }

    /// The split by complementary slackness at the dual's best vertex `y`: a thruster with
    /// `y . d_j > 1` at its largest thrust, one with `y . d_j < 1` off, and the three on the
    /// vertex's planes (`y . d_j = 1`) solved for the rest of the force. A split so found within
    /// the bounds is optimal (it and `y` meet the optimality conditions of the programme); None
    /// where it is not, or where the vertex lies on more or fewer than three planes (a
    /// degenerate vertex): the simplex decides those. About ten times faster than the simplex
    /// for six thrusters, without allocating its tableau.
    pub fn allocate_by_dual(&self, force: &Vector3<f64>) -> Option<Allocation> {
        let (_, y) = self.best_vertex(force)?;
        let y = Vector3::from(y);
        let mut thrusts = vec![0.0; self.thrusters.len()];
        let (mut rest, mut on, mut count) = (*force, [0usize; 3], 0);
        for (j, t) in self.thrusters.iter().enumerate() {
            let slope = y.dot(&t.direction);
            if (slope - 1.0).abs() <= ON_PLANE {
                *on.get_mut(count)? = j;
                count += 1;
            } else if slope > 1.0 {
                thrusts[j] = t.max_thrust;
                rest -= t.direction.into_inner() * t.max_thrust;
            }
        }
        if count != 3 {
            return None;
        }
        let u = solve3(on.map(|j| self.thrusters[j].direction.into_inner()), &rest)?;
        for (k, &j) in on.iter().enumerate() {
            let most = self.thrusters[j].max_thrust;
            let slack = 1e-9 * most;
            if !(-slack..=most + slack).contains(&u[k]) {
                return None;
            }
            thrusts[j] = u[k].clamp(0.0, most);
        }
        Some(Allocation {
            total: thrusts.iter().sum(),
            thrusts,
        })
    }

    /// The dual vertex that gives the least summed thrust of `force`, and that sum (None
    /// without vertices: a large or flat set).
    fn best_vertex(&self, force: &Vector3<f64>) -> Option<(f64, [f64; 3])> {
        let f: [f64; 3] = (*force).into();
        let mut best = (f64::NEG_INFINITY, [0.0; 3]);
        for (y, h) in &self.vertices {
            let value = y[0] * f[0] + y[1] * f[1] + y[2] * f[2] - h;
            if value > best.0 {
                best = (value, *y);
            }
        }
        (!self.vertices.is_empty()).then_some(best)
    }

    /// The least-fuel thrust of each thruster for `force`, by the simplex method.
    pub fn allocate_by_simplex(&self, force: &Vector3<f64>) -> Result<Allocation, LpError> {
        let (thrusts, _) =
            bounded_simplex_with_dual(&self.columns, &self.upper, &self.ones, (*force).into())?;
        Ok(Allocation {
            total: thrusts.iter().sum(),
            thrusts,
        })
    }

    /// The fraction of the capability `force` needs (the set's gauge: 1 on its boundary, infinite
    /// towards a blocked side), from the faces.
    pub fn capability_used(&self, force: &Vector3<f64>) -> f64 {
        let scale = force.norm();
        self.faces
            .iter()
            .map(|f| {
                let push = f.normal.dot(force);
                if push <= BLOCKED * scale {
                    0.0
                } else if self.is_blocked(f) {
                    f64::INFINITY
                } else {
                    push / f.support
                }
            })
            .fold(0.0, f64::max)
    }
}

/// Every face normal of the thrusters' zonotope, each once: the unit cross products of
/// non-parallel pairs; where the directions span only a plane or a line, also the normals within
/// it (the edges of the polygon, the ends of the segment) and across it.
fn face_normals(thrusters: &[Thruster]) -> Vec<Vector3<f64>> {
    let d: Vec<Vector3<f64>> = thrusters.iter().map(|t| t.direction.into_inner()).collect();
    let mut normals = Vec::new();
    let mut plane = None;
    for (j, a) in d.iter().enumerate() {
        for b in &d[j + 1..] {
            let n = a.cross(b);
            if n.norm() > PARALLEL {
                let n = n.normalize();
                normals.extend([n, -n]);
                plane.get_or_insert(n);
            }
        }
    }
    let spans_space = normals
        .iter()
        .any(|n| d.iter().any(|v| n.dot(v).abs() > PARALLEL));
    if spans_space {
        return distinct(normals);
    }
    distinct(flat_normals(&d, plane, normals))
}

/// The normals of a set of directions `d` within a plane (`plane`: its normal) or along a line
/// (`plane` None), added to `normals`: across it, then those of each direction within it.
fn flat_normals(
    d: &[Vector3<f64>],
    plane: Option<Vector3<f64>>,
    mut normals: Vec<Vector3<f64>>,
) -> Vec<Vector3<f64>> {
    let across = plane.unwrap_or_else(|| d[0].cross(&any_perpendicular(&d[0])).normalize());
    let sideways = across.cross(&d[0]).normalize();
    normals.extend([across, -across]);
    if plane.is_none() {
        normals.extend([sideways, -sideways, d[0], -d[0]]);
    } else {
        for v in d {
            let n = across.cross(v).normalize();
            normals.extend([n, -n]);
        }
    }
    normals
}

/// Where three planes `y . d_j = 1` meet, with `h(y)` there: every vertex of the dual, for a
/// set whose directions span space and that is small enough (none otherwise).
fn dual_vertices(thrusters: &[Thruster]) -> Vec<([f64; 3], f64)> {
    let n = thrusters.len();
    if n > MAX_VERTEX_THRUSTERS {
        return Vec::new();
    }
    let d: Vec<Vector3<f64>> = thrusters.iter().map(|t| t.direction.into_inner()).collect();
    let mut out = Vec::new();
    for a in 0..n {
        for b in a + 1..n {
            for c in b + 1..n {
                let m = nalgebra::Matrix3::from_rows(&[
                    d[a].transpose(),
                    d[b].transpose(),
                    d[c].transpose(),
                ]);
                if m.determinant().abs() < DEGENERATE {
                    continue;
                }
                let Some(y) = m.lu().solve(&Vector3::repeat(1.0)) else {
                    continue;
                };
                let h = thrusters
                    .iter()
                    .map(|t| t.max_thrust * (y.dot(&t.direction) - 1.0).max(0.0))
                    .sum();
                out.push((y.into(), h));
            }
        }
    }
    // Directions within a plane meet nowhere: the programme then.
    if out.is_empty() {
        return out;
    }
    // The dual at the origin is 0: the zero force costs nothing.
    out.push(([0.0; 3], 0.0));
    out
}

/// The normals without repeats (pairs of thrusters in one plane give the same face).
fn distinct(mut normals: Vec<Vector3<f64>>) -> Vec<Vector3<f64>> {
    normals.sort_unstable_by(|a, b| {
        a.x.total_cmp(&b.x)
            .then(a.y.total_cmp(&b.y))
            .then(a.z.total_cmp(&b.z))
    });
    let mut out: Vec<Vector3<f64>> = Vec::with_capacity(normals.len());
    for n in normals {
        if !out.iter().any(|m| (m - n).norm() <= PARALLEL) {
            out.push(n);
        }
    }
    out
}

/// A vector not parallel to `v`.
fn any_perpendicular(v: &Vector3<f64>) -> Vector3<f64> {
    if v.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    }
}

/// The coefficients `u` with `u[0] a + u[1] b + u[2] c = rest` for columns `[a, b, c]`, by
/// Cramer's rule on cross products (a 3 x 3 system, once per allocation: no pivoting needed
/// for unit directions that are not near a plane); None where they are.
fn solve3([a, b, c]: [Vector3<f64>; 3], rest: &Vector3<f64>) -> Option<Vector3<f64>> {
    let (bc, ca, ab) = (b.cross(&c), c.cross(&a), a.cross(&b));
    let det = a.dot(&bc);
    (det.abs() > COPLANAR).then(|| Vector3::new(rest.dot(&bc), rest.dot(&ca), rest.dot(&ab)) / det)
}
