//! The whole-rover mobility rigs (DESIGN.md §9): `tether` (drawbar pull of a tethered rover),
//! `slope` (driving up, down or across a slope), `gradeability` (one run: the ground tilted
//! quasi-statically until the rover tips or slides; the climbing limit is a search over
//! `slope` runs, [`gradeability_search`]), `obstacle` (a step or rock in the path) and `steer`
//! (point turn, crab). What each rig commands, the channels it adds to the probes, its phase
//! times and its findings (immobilised, tipped, slid) live here; [`super::Simulation`] calls
//! in at fixed points of its step.
//!
//! Speeds. The rigs prescribe the wheel spin kinematically (a velocity row per drive, the
//! "exact slip control" of DESIGN.md §5) and do not apply the motors' speed limit: the shipped
//! rovers' top speeds (2.9–5 cm/s) would make a run over a wheelbase and a steady window take
//! minutes, and the soil model is rate-independent but for the soil damping of the elastic
//! branch. The tether rig also lifts the torque limit (a test bed holds the slip whatever it
//! costs; torques above the limit are counted and warned about); the other rigs keep it (an
//! operating rover cannot exceed its motors). Steering joints move at their own speed limit.

use nalgebra::{Isometry3, Point3, Rotation3, Vector3};
use serde::Serialize;

use super::rig::{Manoeuvre, RigKind};
use super::sim::Timing;
use super::{Direction, Scene};
use crate::contact::{ContactObject, ObjectForce, ObjectKind};
use crate::design::DriveRole;
use crate::dynamics::{Kinematics, Sv};
use crate::error::Error;
use crate::model::Model;

/// Gain of the steering joints' position hold (1/s): a velocity command k (δ_target − δ).
const STEER_GAIN: f64 = 4.0;

/// A wheel counts as lifted off when its load falls below this fraction of the mean wheel
/// load W / n.
pub const LIFT_OFF_FRACTION: f64 = 0.02;

/// Belly contact: a non-wheel shape carrying more than this fraction of the weight ...
const BELLY_FRACTION: f64 = 0.02;
/// ... for longer than this (s).
const BELLY_TIME: f64 = 0.25;

/// Immobilised by slip: over the last `STALL_SPAN` seconds of driving the rover progressed
/// less than `STALL_PROGRESS` of the wheel surface travel (slip above 0.95, or sliding back).
const STALL_SPAN: f64 = 2.0;
const STALL_PROGRESS: f64 = 0.05;

/// The tilt rig's lift-off criterion: the wheels on the uphill side of the centre of mass
/// carry less than this fraction of the weight ...
const TIP_LOAD_FRACTION: f64 = 1e-3;
/// ... for this long (s); the lift-off angle is the tilt when that began. The uphill wheels
/// lift off before the rover tips: the load moves across the track first (the track is much
/// wider than a wheel), and only then across the downhill wheels' width to their outer edges.
const TIP_HOLD: f64 = 0.1;
/// The tilt run ends when the chassis has turned this far (rad) from its settled attitude
/// relative to the base plane (the rover is falling), or the downhill wheels slid
/// `SLIDE_DISTANCE` (m) along the plane.
const FALL_ANGLE: f64 = 0.17;
const SLIDE_DISTANCE: f64 = 0.05;
/// The tip angle is the tilt at which the chassis began its fall: from then on it turned
/// (relative to the base plane, low-passed over `TIP_RATE_FILTER` s) faster than
/// `TIP_RATE_FACTOR` times the tilt rate, up to `FALL_ANGLE`. Before that the chassis only
/// turns by the elastic give of the contacts, a small fraction of the tilt rate; past the
/// static limit it falls at a rate growing exponentially.
const TIP_RATE_FACTOR: f64 = 2.0;
/// The tilt runs `FAST_TILT_FACTOR` times faster than `rig.tilt_rate` while the static
/// stability margin (rad) is above `FAST_TILT_MARGIN`: 10°, well above the shortfall of the
/// shipped rovers' tip angles below their rigid support polygons' on the shipped ground
/// (3° or less: the ground's elastic give, exomars' rear bogie, which takes no roll moment,
/// and mer's differential, which keeps an uphill wheel loaded up to the tip).
const FAST_TILT_FACTOR: f64 = 5.0;
const FAST_TILT_MARGIN: f64 = 10.0 * std::f64::consts::PI / 180.0;
const TIP_RATE_FILTER: f64 = 0.05;
/// The tilt rig stops at this effective slope (rad) if nothing happened.
const TILT_MAX: f64 = 80.0 * std::f64::consts::PI / 180.0;

/// Something a mobility run found that ends it (or marks it): not a failure of the
/// simulation, a result about the rover.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Finding {
    /// Simulated time (s).
    pub time: f64,
    /// `immobilised`, `tipped`, `slid`.
    pub kind: String,
    /// What happened, in words (`slip → 1 without progress`, `belly contact: chassis#0`).
    pub cause: String,
}

/// What a rig does with one drive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DrivePlan {
    /// Spin at ω r_ref = `factor` × the rig's surface speed once driving starts (a row the rig
    /// pushes itself; `bounded`: within the torque limit).
    Spin {
        factor: f64,
        r_ref: f64,
        bounded: bool,
    },
    /// Hold the joint at `target` (rad) once the steering phase starts (0 before).
    Steer { target: f64 },
    /// Hold the joint still.
    Hold,
}

/// A suspension pivot (a moving joint that is neither a drive nor a steering joint).
#[derive(Debug, Clone)]
pub struct Pivot {
    pub body: usize,
    /// The URDF joint name.
    pub joint: String,
    /// Wheels carried by the pivot (indices into `model.wheels`).
    pub wheels: Vec<usize>,
}

/// The tether: a two-way velocity constraint on a chassis point along the base tangent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tether {
    pub body: usize,
    /// The attachment point in the body frame.
    pub point_b: Point3<f64>,
    /// Its direction (world, unit, in the base plane).
    pub dir_w: Vector3<f64>,
    /// Tether speed (m/s) once ramped.
    pub speed: f64,
    /// Height of the attachment above the base plane at the start (m).
    pub height: f64,
}

/// The state of a mobility rig inside one simulation.
#[derive(Debug, Clone)]
pub struct Mobility {
    pub kind: RigKind,
    /// The commanded travel direction (world, unit, in the base plane) and its left normal.
    pub travel_w: Vector3<f64>,
    pub lateral_w: Vector3<f64>,
    /// The rover's centre of mass at the start (world).
    pub start_w: Point3<f64>,
    pub tether: Option<Tether>,
    /// One plan per drive (same order as `model.drives`).
    pub plan: Vec<DrivePlan>,
    /// The rig's wheel surface speed ω r_ref once ramped (m/s).
    pub surface_speed: f64,
    /// Point turn: the commanded yaw rate (rad/s, positive to the left) and turn centre
    /// (chassis frame).
    pub turn_rate: f64,
    pub turn_centre_c: Point3<f64>,
    /// Crab: the steering angle applied (rad).
    pub crab_angle: f64,
    /// Phase times (s): steering starts at `steer_start`, the wheels start at `spin_start`.
    pub steer_start: f64,
    pub spin_start: f64,
    pub pivots: Vec<Pivot>,
    /// Travel (m) before the steady window may start: the extent of the wheels along the
    /// travel direction plus two patch lengths (DESIGN.md §9).
    pub travel_needed: f64,
    /// Length of the steady window (s), whole grouser pitches.
    pub window_len: f64,
    /// The window starts when the travel is reached (slope, crab): `dynamic_window`.
    pub dynamic_window: bool,
    pub window_started: Option<f64>,
    pub finding: Option<Finding>,
    /// Set when the run should end now.
    pub stop: bool,
    /// Gradeability rig: the effective slope now (rad) and at the start.
    pub tilt: f64,
    pub tilt0: f64,
    /// Wheels uphill of the centre of mass at the start (tilt rig).
    uphill: Vec<bool>,
    tip_since: Option<(f64, f64)>,
    /// Tilt (rad) at which the uphill wheels lifted off (`TIP_LOAD_FRACTION`).
    pub lift_off_angle: Option<f64>,
    /// Tilt (rad) at which the chassis began to fall (`TIP_RATE_FACTOR`).
    pub tip_angle: Option<f64>,
    /// Tilt (rad) at which the chassis had turned 0.5° from its settled attitude.
    pub fall_angle: Option<f64>,
    pub slide_angle: Option<f64>,
    settled_up_b: Option<Vector3<f64>>,
    /// The downhill wheels' hub positions when the tilt began (world).
    tilt_start_hubs: Vec<Point3<f64>>,
    /// The chassis' turn from its settled attitude at the last step (rad), its low-passed
    /// rate (rad/s), and the tilt at which the current fast turning began.
    turned_prev: Option<(f64, f64)>,
    tilt_turn_rate: f64,
    falling_from: Option<f64>,
    /// The tilt rig's last time (s) and static stability margin (rad).
    tilt_time: Option<f64>,
    last_margin: f64,
    /// Obstacle rig: the obstacle's near face (base x) and the time the last wheel passed it.
    pub obstacle_x: Option<f64>,
    pub crossed_at: Option<f64>,
    /// Immobilisation watch: (time, progress) samples and the belly-contact timer.
    samples: Vec<(f64, f64)>,
    next_sample: f64,
    belly_since: Option<f64>,
    /// Steps with each drive's torque above its limit (tether) or saturated (others).
    pub torque_over: Vec<u64>,
    /// Largest |torque| of each drive over the whole run after settling (N·m).
    pub torque_peak_run: Vec<f64>,
    /// Centre of mass and yaw at the window start and end (for drift and turn metrics).
    pub window_com: [Option<Point3<f64>>; 2],
    // scratch (per body)
    a: Vec<Sv>,
    f: Vec<Sv>,
    /// Values of the mobility channels this step (order of [`Mobility::channel_names`]).
    pub values: Vec<f64>,
    /// The steps' drive targets (rad/s) for the rig-prescribed spins.
    pub spin_target: Vec<Option<f64>>,
}

