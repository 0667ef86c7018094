//! Evaluating points of the search space: decode → patched design (and stand-in bed) →
//! compiled model → one simulation per scene → dimensionless terms, constraint penalties and
//! the objective. Failures (an invalid design, a simulation that diverged, a metric that is
//! not finite) score +inf and carry their message; nothing here returns NaN to a solver.
//!
//! A batch is evaluated in three parallel stages (prepare every point, run every
//! point × scene pair, combine per point), each collecting into indexed slots, so the result
//! does not depend on the thread count or on the order the pool runs the tasks.

use std::sync::Arc;

use rayon::prelude::*;

use super::objective::{
    AnalyticFunction, Concept, Metric, Objective, ProblemKind, SceneEntry, StandInLoad,
};
use super::seeds;
use crate::design::variables::set_in_tree;
use crate::design::{Design, DesignSpec, DriveRole};
use crate::error::Error;
use crate::model::Model;
use crate::scene::sim::SimOptions;
use crate::scene::{Outcome, RigKind, Scene};

/// A point to evaluate: its encoding, its decoded values, and the random-scene seed of its
/// generation (common random numbers).
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    pub u: Vec<f64>,
    pub values: Vec<f64>,
    pub crn_seed: u64,
}

/// The metrics of one scene that terms read, with the raw values behind them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SceneMetrics {
    /// DP/W (window mean).
    pub drawbar_pull_coefficient: f64,
    pub drawbar_pull_n: f64,
    pub drawbar_pull_stderr_n: f64,
    /// Largest wheel sinkage (m) and its ratio to that wheel's r_ref.
    pub sinkage_m: f64,
    pub sinkage_ratio: f64,
    /// Mean wheel slip and mean wheel load (N).
    pub slip: f64,
    pub wheel_load_n: f64,
    /// Largest drive torque of the drives (N·m): |mean|, filtered peak, RMS.
    pub torque_mean_nm: f64,
    pub torque_peak_nm: f64,
    pub torque_rms_nm: f64,
    /// The same divided by (wheel load × r_ref) of the drive's wheel, largest over drives.
    pub mean_torque_ratio: f64,
    pub peak_torque_ratio: f64,
    pub rms_torque_ratio: f64,
    /// Total mean drive power (W) and P / (Σ wheel load × travel speed).
    pub power_w: f64,
    pub specific_power: f64,
    /// The rig's prescribed slip (for drawbar pull vs slip).
    pub rig_slip: f64,
    pub steps: u64,
}

impl SceneMetrics {
    /// The value of a per-scene metric.
    pub fn get(&self, m: Metric) -> f64 {
        match m {
            Metric::DrawbarPullCoefficient => self.drawbar_pull_coefficient,
            Metric::Sinkage => self.sinkage_ratio,
            Metric::PeakTorque => self.peak_torque_ratio,
            Metric::RmsTorque => self.rms_torque_ratio,
            Metric::MeanTorque => self.mean_torque_ratio,
            Metric::SpecificPower => self.specific_power,
            Metric::GradeabilityDeg => self.drawbar_pull_coefficient.atan().to_degrees(),
            Metric::Mass | Metric::MassKg | Metric::F => f64::NAN,
        }
    }
}

/// One scene's result.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneResult {
    pub name: String,
    pub metrics: Option<SceneMetrics>,
    pub failure: Option<String>,
    /// Wall time of the simulation (s).
    pub wall_s: f64,
}

/// The evaluation of one point.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// Index of the concept evaluated.
    pub concept: usize,
    /// Term values as they enter the objective (relative terms divided by the baseline).
    pub terms: Vec<f64>,
    /// Term values before the division by the baseline.
    pub raw_terms: Vec<f64>,
    /// The value of each constraint's metric (on its worst scene) and its penalty.
    pub constraints: Vec<f64>,
    pub penalties: Vec<f64>,
    /// Σ weight × (±term) + Σ penalty; +inf on failure, never NaN.
    pub objective: f64,
    /// Mass of the design (kg), NaN for analytic problems.
    pub mass_kg: f64,
    pub failure: Option<String>,
    pub scenes: Vec<SceneResult>,
    /// Wall time of the whole evaluation (s).
    pub wall_s: f64,
}

