//! The set of forces a spacecraft's thrusters give together (its faces) and the least summed
//! thrust of a force (the dual's vertices, or the simplex method).

use nalgebra::Vector3;

use crate::sim::thrusters::{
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

/// The largest `|normal| / support` of `faces` (1/N; infinite where a support is not
/// positive): a force of size F meets no face's bound beyond F times it.
pub(super) fn reach_of(faces: &[Face]) -> f64 {
    faces
        .iter()
        .map(|f| {
            if f.support > 0.0 {
                f.normal.norm() / f.support
            } else {
                f64::INFINITY
            }
        })
        .fold(0.0, f64::max)
}

/// A spacecraft's thrusters, in its body frame.
#[derive(Clone, PartialEq)]
pub struct ThrusterSet {
    thrusters: Vec<Thruster>,
    columns: Vec<[f64; 3]>,
    upper: Vec<f64>,
    /// The programme's cost: one per thruster (the sum of thrusts).
    ones: Vec<f64>,
    pub(super) faces: Vec<Face>,
    /// The programme's dual vertices `y` and `h(y) = sum_j U_j max(0, y . d_j - 1)`: the least
    /// summed thrust of a force the set can give is `max_y (y . F - h(y))` (empty: solve the
    /// programme instead),
    /// [`VERTEX_LANES`] to a block by coordinate, in the order `dual_vertices` makes them (the
    /// last block padded with vertices that never win).
    pub(super) vertex_blocks: Vec<VertexBlock>,
    /// The summed largest thrusts (N): the scale of a face's support.
    pub(super) total: f64,
    /// [`reach_of`] the faces.
    reach: f64,
}

/// The thrusters alone: the rest is made from them. A Monte Carlo job's fingerprint is made from
/// the scene's `Debug` text, which so changes with the hardware, not with how a build keeps its
/// faces and vertices.
impl std::fmt::Debug for ThrusterSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ThrusterSet")
            .field("thrusters", &self.thrusters)
            .finish_non_exhaustive()
    }
}