/// Everything the mobility probes read in one step.
pub struct ProbeInputs<'s> {
    pub model: &'s Model,
    pub kin: &'s Kinematics,
    pub objects: &'s [ContactObject],
    pub forces: &'s [ObjectForce],
    pub wheel_object: &'s [usize],
    pub qdd: &'s nalgebra::DVector<f64>,
    pub f_ext: &'s [Sv],
    pub gravity_w: Vector3<f64>,
    pub base_normal: Vector3<f64>,
    pub rot_wb: Rotation3<f64>,
    pub drive_torques: &'s [f64],
    pub grid: Option<&'s crate::terrain::SoilGrid>,
    pub scm: Option<&'s crate::contact::scm::ScmContact>,
    /// The tether force on the rover along the tether (N), if any.
    pub tether_force: Option<f64>,
    pub time: f64,
    pub dt: f64,
    pub weight: f64,
}

impl Mobility {
    /// Set up the rig for a model standing in its initial pose (`poses`, world).
    pub fn new(
        model: &Model,
        scene: &Scene,
        poses: &[Isometry3<f64>],
        rot_wb: &Rotation3<f64>,
        warnings: &mut Vec<String>,
    ) -> Result<Mobility, Error> {
        let rig = &scene.rig;
        let kind = rig.kind;
        let n_base = rot_wb * Vector3::z();
        let heading = match rig.direction {
            Direction::Up => 0.0,
            Direction::Down => std::f64::consts::PI,
            Direction::Cross => std::f64::consts::FRAC_PI_2,
        };
        let heading_w = rot_wb * Vector3::new(heading.cos(), heading.sin(), 0.0);
        let com = model.centre_of_mass(poses);
        let chassis_pose = poses[model.chassis.body] * model.chassis.pose_bl;
        let wheel_of_steer = steering_of_wheels(model);
        let driven: Vec<usize> = model
            .drives
            .iter()
            .filter(|d| d.role == DriveRole::Drive)
            .filter_map(|d| model.wheels.iter().position(|w| w.dof == d.dof))
            .collect();
        if driven.is_empty() {
            return Err(Error::Invalid(format!(
                "the {} rig needs driven wheels; design {} has none",
                kind.name(),
                model.name
            )));
        }
        // hubs in the chassis frame
        let hub_c: Vec<Point3<f64>> = model
            .wheels
            .iter()
            .map(|w| chassis_pose.inverse() * (poses[w.body] * w.pose_bw * Point3::origin()))
            .collect();

        // steering and spin plan
        let mut plan = vec![DrivePlan::Hold; model.drives.len()];
        let mut crab_angle = 0.0;
        let mut turn_rate = 0.0;
        let mut turn_centre_c = Point3::origin();
        let speed = match kind {
            RigKind::Tether => rig.tether_speeds().0,
            _ => rig.speed,
        };
        let mut travel_c = Vector3::x();
        let spin_factor = |model: &Model, w: usize, f: f64, bounded: bool| DrivePlan::Spin {
            factor: f,
            r_ref: model.wheels[w].params.r_ref,
            bounded,
        };
        let drive_of_wheel = |w: usize| {
            model
                .drives
                .iter()
                .position(|d| d.role == DriveRole::Drive && d.dof == model.wheels[w].dof)
        };
        match (kind, rig.manoeuvre) {
            (RigKind::Steer, Manoeuvre::PointTurn) => {
                // turn centre: on the axle line of the unsteered driven wheels if there are
                // any (they cannot point anywhere else), else the centroid of the hubs
                let unsteered: Vec<usize> = driven
                    .iter()
                    .copied()
                    .filter(|&w| wheel_of_steer[w].is_none())
                    .collect();
                let steered_any = driven.iter().any(|&w| wheel_of_steer[w].is_some());
                let cy = hub_c.iter().map(|p| p.y).sum::<f64>() / hub_c.len() as f64;
                let cx = if steered_any && !unsteered.is_empty() {
                    let xs: Vec<f64> = unsteered.iter().map(|&w| hub_c[w].x).collect();
                    let x0 = xs[0];
                    if xs.iter().any(|x| (x - x0).abs() > 0.01) {
                        return Err(Error::Invalid(format!(
                            "design {}: its unsteered wheels do not share one axle line, so it \
                             has no point-turn centre",
                            model.name
                        )));
                    }
                    x0
                } else {
                    hub_c.iter().map(|p| p.x).sum::<f64>() / hub_c.len() as f64
                };
                turn_centre_c = Point3::new(cx, cy, 0.0);
                let mut r_max: f64 = 0.0;
                let mut angle = vec![0.0; model.wheels.len()];
                for &w in &driven {
                    let r = hub_c[w] - turn_centre_c;
                    let r = Vector3::new(r.x, r.y, 0.0);
                    if let Some(sk) = wheel_of_steer[w] {
                        // heading ⟂ r, wrapped into (−π/2, π/2]
                        let mut d = r.y.atan2(r.x) + std::f64::consts::FRAC_PI_2;
                        while d > std::f64::consts::FRAC_PI_2 + 1e-9 {
                            d -= std::f64::consts::PI;
                        }
                        while d <= -std::f64::consts::FRAC_PI_2 + 1e-9 {
                            d += std::f64::consts::PI;
                        }
                        let d = clamp_to_limits(model, sk, d, warnings);
                        angle[w] = d;
                        plan[sk] = DrivePlan::Steer { target: d };
                    }
                    r_max = r_max.max(r.norm());
                }
                // yaw rate so that the fastest wheel runs at the rig speed; each wheel's
                // surface speed is the yaw rate times its heading · (ẑ × r)
                turn_rate = if r_max > 0.0 { speed / r_max } else { 0.0 };
                for &w in &driven {
                    let r = hub_c[w] - turn_centre_c;
                    let tangential = Vector3::new(-r.y, r.x, 0.0);
                    let h = Vector3::new(angle[w].cos(), angle[w].sin(), 0.0);
                    if let Some(k) = drive_of_wheel(w) {
                        let f = h.dot(&tangential) * turn_rate / speed.max(1e-12);
                        plan[k] = spin_factor(model, w, f, true);
                    }
                }
            }
            (RigKind::Steer, Manoeuvre::Crab) => {
                if let Some(&w) = driven.iter().find(|&&w| wheel_of_steer[w].is_none()) {
                    return Err(Error::Invalid(format!(
                        "a crab drive needs every driven wheel steered; {} of design {} is not",
                        model.wheels[w].name, model.name
                    )));
                }
                let mut applied = rig.steer_angle;
                for &w in &driven {
                    let sk = wheel_of_steer[w].expect("checked");
                    let d = clamp_to_limits(model, sk, rig.steer_angle, warnings);
                    applied = if d.abs() < applied.abs() { d } else { applied };
                }
                crab_angle = applied;
                for &w in &driven {
                    let sk = wheel_of_steer[w].expect("checked");
                    plan[sk] = DrivePlan::Steer { target: applied };
                    if let Some(k) = drive_of_wheel(w) {
                        plan[k] = spin_factor(model, w, 1.0, true);
                    }
                }
                travel_c = Vector3::new(applied.cos(), applied.sin(), 0.0);
            }
            _ => {
                for &w in &driven {
                    if let Some(k) = drive_of_wheel(w) {
                        plan[k] = spin_factor(model, w, 1.0, kind != RigKind::Tether);
                    }
                }
            }
        }
        if kind == RigKind::Gradeability {
            // parked while the ground tilts
            plan.fill(DrivePlan::Hold);
        }
        let travel_w = {
            let t = chassis_pose.rotation * travel_c;
            let t = t - n_base * t.dot(&n_base);
            if t.norm() > 1e-9 {
                t.normalize()
            } else {
                heading_w
            }
        };
        let lateral_w = n_base.cross(&travel_w);

        // travel before the window: the wheels' extent along the travel direction + 2 patches
        let along: Vec<f64> = model
            .wheels
            .iter()
            .map(|w| {
                (poses[w.body] * w.pose_bw * Point3::origin())
                    .coords
                    .dot(&travel_w)
            })
            .collect();
        let extent = along.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - along.iter().copied().fold(f64::INFINITY, f64::min);
        let patch = patch_length(model, scene);
        let travel_needed = extent.max(0.0) + 2.0 * patch;

        // the steady window: at least `rig.steady`, whole grouser pitches of the first wheel
        let window_len = {
            let w = &model.wheels[driven[0]];
            let omega = (speed / w.params.r_ref).abs();
            match w.params.grousers {
                Some(g) if g.count > 0 && omega > 1e-9 && kind != RigKind::Gradeability => {
                    let pitch = std::f64::consts::TAU / (g.count as f64 * omega);
                    (rig.steady / pitch).ceil().max(1.0) * pitch
                }
                _ => rig.steady,
            }
        };

        let tether = (kind == RigKind::Tether).then(|| {
            // the rover's centre of mass, at the stated height above the base plane
            let h_com = com.coords.dot(&n_base);
            let height = rig.tether_height.unwrap_or(h_com);
            let p_w = com + n_base * (height - h_com);
            let body = model.chassis.body;
            Tether {
                body,
                point_b: poses[body].inverse() * p_w,
                dir_w: travel_w,
                speed: rig.tether_speeds().1,
                height,
            }
        });

        let settle = rig.settle.unwrap_or(1.0);
        let steer_time = if kind == RigKind::Steer {
            model
                .drives
                .iter()
                .zip(&plan)
                .filter_map(|(d, p)| match p {
                    DrivePlan::Steer { target } => Some(target.abs() / d.speed_limit.max(1e-6)),
                    _ => None,
                })
                .fold(0.0, f64::max)
        } else {
            0.0
        };
        let spin_start = if steer_time > 0.0 {
            settle + steer_time + 1.0
        } else {
            settle
        };
        // wheels uphill of the centre of mass (tilt rig): base x above the centre's
        let rot_bw = rot_wb.inverse();
        let com_b = rot_bw * com;
        let uphill = model
            .wheels
            .iter()
            .map(|w| (rot_bw * (poses[w.body] * w.pose_bw * Point3::origin())).x > com_b.x)
            .collect();
        let obstacle_x = if kind == RigKind::Obstacle {
            let x_front = model
                .wheels
                .iter()
                .map(|w| (rot_bw * (poses[w.body] * w.pose_bw * Point3::origin())).x)
                .fold(f64::NEG_INFINITY, f64::max);
            let x = super::rocks::first_obstacle_ahead(&scene.rocks, x_front);
            if x.is_none() {
                warnings.push(
                    "obstacle rig: no step or rock lies ahead of the front wheels \
                     (terrain.rocks); the run only drives"
                        .into(),
                );
            }
            x
        } else {
            None
        };
        let nb = model.bodies.len();
        let pivots = suspension_pivots(model);
        let nd = model.drives.len();
        let mut m = Mobility {
            kind,
            travel_w,
            lateral_w,
            start_w: com,
            tether,
            plan,
            surface_speed: speed,
            turn_rate,
            turn_centre_c,
            crab_angle,
            steer_start: settle,
            spin_start,
            pivots,
            travel_needed,
            window_len,
            dynamic_window: matches!(kind, RigKind::Slope)
                || (kind == RigKind::Steer && rig.manoeuvre == Manoeuvre::Crab),
            window_started: None,
            finding: None,
            stop: false,
            tilt: scene.terrain.slope,
            tilt0: scene.terrain.slope,
            uphill,
            tip_since: None,
            lift_off_angle: None,
            tip_angle: None,
            fall_angle: None,
            slide_angle: None,
            settled_up_b: None,
            tilt_start_hubs: Vec::with_capacity(model.wheels.len()),
            turned_prev: None,
            tilt_turn_rate: 0.0,
            falling_from: None,
            tilt_time: None,
            last_margin: 0.0,
            obstacle_x,
            crossed_at: None,
            samples: Vec::with_capacity(64),
            next_sample: 0.0,
            belly_since: None,
            torque_over: vec![0; nd],
            torque_peak_run: vec![0.0; nd],
            window_com: [None, None],
            a: vec![Sv::ZERO; nb],
            f: vec![Sv::ZERO; nb],
            values: Vec::new(),
            spin_target: vec![None; nd],
        };
        m.values = vec![0.0; m.channel_names(model).len()];
        if kind == RigKind::Tether && scene.terrain.slope != 0.0 {
            warnings.push(
                "tether rig on a slope: the drawbar pull includes the weight component along \
                 the slope"
                    .into(),
            );
        }
        Ok(m)
    }

