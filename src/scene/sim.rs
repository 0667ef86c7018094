//! The simulation of one model in one scene: it owns every mutable number (state, contact
//! and soil state, scratch) and steps kinematics → contact → dynamics → integrate → commit
//! soil → probes (DESIGN.md §3, §5). The model and scene are borrowed immutably, so designs
//! evaluate in parallel without locks.

use std::collections::BTreeMap;
use std::time::Instant;

use nalgebra::{DVector, Isometry3, Point3, Rotation3, UnitQuaternion, Vector3};
use serde::Serialize;

use super::mobility::{Finding, Mobility, ProbeInputs};
use super::probes::{Series, Stat, WindowStats};
use super::rig::{ClimbWatch, Direction, RigKind, ramp};
use super::{Ground, Scene};
use crate::contact::anchors::AnchorLaw;
use crate::contact::ground::{Plane, PlaneContact};
use crate::contact::{
    ContactModel, ContactObject, ObjectForce, ObjectKind, ObjectOptions, build_objects,
};
use crate::design::{DriveRole, PlateShape};
use crate::dynamics::drives::{self, DriveCommand, DriveCounters};
use crate::dynamics::rows::point_jacobian_row;
use crate::dynamics::{RowTag, State, Workspace, integrate, kinematics};
use crate::error::Error;
use crate::model::Model;

/// Options of a run that are not part of the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimOptions {
    /// Output sampling interval of the time series (s). Default 0.01.
    pub sample_interval: f64,
    /// Record the time series at all.
    pub record_series: bool,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            sample_interval: 0.01,
            record_series: true,
        }
    }
}

/// Counters a run reports (`--stats`).
#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct Counters {
    pub steps: u64,
    /// Steps whose dt exceeded 0.2 · 2/ω_max of the stiffest contact or limit.
    pub dt_unstable_steps: u64,
    /// Largest ω_max·dt seen, and what set it.
    pub max_omega_dt: f64,
    pub omega_source: String,
    /// Slip values clamped to [−1, 1].
    pub slip_clamps: u64,
    pub drive_speed_clamps: u64,
    pub drive_torque_saturations: u64,
    /// Steps with a saturated row (drive at its torque limit, joint friction sliding).
    pub saturated_rows: u64,
    /// Seconds spent per stage.
    pub time_kinematics_s: f64,
    pub time_contact_s: f64,
    pub time_dynamics_s: f64,
    pub time_probes_s: f64,
}

/// A detected divergence: time, body and cause.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Failure {
    pub time: f64,
    pub body: String,
    pub cause: String,
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Window means of the metric channels, by DESIGN.md §9 name.
    pub metrics: BTreeMap<String, f64>,
    /// Full window statistics (mean, standard error, filtered peak, RMS).
    pub stats: BTreeMap<String, Stat>,
    pub series: Series,
    pub counters: Counters,
    pub warnings: Vec<String>,
    pub wall_s: f64,
    pub dt: f64,
    pub duration: f64,
    pub window: [f64; 2],
    /// Set when the run stopped on a divergence; the series is then partial.
    pub failure: Option<Failure>,
    /// Counters and timers of the contact models (name, value).
    pub contact_counters: Vec<(String, f64)>,
    /// The deformed soil at the end, on soft-soil scenes.
    pub soil: Option<crate::terrain::SoilGrid>,
    /// What a mobility rig found about the rover (immobilised, tipped, slid): a result, not
    /// a failure; the run ended there when the rig stops on it.
    pub finding: Option<Finding>,
}

impl Outcome {
    pub fn complete(&self) -> bool {
        self.failure.is_none()
    }
}

/// Phase times of the rig (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    /// At rest while the load or gravity settles.
    pub settle: f64,
    /// Speed ramp after settling.
    pub ramp: f64,
    pub duration: f64,
    pub window: [f64; 2],
}

/// One model stepping through one scene.
pub struct Simulation<'a> {
    pub model: &'a Model,
    pub scene: &'a Scene,
    pub objects: Vec<ContactObject>,
    pub state: State,
    pub ws: Workspace,
    pub dt: f64,
    pub timing: Timing,
    /// Base frame rotation (world ← base) and the base normal.
    pub rot_wb: Rotation3<f64>,
    pub base_normal: Vector3<f64>,
    /// The contact models, evaluated in this fixed order every step.
    contacts: Vec<Box<dyn ContactModel + 'a>>,
    pub forces: Vec<ObjectForce>,
    commands: Vec<DriveCommand>,
    prescribed: Vec<bool>,
    drive_counters: DriveCounters,
    pub counters: Counters,
    warnings: Vec<String>,
    dt_warned: bool,
    /// For each drive, the wheel it spins (index into model.wheels).
    drive_wheel: Vec<Option<usize>>,
    /// For each wheel, its contact object.
    wheel_object: Vec<usize>,
    series: Series,
    stats: WindowStats,
    row: Vec<f64>,
    stat_row: Vec<f64>,
    next_sample: f64,
    options: SimOptions,
    jrow: DVector<f64>,
    failure: Option<Failure>,
    started: Instant,
    /// Mass on the vertical slide of a test bed (kg).
    moving_mass: f64,
    /// The state the run started from.
    initial: State,
    /// The free-carriage rig's obstacle and climb record.
    climb: ClimbWatch,
    /// The whole-rover mobility rigs (tether, slope, gradeability, obstacle, steer), and their
    /// state at the start (for a restart).
    pub mobility: Option<Box<Mobility>>,
    mobility_initial: Option<Box<Mobility>>,
    /// Gravity (world) this step: fixed, except while the gradeability rig tilts.
    pub gravity_w: Vector3<f64>,
    /// Steps run since the start (or restart).
    steps_run: u64,
    /// Each drive's torque this step (N·m).
    drive_tq: Vec<f64>,
}

