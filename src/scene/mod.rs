//! Scenes (terrain, gravity, rig, duration, window, fidelity), rigs, probes and metrics, and
//! the [`Simulation`] that steps a model through a scene (DESIGN.md §9).

pub mod analytic;
pub mod converge;
pub mod fidelity;
pub mod mobility;
pub mod probes;
pub mod rig;
pub mod rocks;
pub mod sim;
pub mod soil;
pub mod spec;

use std::path::{Path, PathBuf};

pub use rig::{Direction, Manoeuvre, Rig, RigKind};
pub use sim::{Outcome, Simulation};
pub use spec::SceneSpec;

use crate::design::variables::set_spec_key;
use crate::error::{Error, InputError};
use crate::source::{SourceFile, parse_indexed};
use crate::terrain::{Dem, Soil};

/// Rigid ground (hard plane): elastic foundation with Coulomb friction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HardGround {
    /// Coulomb friction coefficient. Default 0.8.
    pub friction: f64,
    /// Elastic-foundation modulus K/s (Pa/m). Default 2e8 (a penalty matched to dt 5e-4).
    pub stiffness: f64,
    /// Areal damping d (Pa·s/m). Default 5e5: about 0.25 of critical for a 30 kg share of
    /// a rover on one wheel at the default stiffness (ζ = d/(2√((K/s) m / A)), A ≈ 3e-3 m²).
    pub damping: f64,
}

impl Default for HardGround {
    fn default() -> Self {
        Self {
            friction: 0.8,
            stiffness: 2.0e8,
            damping: 5.0e5,
        }
    }
}

/// What the ground is made of.
#[derive(Debug, Clone, PartialEq)]
pub enum Ground {
    Hard(HardGround),
    Soil(Box<Soil>),
}

/// The terrain of a scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Terrain {
    pub ground: Ground,
    /// Base-plane slope (rad), rising along +x of the base frame.
    pub slope: f64,
    pub dem: Option<Dem>,
    /// Hard-ground parameters (also used for rocks and belly contact on soil scenes).
    pub hard: HardGround,
}

/// SCM pressure distribution (DESIGN.md §6.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PressureDistribution {
    Seed,
    Uniform,
}

/// SCM force law (DESIGN.md §6.6).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ForceLaw {
    BekkerJanosi,
    Dlr2010,
}

/// Slip-sinkage model (DESIGN.md §6.9).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SlipSinkage {
    Off,
    Empirical,
    Excavation,
}

/// Default time between erosion passes (s). Erosion is a quasi-static relaxation: soil
/// slides one node spacing h in about √(2h/g), 45 ms at 1 cm on Earth and 111 ms on the
/// Moon, so a pass every 2.5 ms still relaxes it an order of magnitude faster than it
/// could fall. On the SCM benchmark scene (dt 0.5 ms) passes every step and every fifth
/// give the same drawbar pull to 1e-3 N, at 0.6 the commit time.
pub const EROSION_INTERVAL: f64 = 2.5e-3;
/// Default time between flow passes (s): the erosion's, so that each erosion pass finds the
/// deposits of its interval placed.
pub const FLOW_INTERVAL: f64 = EROSION_INTERVAL;

