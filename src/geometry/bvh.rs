//! Binary AABB tree over the triangles of one [`TriMesh`], for SCM rays (DESIGN.md §6.2) and
//! PCM pair finding (§7).
//!
//! Layout: a flat `Vec` of nodes in depth-first order (a node's left child is the next node,
//! its right child is named by index), so refit is one backward loop and no query allocates.
//! The tree stores only triangle indices; the mesh is passed to every query, so a wheel whose
//! rim deflects keeps one tree and calls [`Bvh::refit`] after moving its vertices.
//!
//! Every query has a brute-force twin in [`brute_force`] that returns exactly the same
//! answer (the tests compare them on random meshes, rays and poses).

use nalgebra::{Isometry3, Point3, Vector3};

use super::aabb::{Aabb, SlabRay};
use super::mesh::TriMesh;

/// Most triangles in a leaf. 4 keeps leaves within one or two cache lines of triangle ids and
/// is the usual sweet spot for ray casting (Wald 2007).
const LEAF_MAX: usize = 4;
/// SAH bins per split. 16 is within a few percent of a full sweep (Wald 2007).
const SAH_BINS: usize = 16;
/// Below this depth splits use the SAH; deeper, a median split on count, which halves the node
/// and so bounds the depth by SAH_DEPTH + log2(triangles) ≤ 40 + 32.
const SAH_DEPTH: usize = 40;
/// Traversal stack size: above the depth bound (72 + 1), so a fixed array always suffices.
const STACK: usize = 80;

/// Barycentric slack of the ray–triangle test: a ray passing within this fraction of a
/// triangle's size outside an edge still hits it, so that a ray through a shared edge or
/// vertex of a closed mesh never slips between its triangles under round-off.
const BARY_EPS: f64 = 1e-9;

/// A ray's hit on a mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayHit {
    /// Ray parameter of the hit, in units of |dir| (m when dir is a unit vector).
    pub t: f64,
    /// Triangle index in the mesh.
    pub triangle: u32,
    /// Hit point, origin + t dir, in the mesh frame (m).
    pub point: Point3<f64>,
    /// The triangle's unit outward normal (mesh frame).
    pub normal: Vector3<f64>,
    /// True when the ray meets the outside of the triangle (dir · normal < 0).
    pub front_face: bool,
}

/// One node. Inner: `index` is the right child (the left child is the next node) and
/// `count == 0`. Leaf: `order[index .. index + count]` are its triangles.
#[derive(Debug, Clone, Copy)]
struct Node {
    /// Bounds of the node's triangles, padded (see [`pad_leaf`]).
    bounds: Aabb,
    index: u32,
    count: u32,
}

impl Node {
    #[inline]
    fn is_leaf(&self) -> bool {
        self.count > 0
    }
}

/// A binary AABB tree over a mesh's triangles (body frame of the mesh).
#[derive(Debug, Clone, Default)]
pub struct Bvh {
    nodes: Vec<Node>,
    /// Triangle indices, grouped by leaf.
    order: Vec<u32>,
    /// Number of triangles the tree was built for (refit checks it).
    triangle_count: usize,
    /// Depth of the deepest leaf (root = 0).
    depth: usize,
}

