//! Contact geometry (DESIGN.md §6.2): at every grid node, the height and outward normal of the
//! object's lowest surface along the base normal.
//!
//! The rays of all nodes are parallel (along the base normal), so casting them is exactly a
//! z-buffer rasterisation of the object's downward-facing triangles in the base plane: a node
//! inside a triangle's projection is hit at the plane's height there, and the lowest hit wins.
//! This is the ray result itself (not the optional vertex-binning fast path), at a cost of
//! one pass over the triangles below the soil plus one test per covered node;
//! [`ray_reference`] casts the same rays through the object's AABB tree, and the tests
//! compare the two node by node.
//!
//! Reads: the object mesh, its pose in the base frame, the window. Writes: the z-buffer.

use nalgebra::{Isometry3, Point3, Vector3};

use crate::geometry::{Bvh, TriMesh};

/// No triangle hit this node.
pub const NO_HIT: u32 = u32::MAX;

/// ⌈x⌉ as an integer without a libm call (the baseline x86-64 target has no `roundsd`);
/// exact for |x| < 2⁶³.
#[inline]
fn ceil_i(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) < x { t + 1 } else { t }
}

/// The least of three finite values (a zero's sign aside, `a.min(b).min(c)` without the
/// NaN handling).
#[inline]
fn min3(a: f64, b: f64, c: f64) -> f64 {
    let m = if b < a { b } else { a };
    if c < m { c } else { m }
}

/// The greatest of three finite values (see [`min3`]).
#[inline]
fn max3(a: f64, b: f64, c: f64) -> f64 {
    let m = if b > a { b } else { a };
    if c > m { c } else { m }
}

/// A rectangle of grid nodes: i0..i0+ni along x of the base frame, j0..j0+nj along y.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Window {
    pub i0: i64,
    pub j0: i64,
    pub ni: usize,
    pub nj: usize,
}

impl Window {
    pub fn len(&self) -> usize {
        self.ni * self.nj
    }

    pub fn is_empty(&self) -> bool {
        self.ni == 0 || self.nj == 0
    }

    /// Dense index of node (i, j), which must lie inside.
    #[inline]
    pub fn index(&self, i: i64, j: i64) -> usize {
        (j - self.j0) as usize * self.ni + (i - self.i0) as usize
    }

    /// The node (i, j) of a dense index.
    #[inline]
    pub fn node(&self, k: usize) -> (i64, i64) {
        (
            self.i0 + (k % self.ni) as i64,
            self.j0 + (k / self.ni) as i64,
        )
    }

    /// Every node as (dense index, i, j) in dense order (no division per node, unlike
    /// [`Window::node`]).
    #[inline]
    pub fn nodes(&self) -> impl Iterator<Item = (usize, i64, i64)> + use<> {
        let (i0, j0, ni) = (self.i0, self.j0, self.ni);
        (0..self.nj).flat_map(move |lj| {
            (0..ni).map(move |li| (lj * ni + li, i0 + li as i64, j0 + lj as i64))
        })
    }

    pub fn contains(&self, i: i64, j: i64) -> bool {
        i >= self.i0 && j >= self.j0 && i < self.i0 + self.ni as i64 && j < self.j0 + self.nj as i64
    }

    /// The smallest window holding both (`self` if `o` is empty, and the other way round).
    pub fn union(&self, o: &Window) -> Window {
        if o.is_empty() {
            return *self;
        }
        if self.is_empty() {
            return *o;
        }
        let (i0, j0) = (self.i0.min(o.i0), self.j0.min(o.j0));
        let i1 = (self.i0 + self.ni as i64).max(o.i0 + o.ni as i64);
        let j1 = (self.j0 + self.nj as i64).max(o.j0 + o.nj as i64);
        Window {
            i0,
            j0,
            ni: (i1 - i0) as usize,
            nj: (j1 - j0) as usize,
        }
    }

    /// The nodes two windows share, if any.
    pub fn intersection(&self, o: &Window) -> Option<Window> {
        let (i0, j0) = (self.i0.max(o.i0), self.j0.max(o.j0));
        let i1 = (self.i0 + self.ni as i64).min(o.i0 + o.ni as i64);
        let j1 = (self.j0 + self.nj as i64).min(o.j0 + o.nj as i64);
        (i0 < i1 && j0 < j1).then(|| Window {
            i0,
            j0,
            ni: (i1 - i0) as usize,
            nj: (j1 - j0) as usize,
        })
    }

    /// Do two windows share nodes?
    pub fn overlaps(&self, o: &Window) -> bool {
        self.intersection(o).is_some()
    }
}

