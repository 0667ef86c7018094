//! Objective files (`objectives/*.toml`): what to optimise, over which variables, on which
//! scenes, scored how, searched by which solver with which budget and seed. Read with serde
//! (`deny_unknown_fields`); every problem names the file, line and key.
//!
//! Every key (README "Objective files" repeats this list):
//!
//! | key | meaning |
//! |---|---|
//! | `name`, `description` | for reports; `name` defaults to the file stem |
//! | `[design]` `path`, `name`, `set` | the design (a TOML path relative to this file) and `key=value` overrides applied before the search |
//! | `[design.stand_in]` `path`, `copy`, `load`, `set` | evaluate on a test bed instead of the whole rover: the `copy` keys (default the wheel geometry) are copied from the design; `load = "rover-share"` sets `rig.load` so the bed carries the rover's weight share per wheel at each scene's gravity (`"scene"` keeps the scene's, a number is newtons) |
//! | `[[concept]]` | instead of `[design]`: several concepts (same keys) to choose among; the choice becomes the integer variable `concept` |
//! | `[[variable]]` `name`, `key`, `min`, `max`, `integer`, `step` | design variables; absent: the design's own `[[variable]]`. A key that is not a design key sets every scene (`rig.load`, `fidelity.dt`); `step` quantises a continuous variable |
//! | `[[scene]]` `path`, `name`, `weight`, `set`, `seed_key` | scenes with weights and per-scene `key=value` overrides; `seed_key` names a scene key that takes a random seed per generation, the same for every design of the generation (common random numbers) |
//! | `[[term]]` `name`, `metric`, `goal`, `weight`, `relative`, `scene` | dimensionless objective terms, summed with their weights (`goal = "maximise"` enters with a minus sign); `relative` divides by the baseline design's value; `scene` restricts a term to one scene, otherwise the scene-weighted mean |
//! | `[[constraint]]` `name`, `metric`, `min`, `max`, `scene`, `penalty` | constraints as penalties: `penalty` × the relative violation, on the worst scene (or the named one) |
//! | `[solver]` `kind`, `budget`, `seed`, `population`, `sigma0`, `start`, `inertia`, `cognitive`, `social` | `particle-swarm` (argmin), `cma-es`, `random`, `grid`; budget in evaluations |
//! | `[finalists]` `count`, `set`, `seeds` | the best distinct designs re-evaluated at the end, with scene overrides (a finer fidelity) and `seeds` random-scene seeds averaged |
//! | `[sensitivity]` `enabled`, `step`, `points` | one-at-a-time ± steps around the optimum (`step` a fraction of each range; discrete variables move by whole levels) |
//! | `[analytic]` `function`, `optimum`, `noise`, `delay_ms`, `fail_above` | a test function instead of designs and scenes (`sphere`, `rosenbrock`), for checking the harness |
//!
//! Metrics (terms and constraints): `drawbar_pull_coefficient` (DP/W), `sinkage` (sinkage /
//! r_ref, worst wheel), `peak_torque`, `rms_torque`, `mean_torque` (drive torque / (wheel
//! load × r_ref), worst drive), `specific_power` (drive power / (wheel load × travel speed)),
//! `mass` (mass / baseline mass), and for constraints also `mass_kg` (kg, default limit the
//! design's `mass_budget_kg`) and `gradeability_deg` (atan(DP/W) in degrees: the slope the
//! drawbar pull would climb, a flat-ground estimate until the gradeability rig exists).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::space::{Space, SpaceVariable};
use crate::design::Design;
use crate::design::variables::{is_design_key, parse_value, set_spec_key};
use crate::error::{Error, InputError};
use crate::scene::Scene;
use crate::source::{SourceFile, parse_indexed};

// ---------------------------------------------------------------------------------------------
// the file as written

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub design: Option<ConceptSpec>,
    #[serde(default, rename = "concept", skip_serializing_if = "Vec::is_empty")]
    pub concepts: Vec<ConceptSpec>,
    #[serde(default, rename = "variable", skip_serializing_if = "Vec::is_empty")]
    pub variables: Vec<VariableSpec>,
    #[serde(default, rename = "scene", skip_serializing_if = "Vec::is_empty")]
    pub scenes: Vec<SceneEntrySpec>,
    #[serde(default, rename = "term", skip_serializing_if = "Vec::is_empty")]
    pub terms: Vec<TermSpec>,
    #[serde(default, rename = "constraint", skip_serializing_if = "Vec::is_empty")]
    pub constraints: Vec<ConstraintSpec>,
    #[serde(default)]
    pub solver: SolverSpec,
    #[serde(default)]
    pub finalists: FinalistsSpec,
    #[serde(default)]
    pub sensitivity: SensitivitySpec,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub analytic: Option<AnalyticSpec>,
}

/// `[design]` or one `[[concept]]`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct ConceptSpec {
    /// Name in reports. Default: the design's own name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The design TOML, relative to the objective file.
    pub path: String,
    /// `key=value` design overrides applied before the search (the baseline includes them).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub set: Vec<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stand_in: Option<StandInSpec>,
}

/// `[design.stand_in]`: a test bed that stands in for the whole rover.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct StandInSpec {
    /// The test-bed design TOML (a single-wheel carriage), relative to the objective file.
    pub path: String,
    /// Design keys copied from the (patched) rover design to the bed before each evaluation.
    /// Default: the wheel geometry (`wheel.radius`, `wheel.width`, `wheel.areal_mass`,
    /// `wheel.side_areal_mass`, `wheel.grousers`, `wheel.r_ref`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub copy: Option<Vec<String>>,
    /// `"rover-share"` (default): rig.load = rover weight / wheels − the bed's moving weight,
    /// at each scene's gravity; `"scene"`: the scene's own rig.load; a number: newtons.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load: Option<toml::Value>,
    /// `key=value` overrides of the bed design.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub set: Vec<String>,
}

