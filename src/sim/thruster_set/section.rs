//! The part of a thruster set that the forces of one plane use. Every force a rotation about a
//! fixed axis asks for lies in the plane perpendicular to the axis (body frame), so only the
//! faces that bound the set's section by that plane can limit it, and only the dual vertices
//! whose piece of the least thrust is the best somewhere on the section can give it: for
//! twelve canted thrusters 18 of 30 faces and 60 of 161 vertices, which the planner then meets
//! at every evaluation of J.
//!
//! Within the plane the least thrust is convex and piecewise linear, one piece a vertex, and
//! the pieces tile the section. Each piece's region is found by cutting the section by every
//! other piece (a margin of round-off kept), from the best piece at its centre on to the
//! pieces across each region's edges; those are the region's neighbours, and a ray through the
//! section crosses from piece to neighbour.

use nalgebra::Vector3;

use super::set::{Face, SHORT_VERTEX_BLOCKS, ThrusterSet, VertexBlock};
use super::set::{best_index_of, best_vertex_of, reach_of, vertex_blocks};
use crate::sim::thrusters::LpError;

/// A face is kept where the section comes within this part of the summed thrust of its plane.
const TOUCHING: f64 = 1e-9;

/// A face whose normal's part in the plane is shorter than this is parallel to the plane: it
/// bounds no force in it.
const ALONG_NORMAL: f64 = 1e-9;

/// The section is grown by this part about its centre before the pieces are sorted out: the
/// forces of a pulse fraction found feasible to the double root's tolerance lie within it.
const GROWN: f64 = 1e-6;

/// Each piece's region is grown by this part of the summed thrust (its piece may be short of
/// the best by that much there), so that round-off leaves no gap between neighbours. A piece
/// the regions miss is never above the others by more than this (4e-16 N for twelve thrusters
/// of 350 uN: far below the quadrature's 1e-9 of the least thrust).
const NEAR_BEST: f64 = 1e-13;

/// The part of a force out of the plane, relative to the summed thrust, that round-off can leave
/// in it; times a vertex's own reach out of the plane, it is added to the margin.
const OFF_PLANE: f64 = 1e-14;

/// A region's edge that the section's own boundary makes (no neighbour across it).
const OUTSIDE: u32 = u32::MAX;

/// The faces and dual vertices of a thruster set that forces in one plane through the origin
/// can meet, and which vertices' pieces of the least thrust border each other in the plane.
#[derive(Clone, Debug, PartialEq)]
pub struct PlaneSection {
    faces: Vec<Face>,
    /// [`reach_of`] the faces.
    reach: f64,
    /// The kept vertices in the set's order, for the search of the best one.
    vertex_blocks: Vec<VertexBlock>,
    /// The plane's two axes (body frame).
    axes: [Vector3<f64>; 2],
    /// Piece k's neighbours are `edges[first[k]..first[k + 1]]`.
    edges: Vec<Edge>,
    first: Vec<usize>,
    /// Each kept vertex's own piece, as a neighbour gives it.
    own: Vec<Edge>,
}

/// A neighbouring piece: its index among the kept, and its line within the plane.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Edge {
    to: u32,
    slope: Point,
    h: f64,
}

/// A point of the plane in its two axes.
type Point = [f64; 2];

impl ThrusterSet {
    /// The section of the set by the plane through the origin with unit normal `normal`, where
    /// it saves work: None for a set with few vertices (one loop searches them) or none, and
    /// where the plane meets the set in less than a polygon (no thruster pushes within it).
    pub fn section(&self, normal: &Vector3<f64>) -> Option<PlaneSection> {
        if self.vertex_blocks.len() <= SHORT_VERTEX_BLOCKS {
            return None;
        }
        let axes = plane_axes(normal);
        let flat = |v: &Vector3<f64>| [v.dot(&axes[0]), v.dot(&axes[1])];
        let polygon = self.polygon(&flat);
        let margin = TOUCHING * self.total;
        if area(&polygon) <= margin * margin {
            return None;
        }
        let faces: Vec<Face> = self
            .faces
            .iter()
            .filter(|f| highest(&polygon, flat(&f.normal)) >= f.support - margin)
            .cloned()
            .collect();
        let vertices = vertices_of(&self.vertex_blocks);
        let pieces: Vec<Piece> = vertices
            .iter()
            .map(|(y, h)| {
                let y = Vector3::from(*y);
                Piece {
                    slope: flat(&y),
                    h: *h,
                    reach: OFF_PLANE * self.total * y.dot(normal).abs(),
                }
            })
            .collect();
        let tiling = Tiling::of(&pieces, &grown(&polygon), NEAR_BEST * self.total);
        let kept: Vec<([f64; 3], f64)> = tiling.kept.iter().map(|&k| vertices[k]).collect();
        let own = |k: usize| Edge {
            to: k as u32,
            slope: pieces[tiling.kept[k]].slope,
            h: pieces[tiling.kept[k]].h,
        };
        let mut first = vec![0];
        let mut edges = Vec::new();
        for list in &tiling.neighbours {
            edges.extend(list.iter().map(|&j| own(j)));
            first.push(edges.len());
        }
        Some(PlaneSection {
            reach: reach_of(&faces),
            faces,
            vertex_blocks: vertex_blocks(&kept),
            axes,
            edges,
            first,
            own: (0..kept.len()).map(own).collect(),
        })
    }