/// Rasterise the downward-facing triangles `candidates` of `mesh` (object frame, posed in the
/// base frame by `pose_bo`) into `z` and `tri` (dense over `win`, filled by the caller with
/// +inf and [`NO_HIT`]). `normals` are the triangles' outward object-frame normals.
/// Allocates the posed vertices (for tests and tools; the SCM's step poses them itself and
/// calls [`rasterise_posed`]).
#[allow(clippy::too_many_arguments)]
pub fn rasterise(
    mesh: &TriMesh,
    vertices_o: &[Point3<f64>],
    normals: &[Vector3<f64>],
    candidates: &[u32],
    pose_bo: &Isometry3<f64>,
    h: f64,
    win: &Window,
    z: &mut [f64],
    tri: &mut [u32],
) {
    let verts_b: Vec<Point3<f64>> = vertices_o.iter().map(|v| pose_bo * v).collect();
    rasterise_posed(mesh, &verts_b, normals, candidates, pose_bo, h, win, z, tri);
}

/// [`rasterise`] with the vertices already in the base frame: `verts_b[v]` = `pose_bo` ·
/// vertex v for every vertex of the candidates (a vertex is shared by about six triangles,
/// so the step poses each once). Cheap rejections come first: the facing from one row of
/// the rotation matrix (the quaternion's own normal decides near the threshold) and triangles
/// whose bounding box holds no node row or column (most facets are smaller than h).
#[allow(clippy::too_many_arguments)]
pub fn rasterise_posed(
    mesh: &TriMesh,
    verts_b: &[Point3<f64>],
    normals: &[Vector3<f64>],
    candidates: &[u32],
    pose_bo: &Isometry3<f64>,
    h: f64,
    win: &Window,
    z: &mut [f64],
    tri: &mut [u32],
) {
    // compiled with AVX2 where the CPU has it (fewer register copies)
    super::simd::with_avx2(
        #[inline(always)]
        |_| rasterise_posed_with(mesh, verts_b, normals, candidates, pose_bo, h, win, z, tri),
    )
}