impl Evaluation {
    fn failed(concept: usize, n_terms: usize, n_cons: usize, message: String) -> Self {
        Evaluation {
            concept,
            terms: vec![f64::NAN; n_terms],
            raw_terms: vec![f64::NAN; n_terms],
            constraints: vec![f64::NAN; n_cons],
            penalties: vec![f64::NAN; n_cons],
            objective: f64::INFINITY,
            mass_kg: f64::NAN,
            failure: Some(message),
            scenes: Vec::new(),
            wall_s: 0.0,
        }
    }

    /// Every constraint satisfied (and the evaluation succeeded).
    pub fn feasible(&self) -> bool {
        self.failure.is_none() && self.penalties.iter().all(|p| *p == 0.0)
    }
}

/// The baseline's values that relative terms and the mass ratio divide by.
#[derive(Debug, Clone, PartialEq)]
pub struct Baseline {
    pub raw_terms: Vec<f64>,
    pub mass_kg: f64,
}

/// Evaluates points of an objective.
#[derive(Debug, Clone)]
pub struct Evaluator {
    pub objective: Arc<Objective>,
    pub baseline: Option<Baseline>,
    /// Scene overrides on top of the objective's (the finalists' re-evaluation).
    pub extra_set: Vec<(String, toml::Value)>,
}

/// A point made ready to simulate.
struct Prepared {
    concept: usize,
    mass: f64,
    model: Model,
    scenes: Vec<Scene>,
}

impl Evaluator {
    pub fn new(objective: Arc<Objective>) -> Self {
        Self {
            objective,
            baseline: None,
            extra_set: Vec::new(),
        }
    }

    /// Evaluate a batch in the given pool; results in the order of `points`.
    pub fn evaluate_batch(&self, points: &[Point], pool: &rayon::ThreadPool) -> Vec<Evaluation> {
        pool.install(|| match &self.objective.problem {
            ProblemKind::Analytic(_) => points.par_iter().map(|p| self.analytic(p)).collect(),
            ProblemKind::Simulation { concepts, scenes } => {
                self.simulate_batch(points, concepts, scenes)
            }
        })
    }

    fn simulate_batch(
        &self,
        points: &[Point],
        concepts: &[Concept],
        scenes: &[SceneEntry],
    ) -> Vec<Evaluation> {
        let prepared: Vec<Result<Prepared, (usize, String)>> = points
            .par_iter()
            .map(|p| self.prepare(p, concepts, scenes))
            .collect();
        // every point × scene pair of the prepared points, in index order
        let tasks: Vec<(usize, usize)> = prepared
            .iter()
            .enumerate()
            .filter(|(_, p)| p.is_ok())
            .flat_map(|(i, _)| (0..scenes.len()).map(move |s| (i, s)))
            .collect();
        let results: Vec<SceneResult> = tasks
            .par_iter()
            .map(|&(i, s)| {
                let p = prepared[i]
                    .as_ref()
                    .expect("only prepared points have tasks");
                run_scene(&scenes[s].name, &p.model, &p.scenes[s])
            })
            .collect();
        let mut by_point: Vec<Vec<SceneResult>> = vec![Vec::new(); points.len()];
        for ((i, _), r) in tasks.iter().zip(results) {
            by_point[*i].push(r);
        }
        let n_terms = self.objective.terms.len();
        let n_cons = self.objective.constraints.len();
        prepared
            .into_iter()
            .zip(by_point)
            .map(|(p, results)| match p {
                Err((concept, m)) => Evaluation::failed(concept, n_terms, n_cons, m),
                Ok(p) => {
                    let mut e = self.combine(p.concept, p.mass, results);
                    // wall time of an evaluation: its own simulations (the batch overlaps them)
                    e.wall_s = e.scenes.iter().map(|s| s.wall_s).fold(0.0, |a, b| a + b);
                    e
                }
            })
            .collect()
    }

