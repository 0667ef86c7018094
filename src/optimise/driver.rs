//! One optimisation run, start to finish: the baseline, the search (argmin executor with
//! the harness, the solver and the observer), the finalists' re-evaluation, the
//! one-at-a-time sensitivity, and the outputs (best design as TOML + URDF, history and
//! timings CSV, result JSON, checkpoint, report).

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use argmin::core::observers::ObserverMode;
use argmin::core::{Executor, Solver, State};
use serde_json::{Value, json};

use super::checkpoint::{self, Identity};
use super::cmaes::{CmaEs, PointState};
use super::evaluate::{Baseline, Evaluation, Evaluator, Point, lookup};
use super::harness::{Harness, Record};
use super::objective::{Objective, ProblemKind, SolverKind};
use super::progress::{RunObserver, bar};
use super::rerank::Reranking;
use super::sampling::{GridSearch, RandomSearch};
use super::seeds::{self, Stream};
use super::space::SpaceVariable;
use super::swarm::{Swarm, SwarmFactors, SwarmState};
use crate::design::Design;
use crate::error::Error;
use crate::report::{history, optimisation, prepare_output_dir, write_atomic};

/// How to run an objective (the command line's choices).
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Override the objective's seed and budget.
    pub seed: Option<u64>,
    pub budget: Option<u64>,
    /// Size of the evaluation thread pool. Results do not depend on it.
    pub threads: usize,
    /// Continue from `out/checkpoint.json` if it exists.
    pub resume: bool,
    pub out: PathBuf,
    /// Show the progress bar.
    pub progress: bool,
    /// Stop after the current generation when set (Ctrl-C).
    pub stop: Option<&'static AtomicBool>,
    /// Write the Markdown/HTML report.
    pub report: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            seed: None,
            budget: None,
            threads: 1,
            resume: false,
            out: PathBuf::from("optimise-out"),
            progress: false,
            stop: None,
            report: true,
        }
    }
}

/// A point with its full evaluation (scene metrics included).
#[derive(Debug, Clone)]
pub struct Scored {
    pub point: Point,
    pub evaluation: Evaluation,
}

/// A finalist: a distinct good design of the search, re-evaluated.
#[derive(Debug, Clone)]
pub struct Finalist {
    /// Its record in the history.
    pub record: usize,
    pub search_objective: f64,
    /// The re-evaluation (the first random-scene seed's, with the seed-averaged objective).
    pub scored: Scored,
    /// Whether the re-evaluation reproduced the search's objective bit for bit (expected
    /// when neither random scenes nor finalist overrides change the evaluation).
    pub reproduced: bool,
}

/// One point of the one-at-a-time sensitivity.
#[derive(Debug, Clone)]
pub struct SensitivityPoint {
    pub variable: usize,
    /// Offset from the optimum in [0, 1] units, and in levels for a discrete variable.
    pub offset_u: f64,
    pub levels: i64,
    pub value: f64,
    pub objective: f64,
    pub failure: Option<String>,
}

/// Everything a run produced.
#[derive(Debug, Clone)]
pub struct RunResult {
    pub objective: Arc<Objective>,
    pub solver: SolverKind,
    pub seed: u64,
    pub threads: usize,
    pub budget: u64,
    pub population: usize,
    pub records: Vec<Record>,
    pub generations: u64,
    pub resumed_generations: u64,
    /// The baseline at the search's settings, and at the finalists' (their `set`), which
    /// is what the best design is compared with (the same as the first without a `set`).
    pub baseline: Option<Scored>,
    pub final_baseline: Option<Scored>,
    /// Variables for which the baseline design has no value (the midpoint was used).
    pub baseline_midpoints: Vec<String>,
    pub best_record: Option<usize>,
    /// The chosen design: the best finalist after re-evaluation (the search's best when the
    /// run was interrupted).
    pub best: Option<Scored>,
    pub finalists: Vec<Finalist>,
    /// How the finalists' order changed at the re-evaluation's fidelity (two or more
    /// finalists): the multi-fidelity check of a screened search.
    pub reranking: Option<Reranking>,
    pub sensitivity: Vec<SensitivityPoint>,
    pub interrupted: bool,
    pub termination: String,
    /// Whole run, the search, and the time inside evaluations (s).
    pub wall_s: f64,
    pub search_wall_s: f64,
    pub eval_wall_s: f64,
    /// Evaluations outside the search budget: baseline, finalists, sensitivity.
    pub final_evaluations: usize,
    pub out: PathBuf,
    pub files: Vec<PathBuf>,
    pub notes: Vec<String>,
}

