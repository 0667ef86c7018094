//! The scene file as written on disk (serde, `deny_unknown_fields`), with the stable keys of
//! DESIGN.md §9. Angles are in degrees in the file (`_deg`), radians in the resolved
//! [`super::Scene`].

use serde::{Deserialize, Serialize};

/// The whole scene file.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct SceneSpec {
    /// Short name for reports.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Gravity magnitude (m/s²): 9.81 Earth, 3.71 Mars, 1.62 Moon. Default 9.81.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity: Option<f64>,
    /// Simulated time (s). Default: what the rig needs (settle + ramp + steady window).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
    /// Steady window [t0, t1] (s) for averages. Default: the rig's own.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window: Option<[f64; 2]>,
    #[serde(default)]
    pub terrain: TerrainSpec,
    #[serde(default)]
    pub rig: RigSpec,
    #[serde(default)]
    pub fidelity: FidelitySpec,
    #[serde(default)]
    pub scm: ScmSpec,
    /// Plate dimensions for the plate rig (override the design's `[plate]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plate: Option<PlateOverride>,
}

/// `[terrain]`
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct TerrainSpec {
    /// A catalogue soil name or an inline table of soil keys. Absent: hard ground.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub soil: Option<crate::terrain::SoilChoice>,
    /// Base-plane slope (deg), rising along +x of the base frame. Default 0. Range [0, 80].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slope_deg: Option<f64>,
    /// An ESRI ASCII grid (path relative to the scene file) as the base elevation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dem: Option<String>,
    /// Rocks: a list of tables (see `RockSpec`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub rocks: Vec<toml::Value>,
    /// Hard-ground Coulomb friction coefficient. Default 0.8. Range [0, 5].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<f64>,
    /// Hard-ground elastic-foundation modulus K/s (Pa/m). Default 2e8: a penalty matched to
    /// the default time step, not a rock's physical stiffness.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ground_stiffness: Option<f64>,
    /// Hard-ground areal damping (Pa·s/m). Default 5e5 (about a quarter of critical for a
    /// rover wheel); 0 gives rolling-resistance-free contact.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ground_damping: Option<f64>,
}

/// `[rig]`
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct RigSpec {
    /// `drive`, `park`, `carriage`, `plate`, `step-load`, `free-carriage`, `tether`,
    /// `slope`, `gradeability`, `obstacle`, `steer`. Default `drive`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
    /// Slip for the carriage and tether rigs. Range [−1, 1].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slip: Option<f64>,
    /// Dead load on the vertical slide (N), for the carriage, plate and step-load rigs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load: Option<f64>,
    /// ω r_ref (m/s). Default 0.1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<f64>,
    /// `up`, `down` or `cross` (slope rigs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<String>,
    /// Settle time at rest before driving (s). Default: the rig's own.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settle: Option<f64>,
    /// Ramp time of speed (s). Default: the rig's own.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ramp: Option<f64>,
    /// Speed of a test bed's lateral slide (m/s, +y), where the bed has one. Default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lateral_speed: Option<f64>,
    /// Carriage rig: the wheel rolls free (no drive torque) while the carriage tows it at
    /// `rig.speed`. Default false.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub towed: Option<bool>,
    /// Free-carriage rig: rate at which the wheel's drive torque grows after settling
    /// (N·m/s). Default 5. Range (0, 1e4].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_rate: Option<f64>,
    /// Free-carriage rig: the largest drive torque the ramp reaches (N·m); it is held there.
    /// Default: the drive's torque limit. Range (0, 1e5].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque: Option<f64>,
    /// Tether rig: height of the attachment point above the base plane (m), fixed in the
    /// chassis. Default: the centre-of-mass height of the standing rover. Range [0, 5].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tether_height: Option<f64>,
    /// Tether rig: the tether speed v_tether (m/s), held for every slip, with ω r_ref =
    /// v_tether / (1 − s). 0 or absent: ω r_ref = `rig.speed` and v_tether = (1 − s) ω r_ref.
    /// Range [0, 5].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tether_speed: Option<f64>,
    /// Tether rig with `rig.tether_speed`: the largest wheel surface speed ω r_ref (m/s); at
    /// high slip the tether slows to (1 − s) times it. Default 0.5 (at 1 m/s the grousers of
    /// the shipped rovers hit the soil hard enough to bounce the rover). Range (0, 5].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_wheel_speed: Option<f64>,
    /// Steer rig: `point-turn` (default) or `crab`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub manoeuvre: Option<String>,
    /// Steer rig, crab: the steering angle of every wheel (deg, positive to the left).
    /// Default 90 (across the slope for a rover facing up it), clamped 1° inside the
    /// steering stops. Range [−90, 90].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steer_angle_deg: Option<f64>,
    /// Gradeability rig: rate of the quasi-static tilt (deg/s). Default 1. Range (0, 20].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tilt_rate_deg_s: Option<f64>,
    /// Slope and gradeability: the steady slip below which a rover counts as climbing.
    /// Default 0.6. Range (0, 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slip_threshold: Option<f64>,
    /// Mobility rigs: the least length of the steady window (s), rounded up to whole grouser
    /// pitches. Default 4. Range (0, 1e4].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steady: Option<f64>,
    /// Mobility rigs: end the run when the rover is immobilised (slip → 1 without progress,
    /// or belly contact). Default true.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop_when_immobilised: Option<bool>,
}

