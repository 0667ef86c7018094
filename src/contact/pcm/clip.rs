//! Exact clipping of an object triangle against one terrain triangle, and exact integrals of
//! a linear field over the clipped polygon.
//!
//! The region of an object element e that a terrain triangle T claims is
//!
//!   R(e, T) = e ∩ {d_T > 0} ∩ prism(T, dir) ∩ {ℓ ≤ D},
//!
//! with d_T(x) = (p_T − x) · n_T the depth below T's plane, prism(T, dir) the points whose line
//! along `dir` meets T (x = y + ℓ dir with y ∈ T, ℓ > 0), and D the search depth. Every
//! boundary is a plane, so R is a convex polygon (Sutherland–Hodgman, one plane at a time) and
//! d_T is linear on it: ∫d dA and ∫x d dA are exact (the triangle formulas below, summed over a
//! fan). On a plane tiled by many triangles the prisms along one direction tile space, so the
//! pieces of an element add up to exactly the element clipped by the plane.

use nalgebra::{Point3, Vector3};

/// Most vertices a clipped polygon can have: 3 + one per clipping plane (5 planes), with slack
/// for round-off on nearly degenerate polygons (extra crossings beyond it are dropped, which
/// can only lose a sliver).
const MAX_VERTS: usize = 10;

/// A convex polygon (world frame).
#[derive(Debug, Clone, Copy)]
pub struct Polygon {
    v: [Point3<f64>; MAX_VERTS],
    n: usize,
}

impl Polygon {
    pub fn triangle(p: &[Point3<f64>; 3]) -> Self {
        let o = Point3::origin();
        Self {
            v: [p[0], p[1], p[2], o, o, o, o, o, o, o],
            n: 3,
        }
    }

    pub fn vertices(&self) -> &[Point3<f64>] {
        &self.v[..self.n]
    }

    /// Keep the part where m · x + c ≥ 0. Returns (non-empty, cut): whether anything is left
    /// and whether the plane removed anything.
    pub fn clip(&mut self, m: &Vector3<f64>, c: f64) -> (bool, bool) {
        let n = self.n;
        let mut g = [0.0; MAX_VERTS];
        let mut outside = 0;
        for k in 0..n {
            g[k] = m.dot(&self.v[k].coords) + c;
            outside += (g[k] < 0.0) as usize;
        }
        if outside == 0 {
            return (true, false);
        }
        if outside == n {
            self.n = 0;
            return (false, true);
        }
        let src = self.v;
        let mut m_out = 0;
        for a in 0..n {
            let b = if a + 1 == n { 0 } else { a + 1 };
            if g[a] >= 0.0 && m_out < MAX_VERTS {
                self.v[m_out] = src[a];
                m_out += 1;
            }
            // a strict sign change: the crossing point (never a duplicate of a or b)
            if ((g[a] > 0.0 && g[b] < 0.0) || (g[a] < 0.0 && g[b] > 0.0)) && m_out < MAX_VERTS {
                let s = g[a] / (g[a] - g[b]);
                self.v[m_out] = src[a] + (src[b] - src[a]) * s;
                m_out += 1;
            }
        }
        self.n = m_out;
        (m_out >= 3, true)
    }
}

/// Integrals of a linear field f over a triangle: (∫f dA, ∫x f dA, area). For a linear f,
/// ∫x f dA = A/12 (Σxᵢ Σfⱼ + Σ xᵢ fᵢ) (exact: the degree-2 moments of a triangle).
#[inline]
fn triangle_moments(p: [&Point3<f64>; 3], f: [f64; 3]) -> (f64, Vector3<f64>, f64) {
    let area = 0.5 * (p[1] - p[0]).cross(&(p[2] - p[0])).norm();
    let sf = f[0] + f[1] + f[2];
    let sx = p[0].coords + p[1].coords + p[2].coords;
    let xf = p[0].coords * f[0] + p[1].coords * f[1] + p[2].coords * f[2];
    (area * sf / 3.0, (sx * sf + xf) * (area / 12.0), area)
}

/// What one terrain triangle claims of one object element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Claim {
    /// Area of R (m²).
    pub area: f64,
    /// ∫ d dA over R (m³), d the depth below the terrain triangle's plane.
    pub depth_integral: f64,
    /// ∫ x d dA over R (m⁴, world).
    pub depth_moment: Vector3<f64>,
    /// Largest depth on R (m).
    pub max_depth: f64,
    /// Whether the search-depth plane cut R (the element reaches deeper than D).
    pub depth_limited: bool,
    /// Which of the terrain triangle's edges (bit k: edge from corner k to corner k + 1)
    /// bound R: the element reaches over that edge of the triangle.
    pub cut_edges: u8,
    /// World box of R (for contact lengths).
    pub bounds: crate::geometry::Aabb,
}