impl RunResult {
    pub fn evaluations(&self) -> usize {
        self.records.len()
    }

    pub fn simulated(&self) -> usize {
        self.records.iter().filter(|r| !r.cached).count()
    }

    pub fn failed(&self) -> usize {
        self.records.iter().filter(|r| r.failure.is_some()).count()
    }

    /// Evaluations per second of the search (replayed generations excluded).
    pub fn evaluations_per_s(&self) -> f64 {
        let evaluated = self
            .records
            .iter()
            .filter(|r| !r.cached && r.generation >= self.resumed_generations)
            .count();
        if self.eval_wall_s > 0.0 {
            evaluated as f64 / self.eval_wall_s
        } else {
            0.0
        }
    }

    /// The result as one JSON object (`--json`).
    pub fn to_json(&self) -> Value {
        let obj = &self.objective;
        let vars = |values: &[f64]| -> Value {
            Value::Object(
                obj.space
                    .variables
                    .iter()
                    .zip(values)
                    .map(|(v, &x)| (v.name.clone(), num(x)))
                    .collect(),
            )
        };
        let named = |names: Vec<&str>, values: &[f64]| -> Value {
            Value::Object(
                names
                    .into_iter()
                    .zip(values)
                    .map(|(n, &x)| (n.to_string(), num(x)))
                    .collect(),
            )
        };
        let term_names: Vec<&str> = obj.terms.iter().map(|t| t.name.as_str()).collect();
        let cons_names: Vec<&str> = obj.constraints.iter().map(|c| c.name.as_str()).collect();
        let scored = |s: &Scored| {
            json!({
                "concept": concept_name(obj, s.evaluation.concept),
                "variables": vars(&s.point.values),
                "terms": named(term_names.clone(), &s.evaluation.terms),
                "constraints": named(cons_names.clone(), &s.evaluation.constraints),
                "penalties": named(cons_names.clone(), &s.evaluation.penalties),
                "objective": num(s.evaluation.objective),
                "feasible": s.evaluation.feasible(),
                "mass_kg": num(s.evaluation.mass_kg),
                "failure": s.evaluation.failure,
            })
        };
        let best = self.best.as_ref();
        let search_best = self.best_record.map(|i| &self.records[i]);
        json!({
            "objective_name": obj.name,
            "file": obj.path.display().to_string(),
            "solver": self.solver.name(),
            "seed": self.seed,
            "threads": self.threads,
            "budget": self.budget,
            "population": self.population,
            "concept": best.map(|b| concept_name(obj, b.evaluation.concept)),
            "variables": best.map(|b| vars(&b.point.values)),
            "terms": best.map(|b| named(term_names.clone(), &b.evaluation.terms)),
            "penalties": best.map(|b| named(cons_names.clone(), &b.evaluation.penalties)),
            "objective": best.map(|b| num(b.evaluation.objective)),
            "feasible": best.map(|b| b.evaluation.feasible()),
            "search_objective": search_best.map(|r| num(r.objective)),
            "baseline": self.final_baseline.as_ref().or(self.baseline.as_ref()).map(scored),
            "baseline_search": self.baseline.as_ref().map(scored),
            "finalists": self.finalists.iter().map(|f| json!({
                "evaluation": f.record,
                "variables": vars(&f.scored.point.values),
                "search_objective": num(f.search_objective),
                "objective": num(f.scored.evaluation.objective),
                "reproduced": f.reproduced,
            })).collect::<Vec<_>>(),
            "reranking": self.reranking.as_ref().map(|r| json!({
                "fine_rank": r.fine_rank,
                "kendall_tau": num(r.kendall_tau),
                "spearman_rho": num(r.spearman_rho),
                "chosen_search_rank": r.chosen_search_rank,
                "mean_abs_change": num(r.mean_abs_change),
                "search_s_per_eval": num(r.search_s_per_eval),
                "fine_s_per_eval": num(r.fine_s_per_eval),
                "cost_ratio": num(r.cost_ratio()),
            })),
            "sensitivity": self.sensitivity.iter().map(|s| json!({
                "variable": obj.space.variables[s.variable].name,
                "value": num(s.value),
                "offset_u": num(s.offset_u),
                "objective": num(s.objective),
            })).collect::<Vec<_>>(),
            "evaluations": self.evaluations(),
            "simulated": self.simulated(),
            "cached": self.records.iter().filter(|r| r.cached).count(),
            "failed": self.failed(),
            "failures": self.records.iter().filter_map(|r| r.failure.as_ref().map(|f| json!({
                "evaluation": r.evaluation, "message": f
            }))).take(20).collect::<Vec<_>>(),
            "final_evaluations": self.final_evaluations,
            "generations": self.generations,
            "resumed_generations": self.resumed_generations,
            "wall_s": self.wall_s,
            "search_wall_s": self.search_wall_s,
            "evaluations_per_s": self.evaluations_per_s(),
            "interrupted": self.interrupted,
            "termination": self.termination,
            "out": self.out.display().to_string(),
            "files": self.files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>(),
            "notes": self.notes,
        })
    }
}