/// SCM switches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScmOptions {
    pub pressure_distribution: PressureDistribution,
    /// f_c of f = f_c (1 − χ). Default 1.
    pub gamma_fc: f64,
    /// ℓ / b_eff. Default 0.25.
    pub gamma_length_ratio: f64,
    /// q_c of the γ sharpening q = 1 + q_c (1 − χ). Default 2.4.
    pub gamma_sharpening: f64,
    /// How far (grid spacings) a patch may move before γ is recomputed; 0: every step.
    /// Default 0.25.
    pub gamma_refresh: f64,
    pub force_law: ForceLaw,
    pub soil_flow: bool,
    pub erosion: bool,
    /// Time between erosion passes (s); 0 (or anything up to dt) erodes every step. Each
    /// pass covers every node an object's window held since the last one, plus the margin.
    /// Default [`EROSION_INTERVAL`].
    pub erosion_interval: f64,
    /// Time between flow passes (s); 0 (or anything up to dt) spreads every step. Between
    /// passes the horizontal share of each node's displaced volume is held at the node and
    /// spread at the next pass along its volume-weighted direction
    /// (`contact::scm::soil_flow::Pending`); an object whose contact nodes changed (its
    /// border moved) spreads what it holds at once. Default [`FLOW_INTERVAL`].
    pub flow_interval: f64,
    pub slip_sinkage: SlipSinkage,
    /// Rankine passive pressure on wheels' side walls (`contact::scm::side_wall`). Default
    /// false: on, it changes the path of the whole-rover drawbar runs at s = 0.5 (exomars
    /// rear-left R/N 0.66 against the front's 0.56, while the walls' own work over the run
    /// is 2 J; that comparison is chaotic there and no longer asserted), it has not been
    /// through the whole suite switched on, and it does not yet give the rut guidance it was
    /// built for.
    pub side_walls: bool,
    /// Rankine passive pressure on wheels' fronts from the soil they push ahead
    /// (`contact::scm::bulldoze`); needs `soil_flow`. Default false: it lowers every
    /// wheel's drawbar pull by b F' of its sinkage (the benchmark scene's by 4.9 N), which
    /// the closed-form checks (Wong–Reece, the Bekker rigid wheel) do not include.
    pub bulldozing: bool,
    /// The flanks of grousers the grid resolves press the soil beside them at most with its
    /// passive earth pressure (`contact::scm`, `passive_face`). Default true: it ends the
    /// slipping grousered wheel's runaway (mss-d, s = 0.9, loose deposits off: 103 N instead
    /// of 421 N); whole rovers at their default grids (coarser than their grousers, which are
    /// then their tip cylinders) are not affected.
    pub passive_faces: bool,
    /// The soil between two grousers is carried with the wheel once the rim between them
    /// presses soil, and presses on the soil beneath at the tip cylinder (`contact::scm`,
    /// `fill_gaps`), on a grid that resolves the grousers. Default true.
    pub gap_fill: bool,
    /// Loose deposits (`PressureLaw::stress_loose`, `soil_flow`): soil deposited or eroded
    /// onto a node stays loose (its own Bekker law, pressed out of the node's top) until
    /// pressed through; only loose soil erodes; deposits and erosion keep out of the room
    /// under an object. Default true: without it a deposit on a compacted rut is as stiff as
    /// the rut and each deposit-and-press cycle deepens the node's Bekker reference, so a
    /// slipping wheel rides on its own deposits (a smooth wheel on mss-d pulled DP/W 0.52
    /// at s = 0.9 with tan δ = 0.39, mer's sinkage fell from s = 0.25 to 0.5).
    pub loose_deposits: bool,
    /// A flexible rim's deflection is interpolated between its segment centres, and each
    /// node's force loads the two segments either side by the same weights
    /// (`contact::scm::flex_soil_continuous`): a continuous band on radial springs, without
    /// steps at the segment boundaries. Default false (independent segments, DESIGN.md §8).
    /// SCM only: PCM keeps independent segments. With `gap_fill` the gaps' reference
    /// cylinder lifts with the band's interpolated deflection, as the band does.
    pub continuous_rim: bool,
}

/// Resolution settings; `None` means derived from the model (wheel size, grousers, speed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fidelity {
    pub preset: Preset,
    pub grid_spacing: Option<f64>,
    pub dt: Option<f64>,
    pub vertex_spacing: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    Coarse,
    Normal,
    Fine,
    /// No simulation: the quasi-static Wong–Reece model on the static wheel loads
    /// ([`analytic`]), for screening.
    Analytic,
}

impl Preset {
    /// Refinement factor relative to `normal` (grid spacing, time step, mesh spacing); the
    /// analytic preset has no grid (1 where a resolution is still derived).
    pub fn factor(self) -> f64 {
        match self {
            Preset::Coarse => 2.0,
            Preset::Normal | Preset::Analytic => 1.0,
            Preset::Fine => 0.5,
        }
    }
}

/// A validated scene.
#[derive(Debug, Clone)]
pub struct Scene {
    pub name: String,
    pub path: PathBuf,
    pub source: SourceFile,
    pub spec: SceneSpec,
    /// Gravity magnitude (m/s²).
    pub gravity: f64,
    /// Simulated time (s), if the file fixes it.
    pub duration: Option<f64>,
    /// Steady window (s), if the file fixes it.
    pub window: Option<[f64; 2]>,
    pub terrain: Terrain,
    /// Rocks and hard obstacles (`terrain.rocks`) for the Polygonal Contact Model.
    pub rocks: Vec<rocks::Rock>,
    pub rig: Rig,
    pub fidelity: Fidelity,
    pub scm: ScmOptions,
    /// Plate dimensions overriding the design's, (radius) or (length, width).
    pub plate: spec::PlateOverride,
    /// Warnings found while resolving (soil measured at another gravity, ...).
    pub warnings: Vec<String>,
}