    /// Decode a point into its concept, designs, model and scenes.
    fn prepare(
        &self,
        p: &Point,
        concepts: &[Concept],
        scenes: &[SceneEntry],
    ) -> Result<Prepared, (usize, String)> {
        let obj = &self.objective;
        let concept = if obj.concept_variable {
            (p.values[0].round().max(0.0) as usize).min(concepts.len() - 1)
        } else {
            0
        };
        let fail = |m: String| (concept, m);
        let c = &concepts[concept];
        let (rover, bed) = self.designs_at(p, c).map_err(fail)?;
        let sim_design = bed.as_ref().unwrap_or(&rover);
        let model = Model::compile(sim_design).map_err(|e| fail(format!("model: {e}")))?;
        let mut out = Vec::with_capacity(scenes.len());
        for entry in scenes {
            let mut scene = entry.scene.clone();
            let set = |scene: Scene, key: &str, value: toml::Value| {
                scene
                    .with_key(key, value)
                    .map_err(|e| fail(format!("scene {}: {e}", entry.name)))
            };
            for (v, &x) in obj.space.variables.iter().zip(&p.values) {
                if v.key.is_empty() || v.is_design_variable() {
                    continue;
                }
                scene = set(scene, &v.key, number(x, v.integer))?;
            }
            for (k, v) in &self.extra_set {
                scene = set(scene, k, v.clone())?;
            }
            if let Some(k) = &entry.seed_key {
                scene = set(scene, k, toml::Value::Integer((p.crn_seed >> 33) as i64))?;
            }
            if let Some(si) = &c.stand_in {
                let load = match si.load {
                    StandInLoad::Scene => None,
                    StandInLoad::Newtons(n) => Some(n),
                    StandInLoad::RoverShare => {
                        let g = scene.gravity;
                        let share = rover.mass() * g / rover.wheels.len().max(1) as f64;
                        Some((share - moving_mass(&model) * g).max(0.0))
                    }
                };
                if let Some(l) = load {
                    scene = set(scene, "rig.load", toml::Value::Float(l))?;
                }
            }
            out.push(scene);
        }
        Ok(Prepared {
            concept,
            mass: rover.mass(),
            model,
            scenes: out,
        })
    }

    /// The model and the scenes a point is simulated with (as [`Evaluator::evaluate_batch`]
    /// runs them), or why it cannot be built.
    pub fn model_and_scenes(&self, p: &Point) -> Result<(Model, Vec<Scene>), String> {
        match &self.objective.problem {
            ProblemKind::Analytic(_) => Err("an analytic problem simulates nothing".into()),
            ProblemKind::Simulation { concepts, scenes } => self
                .prepare(p, concepts, scenes)
                .map(|p| (p.model, p.scenes))
                .map_err(|(_, m)| m),
        }
    }

    /// The design at a point (with the stand-in bed, if any): what the search found, ready to
    /// save.
    pub fn designs_at(&self, p: &Point, c: &Concept) -> Result<(Design, Option<Design>), String> {
        let obj = &self.objective;
        let pairs: Vec<(String, toml::Value)> = obj
            .space
            .variables
            .iter()
            .zip(&p.values)
            .filter(|(v, _)| !v.key.is_empty() && v.is_design_variable())
            .map(|(v, &x)| (v.key.clone(), number(x, v.integer)))
            .collect();
        let rover = patch_design(&c.design, &pairs).map_err(|m| {
            let vals: Vec<String> = pairs.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            format!("invalid design at {}: {m}", vals.join(", "))
        })?;
        let bed = match &c.stand_in {
            None => None,
            Some(si) => {
                let tree = toml::Value::try_from(&rover.spec).map_err(|e| e.to_string())?;
                let copied: Vec<(String, toml::Value)> = si
                    .copy
                    .iter()
                    .filter_map(|k| lookup(&tree, k).map(|v| (k.clone(), v.clone())))
                    .collect();
                Some(
                    patch_design(&si.bed, &copied)
                        .map_err(|m| format!("invalid stand-in test bed: {m}"))?,
                )
            }
        };
        Ok((rover, bed))
    }

    /// The concept a point selects.
    pub fn concept_of(&self, p: &Point) -> usize {
        match &self.objective.problem {
            ProblemKind::Simulation { concepts, .. } if self.objective.concept_variable => {
                (p.values[0].round().max(0.0) as usize).min(concepts.len() - 1)
            }
            _ => 0,
        }
    }