impl<'a> Simulation<'a> {
    pub fn new(model: &'a Model, scene: &'a Scene, options: SimOptions) -> Result<Self, Error> {
        let rig = &scene.rig;
        match rig.kind {
            RigKind::Carriage | RigKind::FreeCarriage
                if model.horizontal_dof.is_none() || model.vertical_dof.is_none() =>
            {
                return Err(Error::Invalid(format!(
                    "the {} rig needs a single-wheel test bed ([test_bed] with horizontal and \
                     vertical joints); design {} has none",
                    rig.kind.name(),
                    model.name
                )));
            }
            RigKind::Plate | RigKind::StepLoad
                if model.vertical_dof.is_none() || model.plate.is_none() =>
            {
                return Err(Error::Invalid(format!(
                    "the {} rig needs a plate test bed ([test_bed] and [plate]); design {} has none",
                    rig.kind.name(),
                    model.name
                )));
            }
            RigKind::Drive | RigKind::Park if model.fixed_base => {
                return Err(Error::Invalid(format!(
                    "the {} rig needs a rover (floating base); design {} is a test bed",
                    rig.kind.name(),
                    model.name
                )));
            }
            k if k.is_mobility() && model.fixed_base => {
                return Err(Error::Invalid(format!(
                    "the {} rig needs a rover (floating base); design {} is a test bed",
                    rig.kind.name(),
                    model.name
                )));
            }
            _ => {}
        }
        let plate = match (scene.plate.radius, scene.plate.length, scene.plate.width) {
            (Some(radius), _, _) => Some(PlateShape::Circle { radius }),
            (None, Some(length), Some(width)) => Some(PlateShape::Rectangle { length, width }),
            _ => None,
        };
        let resolution = super::fidelity::resolve(model, scene);
        let vertex_spacing = if scene.soil().is_some() {
            resolution.vertex_spacing
        } else {
            // on hard ground the grid plays no part: the mesh only needs its own nominal size
            scene.fidelity.vertex_spacing.or_else(|| {
                let r = model
                    .wheels
                    .iter()
                    .map(|w| w.params.radius)
                    .fold(f64::INFINITY, f64::min);
                r.is_finite()
                    .then(|| scene.fidelity.preset.factor() * std::f64::consts::TAU * r / 128.0)
            })
        };
        let base_dir = scene.path.parent().unwrap_or(std::path::Path::new("."));
        let objects = build_objects(
            model,
            &ObjectOptions {
                vertex_spacing,
                collision_shapes: !model.fixed_base,
                plate,
                width_divisions: scene.soil().is_some().then_some(1),
                grid_spacing: scene.soil().is_some().then_some(resolution.grid_spacing),
            },
            base_dir,
        )?;
        let dt = resolution.dt;
        let slope = scene.terrain.slope;
        let rot_wb = Rotation3::from_axis_angle(&Vector3::y_axis(), -slope);
        let base_normal = rot_wb * Vector3::z();
        let mut warnings = scene.warnings.clone();
        if scene.soil().is_some() {
            warnings.extend(resolution.warnings.iter().cloned());
        }
        let contacts = build_contacts(
            model,
            scene,
            &objects,
            dt,
            base_normal,
            resolution.grid_spacing,
            &mut warnings,
        )?;
        let mut timing = default_timing(model, scene, &mut warnings);

        // initial state: the model standing on the ground in the base frame
        let mut state = State::new(model);
        let heading = match rig.direction {
            Direction::Up => 0.0,
            Direction::Down => std::f64::consts::PI,
            Direction::Cross => std::f64::consts::FRAC_PI_2,
        };
        let q0 = vec![0.0; model.n_dof];
        let mut poses = Vec::new();
        model.body_poses(&Isometry3::identity(), &q0, &mut poses);
        let lowest = objects
            .iter()
            .filter(|o| !matches!(o.kind, ObjectKind::Shape(_)))
            .flat_map(|o| {
                let pose = poses[o.body] * o.pose_bo;
                o.mesh.vertices.iter().map(move |v| (pose * v).z)
            })
            .fold(f64::INFINITY, f64::min);
        let lowest = if lowest.is_finite() { lowest } else { 0.0 };
        if model.fixed_base {
            if let Some(v) = model.vertical_dof {
                state.q[v] = -lowest;
            }
        } else {
            let r = UnitQuaternion::from_rotation_matrix(&rot_wb)
                * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), heading);
            state.root_pose =
                Isometry3::from_parts((rot_wb * Vector3::new(0.0, 0.0, -lowest)).into(), r);
        }

        let drive_wheel = model
            .drives
            .iter()
            .map(|d| model.wheels.iter().position(|w| w.dof == d.dof))
            .collect();
        let wheel_object = (0..model.wheels.len())
            .map(|k| {
                objects
                    .iter()
                    .position(|o| o.kind == ObjectKind::Wheel(k))
                    .expect("every wheel has an object")
            })
            .collect();

        // the mobility rigs, set up on the standing pose
        let mobility = if rig.kind.is_mobility() {
            let mut standing = Vec::new();
            model.body_poses(&state.root_pose, &q0, &mut standing);
            let m = Mobility::new(model, scene, &standing, &rot_wb, &mut warnings)?;
            timing = m.timing(scene);
            let fastest = model
                .drives
                .iter()
                .zip(&m.plan)
                .filter_map(|(d, p)| match p {
                    super::mobility::DrivePlan::Spin { factor, r_ref, .. } => {
                        Some((d, (factor * m.surface_speed / r_ref).abs()))
                    }
                    _ => None,
                })
                .find(|(d, w)| *w > d.speed_limit * (1.0 + 1e-9));
            if let Some((d, w)) = fastest {
                warnings.push(format!(
                    "the {} rig spins {} at {w:.3} rad/s, above its speed limit {:.3} rad/s: \
                     the rig prescribes the wheel motion (the soil model is rate-independent \
                     but for its damping), to keep the run short",
                    rig.kind.name(),
                    d.name,
                    d.speed_limit
                ));
            }
            Some(Box::new(m))
        } else {
            None
        };
        if timing.window[1] > timing.duration + 1e-12 {
            warnings.push(format!(
                "the steady window ends at {:.3} s, after the run ({:.3} s)",
                timing.window[1], timing.duration
            ));
        }

        let climb = ClimbWatch {
            obstacle_x: model.wheels.first().and_then(|w| {
                let hub = poses[w.body] * w.pose_bw * Point3::origin();
                super::rocks::first_obstacle_ahead(&scene.rocks, hub.x)
            }),
            ..ClimbWatch::default()
        };
        let (mut series_names, mut stat_names) = channel_names(model, rig.kind);
        if let Some(m) = &mobility {
            let extra = m.channel_names(model);
            series_names.extend(extra.iter().cloned());
            stat_names.extend(extra);
        }
        let row = vec![0.0; series_names.len()];
        let stat_row = vec![0.0; stat_names.len()];
        let nv = model.nv();
        let initial = state.clone();
        Ok(Self {
            initial,
            model,
            scene,
            forces: vec![ObjectForce::ZERO; objects.len()],
            objects,
            state,
            ws: Workspace::new(model),
            dt,
            timing,
            rot_wb,
            base_normal,
            contacts,
            commands: vec![DriveCommand::Free; model.drives.len()],
            prescribed: vec![false; model.n_dof],
            drive_counters: DriveCounters::default(),
            counters: Counters::default(),
            warnings,
            dt_warned: false,
            drive_wheel,
            wheel_object,
            series: Series::new(series_names),
            stats: WindowStats::new(stat_names, timing.window),
            row,
            stat_row,
            next_sample: 0.0,
            options,
            jrow: DVector::zeros(nv),
            failure: None,
            started: Instant::now(),
            moving_mass: model.vertical_dof.map_or(0.0, |v| {
                let b = model.dof_body[v];
                (0..model.bodies.len())
                    .filter(|&i| model.is_ancestor(b, i))
                    .map(|i| model.bodies[i].inertial.mass)
                    .sum()
            }),
            climb,
            mobility_initial: mobility.clone(),
            mobility,
            gravity_w: scene.gravity_w(),
            steps_run: 0,
            drive_tq: vec![0.0; model.drives.len()],
        })
    }

    /// The contact models, in evaluation order.
    pub fn contact_models(&self) -> impl Iterator<Item = &dyn ContactModel> {
        self.contacts
            .iter()
            .map(|c| c.as_ref() as &dyn ContactModel)
    }

    /// The SCM, if the scene has soft soil.
    pub fn scm(&self) -> Option<&crate::contact::scm::ScmContact> {
        self.contact_models()
            .find_map(|c| c.as_any().downcast_ref::<crate::contact::scm::ScmContact>())
    }

    /// About the size of this run's time-series CSV (bytes): one row per sample interval over
    /// the duration, some 20 bytes a value. For the free-space check before the work starts.
    pub fn series_bytes_estimate(&self) -> u64 {
        if !self.options.record_series {
            return 0;
        }
        // (a row per step at most: an interval of 0 writes every step)
        let interval = self.options.sample_interval.max(self.dt);
        let rows = (self.timing.duration / interval).ceil() + 1.0;
        (rows * self.series.names.len() as f64 * 20.0) as u64
    }

    /// Start the rig over from its initial state, keeping the terrain as it is (a second pass
    /// in the rut of the first). Statistics and the series start afresh; counters go on.
    pub fn restart_keeping_terrain(&mut self) {
        self.state = self.initial.clone();
        self.stats = WindowStats::new(self.stats.names.clone(), self.timing.window);
        self.series = Series::new(self.series.names.clone());
        self.next_sample = 0.0;
        self.failure = None;
        self.started = Instant::now();
        self.mobility = self.mobility_initial.clone();
        self.steps_run = 0;
    }

    /// [`Self::restart_keeping_terrain`] under another scene's rig (same terrain and fidelity:
    /// only the rig and timing are taken from it), e.g. a second pass pushed sideways.
    pub fn restart_with_scene(&mut self, scene: &'a Scene) {
        self.scene = scene;
        let mut warnings = Vec::new();
        self.timing = default_timing(self.model, scene, &mut warnings);
        self.restart_keeping_terrain();
    }

    /// Run to the end of the scene (or the first divergence, or a mobility rig's finding).
    pub fn run(mut self) -> Outcome {
        self.started = Instant::now();
        while !self.done() {
            if self.step().is_err() {
                break;
            }
        }
        self.finish()
    }

    /// Whether the run is over: its duration reached (a mobility rig may move the end while it
    /// runs), or the rig has stopped it.
    pub fn done(&self) -> bool {
        let n = (self.timing.duration / self.dt).round() as u64;
        self.steps_run >= n || self.mobility.as_ref().is_some_and(|m| m.stop)
    }

    /// Advance one step. An error is a soft failure (recorded in the outcome).
    pub fn step(&mut self) -> Result<(), Failure> {
        if let Some(f) = &self.failure {
            return Err(f.clone());
        }
        let r = self.step_inner();
        if let Err(f) = &r {
            self.failure = Some(f.clone());
        }
        r
    }

    fn step_inner(&mut self) -> Result<(), Failure> {
        let model = self.model;
        let dt = self.dt;
        let t = self.state.time;
        let t_start = Instant::now();
        self.ws.begin_step();
        kinematics::forward(model, &self.state, &mut self.ws.kin);
        let t_kin = Instant::now();

        // contact
        for f in &mut self.forces {
            *f = ObjectForce::ZERO;
        }
        for c in &mut self.contacts {
            c.evaluate(&self.objects, &self.ws.kin, dt, &mut self.forces);
        }
        for (k, obj) in self.objects.iter().enumerate() {
            let s = self.forces[k].spatial;
            self.ws.f_ext[obj.body] += s;
        }
        let t_contact = Instant::now();

        // rig: commands, dead loads
        if let Some(m) = self.mobility.as_mut() {
            self.gravity_w = m.gravity(self.scene, &self.timing, t);
        }
        self.rig_commands(t);
        self.ws
            .assemble(model, &self.gravity_w)
            .map_err(|e| Failure {
                time: t,
                body: model.bodies[0].name.clone(),
                cause: format!("{e:?}"),
            })?;
        self.contact_frequencies();
        self.ws.joint_forces(model, &self.state, &self.prescribed);
        drives::apply(
            model,
            &self.state,
            &mut self.ws,
            &self.commands,
            &mut self.prescribed,
            &mut self.drive_counters,
        );
        self.rig_rows(t);
        self.ws.solve(model, &self.state, dt).map_err(|e| Failure {
            time: t,
            body: model.bodies[0].name.clone(),
            cause: format!("{e:?}"),
        })?;
        if self.ws.rows.saturated > 0 {
            self.counters.saturated_rows += 1;
        }
        integrate::integrate(model, &mut self.state, &self.ws, dt);
        for c in &mut self.contacts {
            c.commit();
        }
        let t_dyn = Instant::now();

        // time-step check (DESIGN.md §5)
        let wdt = self.ws.omega_max * dt;
        if wdt > self.counters.max_omega_dt {
            self.counters.max_omega_dt = wdt;
            // reuse the string's buffer: a new maximum can come every step (contact growing
            // during a speed ramp), and the step must not allocate
            if self.counters.omega_source != self.ws.omega_source {
                self.counters.omega_source.clear();
                self.counters.omega_source.push_str(self.ws.omega_source);
            }
        }
        if wdt > 0.4 {
            self.counters.dt_unstable_steps += 1;
            if !self.dt_warned {
                self.dt_warned = true;
                self.warnings.push(format!(
                    "time step {dt:.3e} s exceeds 0.2 · 2/ω_max = {:.3e} s of the stiffest {} \
                     (ω_max = {:.1} rad/s) at t = {t:.3} s: results may be unstable; use \
                     --set fidelity.dt={:.1e}",
                    0.4 / self.ws.omega_max,
                    self.ws.omega_source,
                    self.ws.omega_max,
                    0.3 / self.ws.omega_max
                ));
            }
        }
        self.check_divergence()?;
        self.probe();
        self.counters.steps += 1;
        self.steps_run += 1;
        let t_end = Instant::now();
        self.counters.time_kinematics_s += (t_kin - t_start).as_secs_f64();
        self.counters.time_contact_s += (t_contact - t_kin).as_secs_f64();
        self.counters.time_dynamics_s += (t_dyn - t_contact).as_secs_f64();
        self.counters.time_probes_s += (t_end - t_dyn).as_secs_f64();
        Ok(())
    }

    /// ω = √(k / m_eff) of each object in contact, m_eff along its contact normal.
    fn contact_frequencies(&mut self) {
        for (k, obj) in self.objects.iter().enumerate() {
            let f = &self.forces[k];
            if f.elements == 0 || f.stiffness <= 0.0 {
                continue;
            }
            let x = self.ws.kin.pose_wb[obj.body] * obj.pose_bo * Point3::origin();
            self.jrow.fill(0.0);
            let jrow = &mut self.jrow;
            point_jacobian_row(
                self.model,
                &self.ws.kin,
                obj.body,
                &x,
                &f.normal_w,
                |c, v| jrow[c] += v,
            );
            let jrow = std::mem::replace(&mut self.jrow, DVector::zeros(0));
            let inv_m = self.ws.inverse_effective_mass(&jrow);
            self.jrow = jrow;
            let k_max = f.stiffness.max(f.tangential_stiffness);
            self.ws.note_frequency((k_max * inv_m).sqrt(), "contact");
        }
    }

    /// The drive commands of the rig at time t.
    fn rig_commands(&mut self, t: f64) {
        let model = self.model;
        let timing = self.timing;
        let rig = &self.scene.rig;
        let speed_factor = ramp(t + self.dt, timing.settle, timing.ramp);
        for p in &mut self.prescribed {
            *p = false;
        }
        if let Some(m) = self.mobility.as_mut() {
            m.commands(
                model,
                self.scene,
                &timing,
                &self.state.q,
                t,
                self.dt,
                &mut self.commands,
            );
            // the rig-prescribed spins are rows of the rig (rig_rows), their friction a known
            // torque (so the reported drive torque includes it)
            for (k, d) in model.drives.iter().enumerate() {
                if m.spin_target[k].is_some() {
                    self.prescribed[d.dof] = true;
                }
            }
            return;
        }
        for (k, d) in model.drives.iter().enumerate() {
            self.commands[k] = match (rig.kind, d.role) {
                (RigKind::Park, _) => DriveCommand::Velocity(0.0),
                // settling on free wheels: no locked-in horizontal forces, so the wheel loads
                // are those of the torque-free statics
                (RigKind::Drive, DriveRole::Drive) if t < timing.settle => DriveCommand::Free,
                (RigKind::Carriage, DriveRole::Drive) if rig.towed => DriveCommand::Free,
                (RigKind::Drive, DriveRole::Drive) | (RigKind::Carriage, DriveRole::Drive) => {
                    match self.drive_wheel[k] {
                        Some(w) => {
                            let r = model.wheels[w].params.r_ref;
                            let (surface, _) = rig.wheel_and_carriage_speed();
                            DriveCommand::Velocity(speed_factor * surface / r)
                        }
                        None => DriveCommand::Velocity(0.0),
                    }
                }
                // free carriage: free while settling, then a slowly growing torque until the
                // hub has passed the obstacle's near face, then free again
                (RigKind::FreeCarriage, DriveRole::Drive) => {
                    if t < timing.settle || self.climb.climbed_at.is_some() {
                        DriveCommand::Free
                    } else {
                        DriveCommand::Torque(rig.torque_at(t - timing.settle, d.torque_limit))
                    }
                }
                (RigKind::Plate | RigKind::StepLoad, _) => DriveCommand::Velocity(0.0),
                (_, DriveRole::Steering) => DriveCommand::Velocity(0.0),
                _ => DriveCommand::Velocity(0.0),
            };
        }
        if rig.kind == RigKind::FreeCarriage
            && t >= timing.settle
            && let Some(w) = model.wheels.first()
        {
            let hub = self.ws.kin.pose_wb[w.body] * w.pose_bw * Point3::origin();
            let torque = match self.commands.first() {
                Some(DriveCommand::Torque(tq)) => *tq,
                _ => 0.0,
            };
            let hub_b = self.rot_wb.inverse() * hub;
            self.climb.record(t, hub_b.x, hub_b.z, torque);
        }
        // the vertical load on the slide ramps as a whole, the moving weight included (a
        // support force carries the part of the moving weight not yet applied), so the bed
        // loads the soil quasi-statically; a step load applies everything at once
        if let Some(v) = model.vertical_dof {
            let factor = match rig.kind {
                RigKind::StepLoad => 1.0,
                _ => ramp(t, 0.0, timing.settle),
            };
            let b = model.dof_body[v];
            let axis_z = self.ws.kin.s[b].lin.z;
            let moving_weight = self.moving_mass * self.scene.gravity;
            let down = rig.load.unwrap_or(0.0) * factor - moving_weight * (1.0 - factor);
            self.ws.tau[model.base_dofs + v] += -down * axis_z;
        }
    }

    /// Rig rows: the carriage speed, and the lateral slide; the tether and the mobility rigs'
    /// wheel spins.
    fn rig_rows(&mut self, t: f64) {
        let model = self.model;
        let rig = &self.scene.rig;
        if let Some(m) = self.mobility.as_ref() {
            if let Some(tether) = m.tether {
                let x = self.ws.kin.pose_wb[tether.body] * tether.point_b;
                let v = ramp(t + self.dt, m.spin_start, self.timing.ramp) * tether.speed;
                self.ws.rows.push_point(
                    model,
                    &self.ws.kin,
                    tether.body,
                    &x,
                    &tether.dir_w,
                    v,
                    f64::NEG_INFINITY,
                    f64::INFINITY,
                    RowTag::Rig(0),
                );
            }
            for (k, d) in model.drives.iter().enumerate() {
                let Some(w) = m.spin_target[k] else { continue };
                let bounded = matches!(
                    m.plan[k],
                    super::mobility::DrivePlan::Spin { bounded: true, .. }
                );
                let lim = if bounded {
                    d.torque_limit
                } else {
                    f64::INFINITY
                };
                self.ws
                    .rows
                    .push_joint(model, d.dof, 1.0, w, -lim, lim, RowTag::Drive(k));
            }
            return;
        }
        if let Some(l) = model.lateral_dof {
            let target =
                ramp(t + self.dt, self.timing.settle, self.timing.ramp) * rig.lateral_speed;
            self.ws.rows.push_joint(
                model,
                l,
                1.0,
                target,
                f64::NEG_INFINITY,
                f64::INFINITY,
                RowTag::Joint(l),
            );
        }
        if let Some(h) = model.horizontal_dof
            && rig.kind != RigKind::FreeCarriage
        {
            let target = match rig.kind {
                RigKind::Carriage => {
                    let (_, v) = rig.wheel_and_carriage_speed();
                    ramp(t + self.dt, self.timing.settle, self.timing.ramp) * v
                }
                _ => 0.0,
            };
            self.ws.rows.push_joint(
                model,
                h,
                1.0,
                target,
                f64::NEG_INFINITY,
                f64::INFINITY,
                RowTag::Joint(h),
            );
        }
    }

    fn check_divergence(&self) -> Result<(), Failure> {
        let t = self.state.time;
        if !self.state.is_finite() {
            // name the first coordinate that went non-finite, and the body it moves
            let model = self.model;
            let base = model.base_dofs;
            let bad_q = self.state.q.iter().position(|x| !x.is_finite());
            let bad_v = self.state.v.iter().position(|x| !x.is_finite());
            let (body, what) = match (bad_q, bad_v) {
                (Some(d), _) => (model.dof_body[d], format!("joint {}", model.dof_names[d])),
                (None, Some(i)) if i >= base => (
                    model.dof_body[i - base],
                    format!("joint {} rate", model.dof_names[i - base]),
                ),
                _ => (0, "base pose or velocity".to_string()),
            };
            return Err(Failure {
                time: t,
                body: model.bodies[body].name.clone(),
                cause: format!("non-finite state in {what} (the step diverged)"),
            });
        }
        let ke = self.ws.kinetic_energy(&self.state.v);
        // nothing on a rover test bed moves at 50 m/s
        let bound = 0.5 * self.model.mass.max(1.0) * 50.0 * 50.0;
        if ke > bound {
            // the body carrying the most kinetic energy (½ vᵀ I v with the step's velocities)
            let kin = &self.ws.kin;
            let body = (0..self.model.bodies.len())
                .map(|b| (b, 0.5 * kin.v[b].dot(&kin.inertia[b].mul(&kin.v[b]))))
                .filter(|(_, e)| !e.is_nan())
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .map_or(0, |(b, _)| b);
            return Err(Failure {
                time: t,
                body: self.model.bodies[body].name.clone(),
                cause: format!("runaway energy: kinetic energy {ke:.3e} J exceeds {bound:.3e} J"),
            });
        }
        // penetration: on rigid ground half the object's size means the penalty contact has
        // given way; in soil an object may sink past its middle (a wheel past its axle), but
        // one buried deeper than its own height is beyond what a single soil surface holds
        let rigid = self.contacts.iter().all(|c| c.rigid());
        for (k, obj) in self.objects.iter().enumerate() {
            let size = match obj.kind {
                ObjectKind::Wheel(w) => self.model.wheels[w].params.radius,
                _ => obj.bounding_radius.max(0.01),
            };
            let p = self.forces[k].max_penetration;
            if rigid && p > 0.5 * size {
                return Err(Failure {
                    time: t,
                    body: obj.name.clone(),
                    cause: format!(
                        "penetrates the ground by {p:.4} m (bound {:.4} m)",
                        0.5 * size
                    ),
                });
            }
            if !rigid && p > 2.0 * size {
                return Err(Failure {
                    time: t,
                    body: obj.name.clone(),
                    cause: format!(
                        "sinks {p:.4} m into the soil, deeper than its own height (bound {:.4} m)",
                        2.0 * size
                    ),
                });
            }
        }
        Ok(())
    }

    /// Wheel surface speed ω r_ref and hub speed along the wheel heading in the base plane
    /// (m/s), the two terms of the slip (DESIGN.md §8).
    pub fn wheel_speeds(&self, w: usize) -> (f64, f64) {
        let wheel = &self.model.wheels[w];
        let kin = &self.ws.kin;
        let pose = kin.pose_wb[wheel.body] * wheel.pose_bw;
        let axle = pose.rotation * Vector3::y();
        let omega = kin.angular_velocity(wheel.body).dot(&axle);
        let hub = Point3::from(pose.translation.vector);
        let v_hub = kin.point_velocity(wheel.body, &hub);
        let heading = axle.cross(&self.base_normal);
        let heading = if heading.norm() > 1e-9 {
            heading.normalize()
        } else {
            Vector3::x()
        };
        (omega * wheel.params.r_ref, v_hub.dot(&heading))
    }

    /// Wheel slip (DESIGN.md §8) with its clamp flag.
    pub fn wheel_slip(&self, w: usize) -> (f64, bool) {
        let (wr, vx) = self.wheel_speeds(w);
        slip_of(wr, vx)
    }

    /// Sinkage (m) of wheel w on the current terrain: z0 under the hub − (hub − r_ref).
    pub fn wheel_sinkage(&self, w: usize) -> f64 {
        let wheel = &self.model.wheels[w];
        let pose = self.ws.kin.pose_wb[wheel.body] * wheel.pose_bw;
        let hub_b = self.rot_wb.inverse() * pose.translation.vector;
        // z0 under the hub (along the base normal) − the deflected lowest rim point
        let z0 = self
            .contacts
            .iter()
            .find_map(|c| c.surface_height(hub_b.x, hub_b.y))
            .unwrap_or(0.0);
        let delta = self.forces[self.wheel_object[w]].rim_deflection;
        z0 - (hub_b.z - wheel.params.r_ref + delta)
    }

    /// Drive k's torque in the last step (N·m): the velocity row's force, the applied torque,
    /// or 0 for a free drive.
    pub fn drive_torque(&self, k: usize) -> f64 {
        if self
            .mobility
            .as_ref()
            .is_some_and(|m| m.spin_target[k].is_some())
        {
            return self.ws.rows.force_of(RowTag::Drive(k)).unwrap_or(0.0);
        }
        match self.commands[k] {
            DriveCommand::Velocity(_) => self.ws.rows.force_of(RowTag::Drive(k)).unwrap_or(0.0),
            DriveCommand::Torque(_) => self.ws.tau[self.model.base_dofs + self.model.drives[k].dof],
            DriveCommand::Free => 0.0,
        }
    }

    fn probe(&mut self) {
        let model = self.model;
        let t = self.state.time;
        let chassis = self.ws.kin.pose_wb[model.chassis.body] * model.chassis.pose_bl;
        let (roll, pitch, yaw) = chassis.rotation.euler_angles();
        let mut row = std::mem::take(&mut self.row);
        let mut i = 0;
        let mut put = |x: f64| {
            row[i] = x;
            i += 1;
        };
        put(t);
        let c = chassis.translation.vector;
        for v in [c.x, c.y, c.z, roll, pitch, yaw] {
            put(v);
        }
        let heading = chassis.rotation * Vector3::x();
        let heading = heading - self.base_normal * heading.dot(&self.base_normal);
        let v_c = self
            .ws
            .kin
            .point_velocity(model.chassis.body, &Point3::from(c));
        put(if heading.norm() > 1e-9 {
            v_c.dot(&heading.normalize())
        } else {
            0.0
        });
        let mut clamps = 0;
        for w in 0..model.wheels.len() {
            let pose = self.ws.kin.pose_wb[model.wheels[w].body] * model.wheels[w].pose_bw;
            let (wr, vx) = self.wheel_speeds(w);
            let (s, clamped) = slip_of(wr, vx);
            clamps += clamped as u64;
            let f = &self.forces[self.wheel_object[w]];
            put(pose.translation.vector.dot(&self.base_normal));
            put(s);
            put(wr);
            put(vx);
            put(self.wheel_sinkage(w));
            put(f.normal_force);
            put(f.dissipated_j / self.dt);
            put(f.rim_deflection);
            put(f.contact_length);
            // effective rolling radius v / ω (free-rolling radius on a free wheel)
            let omega = wr / model.wheels[w].params.r_ref;
            put(if omega.abs() > 1e-6 { vx / omega } else { 0.0 });
        }
        for k in 0..model.drives.len() {
            let tq = self.drive_torque(k);
            let w = self.state.v[model.base_dofs + model.drives[k].dof];
            self.drive_tq[k] = tq;
            put(tq);
            put(tq * w);
            put(w);
        }
        for d in 0..model.n_dof {
            put(self.state.q[d]);
        }
        let dp = self.drawbar_pull();
        put(dp);
        let weight = self.rig_weight();
        put(if weight > 0.0 { dp / weight } else { 0.0 });
        if let Some(l) = model.lateral_dof {
            // the force the soil puts on the wheel across the track (the slide holds it back)
            put(-self.ws.rows.force_of(RowTag::Joint(l)).unwrap_or(0.0));
        }
        if let Some(p) = &model.plate {
            let bottom = self.ws.kin.pose_wb[p.body] * p.pose_bp;
            let k = self
                .objects
                .iter()
                .position(|o| o.kind == ObjectKind::Plate)
                .expect("a plate model has a plate object");
            put(-bottom.translation.vector.dot(&self.base_normal));
            put(self.forces[k].normal_force);
        }
        if let Some(mut m) = self.mobility.take() {
            let scm = self.scm();
            let inputs = ProbeInputs {
                model,
                kin: &self.ws.kin,
                objects: &self.objects,
                forces: &self.forces,
                wheel_object: &self.wheel_object,
                qdd: &self.ws.qdd,
                f_ext: &self.ws.f_ext,
                gravity_w: self.gravity_w,
                base_normal: self.base_normal,
                rot_wb: self.rot_wb,
                drive_torques: &self.drive_tq,
                grid: scm.map(|s| &s.grid),
                scm,
                tether_force: m.tether.and_then(|_| self.ws.rows.force_of(RowTag::Rig(0))),
                time: t,
                dt: self.dt,
                weight,
            };
            if let Some(window) = m.probe(&inputs, &self.timing, self.scene) {
                self.timing.window = window;
                self.timing.duration = window[1];
                self.stats.set_window(window);
            }
            for &x in &m.values {
                put(x);
            }
            self.mobility = Some(m);
        }
        self.counters.slip_clamps += clamps;
        // window statistics: every channel but time
        self.stat_row.copy_from_slice(&row[1..]);
        self.stats.record(t, self.dt, &self.stat_row);
        if self.options.record_series && t + 1e-12 >= self.next_sample {
            self.series.push_row(&row);
            self.next_sample += self.options.sample_interval;
        }
        self.row = row;
    }

    /// Drawbar pull of the last step (N): the force the carriage row holds the wheel back
    /// with; 0 on other rigs.
    pub fn drawbar_pull(&self) -> f64 {
        match self.scene.rig.kind {
            RigKind::Carriage => self
                .model
                .horizontal_dof
                .and_then(|h| self.ws.rows.force_of(RowTag::Joint(h)))
                .map_or(0.0, |l| -l),
            // the tether holds the rover back: it pulls when the tether force is negative
            RigKind::Tether => self.ws.rows.force_of(RowTag::Rig(0)).map_or(0.0, |l| -l),
            _ => 0.0,
        }
    }

    /// The vertical load the rig carries (N): the dead load plus the moving weight.
    pub fn rig_weight(&self) -> f64 {
        let g = self.scene.gravity;
        match self.scene.rig.kind {
            RigKind::Carriage | RigKind::FreeCarriage | RigKind::Plate | RigKind::StepLoad => {
                let moving: f64 = match self.model.vertical_dof {
                    Some(v) => {
                        let b = self.model.dof_body[v];
                        self.model
                            .bodies
                            .iter()
                            .enumerate()
                            .filter(|(i, _)| self.model.is_ancestor(b, *i))
                            .map(|(_, body)| body.inertial.mass)
                            .sum()
                    }
                    None => 0.0,
                };
                self.scene.rig.load.unwrap_or(0.0) + moving * g
            }
            _ => self.model.mass * g,
        }
    }

    /// Stop and collect the outcome.
    pub fn finish(self) -> Outcome {
        self.snapshot()
    }

    /// The outcome so far, without ending the simulation (the series is copied).
    pub fn snapshot(&self) -> Outcome {
        let wall_s = self.started.elapsed().as_secs_f64();
        let mut counters = self.counters.clone();
        counters.drive_speed_clamps = self.drive_counters.speed_clamps;
        counters.drive_torque_saturations = self.drive_counters.torque_saturations;
        let stats = self.stats.stats();
        let contact_counters: Vec<(String, f64)> =
            self.contacts.iter().flat_map(|c| c.counters()).collect();
        let soil = self.scm().map(|s| s.grid.clone());
        let mut metrics: BTreeMap<String, f64> =
            stats.iter().map(|(k, s)| (k.clone(), s.mean)).collect();
        // slip from the window means of ω r and v (the mean of an instantaneous slip is
        // biased wherever the hub speed fluctuates, as on grousers)
        for w in &self.model.wheels {
            let m = |k: &str| {
                stats
                    .get(&format!("{k}.{}", w.name))
                    .map_or(0.0, |s| s.mean)
            };
            let (s, _) = slip_of(m("wheel_speed_ms"), m("hub_speed_ms"));
            metrics.insert(format!("slip.{}", w.name), s);
            // compaction resistance: the power the soil dissipates per unit speed
            let v = m("hub_speed_ms");
            if v.abs() > 1e-6 {
                metrics.insert(
                    format!("compaction_resistance_n.{}", w.name),
                    m("soil_power_w") / v.abs(),
                );
            }
        }
        if self.scene.rig.kind == RigKind::FreeCarriage {
            let c = &self.climb;
            metrics.insert("climbed".into(), c.climbed_at.is_some() as u8 as f64);
            metrics.insert("peak_torque_nm".into(), c.peak_torque);
            if let Some(tl) = c.lifted_at {
                metrics.insert("lift_time_s".into(), tl);
                metrics.insert("lift_torque_nm".into(), c.lift_torque);
            }
            if let Some(tc) = c.climbed_at {
                metrics.insert("climb_time_s".into(), tc);
                metrics.insert("climb_torque_nm".into(), c.climb_torque);
            }
            if let Some(x) = c.obstacle_x {
                metrics.insert("obstacle_x_m".into(), x);
            }
        }
        let mut warnings = self.warnings.clone();
        let mut duration = self.timing.duration;
        if let Some(m) = &self.mobility {
            m.metrics(
                self.model,
                self.scene,
                &stats,
                &self.timing,
                self.state.time,
                self.dt,
                self.rig_weight(),
                &mut metrics,
                &mut warnings,
            );
            if m.stop {
                duration = self.state.time;
            }
        }
        metrics.insert("wall_s".into(), wall_s);
        metrics.insert("steps".into(), counters.steps as f64);
        Outcome {
            metrics,
            stats,
            series: self.series.clone(),
            counters,
            warnings,
            wall_s,
            dt: self.dt,
            duration,
            window: self.timing.window,
            failure: self.failure.clone(),
            contact_counters,
            soil,
            finding: self.mobility.as_ref().and_then(|m| m.finding.clone()),
        }
    }
}

