//! Bulldozing (`scm.bulldozing`, with `scm.soil_flow`): the passive earth pressure of the soil
//! a wheel pushes ahead of it, on the wheel's front.
//!
//! The SCM's nodes are Winkler columns: a node's pressure is the Bekker law of the sinkage
//! below its own surface. Soil the flow lays ahead of a wheel (DESIGN.md §6.8) therefore
//! pre-loads nothing: the wheel carries its load at the same sinkage below the raised
//! surface, rides on the hump, and the compaction work per metre, b ∫ σ dz, its towed
//! resistance, stays the same (`scm_flow::a_towed_wheel_bulldozes_…`: +0.1 % on the
//! benchmark wheel). What the columns miss is the soil *ahead* failing in passive shear as
//! the wheel's front pushes it forward: Bekker's bulldozing resistance, which his theory adds
//! to the compaction resistance (Bekker, *Theory of Land Locomotion*, 1956; Wong, *Theory of
//! Ground Vehicles*, §2.4), and which the seeds list among the effects the SCM must show
//! ("bulldozing effects: increasing rolling resistance caused by humps in front").
//!
//! **Where.** The wheel's front is a wall of soil standing above the deepest soil the rim
//! displaces plastically (its foot, z_f: the lowest new plastic surface z_ref − z_p over the
//! object's contact nodes that yielded this step) across the rim's width. Its height is
//! z_w = s̄ − z_f, s̄ the mean committed surface (z_ref − z_p) of the *front nodes*: the
//! nodes not in contact within the rim's width (|e| < b/2 across the wheel) and up to 1.5
//! grid spacings ahead of the contact's leading edge, along the wheel's heading (the axle ×
//! the base normal, in the base plane), on the side the wheel moves toward. On fresh soil
//! z_w is about the wheel's sinkage; a hump ahead makes it taller; the soil's elastic give
//! under the rim is not pushed ahead (a floor that carries a second pass elastically gives
//! no wedge; one it presses further gives that much).
//!
//! **How much.** Rankine's passive force per unit wall length on a smooth vertical wall
//! ([`Rankine::per_length`], as for the side walls), F' = ½ γ z_w² K_p + 2 c z_w √K_p, over
//! the rim's width b: F_b = b F'. It acts against the heading, through the axle: the pressure
//! on the rim's smooth circular front is normal to it, radial, so its resultant passes
//! through the axle and puts no torque on the wheel. (Put at the front's resultant height
//! above the foot instead, as on a vertical wall, it would spin a towed wheel up, and the
//! rim's shear would cancel 98 % of it.) Bekker's formula for a wheel takes log-spiral
//! coefficients for a rough inclined blade, several times Rankine's for φ = 35°; the smooth
//! vertical wall is the lower bound, and the one the side walls use.
//!
//! **When.** As for the side walls, the passive state builds up over a wall displacement
//! u_m = κ z_w ([`MOBILISATION_RATIO`]): the mobilised displacement u ∈ [−u_m, u_m] grows by
//! the hub's velocity along the heading times dt; the force is F_b |u| / u_m (elastic–
//! perfectly plastic), on the front for u > 0 and on the back for u < 0, so a wheel at rest
//! keeps what it had (no chatter) and a reversing wheel pushes soil behind it. The hub's
//! velocity is the wheel's advance: the wedge is pushed by the wheel as a whole, not by its
//! rim's spin, so a slipping wheel bulldozes at its advance. Displacement beyond u_m is
//! plastic: F_b × (excess) is counted as dissipated in the contact's energy books.
//!
//! Only wheel objects bulldoze here, as only they have side walls. Reads: the window's
//! committed soil, the contact nodes, the foot, the wheel's pose and velocity. Writes:
//! the force into the object's force and the mobilisation u.

use nalgebra::{Point3, Rotation3, Vector3};

use super::raster::Window;
use super::side_wall::{MIN_MOBILISATION, MOBILISATION_RATIO, Rankine, WallWheel};
use crate::contact::ObjectForce;
use crate::dynamics::Kinematics;
use crate::terrain::Node;