/// A JSON number, or null where it is not finite (JSON has no infinity).
fn num(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

/// The name of concept k.
pub fn concept_name(obj: &Objective, k: usize) -> String {
    match &obj.problem {
        ProblemKind::Simulation { concepts, .. } => concepts
            .get(k)
            .map_or_else(|| format!("concept {k}"), |c| c.name.clone()),
        ProblemKind::Analytic(_) => "analytic".into(),
    }
}

/// The population a solver uses (never dependent on the thread count: results must not be).
pub fn population(obj: &Objective) -> usize {
    let n = obj.space.dim().max(1) as f64;
    obj.solver.population.unwrap_or(match obj.solver.kind {
        SolverKind::ParticleSwarm => 12,
        SolverKind::CmaEs => (4 + (3.0 * n.ln()).floor() as usize).max(6),
        SolverKind::Random | SolverKind::Grid => 8,
    })
}

/// The baseline design's value of every variable: its current value, or the middle of the
/// range where the design has none (those variables' names are the second list).
pub(crate) fn baseline_values(obj: &Objective) -> (Vec<f64>, Vec<String>) {
    let mut midpoints = Vec::new();
    let values = obj
        .space
        .variables
        .iter()
        .map(|v| {
            current_value(obj, v).unwrap_or_else(|| {
                midpoints.push(v.name.clone());
                0.5 * (v.min + v.max)
            })
        })
        .collect();
    (values, midpoints)
}

/// The value a design, scene or concept choice has before the search.
fn current_value(obj: &Objective, v: &SpaceVariable) -> Option<f64> {
    let ProblemKind::Simulation { concepts, scenes } = &obj.problem else {
        return None;
    };
    if v.key.is_empty() {
        return Some(0.0);
    }
    let as_f64 = |x: &toml::Value| match x {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    };
    if v.is_design_variable() {
        design_value(&concepts[0].design, &v.key)
    } else {
        let tree = toml::Value::try_from(&scenes.first()?.scene.spec).ok()?;
        lookup(&tree, &v.key).and_then(as_f64)
    }
}

/// The current value of a design key (TOML or URDF).
pub fn design_value(d: &Design, key: &str) -> Option<f64> {
    let parts: Vec<&str> = key.split('.').collect();
    match parts.as_slice() {
        ["joint", name, "origin", axis] => {
            let j = d.urdf.joints.iter().find(|j| j.name == *name)?;
            let k = ["x", "y", "z", "roll", "pitch", "yaw"]
                .iter()
                .position(|a| a == axis)?;
            Some(j.origin_xyz_rpy[k])
        }
        ["link", name, "mass"] => d
            .urdf
            .links
            .iter()
            .find(|l| l.name == *name)
            .map(|l| l.inertial.mass),
        _ => {
            let tree = toml::Value::try_from(&d.spec).ok()?;
            match lookup(&tree, key)? {
                toml::Value::Float(f) => Some(*f),
                toml::Value::Integer(i) => Some(*i as f64),
                _ => None,
            }
        }
    }
}

/// Run an objective.
pub fn run(objective: &Objective, options: &RunOptions) -> Result<RunResult, Error> {
    let started = Instant::now();
    let obj = Arc::new(objective.clone());
    let seed = options.seed.unwrap_or(obj.solver.seed);
    let budget = options.budget.unwrap_or(obj.solver.budget);
    let threads = options.threads.max(1);
    let kind = obj.solver.kind;
    let mut pop = population(&obj);
    // grouser variables the scenes' grids cannot see (they would be chosen for their mass)
    let mut notes = super::unseen::unseen_variables(&obj);
    if budget == 0 {
        return Err(Error::Invalid(
            "the budget must be at least 1 evaluation".into(),
        ));
    }
    if matches!(kind, SolverKind::Random) && (budget as usize) < pop {
        pop = budget as usize;
    }
    let (generations, max_iters) = match kind {
        SolverKind::ParticleSwarm => {
            let g = budget / pop as u64;
            if g == 0 {
                return Err(Error::Invalid(format!(
                    "the budget ({budget} evaluations) is smaller than the swarm ({pop} particles)"
                )));
            }
            (g, g - 1)
        }
        SolverKind::CmaEs | SolverKind::Random => {
            let g = (budget / pop as u64).max(1);
            (g, g)
        }
        SolverKind::Grid => {
            let n = obj.space.grid_size().unwrap_or(0) as u64;
            if budget < n {
                return Err(Error::Invalid(format!(
                    "a grid search over this space needs {n} evaluations; the budget is {budget}"
                )));
            }
            let g = n.div_ceil(pop as u64);
            (g, g)
        }
    };
    if !budget.is_multiple_of(pop as u64) && kind != SolverKind::Grid {
        notes.push(format!(
            "the budget ({budget}) is not a multiple of the population ({pop}): {} evaluations are used",
            generations * pop as u64
        ));
    }
    let out = options.out.clone();
    prepare_output_dir(&out)?;
    let identity = Identity {
        objective: obj.name.clone(),
        fingerprint: format!("{:016x}", obj.fingerprint),
        seed,
        solver: kind.name().into(),
        population: pop,
        dimensions: obj.space.dim(),
    };
    let checkpoint_path = out.join("checkpoint.json");
    let replay = if options.resume && checkpoint_path.is_file() {
        let (g, records) = checkpoint::load(&checkpoint_path, &identity)?;
        notes.push(format!(
            "resumed from {} after {g} generations ({} evaluations)",
            checkpoint_path.display(),
            records.len()
        ));
        records
    } else {
        if options.resume {
            notes.push(format!(
                "--resume: no checkpoint at {}; starting afresh",
                checkpoint_path.display()
            ));
        }
        Vec::new()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Invalid(format!("cannot start {threads} threads: {e}")))?;

    // the baseline: the design as given, before any variable
    let mut final_evaluations = 0;
    let mut evaluator = Evaluator::new(obj.clone());
    let mut baseline_midpoints = Vec::new();
    let baseline = match &obj.problem {
        ProblemKind::Analytic(_) => None,
        ProblemKind::Simulation { .. } => {
            let (values, midpoints) = baseline_values(&obj);
            baseline_midpoints = midpoints;
            let point = Point {
                u: obj.space.encode(&values),
                values,
                crn_seed: seeds::derive(seed, Stream::Final, 0) * obj.random() as u64,
            };
            let e = evaluator
                .evaluate_batch(std::slice::from_ref(&point), &pool)
                .remove(0);
            final_evaluations += 1;
            if let Some(f) = &e.failure {
                if obj.terms.iter().any(|t| t.relative) {
                    return Err(Error::Invalid(format!(
                        "the baseline design failed ({f}); relative terms need its values"
                    )));
                }
                notes.push(format!("the baseline design failed: {f}"));
            } else {
                for (t, &x) in obj.terms.iter().zip(&e.raw_terms) {
                    if t.relative && !(x.is_finite() && x.abs() > 1e-12) {
                        return Err(Error::Invalid(format!(
                            "term {}: the baseline's value is {x}; a ratio to it is meaningless",
                            t.name
                        )));
                    }
                }
            }
            evaluator.baseline = Some(Baseline {
                raw_terms: e.raw_terms.clone(),
                mass_kg: e.mass_kg,
            });
            // the baseline as the objective sees it (relative terms = 1)
            let e = if e.failure.is_none() {
                evaluator.rescore(&e)
            } else {
                e
            };
            Some(Scored {
                point,
                evaluation: e,
            })
        }
    };

    // the search
    let harness = Harness::new(
        evaluator.clone(),
        obj.space.clone(),
        threads,
        seed,
        obj.random(),
        replay,
    )?;
    let shared = harness.shared.clone();
    let bar = bar(generations * pop as u64, options.progress);
    let writer = {
        let obj = obj.clone();
        let out = out.clone();
        let identity = identity.clone();
        Box::new(move |log: &super::harness::Log| -> Result<(), Error> {
            checkpoint::save(
                &out.join("checkpoint.json"),
                &identity,
                log.generations,
                &log.records,
            )?;
            write_atomic(
                &out.join("history.csv"),
                history::history_csv(&obj, &log.records).as_bytes(),
            )?;
            write_atomic(
                &out.join("timings.csv"),
                history::timings_csv(&obj, &log.records).as_bytes(),
            )
        })
    };
    let observer = RunObserver::new(shared.clone(), bar.clone(), writer);
    let search_started = Instant::now();
    let stop = options.stop;
    let floor = obj.space.step_floor();
    let termination = match kind {
        SolverKind::ParticleSwarm => {
            let swarm = Swarm::new(
                &obj.space,
                pop,
                SwarmFactors {
                    inertia: obj.solver.inertia,
                    cognitive: obj.solver.cognitive,
                    social: obj.solver.social,
                },
                seeds::derive(seed, Stream::Swarm, 0),
                seeds::derive(seed, Stream::Turbulence, 0),
            )
            .map_err(|e| Error::Invalid(format!("particle swarm: {e}")))?
            .with_stop(stop);
            execute(harness, swarm, observer, move |s: SwarmState| {
                s.max_iters(max_iters)
            })?
        }
        SolverKind::CmaEs => {
            let start = match &baseline {
                Some(b) if obj.solver.start_at_baseline => b.point.u.clone(),
                _ => vec![0.5; obj.space.dim()],
            };
            let cma = CmaEs::new(
                start,
                obj.solver.sigma0,
                pop,
                floor,
                seeds::derive(seed, Stream::CmaEs, 0),
            )
            .with_stop(stop);
            execute(harness, cma, observer, move |s: PointState| {
                s.max_iters(max_iters)
            })?
        }
        SolverKind::Random => {
            let r = RandomSearch::new(obj.space.dim(), pop, seeds::derive(seed, Stream::Random, 0))
                .with_stop(stop);
            execute(harness, r, observer, move |s: PointState| {
                s.max_iters(max_iters)
            })?
        }
        SolverKind::Grid => {
            let g = GridSearch::new(&obj.space, pop)
                .ok_or_else(|| {
                    Error::Invalid("a grid search needs every variable discrete".into())
                })?
                .with_stop(stop);
            execute(harness, g, observer, move |s: PointState| {
                s.max_iters(max_iters)
            })?
        }
    };
    bar.finish_and_clear();
    let search_wall_s = search_started.elapsed().as_secs_f64();
    let interrupted = stop.is_some_and(|s| s.load(Ordering::SeqCst));
    let (records, best_record, generations_done, replayed, eval_wall_s) = {
        let log = shared.log.lock().expect("log lock");
        (
            log.records.clone(),
            log.best,
            log.generations,
            log.replayed,
            log.eval_wall_s,
        )
    };

    // finalists: the best distinct designs, re-evaluated
    let mut finalists = Vec::new();
    let mut reranking = None;
    let mut best: Option<Scored> = None;
    let final_set = obj.finalist_overrides();
    let mut final_evaluator = evaluator.clone();
    final_evaluator.extra_set = final_set.clone();
    // the baseline again at the finalists' settings: the best is compared (and relative
    // terms are divided) at one fidelity
    let mut final_baseline = baseline.clone();
    if !final_set.is_empty()
        && !interrupted
        && let Some(b) = &baseline
    {
        let mut raw_evaluator = final_evaluator.clone();
        raw_evaluator.baseline = None;
        let e = raw_evaluator
            .evaluate_batch(std::slice::from_ref(&b.point), &pool)
            .remove(0);
        final_evaluations += 1;
        match &e.failure {
            None => {
                final_evaluator.baseline = Some(Baseline {
                    raw_terms: e.raw_terms.clone(),
                    mass_kg: e.mass_kg,
                });
                final_baseline = Some(Scored {
                    point: b.point.clone(),
                    evaluation: final_evaluator.rescore(&e),
                });
            }
            Some(f) => {
                notes.push(format!(
                    "the baseline failed at the finalists' settings ({f}); relative terms of the \
                     finalists divide by its search-settings values"
                ));
                final_baseline = Some(Scored {
                    point: b.point.clone(),
                    evaluation: e,
                });
            }
        }
    }
    let seeds_n = if obj.random() { obj.finalists.seeds } else { 1 };
    let final_crn = |k: usize| {
        if obj.random() {
            seeds::derive(seed, Stream::Final, k as u64)
        } else {
            0
        }
    };
    if !interrupted {
        let mut order: Vec<usize> = (0..records.len())
            .filter(|&i| records[i].failure.is_none() && !records[i].cached)
            .collect();
        order.sort_by(|&a, &b| {
            records[a]
                .objective
                .total_cmp(&records[b].objective)
                .then(a.cmp(&b))
        });
        let mut chosen: Vec<usize> = Vec::new();
        for i in order {
            if chosen
                .iter()
                .all(|&j| records[j].values != records[i].values)
            {
                chosen.push(i);
            }
            if chosen.len() == obj.finalists.count {
                break;
            }
        }
        let points: Vec<Point> = chosen
            .iter()
            .flat_map(|&i| (0..seeds_n).map(move |k| (i, k)))
            .map(|(i, k)| Point {
                u: records[i].u.clone(),
                values: records[i].values.clone(),
                crn_seed: final_crn(k),
            })
            .collect();
        let started = Instant::now();
        let evals = final_evaluator.evaluate_batch(&points, &pool);
        let fine_s_per_eval = started.elapsed().as_secs_f64() / evals.len().max(1) as f64;
        final_evaluations += evals.len();
        for (c, &i) in chosen.iter().enumerate() {
            let group = &evals[c * seeds_n..(c + 1) * seeds_n];
            let mean = group.iter().map(|e| e.objective).sum::<f64>() / seeds_n as f64;
            let mut e = group[0].clone();
            e.objective = if mean.is_nan() { f64::INFINITY } else { mean };
            let reproduced = e.objective.to_bits() == records[i].objective.to_bits();
            finalists.push(Finalist {
                record: i,
                search_objective: records[i].objective,
                scored: Scored {
                    point: points[c * seeds_n].clone(),
                    evaluation: e,
                },
                reproduced,
            });
        }
        best = finalists
            .iter()
            .min_by(|a, b| {
                a.scored
                    .evaluation
                    .objective
                    .total_cmp(&b.scored.evaluation.objective)
            })
            .filter(|f| f.scored.evaluation.objective.is_finite())
            .map(|f| f.scored.clone());
        // replayed generations of a resumed run took no time here
        let search_s_per_eval = {
            let evaluated = records
                .iter()
                .filter(|r| !r.cached && r.generation >= replayed)
                .count();
            eval_wall_s / evaluated.max(1) as f64
        };
        let objectives =
            |pick: fn(&Finalist) -> f64| finalists.iter().map(pick).collect::<Vec<_>>();
        reranking = Reranking::new(
            &objectives(|f| f.search_objective),
            &objectives(|f| f.scored.evaluation.objective),
            search_s_per_eval,
            fine_s_per_eval,
        );
        if final_set.is_empty() && !obj.random() && finalists.iter().any(|f| !f.reproduced) {
            notes.push(
                "a finalist's re-evaluation did not reproduce its search objective bit for bit"
                    .into(),
            );
        }
    }
    if best.is_none()
        && let Some(i) = best_record
        && records[i].objective.is_finite()
    {
        // interrupted (or no finalist survived): the search's best, evaluated in full for
        // the report
        let point = Point {
            u: records[i].u.clone(),
            values: records[i].values.clone(),
            crn_seed: records[i].crn_seed,
        };
        let e = evaluator
            .evaluate_batch(std::slice::from_ref(&point), &pool)
            .remove(0);
        final_evaluations += 1;
        best = Some(Scored {
            point,
            evaluation: e,
        });
    }

    // sensitivity: one variable at a time, ± steps around the optimum
    let mut sensitivity = Vec::new();
    if !interrupted
        && obj.sensitivity.enabled
        && let Some(b) = &best
        && b.evaluation.objective.is_finite()
    {
        let mut points = Vec::new();
        let mut meta = Vec::new();
        let levels = obj.space.level_indices(&b.point.u);
        for (i, v) in obj.space.variables.iter().enumerate() {
            for side in [-1i64, 1] {
                for j in 1..=obj.sensitivity.points as i64 {
                    let mut u = b.point.u.clone();
                    let steps = side * j;
                    match (v.levels(), levels[i]) {
                        (Some(l), Some(k)) => {
                            let k2 = k as i64 + steps;
                            if k2 < 0 || k2 >= l as i64 {
                                continue;
                            }
                            u[i] = (k2 as f64 + 0.5) / l as f64;
                        }
                        _ => {
                            let x = u[i] + steps as f64 * obj.sensitivity.step;
                            if !(0.0..=1.0).contains(&x) {
                                continue;
                            }
                            u[i] = x;
                        }
                    }
                    let offset_u = u[i] - b.point.u[i];
                    let values = obj.space.decode(&u);
                    meta.push((i, offset_u, steps, values[i]));
                    points.push(Point {
                        u,
                        values,
                        crn_seed: final_crn(0),
                    });
                }
            }
        }
        let evals = final_evaluator.evaluate_batch(&points, &pool);
        final_evaluations += evals.len();
        for ((i, offset_u, steps, value), e) in meta.into_iter().zip(evals) {
            sensitivity.push(SensitivityPoint {
                variable: i,
                offset_u,
                levels: steps,
                value,
                objective: e.objective,
                failure: e.failure,
            });
        }
        sensitivity.sort_by(|a, b| {
            a.variable
                .cmp(&b.variable)
                .then(a.offset_u.total_cmp(&b.offset_u))
        });
    }

    // outputs
    let mut files = Vec::new();
    if let (Some(b), ProblemKind::Simulation { concepts, .. }) = (&best, &obj.problem) {
        let c = &concepts[b.evaluation.concept];
        match evaluator.designs_at(&b.point, c) {
            Ok((rover, bed)) => {
                let (t, u) = rover.save(&out, "best")?;
                files.push(t);
                files.push(u);
                if let Some(bed) = bed {
                    let (t, u) = bed.save(&out, "best-test-bed")?;
                    files.push(t);
                    files.push(u);
                }
            }
            Err(m) => notes.push(format!("the best design could not be rebuilt to save: {m}")),
        }
    }
    {
        checkpoint::save(&checkpoint_path, &identity, generations_done, &records)?;
        let h = out.join("history.csv");
        write_atomic(&h, history::history_csv(&obj, &records).as_bytes())?;
        let t = out.join("timings.csv");
        write_atomic(&t, history::timings_csv(&obj, &records).as_bytes())?;
        files.extend([checkpoint_path.clone(), h, t]);
    }
    if interrupted {
        notes.push(format!(
            "interrupted after generation {generations_done}: continue with --resume (same --out)"
        ));
    }
    let mut result = RunResult {
        objective: obj.clone(),
        solver: kind,
        seed,
        threads,
        budget,
        population: pop,
        records,
        generations: generations_done,
        resumed_generations: replayed,
        baseline,
        final_baseline,
        baseline_midpoints,
        best_record,
        best,
        finalists,
        reranking,
        sensitivity,
        interrupted,
        termination,
        wall_s: 0.0,
        search_wall_s,
        eval_wall_s,
        final_evaluations,
        out: out.clone(),
        files,
        notes,
    };
    if options.report {
        result.wall_s = started.elapsed().as_secs_f64();
        let written = optimisation::write_report(&result, &out)?;
        result.files.extend(written);
    }
    result.wall_s = started.elapsed().as_secs_f64();
    let json_path = out.join("result.json");
    let text = serde_json::to_string_pretty(&result.to_json())
        .map_err(|e| Error::Invalid(e.to_string()))?;
    write_atomic(&json_path, text.as_bytes())?;
    result.files.push(json_path);
    Ok(result)
}

/// Run the argmin executor; the termination reason as text.
fn execute<S, I>(
    harness: Harness,
    solver: S,
    observer: RunObserver,
    configure: impl FnOnce(I) -> I,
) -> Result<String, Error>
where
    S: Solver<Harness, I>,
    I: State,
{
    let result = Executor::new(harness, solver)
        .configure(configure)
        .add_observer(observer, ObserverMode::Always)
        .run()
        .map_err(|e| Error::Invalid(format!("optimiser: {e}")))?;
    Ok(result
        .state()
        .get_termination_reason()
        .map_or_else(|| "not terminated".to_string(), |r| r.text().to_string()))
}

/// The designs (rover and stand-in bed) at a history record, to save or inspect.
pub fn designs_of(result: &RunResult, record: usize) -> Result<(Design, Option<Design>), Error> {
    let obj = &result.objective;
    let ProblemKind::Simulation { concepts, .. } = &obj.problem else {
        return Err(Error::Invalid("an analytic problem has no design".into()));
    };
    let r = &result.records[record];
    let evaluator = Evaluator::new(obj.clone());
    let point = Point {
        u: r.u.clone(),
        values: r.values.clone(),
        crn_seed: r.crn_seed,
    };
    evaluator
        .designs_at(&point, &concepts[r.concept])
        .map_err(Error::Invalid)
}
