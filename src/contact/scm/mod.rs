//! The Soil Contact Model (DESIGN.md §6; the seeds' "SCM Architecture" to "Contact Forces /
//! Torques"): a 3-D, 6-DOF contact between objects and soil on a sparse height grid, with rays
//! along the base normal against each object's surface mesh.
//!
//! Stages per step, each in its own file:
//! 1. geometry (`raster.rs`): the lowest object surface at every node of a window around the
//!    object (broad phase: the object's triangles below the highest soil, from its AABB tree);
//!    where two objects cover a node the lower surface wins;
//! 2. patches (`patch.rs`): 8-connected contact components, area, contour, b_eff and clamps;
//! 3. pressure (`pressure.rs`): γ and the elastic–plastic Bekker law;
//! 4. shear (`shear.rs`): node-fixed Janosi displacement and Mohr–Coulomb shear stress;
//! 5. forces: F_i = dA_i (σ_i (−n) + τ_i t_i) at the ray hit, dA_i = h² / max(−n·n_base, cos 75°)
//!    (`bekker-janosi`), or the seed's literal formula (`dlr-2010`);
//! 6. side walls (`side_wall.rs`, `scm.side_walls`): Rankine passive pressure on a wheel's
//!    side faces from the soil standing beside it, which the vertical rays cannot reach;
//! 7. bulldozing (`bulldoze.rs`, `scm.bulldozing`): Rankine passive pressure on a wheel's
//!    front from the soil it pushes ahead, which the Winkler columns do not resist.
//!
//! `evaluate` reads only the committed soil and stages the new node states; `commit` writes
//! them after the integrator has moved the bodies (DESIGN.md §5 step order).

pub mod bulldoze;
pub mod patch;
pub mod powf;
pub mod pressure;
pub mod raster;
pub mod shear;
pub mod side_wall;
pub mod simd;
pub mod soil_flow;

use std::time::Instant;

use nalgebra::{Isometry3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

use self::bulldoze::BulldozeSoil;
use self::patch::Patch;
use self::pressure::{
    GammaScratch, LooseStress, PressureLaw, gamma_exponent, gamma_patch, gamma_sharpening,
};
use self::raster::{NO_HIT, Window, rasterise_posed};
use self::shear::ShearLaw;
use self::side_wall::{Rankine, WallState, WallWheel};
use self::soil_flow::{FlowCounters, NodeFlow};
use super::objects::{Envelope, FlexRim};
use super::{ContactModel, ContactObject, ObjectForce, ObjectKind};
use crate::dynamics::Kinematics;
use crate::scene::{ForceLaw, PressureDistribution, ScmOptions, SlipSinkage};
use crate::terrain::{BaseShape, Node, Soil, SoilGrid, TILE_SIZE};

/// Time constant of the slip filter of slip-sinkage (s).
const SLIP_FILTER_S: f64 = 0.2;
/// The continuous rim's Gauss–Seidel stops when no segment's deflection changes by more (m).
const CONTINUOUS_RIM_TOLERANCE: f64 = 1e-8;
/// At most this many Gauss–Seidel sweeps per step for a continuous rim.
const CONTINUOUS_RIM_SWEEPS: usize = 50;
/// Least half-width of a continuous rim segment's first bracket (m): ten times the sweep
/// tolerance.
const CONTINUOUS_RIM_SPAN: f64 = 1e-7;

/// cos 75°: the steepest facet whose pressure is still counted per projected area.
const COS_75: f64 = 0.258_819_045_102_520_76;

/// Settings of one SCM instance.
#[derive(Debug, Clone)]
pub struct ScmConfig {
    pub soil: Soil,
    pub options: ScmOptions,
    /// Grid spacing h (m).
    pub spacing: f64,
    /// Unloading stiffness k_e (Pa/m); `inf` for the purely plastic law.
    pub unloading_stiffness: f64,
    /// Interface adhesion c_a (Pa) and friction tan δ per contact object.
    pub interfaces: Vec<(f64, f64)>,
    /// Reference radius of each contact object that is a wheel (for slip-sinkage).
    pub wheel_radius: Vec<Option<f64>>,
    /// Width of each wheel object (m), the Bekker width before a patch has been seen.
    pub wheel_width: Vec<Option<f64>>,
    /// The soil's Rankine passive resistance (γ = ρ g cos β along the base normal), for the
    /// side walls.
    pub rankine: Rankine,
}

/// Per-stage counters and timers (`--stats`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ScmCounters {
    pub steps: u64,
    /// Node-steps in contact.
    pub contact_nodes: u64,
    /// Patch-steps.
    pub patches: u64,
    /// Patches whose b_eff was raised to the least width max(2h, the smallest plate).
    pub clamp_b_min: u64,
    /// Patches whose b_eff was raised to keep k_c/b + k_phi > 0 (k_c < 0).
    pub clamp_k_c: u64,
    /// Node-steps that yielded.
    pub yielded_nodes: u64,
    /// Node-steps whose grouser flank was held to the passive earth pressure.
    pub passive_nodes: u64,
    /// Nodes where a lower object surface took the node from another object.
    pub shared_nodes: u64,
    /// Nodes written back.
    pub committed_nodes: u64,
    /// Node-steps of soil trapped between grousers (sheared at the tip radius).
    pub trapped_nodes: u64,
    /// Node-steps of soil pressed by the rim between grousers (sheared at the tip radius by
    /// the soil's strength).
    pub gap_nodes: u64,
    /// Gauss–Seidel sweeps of continuous rims (`scm.continuous_rim`), the object-steps that
    /// solved one, and those that stopped at the sweep cap.
    pub rim_sweeps: u64,
    pub rim_solves: u64,
    pub rim_capped: u64,
    /// Segment equilibria solved by segmented flexible rims, and the soil force evaluations
    /// they took.
    pub segment_solves: u64,
    pub segment_evaluations: u64,
    /// Node-steps whose rim gap was full of carried soil (pressed at the tip cylinder), the
    /// soil the gaps took in and laid down (m³).
    pub full_gap_nodes: u64,
    pub gap_taken_m3: f64,
    pub gap_laid_m3: f64,
    /// Object-steps whose γ was computed, and carried over.
    pub gamma_computed: u64,
    pub gamma_reused: u64,
    /// Object-steps, and those skipped because no triangle of the object reaches below the
    /// highest soil (no window, no raster, no soil read).
    pub object_steps: u64,
    pub skipped_objects: u64,
    pub time_geometry_s: f64,
    pub time_patch_s: f64,
    pub time_pressure_s: f64,
    pub time_forces_s: f64,
    pub time_commit_s: f64,
    /// Wall-node-steps with a side-wall force, and the side walls' plastic work (J).
    pub side_wall_nodes: u64,
    pub side_wall_dissipated_j: f64,
    /// Object-steps with a bulldozing force, Σ of that force (N) and of the front's height
    /// (m) over them, and the wedges' plastic work (J).
    pub bulldozing_steps: u64,
    pub bulldozing_force_n: f64,
    pub bulldozing_height_m: f64,
    pub bulldozing_dissipated_j: f64,
}

/// A contact node's kinematics and shear for the force loop, found in a pass before it so
/// that the Janosi factors' exponentials are taken four at a time
/// ([`powf::one_minus_exp_neg4`]) rather than by a libm call per node.
#[derive(Debug, Clone, Copy)]
struct NodeShear {
    /// The object's outward normal (world) and −n_w · n_base.
    n_w: Vector3<f64>,
    down: f64,
    /// The rim point over the node (world) and the object's velocity there.
    x_w: Point3<f64>,
    v: Vector3<f64>,
    /// The shear displacement of the step before (zero if the node enters afresh), advanced.
    j_prev: Vector3<f64>,
    j_new: Vector3<f64>,
    /// The damped shear j + β v_t (the Janosi stress is taken at it), its length, and the
    /// Janosi factor 1 − e^(−|j_at|/K) there.
    j_at: Vector3<f64>,
    j_at_abs: f64,
    janosi: f64,
}

/// Scratch of one object, reused every step.
#[derive(Debug, Clone, Default)]
struct ObjScratch {
    active: bool,
    win: Window,
    /// `nodes` holds what the grid holds over `win` (the object's own commit keeps it so, and
    /// any other write over the window clears it): the next step over the same window reads
    /// nothing.
    synced: bool,
    /// `nodes` holds soil a full gap took this step (`fill_gaps`), written back at commit.
    proposed: bool,
    /// The union of the object's windows since the last erosion pass (empty: none).
    erosion_box: Window,
    /// Committed soil over the window.
    nodes: Vec<Node>,
    /// Proposed soil over the window, valid where `staged` (elsewhere it is `nodes`).
    next: Vec<Node>,
    staged: Vec<bool>,
    z: Vec<f64>,
    tri: Vec<u32>,
    contact: Vec<bool>,
    phi: Vec<f64>,
    label: Vec<u32>,
    gamma: Vec<f64>,
    /// z^n at contact nodes (computed once per step).
    zn: Vec<f64>,
    patches: Vec<Patch>,
    candidates: Vec<u32>,
    gamma_cache: GammaCache,
    flow: Vec<NodeFlow>,
    dep: Vec<f64>,
    border: soil_flow::Border,
    /// The flow volume held at its source nodes until the next flow pass.
    pending: soil_flow::Pending,
    /// Slip of the object (wheels), for slip-sinkage.
    slip: f64,
    /// Flexible rim: deflection of each segment (m), and scratch.
    flex_delta: Vec<f64>,
    flex_nodes: Vec<(u16, u32, f64, f64)>,
    flex_sorted: Vec<(u16, u32, f64, f64)>,
    /// The nodes of one segment that can carry pressure: (cos, v_n, z_ref − z, z_p, sigma_y,
    /// loose, loose_sink), and the last exact Bekker power at the node (z₀, z₀^n,
    /// n z₀^(n−1); z₀ = 0: none yet).
    flex_live: Vec<[f64; 10]>,
    flex_start: Vec<u32>,
    flex_touched: Vec<bool>,
    /// Continuous rim (`scm.continuous_rim`): per covered node (node, its two segments k0
    /// and k1, [w, cos, v_n, z_ref − z, z_p, sigma_y, loose, loose_sink]), the per-segment
    /// buckets (entry, own weight), the fill positions of the buckets, and the segments'
    /// deflections at the last step. The last three entries of a node are its last exact
    /// Bekker power (z₀, z₀^n, n z₀^(n−1); z₀ = 0: none yet), as in `flex_live`.
    flex_cont: Vec<(u32, u16, u16, [f64; 11])>,
    flex_bucket: Vec<(u32, f64)>,
    flex_at: Vec<u32>,
    flex_prev: Vec<f64>,
    /// Continuous rim: each segment's deflection one step before `flex_prev` (for the
    /// predictor), and the half-width of its next first bracket (m).
    flex_prev2: Vec<f64>,
    flex_span: Vec<f64>,
    /// Per patch: Bekker stiffness k_c/b_eff + k_phi, and a sum (scratch).
    patch_k: Vec<f64>,
    patch_sum: Vec<f64>,
    /// The bounding box of the contact nodes this step, in window offsets (empty: none).
    cbox: Window,
    /// Contact nodes this step: (dense index, i, j), in dense order.
    cnodes: Vec<(usize, i64, i64)>,
    /// The contact nodes (i, j) at the last step, and whether this step's differ.
    cnodes_last: Vec<(i64, i64)>,
    contact_moved: bool,
    /// Mesh vertices posed in the base frame this step (those of the candidates), and the
    /// pass that posed each (`vert_pass[v] == pass`).
    verts_b: Vec<Point3<f64>>,
    vert_pass: Vec<u32>,
    pass: u32,
    /// The world normals of the triangles the rays hit this step, each rotated once.
    normals_w: NormalCache,
    /// Per contact node (in `cnodes` order): its kinematics and shear this step (see
    /// [`NodeShear`]).
    shear: Vec<NodeShear>,
    /// Side-wall mobilisation, carried by node.
    walls: WallState,
    /// Bulldozing mobilisation u (m) along the heading.
    bulldoze_u: f64,
    /// A grousered wheel on a grid that resolves its grousers (`scm.gap_fill`): whether
    /// each gap between grousers is full of soil it carries, and scratch (per gap: its rim
    /// touched soil this step, some of its soil reaches the tip cylinder, its rim nodes;
    /// per rim node: the tip cylinder's height and the gap).
    gap_full: Vec<bool>,
    gap_seen: Vec<(bool, bool, u32)>,
    gap_node: Vec<(f64, u32)>,
    /// Per rim node: the tip cylinder's height there at the last step, or now if higher; per
    /// gap: whether it filled this step.
    gap_last: Vec<f64>,
    gap_new: Vec<bool>,
    /// A flexible rim's lift over each rim node: the two segments whose deflections it
    /// takes, the second one's weight and the cos of the facet's tilt (the lift is
    /// ((1 − w) δ₀ + w δ₁) / cos; a segmented rim's own segment twice, weight 0), this step's
    /// and the last step's with the window it was taken over.
    gap_lift: Vec<RimLift>,
    gap_lift_next: Vec<RimLift>,
    gap_lift_win: Window,
    /// The soil each gap carries (m³); the nodes whose soil a gap took this step (written
    /// back at commit); and the gaps that left the soil this step, with the thickness of soil
    /// each node under the gap lays behind the wheel (m).
    gap_load: Vec<f64>,
    gap_taken: Vec<bool>,
    gap_dump: Vec<(u32, f64)>,
    /// The object's pose at the last step's `fill_gaps` (None: none yet), and the unit
    /// vector (grid steps along i, j) along which the gaps carry their soil out.
    gap_pose: Option<Isometry3<f64>>,
    gap_back: (f64, f64),
}

