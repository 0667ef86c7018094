//! Polygonal Contact Model (DESIGN.md §7; the seed's slides "PCM / 1–4"): rigid terrain and
//! rocks as world-fixed triangle meshes with an elastic surface layer, against the contact
//! objects (wheel meshes, plates, URDF shapes).
//!
//! One step, per object, in a fixed order (deterministic on any thread count):
//!
//! 1. **Broad phase** — [`Bvh::overlapping_pairs`] of the object's tree (posed) against each
//!    terrain mesh's broad-phase tree, whose boxes hold everything within the search depth D
//!    on the inner side of each terrain triangle ([`terrain_mesh::BroadPhaseMesh`]), so
//!    elements wholly inside the terrain are found too. Pairs are grouped by object triangle (the contact element).
//! 2. **Penetration** (on the object's side, [`clip`]) — element e with outward normal n_e
//!    and a terrain triangle T (normal n_T) that faces it (cos = −n_e · n_T > 0): T claims the
//!    part of e that lies below T's plane and whose line along n_e meets T, within D. On it the
//!    penetration along the element normal is u = d_T / cos (d_T the depth below T's plane):
//!    the distance from the element back along −n_e to the terrain surface, as DESIGN.md §7
//!    and the cylinder closed form take it. Why this choice: (a) for a plane, however it is
//!    triangulated, the claims of its triangles tile the element exactly, so the result is the
//!    rigid plane's (`ground.rs`) exact clipping; (b) at a convex terrain edge (a step's lip,
//!    a rock's ridge), a point of the element lies behind both faces but its line along n_e
//!    meets only one of them, so nothing is counted twice, and the force stays along the
//!    element normal, through a wheel's axle, as for a rigid corner pressed into the wheel's
//!    layer; (c) everything is a plane clip, so ∫u dA and its centroid are exact on the
//!    clipped polygon. Where the n_e-lines of one element cross a mesh's surface twice (an
//!    overhang seen along n_e), both crossings within D count (a documented limitation).
//! 3. **Force law** — F_n = max(0, (K/s) ∫u dA + d A u̇) along −n_e at the centroid of u,
//!    u̇ = v · n_e the rate of penetration (damping never pulls). **Steep faces** hand over to
//!    the terrain's own layer exactly as on the rigid plane: where the element turns edge-on
//!    to T, u = d/cos grows without bound (a grouser flank on a flat rock) and the terrain's
//!    layer takes the load instead, F = max(0, (K/s) ∫d dA − d A v · n_T) along n_T (claims
//!    then taken along −n_T), blended by a smoothstep in cos between 0.5 and 0.866 (tilt
//!    60°–30°). **Except near a sharp convex terrain edge** (a claim reaching over it or within
//!    D of it: a step's lip, a box corner; [`terrain_mesh::SHARP_EDGE_DEG`]): there a rigid
//!    corner presses into the object's layer, u stays bounded by the corner, and the
//!    wheel-layer law holds at any tilt — at a lip the wheel faces the wall at the contact
//!    angle β, and the force must stay radial for the climb limit tan β ≤ μ.
//! 4. **Friction** — capped at μ |F_n|, at the normal-force centroid. On a face: one
//!    persistent anchor per element ([`AnchorSet`], DESIGN.md §5) in the terrain's tangent
//!    plane (the claims' mean n_T), as on the rigid plane, so that pressing into the layer is
//!    not slip (a sphere bouncing straight down feels no friction). Near a sharp edge: one
//!    tangential spring per (object, edge) for the whole patch ([`EdgeContact`]), integrated
//!    from the slip velocity, in the plane normal to the patch's normal force (the wheel's
//!    tangent plane: the terrain has none at an edge). Why: the patch at a lip is only a few
//!    penetrations wide, no wider than the anchors' pre-sliding stretch, so per-element
//!    anchors lose their load as the wheel's material flows through the patch while it
//!    winds up; with them a wheel failed to climb a step at 0.95 of the critical height.
//! 5. **Materials** — per terrain triangle ([`Material`]: E, ν, s, d, μ), combined with an
//!    optional layer on the objects' side ([`material::combine`]: K/s and G/s in series, d by
//!    the low-frequency Kelvin–Voigt match, μ the geometric mean).
//!
//! Reads: object poses and velocities (kinematics). Writes: per-object wrenches (added to
//! what other models put there), the anchors. Allocates nothing after warm-up (scratch
//! vectors are kept).
//!
//! **Mixed terrain (rocks in SCM soil).** The PCM holds only the rocks; it is evaluated after
//! the soil model and its forces add. The SCM must, at each soil node (x, y), ask
//! [`PcmTerrain::top_height`]: where a rock surface lies above the soil surface the node is
//! PCM-only (no soil pressure, shear or flow there; the rock is static, so the answer can be
//! cached per node on first touch), and soil flow should not deposit onto such nodes. A wheel
//! pressing soil beside a half-buried rock then feels the soil at the soil nodes and the rock
//! through the PCM, and nothing twice.

pub mod clip;
pub mod material;
pub mod sources;
pub mod terrain_mesh;

pub use material::{ContactLaw, Material, MaterialError, combine};
pub use terrain_mesh::TerrainMesh;

use nalgebra::{Isometry3, Point3, Rotation3, Vector3};

