//! Side walls (`scm.side_walls`): passive earth pressure on a wheel's side faces from the
//! soil that stands beside the wheel above its rim, when the wheel moves toward it.
//!
//! The SCM's rays run along the base normal, so they reach the rim's underside but never its
//! vertical side faces: without this stage a rut wall gives a smooth rim no lateral normal
//! force, and a wheel pushed sideways meets only the rim's Janosi shear. The seeds list
//! "lateral guidance forces inside ruts" among the effects the SCM must show.
//!
//! **What it shows** (`scm_flow::a_wheel_sliding_sideways_in_its_rut_…`, lunar-nominal,
//! 62.1 N, 0.1 m/s, sliding at 5 mm/s): the rut wall pushes 1.06 N, 1.6× Rankine on a
//! berm-free wall of the rut's depth; the fresh soil beside a sliding wheel pushes as much
//! (1.02 N: the slide bulldozes its own berm, and a towed wheel's one-pass rut is only 2 mm
//! deeper than it sinks anyway), and the rim's cornering shear is 28 % lower in that rut (its
//! second-pass patch is shorter), so the lateral force in a towed wheel's own rut stays below
//! fresh soil's (5.04 against 6.57 N). In the deeper rut of a driven wheel (s = 0.5, 14 mm,
//! with berms; `scm_flow::a_wheel_pushed_sideways_in_a_driven_wheels_rut_…`) the wheel is
//! guided: 8.39 N against 6.57 N (6.24 against 5.55 N with this term off). Off by default.
//!
//! **Where.** A *wall node* b of wheel object k is a grid node of the object's window that
//! no ray hits ([`NO_HIT`]), lies beyond one of the rim's side planes (|(r_b − r_hub) · â| ≥
//! b/2, â the axle in the base plane: nodes ahead of the footprint that the broad phase left
//! unhit are not beside the wheel) and has a hit 4-neighbour c. Its wall height is the soil
//! standing above the rim there, z_w = (z_ref − z_p)(b) − min_c z_obj(c): the sinkage beside
//! the front of a wheel on fresh soil, sinkage + berm + the first pass's depth in a rut.
//!
//! **How much.** Rankine's passive pressure on a smooth vertical wall with a horizontal
//! surface behind it (Rankine 1857; the cohesive term of Bell 1915; Terzaghi, *Theoretical
//! Soil Mechanics*, 1943, ch. 4), per unit wall length
//! F' = ½ γ z_w² K_p + 2 c z_w √K_p, K_p = tan²(45° + φ/2),
//! with γ = ρ g cos β the soil's unit weight along the base normal, c the cohesion and φ the
//! friction angle. It acts normal to the wall (smooth side face: no wall friction, the
//! Rankine assumption), along the axle (horizontal for an upright wheel), at the
//! resultant's height above the wall's foot (z_w/3 for the γ part, z_w/2 for the cohesive
//! part). Each wall node carries a
//! strip of the wall h / ‖n̂‖_∞ long: a straight wall at any angle to the grid has exactly one
//! such node per grid column (or row) it crosses, so the strips sum to the wall's length.
//! Bekker's bulldozing formula for a wheel's front (Wong, *Theory of Ground Vehicles*, §2.4,
//! after Hettiaratchi & Reece) uses log-spiral coefficients for a rough wall some 7× larger
//! than Rankine's for φ = 35°; the smooth side face of a rim is Rankine's case.
//!
//! **When.** The passive state needs a wall displacement into the soil to build up. Each wall
//! node carries the mobilised displacement u ∈ [0, u_m], u_m = κ z_w (κ =
//! [`MOBILISATION_RATIO`]): u grows by the wall's horizontal velocity toward the node times dt
//! and shrinks when the wall moves away; the force is F' · u / u_m (elastic–perfectly
//! plastic); the wall's velocity is taken along the axle, so the rim's spin never counts. A
//! wheel rolling straight moves along its side walls, not toward them, so u stays
//! 0 and the term gives nothing; a wheel at rest keeps what it had (no chatter). A node that
//! becomes a wall node takes the largest u of its 4-neighbours that were wall nodes in the
//! last step (the wedge ahead of a sliding wall is already stressed when the wall passes the
//! next grid line). The displacement beyond u_m is plastic: F' · (excess) is counted as
//! dissipated in the contact's energy books; the elastic part is stored and given back.
//!
//! Only wheel objects have side walls here: a plate or a collision shape has no known side
//! faces (a node its broad phase left unhit may still lie under it), so it has no wall term.
//! A node another object took (the lower surface wins) is treated as soil beside the wheel.
//!
//! Reads: the window's committed soil, the z-buffer, the wheel's pose and velocity. Writes:
//! the wall force into the object's force, and its own mobilisation state.