/// Each triangle's world normal n_w = `pose_wo.rotation` · (object normal) and its downward
/// component −n_w · n_base, computed the first time a node of the step needs it (a rim
/// strip narrower than h is hit at a node in each of a dozen rows): the same values as
/// rotating at every node. Valid for the object's geometry pass `ObjScratch::pass`.
#[derive(Debug, Clone, Default)]
struct NormalCache {
    pass: Vec<u32>,
    value: Vec<(Vector3<f64>, f64)>,
}

impl NormalCache {
    /// Size for `triangles` triangles (stamps cleared when that changes).
    fn reset(&mut self, triangles: usize) {
        if self.pass.len() != triangles {
            self.pass.clear();
            self.pass.resize(triangles, 0);
            self.value.clear();
            self.value.resize(triangles, (Vector3::zeros(), 0.0));
        }
    }

    /// n_w and −n_w · n_base of triangle `t` in pass `pass`.
    #[inline]
    fn get(
        &mut self,
        pass: u32,
        t: u32,
        rot: &UnitQuaternion<f64>,
        normals: &[Vector3<f64>],
        n_base: &Vector3<f64>,
    ) -> (Vector3<f64>, f64) {
        let t = t as usize;
        if self.pass[t] != pass {
            let n_w = rot * normals[t];
            self.value[t] = (n_w, -n_w.dot(n_base));
            self.pass[t] = pass;
        }
        self.value[t]
    }
}

/// The last γ field computed for an object, carried over while the patch barely moves.
#[derive(Debug, Clone, Default)]
struct GammaCache {
    valid: bool,
    win: Window,
    values: Vec<f64>,
    /// Patch centroid (node units), node count and patch count when computed.
    centroid: (f64, f64),
    nodes: usize,
    patches: usize,
}

/// What one object's contact looked like in the last step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ObjectSoilState {
    pub contact_nodes: usize,
    /// Area (m²), contour (m) and b_eff (m) of the largest patch.
    pub area: f64,
    pub contour: f64,
    pub b_eff: f64,
    /// Extent of all contact nodes along base x and y (m).
    pub extent: [f64; 2],
    /// Largest sinkage below z_ref (m).
    pub max_sinkage: f64,
}

/// The SCM contact model.
pub struct ScmContact {
    pub grid: SoilGrid,
    pub cfg: ScmConfig,
    step: u32,
    objs: Vec<ObjScratch>,
    pub counters: ScmCounters,
    /// Highest base elevation (m), for the broad phase.
    base_max: f64,
    /// Highest committed z_ref (m).
    max_ref: f64,
    gamma: GammaScratch,
    labels: patch::LabelScratch,
    pub state: Vec<ObjectSoilState>,
    /// Soil-flow bookkeeping.
    pub flow: FlowCounters,
    dt: f64,
    erosion_scratch: soil_flow::ErosionScratch,
    /// Time since the last erosion pass (s): 0 just after one.
    erosion_clock: f64,
    /// Time since the last flow pass (`scm.flow_interval`).
    flow_clock: f64,
}

impl ScmContact {
    pub fn new(grid: SoilGrid, cfg: ScmConfig, objects: usize) -> Self {
        let base_max = match grid.base() {
            BaseShape::Dem(d) => {
                let mut m = f64::NEG_INFINITY;
                for r in 0..d.nrows() {
                    for c in 0..d.ncols() {
                        m = m.max(d.value(c, r).unwrap_or(f64::NEG_INFINITY));
                    }
                }
                m
            }
            _ => 0.0,
        };
        Self {
            grid,
            cfg,
            step: 0,
            objs: vec![ObjScratch::default(); objects],
            counters: ScmCounters::default(),
            base_max,
            max_ref: f64::NEG_INFINITY,
            gamma: GammaScratch::default(),
            labels: Default::default(),
            state: vec![ObjectSoilState::default(); objects],
            flow: FlowCounters::default(),
            dt: 0.0,
            erosion_scratch: Default::default(),
            erosion_clock: 0.0,
            flow_clock: 0.0,
        }
    }

    fn law(&self) -> PressureLaw {
        PressureLaw {
            n: self.cfg.soil.n,
            k_e: self.cfg.unloading_stiffness,
            damping: self.cfg.soil.damping,
        }
    }

    /// Stage 1: windows and z-buffers of every object. (Inlined into the AVX2-compiled
    /// evaluate, as into the portable one.)
    #[inline(always)]
    fn geometry(&mut self, objects: &[ContactObject], kin: &Kinematics) {
        let h = self.cfg.spacing;
        let rot_bw = self.grid.rot_wb().inverse();
        let top = self.base_max.max(self.max_ref);
        for (k, obj) in objects.iter().enumerate() {
            let o = &mut self.objs[k];
            o.active = false;
            let pose_bo = base_pose(&rot_bw, &(kin.pose_wb[obj.body] * obj.pose_bo));
            // triangles with a corner below the highest soil (object frame)
            let inv = pose_bo.inverse();
            let p_o = inv * Point3::new(0.0, 0.0, top);
            let n_o = inv.rotation * Vector3::z();
            obj.bvh
                .query_halfspace(&obj.mesh, &p_o, &n_o, &mut o.candidates);
            self.counters.object_steps += 1;
            if o.candidates.is_empty() {
                self.counters.skipped_objects += 1;
                continue;
            }
            // pose each vertex of the candidates once (a vertex is shared by ~6 triangles)
            let nv = obj.mesh.vertices.len();
            if o.verts_b.len() != nv {
                o.verts_b.clear();
                o.verts_b.resize(nv, Point3::origin());
                o.vert_pass.clear();
                o.vert_pass.resize(nv, 0);
            }
            o.normals_w.reset(obj.mesh.triangles.len());
            o.pass = o.pass.wrapping_add(1);
            if o.pass == 0 {
                o.vert_pass.fill(0);
                o.normals_w.pass.fill(0);
                o.pass = 1;
            }
            let (mut xmin, mut xmax, mut ymin, mut ymax) = (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            );
            // (the three per-vertex slices of one length: one bounds test per vertex)
            let pass = o.pass;
            let vert_pass = &mut o.vert_pass[..nv];
            let verts_b = &mut o.verts_b[..nv];
            let verts_o = &obj.mesh.vertices[..nv];
            let tris = &obj.mesh.triangles[..];
            for &t in &o.candidates {
                for &v in &tris[t as usize] {
                    let v = v as usize;
                    if vert_pass[v] == pass {
                        continue;
                    }
                    vert_pass[v] = pass;
                    let p = pose_bo * verts_o[v];
                    verts_b[v] = p;
                    xmin = xmin.min(p.x);
                    xmax = xmax.max(p.x);
                    ymin = ymin.min(p.y);
                    ymax = ymax.max(p.y);
                }
            }
            let i0 = (xmin / h).floor() as i64 - 1;
            let j0 = (ymin / h).floor() as i64 - 1;
            let i1 = (xmax / h).ceil() as i64 + 1;
            let j1 = (ymax / h).ceil() as i64 + 1;
            let win = Window {
                i0,
                j0,
                ni: (i1 - i0 + 1) as usize,
                nj: (j1 - j0 + 1) as usize,
            };
            if win != o.win && !o.pending.is_empty() {
                // the flow volume held at nodes the new window leaves is compacted
                let dropped = o.pending.remap(&o.win, &win);
                self.flow.displaced += dropped;
                self.flow.compacted += dropped;
                self.flow.unplaced += dropped;
            }
            if !(o.synced && !o.proposed && win == o.win) {
                self.grid
                    .read_window(win.i0, win.j0, win.ni, win.nj, &mut o.nodes);
                o.win = win;
                o.synced = true;
                o.proposed = false;
            }
            let n = o.win.len();
            o.z.clear();
            o.z.resize(n, f64::INFINITY);
            o.tri.clear();
            o.tri.resize(n, NO_HIT);
            rasterise_posed(
                &obj.mesh,
                &o.verts_b,
                &obj.normals,
                &o.candidates,
                &pose_bo,
                h,
                &o.win,
                &mut o.z,
                &mut o.tri,
            );
            o.active = true;
        }
        // at a node the lowest object surface wins (fixed order: deterministic)
        for a in 0..self.objs.len() {
            for b in a + 1..self.objs.len() {
                let both = self.objs[a].active && self.objs[b].active;
                if !both || !self.objs[a].win.overlaps(&self.objs[b].win) {
                    continue;
                }
                let (left, right) = self.objs.split_at_mut(b);
                let (oa, ob) = (&mut left[a], &mut right[0]);
                for ka in 0..oa.win.len() {
                    let (i, j) = oa.win.node(ka);
                    if !ob.win.contains(i, j) {
                        continue;
                    }
                    let kb = ob.win.index(i, j);
                    if oa.tri[ka] == NO_HIT || ob.tri[kb] == NO_HIT {
                        continue;
                    }
                    self.counters.shared_nodes += 1;
                    if oa.z[ka] <= ob.z[kb] {
                        ob.tri[kb] = NO_HIT;
                        ob.z[kb] = f64::INFINITY;
                    } else {
                        oa.tri[ka] = NO_HIT;
                        oa.z[ka] = f64::INFINITY;
                    }
                }
            }
        }
    }

    /// The nodes where an object's kept window (the soil it read, kept from step to step while
    /// the window stays put and no other write touches it) differs from the grid: 0 unless
    /// that bookkeeping is wrong. A check for tests (it reads every window again).
    pub fn kept_windows_off_the_grid(&self) -> usize {
        let mut grid = Vec::new();
        self.objs
            .iter()
            .filter(|o| o.synced && !o.proposed)
            .map(|o| {
                let w = o.win;
                self.grid.read_window(w.i0, w.j0, w.ni, w.nj, &mut grid);
                grid.iter().zip(&o.nodes).filter(|(a, b)| a != b).count()
                    + grid.len().abs_diff(o.nodes.len())
            })
            .sum()
    }

    /// The flow volume held at source nodes until the next flow pass (m³,
    /// `scm.flow_interval`): displaced soil not yet counted as displaced.
    pub fn pending_flow(&self) -> f64 {
        self.objs.iter().fold(0.0, |s, o| s + o.pending.volume())
    }

    /// Whether the last step ended with an erosion pass (`scm.erosion_interval`).
    pub fn eroded_last_step(&self) -> bool {
        self.cfg.options.erosion && self.counters.steps > 0 && self.erosion_clock == 0.0
    }

    /// The contact state of object k in the last step.
    pub fn object_state(&self, k: usize) -> ObjectSoilState {
        self.state[k]
    }
}