use self::terrain_mesh::BroadPhaseMesh;
use super::anchors::{AnchorLaw, AnchorSet};
use super::objects::{ContactObject, FlexRim};
use super::{ContactModel, ObjectForce};
use crate::dynamics::Kinematics;
use crate::geometry::Bvh;

/// Steep-face hand-over window, the rigid plane's (`ground.rs`): the wheel-layer law holds
/// for cos = −n_e · n_T ≥ 0.866 (tilt below 30°), the terrain-layer law for cos ≤ 0.5 (tilt
/// above 60°), a smoothstep between — except near sharp terrain edges (see the module doc).
const HANDOVER_COS: [f64; 2] = [0.5, 0.866];

/// Elements facing a terrain triangle less than this (cos) are edge-on and never touch it.
const MIN_FACING: f64 = 1e-9;

/// How candidate pairs are found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BroadPhase {
    /// AABB trees on both sides (the default).
    Tree,
    /// Every object triangle against every terrain triangle: the reference the tree is tested
    /// against; O(N M), for tests only.
    BruteForce,
}

/// Options of the PCM.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PcmOptions {
    /// Search depth D (m): the deepest penetration, along the claim direction, that is
    /// detected; deeper parts of an element add no force (counted as `pcm.depth_limited`).
    /// Default 0.005: ten times the static penetration of a rover wheel at the default
    /// penalty (≈ 0.5 mm) and above the deepest transient in the tests (3.6 mm, a sphere
    /// dropped from 5 cm), yet below the thickness of any terrain feature (it must be: a point
    /// within D behind a face is taken to be inside the solid). The broad phase's cost grows
    /// with D (a grousered wheel on a rock field: 5000 evaluations/s at 5 mm, 1500 at 10 mm).
    /// Range (0, 1].
    pub search_depth: f64,
    /// An elastic layer on the objects' side (all objects), in series with the terrain's;
    /// None (default): rigid objects, the terrain's layer alone (as the rigid plane).
    pub object_layer: Option<Material>,
    /// Damping time of the tangential anchors (s); None (default): the time step, as the
    /// rigid plane (numerical damping of the stick mode that vanishes as dt → 0).
    pub anchor_damping_time: Option<f64>,
    pub broad_phase: BroadPhase,
    /// World ← base rotation, for [`ContactModel::surface_height`] on a sloped base. Default
    /// identity.
    pub rot_wb: Rotation3<f64>,
}

impl Default for PcmOptions {
    fn default() -> Self {
        Self {
            search_depth: 0.005,
            object_layer: None,
            anchor_damping_time: None,
            broad_phase: BroadPhase::Tree,
            rot_wb: Rotation3::identity(),
        }
    }
}

/// One element in contact in the last evaluation (for tests, probes and reports).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElementContact {
    /// Index of the object (in the slice passed to `evaluate`).
    pub object: u32,
    /// The object triangle.
    pub element: u32,
    /// Terrain triangles claiming part of the element.
    pub claims: u32,
    /// Claimed area (m²).
    pub area: f64,
    /// ∫u dA (m³): the penetration volume along the element normal (wheel-layer part) plus
    /// ∫d dA of the terrain-layer part.
    pub penetration_volume: f64,
    /// Largest depth below the terrain surface (m).
    pub max_depth: f64,
    /// Normal force on the object (N, world).
    pub normal_force_w: Vector3<f64>,
    /// Friction force of the element's anchor on the object (N, world); zero for an element
    /// near a sharp edge, whose friction is its edge patch's ([`PcmTerrain::edge_contacts`]).
    pub friction_force_w: Vector3<f64>,
    /// Where the friction acts (the normal-force centroid, world).
    pub point_w: Point3<f64>,
}

/// Counters for `--stats`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PcmCounters {
    pub evaluations: u64,
    /// Candidate (element, terrain triangle) pairs from the broad phase.
    pub candidate_pairs: u64,
    /// Pairs with a claimed region.
    pub claims: u64,
    /// Elements in contact (summed over evaluations).
    pub elements: u64,
    /// Claims cut by the search depth.
    pub depth_limited: u64,
    /// Object-evaluations, and those whose bounding box overlapped no terrain mesh (no
    /// tree query, no element work).
    pub object_steps: u64,
    pub skipped_objects: u64,
}

/// Terrain meshes as a contact model.
#[derive(Debug, Clone)]
pub struct PcmTerrain {
    meshes: Vec<TerrainMesh>,
    broad: Vec<BroadPhaseMesh>,
    /// Terrain meshes whose root box the last gathered object overlapped.
    gathered_sources: usize,
    /// Contact law of each mesh's materials against the objects.
    laws: Vec<Vec<ContactLaw>>,
    options: PcmOptions,
    anchors: Vec<AnchorSet>,
    pairs: Vec<(u32, u32)>,
    /// (object triangle, mesh, terrain triangle), grouped by object triangle.
    candidates: Vec<(u32, u32, u32)>,
    contacts: Vec<ElementContact>,
    /// Friction springs of contacts over sharp terrain edges.
    patches: Vec<EdgePatch>,
    /// Flexible rims: each object's segment deflections (m), and the solve's scratch
    /// (segment, candidate range of one element).
    flex: Vec<Vec<f64>>,
    flex_groups: Vec<(u16, u32, u32)>,
    counters: PcmCounters,
}