use nalgebra::{Isometry3, Point3, Rotation3, Vector3};

use super::raster::{NO_HIT, Window};
use crate::contact::ObjectForce;
use crate::dynamics::Kinematics;
use crate::terrain::{Node, Soil};

/// κ: the wall displacement that mobilises the full passive pressure, as a fraction of the wall
/// height (–). Eurocode 7 (EN 1997-1:2004, Annex C, Table C.2) gives, for a wall translating
/// into the soil, 1.1–4 % of the height for half the passive pressure and 5–25 % for all of
/// it (dense to loose); 5 % is the dense end, taken because the wall here is a few
/// centimetres high and the linear law reaches half at 2.5 %. Range (0, 0.25].
pub const MOBILISATION_RATIO: f64 = 0.05;

/// Floor of u_m (m), so that a wall a few micrometres high is not infinitely stiff.
pub const MIN_MOBILISATION: f64 = 1e-5;

/// Marks a node that was not a wall node in the last step.
const NOT_WALL: f64 = -1.0;

/// The wall mobilisation of one object, carried from step to step by node.
#[derive(Debug, Clone, Default)]
pub struct WallState {
    /// Window of `u`.
    win: Window,
    /// Mobilised displacement u (m) of each wall node of the last step; [`NOT_WALL`] elsewhere.
    u: Vec<f64>,
    /// This step's values, swapped into `u` at the end.
    next: Vec<f64>,
}

impl WallState {
    /// The last step's u at node (i, j), if it was a wall node.
    fn prev(&self, i: i64, j: i64) -> Option<f64> {
        if !self.win.contains(i, j) {
            return None;
        }
        let u = self.u[self.win.index(i, j)];
        (u >= 0.0).then_some(u)
    }
}

/// Rankine passive resistance of a soil.
#[derive(Debug, Clone, Copy)]
pub struct Rankine {
    /// Unit weight γ along the base normal (N/m³).
    pub unit_weight: f64,
    /// Cohesion c (Pa).
    pub cohesion: f64,
    /// K_p = tan²(45° + φ/2) (–).
    pub k_p: f64,
}

impl Rankine {
    pub fn new(soil: &Soil, unit_weight: f64) -> Self {
        let t = (std::f64::consts::FRAC_PI_4 + 0.5 * soil.friction_angle).tan();
        Self {
            unit_weight: unit_weight.max(0.0),
            cohesion: soil.cohesion,
            k_p: t * t,
        }
    }

    /// Passive force per unit wall length F' (N/m) on a wall z_w high, and the height of its
    /// resultant above the wall's foot (m).
    pub fn per_length(&self, z_w: f64) -> (f64, f64) {
        let fg = 0.5 * self.unit_weight * z_w * z_w * self.k_p;
        let fc = 2.0 * self.cohesion * z_w * self.k_p.sqrt();
        let f = fg + fc;
        let lever = if f > 0.0 {
            (fg * z_w / 3.0 + fc * z_w / 2.0) / f
        } else {
            z_w / 3.0
        };
        (f, lever)
    }
}

/// What the side walls did in a step.
#[derive(Debug, Clone, Copy, Default)]
pub struct WallStep {
    /// Wall nodes with a non-zero force.
    pub loaded_nodes: usize,
    /// Plastic work of the passive wedges (J).
    pub dissipated_j: f64,
    /// Σ |F| over the wall nodes (N).
    pub force_n: f64,
}

/// One wheel's geometry and motion for the side-wall and bulldozing stages.
pub struct WallWheel<'a> {
    pub body: usize,
    /// Object pose in the world.
    pub pose_wo: &'a Isometry3<f64>,
    /// Rim width b (m); the side planes are y_o = ±b/2.
    pub width: f64,
}

impl WallWheel<'_> {
    /// The axle's unit direction in the base plane and the hub in the base frame; None for
    /// a wheel lying on its side (|axle in the plane| ≤ 0.1), which has no side wall or front
    /// standing in the soil.
    pub fn axle_in_base(&self, rot_wb: &Rotation3<f64>) -> Option<((f64, f64), Vector3<f64>)> {
        let rot_bw = rot_wb.inverse();
        let axle_b = rot_bw * (self.pose_wo.rotation * Vector3::y());
        let a_len = (axle_b.x * axle_b.x + axle_b.y * axle_b.y).sqrt();
        (a_len > 0.1).then(|| {
            (
                (axle_b.x / a_len, axle_b.y / a_len),
                rot_bw * self.pose_wo.translation.vector,
            )
        })
    }
}