/// The flexible-rim solve of one object on soil: every segment's deflection balances its
/// spring–damper against the pressure on its own nodes (the elastic–plastic law, uniform γ,
/// the last step's b_eff), then the hit heights of its nodes move up by δ / cos. With
/// `continuous` (a band of at least two segments, decided by the caller for this solve and
/// the gap fill alike) [`flex_soil_continuous`] solves it instead. Returns the deflection of
/// the segment at the rim's lowest point.
#[allow(clippy::too_many_arguments)]
fn flex_soil(
    flex: &FlexRim,
    o: &mut ObjScratch,
    obj: &ContactObject,
    kin: &Kinematics,
    pose_wo: &Isometry3<f64>,
    rot_wb: &Rotation3<f64>,
    n_base: &Vector3<f64>,
    h: f64,
    dt: f64,
    law: &PressureLaw,
    k_bekker: f64,
    n_exp: f64,
    continuous: bool,
    counters: &mut ScmCounters,
) -> f64 {
    let s = flex.segments;
    let soil = RimSoil {
        law,
        k_bekker,
        n_exp,
    };
    if o.flex_delta.len() != s {
        o.flex_delta.clear();
        o.flex_delta.resize(s, 0.0);
    }
    // (segment, node, cos of the facet tilt, vertical velocity) of every node the rim covers
    o.flex_nodes.clear();
    for (q, i, j, t) in hit_nodes(&o.win, &o.tri) {
        let (_, down) = o
            .normals_w
            .get(o.pass, t, &pose_wo.rotation, &obj.normals, n_base);
        let cos = down.max(COS_75);
        let x_w = Point3::from(rot_wb * Vector3::new(i as f64 * h, j as f64 * h, o.z[q]));
        let v_n = kin.point_velocity(obj.body, &x_w).dot(n_base);
        o.flex_nodes
            .push((flex.triangle_segment[t as usize], q as u32, cos, v_n));
    }
    o.flex_touched.clear();
    o.flex_touched.resize(s, false);
    if continuous {
        let (bottom, sweeps, converged) =
            flex_soil_continuous(flex, o, pose_wo, rot_wb, n_base, (h, dt), &soil);
        counters.rim_solves += 1;
        counters.rim_sweeps += sweeps as u64;
        counters.rim_capped += u64::from(!converged);
        return bottom;
    }
    // by segment, then node: a counting sort (the nodes came in node order)
    o.flex_start.clear();
    o.flex_start.resize(s + 1, 0);
    for e in &o.flex_nodes {
        o.flex_start[e.0 as usize + 1] += 1;
    }
    for k in 0..s {
        o.flex_start[k + 1] += o.flex_start[k];
    }
    o.flex_sorted.clear();
    o.flex_sorted.resize(o.flex_nodes.len(), (0, 0, 0.0, 0.0));
    for e in &o.flex_nodes {
        let at = &mut o.flex_start[e.0 as usize];
        o.flex_sorted[*at as usize] = *e;
        *at += 1;
    }
    std::mem::swap(&mut o.flex_nodes, &mut o.flex_sorted);
    let mut a = 0;
    while a < o.flex_nodes.len() {
        let seg = o.flex_nodes[a].0;
        let mut b = a;
        while b < o.flex_nodes.len() && o.flex_nodes[b].0 == seg {
            b += 1;
        }
        // a node whose surface lies below z_p even undeflected (d = 0; the solver's d stays
        // ≥ 0 up to round-off, and deflection only lowers z_i) adds nothing at any d: left
        // out, the others summed in the same order
        o.flex_live.clear();
        for &(_, q, cos, v_n) in &o.flex_nodes[a..b] {
            let node = &o.nodes[q as usize];
            let top = node.z_ref - o.z[q as usize];
            if top > node.z_p - 1e-12 {
                o.flex_live.push([
                    cos,
                    v_n,
                    top,
                    node.z_p,
                    node.sigma_y,
                    node.loose,
                    node.loose_sink,
                    0.0,
                    0.0,
                    0.0,
                ]);
            }
        }
        let live = &mut o.flex_live;
        let mut evaluations = 0;
        let force = |d: f64| {
            evaluations += 1;
            let mut f = 0.0;
            for e in live.iter_mut() {
                let [cos, v_n, top, z_p, sigma_y, loose, loose_sink, ..] = *e;
                let zi = top - d / cos;
                if zi <= z_p {
                    continue;
                }
                let node = [z_p, sigma_y, loose, loose_sink];
                let sigma = rim_node_stress(&soil, zi, node, v_n, &mut e[7..10]);
                f += sigma * h * h / cos;
            }
            f
        };
        let prev = o.flex_delta[seg as usize];
        let (d, _) = flex.solve_segment(prev, dt, force);
        counters.segment_solves += 1;
        counters.segment_evaluations += evaluations;
        o.flex_delta[seg as usize] = d;
        o.flex_touched[seg as usize] = true;
        a = b;
    }
    // segments with no contact spring back (damped)
    for k in 0..s {
        if !o.flex_touched[k] {
            o.flex_delta[k] = flex.relaxed(o.flex_delta[k], dt);
        }
    }
    for &(seg, q, cos, _) in &o.flex_nodes {
        o.z[q as usize] += o.flex_delta[seg as usize] / cos;
    }
    // the segment at the lowest point of the rim
    let down_o = pose_wo.rotation.inverse() * (-n_base);
    let theta = down_o.x.atan2(-down_o.z).rem_euclid(std::f64::consts::TAU);
    let seg = ((theta / (std::f64::consts::TAU / s as f64)) as usize).min(s - 1);
    o.flex_delta[seg]
}

/// Where a flexible rim's lift at a node comes from: (segment 0, segment 1, the weight of
/// segment 1, the cos of the facet's tilt).
type RimLift = (u16, u16, f64, f64);

/// The lift of a rim node (m, along the base normal) with deflections `delta`: no segment
/// (`u16::MAX`, a rigid rim) lifts nothing.
fn rim_lift(delta: &[f64], (k0, k1, w, cos): RimLift) -> f64 {
    let d = |k: u16| delta.get(k as usize).copied().unwrap_or(0.0);
    ((1.0 - w) * d(k0) + w * d(k1)) / cos
}

/// The two segments of a continuous rim either side of wheel angle `theta` (segment k's
/// centre at (k + ½) of the pitch 2π / `segments`) and the weight of the second.
fn rim_between(theta: f64, segments: usize) -> (usize, usize, f64) {
    let tau = std::f64::consts::TAU;
    let u = theta.rem_euclid(tau) / (tau / segments as f64) - 0.5;
    let f = u.floor();
    let k0 = (f as i64).rem_euclid(segments as i64) as usize;
    (k0, (k0 + 1) % segments, u - f)
}

/// [`rim_between`] at the wheel angle of the point over grid node (i, j) at height `z`
/// (base frame; `pose_ow` the wheel frame from the world): where the band meets that node.
fn node_between(
    pose_ow: &Isometry3<f64>,
    rot_wb: &Rotation3<f64>,
    (i, j, h): (i64, i64, f64),
    z: f64,
    segments: usize,
) -> (usize, usize, f64) {
    let x_o = pose_ow * Point3::from(rot_wb * Vector3::new(i as f64 * h, j as f64 * h, z));
    rim_between(x_o.x.atan2(-x_o.z), segments)
}

/// The soil law under a flexible rim: the pressure law, γk (the Bekker modulus k_c/b + k_φ)
/// and the exponent n of this step.
#[derive(Clone, Copy)]
struct RimSoil<'a> {
    law: &'a PressureLaw,
    k_bekker: f64,
    n_exp: f64,
}

/// The normal stress at a flexible rim's node for a rim surface at sinkage `zi`: the node's
/// law (`node` = [z_p, σ_y, loose, loose sink]; a loose layer its own), γk = `k_bekker`.
/// `power` caches the node's last exact Bekker power (z₀, z₀^n, n z₀^(n−1); z₀ = 0: none).
/// Most nodes under a rim are elastic, and an elastic node's stress needs no z^n: for n > 1,
/// z^n lies above its tangent at the last exact power, so γk times the tangent (less a 1e-9
/// slack for the rounding of powf and of the tangent) bounds p_B from below; where the elastic
/// stress stays under it, σ is what the law gives, bit for bit.
#[inline(always)]
fn rim_node_stress(soil: &RimSoil, zi: f64, node: [f64; 4], v_n: f64, power: &mut [f64]) -> f64 {
    let RimSoil {
        law,
        k_bekker,
        n_exp,
    } = *soil;
    let [z_p, sigma_y, loose, loose_sink] = node;
    if loose > 0.0 {
        return law.loose_sigma(zi, n_exp, z_p, sigma_y, loose, loose_sink, k_bekker, v_n);
    }
    if n_exp == 1.0 {
        return law.stress_with(zi, zi, z_p, sigma_y, k_bekker, v_n).sigma;
    }
    let (z0, p0, s0) = (power[0], power[1], power[2]);
    let p_lower = if n_exp > 1.0 && z0 > 0.0 {
        let rise = s0 * (zi - z0);
        k_bekker * (p0 + rise - 1e-9 * (p0 + rise.abs()))
    } else {
        0.0
    };
    match law.elastic_below(zi, z_p, v_n, p_lower) {
        Some(sigma) => sigma,
        None => {
            let zn = powf::powf1(zi, n_exp);
            power.copy_from_slice(&[zi, zn, n_exp * zn / zi]);
            law.stress_with(zi, zn, z_p, sigma_y, k_bekker, v_n).sigma
        }
    }
}

/// [`flex_soil`] with a continuous rim (`scm.continuous_rim`): a covered node's deflection is
/// interpolated linearly in the wheel angle between the centres of the two segments either
/// side of it, and its contact force loads those two segments with the same weights (virtual
/// work), so the deflected rim has no steps at the segment boundaries. The coupled equilibria
/// k δ_k + c (δ_k − δ_k,prev)/dt = F_k(δ) are solved by nonlinear Gauss–Seidel: each sweep
/// solves every loaded segment's own bounded equilibrium ([`FlexRim::solve_segment`]) with its
/// neighbours' deflections as they stand, until no deflection changes by more than
/// [`CONTINUOUS_RIM_TOLERANCE`] (at most [`CONTINUOUS_RIM_SWEEPS`] sweeps). The sweeps start
/// from the linear extrapolation of the last two steps' deflections and bracket each segment
/// within twice its last change (plus [`CONTINUOUS_RIM_SPAN`]): on the single-wheel test case
/// 3.0 sweeps per solve and 0.15 ms of contact per step, against 4.7 sweeps and 0.41 ms from
/// the last deflection with the segmented rim's ± 2 % bracket, with the same pull to 1e-3 N.
/// Returns the
/// deflection under the rim's lowest point, the sweeps taken, and whether the last sweep
/// changed no deflection by more than the tolerance.
#[allow(clippy::too_many_arguments)]
fn flex_soil_continuous(
    flex: &FlexRim,
    o: &mut ObjScratch,
    pose_wo: &Isometry3<f64>,
    rot_wb: &Rotation3<f64>,
    n_base: &Vector3<f64>,
    (h, dt): (f64, f64),
    soil: &RimSoil,
) -> (f64, usize, bool) {
    let s = flex.segments;
    let pose_ow = pose_wo.inverse();
    o.flex_cont.clear();
    for &(_, q, cos, v_n) in &o.flex_nodes {
        let qu = q as usize;
        let (i, j) = o.win.node(qu);
        let (k0, k1, w) = node_between(&pose_ow, rot_wb, (i, j, h), o.z[qu], s);
        let node = &o.nodes[qu];
        o.flex_cont.push((q, k0 as u16, k1 as u16, {
            // [w, cos, v_n, z_ref − z, the node's law, no exact power yet]
            let mut e = [0.0; 11];
            e[..4].copy_from_slice(&[w, cos, v_n, node.z_ref - o.z[qu]]);
            e[4..8].copy_from_slice(&[node.z_p, node.sigma_y, node.loose, node.loose_sink]);
            e
        }));
    }
    // each node in the buckets of its two segments (a counting sort)
    o.flex_start.clear();
    o.flex_start.resize(s + 1, 0);
    for e in &o.flex_cont {
        o.flex_start[e.1 as usize + 1] += 1;
        o.flex_start[e.2 as usize + 1] += 1;
    }
    for k in 0..s {
        o.flex_start[k + 1] += o.flex_start[k];
    }
    o.flex_at.clear();
    o.flex_at.extend_from_slice(&o.flex_start[..s]);
    o.flex_bucket.clear();
    o.flex_bucket.resize(2 * o.flex_cont.len(), (0, 0.0));
    for (n, e) in o.flex_cont.iter().enumerate() {
        let w = e.3[0];
        for (k, weight) in [(e.1, 1.0 - w), (e.2, w)] {
            let at = &mut o.flex_at[k as usize];
            o.flex_bucket[*at as usize] = (n as u32, weight);
            *at += 1;
        }
    }
    // the last two steps' deflections; a loaded segment starts from their linear
    // extrapolation (the rim turns by under 1 % of a segment pitch per step, so its deflection
    // changes smoothly), and its first bracket is twice the predicted change wide
    std::mem::swap(&mut o.flex_prev2, &mut o.flex_prev);
    if o.flex_prev2.len() != s {
        o.flex_prev2.clear();
        o.flex_prev2.extend_from_slice(&o.flex_delta);
    }
    o.flex_prev.clear();
    o.flex_prev.extend_from_slice(&o.flex_delta);
    o.flex_span.clear();
    o.flex_span.resize(s, 0.0);
    for k in 0..s {
        o.flex_touched[k] = o.flex_start[k + 1] > o.flex_start[k];
        if o.flex_touched[k] {
            let guess = (2.0 * o.flex_prev[k] - o.flex_prev2[k]).clamp(0.0, flex.max_deflection);
            o.flex_delta[k] = guess;
            o.flex_span[k] = 2.0 * (guess - o.flex_prev[k]).abs() + CONTINUOUS_RIM_SPAN;
        }
    }
    let delta = &mut o.flex_delta;
    let mut sweeps = 0;
    let mut converged = false;
    for _ in 0..CONTINUOUS_RIM_SWEEPS {
        sweeps += 1;
        let mut change: f64 = 0.0;
        for k in 0..s {
            if !o.flex_touched[k] {
                continue;
            }
            let bucket = &o.flex_bucket[o.flex_start[k] as usize..o.flex_start[k + 1] as usize];
            let cont = &mut o.flex_cont;
            let others = &*delta;
            let force = |d: f64| {
                let mut f = 0.0;
                for &(n, own) in bucket {
                    let (_, k0, k1, e) = &mut cont[n as usize];
                    let [_, cos, v_n, top, z_p, sigma_y, loose, loose_sink, ..] = *e;
                    let other = if *k0 as usize == k { *k1 } else { *k0 } as usize;
                    let zi = top - (own * d + (1.0 - own) * others[other]) / cos;
                    if own == 0.0 || zi <= z_p {
                        continue;
                    }
                    let node = [z_p, sigma_y, loose, loose_sink];
                    let sigma = rim_node_stress(soil, zi, node, v_n, &mut e[8..11]);
                    f += own * sigma * h * h / cos;
                }
                f
            };
            let (d, _) =
                flex.solve_segment_near(o.flex_prev[k], dt, delta[k], o.flex_span[k], force);
            let moved = (d - delta[k]).abs();
            change = change.max(moved);
            o.flex_span[k] = 2.0 * moved + CONTINUOUS_RIM_SPAN;
            delta[k] = d;
        }
        if change <= CONTINUOUS_RIM_TOLERANCE {
            converged = true;
            break;
        }
    }
    // segments with no contact spring back (damped)
    for k in 0..s {
        if !o.flex_touched[k] {
            delta[k] = flex.relaxed(delta[k], dt);
        }
    }
    for &(q, k0, k1, e) in &o.flex_cont {
        o.z[q as usize] += rim_lift(delta, (k0, k1, e[0], e[1]));
    }
    let down_o = pose_wo.rotation.inverse() * (-n_base);
    let (k0, k1, w) = rim_between(down_o.x.atan2(-down_o.z), s);
    let bottom = rim_lift(delta, (k0 as u16, k1 as u16, w, 1.0));
    (bottom, sweeps, converged)
}