    /// Terms, constraints and the objective from a point's scene results.
    fn combine(&self, concept: usize, mass: f64, scenes: Vec<SceneResult>) -> Evaluation {
        let obj = &self.objective;
        let n_terms = obj.terms.len();
        let n_cons = obj.constraints.len();
        let failures: Vec<String> = scenes
            .iter()
            .filter_map(|s| s.failure.as_ref().map(|f| format!("scene {}: {f}", s.name)))
            .collect();
        if !failures.is_empty() {
            let mut e = Evaluation::failed(concept, n_terms, n_cons, failures.join("; "));
            e.mass_kg = mass;
            e.scenes = scenes;
            return e;
        }
        let metrics: Vec<SceneMetrics> = scenes
            .iter()
            .map(|s| {
                s.metrics
                    .clone()
                    .expect("a scene without failure has metrics")
            })
            .collect();
        let weights: Vec<f64> = obj.scenes().iter().map(|s| s.weight).collect();
        let mass_ratio = match &self.baseline {
            Some(b) if b.mass_kg > 0.0 => mass / b.mass_kg,
            _ => 1.0,
        };
        let value = |m: Metric, scene: Option<usize>| -> f64 {
            match m {
                Metric::Mass => mass_ratio,
                Metric::MassKg => mass,
                Metric::F => f64::NAN,
                _ => match scene {
                    Some(s) => metrics[s].get(m),
                    None => {
                        let wsum: f64 = weights.iter().sum();
                        metrics
                            .iter()
                            .zip(&weights)
                            .map(|(x, w)| w * x.get(m))
                            .sum::<f64>()
                            / wsum
                    }
                },
            }
        };
        let raw: Vec<f64> = obj.terms.iter().map(|t| value(t.metric, t.scene)).collect();
        self.finish(concept, mass, raw, scenes, |c| {
            // a constraint holds on every scene: its value on the worst one
            match (c.metric.per_scene(), c.scene) {
                (false, _) => value(c.metric, None),
                (true, Some(s)) => value(c.metric, Some(s)),
                (true, None) => (0..metrics.len()).map(|s| value(c.metric, Some(s))).fold(
                    f64::NAN,
                    |worst, v| {
                        if worst.is_nan() || c.penalty_of(v) > c.penalty_of(worst) {
                            v
                        } else {
                            worst
                        }
                    },
                ),
            }
        })
    }

    /// An evaluation scored again with the current baseline (no simulation).
    pub fn rescore(&self, e: &Evaluation) -> Evaluation {
        if e.failure.is_some() {
            return e.clone();
        }
        let constraints = e.constraints.clone();
        let cons = &self.objective.constraints;
        let mut out = self.finish(
            e.concept,
            e.mass_kg,
            e.raw_terms.clone(),
            e.scenes.clone(),
            |c| {
                cons.iter()
                    .position(|x| std::ptr::eq(x, c))
                    .map_or(f64::NAN, |k| constraints[k])
            },
        );
        out.wall_s = e.wall_s;
        out
    }

    /// Apply baseline division, penalties and the weighted sum.
    fn finish(
        &self,
        concept: usize,
        mass: f64,
        raw: Vec<f64>,
        scenes: Vec<SceneResult>,
        constraint_value: impl Fn(&super::objective::Constraint) -> f64,
    ) -> Evaluation {
        let obj = &self.objective;
        let terms: Vec<f64> = obj
            .terms
            .iter()
            .zip(&raw)
            .enumerate()
            .map(|(k, (t, &x))| match (&self.baseline, t.relative) {
                (Some(b), true) => x / b.raw_terms[k],
                _ => x,
            })
            .collect();
        let constraints: Vec<f64> = obj.constraints.iter().map(&constraint_value).collect();
        let penalties: Vec<f64> = obj
            .constraints
            .iter()
            .zip(&constraints)
            .map(|(c, &v)| c.penalty_of(v))
            .collect();
        let bad = obj
            .terms
            .iter()
            .zip(&terms)
            .map(|(t, v)| (t.name.as_str(), *v))
            .chain(
                obj.constraints
                    .iter()
                    .zip(&constraints)
                    .map(|(c, v)| (c.name.as_str(), *v)),
            )
            .find(|(_, v)| !v.is_finite());
        let objective = obj
            .terms
            .iter()
            .zip(&terms)
            .map(|(t, &x)| {
                if t.maximise {
                    -t.weight * x
                } else {
                    t.weight * x
                }
            })
            .fold(0.0, |a, b| a + b)
            + penalties.iter().fold(0.0, |a, b| a + b);
        let (objective, failure) = match bad {
            Some((name, v)) => (f64::INFINITY, Some(format!("{name} is not finite ({v})"))),
            None if !objective.is_finite() => (
                f64::INFINITY,
                Some(format!("the objective is not finite ({objective})")),
            ),
            None => (objective, None),
        };
        Evaluation {
            concept,
            terms,
            raw_terms: raw,
            constraints,
            penalties,
            objective,
            mass_kg: mass,
            failure,
            scenes,
            wall_s: 0.0,
        }
    }