/// The region of the object triangle `e` claimed by terrain triangle `t` (unit outward normal
/// `n_t`), seen along `dir` (unit, dir · n_t < 0: from the terrain surface into the terrain),
/// searched to `search_depth` (m) along `dir`. None when nothing (of positive area) is left.
pub fn claim(
    e: &[Point3<f64>; 3],
    t: &[Point3<f64>; 3],
    n_t: &Vector3<f64>,
    dir: &Vector3<f64>,
    search_depth: f64,
) -> Option<Claim> {
    let c_plane = n_t.dot(&t[0].coords);
    let mut poly = Polygon::triangle(e);
    // below the plane: d(x) = n_t·p0 − n_t·x ≥ 0
    if !poly.clip(&-n_t, c_plane).0 {
        return None;
    }
    // inside the prism over t along dir: each edge's plane contains the edge and dir
    let mut cut_edges = 0u8;
    for k in 0..3 {
        let (a, b, c) = (&t[k], &t[(k + 1) % 3], &t[(k + 2) % 3]);
        let mut m = (b - a).cross(dir);
        let side = (c - a).dot(&m);
        if side == 0.0 || !side.is_finite() {
            return None;
        }
        if side < 0.0 {
            m = -m;
        }
        let (left, cut) = poly.clip(&m, -m.dot(&a.coords));
        if !left {
            return None;
        }
        cut_edges |= (cut as u8) << k;
    }
    // within the search depth along dir: ℓ = d / (−dir·n_t) ≤ D
    let cos = -dir.dot(n_t);
    let (left, depth_limited) = poly.clip(n_t, search_depth * cos - c_plane);
    if !left {
        return None;
    }
    let vs = poly.vertices();
    let depth = |p: &Point3<f64>| (c_plane - n_t.dot(&p.coords)).max(0.0);
    let d0 = depth(&vs[0]);
    let mut out = Claim {
        area: 0.0,
        depth_integral: 0.0,
        depth_moment: Vector3::zeros(),
        max_depth: d0,
        depth_limited,
        cut_edges,
        bounds: crate::geometry::Aabb::from_points(vs),
    };
    let mut d_prev = depth(&vs[1]);
    out.max_depth = out.max_depth.max(d_prev);
    for k in 1..vs.len() - 1 {
        let d_next = depth(&vs[k + 1]);
        out.max_depth = out.max_depth.max(d_next);
        let (i, ix, a) = triangle_moments([&vs[0], &vs[k], &vs[k + 1]], [d0, d_prev, d_next]);
        out.depth_integral += i;
        out.depth_moment += ix;
        out.area += a;
        d_prev = d_next;
    }
    (out.area > 0.0 && out.depth_integral > 0.0).then_some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: f64, y: f64, z: f64) -> Point3<f64> {
        Point3::new(x, y, z)
    }

    #[test]
    fn a_triangle_below_a_large_plane_is_claimed_whole_with_the_exact_depth_integral() {
        // element: right triangle in z = −0.01 (1 cm deep), area 0.5
        let e = [p(0.0, 0.0, -0.01), p(1.0, 0.0, -0.01), p(0.0, 1.0, -0.01)];
        let t = [p(-10.0, -10.0, 0.0), p(10.0, -10.0, 0.0), p(0.0, 10.0, 0.0)];
        let c = claim(&e, &t, &Vector3::z(), &-Vector3::z(), 0.05).unwrap();
        assert!((c.area - 0.5).abs() < 1e-14);
        assert!((c.depth_integral - 0.005).abs() < 1e-15);
        let centroid = c.depth_moment / c.depth_integral;
        assert!((centroid - Vector3::new(1.0 / 3.0, 1.0 / 3.0, -0.01)).norm() < 1e-12);
    }

    #[test]
    fn two_triangles_tiling_a_plane_claim_exactly_the_whole_element_between_them() {
        // a tilted element straddling the diagonal of a unit square split in two
        let e = [p(0.2, 0.1, 0.01), p(0.9, 0.3, -0.02), p(0.3, 0.8, -0.015)];
        let sq = [
            p(0.0, 0.0, 0.0),
            p(1.0, 0.0, 0.0),
            p(1.0, 1.0, 0.0),
            p(0.0, 1.0, 0.0),
        ];
        let dir = Vector3::new(0.3, -0.2, -1.0).normalize();
        let a = claim(&e, &[sq[0], sq[1], sq[2]], &Vector3::z(), &dir, 1.0).unwrap();
        let b = claim(&e, &[sq[0], sq[2], sq[3]], &Vector3::z(), &dir, 1.0).unwrap();
        let big = [p(-5.0, -5.0, 0.0), p(5.0, -5.0, 0.0), p(0.0, 5.0, 0.0)];
        let whole = claim(&e, &big, &Vector3::z(), &dir, 1.0).unwrap();
        let rel = ((a.depth_integral + b.depth_integral) / whole.depth_integral - 1.0).abs();
        assert!(rel < 1e-12, "tiles sum to the whole within {rel}");
        assert!((a.area + b.area - whole.area).abs() < 1e-14);
    }
}