/// Soil carried between grousers (`scm.gap_fill`, a grousered wheel on a grid that resolves
/// its grousers). Once the rim between two grousers presses soil, the gap is full: the soil in
/// it moves with the wheel (the grousers on either side carry it) until the gap leaves the
/// soil, and it presses on the soil beneath at the tip cylinder, the shear surface of a lugged
/// wheel (Wong, *Theory of Ground Vehicles*, §2.4; Bekker 1960). A height field fixed to the
/// ground cannot carry that soil: the soil a slipping grouser sweeps out lands where the gap
/// was, not in it, and the rim behind stands over an empty gap, so without this the wheel
/// stands on its tips alone (8 % of the patch at 90 % slip on mss-d) and digs in.
///
/// So a full gap's rim nodes are hit at the tip cylinder below them (`o.z` lowered). The soil
/// of those nodes that lay above the tip cylinder already before this step's motion (where
/// the cylinder was at the last step; in a gap that fills this step, all the soil above it)
/// is in the gap: it is taken into the gap's load, carried with the wheel (`o.nodes`
/// lowered, the node written back at commit), not pressed. Pressing it would load soil that
/// a grouser compacted before by up to a grouser height at once and kick the wheel off the
/// ground. Only the cylinder's own motion into the soil presses it. A gap empties when none of
/// its soil reaches within half a grouser height of the tip cylinder (it has left the soil
/// behind the wheel); what it carried falls behind the wheel then (`o.gap_dump`, laid loose at
/// commit, one footprint length behind the nodes under the gap: the exact volume, counted as
/// `scm.gap.taken_m3` = `scm.gap.laid_m3` + `scm.gap.carried_m3`; at 90 % slip this is the
/// grousered wheel's excavation). A gap whose rim has not reached the soil (a shallow sinkage,
/// firm ground) keeps the grouser geometry, tips and flanks alone. A flexible rim's cylinder
/// is lifted as the rim solver lifts it (`flex`: the rim, and whether it is a continuous
/// band), from the last step's deflections: a segmented rim's by the facet's segment, a
/// band's interpolated at the node's wheel angle; a lift that differs from the rim's takes
/// soil the rim does not reach (the band once dug in so). Returns the node count of full gaps
/// and the volume taken in (m³).
#[allow(clippy::too_many_arguments)]
fn fill_gaps(
    o: &mut ObjScratch,
    env: &Envelope,
    on_grouser: &[bool],
    pose_wo: &Isometry3<f64>,
    rot_wb: &Rotation3<f64>,
    n_base: &Vector3<f64>,
    omega_w: &Vector3<f64>,
    flex: Option<(&FlexRim, bool)>,
    normals: &[Vector3<f64>],
    h: f64,
    k_e: f64,
) -> (u64, f64) {
    let gaps = env.count as usize;
    if o.gap_full.len() != gaps {
        o.gap_full.clear();
        o.gap_full.resize(gaps, false);
        o.gap_load.clear();
        o.gap_load.resize(gaps, 0.0);
    }
    o.gap_seen.clear();
    o.gap_seen.resize(gaps, (false, false, 0));
    o.gap_node.clear();
    o.gap_node.resize(o.win.len(), (0.0, u32::MAX));
    o.gap_last.resize(o.win.len(), 0.0);
    o.gap_lift_next.clear();
    o.gap_lift_next
        .resize(o.win.len(), (u16::MAX, u16::MAX, 0.0, 1.0));
    o.gap_new.resize(gaps, false);
    o.gap_taken.clear();
    o.gap_taken.resize(o.win.len(), false);
    o.gap_dump.clear();
    let pose_ow = pose_wo.inverse();
    let up_o = pose_ow.rotation * n_base;
    // the last step's pose: where the tip cylinder was (none after a jump of more than a
    // grouser height, a rig restarted for a second pass: no history then)
    let last = match o.gap_pose.replace(*pose_wo) {
        Some(p) if (p.translation.vector - pose_wo.translation.vector).norm() < env.height => p,
        _ => *pose_wo,
    };
    let last_ow = last.inverse();
    let up_last = last_ow.rotation * n_base;
    let margin = 0.5 * env.height;
    // where the gaps carry their soil: the rim's lowest point moves along ω × (−up) about
    // the hub (backward for a wheel driving forward, forward in reverse); without spin,
    // backward along the heading (axle × up)
    let spin = omega_w.cross(&(-n_base));
    let along = if spin.norm() > 1e-9 {
        spin
    } else {
        n_base.cross(&(pose_wo.rotation * Vector3::y()))
    };
    let back_b = rot_wb.inverse() * along;
    let norm = back_b.x.hypot(back_b.y);
    o.gap_back = if norm > 1e-9 {
        (back_b.x / norm, back_b.y / norm)
    } else {
        (-1.0, 0.0)
    };
    for (q, i, j, t) in hit_nodes(&o.win, &o.tri) {
        // a flexible rim stands higher by its deflection there, δ / cos of the facet's tilt,
        // as `flex_soil` lifts it (grouser facets too): a segmented rim's by the facet's
        // segment, a continuous one's interpolated at the node's wheel angle where the rim
        // meets it (the tip cylinder in a full gap), as `flex_soil_continuous` takes it
        let z_rim = o.z[q];
        let at_angle = |z: f64, cos: f64| -> Option<RimLift> {
            let (f, true) = flex? else { return None };
            let (k0, k1, w) = node_between(&pose_ow, rot_wb, (i, j, h), z, f.segments);
            Some((k0 as u16, k1 as u16, w, cos))
        };
        let own = match flex {
            Some((f, _)) => {
                let (_, down) = o
                    .normals_w
                    .get(o.pass, t, &pose_wo.rotation, normals, n_base);
                let c = down.max(COS_75);
                let seg = f.triangle_segment.get(t as usize).copied().unwrap_or(0);
                at_angle(z_rim, c).unwrap_or((seg, seg, 0.0, c))
            }
            None => (u16::MAX, u16::MAX, 0.0, 1.0),
        };
        o.gap_lift_next[q] = own;
        if on_grouser.get(t as usize).copied().unwrap_or(true) {
            continue;
        }
        let p_w = Point3::from(rot_wb * Vector3::new(i as f64 * h, j as f64 * h, z_rim));
        let Some((t_in, _, x_o)) = env.crossing(&(pose_ow * p_w), &up_o) else {
            continue;
        };
        if t_in > 0.0 {
            continue;
        }
        let z_tip = z_rim + t_in;
        // (a continuous rim meets a full gap's node at the tip cylinder: its lift there)
        let tip_lift = at_angle(z_tip, own.3).unwrap_or(own);
        o.gap_lift_next[q] = tip_lift;
        // the cylinder's height here at the last step (on the same vertical)
        let z_last = env
            .crossing(&(last_ow * p_w), &up_last)
            .map_or(z_tip, |(t, _, _)| z_rim + t);
        // `flex_delta` still holds the last step's δ (this step's is solved after): the
        // last step's lift is exact with the facet that covered the node then, this step's
        // is estimated with it
        let lift_rim = rim_lift(&o.flex_delta, own);
        let lift = rim_lift(&o.flex_delta, tip_lift);
        let lift_last = if o.gap_lift_win.contains(i, j) {
            rim_lift(&o.flex_delta, o.gap_lift[o.gap_lift_win.index(i, j)])
        } else {
            lift
        };
        let g = env.gap(&x_o);
        let surface = o.nodes[q].surface();
        let seen = &mut o.gap_seen[g];
        seen.0 |= surface > z_rim + lift_rim;
        seen.1 |= surface > z_tip + lift - margin;
        seen.2 += 1;
        o.gap_node[q] = (z_tip, g as u32);
        o.gap_last[q] = (z_last + lift_last).max(z_tip + lift);
    }
    for g in 0..gaps {
        let (touched, in_soil, nodes) = o.gap_seen[g];
        let full = touched || (o.gap_full[g] && in_soil);
        o.gap_new[g] = full && !o.gap_full[g];
        if o.gap_full[g] && !full && nodes > 0 && o.gap_load[g] > 0.0 {
            // the gap has left the soil: its load falls out behind the wheel (at commit)
            let d = o.gap_load[g] / (nodes as f64 * h * h);
            o.gap_dump.push((g as u32, d));
            o.gap_load[g] = 0.0;
        }
        o.gap_full[g] = full;
    }
    std::mem::swap(&mut o.gap_lift, &mut o.gap_lift_next);
    o.gap_lift_win = o.win;
    let (mut filled, mut taken) = (0, 0.0);
    for q in 0..o.gap_node.len() {
        let (z_tip, g) = o.gap_node[q];
        if g == u32::MAX || !o.gap_full[g as usize] {
            continue;
        }
        o.z[q] = z_tip;
        filled += 1;
        let node = &mut o.nodes[q];
        let level = if o.gap_new[g as usize] {
            z_tip
        } else {
            o.gap_last[q]
        };
        // (less the elastic give of soil that touched the cylinder: it bears on it)
        let give = if k_e.is_finite() {
            node.sigma_y / k_e
        } else {
            0.0
        };
        let d = node.surface() - level - give;
        if d > 0.0 {
            node.z_ref -= d;
            soil_flow::take_loose(node, d);
            node.loose_sink = node.loose_sink.min(node.loose);
            o.gap_load[g as usize] += d * h * h;
            o.gap_taken[q] = true;
            // (the window now holds proposed soil: an evaluation before the commit reads
            // the committed soil again)
            o.proposed = true;
            taken += d * h * h;
        }
    }
    (filled, taken)
}

/// The nodes an object's rays hit — (dense index, i, j, hit triangle), in dense order —
/// walked by rows of the hit buffer, so a node the object does not cover costs one test.
fn hit_nodes<'a>(
    win: &Window,
    tri: &'a [u32],
) -> impl Iterator<Item = (usize, i64, i64, u32)> + 'a {
    let (ni, i0, j0) = (win.ni, win.i0, win.j0);
    tri.chunks_exact(ni).enumerate().flat_map(move |(lj, row)| {
        row.iter()
            .enumerate()
            .filter(|&(_, &t)| t != NO_HIT)
            .map(move |(li, &t)| (lj * ni + li, i0 + li as i64, j0 + lj as i64, t))
    })
}

/// cos 45°: a facet steeper than this is a face that pushes the soil beside it, not one
/// that bears on the soil below.
const COS_STEEP: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// The soil a grousered rim presses between two grousers. It lies inside the cylinder
/// through the grouser tips and moves with the wheel (the grousers on either side carry it),
/// so it does not slide on the rim: it shears on the soil beneath it at the tip radius, by
/// the soil's strength c + σ tan φ rather than the rim interface's c_a + σ tan δ (Wong,
/// *Theory of Ground Vehicles*, §2.4, the shear surface of a lugged wheel through the lug
/// tips). The rim's normal stress stays where the rim presses; the shear acts at the point
/// of the tip cylinder on the same radius, tangent to it, its displacement following the
/// tip's velocity. A grouser's own tip and flanks keep the interface law.
struct GapShear<'a> {
    envelope: Envelope,
    on_grouser: &'a [bool],
    pose_ow: Isometry3<f64>,
    law: ShearLaw,
}