    /// The phase times of the rig (settle, ramp, window, duration); a dynamic window is
    /// placed at its latest start and moved when the travel is reached.
    pub fn timing(&self, scene: &Scene) -> Timing {
        let rig = &scene.rig;
        let settle = rig.settle.unwrap_or(1.0);
        let ramp = rig.ramp.unwrap_or(1.0);
        let drive_start = self.spin_start;
        let (window, duration) = match self.kind {
            RigKind::Tether => {
                let v = self.tether.map_or(0.0, |t| t.speed).abs();
                // the half-cosine ramp travels v·ramp/2
                let lead = if v > 1e-9 {
                    ((self.travel_needed - 0.5 * v * ramp) / v).max(0.0)
                } else {
                    1.0
                };
                let t0 = drive_start + ramp + lead;
                ([t0, t0 + self.window_len], t0 + self.window_len)
            }
            RigKind::Gradeability => {
                let end = settle + (TILT_MAX - self.tilt0).max(0.0) / rig.tilt_rate;
                ([settle, end], end)
            }
            RigKind::Obstacle => {
                // far enough for the rearmost wheel to pass the obstacle at slip 0.5
                let v = self.surface_speed.abs().max(1e-3);
                let d = self.travel_needed + self.obstacle_x.map_or(0.0, |x| x.max(0.0));
                let end = drive_start + ramp + 2.0 * d / v;
                ([drive_start + ramp, end], end)
            }
            RigKind::Steer if !self.dynamic_window => {
                let t0 = drive_start + ramp + 1.0;
                ([t0, t0 + self.window_len], t0 + self.window_len)
            }
            _ => {
                // the latest start: the travel done at the threshold slip
                let v = (1.0 - rig.slip_threshold) * self.surface_speed.abs();
                let lead = if v > 1e-9 {
                    self.travel_needed / v
                } else {
                    1.0
                };
                let t0 = drive_start + ramp + lead;
                ([t0, t0 + self.window_len], t0 + self.window_len)
            }
        };
        let duration = scene.duration.unwrap_or(duration);
        let window = scene
            .window
            .unwrap_or([window[0].min(duration), window[1].min(duration)]);
        Timing {
            settle,
            ramp,
            duration,
            window,
        }
    }