/// `[fidelity]`
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct FidelitySpec {
    /// `coarse`, `normal` (default), `fine`, or `analytic` (no simulation: quasi-static
    /// Wong–Reece per wheel on the static loads, for screening).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// SCM grid spacing h (m). Default: from the wheel (DESIGN.md §6). Range [5e-4, 1].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grid_spacing: Option<f64>,
    /// Time step (s). Default 5e-4 (×2 coarse, ×½ fine). Range [1e-6, 0.1].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt: Option<f64>,
    /// Wheel-mesh circumferential vertex spacing (m). Range [1e-4, 1].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertex_spacing: Option<f64>,
}

/// `[scm]`: SCM switches (DESIGN.md §6), so a closed-form check can turn refinements off.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct ScmSpec {
    /// `seed` (default) or `uniform`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pressure_distribution: Option<String>,
    /// γ exponent scale f_c in f = f_c (1 − χ). Default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma_fc: Option<f64>,
    /// ℓ / b_eff of the γ kernel. Default 0.25.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma_length_ratio: Option<f64>,
    /// q_c of the γ sharpening q = 1 + q_c (1 − χ). Default 2.4.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma_sharpening: Option<f64>,
    /// Grid spacings a patch may move before γ is recomputed (0: every step). Default 0.25.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma_refresh: Option<f64>,
    /// `bekker-janosi` (default) or `dlr-2010`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force_law: Option<String>,
    /// Soil flow (bulldozing, deposition). Default true.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub soil_flow: Option<bool>,
    /// Erosion to the angle of repose. Default true.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub erosion: Option<bool>,
    /// Time between erosion passes (s; 0: every step). Default 2.5e-3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub erosion_interval: Option<f64>,
    /// Time between flow passes (s; 0: every step). Default 2.5e-3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flow_interval: Option<f64>,
    /// `off`, `empirical` (default) or `excavation`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slip_sinkage: Option<String>,
    /// Passive earth pressure on wheels' side walls. Default false.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub side_walls: Option<bool>,
    /// Passive earth pressure on wheels' fronts from the soil they push ahead (needs
    /// `soil_flow`). Default false.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bulldozing: Option<bool>,
    /// Steep faces (grousers, walls) press the soil beside them at most with its passive
    /// earth pressure. Default true.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub passive_faces: Option<bool>,
    /// The soil between grousers is carried with the wheel once the rim presses it.
    /// Default true.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gap_fill: Option<bool>,
    /// Deposited and eroded soil stays loose until pressed, and keeps out of the room under
    /// an object. Default true.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub loose_deposits: Option<bool>,
    /// A flexible rim is a continuous band between its segment centres (SCM). Default false.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub continuous_rim: Option<bool>,
}

/// `[plate]` in a scene.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct PlateOverride {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width: Option<f64>,
}