impl GapShear<'_> {
    /// Whether triangle `tri` is a grouser's flank or tip (an unknown triangle counts as one).
    fn on_grouser(&self, tri: u32) -> bool {
        self.on_grouser.get(tri as usize).copied().unwrap_or(true)
    }

    /// The tip-cylinder point (world) on the radius through the rim point `x_w` hit by
    /// triangle `tri`, and the cylinder's outward normal there, if the triangle is rim
    /// between grousers.
    fn tip(
        &self,
        tri: u32,
        x_w: &Point3<f64>,
        pose_wo: &Isometry3<f64>,
    ) -> Option<(Point3<f64>, Vector3<f64>)> {
        if self.on_grouser(tri) {
            return None;
        }
        let x_o = self.pose_ow * x_w;
        let rho = x_o.x.hypot(x_o.z);
        // (a full gap's rim node is hit on the tip cylinder itself: `fill_gaps`)
        if rho <= 0.0
            || rho > self.envelope.radius * (1.0 + 1e-9)
            || x_o.y.abs() > self.envelope.half_width
        {
            return None;
        }
        let (cx, cz) = (x_o.x / rho, x_o.z / rho);
        let r = self.envelope.radius;
        Some((
            pose_wo * Point3::new(cx * r, x_o.y, cz * r),
            pose_wo.rotation * Vector3::new(cx, 0.0, cz),
        ))
    }
}

/// The most a grouser's flank can press the soil beside it (`scm.passive_faces`, on by
/// default): Rankine's passive earth pressure at the depth of the contact point below the
/// soil surface ahead, with that surface's load as surcharge, p = K_p (γ d + q) + 2 c √K_p
/// (Rankine 1857, the cohesive term of Bell 1915).
///
/// The SCM's Bekker law is a bearing law: a node's pressure is what the soil column under a
/// plate at that sinkage carries. A flank steeper than 45° does not bear on the column, it
/// pushes the soil beside it sideways, and soil pushed sideways fails in a passive wedge at
/// a far lower pressure: a grouser of a wheel slipping at 90 % that has dug its hole
/// 5 cm deep met 100–200 kPa of Bekker pressure on its face (the column's strength at
/// that depth), and the wheel pulled 1.5 times its load. Only the flanks of grousers the
/// grid resolves are held (a rim's steep front on a deeply sunk small wheel still bears on
/// the soil it climbs: held to the vertical wall's K_p, mer's front rims at 40 mm lost their
/// support; on a grid coarser than the grouser a flank is hit only where it happens to
/// cross a node). `q` is the object's node under test, `(i, j)` its grid node, `z_obj` the
/// contact point's height, `push` the face normal's base-plane part (toward the soil). The
/// soil ahead is the node one grid step along `push`: d is its surface height less z_obj
/// (at least 0), and q is its Bekker pressure if the object presses it too (the rim's load
/// on the soil a grouser pushes), else 0. Wall friction and the log-spiral wedge of a rough
/// face are left out (Rankine's smooth wall: the lower bound); the face's Janosi shear acts
/// along it as before.
fn passive_face(
    o: &ObjScratch,
    r: &Rankine,
    q: usize,
    i: i64,
    j: i64,
    z_obj: f64,
    push: [f64; 2],
) -> f64 {
    let len = push[0].abs().max(push[1].abs());
    let (ia, ja) = if len > 0.0 {
        (
            i + (push[0] / len).round() as i64,
            j + (push[1] / len).round() as i64,
        )
    } else {
        (i, j)
    };
    let (surface, load) = if o.win.contains(ia, ja) {
        let qa = o.win.index(ia, ja);
        let load = if o.contact[qa] {
            o.gamma[qa] * o.patch_k[o.label[qa] as usize] * o.zn[qa]
        } else {
            0.0
        };
        (o.nodes[qa].surface(), load)
    } else {
        (o.nodes[q].surface(), 0.0)
    };
    let d = (surface - z_obj).max(0.0);
    r.k_p * (r.unit_weight * d + load) + 2.0 * r.cohesion * r.k_p.sqrt()
}

/// Adds `value((q, i, j), patch)` of every contact node (dense index q, node (i, j), in
/// `cnodes` order, one call each) into `sums[patch]`. The running sum stays in a register
/// while the patch repeats (one patch in most steps), instead of a load and store per node:
/// the same additions in the same order. (Inlined into the AVX2-compiled evaluate, as
/// into the portable one.)
#[inline(always)]
fn sum_by_patch(
    cnodes: &[(usize, i64, i64)],
    label: &[u32],
    sums: &mut [f64],
    mut value: impl FnMut(&(usize, i64, i64), usize) -> f64,
) {
    let mut run: Option<(usize, f64)> = None;
    for node in cnodes {
        let q = node.0;
        let l = label[q] as usize;
        let acc = match run {
            Some((rl, acc)) if rl == l => acc,
            _ => {
                if let Some((rl, acc)) = run {
                    sums[rl] = acc;
                }
                sums[l]
            }
        };
        run = Some((l, acc + value(node, l)));
    }
    if let Some((rl, acc)) = run {
        sums[rl] = acc;
    }
}

/// Slip of a wheel object (DESIGN.md §8): ω r_ref against the hub speed along its heading in
/// the base plane; 0 below 1e-4 m/s.
fn wheel_slip(
    kin: &Kinematics,
    body: usize,
    pose_wo: &Isometry3<f64>,
    n_base: &Vector3<f64>,
    r_ref: f64,
) -> f64 {
    let axle = pose_wo.rotation * Vector3::y();
    let wr = kin.angular_velocity(body).dot(&axle) * r_ref;
    let hub = Point3::from(pose_wo.translation.vector);
    let heading = axle.cross(n_base);
    let vx = if heading.norm() > 1e-9 {
        kin.point_velocity(body, &hub).dot(&heading.normalize())
    } else {
        0.0
    };
    if wr.abs() < 1e-4 && vx.abs() < 1e-4 {
        0.0
    } else if wr.abs() >= vx.abs() {
        (1.0 - vx / wr).clamp(-1.0, 1.0)
    } else {
        (wr / vx - 1.0).clamp(-1.0, 1.0)
    }
}

/// An object pose expressed in the base frame (same origin as the world, rotated).
fn base_pose(rot_bw: &Rotation3<f64>, pose_wo: &Isometry3<f64>) -> Isometry3<f64> {
    let q = UnitQuaternion::from_rotation_matrix(rot_bw);
    Isometry3::from_parts(
        Translation3::from(rot_bw * pose_wo.translation.vector),
        q * pose_wo.rotation,
    )
}