    /// Names of the channels the rig adds.
    pub fn channel_names(&self, model: &Model) -> Vec<String> {
        let mut v: Vec<String> = [
            "progress_m",
            "progress_speed_ms",
            "lateral_drift_m",
            "yaw_rate_rad_s",
            "contact_traction_n",
            "belly_force_n",
            "stability_margin_deg",
            "chassis_load_n",
            "chassis_load_factor",
            "tilt_deg",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        for w in &model.wheels {
            for c in [
                "resisting_torque_nm",
                "inertia_torque_nm",
                "rut_depth_m",
                "rut_met_m",
                "lifted",
                "contact_area_m2",
            ] {
                v.push(format!("{c}.{}", w.name));
            }
        }
        for p in &self.pivots {
            for c in ["pivot_force_n", "pivot_moment_nm", "bogie_load_n"] {
                v.push(format!("{c}.{}", p.joint));
            }
        }
        v
    }

    /// The spin target (rad/s) of each rig-driven drive at time t (None: the drive takes the
    /// command in `commands`), and the commands of the others.
    #[allow(clippy::too_many_arguments)]
    pub fn commands(
        &mut self,
        model: &Model,
        scene: &Scene,
        timing: &Timing,
        q: &[f64],
        t: f64,
        dt: f64,
        commands: &mut [crate::dynamics::drives::DriveCommand],
    ) {
        use crate::dynamics::drives::DriveCommand;
        let f = super::rig::ramp(t + dt, self.spin_start, timing.ramp);
        for (k, d) in model.drives.iter().enumerate() {
            self.spin_target[k] = None;
            commands[k] = match self.plan[k] {
                DrivePlan::Spin { factor, r_ref, .. } => {
                    if t < self.spin_start {
                        if self.kind == RigKind::Tether {
                            // settling on free wheels: the loads of the torque-free statics
                            DriveCommand::Free
                        } else {
                            DriveCommand::Velocity(0.0)
                        }
                    } else {
                        self.spin_target[k] = Some(f * factor * self.surface_speed / r_ref);
                        DriveCommand::Free
                    }
                }
                DrivePlan::Steer { target } => {
                    let goal = if t >= self.steer_start { target } else { 0.0 };
                    let limit = 0.999 * d.speed_limit;
                    DriveCommand::Velocity((STEER_GAIN * (goal - q[d.dof])).clamp(-limit, limit))
                }
                DrivePlan::Hold => DriveCommand::Velocity(0.0),
            };
        }
        let _ = scene;
    }

    /// The gravity vector (world) at time t: fixed, except on the tilt rig, where it turns
    /// about the base y axis so that the effective slope rises from the scene's slope after
    /// settling (equivalent, for a rigid plane, to tilting the plane): at `rig.tilt_rate`,
    /// and `FAST_TILT_FACTOR` times faster while the static stability margin is above
    /// `FAST_TILT_MARGIN` (far from tipping; the tilt only moves load between the wheels).
    pub fn gravity(&mut self, scene: &Scene, timing: &Timing, t: f64) -> Vector3<f64> {
        let g = Vector3::new(0.0, 0.0, -scene.gravity);
        if self.kind != RigKind::Gradeability {
            return g;
        }
        let t0 = self.tilt_time.unwrap_or(timing.settle).max(timing.settle);
        if t > t0 {
            let fast = self.last_margin > FAST_TILT_MARGIN;
            let rate = scene.rig.tilt_rate * if fast { FAST_TILT_FACTOR } else { 1.0 };
            self.tilt += rate * (t - t0);
        }
        self.tilt_time = Some(t);
        Rotation3::from_axis_angle(&Vector3::y_axis(), self.tilt - self.tilt0) * g
    }

    /// Record one step: fill `values`, watch for findings and move a dynamic window. Returns
    /// the new window if it moved.
    pub fn probe(&mut self, p: &ProbeInputs, timing: &Timing, scene: &Scene) -> Option<[f64; 2]> {
        let model = p.model;
        let kin = p.kin;
        let n = p.base_normal;
        let com = model.centre_of_mass(&kin.pose_wb);
        let rel = com - self.start_w;
        let progress = rel.dot(&self.travel_w);
        let lateral = rel.dot(&self.lateral_w);
        let chassis_body = model.chassis.body;
        let v_com = {
            // mass-weighted body velocities at their centres
            let mut m = 0.0;
            let mut v = Vector3::zeros();
            for (b, body) in model.bodies.iter().enumerate() {
                let c = kin.pose_wb[b] * Point3::from(body.inertial.com);
                v += kin.point_velocity(b, &c) * body.inertial.mass;
                m += body.inertial.mass;
            }
            v / m.max(1e-300)
        };
        let yaw_rate = kin.angular_velocity(chassis_body).dot(&n);
        let traction: f64 = p.forces.iter().map(|f| f.force_w.dot(&self.travel_w)).sum();
        let mut belly = 0.0;
        let mut belly_name = "";
        for (k, o) in p.objects.iter().enumerate() {
            if matches!(o.kind, ObjectKind::Shape(_)) && p.forces[k].normal_force > belly {
                belly = p.forces[k].normal_force;
                belly_name = &o.name;
            }
        }
        let margin = stability_margin(model, kin, p, &com);
        self.last_margin = margin;

        // forces transmitted across every joint, with the step's accelerations
        transmitted_forces(
            model,
            kin,
            p.qdd,
            &p.gravity_w,
            p.f_ext,
            self.tether.zip(p.tether_force).map(|(t, lambda)| {
                let x = kin.pose_wb[t.body] * t.point_b;
                (t.body, kin.force_at(t.dir_w * lambda, &x))
            }),
            &mut self.a,
            &mut self.f,
        );
        let mut chassis_force = Vector3::zeros();
        for (i, b) in model.bodies.iter().enumerate() {
            if b.parent == Some(chassis_body) {
                chassis_force -= self.f[i].lin;
            }
        }
        let load_factor = {
            let a0 = self.a[chassis_body];
            let c =
                kin.pose_wb[chassis_body] * Point3::from(model.bodies[chassis_body].inertial.com);
            let r = c.coords - kin.origin;
            let w = kin.angular_velocity(chassis_body);
            let acc = a0.lin + a0.ang.cross(&r) + w.cross(&kin.point_velocity(chassis_body, &c));
            acc.norm() / p.gravity_w.norm().max(1e-12)
        };

        let mut vals = std::mem::take(&mut self.values);
        let mut i = 0;
        let mut put = |x: f64| {
            vals[i] = x;
            i += 1;
        };
        put(progress);
        put(v_com.dot(&self.travel_w));
        put(lateral);
        put(yaw_rate);
        put(traction);
        put(belly);
        put(margin.to_degrees());
        put(chassis_force.norm());
        put(load_factor);
        put(self.tilt.to_degrees());
        let w_mean = p.weight / model.wheels.len().max(1) as f64;
        for (w, wheel) in model.wheels.iter().enumerate() {
            let pose = kin.pose_wb[wheel.body] * wheel.pose_bw;
            let hub = Point3::from(pose.translation.vector);
            let axle = pose.rotation * Vector3::y();
            let f = &p.forces[p.wheel_object[w]];
            put(-f.moment_about(&hub).dot(&axle));
            let b = wheel.body;
            let iv = kin.inertia[b].mul(&kin.v[b]);
            let rate = kin.inertia[b].mul(&self.a[b]) + kin.v[b].cross_force(&iv);
            put(kin.s[b].dot(&rate));
            let (behind, ahead) = match p.grid {
                Some(grid) => rut_depths(grid, p, w, &pose),
                None => (0.0, 0.0),
            };
            put(behind);
            put(ahead);
            put(if f.normal_force < LIFT_OFF_FRACTION * w_mean {
                1.0
            } else {
                0.0
            });
            put(f.area);
        }
        for pv in &self.pivots {
            let b = &model.bodies[pv.body];
            let parent = b.parent.expect("a pivot has a parent");
            let p_j = (kin.pose_wb[parent] * b.pose_pj).translation.vector - kin.origin;
            let fv = self.f[pv.body];
            put(fv.lin.norm());
            put((fv.ang - p_j.cross(&fv.lin)).norm());
            put(pv
                .wheels
                .iter()
                .map(|&w| p.forces[p.wheel_object[w]].normal_force)
                .sum());
        }
        self.values = vals;

        let t = p.time;
        for (k, tq) in p.drive_torques.iter().enumerate() {
            if t >= self.steer_start {
                self.torque_peak_run[k] = self.torque_peak_run[k].max(tq.abs());
            }
            if let DrivePlan::Spin { .. } = self.plan[k]
                && self.spin_target[k].is_some()
                && tq.abs() > model.drives[k].torque_limit * (1.0 - 1e-9)
            {
                self.torque_over[k] += 1;
            }
        }

        // findings
        let stop_on = scene.rig.stop_when_immobilised;
        if self.finding.is_none() {
            // belly contact
            if belly > BELLY_FRACTION * p.weight {
                let since = *self.belly_since.get_or_insert(t);
                if t - since >= BELLY_TIME {
                    self.finding = Some(Finding {
                        time: t,
                        kind: "immobilised".into(),
                        cause: format!("belly contact: {belly_name} carries {belly:.1} N"),
                    });
                    self.stop |= stop_on;
                }
            } else {
                self.belly_since = None;
            }
        }
        let driving_translation = matches!(self.kind, RigKind::Slope | RigKind::Obstacle)
            || (self.kind == RigKind::Steer && self.dynamic_window);
        if driving_translation && t >= self.spin_start + timing.ramp && t >= self.next_sample {
            self.next_sample = t + 0.25;
            if self.samples.len() == self.samples.capacity() {
                self.samples.remove(0);
            }
            self.samples.push((t, progress));
            if self.finding.is_none()
                && let Some(&(t_old, x_old)) = self
                    .samples
                    .iter()
                    .find(|(ts, _)| t - ts <= STALL_SPAN + 1e-9)
                && t - t_old >= STALL_SPAN - 0.26
            {
                let wheel_travel = self.surface_speed.abs() * (t - t_old);
                if progress - x_old < STALL_PROGRESS * wheel_travel {
                    self.finding = Some(Finding {
                        time: t,
                        kind: "immobilised".into(),
                        cause: format!(
                            "slip → 1 without progress: {:.3} m in {:.2} s against {:.3} m of \
                             wheel travel",
                            progress - x_old,
                            t - t_old,
                            wheel_travel
                        ),
                    });
                    self.stop |= stop_on;
                }
            }
        }
        if self.kind == RigKind::Gradeability {
            self.watch_tilt(p, timing, scene);
        }
        if self.kind == RigKind::Obstacle
            && self.crossed_at.is_none()
            && let Some(x) = self.obstacle_x
        {
            // crossed: every hub past the near face by a wheel radius
            let rot_bw = p.rot_wb.inverse();
            let all = model.wheels.iter().all(|w| {
                let hub = kin.pose_wb[w.body] * w.pose_bw * Point3::origin();
                (rot_bw * hub).x > x + w.params.r_ref
            });
            if all {
                self.crossed_at = Some(t);
            }
        }
        if self.kind == RigKind::Obstacle
            && let Some(tc) = self.crossed_at
            && t > tc + 1.0
        {
            self.stop = true;
        }

        // the dynamic window: from the time the travel is reached
        let mut moved = None;
        if self.dynamic_window
            && self.window_started.is_none()
            && t >= self.spin_start
            && progress >= self.travel_needed
            && scene.window.is_none()
            && t < timing.window[0]
        {
            self.window_started = Some(t);
            moved = Some([t, t + self.window_len]);
        }
        let window = moved.unwrap_or(timing.window);
        if self.window_com[0].is_none() && t >= window[0] {
            self.window_com[0] = Some(com);
        }
        if t <= window[1] + 1e-12 && t >= window[0] {
            self.window_com[1] = Some(com);
        }
        moved
    }

    fn watch_tilt(&mut self, p: &ProbeInputs, timing: &Timing, scene: &Scene) {
        let t = p.time;
        let model = p.model;
        let chassis = p.kin.pose_wb[model.chassis.body] * model.chassis.pose_bl;
        let rot_bw = p.rot_wb.inverse();
        let up_b = rot_bw * (chassis.rotation * Vector3::z());
        let downhill_hubs = model
            .wheels
            .iter()
            .enumerate()
            .filter(|(w, _)| !self.uphill[*w])
            .map(|(_, w)| p.kin.pose_wb[w.body] * w.pose_bw * Point3::origin());
        if t < timing.settle {
            self.settled_up_b = Some(up_b);
            self.tilt_start_hubs.clear();
            self.tilt_start_hubs.extend(downhill_hubs);
            return;
        }
        let settled = *self.settled_up_b.get_or_insert(up_b);
        let uphill_load: f64 = model
            .wheels
            .iter()
            .enumerate()
            .filter(|(w, _)| self.uphill[*w])
            .map(|(w, _)| p.forces[p.wheel_object[w]].normal_force)
            .sum();
        if self.lift_off_angle.is_none() {
            if uphill_load < TIP_LOAD_FRACTION * p.weight {
                let (since, angle) = *self.tip_since.get_or_insert((t, self.tilt));
                if t - since >= TIP_HOLD {
                    self.lift_off_angle = Some(angle);
                }
            } else {
                self.tip_since = None;
            }
        }
        let turned = settled.angle(&up_b);
        if let Some((t_prev, turned_prev)) = self.turned_prev
            && t > t_prev
        {
            let rate = (turned - turned_prev) / (t - t_prev);
            let k = ((t - t_prev) / TIP_RATE_FILTER).min(1.0);
            self.tilt_turn_rate += k * (rate - self.tilt_turn_rate);
        }
        self.turned_prev = Some((t, turned));
        if self.tilt_turn_rate > TIP_RATE_FACTOR * scene.rig.tilt_rate.abs() {
            self.falling_from.get_or_insert(self.tilt);
        } else {
            self.falling_from = None;
        }
        if self.fall_angle.is_none() && turned > 0.5f64.to_radians() {
            self.fall_angle = Some(self.tilt);
        }
        // sliding: the downhill wheels move along the plane (tipping about their outer edges
        // moves their hubs by r_ref times the turn, a couple of centimetres at FALL_ANGLE)
        let slid = {
            let n = p.base_normal;
            let (mut sum, mut k) = (0.0, 0usize);
            for (hub, start) in downhill_hubs.zip(&self.tilt_start_hubs) {
                let d = hub - start;
                sum += (d - n * d.dot(&n)).norm();
                k += 1;
            }
            if k > 0 { sum / k as f64 } else { 0.0 }
        };
        if turned > FALL_ANGLE && self.finding.is_none() {
            self.tip_angle = Some(self.falling_from.unwrap_or(self.tilt));
            self.finding = Some(Finding {
                time: t,
                kind: "tipped".into(),
                cause: format!(
                    "tipped over: began to fall at an effective slope of {:.2}° (uphill wheels \
                     lifted off at {}), down at {:.2}°",
                    self.tip_angle.unwrap_or(self.tilt).to_degrees(),
                    self.lift_off_angle
                        .map_or("—".to_string(), |a| format!("{:.2}°", a.to_degrees())),
                    self.tilt.to_degrees()
                ),
            });
            self.stop = true;
        } else if slid > SLIDE_DISTANCE && self.finding.is_none() {
            self.slide_angle = Some(self.tilt);
            self.finding = Some(Finding {
                time: t,
                kind: "slid".into(),
                cause: format!(
                    "the downhill wheels slid {:.3} m down an effective slope of {:.2}° before \
                     tipping",
                    slid,
                    self.tilt.to_degrees()
                ),
            });
            self.stop = true;
        }
    }
}

impl Mobility {
    /// The rig's metrics from the window statistics (DESIGN.md §9 names), added to `metrics`.
    #[allow(clippy::too_many_arguments)]
    pub fn metrics(
        &self,
        model: &Model,
        scene: &Scene,
        stats: &std::collections::BTreeMap<String, super::probes::Stat>,
        timing: &Timing,
        time: f64,
        dt: f64,
        weight: f64,
        metrics: &mut std::collections::BTreeMap<String, f64>,
        warnings: &mut Vec<String>,
    ) {
        let mean = |k: &str| stats.get(k).map_or(0.0, |s| s.mean);
        let reached = time + 0.5 * dt >= timing.window[1];
        metrics.insert("window_reached".into(), reached as u8 as f64);
        metrics.insert("simulated_s".into(), time);
        // rover slip: the mean surface speed of the driven wheels against the progress speed
        let driven: Vec<&crate::model::ModelWheel> = model
            .drives
            .iter()
            .zip(&self.plan)
            .filter(|(_, p)| matches!(p, DrivePlan::Spin { .. }))
            .filter_map(|(d, _)| model.wheels.iter().find(|w| w.dof == d.dof))
            .collect();
        if !driven.is_empty() && self.kind != RigKind::Gradeability {
            let wr = driven
                .iter()
                .map(|w| mean(&format!("wheel_speed_ms.{}", w.name)))
                .sum::<f64>()
                / driven.len() as f64;
            let v = mean("progress_speed_ms");
            let (s, _) = super::sim::slip_of(wr, v);
            let immobilised = self
                .finding
                .as_ref()
                .is_some_and(|f| f.kind == "immobilised" && f.cause.starts_with("slip"));
            metrics.insert("slip".into(), if immobilised { 1.0 } else { s });
        }
        let immobilised = self
            .finding
            .as_ref()
            .is_some_and(|f| f.kind == "immobilised");
        metrics.insert("immobilised".into(), immobilised as u8 as f64);
        if let Some(f) = &self.finding {
            metrics.insert(format!("{}_at_s", f.kind), f.time);
        }
        // per wheel: lift-off share of the window, the sinkage added in the rut met
        let mut lifted = 0;
        for w in &model.wheels {
            let share = mean(&format!("lifted.{}", w.name));
            metrics.insert(format!("lift_off.{}", w.name), share);
            if share > 0.5 {
                lifted += 1;
            }
            // compaction resistance per unit wheel load (a rolling-resistance coefficient):
            // the like-for-like comparison of wheels that carry different loads
            let load = mean(&format!("wheel_load_n.{}", w.name));
            if let Some(r) = metrics.get(&format!("compaction_resistance_n.{}", w.name))
                && load > 1e-9
            {
                let c = r / load;
                metrics.insert(format!("compaction_resistance_coefficient.{}", w.name), c);
            }
            if scene.soil().is_some() {
                metrics.insert(
                    format!("additional_sinkage_m.{}", w.name),
                    mean(&format!("sinkage_m.{}", w.name)) - mean(&format!("rut_met_m.{}", w.name)),
                );
            }
        }
        metrics.insert("lifted_wheels".into(), lifted as f64);
        if let Some(s) = stats.get("stability_margin_deg") {
            metrics.insert("stability_margin_min_deg".into(), s.min);
        }
        // drives: whole-run peaks, torque limit
        let steps = (time / dt).max(1.0);
        for (k, d) in model.drives.iter().enumerate() {
            metrics.insert(
                format!("torque_peak_run_nm.{}", d.name),
                self.torque_peak_run[k],
            );
            let over = self.torque_over[k] as f64 / steps;
            if self.torque_over[k] > 0 {
                metrics.insert(format!("torque_over_limit.{}", d.name), over);
                let what = if self.kind == RigKind::Tether {
                    "above its torque limit (the tether rig holds the slip regardless)"
                } else {
                    "at its torque limit (the wheel could not hold its speed)"
                };
                warnings.push(format!(
                    "{} was {what} for {:.1} % of the run ({:.1} N·m)",
                    d.name,
                    100.0 * over,
                    d.torque_limit
                ));
            }
        }
        match self.kind {
            RigKind::Tether => {
                // traction efficiency: drawbar power over the drive power
                let dp = mean("drawbar_pull_n");
                let v = self.tether.map_or(0.0, |t| t.speed);
                let p_in: f64 = model
                    .drives
                    .iter()
                    .filter(|d| d.role == DriveRole::Drive)
                    .map(|d| mean(&format!("drive_power_w.{}", d.name)))
                    .sum();
                metrics.insert("drive_power_w".into(), p_in);
                metrics.insert("drawbar_power_w".into(), dp * v);
                if p_in.abs() > 1e-9 {
                    metrics.insert("traction_efficiency".into(), dp * v / p_in);
                }
                metrics.insert("tether_speed_ms".into(), v);
                metrics.insert(
                    "tether_height_m".into(),
                    self.tether.map_or(0.0, |t| t.height),
                );
                metrics.insert("wheel_surface_speed_ms".into(), self.surface_speed);
                metrics.insert("rig_slip".into(), scene.rig.slip);
                // each driven wheel's own slip about its mean in the window: a quasi-static
                // test holds it near the rig's slip; a rover that vibrates on its wheels
                // (exomars' flexible rims: a 3.5 Hz yaw and a 6.5 Hz pitch mode) spreads it,
                // and on a concave DP-slip curve the spread lowers the mean pull
                let spread = driven
                    .iter()
                    .filter_map(|w| {
                        let st = stats.get(&format!("slip.{}", w.name))?;
                        let sd = (st.rms * st.rms - st.mean * st.mean).max(0.0).sqrt();
                        metrics.insert(format!("slip_sd.{}", w.name), sd);
                        Some((sd, w.name.as_str()))
                    })
                    .fold((0.0, ""), |a, b| if b.0 > a.0 { b } else { a });
                metrics.insert("slip_sd_max".into(), spread.0);
                if spread.0 > SLIP_SPREAD_WARN {
                    warnings.push(format!(
                        "the wheels' own slip swings by up to ±{:.2} about its mean in the \
                         steady window ({}): the rover vibrates on its wheels, so the drawbar \
                         pull is that of a spread of slips, and depends on the tether speed \
                         (rig.tether_speed)",
                        spread.0, spread.1
                    ));
                }
            }
            RigKind::Slope => {
                let thr = scene.rig.slip_threshold;
                let ok = self.finding.is_none()
                    && reached
                    && metrics.get("slip").copied().unwrap_or(1.0) < thr;
                metrics.insert("climbed".into(), ok as u8 as f64);
                metrics.insert("slope_deg".into(), scene.terrain.slope.to_degrees());
            }
            RigKind::Gradeability => {
                if let Some(a) = self.tip_angle {
                    metrics.insert("tip_angle_deg".into(), a.to_degrees());
                }
                if let Some(a) = self.lift_off_angle {
                    metrics.insert("lift_off_angle_deg".into(), a.to_degrees());
                }
                if let Some(a) = self.fall_angle {
                    metrics.insert("fall_angle_deg".into(), a.to_degrees());
                }
                if let Some(a) = self.slide_angle {
                    metrics.insert("slide_angle_deg".into(), a.to_degrees());
                }
                metrics.insert("tilt_end_deg".into(), self.tilt.to_degrees());
            }
            RigKind::Obstacle => {
                metrics.insert(
                    "obstacle_crossed".into(),
                    (self.crossed_at.is_some() && self.finding.is_none()) as u8 as f64,
                );
                if let Some(x) = self.obstacle_x {
                    metrics.insert("obstacle_x_m".into(), x);
                }
                if let Some(t) = self.crossed_at {
                    metrics.insert("crossed_at_s".into(), t);
                }
            }
            RigKind::Steer => {
                let [c0, c1] = self.window_com;
                let d = match (c0, c1) {
                    (Some(a), Some(b)) => b - a,
                    _ => Vector3::zeros(),
                };
                let along = d.dot(&self.travel_w);
                let across = d.dot(&self.lateral_w);
                match scene.rig.manoeuvre {
                    Manoeuvre::PointTurn => {
                        let yaw = mean("yaw_rate_rad_s");
                        metrics.insert("turn_rate_rad_s".into(), yaw);
                        metrics.insert("turn_rate_cmd_rad_s".into(), self.turn_rate);
                        if self.turn_rate.abs() > 1e-9 {
                            metrics.insert("turn_slip".into(), 1.0 - yaw / self.turn_rate);
                        }
                        metrics.insert("centre_drift_m".into(), d.norm());
                    }
                    Manoeuvre::Crab => {
                        metrics.insert("crab_angle_deg".into(), self.crab_angle.to_degrees());
                        metrics.insert("lateral_drift_m".into(), across);
                        metrics.insert("slip_angle_deg".into(), across.atan2(along).to_degrees());
                        if along.abs() > 1e-9 {
                            metrics.insert("lateral_drift_per_m".into(), across / along);
                        }
                    }
                }
            }
            _ => {}
        }
        let _ = weight;
    }
}

/// For each wheel, the steering drive (index into `model.drives`) that turns it, if any.
pub fn steering_of_wheels(model: &Model) -> Vec<Option<usize>> {
    model
        .wheels
        .iter()
        .map(|w| {
            let mut b = Some(w.body);
            while let Some(bi) = b {
                if let Some(c) = model.bodies[bi].coupling
                    && let Some(k) = model
                        .drives
                        .iter()
                        .position(|d| d.role == DriveRole::Steering && d.dof == c.dof)
                {
                    return Some(k);
                }
                b = model.bodies[bi].parent;
            }
            None
        })
        .collect()
}

/// The suspension pivots: moving joints that are not drives or steering (bogies, rockers, the
/// mimic side of a differential), with the wheels each carries.
pub fn suspension_pivots(model: &Model) -> Vec<Pivot> {
    let actuated: Vec<usize> = model.drives.iter().map(|d| d.dof).collect();
    let bed = [model.horizontal_dof, model.vertical_dof, model.lateral_dof];
    model
        .bodies
        .iter()
        .enumerate()
        .filter_map(|(b, body)| {
            let c = body.coupling?;
            if actuated.contains(&c.dof) || bed.contains(&Some(c.dof)) {
                return None;
            }
            Some(Pivot {
                body: b,
                joint: body.joint_name.clone(),
                wheels: (0..model.wheels.len())
                    .filter(|&w| model.is_ancestor(b, model.wheels[w].body))
                    .collect(),
            })
        })
        .collect()
}

/// Standard deviation of a driven wheel's own slip in the tether rig's window above which
/// the rig warns: ±0.1 is a third of the rig's slip at s = 0.3. mer and exomars on rigid rims
/// stay at 0.01–0.04; exomars on its flexible rims reaches 0.12–0.15 at 0.2 m/s and 0.27–0.31
/// at 0.05 m/s.
const SLIP_SPREAD_WARN: f64 = 0.1;

/// A steering angle kept 1° inside the joint's stops (warned about when clamped).
fn clamp_to_limits(model: &Model, steer: usize, angle: f64, warnings: &mut Vec<String>) -> f64 {
    let d = &model.drives[steer];
    let body = model.dof_body[d.dof];
    let Some([lo, hi]) = model.bodies[body].limit else {
        return angle;
    };
    let margin = 1f64.to_radians();
    let c = angle.clamp(lo + margin, hi - margin);
    if (c - angle).abs() > 1e-9 {
        warnings.push(format!(
            "steering {}: {:.2}° is at or beyond its stops [{:.1}°, {:.1}°]; using {:.2}°",
            d.name,
            angle.to_degrees(),
            lo.to_degrees(),
            hi.to_degrees(),
            c.to_degrees()
        ));
    }
    c
}

/// Contact patch length (m) for the travel rule: the chord 2 √(2 r z) at the scene's
/// reference sinkage on soil, at a 1 mm elastic-layer penetration on hard ground.
pub fn patch_length(model: &Model, scene: &Scene) -> f64 {
    let Some(w) = model.wheels.first() else {
        return 0.0;
    };
    let r = w.params.r_ref;
    let z = match scene.soil() {
        Some(soil) => super::soil::reference_sinkage(model, scene, soil).0,
        None => 1e-3,
    };
    2.0 * (2.0 * r * z.max(1e-4)).sqrt()
}

/// The spatial force each body's joint transmits from its parent onto the body's subtree
/// (about the kinematic origin O, world axes) with the step's accelerations: recursive
/// Newton–Euler with q̈ from the solve, f_i = I_i a_i + v_i ×* I_i v_i − f_ext,i (gravity as
/// the root's fictitious upward acceleration), summed from the leaves. `extra` adds a rig
/// force on one body (the tether). `a` receives the bodies' spatial accelerations (with the
/// gravity offset: a body at rest reads +g up).
///
/// Reads: model, kinematics, q̈, gravity, external forces. Writes: `a`, `f`.
#[allow(clippy::too_many_arguments)]
pub fn transmitted_forces(
    model: &Model,
    kin: &Kinematics,
    qdd: &nalgebra::DVector<f64>,
    gravity_w: &Vector3<f64>,
    f_ext: &[Sv],
    extra: Option<(usize, Sv)>,
    a: &mut [Sv],
    f: &mut [Sv],
) {
    let nb = model.bodies.len();
    let base = model.base_dofs;
    for i in 0..nb {
        let b = &model.bodies[i];
        let ai = match b.parent {
            None => {
                let mut a0 = Sv::new(Vector3::zeros(), -gravity_w) + kin.c[i];
                if base == 6 {
                    a0 += Sv::new(
                        Vector3::new(qdd[0], qdd[1], qdd[2]),
                        Vector3::new(qdd[3], qdd[4], qdd[5]),
                    );
                }
                a0
            }
            Some(p) => {
                let c = b.coupling.expect("non-root bodies have a coupling");
                a[p] + kin.s[i].scale(c.multiplier * qdd[base + c.dof]) + kin.c[i]
            }
        };
        a[i] = ai;
        let iv = kin.inertia[i].mul(&kin.v[i]);
        f[i] = kin.inertia[i].mul(&ai) + kin.v[i].cross_force(&iv) - f_ext[i];
    }
    if let Some((b, s)) = extra {
        f[b] -= s;
    }
    for i in (1..nb).rev() {
        if let Some(p) = model.bodies[i].parent {
            let fi = f[i];
            f[p] += fi;
        }
    }
}

/// The static stability margin (rad): over the edges of the support polygon (the ends of the
/// contact lines of the loaded wheels: hub − r_ref along the base normal, ± b/2 along the
/// axle in the base plane), the least angle the
/// gravity vector must turn about an edge before the centre of mass is above it; negative
/// when it already is beyond one. Zero with fewer than three supports.
fn stability_margin(model: &Model, kin: &Kinematics, p: &ProbeInputs, com: &Point3<f64>) -> f64 {
    const MAX: usize = 24;
    let n = p.base_normal;
    let rot_bw = p.rot_wb.inverse();
    let w_mean = p.weight / model.wheels.len().max(1) as f64;
    let mut pts = [[0.0f64; 2]; MAX];
    let mut world = [Point3::origin(); MAX];
    let mut m = 0;
    for (w, wheel) in model.wheels.iter().enumerate() {
        if m == MAX {
            break;
        }
        if p.forces[p.wheel_object[w]].normal_force < LIFT_OFF_FRACTION * w_mean {
            continue;
        }
        let pose = kin.pose_wb[wheel.body] * wheel.pose_bw;
        let c = pose * Point3::origin() - n * wheel.params.r_ref;
        // the two ends of the contact line across the wheel (the axle in the base plane)
        let axle = pose.rotation * Vector3::y();
        let axle = axle - n * axle.dot(&n);
        let half = if axle.norm() > 1e-9 {
            axle.normalize() * (0.5 * wheel.params.width)
        } else {
            Vector3::zeros()
        };
        for e in [c + half, c - half] {
            if m == MAX {
                break;
            }
            let b = rot_bw * e;
            pts[m] = [b.x, b.y];
            world[m] = e;
            m += 1;
        }
    }
    if m < 3 {
        return 0.0;
    }
    let mut hull = [0usize; MAX + 1];
    let k = convex_hull(&pts[..m], &mut hull);
    if k < 3 {
        return 0.0;
    }
    let g = p.gravity_w;
    let mut best = f64::INFINITY;
    for e in 0..k {
        let p0 = world[hull[e]];
        let p1 = world[hull[(e + 1) % k]];
        let a = p1 - p0;
        if a.norm() < 1e-9 {
            continue;
        }
        let a = a.normalize();
        let inward = n.cross(&a);
        let l = (com - p0) - a * (com - p0).dot(&a);
        let alpha_l = l.dot(&inward).atan2(l.dot(&n));
        let alpha_g = (-g.dot(&inward)).atan2(-g.dot(&n));
        best = best.min(alpha_l - alpha_g);
    }
    if best.is_finite() { best } else { 0.0 }
}

/// Indices of the convex hull of `pts` in counter-clockwise order (Andrew's monotone chain on
/// a handful of points, allocation-free). Returns the number of hull points.
fn convex_hull(pts: &[[f64; 2]], out: &mut [usize]) -> usize {
    let n = pts.len();
    let mut order = [0usize; 16];
    for (i, o) in order.iter_mut().enumerate().take(n) {
        *o = i;
    }
    let order = &mut order[..n];
    // insertion sort by (x, y)
    for i in 1..n {
        let mut j = i;
        while j > 0 && {
            let (a, b) = (pts[order[j - 1]], pts[order[j]]);
            a[0] > b[0] || (a[0] == b[0] && a[1] > b[1])
        } {
            order.swap(j - 1, j);
            j -= 1;
        }
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut k = 0;
    for &i in order.iter() {
        while k >= 2 && cross(pts[out[k - 2]], pts[out[k - 1]], pts[i]) <= 1e-12 {
            k -= 1;
        }
        out[k] = i;
        k += 1;
    }
    let lower = k + 1;
    for &i in order.iter().rev().skip(1) {
        while k >= lower && cross(pts[out[k - 2]], pts[out[k - 1]], pts[i]) <= 1e-12 {
            k -= 1;
        }
        out[k] = i;
        k += 1;
    }
    k.saturating_sub(1)
}

/// Rut depths (m) on a wheel's track centreline (DESIGN.md §8): behind (`rut_depth_m`, the rut
/// the wheel leaves, one patch length behind the contact) and ahead (the rut it meets, one
/// patch length ahead), each z0 − (z_ref − z_p) at the nearest node. The patch length is the
/// contact's extent along the wheel heading (the SCM's last patch), at least 2 h.
fn rut_depths(
    grid: &crate::terrain::SoilGrid,
    p: &ProbeInputs,
    w: usize,
    pose: &Isometry3<f64>,
) -> (f64, f64) {
    let rot_bw = p.rot_wb.inverse();
    let axle = pose.rotation * Vector3::y();
    let heading = axle.cross(&p.base_normal);
    if heading.norm() < 1e-9 {
        return (0.0, 0.0);
    }
    let h_b = rot_bw * heading.normalize();
    let hub_b = rot_bw * Point3::from(pose.translation.vector);
    let ext = p
        .scm
        .map(|s| s.object_state(p.wheel_object[w]).extent)
        .unwrap_or([0.0, 0.0]);
    let len = (h_b.x.abs() * ext[0] + h_b.y.abs() * ext[1]).max(2.0 * grid.spacing());
    let depth = |sign: f64| {
        let x = hub_b.x + sign * len * h_b.x;
        let y = hub_b.y + sign * len * h_b.y;
        let (i, j) = grid.nearest_node(x, y);
        let node = grid.node(i, j);
        node.z0 - node.surface()
    };
    (depth(-1.0), depth(1.0))
}

// ---------------------------------------------------------------------------------------------
// Procedures over several runs: the drawbar-pull sweep and the gradeability search
// ---------------------------------------------------------------------------------------------

/// One point of a gradeability search.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SlopeProbe {
    pub slope_deg: f64,
    pub climbed: bool,
    /// Steady slip (1 when immobilised).
    pub slip: f64,
    pub progress_speed_ms: f64,
    pub finding: Option<Finding>,
    pub wall_s: f64,
}

/// Settings of [`gradeability_search`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchSettings {
    /// The bracket (deg): `lo` is assumed climbable (probed when `probe_lo`), `hi` is probed
    /// first and widened by 10° (up to 80°) while the rover still climbs it.
    pub lo_deg: f64,
    pub hi_deg: f64,
    pub probe_lo: bool,
    /// Stop when the bracket is this narrow (deg).
    pub tolerance_deg: f64,
}