/// The contact models a scene needs: a rigid plane on flat hard ground (also beneath rocks);
/// the Polygonal Contact Model for rocks (`terrain.rocks`) and a DEM on hard ground; soil
/// models come with the SCM.
fn build_contacts<'a>(
    model: &Model,
    scene: &'a Scene,
    objects: &[ContactObject],
    dt: f64,
    base_normal: Vector3<f64>,
    grid_spacing: f64,
    warnings: &mut Vec<String>,
) -> Result<Vec<Box<dyn ContactModel + 'a>>, Error> {
    let mut out: Vec<Box<dyn ContactModel + 'a>> = Vec::new();
    match &scene.terrain.ground {
        Ground::Hard(h) => {
            // a DEM replaces the plane: it is the ground, triangulated for the PCM
            if scene.terrain.dem.is_none() {
                let plane = Plane {
                    point_w: Point3::origin(),
                    normal_w: base_normal,
                    stiffness: h.stiffness,
                    damping: h.damping,
                    anchor: AnchorLaw {
                        // elastic layer at ν = 0.25: G/s = K/s · (1 − 2ν)/(2(1 − ν))
                        stiffness_per_area: h.stiffness / 3.0,
                        damping_time: dt,
                        friction: h.friction,
                    },
                };
                out.push(Box::new(PlaneContact::new(plane, objects)));
            }
        }
        Ground::Soil(soil) => {
            out.push(Box::new(super::soil::build_scm(
                model,
                scene,
                soil,
                objects,
                grid_spacing,
                warnings,
            )?));
        }
    }
    let rot_wb = Rotation3::from_axis_angle(&Vector3::y_axis(), -scene.terrain.slope);
    if let Some(pcm) = super::rocks::build_pcm(scene, &rot_wb)? {
        out.push(Box::new(pcm));
    }
    Ok(out)
}