/// The body of [`rasterise_posed`].
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn rasterise_posed_with(
    mesh: &TriMesh,
    verts_b: &[Point3<f64>],
    normals: &[Vector3<f64>],
    candidates: &[u32],
    pose_bo: &Isometry3<f64>,
    h: f64,
    win: &Window,
    z: &mut [f64],
    tri: &mut [u32],
) {
    let inv_h = 1.0 / h;
    let (i_lo, j_lo) = (win.i0, win.j0);
    let (i_hi, j_hi) = (win.i0 + win.ni as i64 - 1, win.j0 + win.nj as i64 - 1);
    let r = pose_bo.rotation.to_rotation_matrix();
    let rz = r.matrix().row(2).transpose();
    for &t in candidates {
        let n_o = &normals[t as usize];
        // the matrix row and the quaternion agree to ~1e-16: above the margin the quaternion's
        // normal would fail `n_b.z < -1e-12` too
        if rz.dot(n_o) > -1e-12 + 1e-14 {
            continue;
        }
        let [ia, ib, ic] = mesh.triangles[t as usize];
        let (a, b, c) = (
            verts_b[ia as usize],
            verts_b[ib as usize],
            verts_b[ic as usize],
        );
        let (ymin, ymax) = (min3(a.y, b.y, c.y), max3(a.y, b.y, c.y));
        // half-open fill rule, [ymin, ymax) × [x_left, x_right): abutting triangles (and a
        // shape whose edge runs through a node row) claim each node exactly once
        let ja0 = ceil_i(ymin * inv_h).max(j_lo);
        let ja1 = (ceil_i(ymax * inv_h) - 1).min(j_hi);
        if ja0 > ja1 {
            continue;
        }
        // no node column in the x-range (a row's ends are interpolated along the edges and may
        // overshoot the corners by round-off: the margin of 1e-6 node keeps this test exact)
        let (xmin, xmax) = (min3(a.x, b.x, c.x), max3(a.x, b.x, c.x));
        let (ci0, ci1) = (
            ceil_i(xmin * inv_h - 1e-6).max(i_lo),
            (ceil_i(xmax * inv_h + 1e-6) - 1).min(i_hi),
        );
        if ci0 > ci1 {
            continue;
        }
        let n_b = pose_bo.rotation * n_o;
        if n_b.z >= -1e-12 {
            continue;
        }
        // twice the signed projected area
        let area2 = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
        if area2.abs() < 1e-20 {
            continue;
        }
        // the facet's plane: z = z_a − (n_x (x − x_a) + n_y (y − y_a)) / n_z
        let (gx, gy) = (-n_b.x / n_b.z, -n_b.y / n_b.z);
        // one candidate column c (a facet narrower than h: most rim strips): a row holds it
        // iff x_left/h ≤ c < x_right/h, the same test as ⌈x_left/h⌉ ≤ c ≤ ⌈x_right/h⌉ − 1;
        // with the plane's height at the column less its row term
        let single = (ci0 == ci1).then(|| (ci0 as f64, a.z + gx * (ci0 as f64 * h - a.x)));
        // and only the rows near the facet's extent along that column: the y-range of the
        // facet within a slab of ± SLAB_NODES h about the column, one row more each side. A
        // row outside it lies off the facet by more than the slab's half-width at the column,
        // far beyond the row test's round-off, so the test would pass it over: the same
        // nodes (a one-column strip triangle of a rim covers its column over a part of its
        // rows only, about half of them on average)
        let (ja0, ja1) = match single {
            Some((cf, _)) => {
                let Some((lo, hi)) = column_extent([a, b, c], cf * h, SLAB_NODES * h) else {
                    continue;
                };
                (ja0.max(ceil_i(lo * inv_h) - 1), ja1.min(ceil_i(hi * inv_h)))
            }
            None => (ja0, ja1),
        };
        // the sloped edges as (y_lo, y_hi, x at y_lo, dx/dy): one division per edge, not per
        // row; a (near-)horizontal edge bounds its own row by its two end points. Unused
        // slots hold no row (y_lo = f64::MAX)
        let mut edges = [(f64::MAX, f64::MIN, 0.0, 0.0); 3];
        let mut ne = 0;
        let mut flat: Option<(f64, f64, f64, f64)> = None;
        for (p, q) in [(a, b), (b, c), (c, a)] {
            let (lo, hi) = if p.y <= q.y { (p, q) } else { (q, p) };
            let dy = hi.y - lo.y;
            if dy > 1e-15 {
                edges[ne] = (lo.y, hi.y, lo.x, (hi.x - lo.x) / dy);
                ne += 1;
            } else {
                flat = Some((lo.y, hi.y, lo.x.min(hi.x), lo.x.max(hi.x)));
            }
        }
        // the nodes of row j (at y = j h) between x_left and x_right (a macro: written out
        // in each of the loops below, where `continue` is the next row)
        macro_rules! fill {
            ($j:expr, $y:expr, $xl:expr, $xr:expr) => {{
                let (j, y, xl, xr): (i64, f64, f64, f64) = ($j, $y, $xl, $xr);
                if xl > xr {
                    continue;
                }
                let (i0, i1) = match single {
                    Some((cf, z_col)) => {
                        // the one node of the row (`z_row` below with its column term
                        // precomputed: the same sums)
                        if xl * inv_h <= cf && cf < xr * inv_h {
                            let k = win.index(ci0, j);
                            let zz = z_col + gy * (y - a.y);
                            if zz < z[k] {
                                z[k] = zz;
                                tri[k] = t;
                            }
                        }
                        continue;
                    }
                    None => (
                        ceil_i(xl * inv_h).max(i_lo),
                        (ceil_i(xr * inv_h) - 1).min(i_hi),
                    ),
                };
                if i0 > i1 {
                    continue;
                }
                let row = win.index(i0, j);
                let z_row = a.z + gx * (i0 as f64 * h - a.x) + gy * (y - a.y);
                for m in 0..(i1 - i0 + 1) as usize {
                    let zz = z_row + gx * (m as f64 * h);
                    let k = row + m;
                    if zz < z[k] {
                        z[k] = zz;
                        tri[k] = t;
                    }
                }
            }};
        }
        // the row's x-interval inside the triangle (scanline): the minimum and maximum of
        // the edges holding the row (the values are finite, and a zero's sign changes
        // neither the tests nor the columns in `fill`), each edge's x by the same expression
        let at = |e: (f64, f64, f64, f64), y: f64| e.2 + (y - e.0) * e.3;
        let holds = |e: (f64, f64, f64, f64), y: f64| (y >= e.0) & (y <= e.1);
        match (ne, flat) {
            (3, None) => {
                // three sloped edges (a tilted triangle; their corners' y all differ): the
                // long one from the lowest to the highest corner holds every row the
                // triangle covers, the lower short edge the rows up to the middle corner and
                // the upper one those from it, so a row evaluates only the edges holding it
                let [e0, e1, e2] = edges;
                // the upper short edge starts at the middle corner: the greatest y_lo
                let (upper, p, q) = if e0.0 > e1.0 && e0.0 > e2.0 {
                    (e0, e1, e2)
                } else if e1.0 > e2.0 {
                    (e1, e0, e2)
                } else {
                    (e2, e0, e1)
                };
                let (long, lower) = if p.1 > q.1 { (p, q) } else { (q, p) };
                for j in ja0..ja1 + 1 {
                    let y = j as f64 * h;
                    if !holds(long, y) {
                        continue;
                    }
                    let x = at(long, y);
                    let (mut xl, mut xr) = (x, x);
                    // (y ≥ the lower edge's y_lo, the lowest corner, and ≤ the upper edge's
                    // y_hi, the highest: one test each)
                    if y <= lower.1 {
                        let x = at(lower, y);
                        xl = if x < xl { x } else { xl };
                        xr = if x > xr { x } else { xr };
                    }
                    if y >= upper.0 {
                        let x = at(upper, y);
                        xl = if x < xl { x } else { xl };
                        xr = if x > xr { x } else { xr };
                    }
                    fill!(j, y, xl, xr);
                }
            }
            (2, Some((ylo, yhi, x0, x1))) => {
                // two sloped edges and a (near-)horizontal one (an axis-aligned rim strip)
                let [e0, e1, _] = edges;
                for j in ja0..ja1 + 1 {
                    let y = j as f64 * h;
                    let (mut xl, mut xr) = (f64::INFINITY, f64::NEG_INFINITY);
                    for e in [e0, e1] {
                        let (x, on) = (at(e, y), holds(e, y));
                        xl = if on & (x < xl) { x } else { xl };
                        xr = if on & (x > xr) { x } else { xr };
                    }
                    if y >= ylo - 1e-15 && y <= yhi + 1e-15 {
                        xl = if x0 < xl { x0 } else { xl };
                        xr = if x1 > xr { x1 } else { xr };
                    }
                    fill!(j, y, xl, xr);
                }
            }
            _ => {
                // every slot evaluated and the edges holding the row selected, without a
                // branch per edge
                for j in ja0..ja1 + 1 {
                    let y = j as f64 * h;
                    let (mut xl, mut xr) = (f64::INFINITY, f64::NEG_INFINITY);
                    for &e in &edges {
                        let (x, on) = (at(e, y), holds(e, y));
                        xl = if on & (x < xl) { x } else { xl };
                        xr = if on & (x > xr) { x } else { xr };
                    }
                    if let Some((ylo, yhi, x0, x1)) = flat
                        && y >= ylo - 1e-15
                        && y <= yhi + 1e-15
                    {
                        xl = if x0 < xl { x0 } else { xl };
                        xr = if x1 > xr { x1 } else { xr };
                    }
                    fill!(j, y, xl, xr);
                }
            }
        }
    }
}