impl Scene {
    /// Load and validate a scene file.
    pub fn load(path: &Path) -> Result<Scene, Error> {
        let (spec, src) = parse_indexed::<SceneSpec>(SourceFile::read(path)?)?;
        Scene::from_spec(spec, src)
    }

    /// A scene from text (tests, inline scenes).
    pub fn from_text(path: &Path, text: &str) -> Result<Scene, Error> {
        let (spec, src) =
            parse_indexed::<SceneSpec>(SourceFile::from_text(path, text.to_string()))?;
        Scene::from_spec(spec, src)
    }

    /// Validate a spec; every problem names the key and its line.
    pub fn from_spec(spec: SceneSpec, src: SourceFile) -> Result<Scene, Error> {
        let mut errs: Vec<InputError> = Vec::new();
        let mut range = |key: &str, v: f64, lo: f64, hi: f64, unit: &str| -> f64 {
            if !(v.is_finite() && v >= lo && v <= hi) {
                errs.push(src.error_at_key(
                    key,
                    format!("{v} {unit} is out of range: valid [{lo}, {hi}]"),
                ));
            }
            v
        };
        let gravity = range("gravity", spec.gravity.unwrap_or(9.81), 0.0, 100.0, "m/s²");
        let duration = spec.duration.map(|d| range("duration", d, 1e-6, 1e6, "s"));
        let slope = range(
            "terrain.slope_deg",
            spec.terrain.slope_deg.unwrap_or(0.0),
            -80.0,
            80.0,
            "deg",
        )
        .to_radians();
        let hard = HardGround {
            friction: range(
                "terrain.friction",
                spec.terrain.friction.unwrap_or(0.8),
                0.0,
                5.0,
                "",
            ),
            stiffness: range(
                "terrain.ground_stiffness",
                spec.terrain.ground_stiffness.unwrap_or(2.0e8),
                1.0,
                1e15,
                "Pa/m",
            ),
            damping: range(
                "terrain.ground_damping",
                spec.terrain.ground_damping.unwrap_or(5.0e5),
                0.0,
                1e12,
                "Pa·s/m",
            ),
        };
        let rig = rig::Rig::from_spec(&spec.rig, &src, &mut errs);
        let fidelity = resolve_fidelity(&spec.fidelity, &src, &mut errs);
        let scm = resolve_scm(&spec.scm, &src, &mut errs);
        let mut window = None;
        if let Some([t0, t1]) = spec.window {
            if !(t0.is_finite() && t1.is_finite() && t0 >= 0.0 && t1 > t0) {
                errs.push(src.error_at_key(
                    "window",
                    format!("the steady window [{t0}, {t1}] s must have 0 ≤ t0 < t1"),
                ));
            } else if duration.is_some_and(|d| t1 > d + 1e-12) {
                errs.push(src.error_at_key(
                    "window",
                    format!("the steady window ends at {t1} s, after the duration"),
                ));
            } else {
                window = Some([t0, t1]);
            }
        }
        let mut warnings = Vec::new();
        let ground = match &spec.terrain.soil {
            None => Ground::Hard(hard),
            Some(choice) => match choice.resolve() {
                Ok(soil) => {
                    if let Some(w) = soil.gravity_warning(gravity) {
                        warnings.push(w);
                    }
                    Ground::Soil(Box::new(soil))
                }
                Err(problems) => {
                    for p in problems {
                        let key = if matches!(choice, crate::terrain::SoilChoice::Named(_)) {
                            "terrain.soil".to_string()
                        } else {
                            format!("terrain.soil.{}", p.key)
                        };
                        errs.push(src.error_at_key(&key, p.message));
                    }
                    Ground::Hard(hard)
                }
            },
        };
        let dem = match &spec.terrain.dem {
            None => None,
            Some(file) => {
                let p = src.path.parent().unwrap_or(Path::new(".")).join(file);
                match Dem::load(&p) {
                    Ok(d) => Some(d),
                    Err(e) => {
                        if e.line.is_none() {
                            errs.push(src.error_at_key("terrain.dem", e.message));
                        } else {
                            errs.push(e);
                        }
                        None
                    }
                }
            }
        };
        if dem.is_some() && slope != 0.0 {
            errs.push(src.error_at_key(
                "terrain.dem",
                "a DEM and a slope cannot be combined: tilt the DEM itself",
            ));
        }
        let rocks = rocks::parse(&spec.terrain.rocks, &src, &hard, &mut errs);
        if let Some(p) = &spec.plate {
            for (k, v) in [
                ("plate.radius", p.radius),
                ("plate.length", p.length),
                ("plate.width", p.width),
            ] {
                if let Some(v) = v
                    && !(v.is_finite() && v > 0.0 && v <= 5.0)
                {
                    errs.push(src.error_at_key(k, format!("{v} m is out of range: valid (0, 5]")));
                }
            }
        }
        if !errs.is_empty() {
            return Err(if errs.len() == 1 {
                Error::Input(errs.remove(0))
            } else {
                Error::Inputs(errs)
            });
        }
        Ok(Scene {
            name: spec
                .name
                .clone()
                .or_else(|| {
                    src.path
                        .file_stem()
                        .map(|s| s.to_string_lossy().into_owned())
                })
                .unwrap_or_else(|| "scene".into()),
            path: src.path.clone(),
            plate: spec.plate.clone().unwrap_or_default(),
            source: src,
            spec,
            gravity,
            duration,
            window,
            terrain: Terrain {
                ground,
                slope,
                dem,
                hard,
            },
            rocks,
            rig,
            fidelity,
            scm,
            warnings,
        })
    }