    fn analytic(&self, p: &Point) -> Evaluation {
        let started = std::time::Instant::now();
        let ProblemKind::Analytic(a) = &self.objective.problem else {
            unreachable!("analytic evaluation of a simulation problem")
        };
        if a.delay_ms > 0 {
            std::thread::sleep(std::time::Duration::from_millis(a.delay_ms));
        }
        let n_terms = self.objective.terms.len();
        let n_cons = self.objective.constraints.len();
        if let Some(limit) = a.fail_above
            && p.values.first().is_some_and(|&x| x > limit)
        {
            return Evaluation::failed(
                0,
                n_terms,
                n_cons,
                format!(
                    "forced failure: {} = {} > fail_above = {limit}",
                    self.objective.space.variables[0].name, p.values[0]
                ),
            );
        }
        let x = &p.values;
        let mut f = match a.function {
            AnalyticFunction::Sphere => {
                x.iter().zip(&a.optimum).map(|(x, o)| (x - o).powi(2)).sum()
            }
            AnalyticFunction::Rosenbrock => x
                .windows(2)
                .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
                .sum::<f64>(),
        };
        if a.noise > 0.0 {
            // common to the generation: it shifts every design of a generation alike
            f += a.noise * seeds::normal(p.crn_seed);
        }
        let mut e = self.finish(0, f64::NAN, vec![f; n_terms], Vec::new(), |_| f);
        e.wall_s = started.elapsed().as_secs_f64();
        e
    }
}

/// A TOML number for a variable value.
fn number(x: f64, integer: bool) -> toml::Value {
    if integer {
        toml::Value::Integer(x.round() as i64)
    } else {
        toml::Value::Float(x)
    }
}

/// The value at a dotted key path of a TOML tree.
pub fn lookup<'a>(tree: &'a toml::Value, key: &str) -> Option<&'a toml::Value> {
    key.split('.').try_fold(tree, |node, part| node.get(part))
}

/// A design with several keys changed at once and re-validated once (an intermediate state
/// of one-at-a-time patching may be invalid where the final one is not). TOML keys are
/// patched together; URDF keys (`joint.…`, `link.…`) one after the other.
pub fn patch_design(base: &Design, pairs: &[(String, toml::Value)]) -> Result<Design, String> {
    let (urdf_keys, spec_keys): (Vec<_>, Vec<_>) = pairs
        .iter()
        .partition(|(k, _)| k.starts_with("joint.") || k.starts_with("link."));
    let mut design = if spec_keys.is_empty() {
        base.clone()
    } else {
        let mut tree = toml::Value::try_from(&base.spec).map_err(|e| e.to_string())?;
        for (k, v) in &spec_keys {
            set_in_tree(&mut tree, k, v.clone()).map_err(|m| format!("{k}: {m}"))?;
        }
        let text = toml::to_string(&tree).map_err(|e| e.to_string())?;
        let spec: DesignSpec = toml::from_str(&text).map_err(|e| e.message().trim().to_string())?;
        base.rebuilt(spec, base.urdf.clone())
            .map_err(|e| message_of(&e))?
    };
    for (k, v) in urdf_keys {
        design = design.with_key(k, v.clone()).map_err(|e| message_of(&e))?;
    }
    Ok(design)
}

fn message_of(e: &Error) -> String {
    match e {
        Error::Input(ie) => match &ie.what {
            Some(w) => format!("{w}: {}", ie.message),
            None => ie.message.clone(),
        },
        Error::Inputs(v) => v
            .iter()
            .map(|ie| match &ie.what {
                Some(w) => format!("{w}: {}", ie.message),
                None => ie.message.clone(),
            })
            .collect::<Vec<_>>()
            .join("; "),
        Error::Override { key, message } => format!("{key}: {message}"),
        other => other.to_string(),
    }
}