impl ScmContact {
    /// The body of [`ContactModel::evaluate`].
    #[inline(always)]
    fn evaluate_with(
        &mut self,
        objects: &[ContactObject],
        kin: &Kinematics,
        dt: f64,
        forces: &mut [ObjectForce],
    ) {
        self.step = self.step.wrapping_add(1).max(1);
        self.counters.steps += 1;
        self.dt = dt;
        let t0 = Instant::now();
        self.geometry(objects, kin);
        let t1 = Instant::now();
        let law = self.law();
        let ScmContact {
            cfg,
            objs,
            counters,
            gamma,
            labels,
            state,
            step,
            grid,
            ..
        } = self;
        let step = *step;
        let h = cfg.spacing;
        let soil = &cfg.soil;
        let rot_wb = *grid.rot_wb();
        let n_base = rot_wb * Vector3::z();
        let seed_gamma = cfg.options.pressure_distribution == PressureDistribution::Seed;
        let k_c_min = if soil.k_c < 0.0 {
            1.5 * soil.k_c.abs() / soil.k_phi
        } else {
            0.0
        };
        let (mut t_patch, mut t_press, mut t_force) = (0.0, 0.0, 0.0);
        for (k, obj) in objects.iter().enumerate() {
            state[k] = ObjectSoilState::default();
            if !objs[k].active {
                continue;
            }
            let ta = Instant::now();
            let o = &mut objs[k];
            let n = o.win.len();
            o.contact.clear();
            o.contact.resize(n, false);
            o.label.clear();
            o.label.resize(n, u32::MAX);
            o.gamma.clear();
            o.gamma.resize(n, 1.0);
            // the proposed soil is staged node by node (`staged`): a node the step changes is
            // copied from `nodes` first; elsewhere `next` holds stale values and is not read
            o.staged.clear();
            o.staged.resize(n, false);
            o.next.resize(n, Node::pristine(0.0));
            // sized, not cleared: φ is written wherever the object is seen and read only
            // there (contour), z^n and the flow inputs at every contact node and read only
            // at contact nodes (forces, soil flow)
            o.phi.resize(n, 0.0);
            o.zn.resize(n, 0.0);
            o.flow.resize(n, NodeFlow::default());
            let pose_wo = kin.pose_wb[obj.body] * obj.pose_bo;
            // a wheel's geometry for the side walls and the bulldozing
            let wall_wheel = match (obj.kind, cfg.wheel_width.get(k).copied().flatten()) {
                (ObjectKind::Wheel(_), Some(width)) => Some(WallWheel {
                    body: obj.body,
                    pose_wo: &pose_wo,
                    width,
                }),
                _ => None,
            };
            // slip-sinkage, empirical: n = n₀ + n₁ s (Ding et al. 2011) with the wheel's slip
            // the slip seen through a first-order filter (0.2 s): the instantaneous slip of a
            // rolling wheel jitters, and n₀ + n₁ max(s, 0) would rectify the jitter
            let s_now = match cfg.wheel_radius.get(k).copied().flatten() {
                Some(r) => wheel_slip(kin, obj.body, &pose_wo, &n_base, r),
                None => 0.0,
            };
            o.slip += (s_now - o.slip) * (dt / (SLIP_FILTER_S + dt));
            let n_exp = if cfg.options.slip_sinkage == SlipSinkage::Empirical {
                soil.n + soil.slip_sinkage_n1 * o.slip.max(0.0)
            } else {
                soil.n
            };
            // a flexible rim as a continuous band (`scm.continuous_rim`; it needs two
            // segments to interpolate between): the rim solve and the gap fill's lift both
            let band =
                cfg.options.continuous_rim && obj.flex.as_ref().is_some_and(|f| f.segments >= 2);
            // soil carried between grousers: a full gap presses at the tip cylinder
            let gaps = obj
                .envelope
                .filter(|e| cfg.options.gap_fill && e.resolved_by(h))
                .zip(obj.wheel.as_ref());
            if let Some((env, wheel)) = gaps {
                let (filled, taken) = fill_gaps(
                    o,
                    &env,
                    &wheel.triangle_on_grouser,
                    &pose_wo,
                    &rot_wb,
                    &n_base,
                    &kin.angular_velocity(obj.body),
                    obj.flex.as_ref().map(|f| (f, band)),
                    &obj.normals,
                    h,
                    law.k_e,
                );
                counters.full_gap_nodes += filled;
                counters.gap_taken_m3 += taken;
            } else {
                o.gap_taken.clear();
                o.gap_dump.clear();
            }
            // a flexible rim gives under its contact pressure: each segment's deflection
            // solves k δ + c δ̇ = F(δ) against the soil (in series), and the surface it hits
            // moves up by δ / cos(tilt) at each node
            let mut rim_deflection = 0.0;
            if let Some(flex) = &obj.flex {
                let b_prev = if state[k].b_eff > 0.0 {
                    state[k].b_eff
                } else {
                    cfg.wheel_width.get(k).copied().flatten().unwrap_or(0.1)
                };
                rim_deflection = flex_soil(
                    flex,
                    o,
                    obj,
                    kin,
                    &pose_wo,
                    &rot_wb,
                    &n_base,
                    h,
                    dt,
                    &law,
                    soil.bekker_k(b_prev).max(0.0),
                    n_exp,
                    band,
                    counters,
                );
            }
            // the contact nodes (dense index, i, j) in dense order, and their bounding box:
            // the passes below visit only these
            o.cnodes.clear();
            let (mut xmin, mut xmax, mut ymin, mut ymax) = (i64::MAX, i64::MIN, i64::MAX, i64::MIN);
            // (row by row over the window's buffers, each cut to the row once: a node the
            // object does not cover costs one test)
            let (ni, i0, j0) = (o.win.ni, o.win.i0, o.win.j0);
            for lj in 0..o.win.nj {
                let (r0, r1) = (lj * ni, (lj + 1) * ni);
                let j = j0 + lj as i64;
                let (tri, nodes, zb) = (&o.tri[r0..r1], &o.nodes[r0..r1], &o.z[r0..r1]);
                let (phis, contact) = (&mut o.phi[r0..r1], &mut o.contact[r0..r1]);
                let zn = &mut o.zn[r0..r1];
                for li in 0..ni {
                    if tri[li] == NO_HIT {
                        continue;
                    }
                    let node = &nodes[li];
                    let phi = node.z_ref - zb[li] - node.z_p;
                    phis[li] = phi;
                    if phi > 0.0 {
                        let i = i0 + li as i64;
                        contact[li] = true;
                        o.cnodes.push((r0 + li, i, j));
                        xmin = xmin.min(i);
                        xmax = xmax.max(i);
                        ymin = ymin.min(j);
                        ymax = ymax.max(j);
                        // z here, z^n below
                        zn[li] = (node.z_ref - zb[li]).max(0.0);
                    }
                }
            }
            // whether a node entered or left the contact since the last step (its border
            // moved: the flow held at the nodes is spread at this step's commit)
            o.contact_moved = o.cnodes.len() != o.cnodes_last.len()
                || o.cnodes
                    .iter()
                    .zip(&o.cnodes_last)
                    .any(|(a, b)| (a.1, a.2) != *b);
            if o.contact_moved {
                o.cnodes_last.clear();
                o.cnodes_last
                    .extend(o.cnodes.iter().map(|&(_, i, j)| (i, j)));
            }
            // z^n at the contact nodes, four at a time
            if n_exp != 1.0 {
                let zn = &mut o.zn[..];
                let mut quads = o.cnodes.chunks_exact(4);
                for c in &mut quads {
                    let z = [zn[c[0].0], zn[c[1].0], zn[c[2].0], zn[c[3].0]];
                    let p = powf::powf4(z, n_exp);
                    for (&(q, _, _), p) in c.iter().zip(p) {
                        zn[q] = p;
                    }
                }
                for &(q, _, _) in quads.remainder() {
                    zn[q] = powf::powf1(zn[q], n_exp);
                }
            }
            let any = !o.cnodes.is_empty();
            // side walls (stage 6), before the contact test: a wheel just off its rut floor
            // still has the rut walls beside it
            if let (true, Some(wheel)) = (cfg.options.side_walls, wall_wheel.as_ref()) {
                let walls = side_wall::side_walls(
                    wheel,
                    &o.win,
                    &o.tri,
                    &o.z,
                    &o.nodes,
                    kin,
                    &rot_wb,
                    h,
                    dt,
                    &cfg.rankine,
                    &mut o.walls,
                    &mut forces[k],
                );
                forces[k].dissipated_j += walls.dissipated_j;
                counters.side_wall_nodes += walls.loaded_nodes as u64;
                counters.side_wall_dissipated_j += walls.dissipated_j;
            }
            o.cbox = Window::default();
            if !any {
                continue;
            }
            let np = patch::label(&o.win, &o.contact, &mut o.label, labels);
            o.patches.clear();
            o.patches.resize(np, Patch::default());
            // (every contact node is labelled: a patch's nodes are its runs')
            patch::count_nodes(labels, &mut o.patches);
            let bbox = Window {
                i0: xmin,
                j0: ymin,
                ni: (xmax - xmin + 1) as usize,
                nj: (ymax - ymin + 1) as usize,
            };
            // in window offsets, for the soil flow
            o.cbox = Window {
                i0: bbox.i0 - o.win.i0,
                j0: bbox.j0 - o.win.j0,
                ..bbox
            };
            patch::contour_lengths(
                &o.win,
                &bbox,
                h,
                &o.contact,
                &o.phi,
                &o.tri,
                &o.label,
                &mut o.patches,
            );
            for p in &mut o.patches {
                p.area = p.nodes as f64 * h * h;
                p.b_raw = if p.contour > 0.0 {
                    2.0 * p.area / p.contour
                } else {
                    0.0
                };
                // at least two node spacings (DESIGN.md §6.3) and the soil's smallest
                // calibrated plate: k_c / b is not extrapolated below the plates it was fitted
                // to, where a patch narrower than the wheel (a grouser's tip ahead of the rim,
                // a strip between grousers) would otherwise take a stiffness set by the grid
                // (mss-d, whose k_c < 0: 28 % softer at h = 3.85 mm than at 7.14 mm for such
                // a patch), and a grousered wheel at 90 % slip dug 10 % deeper and pulled 21 %
                // less on a grid refined once
                let b_min = (2.0 * h).max(soil.plate_width_range[0]);
                p.b_eff = p.b_raw;
                if p.b_eff < b_min {
                    p.b_eff = b_min;
                    p.clamp = 1;
                }
                if p.b_eff < k_c_min {
                    p.b_eff = k_c_min;
                    p.clamp = 2;
                }
                match p.clamp {
                    1 => counters.clamp_b_min += 1,
                    2 => counters.clamp_k_c += 1,
                    _ => {}
                }
            }
            // a wheel's patches share its footprint's plate size, the largest patch's b_eff:
            // the soil under a grouser tip ahead of the rim, or under a strip between
            // grousers, is loaded by the same wheel as the rim's patch, and Bekker's k_c/b is
            // a plate-size effect of that footprint, not of the grid's split of it. With a
            // b_eff per patch, the finer the grid, the more of a grousered wheel's contact
            // fell into small patches at b_min (mss-d, k_c < 0: 15 % softer than the rim's
            // patch), and at 90 % slip its pull fell with every refinement (65.4, 61.9,
            // 55.8 N at h = 7.14, 3.85, 2.72 mm)
            if matches!(obj.kind, ObjectKind::Wheel(_)) && o.patches.len() > 1 {
                let big = o
                    .patches
                    .iter()
                    .max_by_key(|p| p.nodes)
                    .map_or(0.0, |p| p.b_eff);
                for p in &mut o.patches {
                    p.b_eff = big;
                }
            }
            // Bekker stiffness k_c/b_eff + k_phi of each patch
            o.patch_k.clear();
            o.patch_k
                .extend(o.patches.iter().map(|p| soil.bekker_k(p.b_eff).max(0.0)));
            // mean Bekker pressure with γ = 1 per patch (the γ exponent needs it), and in the
            // same pass the sums of the contact nodes' coordinates (their centroid, for γ)
            o.patch_sum.clear();
            o.patch_sum.resize(o.patches.len(), 0.0);
            let (mut cx, mut cy) = (0.0, 0.0);
            sum_by_patch(&o.cnodes, &o.label, &mut o.patch_sum, |&(q, i, j), l| {
                if seed_gamma {
                    cx += i as f64;
                    cy += j as f64;
                }
                o.patch_k[l] * o.zn[q]
            });
            let tb = Instant::now();
            for (p, &sum) in o.patches.iter_mut().zip(&o.patch_sum) {
                p.mean_pressure = sum / p.nodes.max(1) as f64;
            }
            if seed_gamma {
                // γ is a smooth field over the patch: recompute it when the patch has moved
                // more than `gamma_refresh` grid spacings or changed size, else carry the
                // last field over by node and renormalise (the mean stays exactly 1)
                let total = o.patches.iter().map(|p| p.nodes).sum::<usize>().max(1) as f64;
                let (cx, cy) = (cx / total, cy / total);
                let c = &o.gamma_cache;
                let reuse = cfg.options.gamma_refresh > 0.0
                    && c.valid
                    && c.patches == o.patches.len()
                    && ((cx - c.centroid.0).powi(2) + (cy - c.centroid.1).powi(2)).sqrt()
                        < cfg.options.gamma_refresh
                    && (total - c.nodes as f64).abs() <= 0.02 * c.nodes as f64 + 1.0;
                if reuse {
                    counters.gamma_reused += 1;
                    // the contact nodes run in dense order: each row's start in the carried
                    // field is found once per row (the same values as testing each node
                    // against its window)
                    let cw = c.win;
                    let (ci0, ci1) = (cw.i0, cw.i0 + cw.ni as i64);
                    let mut row: (i64, Option<usize>) = (i64::MIN, None);
                    // mean exactly 1 per patch (one pass for the values and their sums, one
                    // for the division)
                    o.patch_sum.clear();
                    o.patch_sum.resize(o.patches.len(), 0.0);
                    sum_by_patch(&o.cnodes, &o.label, &mut o.patch_sum, |&(q, i, j), _| {
                        if j != row.0 {
                            let inside = j >= cw.j0 && j < cw.j0 + cw.nj as i64;
                            row = (j, inside.then(|| (j - cw.j0) as usize * cw.ni));
                        }
                        o.gamma[q] = match row.1 {
                            Some(start) if i >= ci0 && i < ci1 => {
                                let v = c.values[start + (i - ci0) as usize];
                                if v > 0.0 { v } else { 1.0 }
                            }
                            _ => 1.0,
                        };
                        o.gamma[q]
                    });
                    for (sum, p) in o.patch_sum.iter_mut().zip(&o.patches) {
                        *sum /= p.nodes.max(1) as f64;
                    }
                    for &(q, _, _) in &o.cnodes {
                        let m = o.patch_sum[o.label[q] as usize];
                        if m > 0.0 {
                            o.gamma[q] /= m;
                        }
                    }
                } else {
                    counters.gamma_computed += 1;
                    for (pi, p) in o.patches.iter().enumerate() {
                        let f = gamma_exponent(
                            cfg.options.gamma_fc,
                            p.mean_pressure,
                            soil.friction_angle.tan(),
                            soil.cohesion,
                        );
                        let qs = gamma_sharpening(
                            cfg.options.gamma_sharpening,
                            p.mean_pressure,
                            soil.friction_angle.tan(),
                            soil.cohesion,
                        );
                        let ell = cfg.options.gamma_length_ratio * p.b_eff;
                        gamma_patch(
                            &o.win,
                            h,
                            &o.label,
                            pi as u32,
                            p,
                            f,
                            ell,
                            qs,
                            &mut o.gamma,
                            gamma,
                        );
                    }
                    let c = &mut o.gamma_cache;
                    c.valid = true;
                    c.win = o.win;
                    c.values.clear();
                    c.values.extend((0..n).map(|q| {
                        if o.label[q] != u32::MAX {
                            o.gamma[q]
                        } else {
                            0.0
                        }
                    }));
                    c.centroid = (cx, cy);
                    c.nodes = total as usize;
                    c.patches = o.patches.len();
                }
            }
            let tc = Instant::now();
            // stress, shear and forces at every contact node
            let (c_a, tan_delta) = cfg
                .interfaces
                .get(k)
                .copied()
                .unwrap_or((soil.interface_adhesion, soil.interface_friction.tan()));
            let shear_law = ShearLaw {
                cohesion: soil.cohesion,
                tan_phi: soil.friction_angle.tan(),
                adhesion: c_a,
                tan_delta,
                k: soil.shear_modulus_k,
            };
            let pose_wo = kin.pose_wb[obj.body] * obj.pose_bo;
            // a grousered wheel on a grid that resolves its grousers: soil the rim presses
            // between two grousers is trapped and carried with the wheel, so it shears on the
            // soil under it at the tip radius (see `GapShear`)
            let resolved = obj.envelope.filter(|e| e.resolved_by(h));
            let gap = resolved
                .zip(obj.wheel.as_ref())
                .map(|(envelope, wheel)| GapShear {
                    envelope,
                    on_grouser: &wheel.triangle_on_grouser,
                    pose_ow: pose_wo.inverse(),
                    law: ShearLaw {
                        adhesion: soil.cohesion,
                        tan_delta: soil.friction_angle.tan(),
                        ..shear_law
                    },
                });
            // a node out of contact keeps its shear while the rim has travelled less than one
            // node spacing past it (at least CONTACT_GRACE_STEPS steps); the speed is the
            // object's fastest surface point (|ω| times its bounding radius plus its origin's
            // speed), so the grace is at most one spacing of travel
            let rim_speed = kin.angular_velocity(obj.body).norm() * obj.bounding_radius
                + kin
                    .point_velocity(obj.body, &Point3::from(pose_wo.translation.vector))
                    .norm();
            let grace = shear::grace_steps(h, rim_speed, dt);
            let beta = soil.shear_damping;
            let f = &mut forces[k];
            let mut contact_nodes = 0;
            let mut stiffness = 0.0;
            let mut max_sinkage: f64 = 0.0;
            let mut normal_force = 0.0;
            let mut dissipated = 0.0;
            // the lowest new plastic surface over the nodes that yielded (the bulldozing
            // front's foot)
            let mut yield_foot = f64::INFINITY;
            // the nodes' kinematics and shear first, then their Janosi factors four at a time
            o.shear.clear();
            for &(q, i, j) in &o.cnodes {
                let node = &o.nodes[q];
                let (n_w, down) =
                    o.normals_w
                        .get(o.pass, o.tri[q], &pose_wo.rotation, &obj.normals, &n_base);
                let x_w = Point3::from(rot_wb * Vector3::new(i as f64 * h, j as f64 * h, o.z[q]));
                let v = kin.point_velocity(obj.body, &x_w);
                let j_prev = shear::carried(node, step, grace);
                let j_new = shear::advance(&j_prev, &v, &n_w, dt);
                let j_at = shear::damped(&j_new, &v, &n_w, beta);
                o.shear.push(NodeShear {
                    n_w,
                    down,
                    x_w,
                    v,
                    j_prev,
                    j_new,
                    j_at,
                    j_at_abs: j_at.norm(),
                    janosi: 0.0,
                });
            }
            // (whole fours apart from the remainder, so that the four lanes vectorise; a
            // lane's bits do not depend on the others)
            let janosi = |c: &mut [NodeShear]| {
                let mut a = [0.0; 4];
                for (a, ns) in a.iter_mut().zip(c.iter()) {
                    *a = ns.j_at_abs / shear_law.k;
                }
                for (ns, f) in c.iter_mut().zip(powf::one_minus_exp_neg4(a)) {
                    ns.janosi = f;
                }
            };
            let mut quads = o.shear.chunks_exact_mut(4);
            for c in &mut quads {
                janosi(c);
            }
            janosi(quads.into_remainder());
            for (&(q, i, j), ns) in o.cnodes.iter().zip(&o.shear) {
                let l = o.label[q];
                let node = o.nodes[q];
                let z_obj = o.z[q];
                let z = node.z_ref - z_obj;
                let NodeShear {
                    n_w,
                    down,
                    x_w,
                    v,
                    j_prev,
                    j_new,
                    j_at,
                    j_at_abs,
                    janosi,
                } = *ns;
                let v_n = v.dot(&n_base);
                let kb = o.patch_k[l as usize];
                let gk = o.gamma[q] * kb;
                let LooseStress {
                    stress: mut s,
                    loose,
                    loose_sink,
                    pressed,
                    work: pressed_work,
                } = law.stress_loose(
                    z,
                    o.zn[q],
                    node.z_p,
                    node.sigma_y,
                    node.loose,
                    node.loose_sink,
                    gk,
                    v_n,
                );
                // a steep face (a grouser's, a wall's) pushes the soil beside it: at most the
                // passive earth pressure there (see `passive_face`)
                if cfg.options.passive_faces
                    && down < COS_STEEP
                    && gap.as_ref().is_some_and(|g| g.on_grouser(o.tri[q]))
                {
                    let nb = rot_wb.inverse() * n_w;
                    let cap = passive_face(o, &cfg.rankine, q, i, j, z_obj, [nb.x, nb.y]);
                    if s.sigma > cap {
                        s.sigma = cap;
                        s.z_p = s.z_p.max(z);
                        s.yielded = true;
                        counters.passive_nodes += 1;
                    }
                }
                if s.yielded {
                    counters.yielded_nodes += 1;
                    yield_foot = yield_foot.min(node.z_ref - s.z_p);
                }
                // dissipated: plastic work and the damping part of the stress. The plastic
                // increment Δz_p happened under the stress of the step before (the node's
                // yield pressure, 0 at first touch): σ_new Δz_p would count the right end of
                // each increment and, on a fast first touch (a drop at 3 m/s onto mss-d),
                // report 7 % more dissipation than the weight's work
                dissipated += node.sigma_y.min(s.sigma) * (s.z_p - node.z_p) * h * h;
                // the loose layer's own crushing work (σ · pressed would book a berm that a
                // rim edge covers at once at the pressure of the soil under it)
                dissipated += pressed_work * h * h;
                if !s.yielded && law.k_e.is_finite() {
                    let elastic = law.k_e * (z - node.z_p);
                    dissipated += (s.sigma - elastic).max(0.0) * (-v_n).max(0.0) * dt * h * h;
                }
                // |j|² (the failure test below compares squares: no square root per node)
                let j_abs2 = j_new.norm_squared();
                let cos = down.max(COS_75);
                let da = h * h / cos;
                let at_tip = gap
                    .as_ref()
                    .filter(|_| down >= COS_STEEP)
                    .and_then(|g| g.tip(o.tri[q], &x_w, &pose_wo));
                let mut j_keep = j_new;
                let force = match (cfg.options.force_law, at_tip, gap.as_ref()) {
                    (ForceLaw::BekkerJanosi, Some((x_tip, n_tip)), Some(g)) => {
                        // the rim's normal stress where it presses; the shear of the trapped
                        // soil on the soil under it, at the tip radius, at the soil's strength
                        let v_tip = kin.point_velocity(obj.body, &x_tip);
                        j_keep = shear::advance(&j_prev, &v_tip, &n_tip, dt);
                        let j_at = shear::damped(&j_keep, &v_tip, &n_tip, beta);
                        let jt = j_at.norm();
                        let tau = g.law.stress(s.sigma, jt);
                        let shear = shear::direction_of(&j_at, jt) * (tau * da);
                        f.add(kin, &x_tip, &shear);
                        normal_force += shear.dot(&n_base);
                        counters.gap_nodes += 1;
                        -n_w * (s.sigma * da)
                    }
                    (ForceLaw::BekkerJanosi, _, _) => {
                        // (`shear_law.stress` with the factor found above)
                        let tau = shear_law.strength(s.sigma).max(0.0) * janosi;
                        (-n_w * s.sigma + shear::direction_of(&j_at, j_at_abs) * tau) * da
                    }
                    (ForceLaw::Dlr2010, _, _) => {
                        // the seed's F_i = ((c, c, 0) + p diag(tan φ, tan φ, 1)) n_i + μ p t_i in
                        // the base frame, n_i the soil's push (−n_obj), t_i against sliding
                        let nb = rot_wb.inverse() * (-n_w);
                        let mc = soil.cohesion + s.sigma * soil.friction_angle.tan();
                        let push_b = Vector3::new(mc * nb.x, mc * nb.y, s.sigma * nb.z);
                        let v_t = v - n_w * n_w.dot(&v);
                        let slide = if v_t.norm() > 1e-12 {
                            -v_t.normalize()
                        } else {
                            Vector3::zeros()
                        };
                        (rot_wb * push_b + slide * (tan_delta * s.sigma)) * da
                    }
                };
                f.add(kin, &x_w, &force);
                normal_force += force.dot(&n_base);
                contact_nodes += 1;
                max_sinkage = max_sinkage.max(z);
                stiffness += if law.k_e.is_finite() {
                    law.k_e * h * h
                } else {
                    h * h * soil.n * s.sigma / z.max(1e-6)
                };
                o.staged[q] = true;
                let nn = &mut o.next[q];
                *nn = node;
                nn.z_p = s.z_p;
                nn.sigma_y = s.sigma_y;
                nn.loose = loose;
                nn.loose_sink = loose_sink;
                nn.z_ref -= pressed;
                nn.shear = [j_keep.x, j_keep.y, j_keep.z];
                nn.in_contact = true;
                nn.stamp = step;
                // flow inputs: the surface velocity in the base frame, and the slip speed where
                // the shear has failed (|j| ≥ 3K: τ at 95 % of its strength)
                // the split uses the object's surface velocity at the node (DESIGN.md §6.8);
                // excavation follows its tangential (sliding) part
                let v_t = v - n_w * n_w.dot(&v);
                let vb = rot_wb.inverse() * v;
                let slide = rot_wb.inverse() * v_t;
                o.flow[q] = NodeFlow {
                    v: [vb.x, vb.y, vb.z],
                    slide: [slide.x, slide.y, slide.z],
                    failure_slip: if j_abs2 >= 9.0 * soil.shear_modulus_k * soil.shear_modulus_k {
                        v_t.norm()
                    } else {
                        0.0
                    },
                };
            }
            // a grousered wheel: soil inside the tip cylinder but not touched by the rim is
            // trapped between grousers and carried with the wheel, so it shears at the tip
            // radius (soil on soil, no normal stress of its own: cohesion only) and keeps
            // its shear displacement for the next grouser tip that presses on it. Only on a
            // grid that resolves the grousers (h ≤ thickness): on a coarser one (the coarse
            // preset, warned) the grousers flicker and the rim alone carries the shear
            if let Some(env) = resolved.as_ref() {
                let pose_ow = pose_wo.inverse();
                let up_o = pose_ow.rotation * n_base;
                let strength = shear_law.strength(0.0).max(0.0);
                for (q, i, j) in o.win.nodes() {
                    if o.label[q] != u32::MAX {
                        continue;
                    }
                    let node = o.nodes[q];
                    let top_w =
                        Point3::from(rot_wb * Vector3::new(i as f64 * h, j as f64 * h, node.z_ref));
                    let Some((t_in, t_out, x_o)) = env.crossing(&(pose_ow * top_w), &up_o) else {
                        continue;
                    };
                    if t_in >= 0.0 || t_out <= 0.0 {
                        continue;
                    }
                    let x_w = pose_wo * x_o;
                    let n_w = pose_wo.rotation * Vector3::new(x_o.x, 0.0, x_o.z) / env.radius;
                    let v = kin.point_velocity(obj.body, &x_w);
                    let j_prev = shear::carried(&node, step, grace);
                    let j_new = shear::advance(&j_prev, &v, &n_w, dt);
                    let j_at = shear::damped(&j_new, &v, &n_w, beta);
                    let cos = (-n_w.dot(&n_base)).max(COS_75);
                    let tau = strength * (1.0 - (-j_at.norm() / shear_law.k).exp());
                    f.add(kin, &x_w, &(shear::direction(&j_at) * (tau * h * h / cos)));
                    o.staged[q] = true;
                    let nn = &mut o.next[q];
                    *nn = node;
                    nn.shear = [j_new.x, j_new.y, j_new.z];
                    nn.stamp = step;
                    counters.trapped_nodes += 1;
                }
            }
            f.elements += contact_nodes;
            f.area += contact_nodes as f64 * h * h;
            f.stiffness += stiffness;
            f.normal_w = n_base;
            f.normal_force += normal_force;
            f.max_penetration = f.max_penetration.max(max_sinkage);
            f.dissipated_j += dissipated;
            f.rim_deflection = f.rim_deflection.max(rim_deflection);
            f.contact_length = f.contact_length.max((xmax - xmin + 1).max(0) as f64 * h);
            // bulldozing (stage 7): the soil pushed ahead of a wheel's front, down to its
            // lowest yielding node
            if let (true, Some(wheel)) = (cfg.options.bulldozing, wall_wheel.as_ref()) {
                let win = BulldozeSoil {
                    win: &o.win,
                    nodes: &o.nodes,
                    contact: &o.contact,
                    cnodes: &o.cnodes,
                    foot: yield_foot,
                };
                let b = bulldoze::bulldoze(
                    wheel,
                    &win,
                    kin,
                    &rot_wb,
                    h,
                    dt,
                    &cfg.rankine,
                    &mut o.bulldoze_u,
                    f,
                );
                f.dissipated_j += b.dissipated_j;
                if b.force_n > 0.0 {
                    counters.bulldozing_steps += 1;
                    counters.bulldozing_force_n += b.force_n;
                    counters.bulldozing_height_m += b.height_m;
                }
                counters.bulldozing_dissipated_j += b.dissipated_j;
            }
            counters.contact_nodes += contact_nodes as u64;
            counters.patches += o.patches.len() as u64;
            let big = o
                .patches
                .iter()
                .max_by_key(|p| p.nodes)
                .copied()
                .unwrap_or_default();
            state[k] = ObjectSoilState {
                contact_nodes,
                area: big.area,
                contour: big.contour,
                b_eff: big.b_eff,
                extent: [
                    (xmax - xmin + 1).max(0) as f64 * h,
                    (ymax - ymin + 1).max(0) as f64 * h,
                ],
                max_sinkage,
            };
            let td = Instant::now();
            t_patch += (tb - ta).as_secs_f64();
            t_press += (tc - tb).as_secs_f64();
            t_force += (td - tc).as_secs_f64();
        }
        counters.time_geometry_s += (t1 - t0).as_secs_f64();
        counters.time_patch_s += t_patch;
        counters.time_pressure_s += t_press;
        counters.time_forces_s += t_force;
    }
}