/// `[[variable]]`
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct VariableSpec {
    pub name: String,
    /// A design key (`wheel.radius`, `wheel.grousers.count`, `joint.<name>.origin.z`) or a
    /// scene key (`rig.load`); absent only for analytic problems.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub key: Option<String>,
    pub min: f64,
    pub max: f64,
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub integer: bool,
    /// Quantisation step (> 0; a whole number for an integer variable).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<f64>,
}

/// `[[scene]]`
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct SceneEntrySpec {
    /// The scene TOML, relative to the objective file.
    pub path: String,
    /// Name in reports and term/constraint `scene` references. Default: the scene's name
    /// (with the entry number when several entries share it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Weight in the scene-weighted mean of each term. Default 1. Range (0, 1e6].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weight: Option<f64>,
    /// `key=value` scene overrides.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub set: Vec<String>,
    /// A scene key set to the generation's random seed (common random numbers).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed_key: Option<String>,
}

/// `[[term]]`
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct TermSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    pub metric: String,
    /// `minimise` or `maximise`.
    pub goal: String,
    /// Default 1. Range [0, 1e6].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weight: Option<f64>,
    /// Divide by the baseline design's value.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub relative: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scene: Option<String>,
}

/// `[[constraint]]`
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct ConstraintSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    pub metric: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scene: Option<String>,
    /// Penalty per unit of relative violation. Default 10 (1 % over a limit costs 0.1, the
    /// size of a typical drawbar-pull coefficient difference). Range [0, 1e9].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub penalty: Option<f64>,
}

/// `[solver]`
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// `particle-swarm` (default), `cma-es`, `random`, `grid`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
    /// Evaluations. Default 200.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub budget: Option<u64>,
    /// Default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Designs per generation. Default: 12 (swarm), 4 + ⌊3 ln n⌋ but at least 6 (CMA-ES),
    /// 8 (random, grid). Never the thread count: results must not depend on it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub population: Option<usize>,
    /// CMA-ES initial step size in [0, 1] units. Default 0.3. Range (0, 1].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma0: Option<f64>,
    /// CMA-ES initial mean: `baseline` (default when the design has the variables) or
    /// `centre`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<String>,
    /// Swarm inertia, cognitive and social factors. Defaults (SPSO 2011): 1/(2 ln 2),
    /// 0.5 + ln 2, 0.5 + ln 2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cognitive: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub social: Option<f64>,
}

/// `[finalists]`
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct FinalistsSpec {
    /// Distinct best designs re-evaluated. Default 3. Range [1, 100].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub count: Option<usize>,
    /// `key=value` scene overrides for the re-evaluation (e.g. `fidelity.preset=normal`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub set: Vec<String>,
    /// Random-scene seeds averaged at the re-evaluation. Default 1. Range [1, 100].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seeds: Option<usize>,
}

/// `[sensitivity]`
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct SensitivitySpec {
    /// Default true.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub enabled: Option<bool>,
    /// Step as a fraction of each continuous variable's range. Default 0.05. Range (0, 0.5].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<f64>,
    /// Points on each side. Default 1. Range [1, 10].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<usize>,
}

/// `[analytic]`
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct AnalyticSpec {
    /// `sphere` (Σ (x − x*)², optimum `optimum`, default 0) or `rosenbrock` (optimum 1…1).
    pub function: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimum: Option<Vec<f64>>,
    /// Amplitude of a noise common to a generation (drawn from its random seed). Default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<f64>,
    /// Sleep per evaluation (ms), to stand for an expensive evaluation in tests. Default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delay_ms: Option<u64>,
    /// The evaluation fails (as a diverged simulation would) where the first variable
    /// exceeds this value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fail_above: Option<f64>,
}

// ---------------------------------------------------------------------------------------------
// the resolved objective

/// A metric a term or constraint reads (all dimensionless except `MassKg` and
/// `GradeabilityDeg`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    DrawbarPullCoefficient,
    Sinkage,
    PeakTorque,
    RmsTorque,
    MeanTorque,
    SpecificPower,
    Mass,
    MassKg,
    GradeabilityDeg,
    /// The analytic test function's value.
    F,
}

impl Metric {
    pub const ALL: [(Metric, &'static str); 10] = [
        (Metric::DrawbarPullCoefficient, "drawbar_pull_coefficient"),
        (Metric::Sinkage, "sinkage"),
        (Metric::PeakTorque, "peak_torque"),
        (Metric::RmsTorque, "rms_torque"),
        (Metric::MeanTorque, "mean_torque"),
        (Metric::SpecificPower, "specific_power"),
        (Metric::Mass, "mass"),
        (Metric::MassKg, "mass_kg"),
        (Metric::GradeabilityDeg, "gradeability_deg"),
        (Metric::F, "f"),
    ];

    pub fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(m, _)| *m == self)
            .map_or("?", |(_, n)| n)
    }

    fn parse(s: &str) -> Option<Metric> {
        Self::ALL.iter().find(|(_, n)| *n == s).map(|(m, _)| *m)
    }

    /// Does the metric depend on the scene?
    pub fn per_scene(self) -> bool {
        !matches!(self, Metric::Mass | Metric::MassKg | Metric::F)
    }
}

/// One objective term.
#[derive(Debug, Clone, PartialEq)]
pub struct Term {
    pub name: String,
    pub metric: Metric,
    /// Maximised terms enter the objective with a minus sign.
    pub maximise: bool,
    pub weight: f64,
    pub relative: bool,
    /// Restricted to one scene (index), or the scene-weighted mean.
    pub scene: Option<usize>,
}

/// One constraint, as a penalty.
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    pub name: String,
    pub metric: Metric,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub scene: Option<usize>,
    pub penalty: f64,
}