/// One claim of an element on a terrain triangle, with the law's blend.
struct ElementClaim {
    claim: clip::Claim,
    /// Weight of the wheel-layer law (1: along the element normal, 0: the terrain's).
    w: f64,
    cos: f64,
    n_t: Vector3<f64>,
    /// The sharp terrain edge the claim belongs to (edge contact).
    edge: Option<(u32, u32)>,
}

/// Per-element sums over its claims.
#[derive(Debug, Clone, Copy)]
struct ElementSums {
    claims: u32,
    area: f64,
    /// Σ w k ∫u dA, Σ w k ∫x u dA, Σ w d A: the wheel-layer part.
    k_iu: f64,
    k_ixu: Vector3<f64>,
    d_area: f64,
    /// Σ k A and Σ G/s A (time-step check, anchors).
    k_area: f64,
    kt_area: f64,
    /// Friction weighted by the claims' elastic forces.
    mu_force: f64,
    force: f64,
    /// The terrain-layer part, already applied: Σ F n_T, Σ |F| x, Σ |F|.
    ground_f: Vector3<f64>,
    ground_fx: Vector3<f64>,
    ground_fsum: f64,
    /// The terrain-layer part of the claims sharing the first such claim's normal (a plane
    /// however triangulated), applied once per element as on the rigid plane:
    /// Σ (1 − w) k ∫d dA, Σ (1 − w) k ∫x d dA, Σ (1 − w) d A.
    plane_normal: Vector3<f64>,
    plane_k: f64,
    plane_kx: Vector3<f64>,
    plane_d: f64,
    volume: f64,
    max_depth: f64,
    /// Σ ∫d dA n_T over the claims (the terrain's tangent plane of a face contact), and
    /// the first sharp terrain edge a claim reaches over (edge contact): (mesh, vertex, vertex).
    face_normal: Vector3<f64>,
    edge: Option<(u32, u32, u32)>,
}

/// The friction of an object against one sharp terrain edge (a step's lip): one tangential
/// spring for the whole contact patch along the edge, integrated from the slip velocity at the
/// patch centroid (Cundall & Strack 1979, "A discrete numerical model for granular
/// assemblies", Géotechnique 29(1)). Why not the elements' anchors: the patch at a lip is a
/// few penetrations wide, as narrow as the anchors' pre-sliding stretch (3 μ ū at G/K = 1/3),
/// so while a driven wheel winds up against the lip its material flows through the patch and
/// fresh anchors (zero stretch) keep replacing loaded ones: the lip would hold only about 80 %
/// of μ F_n however stiff the layer. A spring tied to the edge, not to wheel material, keeps
/// its stretch while elements come and go, and rolling (zero slip at the contact) does not
/// wind it up.
#[derive(Debug, Clone, Copy, PartialEq)]
struct EdgePatch {
    object: u32,
    /// (mesh, lower vertex, higher vertex) of the terrain edge.
    edge: (u32, u32, u32),
    /// Tangential spring stretch (m, world).
    stretch: Vector3<f64>,
    touched: bool,
    // this step's sums over the patch's elements
    normal: Vector3<f64>,
    fx: Vector3<f64>,
    fsum: f64,
    area: f64,
    kt_area: f64,
    mu_force: f64,
    force: f64,
    /// The friction applied this step (N, world) and where.
    friction: Vector3<f64>,
    point: Point3<f64>,
}

/// One contact over a sharp terrain edge in the last evaluation (see [`EdgePatch`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeContact {
    pub object: u32,
    /// (terrain mesh, lower vertex, higher vertex) of the edge.
    pub edge: (u32, u32, u32),
    /// Σ normal force of the patch's elements (N, world).
    pub normal_force_w: Vector3<f64>,
    /// The patch's friction force (N, world), at `point_w`.
    pub friction_force_w: Vector3<f64>,
    pub point_w: Point3<f64>,
    /// Coulomb coefficient of the patch.
    pub friction: f64,
}

impl ElementSums {
    const ZERO: ElementSums = ElementSums {
        claims: 0,
        area: 0.0,
        k_iu: 0.0,
        k_ixu: Vector3::new(0.0, 0.0, 0.0),
        d_area: 0.0,
        k_area: 0.0,
        kt_area: 0.0,
        mu_force: 0.0,
        force: 0.0,
        ground_f: Vector3::new(0.0, 0.0, 0.0),
        ground_fx: Vector3::new(0.0, 0.0, 0.0),
        ground_fsum: 0.0,
        plane_normal: Vector3::new(0.0, 0.0, 0.0),
        plane_k: 0.0,
        plane_kx: Vector3::new(0.0, 0.0, 0.0),
        plane_d: 0.0,
        volume: 0.0,
        max_depth: 0.0,
        face_normal: Vector3::new(0.0, 0.0, 0.0),
        edge: None,
    };
}