/// The side-wall forces of one wheel: adds them to `f`, updates `state`, returns what it did.
#[allow(clippy::too_many_arguments)]
pub fn side_walls(
    wheel: &WallWheel,
    win: &Window,
    tri: &[u32],
    z_obj: &[f64],
    nodes: &[Node],
    kin: &Kinematics,
    rot_wb: &Rotation3<f64>,
    h: f64,
    dt: f64,
    soil: &Rankine,
    state: &mut WallState,
    f: &mut ObjectForce,
) -> WallStep {
    let mut out = WallStep::default();
    let n = win.len();
    state.next.clear();
    state.next.resize(n, NOT_WALL);
    if let Some((a, hub_b)) = wheel.axle_in_base(rot_wb) {
        let half = 0.5 * wheel.width;
        // strip length per wall node: one node per grid column (or row) the wall crosses
        let strip = h / a.0.abs().max(a.1.abs());
        for q in 0..n {
            if tri[q] != NO_HIT {
                continue;
            }
            let (i, j) = win.node(q);
            let (xb, yb) = (i as f64 * h, j as f64 * h);
            let e = (xb - hub_b.x) * a.0 + (yb - hub_b.y) * a.1;
            if e.abs() < half {
                continue;
            }
            // the rim's foot: the lowest hit 4-neighbour
            let mut foot = f64::INFINITY;
            for (di, dj) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                let (ii, jj) = (i + di, j + dj);
                if win.contains(ii, jj) {
                    let k = win.index(ii, jj);
                    if tri[k] != NO_HIT {
                        foot = foot.min(z_obj[k]);
                    }
                }
            }
            if !foot.is_finite() {
                continue;
            }
            let z_w = nodes[q].surface() - foot;
            if z_w <= 0.0 {
                continue;
            }
            // mobilisation carried over, or taken from the wedge next door
            let u_prev = state.prev(i, j).unwrap_or_else(|| {
                [(1, 0), (-1, 0), (0, 1), (0, -1)]
                    .iter()
                    .filter_map(|&(di, dj)| state.prev(i + di, j + dj))
                    .fold(0.0, f64::max)
            });
            // outward wall normal (toward b) and the point on the side plane
            let side = e.signum();
            let nrm = (side * a.0, side * a.1);
            let (f_len, lever) = soil.per_length(z_w);
            let into = e.abs() - half;
            let p_b = Vector3::new(xb - into * nrm.0, yb - into * nrm.1, foot + lever);
            let x_w = Point3::from(rot_wb * p_b);
            // the face moves into the soil along its own normal, the axle: the rim's spin
            // (about the axle) moves the face in its plane and pushes nothing, also when the
            // axle is tilted (its horizontal projection would pick up ε ω r)
            let face_w = wheel.pose_wo.rotation * Vector3::y() * side;
            let v_n = kin.point_velocity(wheel.body, &x_w).dot(&face_w);
            let u_m = (MOBILISATION_RATIO * z_w).max(MIN_MOBILISATION);
            let u_try = u_prev.min(u_m) + v_n * dt;
            let u = u_try.clamp(0.0, u_m);
            state.next[q] = u;
            let full = f_len * strip;
            if u_try > u_m {
                out.dissipated_j += full * (u_try - u_m);
            }
            let mag = full * u / u_m;
            if mag > 0.0 {
                // normal to the smooth face (Rankine: no wall friction)
                let force = -face_w * mag;
                f.add(kin, &x_w, &force);
                out.loaded_nodes += 1;
                out.force_n += mag;
            }
        }
    }
    state.win = *win;
    std::mem::swap(&mut state.u, &mut state.next);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rankine_coefficient_and_resultant_height() {
        let soil = crate::terrain::catalogue::lookup("lunar-nominal").unwrap();
        let r = Rankine::new(&soil, 1500.0 * 1.62);
        // φ = 35°: K_p = tan² 62.5° = 3.690
        assert!((r.k_p - 3.690_172).abs() < 1e-5, "K_p = {}", r.k_p);
        let (f, lever) = r.per_length(0.01);
        let fg = 0.5 * 2430.0 * 1e-4 * r.k_p;
        let fc = 2.0 * 170.0 * 0.01 * r.k_p.sqrt();
        assert!((f - fg - fc).abs() < 1e-12, "F' = {f}");
        assert!(lever > 0.01 / 3.0 && lever < 0.01 / 2.0, "lever {lever}");
        let cohesionless = Rankine { cohesion: 0.0, ..r };
        assert!((cohesionless.per_length(0.02).1 - 0.02 / 3.0).abs() < 1e-15);
    }
}