    /// A copy with one scene key changed, re-validated.
    pub fn with_key(&self, key: &str, value: toml::Value) -> Result<Scene, Error> {
        let spec = set_spec_key(&self.spec, key, value).map_err(|message| Error::Override {
            key: key.to_string(),
            message,
        })?;
        Scene::from_spec(spec, self.source.clone()).map_err(|e| match e {
            Error::Input(ie) => Error::Override {
                key: key.to_string(),
                message: ie.message,
            },
            Error::Inputs(v) => Error::Override {
                key: key.to_string(),
                message: v
                    .iter()
                    .map(|e| e.message.clone())
                    .collect::<Vec<_>>()
                    .join("; "),
            },
            other => other,
        })
    }

    /// The gravity vector in the world (z up).
    pub fn gravity_w(&self) -> nalgebra::Vector3<f64> {
        nalgebra::Vector3::new(0.0, 0.0, -self.gravity)
    }

    /// The soil, if the ground is soft.
    pub fn soil(&self) -> Option<&Soil> {
        match &self.terrain.ground {
            Ground::Soil(s) => Some(s),
            Ground::Hard(_) => None,
        }
    }
}

fn resolve_fidelity(
    spec: &spec::FidelitySpec,
    src: &SourceFile,
    errs: &mut Vec<InputError>,
) -> Fidelity {
    let preset = match spec.preset.as_deref() {
        None | Some("normal") => Preset::Normal,
        Some("coarse") => Preset::Coarse,
        Some("fine") => Preset::Fine,
        Some("analytic") => Preset::Analytic,
        Some(other) => {
            errs.push(src.error_at_key(
                "fidelity.preset",
                format!("unknown preset \"{other}\": expected analytic, coarse, normal or fine"),
            ));
            Preset::Normal
        }
    };
    // the lower ends keep a run finite in memory and time: a 0.5 mm grid puts 3e5 nodes
    // under a 0.5 m wheel, a 1 µs step is 1e6 steps per simulated second
    let mut within = |key: &str, v: Option<f64>, lo: f64, hi: f64, unit: &str| -> Option<f64> {
        let v = v?;
        if !(v.is_finite() && v >= lo && v <= hi) {
            errs.push(src.error_at_key(
                key,
                format!("{v} {unit} is out of range: valid [{lo:e}, {hi}] {unit}"),
            ));
            return None;
        }
        Some(v)
    };
    Fidelity {
        preset,
        grid_spacing: within("fidelity.grid_spacing", spec.grid_spacing, 5e-4, 1.0, "m"),
        dt: within("fidelity.dt", spec.dt, 1e-6, 0.1, "s"),
        vertex_spacing: within(
            "fidelity.vertex_spacing",
            spec.vertex_spacing,
            1e-4,
            1.0,
            "m",
        ),
    }
}