impl ContactModel for ScmContact {
    fn evaluate(
        &mut self,
        objects: &[ContactObject],
        kin: &Kinematics,
        dt: f64,
        forces: &mut [ObjectForce],
    ) {
        // compiled with AVX2 where the CPU has it (fewer register copies in the node loops)
        simd::with_avx2(
            #[inline(always)]
            |_| self.evaluate_with(objects, kin, dt, forces),
        )
    }

    fn commit(&mut self) {
        let t0 = Instant::now();
        let h = self.cfg.spacing;
        let opts = self.cfg.options;
        let excavation = (opts.slip_sinkage == SlipSinkage::Excavation)
            .then_some(self.cfg.soil.excavation_coefficient);
        let tan_psi = self.cfg.soil.repose_angle.tan();
        let up_b = {
            let u = self.grid.rot_wb().inverse() * Vector3::z();
            [u.x, u.y, u.z]
        };
        // a flow pass every `flow_interval` (at least every step), with the erosion's
        // clock: at the same steps when the intervals are equal
        self.flow_clock += self.dt;
        let pass = self.flow_clock >= opts.flow_interval * (1.0 - 1e-9);
        if pass {
            self.flow_clock = 0.0;
            self.flow.passes += 1;
        }
        for k in 0..self.objs.len() {
            let o = &mut self.objs[k];
            if !o.active {
                continue;
            }
            let n = o.win.len();
            // grown with zeros (displace clears the deposits it wrote last time)
            o.dep.resize(n, 0.0);
            o.pending.resize(n);
            // (and whenever the contact, and with it the border, moved)
            let flush = pass || o.contact_moved;
            if flush && !pass && !o.pending.is_empty() {
                self.flow.early_passes += 1;
            }
            if opts.soil_flow || excavation.is_some() {
                soil_flow::displace(
                    &o.win,
                    h,
                    self.dt,
                    opts.soil_flow,
                    flush,
                    &mut o.pending,
                    excavation,
                    &o.contact,
                    &o.cbox,
                    opts.loose_deposits.then_some(&o.z[..]),
                    &o.nodes,
                    &mut o.next,
                    &o.flow,
                    &mut o.border,
                    &mut o.dep,
                    &mut self.flow,
                );
            } else {
                o.dep.fill(0.0);
            }
            // nodes whose soil a full gap took (`fill_gaps`) are written back even where
            // nothing else changed them
            let taken = &o.gap_taken[..];
            // node by node in dense order: its new state, then its deposit (nodes are
            // distinct, so this is the order of two separate passes); max_ref takes each node
            // written (a node not written holds what was last written there, counted then,
            // or its pristine z0, below base_max). By tile segments of each row: what each
            // node of a segment takes is found first, then the segment's nodes in the grid once
            // if any takes something (no other tile is touched in between, so the same tiles
            // are allocated in the same order as with a grid look-up per node)
            const CHANGED: u8 = 1;
            const DEPOSIT: u8 = 2;
            let (ni, i0, j0) = (o.win.ni, o.win.i0, o.win.j0);
            let mut takes = [0u8; TILE_SIZE];
            // (the running maximum and count in locals: the same comparisons in the same order)
            let (mut max_ref, mut committed) = (self.max_ref, 0);
            for lj in 0..o.win.nj {
                let j = j0 + lj as i64;
                let mut li = 0;
                while li < ni {
                    let i = i0 + li as i64;
                    let len = SoilGrid::segment_len(i, ni - li);
                    let q = lj * ni + li..lj * ni + li + len;
                    let (staged, next) = (&o.staged[q.clone()], &o.next[q.clone()]);
                    let taken = taken.get(q.clone()).unwrap_or(&[]);
                    let (nodes, dep) = (&mut o.nodes[q.clone()], &o.dep[q]);
                    let takes = &mut takes[..len];
                    let mut any = 0;
                    for m in 0..len {
                        // a node not staged is unchanged (its proposed state is the committed
                        // one)
                        let changed = staged[m] && next[m] != nodes[m]
                            || taken.get(m).copied().unwrap_or(false);
                        takes[m] = if changed { CHANGED } else { 0 }
                            | if dep[m] != 0.0 { DEPOSIT } else { 0 };
                        any |= takes[m];
                    }
                    if any == 0 {
                        li += len;
                        continue;
                    }
                    let grid_nodes = self.grid.segment_mut(i, j, len);
                    for m in 0..len {
                        let t = takes[m];
                        if t == 0 {
                            continue;
                        }
                        let node = &mut grid_nodes[m];
                        if t & CHANGED != 0 {
                            *node = if staged[m] { next[m] } else { nodes[m] };
                            committed += 1;
                        }
                        if t & DEPOSIT != 0 {
                            node.z_ref += dep[m];
                            if opts.loose_deposits {
                                node.loose += dep[m];
                            }
                        }
                        if node.z_ref > max_ref {
                            max_ref = node.z_ref;
                        }
                        // the window keeps what the grid now holds
                        nodes[m] = *node;
                    }
                    li += len;
                }
            }
            // the soil of gaps that left the soil this step falls behind the wheel: each node
            // under such a gap lays its share, loose, on the node one window length behind it
            // (along the heading; outside the wheel's footprint, which the window holds)
            if !o.gap_dump.is_empty() {
                let (bi, bj) = o.gap_back;
                let shift = (o.win.ni as f64 * bi.abs() + o.win.nj as f64 * bj.abs()).ceil();
                let (si, sj) = ((shift * bi).round() as i64, (shift * bj).round() as i64);
                for &(g, d) in &o.gap_dump {
                    for (q, _, _) in o.win.nodes() {
                        if o.gap_node[q].1 != g {
                            continue;
                        }
                        let (li, lj) = ((q % o.win.ni) as i64, (q / o.win.ni) as i64);
                        let node = self.grid.node_mut(i0 + li + si, j0 + lj + sj);
                        node.z_ref += d;
                        if opts.loose_deposits {
                            node.loose += d;
                        }
                        max_ref = max_ref.max(node.z_ref);
                        self.counters.gap_laid_m3 += d * h * h;
                    }
                }
            }
            // (the gaps' soil lands outside the window: any window may hold it)
            let dumped = !o.gap_dump.is_empty();
            o.proposed = false;
            self.max_ref = max_ref;
            self.counters.committed_nodes += committed;
            let win = self.objs[k].win;
            for (b, other) in self.objs.iter_mut().enumerate() {
                if dumped || b != k && other.win.overlaps(&win) {
                    other.synced = false;
                }
            }
        }
        // erosion every `erosion_interval` (at least every step), over every node an object's
        // window held since the last pass (and the margin): a pass covers each node the
        // object pressed, deposited on or left
        if opts.erosion {
            for o in &mut self.objs {
                if o.active {
                    o.erosion_box = o.erosion_box.union(&o.win);
                }
            }
            self.erosion_clock += self.dt;
            if self.erosion_clock >= opts.erosion_interval * (1.0 - 1e-9) {
                self.erosion_clock = 0.0;
                self.flow.erosion_passes += 1;
                for k in 0..self.objs.len() {
                    let w = std::mem::take(&mut self.objs[k].erosion_box);
                    if w.is_empty() {
                        continue;
                    }
                    let region = Window {
                        i0: w.i0 - soil_flow::EROSION_MARGIN,
                        j0: w.j0 - soil_flow::EROSION_MARGIN,
                        ni: w.ni + 2 * soil_flow::EROSION_MARGIN as usize,
                        nj: w.nj + 2 * soil_flow::EROSION_MARGIN as usize,
                    };
                    // the room under the object: only where it is now (an object that left
                    // the soil roofs nothing)
                    let o = &self.objs[k];
                    let roof = (opts.loose_deposits && o.active).then_some((&o.win, &o.z[..]));
                    soil_flow::erode(
                        &mut self.grid,
                        &region,
                        h,
                        tan_psi,
                        up_b,
                        self.step,
                        roof,
                        opts.loose_deposits,
                        &mut self.erosion_scratch,
                        &mut self.flow,
                    );
                    self.max_ref = self.max_ref.max(self.erosion_scratch.highest_moved());
                    // the windows keep what the grid now holds
                    for o in &mut self.objs {
                        if o.win.overlaps(&region) {
                            self.erosion_scratch.copy_moved(&o.win, &mut o.nodes);
                        }
                    }
                }
            }
        }
        self.counters.time_commit_s += t0.elapsed().as_secs_f64();
    }