    /// The set's section by the plane whose axes `flat` gives a point's coordinates in: a
    /// square about the whole set, cut by every face that is not parallel to the plane.
    fn polygon(&self, flat: &impl Fn(&Vector3<f64>) -> Point) -> Vec<Point> {
        let r = 2.0 * self.total;
        let mut polygon: Vec<(Point, u32)> = [[-r, -r], [r, -r], [r, r], [-r, r]]
            .map(|p| (p, OUTSIDE))
            .to_vec();
        let mut spare = Vec::new();
        for f in &self.faces {
            let m = flat(&f.normal);
            if m[0].hypot(m[1]) > ALONG_NORMAL && clip(&polygon, m, f.support, OUTSIDE, &mut spare)
            {
                std::mem::swap(&mut polygon, &mut spare);
            }
        }
        polygon.into_iter().map(|(p, _)| p).collect()
    }
}

impl PlaneSection {
    /// The faces that bound the section, in the set's order.
    pub fn faces(&self) -> &[Face] {
        &self.faces
    }

    /// [`reach_of`] the section's faces.
    pub fn reach(&self) -> f64 {
        self.reach
    }

    /// [`ThrusterSet::least_thrust`] of a force in the plane, from the vertices kept.
    pub fn least_thrust(&self, force: &Vector3<f64>) -> Result<(f64, Vector3<f64>), LpError> {
        let (value, y) = best_vertex_of(&self.vertex_blocks, force).ok_or(LpError::Infeasible)?;
        Ok((value.max(0.0), Vector3::from(y)))
    }

    /// How many dual vertices the section kept.
    pub fn vertex_count(&self) -> usize {
        self.own.len()
    }

    /// The least thrust along `base + w dir`, w from 0 to `w_end`, for a ray within the section:
    /// convex and piecewise linear, each piece handed to `piece(w1, w2, intercept, slope)` in
    /// turn. The best vertex at `base`, then from each piece to the neighbour whose line
    /// overtakes its own first (of those that rise faster along the ray), to the ray's end.
    pub fn along_ray(
        &self,
        base: &Vector3<f64>,
        dir: &Vector3<f64>,
        w_end: f64,
        mut piece: impl FnMut(f64, f64, f64, f64),
    ) -> Result<(), LpError> {
        let (_, start) = best_index_of(&self.vertex_blocks, base);
        let Some(mut at) = self.own.get(start) else {
            return Err(LpError::Infeasible);
        };
        let flat = |v: &Vector3<f64>| [v.dot(&self.axes[0]), v.dot(&self.axes[1])];
        let (base, dir) = (flat(base), flat(dir));
        let line = |e: &Edge| (dot(e.slope, base) - e.h, dot(e.slope, dir));
        let (mut w, (mut b, mut s)) = (0.0, line(at));
        // Each step's slope is larger than the last's: at most one step per piece.
        for _ in 0..self.own.len() {
            let k = at.to as usize;
            let mut next: Option<(f64, &Edge, f64, f64)> = None;
            for e in &self.edges[self.first[k]..self.first[k + 1]] {
                let (bj, sj) = line(e);
                if sj <= s {
                    continue;
                }
                // A line already above (round-off at a kink) takes over at once.
                let wj = ((b - bj) / (sj - s)).max(w);
                let sooner = next.is_none_or(|(wn, _, _, sn)| wj < wn || (wj == wn && sj > sn));
                if wj < w_end && sooner {
                    next = Some((wj, e, bj, sj));
                }
            }
            let Some((wj, e, bj, sj)) = next else {
                break;
            };
            piece(w, wj, b, s);
            (w, at, b, s) = (wj, e, bj, sj);
        }
        piece(w, w_end, b, s);
        Ok(())
    }
}