impl ThrusterSet {
    /// The set of `thrusters` (at least one).
    pub fn new(thrusters: Vec<Thruster>) -> Self {
        let (columns, upper) = columns_and_bounds(&thrusters);
        let total = upper.iter().sum();
        let faces: Vec<Face> = face_normals(&thrusters)
            .into_iter()
            .map(|normal| Face {
                support: thrusters
                    .iter()
                    .map(|t| t.max_thrust * normal.dot(&t.direction).max(0.0))
                    .sum(),
                normal,
            })
            .collect();
        ThrusterSet {
            reach: reach_of(&faces),
            vertex_blocks: vertex_blocks(&dual_vertices(&thrusters)),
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

    /// [`reach_of`] the set's faces.
    pub fn reach(&self) -> f64 {
        self.reach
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
    /// without vertices: a large or flat set). The first of equal values, as a loop over the
    /// vertices in order finds it (`best_in_blocks`).
    fn best_vertex(&self, force: &Vector3<f64>) -> Option<(f64, [f64; 3])> {
        best_vertex_of(&self.vertex_blocks, force)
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

/// Vertices searched side by side: the search's loop over a block's lanes compiles to SIMD.
const VERTEX_LANES: usize = 4;

/// [`VERTEX_LANES`] dual vertices by coordinate: `y[i][l]` is coordinate i of lane l's vertex.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct VertexBlock {
    y: [[f64; VERTEX_LANES]; 3],
    pub(super) h: [f64; VERTEX_LANES],
}

impl VertexBlock {
    /// Lane `l`'s `y . f - h`, in the order of a vertex's own dot product.
    #[inline(always)]
    fn value(&self, l: usize, f: [f64; 3]) -> f64 {
        self.y[0][l] * f[0] + self.y[1][l] * f[1] + self.y[2][l] * f[2] - self.h[l]
    }

    /// Lane `l`'s vertex `y`.
    pub(super) fn y_of(&self, l: usize) -> [f64; 3] {
        [self.y[0][l], self.y[1][l], self.y[2][l]]
    }
}

/// Vertex lists of up to this many blocks (16 vertices) are searched by one plain loop
/// (measured: a swarm of six-thruster spacecraft, nine vertices each, was 10 % slower through
/// the dispatched search).
pub(super) const SHORT_VERTEX_BLOCKS: usize = 4;

/// The best of `blocks`' vertices for `force` and its value, as [`ThrusterSet::best_vertex`]
/// gives it (None for no blocks).
pub(super) fn best_vertex_of(
    blocks: &[VertexBlock],
    force: &Vector3<f64>,
) -> Option<(f64, [f64; 3])> {
    if blocks.is_empty() {
        return None;
    }
    let (value, index) = best_index_of(blocks, force);
    // No vertex beat -inf (a force of NaN): the loop's answer, the origin.
    let y = match index {
        usize::MAX => [0.0; 3],
        i => blocks[i / VERTEX_LANES].y_of(i % VERTEX_LANES),
    };
    Some((value, y))
}

/// The largest `y . f - h` of the blocks' vertices and the index of the first that has it
/// (`usize::MAX` where none beats -inf).
pub(super) fn best_index_of(blocks: &[VertexBlock], force: &Vector3<f64>) -> (f64, usize) {
    let f: [f64; 3] = (*force).into();
    match blocks.len() {
        // A few vertices (six thrusters have nine): one plain loop beats the dispatch.
        n if n <= SHORT_VERTEX_BLOCKS => first_best_in_order(blocks, f),
        _ => best_in_blocks(blocks, f),
    }
}

/// The largest `y . f - h` of the blocks' vertices and the index of the first that has it, one
/// vertex after another in order.
fn first_best_in_order(blocks: &[VertexBlock], f: [f64; 3]) -> (f64, usize) {
    let (mut value, mut index) = (f64::NEG_INFINITY, usize::MAX);
    for (k, block) in blocks.iter().enumerate() {
        for l in 0..VERTEX_LANES {
            let v = block.value(l, f);
            if v > value {
                (value, index) = (v, k * VERTEX_LANES + l);
            }
        }
    }
    (value, index)
}

/// The largest `y . f - h` of the blocks' vertices and the index of the first vertex that has
/// it (-inf and no index where none is larger, as for NaN), compiled for AVX2 where the CPU has
/// it: the same operations in wider registers, no FMA.
fn best_in_blocks(blocks: &[VertexBlock], f: [f64; 3]) -> (f64, usize) {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2")]
        fn avx2(blocks: &[VertexBlock], f: [f64; 3]) -> (f64, usize) {
            best_in_blocks_body(blocks, f)
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { avx2(blocks, f) };
        }
    }
    best_in_blocks_body(blocks, f)
}

/// [`best_in_blocks`]'s loop: each lane keeps its first largest and its block (as a float, so
/// that the select is one vector blend), then the lanes are compared by value and by vertex.
/// Indexed loops, closure-free, so that it vectorises with the caller's target features.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn best_in_blocks_body(blocks: &[VertexBlock], f: [f64; 3]) -> (f64, usize) {
    let mut best = [f64::NEG_INFINITY; VERTEX_LANES];
    let mut block_of = [0.0_f64; VERTEX_LANES];
    for (k, block) in blocks.iter().enumerate() {
        let k = k as f64;
        for l in 0..VERTEX_LANES {
            let value = block.value(l, f);
            let better = value > best[l];
            best[l] = if better { value } else { best[l] };
            block_of[l] = if better { k } else { block_of[l] };
        }
    }
    let (mut value, mut index) = (f64::NEG_INFINITY, usize::MAX);
    for l in 0..VERTEX_LANES {
        let i = block_of[l] as usize * VERTEX_LANES + l;
        if best[l] > value || (best[l] == value && value > f64::NEG_INFINITY && i < index) {
            (value, index) = (best[l], i);
        }
    }
    (value, index)
}

/// `vertices` in blocks, the last one padded with `y = 0, h = inf`, whose value is never the
/// largest.
pub(super) fn vertex_blocks(vertices: &[([f64; 3], f64)]) -> Vec<VertexBlock> {
    vertices
        .chunks(VERTEX_LANES)
        .map(|chunk| {
            let mut block = VertexBlock {
                y: [[0.0; VERTEX_LANES]; 3],
                h: [f64::INFINITY; VERTEX_LANES],
            };
            for (l, (y, h)) in chunk.iter().enumerate() {
                for (column, coordinate) in block.y.iter_mut().zip(y) {
                    column[l] = *coordinate;
                }
                block.h[l] = *h;
            }
            block
        })
        .collect()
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

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Unit;

    /// The best vertex as one loop over the vertices in order (the blocks' reference).
    fn best_in_order(set: &ThrusterSet, f: [f64; 3]) -> (f64, [f64; 3]) {
        let mut best = (f64::NEG_INFINITY, [0.0; 3]);
        for (y, h) in &dual_vertices(set.thrusters()) {
            let value = y[0] * f[0] + y[1] * f[1] + y[2] * f[2] - h;
            if value > best.0 {
                best = (value, *y);
            }
        }
        best
    }

    /// The set shows its thrusters only, so a scene's fingerprint does not follow the faces and
    /// vertices a build derives from them.
    #[test]
    fn a_set_shows_its_thrusters_alone() {
        let thrusters = vec![Thruster {
            direction: Unit::new_normalize(Vector3::x()),
            max_thrust: 1e-2,
            minimum_impulse_bit: None,
        }];
        let set = ThrusterSet::new(thrusters.clone());
        let want = format!("ThrusterSet {{ thrusters: {thrusters:?}, .. }}");
        assert_eq!(format!("{set:?}"), want);
    }

    /// The blocks find the loop's vertex bit for bit, for sets of 3 to 14 thrusters (vertex
    /// counts on and off a block's size) and for forces that tie (symmetric sets, the zero force).
    #[test]
    fn the_blocks_find_the_first_best_vertex_as_one_loop_does() {
        let mut state = 0x5eed_0017_u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut sets = vec![ThrusterSet::new(Thruster::along_body_axes(1e-2))];
        for n in 3..=14 {
            let thrusters = (0..n)
                .map(|_| Thruster {
                    direction: Unit::new_normalize(Vector3::new(next(), next(), next())),
                    max_thrust: 1e-3 * (1.5 + next()),
                    minimum_impulse_bit: None,
                })
                .collect();
            sets.push(ThrusterSet::new(thrusters));
        }
        for set in &sets {
            let vertices = dual_vertices(set.thrusters());
            let mut forces = vec![[0.0; 3], [1e-3, 0.0, 0.0], [0.0, -2e-3, 0.0]];
            forces.extend((0..200).map(|_| [1e-3 * next(), 1e-3 * next(), 1e-3 * next()]));
            for f in forces {
                let got = set.best_vertex(&Vector3::from(f));
                let want = (!vertices.is_empty()).then(|| best_in_order(set, f));
                let bits =
                    |b: Option<(f64, [f64; 3])>| b.map(|(v, y)| (v.to_bits(), y.map(f64::to_bits)));
                assert_eq!(
                    bits(got),
                    bits(want),
                    "{} vertices, force {f:?}",
                    vertices.len()
                );
                // The blocks alone, also for the short lists that one loop searches.
                if let Some((value, y)) = want {
                    let (v, i) = best_in_blocks(&set.vertex_blocks, f);
                    assert_eq!((v.to_bits(), vertices[i].0), (value.to_bits(), y));
                }
            }
        }
    }
}