impl Constraint {
    /// The penalty of a value: `penalty` × the violation relative to the limit (absolute
    /// when the limit is 0), 0 when satisfied.
    pub fn penalty_of(&self, value: f64) -> f64 {
        let rel = |limit: f64, excess: f64| {
            if limit.abs() > 1e-12 {
                excess / limit.abs()
            } else {
                excess
            }
        };
        let mut v = 0.0;
        if let Some(lo) = self.min
            && value < lo
        {
            v += rel(lo, lo - value);
        }
        if let Some(hi) = self.max
            && value > hi
        {
            v += rel(hi, value - hi);
        }
        self.penalty * v
    }
}

/// How the stand-in bed is loaded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StandInLoad {
    RoverShare,
    Scene,
    Newtons(f64),
}

/// A test bed evaluating a rover's wheel.
#[derive(Debug, Clone)]
pub struct StandIn {
    pub bed: Design,
    pub copy: Vec<String>,
    pub load: StandInLoad,
}

/// One design concept.
#[derive(Debug, Clone)]
pub struct Concept {
    pub name: String,
    pub design: Design,
    pub stand_in: Option<StandIn>,
}

/// One scene of the objective.
#[derive(Debug, Clone)]
pub struct SceneEntry {
    pub name: String,
    pub scene: Scene,
    pub weight: f64,
    pub seed_key: Option<String>,
    /// The overrides as given (for reports).
    pub set: Vec<String>,
}

/// Analytic test functions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AnalyticFunction {
    Sphere,
    Rosenbrock,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Analytic {
    pub function: AnalyticFunction,
    /// The optimum in physical units.
    pub optimum: Vec<f64>,
    pub noise: f64,
    pub delay_ms: u64,
    pub fail_above: Option<f64>,
}