/// What the bulldozing stage did in a step.
#[derive(Debug, Clone, Copy, Default)]
pub struct BulldozeStep {
    /// Force on the wheel's front (N), ≥ 0.
    pub force_n: f64,
    /// Wall height z_w (m).
    pub height_m: f64,
    /// Plastic work of the wedge (J).
    pub dissipated_j: f64,
}

/// The soil window of one object: its grid window, committed nodes, contact flags and
/// contact nodes (dense index, i, j).
pub struct BulldozeSoil<'a> {
    pub win: &'a Window,
    pub nodes: &'a [Node],
    pub contact: &'a [bool],
    pub cnodes: &'a [(usize, i64, i64)],
    /// The front's foot z_f: the lowest new plastic surface over the contact nodes that
    /// yielded this step (∞: none did).
    pub foot: f64,
}

/// The bulldozing force of one wheel: adds it to `f`, updates the mobilisation `u`, returns
/// what it did.
#[allow(clippy::too_many_arguments)]
pub fn bulldoze(
    wheel: &WallWheel,
    soil_win: &BulldozeSoil,
    kin: &Kinematics,
    rot_wb: &Rotation3<f64>,
    h: f64,
    dt: f64,
    soil: &Rankine,
    u: &mut f64,
    f: &mut ObjectForce,
) -> BulldozeStep {
    let mut out = BulldozeStep::default();
    let Some((a, hub_b)) = wheel.axle_in_base(rot_wb) else {
        return out;
    };
    if soil_win.cnodes.is_empty() {
        return out;
    }
    // heading: axle × base normal, in the base plane
    let fwd = (a.1, -a.0);
    let fwd_w = rot_wb * Vector3::new(fwd.0, fwd.1, 0.0);
    let hub_w = Point3::from(wheel.pose_wo.translation.vector);
    let advance = kin.point_velocity(wheel.body, &hub_w).dot(&fwd_w);
    let u_try = *u + advance * dt;
    let side = if u_try > 0.0 {
        1.0
    } else if u_try < 0.0 {
        -1.0
    } else {
        *u = 0.0;
        return out;
    };
    let along = |i: i64, j: i64| {
        side * ((i as f64 * h - hub_b.x) * fwd.0 + (j as f64 * h - hub_b.y) * fwd.1)
    };
    let across = |i: i64, j: i64| (i as f64 * h - hub_b.x) * a.0 + (j as f64 * h - hub_b.y) * a.1;
    let foot = soil_win.foot;
    if !foot.is_finite() {
        // nothing yields: the rim rests on soil that carries it elastically (a second pass
        // in its own rut) and pushes no wedge
        return out;
    }
    // the contact's leading edge on the side the wheel moves toward
    let edge = soil_win
        .cnodes
        .iter()
        .map(|&(_, i, j)| along(i, j))
        .fold(f64::NEG_INFINITY, f64::max);
    // the front nodes: the first grid line ahead of the edge (1.5 h: one node per column
    // for a heading along the grid, one or two at a slant), within the rim's width
    let half = 0.5 * wheel.width;
    let win = soil_win.win;
    let (mut sum, mut count) = (0.0, 0usize);
    for q in 0..win.len() {
        if soil_win.contact[q] {
            continue;
        }
        let (i, j) = win.node(q);
        let d = along(i, j) - edge;
        if d <= 0.0 || d > 1.5 * h || across(i, j).abs() >= half {
            continue;
        }
        sum += soil_win.nodes[q].surface();
        count += 1;
    }
    if count == 0 {
        return out;
    }
    let z_w = sum / count as f64 - foot;
    if z_w <= 0.0 {
        *u = 0.0;
        return out;
    }
    let u_m = (MOBILISATION_RATIO * z_w).max(MIN_MOBILISATION);
    let full = soil.per_length(z_w).0 * wheel.width;
    // (a front that got lower keeps what it can hold: only the advance beyond it is plastic)
    let u_try = u.clamp(-u_m, u_m) + advance * dt;
    if u_try.abs() > u_m {
        out.dissipated_j = full * (u_try.abs() - u_m);
    }
    *u = u_try.clamp(-u_m, u_m);
    let mag = full * u.abs() / u_m;
    f.add(kin, &hub_w, &(-fwd_w * (side * mag)));
    out.force_n = mag;
    out.height_m = z_w;
    out
}