/// The result of a gradeability search.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Gradeability {
    /// The steepest slope climbed (deg) and the lowest one not climbed.
    pub climbs_deg: f64,
    pub fails_deg: Option<f64>,
    pub probes: Vec<SlopeProbe>,
}

/// Whether a slope run counts as climbing: no finding, the window reached, the steady slip
/// below the threshold.
pub fn climbed(out: &super::Outcome, threshold: f64) -> bool {
    out.finding.is_none()
        && out.failure.is_none()
        && out.metrics.get("window_reached").copied().unwrap_or(0.0) > 0.5
        && out.metrics.get("slip").copied().unwrap_or(1.0) < threshold
}

/// The steepest slope (`terrain.slope_deg`) a rover climbs with a steady slip below
/// `rig.slip_threshold`: each probe a `slope` run of `scene` (its rig kind is forced to
/// `slope`). Every round probes two angles (in parallel when rayon has threads: the bracket
/// shrinks by three per round at the wall time of one run), the same two on any thread count.
/// `progress` is called after every probe.
pub fn gradeability_search(
    model: &Model,
    scene: &Scene,
    settings: &SearchSettings,
    progress: &(dyn Fn(&SlopeProbe) + Sync),
) -> Result<Gradeability, Error> {
    let base = scene.with_key("rig.kind", toml::Value::String("slope".into()))?;
    let threshold = base.rig.slip_threshold;
    let probe = |deg: f64| -> Result<SlopeProbe, Error> {
        let sc = base.with_key("terrain.slope_deg", toml::Value::Float(deg))?;
        let sim = super::Simulation::new(
            model,
            &sc,
            super::sim::SimOptions {
                record_series: false,
                ..Default::default()
            },
        )?;
        let out = sim.run();
        let p = SlopeProbe {
            slope_deg: deg,
            climbed: climbed(&out, threshold),
            slip: if out.finding.is_some() {
                1.0
            } else {
                out.metrics.get("slip").copied().unwrap_or(1.0)
            },
            progress_speed_ms: out.metrics.get("progress_speed_ms").copied().unwrap_or(0.0),
            finding: out.finding.clone(),
            wall_s: out.wall_s,
        };
        progress(&p);
        Ok(p)
    };
    let pair = |a: f64, b: f64| -> Result<(SlopeProbe, SlopeProbe), Error> {
        let (x, y) = rayon::join(|| probe(a), || probe(b));
        Ok((x?, y?))
    };
    let mut probes = Vec::new();
    let mut lo = settings.lo_deg;
    let mut hi = settings.hi_deg;
    // round 0: the top of the bracket, and its bottom (or middle)
    let first = if settings.probe_lo {
        lo
    } else {
        0.5 * (lo + hi)
    };
    let (ph, pf) = pair(hi, first)?;
    let (top_ok, first_ok) = (ph.climbed, pf.climbed);
    probes.push(ph);
    probes.push(pf);
    if top_ok {
        // the rover climbs the top of the bracket: widen it by 10° at a time
        loop {
            if hi >= 80.0 {
                probes.sort_by(|a, b| a.slope_deg.total_cmp(&b.slope_deg));
                return Ok(Gradeability {
                    climbs_deg: hi,
                    fails_deg: None,
                    probes,
                });
            }
            lo = hi;
            hi = (hi + 10.0).min(80.0);
            let mid = 0.5 * (lo + hi);
            let (pt, pm) = pair(hi, mid)?;
            let (t_ok, m_ok) = (pt.climbed, pm.climbed);
            probes.push(pt);
            probes.push(pm);
            if !t_ok {
                if m_ok {
                    lo = mid;
                } else {
                    hi = mid;
                }
                break;
            }
        }
    } else if first_ok {
        lo = first;
    } else if settings.probe_lo {
        return Ok(Gradeability {
            climbs_deg: f64::NAN,
            fails_deg: Some(lo),
            probes,
        });
    } else {
        hi = first;
    }
    while hi - lo > settings.tolerance_deg {
        let a = lo + (hi - lo) / 3.0;
        let b = lo + 2.0 * (hi - lo) / 3.0;
        let (pa, pb) = pair(a, b)?;
        let (ok_a, ok_b) = (pa.climbed, pb.climbed);
        probes.push(pa);
        probes.push(pb);
        if ok_b {
            lo = b;
        } else if ok_a {
            lo = a;
            hi = b;
        } else {
            hi = a;
        }
    }
    probes.sort_by(|a, b| a.slope_deg.total_cmp(&b.slope_deg));
    Ok(Gradeability {
        climbs_deg: lo,
        fails_deg: Some(hi),
        probes,
    })
}