/// One dual vertex within the plane: the least thrust's piece `slope . F - h` there, and the
/// margin its reach out of the plane adds.
struct Piece {
    slope: Point,
    h: f64,
    reach: f64,
}

impl Piece {
    fn at(&self, p: Point) -> f64 {
        dot(self.slope, p) - self.h
    }
}

/// The pieces that are the best somewhere on the domain (indices into the pieces, in order),
/// and each one's neighbours (indices into `kept`, both ways).
struct Tiling {
    kept: Vec<usize>,
    neighbours: Vec<Vec<usize>>,
}

impl Tiling {
    /// From the best piece at the domain's centre, each reached piece's region (the domain cut
    /// by `slope_j . F - h_j <= slope_k . F - h_k + near` for every other j), and on to the
    /// pieces across its edges, until no new one is reached.
    fn of(pieces: &[Piece], domain: &[Point], near: f64) -> Tiling {
        let n = pieces.len();
        let centre = centre(domain);
        let start = (0..n)
            .max_by(|&i, &j| pieces[i].at(centre).total_cmp(&pieces[j].at(centre)))
            .expect("a set with vertices");
        let mut reached = vec![false; n];
        let mut across: Vec<Option<Vec<usize>>> = vec![None; n];
        // Breadth first, each piece with the piece whose region reached it: that one's
        // neighbours are likely this one's, and cut first they leave a small region soon.
        // (Each ring on rayon's threads measured slower: the regions are a few microseconds.)
        let mut queue = std::collections::VecDeque::from([(start, start)]);
        reached[start] = true;
        while let Some((k, from)) = queue.pop_front() {
            let likely = across[from].as_deref().unwrap_or(&[]);
            let labels = region_edges(pieces, k, from, likely, domain, near);
            for &j in labels.iter().flatten() {
                if !reached[j] {
                    reached[j] = true;
                    queue.push_back((j, k));
                }
            }
            across[k] = labels;
        }
        let kept: Vec<usize> = (0..n).filter(|&k| across[k].is_some()).collect();
        let mut index = vec![usize::MAX; n];
        for (i, &k) in kept.iter().enumerate() {
            index[k] = i;
        }
        let mut neighbours = vec![Vec::new(); kept.len()];
        for (i, &k) in kept.iter().enumerate() {
            for &j in across[k].iter().flatten() {
                if index[j] != usize::MAX {
                    neighbours[i].push(index[j]);
                    neighbours[index[j]].push(i);
                }
            }
        }
        for list in &mut neighbours {
            list.sort_unstable();
            list.dedup();
        }
        Tiling { kept, neighbours }
    }
}

/// The pieces across the edges of piece k's region (None where the region is empty), `from`
/// and the `likely` ones cut first.
fn region_edges(
    pieces: &[Piece],
    k: usize,
    from: usize,
    likely: &[usize],
    domain: &[Point],
    near: f64,
) -> Option<Vec<usize>> {
    let me = &pieces[k];
    let mut region: Vec<(Point, u32)> = domain.iter().map(|&p| (p, OUTSIDE)).collect();
    let mut spare = Vec::new();
    let mut frame = Frame::of(&region);
    // A piece cut twice cuts nothing the second time.
    let first = std::iter::once(from).chain(likely.iter().copied());
    for j in first.chain(0..pieces.len()) {
        if j == k {
            continue;
        }
        let other = &pieces[j];
        let m = [other.slope[0] - me.slope[0], other.slope[1] - me.slope[1]];
        let c = other.h - me.h + near + other.reach + me.reach;
        // Most pieces are below this one all over its region's frame: no cut to try.
        if frame.highest(m) <= c {
            continue;
        }
        if clip(&region, m, c, j as u32, &mut spare) {
            std::mem::swap(&mut region, &mut spare);
            if region.is_empty() {
                return None;
            }
            frame = Frame::of(&region);
        }
    }
    let mut labels: Vec<usize> = region
        .iter()
        .filter(|(_, l)| *l != OUTSIDE)
        .map(|(_, l)| *l as usize)
        .collect();
    labels.sort_unstable();
    labels.dedup();
    Some(labels)
}