/// Slip from the wheel surface speed ω r_ref and the hub speed v_x (DESIGN.md §8).
pub fn slip_of(omega_r: f64, vx: f64) -> (f64, bool) {
    if omega_r.abs() < 1e-4 && vx.abs() < 1e-4 {
        return (0.0, false);
    }
    let s = if omega_r.abs() >= vx.abs() {
        1.0 - vx / omega_r
    } else {
        omega_r / vx - 1.0
    };
    if s > 1.0 {
        (1.0, true)
    } else if s < -1.0 {
        (-1.0, true)
    } else {
        (s, false)
    }
}

/// The channel names of the time series and of the window statistics.
fn channel_names(model: &Model, _rig: RigKind) -> (Vec<String>, Vec<String>) {
    let mut names = vec!["time".to_string()];
    for c in ["x", "y", "z", "roll", "pitch", "yaw", "speed"] {
        names.push(format!("chassis.{c}"));
    }
    for w in &model.wheels {
        names.push(format!("hub_height_m.{}", w.name));
        names.push(format!("slip.{}", w.name));
        names.push(format!("wheel_speed_ms.{}", w.name));
        names.push(format!("hub_speed_ms.{}", w.name));
        names.push(format!("sinkage_m.{}", w.name));
        names.push(format!("wheel_load_n.{}", w.name));
        names.push(format!("soil_power_w.{}", w.name));
        names.push(format!("rim_deflection_m.{}", w.name));
        names.push(format!("contact_length_m.{}", w.name));
        names.push(format!("rolling_radius_m.{}", w.name));
    }
    for d in &model.drives {
        names.push(format!("drive_torque_nm.{}", d.name));
        names.push(format!("drive_power_w.{}", d.name));
        names.push(format!("drive_speed_rads.{}", d.name));
    }
    for n in &model.dof_names {
        names.push(format!("joint_q.{n}"));
    }
    names.push("drawbar_pull_n".into());
    names.push("drawbar_pull_coefficient".into());
    if model.lateral_dof.is_some() {
        names.push("lateral_force_n".into());
    }
    if model.plate.is_some() {
        names.push("sinkage_m.plate".into());
        names.push("load_n.plate".into());
    }
    let stats = names[1..].to_vec();
    (names, stats)
}