/// A parsed slip sweep `start:stop:step` (inclusive of `stop` within half a step), or a
/// comma-separated list.
pub fn parse_sweep(text: &str) -> Result<Vec<f64>, String> {
    let bad = |m: &str| format!("slip sweep \"{text}\": {m}");
    if text.contains(':') {
        let parts: Vec<&str> = text.split(':').collect();
        if parts.len() != 3 {
            return Err(bad("expected start:stop:step"));
        }
        let v: Vec<f64> = parts
            .iter()
            .map(|p| p.trim().parse::<f64>().map_err(|e| bad(&e.to_string())))
            .collect::<Result<_, _>>()?;
        let (a, b, s) = (v[0], v[1], v[2]);
        if !(s > 0.0 && s.is_finite() && a.is_finite() && b.is_finite()) || b < a {
            return Err(bad("need start ≤ stop and a positive step"));
        }
        let n = ((b - a) / s + 0.5).floor() as usize;
        if n > 200 {
            return Err(bad("more than 200 points"));
        }
        Ok((0..=n).map(|k| round9(a + k as f64 * s)).collect())
    } else {
        text.split(',')
            .map(|p| p.trim().parse::<f64>().map_err(|e| bad(&e.to_string())))
            .collect()
    }
}

fn round9(x: f64) -> f64 {
    (x * 1e9).round() / 1e9
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hull_of_a_rectangle_with_inner_points_is_its_four_corners_counter_clockwise() {
        let pts = [
            [0.6, 0.55],
            [0.6, -0.55],
            [0.0, 0.55],
            [0.0, -0.55],
            [-0.65, 0.55],
            [-0.65, -0.55],
            [0.1, 0.0],
        ];
        let mut out = [0usize; 17];
        let k = convex_hull(&pts, &mut out);
        let hull: Vec<[f64; 2]> = out[..k].iter().map(|&i| pts[i]).collect();
        assert_eq!(k, 4, "{hull:?}");
        // counter-clockwise: positive signed area
        let mut area = 0.0;
        for e in 0..k {
            let (a, b) = (hull[e], hull[(e + 1) % k]);
            area += a[0] * b[1] - a[1] * b[0];
        }
        assert!((0.5 * area - 1.25 * 1.1).abs() < 1e-12, "{area}");
    }

    #[test]
    fn sweeps_parse_as_ranges_and_lists() {
        assert_eq!(parse_sweep("0:0.9:0.1").unwrap().len(), 10);
        assert_eq!(parse_sweep("0:0.9:0.1").unwrap()[9], 0.9);
        assert_eq!(parse_sweep("0.1, 0.5").unwrap(), vec![0.1, 0.5]);
        assert!(parse_sweep("0.5:0.1:0.1").is_err());
    }
}