/// A polygon's bounding box, as its centre and half-sizes.
struct Frame {
    centre: Point,
    half: Point,
}

impl Frame {
    fn of(polygon: &[(Point, u32)]) -> Frame {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for (p, _) in polygon {
            lo = [lo[0].min(p[0]), lo[1].min(p[1])];
            hi = [hi[0].max(p[0]), hi[1].max(p[1])];
        }
        Frame {
            centre: [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])],
            half: [0.5 * (hi[0] - lo[0]), 0.5 * (hi[1] - lo[1])],
        }
    }

    /// The largest `m . p` over the box (at least that over the polygon), with a part in 1e12
    /// to spare for the box's own round-off.
    fn highest(&self, m: Point) -> f64 {
        let spread = m[0].abs() * self.half[0] + m[1].abs() * self.half[1];
        let at = dot(m, self.centre);
        at + spread + 1e-12 * (at.abs() + spread)
    }
}

/// The vertices of `blocks` in order, without the last block's padding (h infinite).
fn vertices_of(blocks: &[VertexBlock]) -> Vec<([f64; 3], f64)> {
    blocks
        .iter()
        .flat_map(|b| (0..b.h.len()).map(move |l| (b.y_of(l), b.h[l])))
        .filter(|(_, h)| h.is_finite())
        .collect()
}

/// Two unit axes of the plane perpendicular to the unit `normal`.
fn plane_axes(normal: &Vector3<f64>) -> [Vector3<f64>; 2] {
    let helper = if normal.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let u1 = normal.cross(&helper).normalize();
    [u1, normal.cross(&u1)]
}

fn dot(a: Point, b: Point) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// The convex `polygon` cut to `m . p <= c` into `out`, false (and `out` untouched) where no
/// corner is beyond the line (Sutherland and Hodgman's step for one edge). Each corner carries
/// the label of the edge that leaves it; the cut's own edge gets `label`.
fn clip(
    polygon: &[(Point, u32)],
    m: Point,
    c: f64,
    label: u32,
    out: &mut Vec<(Point, u32)>,
) -> bool {
    if polygon.iter().all(|(p, _)| dot(m, *p) <= c) {
        return false;
    }
    out.clear();
    let n = polygon.len();
    // Each corner's distance once: an edge's end is the next edge's start.
    let mut dp = dot(m, polygon[0].0) - c;
    for (i, &(p, edge)) in polygon.iter().enumerate() {
        let q = polygon[if i + 1 == n { 0 } else { i + 1 }].0;
        let dq = dot(m, q) - c;
        let cut = || {
            let t = dp / (dp - dq);
            [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]
        };
        if dp < 0.0 {
            out.push((p, edge));
            if dq > 0.0 {
                out.push((cut(), label));
            }
        } else if dp == 0.0 {
            out.push((p, if dq > 0.0 { label } else { edge }));
        } else if dq < 0.0 {
            out.push((cut(), edge));
        }
        dp = dq;
    }
    true
}

/// The largest `m . p` over the polygon's corners.
fn highest(polygon: &[Point], m: Point) -> f64 {
    polygon
        .iter()
        .map(|&p| dot(m, p))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The polygon's area (shoelace).
fn area(polygon: &[Point]) -> f64 {
    let n = polygon.len();
    let twice: f64 = (0..n)
        .map(|i| {
            let (p, q) = (polygon[i], polygon[(i + 1) % n]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum();
    0.5 * twice.abs()
}

/// The mean of the polygon's corners (inside it, as it is convex).
fn centre(polygon: &[Point]) -> Point {
    let n = polygon.len() as f64;
    let sum = polygon
        .iter()
        .fold([0.0, 0.0], |s, p| [s[0] + p[0], s[1] + p[1]]);
    [sum[0] / n, sum[1] / n]
}

/// The polygon grown by [`GROWN`] about its centre.
fn grown(polygon: &[Point]) -> Vec<Point> {
    let c = centre(polygon);
    let k = 1.0 + GROWN;
    polygon
        .iter()
        .map(|p| [c[0] + k * (p[0] - c[0]), c[1] + k * (p[1] - c[1])])
        .collect()
}