/// Designs and scenes, or an analytic function.
#[derive(Debug, Clone)]
pub enum ProblemKind {
    Simulation {
        concepts: Vec<Concept>,
        scenes: Vec<SceneEntry>,
    },
    Analytic(Analytic),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolverKind {
    ParticleSwarm,
    CmaEs,
    Random,
    Grid,
}

impl SolverKind {
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::ParticleSwarm => "particle-swarm",
            SolverKind::CmaEs => "cma-es",
            SolverKind::Random => "random",
            SolverKind::Grid => "grid",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct SolverConfig {
    pub kind: SolverKind,
    pub budget: u64,
    pub seed: u64,
    /// `None`: the solver's default (depends on the thread count for random and grid).
    pub population: Option<usize>,
    pub sigma0: f64,
    /// Start CMA-ES at the baseline's encoding (else the centre).
    pub start_at_baseline: bool,
    pub inertia: Option<f64>,
    pub cognitive: Option<f64>,
    pub social: Option<f64>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct FinalistsConfig {
    pub count: usize,
    pub set: Vec<String>,
    pub seeds: usize,
}

#[derive(Debug, Clone, PartialEq)]
pub struct SensitivityConfig {
    pub enabled: bool,
    pub step: f64,
    pub points: usize,
}

/// A validated objective.
#[derive(Debug, Clone)]
pub struct Objective {
    pub name: String,
    pub description: Option<String>,
    pub path: PathBuf,
    pub source: SourceFile,
    pub spec: ObjectiveSpec,
    pub problem: ProblemKind,
    /// The encoded space; with several concepts its first variable is the concept index.
    pub space: Space,
    /// Whether `space.variables[0]` is the concept choice.
    pub concept_variable: bool,
    pub terms: Vec<Term>,
    pub constraints: Vec<Constraint>,
    pub solver: SolverConfig,
    pub finalists: FinalistsConfig,
    pub sensitivity: SensitivityConfig,
    /// FNV-1a hash of the objective, design, URDF and scene files: a checkpoint only
    /// resumes the run it was written by.
    pub fingerprint: u64,
}

/// The design keys copied to a stand-in bed by default.
pub const DEFAULT_STAND_IN_COPY: [&str; 6] = [
    "wheel.radius",
    "wheel.width",
    "wheel.areal_mass",
    "wheel.side_areal_mass",
    "wheel.grousers",
    "wheel.r_ref",
];

impl Objective {
    /// Load and validate an objective file and everything it names.
    pub fn load(path: &Path) -> Result<Objective, Error> {
        let (spec, src) = parse_indexed::<ObjectiveSpec>(SourceFile::read(path)?)?;
        Objective::from_spec(spec, src)
    }

    /// An objective from text (tests); paths are relative to `path`'s folder.
    pub fn from_text(path: &Path, text: &str) -> Result<Objective, Error> {
        let (spec, src) =
            parse_indexed::<ObjectiveSpec>(SourceFile::from_text(path, text.to_string()))?;
        Objective::from_spec(spec, src)
    }

    /// Validate a parsed objective; all problems are reported at once.
    pub fn from_spec(spec: ObjectiveSpec, src: SourceFile) -> Result<Objective, Error> {
        let dir = src
            .path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .to_path_buf();
        let mut errs: Vec<InputError> = Vec::new();
        let mut hash = Fnv::new();
        hash.write(src.text.as_bytes());

        // problem: designs + scenes, or analytic
        let problem = match (&spec.analytic, &spec.design, spec.concepts.is_empty()) {
            (Some(a), None, true) => {
                if !spec.scenes.is_empty() {
                    errs.push(src.error_at_key("scene", "an analytic problem has no scenes"));
                }
                analytic(a, &spec, &src, &mut errs).map(ProblemKind::Analytic)
            }
            (Some(_), _, _) => {
                errs.push(src.error_at_key(
                    "analytic",
                    "an analytic problem has no [design] or [[concept]]",
                ));
                None
            }
            (None, Some(_), false) => {
                errs.push(src.error_at_key(
                    "concept",
                    "give either [design] or [[concept]] tables, not both",
                ));
                None
            }
            (None, None, true) => {
                errs.push(src.error_at_key(
                    "design",
                    "missing [design] (or [[concept]] tables, or [analytic])",
                ));
                None
            }
            (None, d, _) => {
                let list: Vec<(String, &ConceptSpec)> = match d {
                    Some(c) => vec![("design".to_string(), c)],
                    None => spec
                        .concepts
                        .iter()
                        .enumerate()
                        .map(|(i, c)| (format!("concept[{i}]"), c))
                        .collect(),
                };
                let concepts: Vec<Concept> = list
                    .iter()
                    .filter_map(|(key, c)| concept(key, c, &dir, &src, &mut hash, &mut errs))
                    .collect();
                let scenes = scenes(&spec, &dir, &src, &mut hash, &mut errs);
                (concepts.len() == list.len())
                    .then_some(ProblemKind::Simulation { concepts, scenes })
            }
        };

        // variables
        let mut variables = Vec::new();
        let mut concept_variable = false;
        if let Some(ProblemKind::Simulation { concepts, .. }) = &problem
            && concepts.len() > 1
        {
            concept_variable = true;
            variables.push(SpaceVariable {
                name: "concept".into(),
                key: String::new(),
                min: 0.0,
                max: (concepts.len() - 1) as f64,
                integer: true,
                step: None,
            });
        }
        let given: Vec<(String, VariableSpec)> = if !spec.variables.is_empty() {
            spec.variables
                .iter()
                .enumerate()
                .map(|(i, v)| (format!("variable[{i}]"), v.clone()))
                .collect()
        } else if let Some(ProblemKind::Simulation { concepts, .. }) = &problem {
            concepts[0]
                .design
                .spec
                .variables
                .iter()
                .map(|v| {
                    (
                        "design".to_string(),
                        VariableSpec {
                            name: v.name.clone(),
                            key: Some(v.key.clone()),
                            min: v.min,
                            max: v.max,
                            integer: v.integer,
                            step: None,
                        },
                    )
                })
                .collect()
        } else {
            Vec::new()
        };
        for (at, v) in &given {
            let key_at = |k: &str| {
                if at == "design" {
                    "design.path".to_string()
                } else {
                    format!("{at}.{k}")
                }
            };
            if !(v.min.is_finite() && v.max.is_finite() && v.max > v.min) {
                errs.push(src.error_at_key(
                    &key_at("max"),
                    format!(
                        "variable \"{}\": bounds [{}, {}] must be finite with max > min",
                        v.name, v.min, v.max
                    ),
                ));
                continue;
            }
            if let Some(s) = v.step
                && !(s.is_finite() && s > 0.0 && s <= v.max - v.min)
            {
                errs.push(src.error_at_key(
                    &key_at("step"),
                    format!("step {s} must be in (0, max − min]"),
                ));
                continue;
            }
            if v.integer && v.step.is_some_and(|s| s.fract() != 0.0) {
                errs.push(src.error_at_key(
                    &key_at("step"),
                    format!("integer variable \"{}\" needs a whole-number step", v.name),
                ));
                continue;
            }
            if v.integer && v.max.floor() < v.min.ceil() {
                errs.push(src.error_at_key(
                    &key_at("max"),
                    format!(
                        "integer variable \"{}\" has no whole number in its bounds",
                        v.name
                    ),
                ));
                continue;
            }
            if variables.iter().any(|x: &SpaceVariable| x.name == v.name) {
                errs.push(src.error_at_key(
                    &key_at("name"),
                    format!("variable \"{}\" is listed twice", v.name),
                ));
                continue;
            }
            let key = v.key.clone().unwrap_or_default();
            match &problem {
                Some(ProblemKind::Simulation { concepts, scenes }) => {
                    if key.is_empty() {
                        errs.push(src.error_at_key(
                            &key_at("key"),
                            format!("variable \"{}\" needs the key it sets", v.name),
                        ));
                        continue;
                    }
                    // the key must exist and take a number on every concept (or every
                    // scene); whether a value is valid is the evaluation's business (an
                    // invalid design scores +inf)
                    let mid = if v.integer {
                        toml::Value::Integer(((v.min + v.max) / 2.0).round() as i64)
                    } else {
                        toml::Value::Float((v.min + v.max) / 2.0)
                    };
                    let problem_here = if is_design_key(&key) {
                        concepts.iter().find_map(|c| {
                            settable(&c.design, &key, &mid)
                                .err()
                                .map(|e| format!("concept {}: {e}", c.name))
                        })
                    } else {
                        scenes.iter().find_map(|s| {
                            set_spec_key(&s.scene.spec, &key, mid.clone())
                                .err()
                                .map(|e| format!("scene {}: {e}", s.name))
                        })
                    };
                    if let Some(m) = problem_here {
                        errs.push(src.error_at_key(
                            &key_at("key"),
                            format!("variable \"{}\" cannot set `{key}`: {m}", v.name),
                        ));
                        continue;
                    }
                }
                Some(ProblemKind::Analytic(_)) if !key.is_empty() => {
                    errs.push(src.error_at_key(
                        &key_at("key"),
                        "variables of an analytic problem have no key",
                    ));
                    continue;
                }
                _ => {}
            }
            variables.push(SpaceVariable {
                name: v.name.clone(),
                key,
                min: v.min,
                max: v.max,
                integer: v.integer,
                step: v.step,
            });
        }
        if variables.is_empty() && problem.is_some() {
            errs.push(src.error_at_key(
                "variable",
                "no design variables: list [[variable]] tables here or in the design",
            ));
        }
        let space = Space { variables };
        if let Some(ProblemKind::Analytic(a)) = &problem
            && a.optimum.len() != space.dim()
            && !space.variables.is_empty()
        {
            errs.push(src.error_at_key(
                "analytic.optimum",
                format!("{} values for {} variables", a.optimum.len(), space.dim()),
            ));
        }

        // scene names for references
        let scene_names: Vec<String> = match &problem {
            Some(ProblemKind::Simulation { scenes, .. }) => {
                scenes.iter().map(|s| s.name.clone()).collect()
            }
            _ => Vec::new(),
        };
        let analytic_problem = matches!(problem, Some(ProblemKind::Analytic(_)));
        let scene_ref = |key: &str, s: &Option<String>, errs: &mut Vec<InputError>| match s {
            None => None,
            Some(name) => match scene_names.iter().position(|n| n == name) {
                Some(i) => Some(i),
                None => {
                    errs.push(src.error_at_key(
                        key,
                        format!(
                            "no scene named \"{name}\"; the scenes are: {}",
                            scene_names.join(", ")
                        ),
                    ));
                    None
                }
            },
        };
        let metric_of = |key: &str, m: &str, errs: &mut Vec<InputError>| -> Option<Metric> {
            match Metric::parse(m) {
                Some(Metric::F) if !analytic_problem => {
                    errs.push(src.error_at_key(key, "metric `f` is for analytic problems"));
                    None
                }
                Some(x) if analytic_problem && x != Metric::F => {
                    errs.push(src.error_at_key(key, "an analytic problem has the metric `f` only"));
                    None
                }
                Some(x) => Some(x),
                None => {
                    let names: Vec<&str> = Metric::ALL.iter().map(|(_, n)| *n).collect();
                    errs.push(src.error_at_key(
                        key,
                        format!(
                            "unknown metric \"{m}\": expected one of {}",
                            names.join(", ")
                        ),
                    ));
                    None
                }
            }
        };

        // terms
        let mut terms = Vec::new();
        for (i, t) in spec.terms.iter().enumerate() {
            let at = |k: &str| format!("term[{i}].{k}");
            let Some(metric) = metric_of(&at("metric"), &t.metric, &mut errs) else {
                continue;
            };
            if metric == Metric::MassKg || metric == Metric::GradeabilityDeg {
                errs.push(src.error_at_key(
                    &at("metric"),
                    format!(
                        "`{}` has units: use it as a constraint, or `mass` / `drawbar_pull_coefficient` as a term",
                        t.metric
                    ),
                ));
                continue;
            }
            let maximise = match t.goal.as_str() {
                "maximise" | "maximize" => true,
                "minimise" | "minimize" => false,
                other => {
                    errs.push(src.error_at_key(
                        &at("goal"),
                        format!("unknown goal \"{other}\": expected minimise or maximise"),
                    ));
                    continue;
                }
            };
            let weight = t.weight.unwrap_or(1.0);
            if !(weight.is_finite() && (0.0..=1e6).contains(&weight)) {
                errs.push(src.error_at_key(
                    &at("weight"),
                    format!("{weight} is out of range: valid [0, 1e6]"),
                ));
            }
            let scene = scene_ref(&at("scene"), &t.scene, &mut errs);
            if t.scene.is_some() && !metric.per_scene() {
                errs.push(src.error_at_key(
                    &at("scene"),
                    format!("`{}` does not depend on the scene", t.metric),
                ));
            }
            let name = t.name.clone().unwrap_or_else(|| {
                let mut n = t.metric.clone();
                if let Some(s) = &t.scene {
                    n = format!("{n}@{s}");
                }
                if t.relative {
                    n.push_str("/baseline");
                }
                n
            });
            if terms.iter().any(|x: &Term| x.name == name) {
                errs.push(src.error_at_key(
                    &at("metric"),
                    format!("two terms are named \"{name}\"; give one a `name`"),
                ));
            }
            terms.push(Term {
                name,
                metric,
                maximise,
                weight,
                relative: t.relative,
                scene,
            });
        }
        if terms.is_empty() {
            if analytic_problem {
                terms.push(Term {
                    name: "f".into(),
                    metric: Metric::F,
                    maximise: false,
                    weight: 1.0,
                    relative: false,
                    scene: None,
                });
            } else {
                errs.push(src.error_at_key("term", "no objective terms: add [[term]] tables"));
            }
        }

        // constraints
        let mut constraints = Vec::new();
        for (i, c) in spec.constraints.iter().enumerate() {
            let at = |k: &str| format!("constraint[{i}].{k}");
            let Some(metric) = metric_of(&at("metric"), &c.metric, &mut errs) else {
                continue;
            };
            let mut max = c.max;
            if metric == Metric::MassKg && c.min.is_none() && max.is_none() {
                // the design's own mass budget
                if let Some(ProblemKind::Simulation { concepts, .. }) = &problem {
                    max = concepts[0].design.spec.design.mass_budget_kg;
                }
                if max.is_none() {
                    errs.push(src.error_at_key(
                        &at("max"),
                        "mass_kg needs `max`, or a design with [design] mass_budget_kg",
                    ));
                    continue;
                }
            }
            if c.min.is_none() && max.is_none() {
                errs.push(src.error_at_key(&at("metric"), "a constraint needs `min` or `max`"));
                continue;
            }
            for (k, v) in [("min", c.min), ("max", max)] {
                if let Some(v) = v
                    && !v.is_finite()
                {
                    errs.push(src.error_at_key(&at(k), format!("{v} is not a finite limit")));
                }
            }
            let penalty = c.penalty.unwrap_or(10.0);
            if !(penalty.is_finite() && (0.0..=1e9).contains(&penalty)) {
                errs.push(src.error_at_key(
                    &at("penalty"),
                    format!("{penalty} is out of range: valid [0, 1e9]"),
                ));
            }
            let scene = scene_ref(&at("scene"), &c.scene, &mut errs);
            let name = c.name.clone().unwrap_or_else(|| {
                let bound = match (c.min, max) {
                    (Some(lo), None) => format!(">={lo}"),
                    (None, Some(hi)) => format!("<={hi}"),
                    (Some(lo), Some(hi)) => format!("in[{lo},{hi}]"),
                    _ => String::new(),
                };
                match &c.scene {
                    Some(s) => format!("{}@{s}{bound}", c.metric),
                    None => format!("{}{bound}", c.metric),
                }
            });
            constraints.push(Constraint {
                name,
                metric,
                min: c.min,
                max,
                scene,
                penalty,
            });
        }

        // solver
        let kind = match spec.solver.kind.as_deref() {
            None | Some("particle-swarm") => SolverKind::ParticleSwarm,
            Some("cma-es") => SolverKind::CmaEs,
            Some("random") => SolverKind::Random,
            Some("grid") => SolverKind::Grid,
            Some(other) => {
                errs.push(src.error_at_key(
                    "solver.kind",
                    format!("unknown solver \"{other}\": expected particle-swarm, cma-es, random or grid"),
                ));
                SolverKind::ParticleSwarm
            }
        };
        if kind == SolverKind::Grid && space.grid_size().is_none() && !space.variables.is_empty() {
            errs.push(src.error_at_key(
                "solver.kind",
                "a grid search needs every variable discrete (`integer` or `step`)",
            ));
        }
        let budget = spec.solver.budget.unwrap_or(200);
        if budget == 0 {
            errs.push(
                src.error_at_key("solver.budget", "the budget must be at least 1 evaluation"),
            );
        }
        if let Some(p) = spec.solver.population
            && !(2..=10_000).contains(&p)
        {
            errs.push(src.error_at_key(
                "solver.population",
                format!("{p} is out of range: valid [2, 10000]"),
            ));
        }
        let sigma0 = spec.solver.sigma0.unwrap_or(0.3);
        if !(sigma0.is_finite() && sigma0 > 0.0 && sigma0 <= 1.0) {
            errs.push(src.error_at_key(
                "solver.sigma0",
                format!("{sigma0} is out of range: valid (0, 1]"),
            ));
        }
        let start_at_baseline = match spec.solver.start.as_deref() {
            None | Some("baseline") => true,
            Some("centre") | Some("center") => false,
            Some(other) => {
                errs.push(src.error_at_key(
                    "solver.start",
                    format!("unknown start \"{other}\": expected baseline or centre"),
                ));
                true
            }
        };
        for (k, v) in [
            ("solver.inertia", spec.solver.inertia),
            ("solver.cognitive", spec.solver.cognitive),
            ("solver.social", spec.solver.social),
        ] {
            if let Some(v) = v
                && !(v.is_finite() && (0.0..=10.0).contains(&v))
            {
                errs.push(src.error_at_key(k, format!("{v} is out of range: valid [0, 10]")));
            }
        }
        let solver = SolverConfig {
            kind,
            budget,
            seed: spec.solver.seed.unwrap_or(0),
            population: spec.solver.population,
            sigma0,
            start_at_baseline,
            inertia: spec.solver.inertia,
            cognitive: spec.solver.cognitive,
            social: spec.solver.social,
        };

        // finalists and sensitivity
        let count = spec.finalists.count.unwrap_or(3);
        if !(1..=100).contains(&count) {
            errs.push(src.error_at_key(
                "finalists.count",
                format!("{count} is out of range: valid [1, 100]"),
            ));
        }
        let seeds = spec.finalists.seeds.unwrap_or(1);
        if !(1..=100).contains(&seeds) {
            errs.push(src.error_at_key(
                "finalists.seeds",
                format!("{seeds} is out of range: valid [1, 100]"),
            ));
        }
        if let Some(ProblemKind::Simulation { scenes, .. }) = &problem {
            for (j, s) in spec.finalists.set.iter().enumerate() {
                let key = format!("finalists.set[{j}]");
                match split_set(s) {
                    Err(m) => errs.push(src.error_at_key(&key, m)),
                    Ok((k, v)) => {
                        if let Some(e) = scenes
                            .iter()
                            .find_map(|e| e.scene.with_key(&k, v.clone()).err())
                        {
                            errs.push(src.error_at_key(&key, short(&e)));
                        }
                    }
                }
            }
        }
        let finalists = FinalistsConfig {
            count,
            set: spec.finalists.set.clone(),
            seeds,
        };
        let step = spec.sensitivity.step.unwrap_or(0.05);
        if !(step.is_finite() && step > 0.0 && step <= 0.5) {
            errs.push(src.error_at_key(
                "sensitivity.step",
                format!("{step} is out of range: valid (0, 0.5]"),
            ));
        }
        let points = spec.sensitivity.points.unwrap_or(1);
        if !(1..=10).contains(&points) {
            errs.push(src.error_at_key(
                "sensitivity.points",
                format!("{points} is out of range: valid [1, 10]"),
            ));
        }
        let sensitivity = SensitivityConfig {
            enabled: spec.sensitivity.enabled.unwrap_or(true),
            step,
            points,
        };

        if !errs.is_empty() || problem.is_none() {
            return Err(if errs.len() == 1 {
                Error::Input(errs.remove(0))
            } else {
                Error::Inputs(errs)
            });
        }
        let name = spec
            .name
            .clone()
            .or_else(|| {
                src.path
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
            })
            .unwrap_or_else(|| "objective".into());
        Ok(Objective {
            name,
            description: spec.description.clone(),
            path: src.path.clone(),
            problem: problem.expect("checked above"),
            space,
            concept_variable,
            terms,
            constraints,
            solver,
            finalists,
            sensitivity,
            fingerprint: hash.finish(),
            source: src,
            spec,
        })
    }

    /// The finalists' scene overrides (`[finalists] set`), parsed (validated at load).
    pub fn finalist_overrides(&self) -> Vec<(String, toml::Value)> {
        self.finalists
            .set
            .iter()
            .filter_map(|s| split_set(s).ok())
            .collect()
    }

    /// The scenes (empty for an analytic problem).
    pub fn scenes(&self) -> &[SceneEntry] {
        match &self.problem {
            ProblemKind::Simulation { scenes, .. } => scenes,
            ProblemKind::Analytic(_) => &[],
        }
    }

    /// Whether any scene draws random numbers (so generations need common random numbers).
    pub fn random(&self) -> bool {
        match &self.problem {
            ProblemKind::Simulation { scenes, .. } => scenes.iter().any(|s| s.seed_key.is_some()),
            ProblemKind::Analytic(a) => a.noise != 0.0,
        }
    }
}

/// Whether a design key exists and takes a number (without judging the value).
fn settable(d: &Design, key: &str, value: &toml::Value) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    match parts.as_slice() {
        ["joint", name, "origin", axis] => {
            if !d.urdf.joints.iter().any(|j| j.name == *name) {
                return Err(format!("no joint \"{name}\" in the URDF"));
            }
            if !["x", "y", "z", "roll", "pitch", "yaw"].contains(axis) {
                return Err("expected origin.x|y|z|roll|pitch|yaw".into());
            }
            Ok(())
        }
        ["link", name, "mass"] => d
            .urdf
            .links
            .iter()
            .any(|l| l.name == *name)
            .then_some(())
            .ok_or_else(|| format!("no link \"{name}\" in the URDF")),
        ["joint", ..] | ["link", ..] => Err(
            "URDF keys are joint.<name>.origin.x|y|z|roll|pitch|yaw and link.<name>.mass".into(),
        ),
        _ => set_spec_key(&d.spec, key, value.clone()).map(|_| ()),
    }
}

/// Split `key=value` into the key and the parsed TOML value.
pub fn split_set(s: &str) -> Result<(String, toml::Value), String> {
    match s.split_once('=') {
        Some((k, v)) if !k.trim().is_empty() => Ok((k.trim().to_string(), parse_value(v.trim()))),
        _ => Err(format!("\"{s}\": expected KEY=VALUE")),
    }
}

/// An error's message without the file prefix of an input error.
fn short(e: &Error) -> String {
    match e {
        Error::Input(ie) => match &ie.what {
            Some(w) => format!("{w}: {}", ie.message),
            None => ie.message.clone(),
        },
        Error::Inputs(v) => v
            .iter()
            .map(|ie| ie.message.clone())
            .collect::<Vec<_>>()
            .join("; "),
        Error::Override { key, message } => format!("{key}: {message}"),
        other => other.to_string(),
    }
}

fn resolve(dir: &Path, p: &str) -> PathBuf {
    let p = Path::new(p);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        dir.join(p)
    }
}

/// Load a design named at `key` (its errors are its own file's), hash its files, apply `set`.
fn load_design(
    key: &str,
    path: &str,
    set: &[String],
    dir: &Path,
    src: &SourceFile,
    hash: &mut Fnv,
    errs: &mut Vec<InputError>,
) -> Option<Design> {
    let p = resolve(dir, path);
    if !p.is_file() {
        errs.push(src.error_at_key(
            &format!("{key}.path"),
            format!("no design file at {}", p.display()),
        ));
        return None;
    }
    let mut design = match Design::load(&p) {
        Ok(d) => d,
        Err(e) => {
            errs.extend(e.input_errors().into_iter().cloned());
            if e.input_errors().is_empty() {
                errs.push(src.error_at_key(&format!("{key}.path"), short(&e)));
            }
            return None;
        }
    };
    hash.write(design.toml.text.as_bytes());
    if let Ok(bytes) = std::fs::read(&design.urdf_path) {
        hash.write(&bytes);
    }
    for (j, s) in set.iter().enumerate() {
        let at = format!("{key}.set[{j}]");
        match split_set(s) {
            Err(m) => errs.push(src.error_at_key(&at, m)),
            Ok((k, _)) if !is_design_key(&k) => errs.push(src.error_at_key(
                &at,
                format!("`{k}` is not a design key (scene keys go in a [[scene]] `set`)"),
            )),
            Ok((k, v)) => match design.with_key(&k, v) {
                Ok(d) => design = d,
                Err(e) => errs.push(src.error_at_key(&at, short(&e))),
            },
        }
    }
    Some(design)
}

fn concept(
    key: &str,
    c: &ConceptSpec,
    dir: &Path,
    src: &SourceFile,
    hash: &mut Fnv,
    errs: &mut Vec<InputError>,
) -> Option<Concept> {
    let design = load_design(key, &c.path, &c.set, dir, src, hash, errs)?;
    let stand_in = match &c.stand_in {
        None => None,
        Some(s) => {
            let at = format!("{key}.stand_in");
            let bed = load_design(&at, &s.path, &s.set, dir, src, hash, errs)?;
            if bed.test_bed.is_none() || bed.wheels.len() != 1 {
                errs.push(src.error_at_key(
                    &format!("{at}.path"),
                    format!(
                        "the stand-in {} must be a single-wheel test bed ([test_bed] and one wheel)",
                        bed.name
                    ),
                ));
                return None;
            }
            let copy = s.copy.clone().unwrap_or_else(|| {
                DEFAULT_STAND_IN_COPY
                    .iter()
                    .map(|k| k.to_string())
                    .collect()
            });
            for (j, k) in copy.iter().enumerate() {
                if !is_design_key(k) || k.starts_with("joint.") || k.starts_with("link.") {
                    errs.push(src.error_at_key(
                        &format!("{at}.copy[{j}]"),
                        format!("`{k}` is not a design TOML key"),
                    ));
                }
            }
            let load = match &s.load {
                None => StandInLoad::RoverShare,
                Some(toml::Value::String(m)) if m == "rover-share" => StandInLoad::RoverShare,
                Some(toml::Value::String(m)) if m == "scene" => StandInLoad::Scene,
                Some(toml::Value::Float(f)) if f.is_finite() && *f >= 0.0 => {
                    StandInLoad::Newtons(*f)
                }
                Some(toml::Value::Integer(i)) if *i >= 0 => StandInLoad::Newtons(*i as f64),
                Some(other) => {
                    errs.push(src.error_at_key(
                        &format!("{at}.load"),
                        format!("{other}: expected \"rover-share\", \"scene\" or a load in N ≥ 0"),
                    ));
                    StandInLoad::RoverShare
                }
            };
            Some(StandIn { bed, copy, load })
        }
    };
    Some(Concept {
        name: c.name.clone().unwrap_or_else(|| design.name.clone()),
        design,
        stand_in,
    })
}

fn scenes(
    spec: &ObjectiveSpec,
    dir: &Path,
    src: &SourceFile,
    hash: &mut Fnv,
    errs: &mut Vec<InputError>,
) -> Vec<SceneEntry> {
    if spec.scenes.is_empty() {
        errs.push(src.error_at_key("scene", "no scenes: add [[scene]] tables"));
    }
    let mut out: Vec<SceneEntry> = Vec::new();
    for (i, s) in spec.scenes.iter().enumerate() {
        let at = |k: &str| format!("scene[{i}].{k}");
        let p = resolve(dir, &s.path);
        if !p.is_file() {
            errs.push(src.error_at_key(&at("path"), format!("no scene file at {}", p.display())));
            continue;
        }
        let mut scene = match Scene::load(&p) {
            Ok(x) => x,
            Err(e) => {
                errs.extend(e.input_errors().into_iter().cloned());
                if e.input_errors().is_empty() {
                    errs.push(src.error_at_key(&at("path"), short(&e)));
                }
                continue;
            }
        };
        hash.write(scene.source.text.as_bytes());
        let mut ok = true;
        for (j, set) in s.set.iter().enumerate() {
            let key = format!("scene[{i}].set[{j}]");
            match split_set(set) {
                Err(m) => {
                    errs.push(src.error_at_key(&key, m));
                    ok = false;
                }
                Ok((k, _)) if is_design_key(&k) => {
                    errs.push(src.error_at_key(
                        &key,
                        format!("`{k}` is a design key: set it in [design] `set`"),
                    ));
                    ok = false;
                }
                Ok((k, v)) => match scene.with_key(&k, v) {
                    Ok(x) => scene = x,
                    Err(e) => {
                        errs.push(src.error_at_key(&key, short(&e)));
                        ok = false;
                    }
                },
            }
        }
        if let Some(k) = &s.seed_key
            && let Err(e) = scene.with_key(k, toml::Value::Integer(1))
        {
            errs.push(src.error_at_key(&at("seed_key"), short(&e)));
            ok = false;
        }
        let weight = s.weight.unwrap_or(1.0);
        if !(weight.is_finite() && weight > 0.0 && weight <= 1e6) {
            errs.push(src.error_at_key(
                &at("weight"),
                format!("{weight} is out of range: valid (0, 1e6]"),
            ));
            ok = false;
        }
        let mut name = s.name.clone().unwrap_or_else(|| scene.name.clone());
        if s.name.is_none() && spec.scenes.len() > 1 {
            name = format!("{name}#{i}");
        }
        if out.iter().any(|e| e.name == name) {
            errs.push(src.error_at_key(&at("name"), format!("two scenes are named \"{name}\"")));
            ok = false;
        }
        if ok {
            out.push(SceneEntry {
                name,
                scene,
                weight,
                seed_key: s.seed_key.clone(),
                set: s.set.clone(),
            });
        }
    }
    out
}

fn analytic(
    a: &AnalyticSpec,
    spec: &ObjectiveSpec,
    src: &SourceFile,
    errs: &mut Vec<InputError>,
) -> Option<Analytic> {
    let function = match a.function.as_str() {
        "sphere" => AnalyticFunction::Sphere,
        "rosenbrock" => AnalyticFunction::Rosenbrock,
        other => {
            errs.push(src.error_at_key(
                "analytic.function",
                format!("unknown function \"{other}\": expected sphere or rosenbrock"),
            ));
            return None;
        }
    };
    let n = spec.variables.len();
    let optimum = match (function, &a.optimum) {
        (AnalyticFunction::Rosenbrock, Some(_)) => {
            errs.push(src.error_at_key("analytic.optimum", "the Rosenbrock optimum is 1, …, 1"));
            return None;
        }
        (AnalyticFunction::Rosenbrock, None) => vec![1.0; n],
        (AnalyticFunction::Sphere, Some(o)) => o.clone(),
        (AnalyticFunction::Sphere, None) => vec![0.0; n],
    };
    if function == AnalyticFunction::Rosenbrock && n < 2 {
        errs.push(src.error_at_key(
            "variable",
            "the Rosenbrock function needs at least 2 variables",
        ));
    }
    let noise = a.noise.unwrap_or(0.0);
    if !(noise.is_finite() && noise >= 0.0) {
        errs.push(src.error_at_key("analytic.noise", format!("{noise} must be ≥ 0")));
    }
    Some(Analytic {
        function,
        optimum,
        noise,
        delay_ms: a.delay_ms.unwrap_or(0),
        fail_above: a.fail_above,
    })
}

/// FNV-1a, 64 bit: a hash that is the same on every machine and Rust version.
#[derive(Debug, Clone, Copy)]
pub struct Fnv(u64);

impl Fnv {
    pub fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    pub fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
        // separate consecutive writes
        self.0 ^= 0xff;
        self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
    }
    pub fn finish(self) -> u64 {
        self.0
    }
}

impl Default for Fnv {
    fn default() -> Self {
        Self::new()
    }
}