fn resolve_scm(spec: &spec::ScmSpec, src: &SourceFile, errs: &mut Vec<InputError>) -> ScmOptions {
    let mut pick = |key: &str, v: Option<&str>, options: &[&str], default: usize| -> usize {
        match v {
            None => default,
            Some(s) => options.iter().position(|o| *o == s).unwrap_or_else(|| {
                errs.push(src.error_at_key(
                    key,
                    format!(
                        "unknown value \"{s}\": expected one of {}",
                        options.join(", ")
                    ),
                ));
                default
            }),
        }
    };
    let pd = pick(
        "scm.pressure_distribution",
        spec.pressure_distribution.as_deref(),
        &["seed", "uniform"],
        0,
    );
    let fl = pick(
        "scm.force_law",
        spec.force_law.as_deref(),
        &["bekker-janosi", "dlr-2010"],
        0,
    );
    // slip-sinkage is on by default (empirical, DESIGN.md §6.9): every single-wheel
    // experiment shows sinkage growing with slip, nothing else in the SCM makes it, and the
    // empirical law n = n₀ + n₁ s is smooth in s and sourced in form (Ding et al. 2011);
    // `excavation` is mechanistic but sets in at a threshold (shear at failure) and is
    // calibrated on one case. Closed-form checks turn it off.
    let ss = pick(
        "scm.slip_sinkage",
        spec.slip_sinkage.as_deref(),
        &["off", "empirical", "excavation"],
        1,
    );
    let gamma_fc = spec.gamma_fc.unwrap_or(1.0);
    if !(gamma_fc.is_finite() && (0.0..=5.0).contains(&gamma_fc)) {
        errs.push(src.error_at_key(
            "scm.gamma_fc",
            format!("{gamma_fc} is out of range: valid [0, 5]"),
        ));
    }
    let ratio = spec.gamma_length_ratio.unwrap_or(0.25);
    if !(ratio.is_finite() && ratio > 0.0 && ratio <= 10.0) {
        errs.push(src.error_at_key(
            "scm.gamma_length_ratio",
            format!("{ratio} is out of range: valid (0, 10]"),
        ));
    }
    let refresh = spec.gamma_refresh.unwrap_or(0.25);
    if !(refresh.is_finite() && (0.0..=5.0).contains(&refresh)) {
        errs.push(src.error_at_key(
            "scm.gamma_refresh",
            format!("{refresh} is out of range: valid [0, 5] grid spacings"),
        ));
    }
    let erosion_interval = spec.erosion_interval.unwrap_or(EROSION_INTERVAL);
    if !(erosion_interval.is_finite() && (0.0..=0.1).contains(&erosion_interval)) {
        errs.push(src.error_at_key(
            "scm.erosion_interval",
            format!("{erosion_interval} is out of range: valid [0, 0.1] s"),
        ));
    }
    let flow_interval = spec.flow_interval.unwrap_or(FLOW_INTERVAL);
    if !(flow_interval.is_finite() && (0.0..=0.1).contains(&flow_interval)) {
        errs.push(src.error_at_key(
            "scm.flow_interval",
            format!("{flow_interval} is out of range: valid [0, 0.1] s"),
        ));
    }
    let bulldozing = spec.bulldozing.unwrap_or(false);
    if bulldozing && spec.soil_flow == Some(false) {
        let why = "scm.bulldozing = true needs scm.soil_flow = true: without the flow the soil \
                   is compacted in place and nothing is pushed ahead";
        errs.push(src.error_at_key("scm.bulldozing", why.to_string()));
    }
    let sharpening = spec.gamma_sharpening.unwrap_or(2.4);
    if !(sharpening.is_finite() && (0.0..=10.0).contains(&sharpening)) {
        errs.push(src.error_at_key(
            "scm.gamma_sharpening",
            format!("{sharpening} is out of range: valid [0, 10]"),
        ));
    }
    ScmOptions {
        pressure_distribution: [PressureDistribution::Seed, PressureDistribution::Uniform][pd],
        gamma_fc,
        gamma_length_ratio: ratio,
        gamma_sharpening: sharpening,
        gamma_refresh: refresh,
        force_law: [ForceLaw::BekkerJanosi, ForceLaw::Dlr2010][fl],
        soil_flow: spec.soil_flow.unwrap_or(true),
        erosion: spec.erosion.unwrap_or(true),
        erosion_interval,
        flow_interval,
        side_walls: spec.side_walls.unwrap_or(false),
        bulldozing,
        passive_faces: spec.passive_faces.unwrap_or(true),
        gap_fill: spec.gap_fill.unwrap_or(true),
        loose_deposits: spec.loose_deposits.unwrap_or(true),
        continuous_rim: spec.continuous_rim.unwrap_or(false),
        slip_sinkage: [
            SlipSinkage::Off,
            SlipSinkage::Empirical,
            SlipSinkage::Excavation,
        ][ss],
    }
}