/// Mass on the vertical slide of a test bed (kg).
fn moving_mass(model: &Model) -> f64 {
    model.vertical_dof.map_or(0.0, |v| {
        let b = model.dof_body[v];
        (0..model.bodies.len())
            .filter(|&i| model.is_ancestor(b, i))
            .map(|i| model.bodies[i].inertial.mass)
            .sum()
    })
}

/// Run one scene and read its metrics.
fn run_scene(name: &str, model: &Model, scene: &Scene) -> SceneResult {
    let options = SimOptions {
        record_series: false,
        ..SimOptions::default()
    };
    let out = match crate::scene::analytic::run_scene(model, scene, options) {
        Ok(out) => out,
        Err(e) => {
            return SceneResult {
                name: name.to_string(),
                metrics: None,
                failure: Some(format!("cannot set up the simulation: {e}")),
                wall_s: 0.0,
            };
        }
    };
    let wall_s = out.wall_s;
    if let Some(f) = &out.failure {
        return SceneResult {
            name: name.to_string(),
            metrics: None,
            failure: Some(format!(
                "simulation failed at t = {:.4} s: {}: {}",
                f.time, f.body, f.cause
            )),
            wall_s,
        };
    }
    match scene_metrics(model, scene, &out) {
        Ok(m) => SceneResult {
            name: name.to_string(),
            metrics: Some(m),
            failure: None,
            wall_s,
        },
        Err(m) => SceneResult {
            name: name.to_string(),
            metrics: None,
            failure: Some(m),
            wall_s,
        },
    }
}

/// The metrics terms read, from an outcome (DESIGN.md §9 names).
pub fn scene_metrics(model: &Model, scene: &Scene, out: &Outcome) -> Result<SceneMetrics, String> {
    let mean = |k: &str| {
        out.metrics
            .get(k)
            .copied()
            .or_else(|| out.stats.get(k).map(|s| s.mean))
            .unwrap_or(0.0)
    };
    let mut m = SceneMetrics {
        drawbar_pull_coefficient: mean("drawbar_pull_coefficient"),
        drawbar_pull_n: mean("drawbar_pull_n"),
        drawbar_pull_stderr_n: out.stats.get("drawbar_pull_n").map_or(0.0, |s| s.stderr),
        rig_slip: scene.rig.slip,
        steps: out.counters.steps,
        ..SceneMetrics::default()
    };
    let n_w = model.wheels.len().max(1) as f64;
    let mut load_sum = 0.0;
    for w in &model.wheels {
        let z = mean(&format!("sinkage_m.{}", w.name));
        m.sinkage_ratio = m.sinkage_ratio.max(z / w.params.r_ref);
        m.sinkage_m = m.sinkage_m.max(z);
        m.slip += mean(&format!("slip.{}", w.name)) / n_w;
        load_sum += mean(&format!("wheel_load_n.{}", w.name));
    }
    m.wheel_load_n = load_sum / n_w;
    for d in model.drives.iter().filter(|d| d.role == DriveRole::Drive) {
        let Some(w) = model.wheels.iter().find(|w| w.dof == d.dof) else {
            continue;
        };
        let Some(s) = out.stats.get(&format!("drive_torque_nm.{}", d.name)) else {
            continue;
        };
        let load = mean(&format!("wheel_load_n.{}", w.name));
        if load.is_nan() || load <= 1e-9 {
            return Err(format!(
                "wheel {} carries no load ({load} N): the torque terms are undefined",
                w.name
            ));
        }
        let scale = load * w.params.r_ref;
        m.torque_mean_nm = m.torque_mean_nm.max(s.mean.abs());
        m.torque_peak_nm = m.torque_peak_nm.max(s.peak);
        m.torque_rms_nm = m.torque_rms_nm.max(s.rms);
        m.mean_torque_ratio = m.mean_torque_ratio.max(s.mean.abs() / scale);
        m.peak_torque_ratio = m.peak_torque_ratio.max(s.peak / scale);
        m.rms_torque_ratio = m.rms_torque_ratio.max(s.rms / scale);
        m.power_w += mean(&format!("drive_power_w.{}", d.name));
    }
    let travel = match scene.rig.kind {
        RigKind::Carriage => scene.rig.wheel_and_carriage_speed().1,
        _ => mean("chassis.speed"),
    };
    m.specific_power = if load_sum > 0.0 && travel.abs() > 1e-9 {
        m.power_w / (load_sum * travel.abs())
    } else {
        f64::NAN
    };
    Ok(m)
}