impl Bvh {
    /// Build the tree (binned SAH split, leaves of at most 4 triangles). An empty mesh gives
    /// an empty tree, which every query answers with "nothing".
    pub fn build(mesh: &TriMesh) -> Bvh {
        let n = mesh.triangles.len();
        let mut bvh = Bvh {
            nodes: Vec::with_capacity(if n == 0 {
                0
            } else {
                2 * n.div_ceil(LEAF_MAX) + 1
            }),
            order: (0..n as u32).collect(),
            triangle_count: n,
            depth: 0,
        };
        if n == 0 {
            return bvh;
        }
        let boxes: Vec<Aabb> = (0..n as u32).map(|t| mesh.triangle_bounds(t)).collect();
        let centroids: Vec<Point3<f64>> = boxes.iter().map(|b| b.center()).collect();
        let mut builder = Builder {
            boxes: &boxes,
            centroids: &centroids,
            nodes: &mut bvh.nodes,
            order: &mut bvh.order,
            depth: 0,
        };
        builder.build(0, n, 0);
        bvh.depth = builder.depth;
        debug_assert!(bvh.depth < STACK - 1);
        bvh
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Depth of the deepest leaf (the root is at depth 0).
    pub fn depth(&self) -> usize {
        self.depth
    }

    /// Box of the whole mesh (padded; empty for an empty tree).
    pub fn root_bounds(&self) -> Aabb {
        self.nodes.first().map_or(Aabb::empty(), |n| n.bounds)
    }

    /// Recompute every box after the mesh's vertices moved (same triangles, same order).
    /// One backward pass over the nodes; allocates nothing. The tree's split quality decays
    /// with large deformations, which a deflecting rim (a few % of the radius) does not make.
    pub fn refit(&mut self, mesh: &TriMesh) {
        debug_assert_eq!(
            mesh.triangles.len(),
            self.triangle_count,
            "refit needs the mesh the tree was built for"
        );
        // children come after their parent in depth-first order
        for i in (0..self.nodes.len()).rev() {
            let node = self.nodes[i];
            let bounds = if node.is_leaf() {
                let tris = &self.order[node.index as usize..(node.index + node.count) as usize];
                let mut b = Aabb::empty();
                for &t in tris {
                    for p in mesh.triangle(t) {
                        b.grow(&p);
                    }
                }
                pad_leaf(b)
            } else {
                self.nodes[i + 1]
                    .bounds
                    .union(&self.nodes[node.index as usize].bounds)
            };
            self.nodes[i].bounds = bounds;
        }
    }

    /// The closest hit of the ray `origin + t dir`, `t ∈ [0, t_max]`, on `mesh` (front or
    /// back face), or `None`. `dir` need not be unit: t is in units of |dir|. Ties in t go to
    /// the lower triangle index. A ray grazing a triangle in its own plane does not hit it.
    pub fn ray_cast(
        &self,
        mesh: &TriMesh,
        origin: &Point3<f64>,
        dir: &Vector3<f64>,
        t_max: f64,
    ) -> Option<RayHit> {
        if self.nodes.is_empty() || t_max.is_nan() || t_max < 0.0 {
            return None;
        }
        let ray = SlabRay::new(origin, dir);
        let mut best: Option<(f64, u32, bool)> = None;
        let mut best_t = t_max;
        let mut stack = [0u32; STACK];
        let mut sp = 0usize;
        ray.interval(&self.nodes[0].bounds, best_t)?;
        let mut node_i = 0u32;
        loop {
            let node = &self.nodes[node_i as usize];
            if node.is_leaf() {
                for &t in &self.order[node.index as usize..(node.index + node.count) as usize] {
                    if let Some((th, front)) = ray_triangle(origin, dir, &mesh.triangle(t), best_t)
                        && best.is_none_or(|(bt, btri, _)| th < bt || (th == bt && t < btri))
                    {
                        best = Some((th, t, front));
                        best_t = th;
                    }
                }
            } else {
                // visit the nearer child first; the other waits on the stack
                let (l, r) = (node_i + 1, node.index);
                let tl = ray.interval(&self.nodes[l as usize].bounds, best_t);
                let tr = ray.interval(&self.nodes[r as usize].bounds, best_t);
                match (tl, tr) {
                    (Some((a, _)), Some((b, _))) => {
                        let (near, far) = if a <= b { (l, r) } else { (r, l) };
                        stack[sp] = far;
                        sp += 1;
                        node_i = near;
                        continue;
                    }
                    (Some(_), None) => {
                        node_i = l;
                        continue;
                    }
                    (None, Some(_)) => {
                        node_i = r;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // pop the next node that the ray still reaches before the best hit
            loop {
                if sp == 0 {
                    return best.map(|(t, tri, front)| make_hit(mesh, origin, dir, t, tri, front));
                }
                sp -= 1;
                node_i = stack[sp];
                if ray
                    .interval(&self.nodes[node_i as usize].bounds, best_t)
                    .is_some()
                {
                    break;
                }
            }
        }
    }

    /// Every hit of the ray `origin + t dir`, `t ∈ [0, t_max]`, on `mesh`, sorted by t (ties
    /// by triangle index), into `out` (cleared first). A ray through a shared edge or vertex
    /// reports each triangle it touches there, at the same t: a caller that counts crossings
    /// should merge hits closer than its tolerance. Allocates only if `out` must grow.
    pub fn ray_hits(
        &self,
        mesh: &TriMesh,
        origin: &Point3<f64>,
        dir: &Vector3<f64>,
        t_max: f64,
        out: &mut Vec<RayHit>,
    ) {
        out.clear();
        if self.nodes.is_empty() || t_max.is_nan() || t_max < 0.0 {
            return;
        }
        let ray = SlabRay::new(origin, dir);
        let mut stack = [0u32; STACK];
        let mut sp = 1usize;
        while sp > 0 {
            sp -= 1;
            let i = stack[sp];
            let node = &self.nodes[i as usize];
            if ray.interval(&node.bounds, t_max).is_none() {
                continue;
            }
            if node.is_leaf() {
                for &t in &self.order[node.index as usize..(node.index + node.count) as usize] {
                    if let Some((th, front)) = ray_triangle(origin, dir, &mesh.triangle(t), t_max) {
                        out.push(make_hit(mesh, origin, dir, th, t, front));
                    }
                }
            } else {
                stack[sp] = node.index;
                stack[sp + 1] = i + 1;
                sp += 2;
            }
        }
        sort_hits(out);
    }

    /// Triangles whose box (of their corners) overlaps `aabb` (mesh frame), ascending, into
    /// `out` (cleared first). Allocates only if `out` must grow.
    pub fn query_aabb(&self, mesh: &TriMesh, aabb: &Aabb, out: &mut Vec<u32>) {
        out.clear();
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = [0u32; STACK];
        let mut sp = 1usize;
        while sp > 0 {
            sp -= 1;
            let i = stack[sp] as usize;
            let node = &self.nodes[i];
            if !node.bounds.overlaps(aabb) {
                continue;
            }
            if node.is_leaf() {
                for &t in &self.order[node.index as usize..(node.index + node.count) as usize] {
                    // the node box is padded: decide on the triangle's exact box
                    if mesh.triangle_bounds(t).overlaps(aabb) {
                        out.push(t);
                    }
                }
            } else {
                stack[sp] = node.index;
                stack[sp + 1] = i as u32 + 1;
                sp += 2;
            }
        }
        out.sort_unstable();
    }

    /// Triangles with a corner strictly below the plane through `point` with unit normal
    /// `normal` (n · (v − point) < 0), mesh frame, in tree order, into `out` (cleared first):
    /// the candidates for contact with a ground plane. Allocates only if `out` must grow.
    pub fn query_halfspace(
        &self,
        mesh: &TriMesh,
        point: &Point3<f64>,
        normal: &Vector3<f64>,
        out: &mut Vec<u32>,
    ) {
        out.clear();
        if self.nodes.is_empty() {
            return;
        }
        // is the box corner furthest along −n (`far` false) or +n (`far` true) below the
        // plane? The −n corner: some of the box is; the +n corner: every vertex in it is
        // (rounding is monotone, so no vertex's computed distance exceeds the corner's)
        let corner_below = |b: &Aabb, far: bool| {
            let pick = |n: f64, lo: f64, hi: f64| if (n > 0.0) != far { lo } else { hi };
            let c = Point3::new(
                pick(normal.x, b.min.x, b.max.x),
                pick(normal.y, b.min.y, b.max.y),
                pick(normal.z, b.min.z, b.max.z),
            );
            (c - point).dot(normal) < 0.0
        };
        let mut stack = [0u32; STACK];
        let mut sp = 1usize;
        while sp > 0 {
            sp -= 1;
            let i = stack[sp] as usize;
            let node = &self.nodes[i];
            if !corner_below(&node.bounds, false) {
                continue;
            }
            if node.is_leaf() {
                let tris = &self.order[node.index as usize..(node.index + node.count) as usize];
                if corner_below(&node.bounds, true) {
                    out.extend_from_slice(tris);
                    continue;
                }
                for &t in tris {
                    let tri = mesh.triangles[t as usize];
                    if tri
                        .iter()
                        .any(|&v| (mesh.vertices[v as usize] - point).dot(normal) < 0.0)
                    {
                        out.push(t);
                    }
                }
            } else {
                stack[sp] = node.index;
                stack[sp + 1] = i as u32 + 1;
                sp += 2;
            }
        }
    }

    /// Pairs `(triangle of a, triangle of b)` whose world-space boxes overlap, ascending, into
    /// `out` (cleared first). `a` is the tree of `mesh_a`, stored in body frame A and posed
    /// by `pose_wa` (A in world); likewise `b`. A triangle's world-space box is the box of
    /// its three posed corners. Node boxes are posed conservatively
    /// ([`Aabb::transformed`]), so no pair is missed. Allocates only if `out` must grow.
    #[allow(clippy::too_many_arguments)]
    pub fn overlapping_pairs(
        a: &Bvh,
        mesh_a: &TriMesh,
        pose_wa: &Isometry3<f64>,
        b: &Bvh,
        mesh_b: &TriMesh,
        pose_wb: &Isometry3<f64>,
        out: &mut Vec<(u32, u32)>,
    ) {
        Self::overlapping_pairs_loosened(a, mesh_a, pose_wa, 0.0, b, mesh_b, pose_wb, out);
    }

    /// [`Bvh::overlapping_pairs`] with every box of `a` (nodes and triangles) loosened by
    /// `margin_a` (m): the pairs of a surface whose triangles may move up to that far from
    /// the mesh (a flexible rim's deflected segments).
    #[allow(clippy::too_many_arguments)]
    pub fn overlapping_pairs_loosened(
        a: &Bvh,
        mesh_a: &TriMesh,
        pose_wa: &Isometry3<f64>,
        margin_a: f64,
        b: &Bvh,
        mesh_b: &TriMesh,
        pose_wb: &Isometry3<f64>,
        out: &mut Vec<(u32, u32)>,
    ) {
        out.clear();
        if a.nodes.is_empty() || b.nodes.is_empty() {
            return;
        }
        // descending adds at most one pair per level of either tree
        let mut stack = [(0u32, 0u32); 2 * STACK];
        let mut sp = 1usize;
        while sp > 0 {
            sp -= 1;
            let (ia, ib) = stack[sp];
            let na = &a.nodes[ia as usize];
            let nb = &b.nodes[ib as usize];
            let wa = na.bounds.transformed(pose_wa).loosened(margin_a);
            let wb = nb.bounds.transformed(pose_wb);
            if !wa.overlaps(&wb) {
                continue;
            }
            match (na.is_leaf(), nb.is_leaf()) {
                (true, true) => {
                    let tris_b = &b.order[nb.index as usize..(nb.index + nb.count) as usize];
                    let mut boxes_b = [Aabb::empty(); LEAF_MAX];
                    for (k, &tb) in tris_b.iter().enumerate() {
                        boxes_b[k] = world_triangle_bounds(mesh_b, tb, pose_wb);
                    }
                    for &ta in &a.order[na.index as usize..(na.index + na.count) as usize] {
                        let box_a = world_triangle_bounds(mesh_a, ta, pose_wa).loosened(margin_a);
                        if !box_a.overlaps(&wb) {
                            continue;
                        }
                        for (k, &tb) in tris_b.iter().enumerate() {
                            if box_a.overlaps(&boxes_b[k]) {
                                out.push((ta, tb));
                            }
                        }
                    }
                }
                (la, lb) => {
                    // descend the inner node with the larger box (both when balanced would
                    // add two pairs; one side at a time keeps the stack bound simple)
                    let descend_a = lb || (!la && wa.surface_area() >= wb.surface_area());
                    if descend_a {
                        stack[sp] = (na.index, ib);
                        stack[sp + 1] = (ia + 1, ib);
                    } else {
                        stack[sp] = (ia, nb.index);
                        stack[sp + 1] = (ia, ib + 1);
                    }
                    sp += 2;
                }
            }
        }
        out.sort_unstable();
    }
}

/// Box of triangle `t` of `mesh`, posed by `pose`.
#[inline]
fn world_triangle_bounds(mesh: &TriMesh, t: u32, pose: &Isometry3<f64>) -> Aabb {
    let [p0, p1, p2] = mesh.triangle(t);
    Aabb::from_points(&[pose * p0, pose * p1, pose * p2])
}

/// Pad a leaf box so that it holds everything the ray–triangle test accepts: the barycentric
/// slack widens a triangle by BARY_EPS times its size, and round-off adds a few ulps of the
/// coordinates.
#[inline]
fn pad_leaf(b: Aabb) -> Aabb {
    if b.is_empty() {
        return b;
    }
    let size = (b.max - b.min).amax();
    let coords = b.min.coords.amax().max(b.max.coords.amax());
    b.loosened(4.0 * BARY_EPS * size + 16.0 * f64::EPSILON * coords)
}

fn make_hit(
    mesh: &TriMesh,
    origin: &Point3<f64>,
    dir: &Vector3<f64>,
    t: f64,
    triangle: u32,
    front_face: bool,
) -> RayHit {
    RayHit {
        t,
        triangle,
        point: origin + dir * t,
        normal: mesh.triangle_normal(triangle),
        front_face,
    }
}

fn sort_hits(out: &mut [RayHit]) {
    out.sort_unstable_by(|a, b| a.t.total_cmp(&b.t).then(a.triangle.cmp(&b.triangle)));
}

/// Möller–Trumbore ray–triangle test (Möller & Trumbore 1997, "Fast, minimum storage
/// ray/triangle intersection", J. Graphics Tools 2(1)). Returns the ray parameter t ∈
/// [0, t_max] of the hit and whether the ray meets the triangle's outside (corners
/// counter-clockwise seen from outside). Barycentric coordinates are accepted with a slack of
/// 1e-9 (so rays through shared edges and vertices never leak through a closed mesh); a ray
/// parallel to the triangle's plane (relative |det| below 1e-14) misses.
#[inline]
pub fn ray_triangle(
    origin: &Point3<f64>,
    dir: &Vector3<f64>,
    tri: &[Point3<f64>; 3],
    t_max: f64,
) -> Option<(f64, bool)> {
    let e1 = tri[1] - tri[0];
    let e2 = tri[2] - tri[0];
    let p = dir.cross(&e2);
    let det = e1.dot(&p);
    // det = −dir · (e1 × e2): scale-free test against |dir| |e1| |e2|
    let scale2 = dir.norm_squared() * e1.norm_squared() * e2.norm_squared();
    if det.is_nan() || det * det <= 1e-28 * scale2 {
        return None;
    }
    let inv_det = 1.0 / det;
    let s = origin - tri[0];
    let u = s.dot(&p) * inv_det;
    if !(-BARY_EPS..=1.0 + BARY_EPS).contains(&u) {
        return None;
    }
    let q = s.cross(&e1);
    let v = dir.dot(&q) * inv_det;
    if !(v >= -BARY_EPS && u + v <= 1.0 + BARY_EPS) {
        return None;
    }
    let t = e2.dot(&q) * inv_det;
    if !(t >= 0.0 && t <= t_max) {
        return None;
    }
    Some((t, det > 0.0))
}

/// Brute-force twins of the [`Bvh`] queries: every triangle tested, same answers. For tests
/// and for meshes too small to be worth a tree.
pub mod brute_force {
    use super::*;

    /// See [`Bvh::ray_cast`].
    pub fn ray_cast(
        mesh: &TriMesh,
        origin: &Point3<f64>,
        dir: &Vector3<f64>,
        t_max: f64,
    ) -> Option<RayHit> {
        let mut best: Option<(f64, u32, bool)> = None;
        for t in 0..mesh.triangles.len() as u32 {
            if let Some((th, front)) = ray_triangle(origin, dir, &mesh.triangle(t), t_max)
                && best.is_none_or(|(bt, _, _)| th < bt)
            {
                best = Some((th, t, front));
            }
        }
        best.map(|(t, tri, front)| make_hit(mesh, origin, dir, t, tri, front))
    }

    /// See [`Bvh::ray_hits`].
    pub fn ray_hits(
        mesh: &TriMesh,
        origin: &Point3<f64>,
        dir: &Vector3<f64>,
        t_max: f64,
        out: &mut Vec<RayHit>,
    ) {
        out.clear();
        for t in 0..mesh.triangles.len() as u32 {
            if let Some((th, front)) = ray_triangle(origin, dir, &mesh.triangle(t), t_max) {
                out.push(make_hit(mesh, origin, dir, th, t, front));
            }
        }
        sort_hits(out);
    }

    /// See [`Bvh::query_aabb`].
    pub fn query_aabb(mesh: &TriMesh, aabb: &Aabb, out: &mut Vec<u32>) {
        out.clear();
        out.extend(
            (0..mesh.triangles.len() as u32).filter(|&t| mesh.triangle_bounds(t).overlaps(aabb)),
        );
    }

    /// See [`Bvh::query_halfspace`].
    pub fn query_halfspace(
        mesh: &TriMesh,
        point: &Point3<f64>,
        normal: &Vector3<f64>,
        out: &mut Vec<u32>,
    ) {
        out.clear();
        out.extend((0..mesh.triangles.len() as u32).filter(|&t| {
            mesh.triangles[t as usize]
                .iter()
                .any(|&v| (mesh.vertices[v as usize] - point).dot(normal) < 0.0)
        }));
    }

    /// See [`Bvh::overlapping_pairs`].
    pub fn overlapping_pairs(
        mesh_a: &TriMesh,
        pose_wa: &Isometry3<f64>,
        mesh_b: &TriMesh,
        pose_wb: &Isometry3<f64>,
        out: &mut Vec<(u32, u32)>,
    ) {
        out.clear();
        let boxes_b: Vec<Aabb> = (0..mesh_b.triangles.len() as u32)
            .map(|t| world_triangle_bounds(mesh_b, t, pose_wb))
            .collect();
        for ta in 0..mesh_a.triangles.len() as u32 {
            let box_a = world_triangle_bounds(mesh_a, ta, pose_wa);
            for (tb, box_b) in boxes_b.iter().enumerate() {
                if box_a.overlaps(box_b) {
                    out.push((ta, tb as u32));
                }
            }
        }
    }
}

/// Recursive builder state.
struct Builder<'a> {
    boxes: &'a [Aabb],
    centroids: &'a [Point3<f64>],
    nodes: &'a mut Vec<Node>,
    order: &'a mut [u32],
    depth: usize,
}

impl Builder<'_> {
    /// Build the subtree over `order[start..end]`; returns its node index.
    fn build(&mut self, start: usize, end: usize, depth: usize) -> u32 {
        self.depth = self.depth.max(depth);
        let me = self.nodes.len();
        let mut bounds = Aabb::empty();
        let mut cbounds = Aabb::empty();
        for &t in &self.order[start..end] {
            bounds = bounds.union(&self.boxes[t as usize]);
            cbounds.grow(&self.centroids[t as usize]);
        }
        self.nodes.push(Node {
            bounds: pad_leaf(bounds),
            index: start as u32,
            count: (end - start) as u32,
        });
        if end - start <= LEAF_MAX {
            return me as u32;
        }
        let ext = cbounds.max - cbounds.min;
        let axis = ext.imax();
        let mid = if depth < SAH_DEPTH && ext[axis] > 0.0 {
            self.sah_split(start, end, axis, &cbounds)
        } else {
            None
        }
        .unwrap_or_else(|| self.median_split(start, end, axis));
        self.build(start, mid, depth + 1);
        let right = self.build(mid, end, depth + 1);
        // an inner node's padded box is the union of its children's
        let l = &self.nodes[me + 1].bounds;
        let r = &self.nodes[right as usize].bounds;
        self.nodes[me] = Node {
            bounds: l.union(r),
            index: right,
            count: 0,
        };
        me as u32
    }

    /// Binned surface-area-heuristic split on `axis`; the first index of the right half, or
    /// `None` when every candidate leaves one side empty.
    fn sah_split(&mut self, start: usize, end: usize, axis: usize, cb: &Aabb) -> Option<usize> {
        let lo = cb.min[axis];
        let scale = SAH_BINS as f64 / (cb.max[axis] - lo);
        let bin_of = |c: f64| (((c - lo) * scale) as usize).min(SAH_BINS - 1);
        let mut counts = [0usize; SAH_BINS];
        let mut bins = [Aabb::empty(); SAH_BINS];
        for &t in &self.order[start..end] {
            let k = bin_of(self.centroids[t as usize][axis]);
            counts[k] += 1;
            bins[k] = bins[k].union(&self.boxes[t as usize]);
        }
        // cost of splitting after bin k: A_left N_left + A_right N_right
        let mut right_area = [0.0; SAH_BINS];
        let mut right_count = [0usize; SAH_BINS];
        let (mut acc, mut n) = (Aabb::empty(), 0);
        for k in (1..SAH_BINS).rev() {
            acc = acc.union(&bins[k]);
            n += counts[k];
            right_area[k] = acc.surface_area();
            right_count[k] = n;
        }
        let mut best: Option<(f64, usize)> = None;
        let (mut acc, mut n) = (Aabb::empty(), 0);
        for k in 0..SAH_BINS - 1 {
            acc = acc.union(&bins[k]);
            n += counts[k];
            let (nr, ar) = (right_count[k + 1], right_area[k + 1]);
            if n == 0 || nr == 0 {
                continue;
            }
            let cost = acc.surface_area() * n as f64 + ar * nr as f64;
            if best.is_none_or(|(c, _)| cost < c) {
                best = Some((cost, k));
            }
        }
        let (_, k) = best?;
        // partition: bins 0..=k to the left
        let slice = &mut self.order[start..end];
        let mut i = 0;
        for j in 0..slice.len() {
            if bin_of(self.centroids[slice[j] as usize][axis]) <= k {
                slice.swap(i, j);
                i += 1;
            }
        }
        (i > 0 && i < slice.len()).then_some(start + i)
    }

    /// Split at the median centroid on `axis` (always two non-empty halves).
    fn median_split(&mut self, start: usize, end: usize, axis: usize) -> usize {
        let mid = (end - start) / 2;
        let centroids = self.centroids;
        self.order[start..end].select_nth_unstable_by(mid, |&a, &b| {
            centroids[a as usize][axis].total_cmp(&centroids[b as usize][axis])
        });
        start + mid
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid_mesh(n: usize) -> TriMesh {
        // an n × n flat grid in z = 0
        let mut m = TriMesh::default();
        for j in 0..=n {
            for i in 0..=n {
                m.vertices.push(Point3::new(i as f64, j as f64, 0.0));
            }
        }
        let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
        for j in 0..n {
            for i in 0..n {
                m.triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                m.triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        m
    }

    #[test]
    fn every_triangle_sits_in_exactly_one_leaf_and_leaves_are_small() {
        let m = grid_mesh(20);
        let bvh = Bvh::build(&m);
        let mut seen = vec![0; m.triangles.len()];
        for n in &bvh.nodes {
            if n.is_leaf() {
                assert!(n.count as usize <= LEAF_MAX, "leaf of {}", n.count);
                for &t in &bvh.order[n.index as usize..(n.index + n.count) as usize] {
                    seen[t as usize] += 1;
                }
            }
        }
        assert!(seen.iter().all(|&c| c == 1));
        assert!(
            bvh.depth() < 16,
            "depth {} for {} triangles",
            bvh.depth(),
            m.triangles.len()
        );
    }

    #[test]
    fn a_vertical_ray_through_a_grid_vertex_hits_the_grid() {
        let m = grid_mesh(8);
        let bvh = Bvh::build(&m);
        for j in 0..=8 {
            for i in 0..=8 {
                let o = Point3::new(i as f64, j as f64, 1.0);
                let hit = bvh.ray_cast(&m, &o, &-Vector3::z(), 10.0);
                let hit = hit.unwrap_or_else(|| panic!("ray through vertex ({i}, {j}) missed"));
                assert_eq!(hit.t, 1.0);
                assert!(hit.front_face);
                assert_eq!(
                    hit,
                    brute_force::ray_cast(&m, &o, &-Vector3::z(), 10.0).unwrap()
                );
            }
        }
    }

    #[test]
    fn refit_after_lifting_the_grid_finds_it_at_its_new_height() {
        let mut m = grid_mesh(8);
        let mut bvh = Bvh::build(&m);
        for p in &mut m.vertices {
            p.z += 0.25;
        }
        bvh.refit(&m);
        let o = Point3::new(3.3, 4.6, 1.0);
        let hit = bvh.ray_cast(&m, &o, &-Vector3::z(), 10.0).unwrap();
        assert!((hit.t - 0.75).abs() < 1e-15, "t {}", hit.t);
        assert!(bvh.root_bounds().contains(&Point3::new(0.0, 0.0, 0.25)));
    }

    #[test]
    fn an_empty_mesh_answers_nothing() {
        let m = TriMesh::default();
        let bvh = Bvh::build(&m);
        assert!(
            bvh.ray_cast(&m, &Point3::origin(), &Vector3::z(), 1.0)
                .is_none()
        );
        let mut out = vec![7];
        bvh.query_aabb(&m, &Aabb::new(Point3::origin(), Point3::origin()), &mut out);
        assert!(out.is_empty());
    }
}