/// The sharp edge of terrain triangle `b` that a claim on it reaches over or whose segment
/// lies within `depth` of the claim's centroid: (lower vertex, higher vertex).
fn near_sharp_edge(tm: &TerrainMesh, b: u32, cl: &clip::Claim, depth: f64) -> Option<(u32, u32)> {
    let sharp = tm.sharp_edges[b as usize];
    if sharp == 0 {
        return None;
    }
    let tri = tm.mesh.triangles[b as usize];
    let x = Point3::from(cl.depth_moment / cl.depth_integral);
    (0..3).find_map(|k| {
        if sharp & (1 << k) == 0 {
            return None;
        }
        let (p, q) = (tri[k], tri[(k + 1) % 3]);
        let near = cl.cut_edges & (1 << k) != 0
            || segment_distance(
                &x,
                &tm.mesh.vertices[p as usize],
                &tm.mesh.vertices[q as usize],
            ) <= depth;
        near.then_some((p.min(q), p.max(q)))
    })
}

/// Distance from x to the segment a–b (m).
fn segment_distance(x: &Point3<f64>, a: &Point3<f64>, b: &Point3<f64>) -> f64 {
    let ab = b - a;
    let l2 = ab.norm_squared();
    let t = if l2 > 0.0 {
        ((x - a).dot(&ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (x - (a + ab * t)).norm()
}

fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// The end of the run of items from `i` that share `key` (the slice grouped by it).
fn run_end<T, K: PartialEq>(items: &[T], i: usize, key: impl Fn(&T) -> K) -> usize {
    let k = key(&items[i]);
    i + 1 + items[i + 1..].iter().take_while(|x| key(x) == k).count()
}

/// Weight of the wheel-layer law for an element facing a terrain triangle with cos.
#[inline]
fn wheel_law_weight(cos: f64) -> f64 {
    smoothstep((cos - HANDOVER_COS[0]) / (HANDOVER_COS[1] - HANDOVER_COS[0]))
}

impl PcmTerrain {
    /// Terrain meshes with options. Objects are sized on the first evaluation.
    pub fn new(meshes: Vec<TerrainMesh>, options: PcmOptions) -> Self {
        assert!(
            options.search_depth > 0.0 && options.search_depth.is_finite(),
            "the PCM search depth must be positive"
        );
        let broad = meshes
            .iter()
            .map(|m| BroadPhaseMesh::new(&m.mesh, &m.normals, options.search_depth))
            .collect();
        let laws = meshes
            .iter()
            .map(|m| {
                m.materials
                    .iter()
                    .map(|mat| combine(mat, options.object_layer.as_ref()))
                    .collect()
            })
            .collect();
        Self {
            meshes,
            broad,
            gathered_sources: 0,
            laws,
            options,
            anchors: Vec::new(),
            pairs: Vec::new(),
            candidates: Vec::new(),
            contacts: Vec::new(),
            patches: Vec::with_capacity(16),
            flex: Vec::new(),
            flex_groups: Vec::new(),
            counters: PcmCounters::default(),
        }
    }

    pub fn meshes(&self) -> &[TerrainMesh] {
        &self.meshes
    }

    pub fn options(&self) -> &PcmOptions {
        &self.options
    }

    /// The elements in contact in the last evaluation, by object then element.
    pub fn contacts(&self) -> &[ElementContact] {
        &self.contacts
    }

    /// The contacts over sharp terrain edges in the last evaluation.
    pub fn edge_contacts(&self) -> impl Iterator<Item = EdgeContact> + '_ {
        self.patches.iter().map(|p| EdgeContact {
            object: p.object,
            edge: p.edge,
            normal_force_w: p.normal,
            friction_force_w: p.friction,
            point_w: p.point,
            friction: if p.force > 0.0 {
                p.mu_force / p.force
            } else {
                0.0
            },
        })
    }

    pub fn pcm_counters(&self) -> &PcmCounters {
        &self.counters
    }

    /// The stiffest normal foundation modulus K/s of any terrain material against the objects
    /// (Pa/m).
    pub fn max_stiffness(&self) -> f64 {
        self.laws
            .iter()
            .flatten()
            .map(|l| l.stiffness)
            .fold(0.0, f64::max)
    }

    /// The highest terrain surface above the world point (x, y) (m, world z), by a vertical
    /// ray from above every mesh down through their trees; None where no mesh lies under the
    /// point. For the SCM: a soil node whose soil surface is below this is PCM-only.
    pub fn top_height(&self, x_w: f64, y_w: f64) -> Option<f64> {
        self.surface_along(&Point3::new(x_w, y_w, 0.0), &Vector3::z())
    }

    /// The highest surface along `up` (unit) through point p: the largest s with p + s up on a
    /// mesh.
    fn surface_along(&self, p: &Point3<f64>, up: &Vector3<f64>) -> Option<f64> {
        let mut best: Option<f64> = None;
        for m in &self.meshes {
            let b = m.bvh.root_bounds();
            if b.is_empty() {
                continue;
            }
            // from above the mesh's box along up, down to below it
            let (mut hi, mut lo) = (f64::NEG_INFINITY, f64::INFINITY);
            for k in 0..8 {
                let c = Point3::new(
                    if k & 1 == 0 { b.min.x } else { b.max.x },
                    if k & 2 == 0 { b.min.y } else { b.max.y },
                    if k & 4 == 0 { b.min.z } else { b.max.z },
                );
                let s = (c - p).dot(up);
                hi = hi.max(s);
                lo = lo.min(s);
            }
            let reach = hi + 1.0;
            let origin = p + up * reach;
            if let Some(hit) = m.bvh.ray_cast(&m.mesh, &origin, &-up, reach - lo + 1.0) {
                let s = reach - hit.t;
                best = Some(best.map_or(s, |b: f64| b.max(s)));
            }
        }
        best
    }

    /// Size the per-object state for these objects (allocates on the first call only).
    fn ensure_state(&mut self, objects: &[ContactObject]) {
        let fits = self.anchors.len() == objects.len()
            && self
                .anchors
                .iter()
                .zip(objects)
                .all(|(a, o)| a.slots.len() == o.mesh.triangles.len());
        if !fits {
            self.anchors = objects
                .iter()
                .map(|o| AnchorSet::new(o.mesh.triangles.len()))
                .collect();
            self.flex = objects
                .iter()
                .map(|o| vec![0.0; o.flex.as_ref().map_or(0, |f| f.segments)])
                .collect();
        }
    }

    /// The claim of element `e` (world corners, outward normal `n_e`) on triangle `b` of
    /// mesh `m`: the law's blend by facing, and over a sharp terrain edge the wheel-layer law
    /// along the element normal (a rigid corner pressed into the object's layer, so the law
    /// holds however steep the element: u stays bounded by the corner).
    fn element_claim(
        &self,
        e: &[Point3<f64>; 3],
        n_e: &Vector3<f64>,
        m: u32,
        b: u32,
        depth: f64,
    ) -> Option<ElementClaim> {
        let tm = &self.meshes[m as usize];
        let n_t = tm.normals[b as usize];
        let cos = -n_e.dot(&n_t);
        if cos <= MIN_FACING {
            return None;
        }
        let tri_pts = tm.mesh.triangle(b);
        let mut w = wheel_law_weight(cos);
        let dir = if w >= 1.0 {
            *n_e
        } else {
            (n_e * w - n_t * (1.0 - w)).normalize()
        };
        let mut claim = clip::claim(e, &tri_pts, &n_t, &dir, depth)?;
        // near a sharp edge (the claim reaches over it, or its centroid lies within the
        // search depth of it) the claim belongs to that edge's contact
        let edge = near_sharp_edge(tm, b, &claim, depth);
        if edge.is_some() && w < 1.0 {
            w = 1.0;
            claim = clip::claim(e, &tri_pts, &n_t, n_e, depth)?;
        }
        Some(ElementClaim {
            claim,
            w,
            cos,
            n_t,
            edge,
        })
    }

    /// The elastic normal force (N, no damping) of element `a` of `obj` with its corners
    /// moved radially inward by `delta`, over the candidate range `group`.
    fn element_elastic_force(
        &self,
        obj: &ContactObject,
        pose_wo: &Isometry3<f64>,
        a: u32,
        delta: f64,
        group: std::ops::Range<usize>,
        depth: f64,
    ) -> f64 {
        let n_e = pose_wo.rotation * obj.normals[a as usize];
        let tri = obj.mesh.triangles[a as usize];
        let e = tri.map(|v| pose_wo * FlexRim::deflected(&obj.mesh.vertices[v as usize], delta));
        let mut f = 0.0;
        for c in group {
            let (_, m, b) = self.candidates[c];
            if let Some(ec) = self.element_claim(&e, &n_e, m, b, depth) {
                let tm = &self.meshes[m as usize];
                let law = &self.laws[m as usize][tm.material_index(b)];
                let d = ec.claim.depth_integral;
                f += law.stiffness * (ec.w * d / ec.cos + (1.0 - ec.w) * d);
            }
        }
        f
    }

    /// A flexible rim (DESIGN.md §8) on the terrain meshes: every segment in contact
    /// balances its spring–damper against the elastic force of its elements (the terrain's
    /// layer in series with the segment spring, [`super::objects::FlexRim::solve_segment`]);
    /// segments out of contact spring back, damped. Returns the largest deflection of a
    /// segment in contact.
    fn solve_flex(
        &mut self,
        k: usize,
        obj: &ContactObject,
        pose_wo: &Isometry3<f64>,
        dt: f64,
        depth: f64,
    ) -> f64 {
        let Some(flex) = &obj.flex else {
            return 0.0;
        };
        if self.flex[k].len() != flex.segments {
            self.flex[k].clear();
            self.flex[k].resize(flex.segments, 0.0);
        }
        // the candidate range of every element, by segment
        self.flex_groups.clear();
        let mut i = 0;
        while i < self.candidates.len() {
            let a = self.candidates[i].0;
            let j = run_end(&self.candidates, i, |c| c.0);
            self.flex_groups
                .push((flex.triangle_segment[a as usize], i as u32, j as u32));
            i = j;
        }
        self.flex_groups.sort_unstable();
        // the undeflected surface may lie up to δ_max deeper than the deflected one: claims
        // searched that much deeper keep the force monotone in δ (deflecting only unloads),
        // so the root is the equilibrium, never a spurious one where the search depth cuts
        // the undeflected element away
        let depth = depth + flex.max_deflection;
        let mut deepest = 0.0_f64;
        let mut g = 0;
        while g < self.flex_groups.len() {
            let seg = self.flex_groups[g].0;
            let h = run_end(&self.flex_groups, g, |e| e.0);
            let force = |delta: f64| {
                self.flex_groups[g..h]
                    .iter()
                    .map(|&(_, i, j)| {
                        let a = self.candidates[i as usize].0;
                        self.element_elastic_force(
                            obj,
                            pose_wo,
                            a,
                            delta,
                            i as usize..j as usize,
                            depth,
                        )
                    })
                    .sum::<f64>()
            };
            let prev = self.flex[k][seg as usize];
            let d = if force(0.0) > 0.0 {
                let (d, _) = flex.solve_segment(prev, dt, force);
                deepest = deepest.max(d);
                d
            } else {
                flex.relaxed(prev, dt)
            };
            self.flex[k][seg as usize] = d;
            g = h;
        }
        // segments without candidates spring back (damped)
        for s in 0..flex.segments {
            if !self.flex_groups.iter().any(|e| e.0 as usize == s) {
                self.flex[k][s] = flex.relaxed(self.flex[k][s], dt);
            }
        }
        deepest
    }

    /// Gather the candidate pairs of object `k`, `obj`, posed at `pose_wo` into
    /// `self.candidates`, grouped by object triangle (ascending (element, mesh, terrain
    /// triangle)). A flexible rim's boxes are loosened by its deflection (the last step's
    /// largest, with the room its solve may move this step), so the pairs of its deflected
    /// surface are found: its undeflected bottom lies deeper than the search depth.
    fn gather(&mut self, k: usize, obj: &ContactObject, pose_wo: &Isometry3<f64>) {
        self.candidates.clear();
        let margin = obj.flex.as_ref().map_or(0.0, |f| {
            let largest = self.flex[k].iter().copied().fold(0.0, f64::max);
            (1.5 * largest + 0.02 * f.max_deflection).min(f.max_deflection)
        });
        let obj_box = obj.bvh.root_bounds().transformed(pose_wo).loosened(margin);
        let mut sources = 0;
        let mut overlapped = 0;
        for (m, bp) in self.broad.iter().enumerate() {
            if !obj_box.overlaps(&bp.bvh.root_bounds()) {
                continue;
            }
            overlapped += 1;
            let before = self.candidates.len();
            match self.options.broad_phase {
                BroadPhase::Tree => {
                    Bvh::overlapping_pairs_loosened(
                        &obj.bvh,
                        &obj.mesh,
                        pose_wo,
                        margin,
                        &bp.bvh,
                        &bp.mesh,
                        &Isometry3::identity(),
                        &mut self.pairs,
                    );
                    self.candidates
                        .extend(self.pairs.iter().map(|&(a, b)| (a, m as u32, b)));
                }
                BroadPhase::BruteForce => {
                    let nb = self.meshes[m].mesh.triangles.len() as u32;
                    for a in 0..obj.mesh.triangles.len() as u32 {
                        for b in 0..nb {
                            self.candidates.push((a, m as u32, b));
                        }
                    }
                }
            }
            if self.candidates.len() > before {
                sources += 1;
            }
        }
        if sources > 1 {
            self.candidates.sort_unstable();
        }
        self.gathered_sources = overlapped;
    }
}

impl ContactModel for PcmTerrain {
    fn evaluate(
        &mut self,
        objects: &[ContactObject],
        kin: &Kinematics,
        dt: f64,
        forces: &mut [ObjectForce],
    ) {
        self.ensure_state(objects);
        self.contacts.clear();
        self.counters.evaluations += 1;
        let depth = self.options.search_depth;
        let damping_time = self.options.anchor_damping_time.unwrap_or(dt);
        for (k, obj) in objects.iter().enumerate() {
            let pose_wo = kin.pose_wb[obj.body] * obj.pose_bo;
            self.gather(k, obj, &pose_wo);
            self.counters.object_steps += 1;
            if self.gathered_sources == 0 {
                self.counters.skipped_objects += 1;
            }
            // a flexible rim gives first; the contact is then taken on the deflected surface
            let rim_deflection = self.solve_flex(k, obj, &pose_wo, dt, depth);
            forces[k].rim_deflection = forces[k].rim_deflection.max(rim_deflection);
            self.counters.candidate_pairs += self.candidates.len() as u64;
            let out = &mut forces[k];
            let had_contact = out.elements > 0;
            let mut normal_total = Vector3::zeros();
            // contact length: the extent of the claimed regions along the heading (the axle
            // × the base normal)
            let heading = {
                let up = self.options.rot_wb * Vector3::z();
                let hd = (pose_wo.rotation * Vector3::y()).cross(&up);
                if hd.norm() > 1e-9 {
                    hd.normalize()
                } else {
                    Vector3::x()
                }
            };
            let (mut lmin, mut lmax) = (f64::INFINITY, f64::NEG_INFINITY);
            let mut i = 0;
            while i < self.candidates.len() {
                let a = self.candidates[i].0;
                let j = run_end(&self.candidates, i, |c| c.0);
                let group = i..j;
                i = j;
                let n_e = pose_wo.rotation * obj.normals[a as usize];
                if n_e == Vector3::zeros() {
                    continue;
                }
                let tri = obj.mesh.triangles[a as usize];
                let delta = obj.flex.as_ref().map_or(0.0, |f| {
                    self.flex[k][f.triangle_segment[a as usize] as usize]
                });
                let e = tri
                    .map(|v| pose_wo * FlexRim::deflected(&obj.mesh.vertices[v as usize], delta));
                let mut s = ElementSums::ZERO;
                for c in group {
                    let (_, m, b) = self.candidates[c];
                    let Some(ec) = self.element_claim(&e, &n_e, m, b, depth) else {
                        continue;
                    };
                    let ElementClaim {
                        claim: cl,
                        w,
                        cos,
                        n_t,
                        edge,
                    } = ec;
                    if let Some(edge) = edge
                        && s.edge.is_none()
                    {
                        s.edge = Some((m, edge.0, edge.1));
                    }
                    let tm = &self.meshes[m as usize];
                    let law = &self.laws[m as usize][tm.material_index(b)];
                    self.counters.claims += 1;
                    self.counters.depth_limited += cl.depth_limited as u64;
                    s.claims += 1;
                    s.area += cl.area;
                    let (c, e) = (cl.bounds.center(), cl.bounds.half_extents());
                    let reach = e.dot(&heading.abs());
                    lmin = lmin.min(c.coords.dot(&heading) - reach);
                    lmax = lmax.max(c.coords.dot(&heading) + reach);
                    s.k_area += law.stiffness * cl.area;
                    s.kt_area += law.shear_stiffness * cl.area;
                    s.max_depth = s.max_depth.max(cl.max_depth);
                    s.face_normal += n_t * cl.depth_integral;
                    let elastic = law.stiffness
                        * (w * cl.depth_integral / cos + (1.0 - w) * cl.depth_integral);
                    s.mu_force += law.friction * elastic;
                    s.force += elastic;
                    s.volume += w * cl.depth_integral / cos + (1.0 - w) * cl.depth_integral;
                    if w > 0.0 {
                        // wheel layer: u = d / cos, along −n_e
                        s.k_iu += w * law.stiffness * cl.depth_integral / cos;
                        s.k_ixu += cl.depth_moment * (w * law.stiffness / cos);
                        s.d_area += w * law.damping * cl.area;
                    }
                    if w < 1.0 && (s.plane_k == 0.0 || (s.plane_normal - n_t).norm() < 1e-9) {
                        // terrain layer on the element's plane: summed, applied below
                        s.plane_normal = n_t;
                        s.plane_k += (1.0 - w) * law.stiffness * cl.depth_integral;
                        s.plane_kx += cl.depth_moment * ((1.0 - w) * law.stiffness);
                        s.plane_d += (1.0 - w) * law.damping * cl.area;
                    } else if w < 1.0 {
                        // terrain layer on another face: depth d, along n_T, at this claim's
                        // centroid
                        let x = Point3::from(cl.depth_moment / cl.depth_integral);
                        let v = kin.point_velocity(obj.body, &x);
                        let f = ((1.0 - w)
                            * (law.stiffness * cl.depth_integral
                                - law.damping * cl.area * v.dot(&n_t)))
                        .max(0.0);
                        if f > 0.0 {
                            let fv = n_t * f;
                            out.add(kin, &x, &fv);
                            s.ground_f += fv;
                            s.ground_fx += x.coords * f;
                            s.ground_fsum += f;
                        }
                    }
                }
                if s.claims == 0 {
                    continue;
                }
                if s.plane_k > 0.0 {
                    let x = Point3::from(s.plane_kx / s.plane_k);
                    let v = kin.point_velocity(obj.body, &x);
                    let f = (s.plane_k - s.plane_d * v.dot(&s.plane_normal)).max(0.0);
                    if f > 0.0 {
                        let fv = s.plane_normal * f;
                        out.add(kin, &x, &fv);
                        s.ground_f += fv;
                        s.ground_fx += x.coords * f;
                        s.ground_fsum += f;
                    }
                }
                // the wheel-layer force of the element, at the centroid of u
                let mut f_normal = s.ground_f;
                let mut fx = s.ground_fx;
                let mut fsum = s.ground_fsum;
                if s.k_iu > 0.0 {
                    let x = Point3::from(s.k_ixu / s.k_iu);
                    let v = kin.point_velocity(obj.body, &x);
                    let f = (s.k_iu + s.d_area * v.dot(&n_e)).max(0.0);
                    if f > 0.0 {
                        let fv = -n_e * f;
                        out.add(kin, &x, &fv);
                        f_normal += fv;
                        fx += x.coords * f;
                        fsum += f;
                    }
                }
                // friction at the normal-force centroid: over a sharp edge, the edge patch's
                // spring (below); on a face, the element's anchor in the terrain's tangent
                // plane (so that pressing into the layer is not slip)
                let x = if fsum > 0.0 {
                    Point3::from(fx / fsum)
                } else if s.k_iu > 0.0 {
                    Point3::from(s.k_ixu / s.k_iu)
                } else {
                    Point3::from((e[0].coords + e[1].coords + e[2].coords) / 3.0)
                };
                let mut f_t = Vector3::zeros();
                if let (Some(edge), true) = (s.edge, fsum > 0.0) {
                    let patch = match self
                        .patches
                        .iter_mut()
                        .position(|p| p.object == k as u32 && p.edge == edge)
                    {
                        Some(i) => &mut self.patches[i],
                        None => {
                            self.patches.push(EdgePatch {
                                object: k as u32,
                                edge,
                                stretch: Vector3::zeros(),
                                touched: false,
                                normal: Vector3::zeros(),
                                fx: Vector3::zeros(),
                                fsum: 0.0,
                                area: 0.0,
                                kt_area: 0.0,
                                mu_force: 0.0,
                                force: 0.0,
                                friction: Vector3::zeros(),
                                point: Point3::origin(),
                            });
                            self.patches.last_mut().expect("just pushed")
                        }
                    };
                    if !patch.touched {
                        patch.touched = true;
                        patch.normal = Vector3::zeros();
                        patch.fx = Vector3::zeros();
                        patch.fsum = 0.0;
                        patch.area = 0.0;
                        patch.kt_area = 0.0;
                        patch.mu_force = 0.0;
                        patch.force = 0.0;
                    }
                    patch.normal += f_normal;
                    patch.fx += fx;
                    patch.fsum += fsum;
                    patch.area += s.area;
                    patch.kt_area += s.kt_area;
                    patch.mu_force += s.mu_force;
                    patch.force += s.force;
                } else {
                    let n_c = if s.face_normal != Vector3::zeros() {
                        s.face_normal.normalize()
                    } else {
                        -n_e
                    };
                    let v = kin.point_velocity(obj.body, &x);
                    let law = AnchorLaw {
                        stiffness_per_area: s.kt_area / s.area,
                        damping_time,
                        friction: if s.force > 0.0 {
                            s.mu_force / s.force
                        } else {
                            0.0
                        },
                    };
                    f_t = self.anchors[k].force(
                        a as usize,
                        &law,
                        &pose_wo,
                        &x,
                        &n_c,
                        &v,
                        s.area,
                        f_normal.norm(),
                    );
                    out.add(kin, &x, &f_t);
                }
                out.area += s.area;
                out.stiffness += s.k_area;
                out.tangential_stiffness += s.kt_area;
                out.elements += 1;
                out.max_penetration = out.max_penetration.max(s.max_depth);
                normal_total += f_normal;
                self.counters.elements += 1;
                self.contacts.push(ElementContact {
                    object: k as u32,
                    element: a,
                    claims: s.claims,
                    area: s.area,
                    penetration_volume: s.volume,
                    max_depth: s.max_depth,
                    normal_force_w: f_normal,
                    friction_force_w: f_t,
                    point_w: x,
                });
            }
            self.anchors[k].sweep();
            // the edge patches of this object: spring from the slip at the patch centroid,
            // capped at μ |F_n|; patches not touched this step are dropped
            for p in self.patches.iter_mut().filter(|p| p.object == k as u32) {
                if !p.touched || p.fsum <= 0.0 {
                    continue;
                }
                let n = p.normal / p.normal.norm();
                let x = Point3::from(p.fx / p.fsum);
                let v = kin.point_velocity(obj.body, &x);
                let v_t = v - n * n.dot(&v);
                let stretch = p.stretch - n * n.dot(&p.stretch) + v_t * dt;
                let kt = p.kt_area;
                let trial = -stretch * kt - v_t * (kt * damping_time);
                let mu = if p.force > 0.0 {
                    p.mu_force / p.force
                } else {
                    0.0
                };
                let cap = mu * p.normal.norm();
                let mag = trial.norm();
                let f = if mag > cap {
                    let f = trial * (cap / mag);
                    // sliding: the spring alone gives the capped force
                    p.stretch = if kt > 0.0 { -f / kt } else { Vector3::zeros() };
                    f
                } else {
                    p.stretch = stretch;
                    trial
                };
                out.add(kin, &x, &f);
                p.friction = f;
                p.point = x;
            }
            self.patches.retain_mut(|p| {
                if p.object != k as u32 {
                    return true;
                }
                let keep = p.touched;
                p.touched = false;
                keep
            });
            if lmax > lmin {
                out.contact_length = out.contact_length.max(lmax - lmin);
            }
            // the contact normal: this model's if it is the only one touching the object,
            // otherwise keep the first model's normal and add the load along it
            if out.elements > 0 && normal_total != Vector3::zeros() {
                if had_contact {
                    out.normal_force += normal_total.dot(&out.normal_w);
                } else {
                    let n = normal_total.norm();
                    out.normal_w = normal_total / n;
                    out.normal_force = n;
                }
            }
        }
    }

    fn name(&self) -> &'static str {
        "polygonal contact (PCM)"
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }

    fn counters(&self) -> Vec<(String, f64)> {
        let c = &self.counters;
        vec![
            ("pcm.evaluations".into(), c.evaluations as f64),
            ("pcm.candidate_pairs".into(), c.candidate_pairs as f64),
            ("pcm.claims".into(), c.claims as f64),
            ("pcm.elements".into(), c.elements as f64),
            ("pcm.depth_limited".into(), c.depth_limited as f64),
            ("pcm.object_steps".into(), c.object_steps as f64),
            ("pcm.skipped_objects".into(), c.skipped_objects as f64),
        ]
    }

    fn surface_height(&self, x_b: f64, y_b: f64) -> Option<f64> {
        let up = self.options.rot_wb * Vector3::z();
        let p = self.options.rot_wb * Point3::new(x_b, y_b, 0.0);
        self.surface_along(&p, &up)
    }
}