/// Half-width of the slab about a column in which [`column_extent`] measures a facet (node
/// units): far above the round-off of the row test (about 1e-16 of the coordinates), far
/// below a node spacing.
const SLAB_NODES: f64 = 1e-6;

/// The y-range of triangle `t` (base-plane projection) within the slab |x − `xc`| ≤ `d`,
/// or `None` where it misses the slab: the extremes of the clipped triangle lie at its
/// corners inside the slab and where its edges cross the slab's two sides.
#[inline]
fn column_extent(t: [Point3<f64>; 3], xc: f64, d: f64) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in &t {
        if (p.x - xc).abs() <= d {
            lo = lo.min(p.y);
            hi = hi.max(p.y);
        }
    }
    for (p, q) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
        for xs in [xc - d, xc + d] {
            // (strictly across: an end on the side is a corner inside the slab, above)
            if (p.x - xs) * (q.x - xs) < 0.0 {
                let y = p.y + (xs - p.x) * (q.y - p.y) / (q.x - p.x);
                lo = lo.min(y);
                hi = hi.max(y);
            }
        }
    }
    (lo <= hi).then_some((lo, hi))
}

/// The same heights by casting one ray per node up the base normal through the AABB tree
/// (the lowest front-facing hit), for checking [`rasterise`].
pub fn ray_reference(
    mesh: &TriMesh,
    bvh: &Bvh,
    pose_bo: &Isometry3<f64>,
    h: f64,
    win: &Window,
    z_start: f64,
) -> Vec<(f64, u32)> {
    let inv = pose_bo.inverse();
    let dir_o = inv.rotation * Vector3::z();
    let mut hits = Vec::new();
    let mut out = vec![(f64::INFINITY, NO_HIT); win.len()];
    for k in 0..win.len() {
        let (i, j) = win.node(k);
        let origin_o = inv * Point3::new(i as f64 * h, j as f64 * h, z_start);
        bvh.ray_hits(mesh, &origin_o, &dir_o, f64::INFINITY, &mut hits);
        if let Some(hit) = hits.iter().find(|hit| hit.front_face) {
            out[k] = (z_start + hit.t, hit.triangle);
        }
    }
    out
}