/// The rig's phase times, from the scene where it fixes them. On soil the carriage's steady
/// window starts after the wheel has travelled two patch lengths (so it has left its
/// static imprint), at least 1 s after the ramp; the window then spans 4 s.
fn default_timing(model: &Model, scene: &Scene, warnings: &mut Vec<String>) -> Timing {
    let rig = &scene.rig;
    let (settle, ramp_len, run) = match rig.kind {
        RigKind::Drive => (1.0, 1.0, 5.0),
        RigKind::Park => (1.0, 0.0, 10.0),
        RigKind::Carriage => (1.0, 1.0, 5.0),
        RigKind::Plate => (2.0, 0.0, 1.0),
        RigKind::StepLoad => (0.0, 0.0, 2.0),
        RigKind::FreeCarriage => (1.0, 0.0, 10.0),
        _ => (1.0, 1.0, 5.0),
    };
    let settle = rig.settle.unwrap_or(settle);
    let ramp_len = rig.ramp.unwrap_or(ramp_len);
    let mut lead = 0.0;
    let mut run = run;
    if let Some(soil) = scene.soil() {
        let (z_s, _) = super::soil::reference_sinkage(model, scene, soil);
        let w = super::soil::reference_load(model, scene);
        if rig.kind == RigKind::Carriage
            && let Some(wheel) = model.wheels.first()
        {
            let patch = 2.0 * (2.0 * wheel.params.r_ref * z_s).sqrt();
            let (_, v) = rig.wheel_and_carriage_speed();
            lead = if v > 1e-6 {
                (2.0 * patch / v).clamp(1.0, 20.0)
            } else {
                1.0
            };
            run = 4.0;
            // a grousered wheel's drawbar pull pulses once per grouser pitch: the window
            // spans a whole number of pitches (at least 4 s)
            let (v_wheel, _) = rig.wheel_and_carriage_speed();
            if let Some(g) = wheel.params.grousers
                && v_wheel > 1e-6
            {
                let pitch_time =
                    std::f64::consts::TAU / g.count as f64 * wheel.params.r_ref / v_wheel;
                run = (run / pitch_time).ceil() * pitch_time;
            }
        }
        // the load ramp should span at least 20 natural periods of the loaded slide
        if matches!(rig.kind, RigKind::Plate | RigKind::Carriage) && z_s > 0.0 {
            let moving = model.vertical_dof.map_or(0.0, |v| {
                let b = model.dof_body[v];
                (0..model.bodies.len())
                    .filter(|&i| model.is_ancestor(b, i))
                    .map(|i| model.bodies[i].inertial.mass)
                    .sum()
            });
            let k_t = soil.n * w / z_s;
            if moving > 0.0 && k_t > 0.0 {
                let period = std::f64::consts::TAU * (moving / k_t).sqrt();
                if settle < 20.0 * period {
                    warnings.push(format!(
                        "the load ramp ({settle:.3} s) is shorter than 20 natural periods of the \
                         loaded slide ({:.3} s): the settled sinkage may overshoot",
                        20.0 * period
                    ));
                }
            }
        }
    }
    let duration = scene.duration.unwrap_or(settle + ramp_len + lead + run);
    // a carriage driven into its rail's end stop measures the stop, not the soil
    if rig.kind == RigKind::Carriage
        && let Some(h) = model.horizontal_dof
        && let body = &model.bodies[model.dof_body[h]]
        && let Some([_, end]) = body.limit
    {
        let (_, v) = rig.wheel_and_carriage_speed();
        // the half-cosine speed ramp from `settle` covers half its length at full speed
        let travel = v * (duration - settle - 0.5 * ramp_len).max(0.0);
        if travel > end {
            warnings.push(format!(
                "the carriage travels {travel:.1} m in {duration} s but its rail (joint {}) \
                 ends at {end} m: from t ≈ {:.0} s the end stop, not the soil, sets the drawbar \
                 pull; shorten the run or slow the carriage",
                body.joint_name,
                settle + 0.5 * ramp_len + end / v
            ));
        }
    }
    let window = scene
        .window
        .unwrap_or([(settle + ramp_len + lead).min(duration), duration]);
    Timing {
        settle,
        ramp: ramp_len,
        duration,
        window,
    }
}