    fn name(&self) -> &'static str {
        "SCM"
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }

    fn rigid(&self) -> bool {
        false
    }

    fn surface_height(&self, x_b: f64, y_b: f64) -> Option<f64> {
        Some(self.grid.base().elevation(x_b, y_b))
    }

    fn counters(&self) -> Vec<(String, f64)> {
        let c = &self.counters;
        let per = |s: f64| 1e3 * s / c.steps.max(1) as f64;
        vec![
            ("scm.steps".into(), c.steps as f64),
            (
                "scm.contact_nodes_per_step".into(),
                c.contact_nodes as f64 / c.steps.max(1) as f64,
            ),
            (
                "scm.patches_per_step".into(),
                c.patches as f64 / c.steps.max(1) as f64,
            ),
            ("scm.clamp_b_min".into(), c.clamp_b_min as f64),
            ("scm.clamp_k_c".into(), c.clamp_k_c as f64),
            ("scm.yielded_nodes".into(), c.yielded_nodes as f64),
            ("scm.passive_nodes".into(), c.passive_nodes as f64),
            ("scm.trapped_nodes".into(), c.trapped_nodes as f64),
            ("scm.gap_nodes".into(), c.gap_nodes as f64),
            (
                "scm.continuous_rim.sweeps_per_solve".into(),
                c.rim_sweeps as f64 / c.rim_solves.max(1) as f64,
            ),
            ("scm.continuous_rim.capped".into(), c.rim_capped as f64),
            (
                "scm.segmented_rim.evaluations_per_solve".into(),
                c.segment_evaluations as f64 / c.segment_solves.max(1) as f64,
            ),
            ("scm.full_gap_nodes".into(), c.full_gap_nodes as f64),
            ("scm.gap.taken_m3".into(), c.gap_taken_m3),
            ("scm.gap.laid_m3".into(), c.gap_laid_m3),
            (
                "scm.gap.carried_m3".into(),
                self.objs.iter().flat_map(|o| &o.gap_load).sum::<f64>(),
            ),
            ("scm.shared_nodes".into(), c.shared_nodes as f64),
            ("scm.committed_nodes".into(), c.committed_nodes as f64),
            ("scm.flow.displaced_m3".into(), self.flow.displaced),
            ("scm.flow.compacted_m3".into(), self.flow.compacted),
            ("scm.flow.deposited_m3".into(), self.flow.deposited),
            ("scm.flow.excavated_m3".into(), self.flow.excavated),
            ("scm.flow.eroded_m3".into(), self.flow.eroded),
            ("scm.flow.pressed_m3".into(), self.flow.pressed),
            ("scm.flow.unplaced_m3".into(), self.flow.unplaced),
            ("scm.flow.roofed_m3".into(), self.flow.roofed),
            ("scm.flow.passes".into(), self.flow.passes as f64),
            (
                "scm.flow.early_passes".into(),
                self.flow.early_passes as f64,
            ),
            ("scm.flow.pending_m3".into(), self.pending_flow()),
            (
                "scm.flow.bookkeeping_residual_m3".into(),
                self.flow.residual,
            ),
            (
                "scm.flow.erosion_residual_slope".into(),
                self.flow.erosion_residual,
            ),
            (
                "scm.flow.erosion_sweeps".into(),
                self.flow.erosion_sweeps as f64,
            ),
            (
                "scm.flow.erosion_passes".into(),
                self.flow.erosion_passes as f64,
            ),
            (
                "scm.flow.erosion_capped_steps".into(),
                self.flow.erosion_capped as f64,
            ),
            (
                "scm.side_wall.loaded_nodes".into(),
                c.side_wall_nodes as f64,
            ),
            (
                "scm.side_wall.dissipated_j".into(),
                c.side_wall_dissipated_j,
            ),
            ("scm.bulldozing.steps".into(), c.bulldozing_steps as f64),
            (
                "scm.bulldozing.mean_force_n".into(),
                c.bulldozing_force_n / (c.bulldozing_steps.max(1) as f64),
            ),
            (
                "scm.bulldozing.mean_height_m".into(),
                c.bulldozing_height_m / (c.bulldozing_steps.max(1) as f64),
            ),
            (
                "scm.bulldozing.dissipated_j".into(),
                c.bulldozing_dissipated_j,
            ),
            ("scm.gamma_computed".into(), c.gamma_computed as f64),
            ("scm.gamma_reused".into(), c.gamma_reused as f64),
            ("scm.object_steps".into(), c.object_steps as f64),
            ("scm.skipped_objects".into(), c.skipped_objects as f64),
            ("scm.tiles".into(), self.grid.touched_tiles() as f64),
            ("scm.grid_bytes".into(), self.grid.allocated_bytes() as f64),
            (
                "scm.unloading_stiffness_pa_m".into(),
                self.cfg.unloading_stiffness,
            ),
            ("scm.grid_spacing_m".into(), self.cfg.spacing),
            ("scm.ms_per_step.geometry".into(), per(c.time_geometry_s)),
            ("scm.ms_per_step.patch".into(), per(c.time_patch_s)),
            ("scm.ms_per_step.pressure".into(), per(c.time_pressure_s)),
            ("scm.ms_per_step.forces".into(), per(c.time_forces_s)),
            ("scm.ms_per_step.commit".into(), per(c.time_commit_s)),
        ]
    }
}
