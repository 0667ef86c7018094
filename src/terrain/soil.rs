//! Soil parameters: the resolved [`Soil`] (SI units, radians) the SCM reads, the scene-file
//! form [`SoilSpec`] (the stable soil keys of DESIGN.md §9, angles in degrees), and
//! [`SoilChoice`] (`terrain.soil = "mss-d"` or an inline table).
//!
//! Resolution: a catalogue name gives that soil; an inline table starts from its `base`
//! (a catalogue soil) and overrides only the keys it gives, or, without `base`, must give
//! `n`, `k_c`, `k_phi`, `cohesion` and `friction_angle_deg` and takes the documented defaults
//! for the rest (see the `DEFAULT_*` constants). Every resolved soil is validated; problems
//! name the TOML key, the value and the valid range.

use std::borrow::Cow;
use std::fmt;

use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::ser::Serializer;
use serde::{Deserialize, Serialize};

use super::catalogue;

/// Default Janosi shear modulus K (m) of an inline soil without `base`: 0.025 m, the top of
/// the 0.01–0.025 m range quoted for sands (Wong, *Theory of Ground Vehicles*: about 1 cm for
/// firm sand; Iagnemma et al. 2004, IEEE T-RO 20(5), dry sand: 2.5 cm). The larger K gives
/// less thrust at a given slip, the conservative side for drawbar pull.
pub const DEFAULT_SHEAR_MODULUS_K: f64 = 0.025;
/// Default bulk density (kg/m³) of an inline soil without `base`: 1500, the loose lunar
/// surface soil of the Lunar Sourcebook (Carrier, Olhoeft & Mendell 1991, 1.50 g/cm³ for the
/// top 15 cm), also typical of loose dry sands and Mars simulants.
pub const DEFAULT_DENSITY: f64 = 1500.0;
/// Default vertical damping d_s of the elastic branch (Pa·s/m): 2e4, the value of the Chrono
/// SCM single-wheel benchmark (`damping_R`). A numerical damping of the elastic unloading
/// branch, not a measured soil property; it never lifts the pressure above the Bekker yield.
pub const DEFAULT_DAMPING: f64 = 2.0e4;
/// Default shear damping β (s): 0.01. The Janosi shear law is rate-independent and has no
/// hysteresis, so a rover's chassis modes that the soil's shear stiffness carries (yaw,
/// pitch on the bogies, 3–7 Hz on the shipped rovers) were undamped: at slow tether speeds
/// they grew until each wheel's slip swung between 0 and 0.6. β is stiffness-proportional
/// (Rayleigh) damping of the shear, a damping ratio ζ = π f β at frequency f: 11–22 % at
/// 3.5–7 Hz, inside the 15–25 % measured on sands at shear strains of 10⁻³–10⁻² (Seed &
/// Idriss 1970, EERC 70-10; Hardin & Drnevich 1972, J. Soil Mech. Found. Div. 98(7)), the
/// small end of the strains under a wheel. ASSUMED: no source measures it for these soils.
/// In steady rolling it shifts the shear a distance β v_slip ahead (0.9 mm at 0.09 m/s,
/// against K = 15 mm): the README run's pull rises 0.7 %.
pub const DEFAULT_SHEAR_DAMPING: f64 = 0.01;
/// Default gravity (m/s²) at which the Bekker moduli were measured: 9.81, a laboratory
/// bevameter on Earth.
pub const DEFAULT_MEASURED_GRAVITY: f64 = 9.81;
/// Default plate-width range (m) of an inline soil without `base`: bevameter plates of 5 to
/// 30 cm. Where `k_c < 0` the lower end is raised to 1.5 |k_c|/k_phi (DESIGN.md §6.3) and the
/// upper end to at least twice the lower end.
pub const DEFAULT_PLATE_WIDTH_RANGE: [f64; 2] = [0.05, 0.30];
/// Default slip-sinkage coefficient n₁ of an inline soil without `base`: 0 (no slip-sinkage
/// unless the soil says so).
pub const DEFAULT_SLIP_SINKAGE_N1: f64 = 0.0;
/// Default excavation coefficient (calibrated, see [`Soil::excavation_coefficient`]): 0.2.
pub const DEFAULT_EXCAVATION_COEFFICIENT: f64 = 0.2;

/// Unloading (elastic) stiffness k_e of the elastic–plastic pressure law (DESIGN.md §6.5).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum UnloadingStiffness {
    /// The SCM derives k_e = 20 max(n, 1) k z_s^(n−1) from the scene's reference sinkage
    /// z_s (DESIGN.md §6.5) and states it in the run output. TOML: `"derived"`. The default.
    #[default]
    Derived,
    /// A given k_e (Pa/m). Range (0, ∞).
    Value(f64),
    /// Purely plastic: the seed's law (σ = p_B where z > z_p, else 0). TOML: `inf` or `"inf"`.
    Infinite,
}

/// A soil, resolved: SI units, angles in radians. Every field is documented with its unit,
/// the default an inline soil gets when it omits the key, and the valid range that
/// [`Soil::validate`] enforces.
#[derive(Debug, Clone, PartialEq)]
pub struct Soil {
    /// Catalogue name, the inline `name`, or `<base> (modified)` / `inline`.
    pub name: Cow<'static, str>,
    /// Bekker sinkage exponent n (–). Required. Range (0, 3].
    pub n: f64,
    /// Bekker cohesive modulus k_c (N/m^(n+1)). Required. Any finite value; negative is
    /// legal for fitted soils (MSS-D, GRC-1), see [`Soil::min_positive_width`].
    pub k_c: f64,
    /// Bekker frictional modulus k_phi (N/m^(n+2)). Required. Finite, and k_c/b + k_phi > 0
    /// over `plate_width_range`.
    pub k_phi: f64,
    /// Mohr–Coulomb cohesion c (Pa). Required. Range [0, ∞).
    pub cohesion: f64,
    /// Angle of internal friction φ (rad; TOML `friction_angle_deg`). Required.
    /// Range [0°, 90°).
    pub friction_angle: f64,
    /// Angle of repose ψ for erosion (rad; TOML `repose_angle_deg`). Default φ (the seed's
    /// MSS-D has φ = ψ). Range [0°, 90°).
    pub repose_angle: f64,
    /// Janosi–Hanamoto shear deformation modulus K (m). Default
    /// [`DEFAULT_SHEAR_MODULUS_K`]. Range (0, ∞).
    pub shear_modulus_k: f64,
    /// Bulk density (kg/m³), for soil volume and mass bookkeeping. Default
    /// [`DEFAULT_DENSITY`]. Range (0, ∞).
    pub density: f64,
    /// Wheel–soil interface friction angle δ (rad; TOML `interface_friction_deg`). Default φ
    /// (DESIGN.md §6.6). Range [0°, 90°). A design's wheel may override it.
    pub interface_friction: f64,
    /// Wheel–soil interface adhesion c_a (Pa). Default c (DESIGN.md §6.6). Range [0, ∞).
    pub interface_adhesion: f64,
    /// Unloading stiffness k_e. Default [`UnloadingStiffness::Derived`].
    pub unloading_stiffness: UnloadingStiffness,
    /// Vertical damping d_s of the elastic branch (Pa·s/m). Default [`DEFAULT_DAMPING`].
    /// Range [0, ∞).
    pub damping: f64,
    /// Shear damping β (s; TOML `shear_damping`): the shear stress is taken at the shear
    /// displacement β seconds ahead, j + β v_t (`contact::scm::shear::damped`). Default
    /// [`DEFAULT_SHEAR_DAMPING`]. Range [0, 1].
    pub shear_damping: f64,
    /// Plate (or effective contact) widths b (m) the Bekker moduli were calibrated for,
    /// [min, max]; the SCM warns outside it. Default [`DEFAULT_PLATE_WIDTH_RANGE`] (raised
    /// for k_c < 0). Range 0 < min < max, finite, with positive Bekker stiffness throughout.
    pub plate_width_range: [f64; 2],
    /// Gravity at which the moduli were measured (m/s²); see [`Soil::gravity_warning`].
    /// Default [`DEFAULT_MEASURED_GRAVITY`]. Range (0, ∞).
    pub measured_gravity: f64,
    /// Slip-sinkage coefficient n₁ (–) of the empirical option n = n₀ + n₁ s (Ding et al.
    /// 2011, J. Terramechanics 48(1) 27–45; DESIGN.md §6.9), n₀ = `n`. Default
    /// [`DEFAULT_SLIP_SINKAGE_N1`]. Range: finite with n + n₁ in (0, 3] (the exponent stays
    /// valid for s in [0, 1]).
    pub slip_sinkage_n1: f64,
    /// Excavation coefficient ε (–) of the `"excavation"` slip-sinkage option (DESIGN.md
    /// §6.9): at a node sheared to failure, the soil carried with the slipping surface in a
    /// step is a layer ε |Δj| thick (volume ε |Δj| h², |Δj| the shear-slip increment), i.e.
    /// the share of failed soil carried per unit shear slip. No direct source: the default
    /// [`DEFAULT_EXCAVATION_COEFFICIENT`] = 0.2 is calibrated on the single-wheel bed
    /// (lunar-nominal, r 0.25 m, b 0.15 m, 62.1 N at lunar gravity): sinkage at s = 0.7 is
    /// 2.3× that at s = 0.1, inside the 3–7× at 60 % slip against static that Ding et al.
    /// (2010) report for several wheels once the static case is taken at s = 0.1. Range [0, 1].
    pub excavation_coefficient: f64,
}

/// One problem with a soil: the TOML key it is about (`friction_angle_deg`, relative to the
/// soil table; `soil` for the `terrain.soil` value itself) and a message giving the value
/// and the valid range.
#[derive(Debug, Clone, PartialEq)]
pub struct SoilProblem {
    pub key: &'static str,
    pub message: String,
}

impl fmt::Display for SoilProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.key, self.message)
    }
}

impl SoilProblem {
    fn new(key: &'static str, message: impl Into<String>) -> Self {
        Self {
            key,
            message: message.into(),
        }
    }
}

impl Soil {
    /// Bekker stiffness k = k_c/b + k_phi (N/m^(n+2)) for a plate or patch of width b (m).
    pub fn bekker_k(&self, b: f64) -> f64 {
        self.k_c / b + self.k_phi
    }

    /// The width (m) below which the Bekker stiffness is not positive: |k_c|/k_phi for
    /// k_c < 0 (MSS-D: 3.5 mm, GRC-1: 68 mm), 0 for k_c ≥ 0, +∞ if k_c < 0 and k_phi ≤ 0.
    pub fn min_positive_width(&self) -> f64 {
        if self.k_c >= 0.0 {
            0.0
        } else if self.k_phi > 0.0 {
            -self.k_c / self.k_phi
        } else {
            f64::INFINITY
        }
    }

    /// A warning when the scene's gravity `g` (m/s²) differs from the gravity the moduli were
    /// measured at by more than 5 %: Bekker moduli from 1 g tests do not carry over to another
    /// gravity (the soil's self-weight share of its strength changes with g).
    pub fn gravity_warning(&self, g: f64) -> Option<String> {
        let rel = (g - self.measured_gravity).abs() / self.measured_gravity;
        (rel > 0.05).then(|| {
            format!(
                "soil '{}' was measured at g = {} m/s² but the scene has g = {} m/s² \
                 ({:.0} % apart, more than 5 %): its Bekker moduli may not hold at this \
                 gravity; treat sinkage and drawbar pull as uncertain",
                self.name,
                self.measured_gravity,
                g,
                rel * 100.0
            )
        })
    }

    /// A warning when the effective width `b` (m) lies outside the soil's calibrated
    /// `plate_width_range` (DESIGN.md §6.3).
    pub fn plate_width_warning(&self, b: f64) -> Option<String> {
        let [lo, hi] = self.plate_width_range;
        (b < lo || b > hi).then(|| {
            format!(
                "effective width {b:.4} m is outside the plate-width range [{lo}, {hi}] m \
                 soil '{}' was calibrated for",
                self.name
            )
        })
    }

    /// Check every parameter against its valid range; all problems at once.
    pub fn validate(&self) -> Result<(), Vec<SoilProblem>> {
        let mut p = Vec::new();
        let n = self.n;
        check(&mut p, n.is_finite() && n > 0.0 && n <= 3.0, "n", || {
            format!("n = {n} is outside the valid range (0, 3]")
        });
        check(&mut p, self.k_c.is_finite(), "k_c", || {
            format!("k_c = {} N/m^(n+1) must be a finite number", self.k_c)
        });
        check(&mut p, self.k_phi.is_finite(), "k_phi", || {
            format!("k_phi = {} N/m^(n+2) must be a finite number", self.k_phi)
        });
        check(&mut p, is_non_negative(self.cohesion), "cohesion", || {
            format!(
                "cohesion = {} Pa is outside the valid range [0, inf)",
                self.cohesion
            )
        });
        for (value, key) in [
            (self.friction_angle, "friction_angle_deg"),
            (self.repose_angle, "repose_angle_deg"),
            (self.interface_friction, "interface_friction_deg"),
        ] {
            let ok = value.is_finite() && (0.0..std::f64::consts::FRAC_PI_2).contains(&value);
            check(&mut p, ok, key, || {
                format!(
                    "{key} = {} is outside the valid range [0, 90) degrees",
                    rad_to_deg(value)
                )
            });
        }
        let k = self.shear_modulus_k;
        check(&mut p, is_positive(k), "shear_modulus_k", || {
            format!("shear_modulus_k = {k} m is outside the valid range (0, inf)")
        });
        check(&mut p, is_positive(self.density), "density", || {
            format!(
                "density = {} kg/m³ is outside the valid range (0, inf)",
                self.density
            )
        });
        let ca = self.interface_adhesion;
        check(&mut p, is_non_negative(ca), "interface_adhesion", || {
            format!("interface_adhesion = {ca} Pa is outside the valid range [0, inf)")
        });
        if let UnloadingStiffness::Value(ke) = self.unloading_stiffness {
            check(&mut p, is_positive(ke), "unloading_stiffness", || {
                format!(
                    "unloading_stiffness = {ke} Pa/m is outside the valid range (0, inf); \
                     use \"inf\" for the purely plastic law or \"derived\""
                )
            });
        }
        check(&mut p, is_non_negative(self.damping), "damping", || {
            format!(
                "damping = {} Pa·s/m is outside the valid range [0, inf)",
                self.damping
            )
        });
        check(
            &mut p,
            is_non_negative(self.shear_damping) && self.shear_damping <= 1.0,
            "shear_damping",
            || {
                format!(
                    "shear_damping = {} s is outside the valid range [0, 1]",
                    self.shear_damping
                )
            },
        );
        let [lo, hi] = self.plate_width_range;
        let range_ok = is_positive(lo) && hi.is_finite() && lo < hi;
        check(&mut p, range_ok, "plate_width_range", || {
            format!(
                "plate_width_range = [{lo}, {hi}] m must be two finite widths with 0 < min < max"
            )
        });
        if range_ok && self.k_c.is_finite() && self.k_phi.is_finite() {
            // k_c/b + k_phi is monotonic in b: positive at both ends is positive throughout
            let (k_lo, k_hi) = (self.bekker_k(lo), self.bekker_k(hi));
            if !(k_lo > 0.0 && k_hi > 0.0) {
                let b_min = self.min_positive_width();
                p.push(if self.k_c < 0.0 && b_min.is_finite() {
                    SoilProblem::new(
                        "plate_width_range",
                        format!(
                            "with k_c = {} < 0 the Bekker stiffness k_c/b + k_phi is positive \
                             only for b > |k_c|/k_phi = {b_min:.4} m, but plate_width_range \
                             starts at {lo} m; the valid range is min > {b_min:.4} m",
                            self.k_c
                        ),
                    )
                } else {
                    SoilProblem::new(
                        "k_phi",
                        format!(
                            "the Bekker stiffness k_c/b + k_phi must be positive over \
                             plate_width_range [{lo}, {hi}] m; with k_c = {} and k_phi = {} \
                             it is {k_lo} at b = {lo} m and {k_hi} at b = {hi} m",
                            self.k_c, self.k_phi
                        ),
                    )
                });
            }
        }
        let g = self.measured_gravity;
        check(&mut p, is_positive(g), "measured_gravity", || {
            format!("measured_gravity = {g} m/s² is outside the valid range (0, inf)")
        });
        let n1 = self.slip_sinkage_n1;
        let n1_ok = n1.is_finite() && (!n.is_finite() || (n + n1 > 0.0 && n + n1 <= 3.0));
        check(&mut p, n1_ok, "slip_sinkage_n1", || {
            format!(
                "slip_sinkage_n1 = {n1} makes the sinkage exponent n + n1 = {} at full slip; \
                 the valid range is n + n1 in (0, 3], i.e. n1 in ({}, {}]",
                n + n1,
                0.0 - n,
                3.0 - n
            )
        });
        let e = self.excavation_coefficient;
        let e_ok = e.is_finite() && (0.0..=1.0).contains(&e);
        check(&mut p, e_ok, "excavation_coefficient", || {
            format!("excavation_coefficient = {e} is outside the valid range [0, 1]")
        });
        if p.is_empty() { Ok(()) } else { Err(p) }
    }

    /// The inline form of this soil, every key written (for a resolved scene). Resolving it
    /// gives this soil back (angles round-trip to 1e-9 degree).
    pub fn to_spec(&self) -> SoilSpec {
        SoilSpec {
            base: None,
            name: Some(self.name.to_string()),
            n: Some(self.n),
            k_c: Some(self.k_c),
            k_phi: Some(self.k_phi),
            cohesion: Some(self.cohesion),
            friction_angle_deg: Some(rad_to_deg(self.friction_angle)),
            repose_angle_deg: Some(rad_to_deg(self.repose_angle)),
            shear_modulus_k: Some(self.shear_modulus_k),
            density: Some(self.density),
            interface_friction_deg: Some(rad_to_deg(self.interface_friction)),
            interface_adhesion: Some(self.interface_adhesion),
            unloading_stiffness: Some(self.unloading_stiffness),
            damping: Some(self.damping),
            shear_damping: Some(self.shear_damping),
            plate_width_range: Some(self.plate_width_range),
            measured_gravity: Some(self.measured_gravity),
            slip_sinkage_n1: Some(self.slip_sinkage_n1),
            excavation_coefficient: Some(self.excavation_coefficient),
        }
    }
}

impl From<&Soil> for SoilSpec {
    fn from(soil: &Soil) -> Self {
        soil.to_spec()
    }
}

/// Push a problem when `ok` is false (the message is built only then).
fn check(p: &mut Vec<SoilProblem>, ok: bool, key: &'static str, msg: impl FnOnce() -> String) {
    if !ok {
        p.push(SoilProblem::new(key, msg()));
    }
}

fn is_positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

fn is_non_negative(x: f64) -> bool {
    x.is_finite() && x >= 0.0
}

/// Degrees from radians, rounded to 1e-9 degree so that degrees → radians → degrees is the
/// identity on what a file holds (save → load → save writes the same text).
pub(crate) fn rad_to_deg(rad: f64) -> f64 {
    let deg = rad.to_degrees();
    if deg.is_finite() && deg.abs() < 1e6 {
        (deg * 1e9).round() / 1e9
    } else {
        deg
    }
}

/// An inline soil table in a scene file (`[terrain.soil]`): the stable soil keys of
/// DESIGN.md §9 plus `base`, `name` and `excavation_coefficient`. Every key is optional; see
/// [`SoilSpec::resolve`] and the field docs of [`Soil`] for units, defaults and ranges.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SoilSpec {
    /// A catalogue soil to start from; the other keys override it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<String>,
    /// Name used in reports.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub n: Option<f64>,
    /// N/m^(n+1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_c: Option<f64>,
    /// N/m^(n+2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_phi: Option<f64>,
    /// Pa.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cohesion: Option<f64>,
    /// Degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_angle_deg: Option<f64>,
    /// Degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub repose_angle_deg: Option<f64>,
    /// m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shear_modulus_k: Option<f64>,
    /// kg/m³.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
    /// Degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interface_friction_deg: Option<f64>,
    /// Pa.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interface_adhesion: Option<f64>,
    /// Pa/m, or `inf` / `"inf"`, or `"derived"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unloading_stiffness: Option<UnloadingStiffness>,
    /// Pa·s/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<f64>,
    /// s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shear_damping: Option<f64>,
    /// [m, m].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plate_width_range: Option<[f64; 2]>,
    /// m/s².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measured_gravity: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slip_sinkage_n1: Option<f64>,
    /// PROVISIONAL, see [`Soil::excavation_coefficient`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub excavation_coefficient: Option<f64>,
}

impl SoilSpec {
    /// Resolve into a validated [`Soil`]: start from `base` (or require the five Bekker /
    /// Mohr–Coulomb keys), apply every key given, default the rest, validate.
    pub fn resolve(&self) -> Result<Soil, Vec<SoilProblem>> {
        let mut soil = match &self.base {
            Some(base) => {
                let mut soil = catalogue::lookup(base)
                    .ok_or_else(|| vec![unknown_name_problem("base", base)])?;
                if self.overrides_any() {
                    soil.name = Cow::Owned(format!("{} (modified)", soil.name));
                }
                soil
            }
            None => self.without_base()?,
        };
        self.apply(&mut soil);
        if let Some(name) = &self.name {
            soil.name = Cow::Owned(name.clone());
        }
        soil.validate()?;
        Ok(soil)
    }

    /// Does the table set any soil parameter (anything but `base` and `name`)?
    fn overrides_any(&self) -> bool {
        let bare = SoilSpec {
            base: self.base.clone(),
            name: self.name.clone(),
            ..SoilSpec::default()
        };
        *self != bare
    }

    /// A soil from the required keys and the documented defaults.
    fn without_base(&self) -> Result<Soil, Vec<SoilProblem>> {
        let mut missing = Vec::new();
        let mut need = |v: Option<f64>, key: &'static str, what: &str| {
            if v.is_none() {
                missing.push(SoilProblem::new(
                    key,
                    format!(
                        "missing: an inline soil without `base` must give {key} ({what}); \
                         or name a catalogue soil in `base` ({})",
                        catalogue::names().join(", ")
                    ),
                ));
            }
            v.unwrap_or(f64::NAN)
        };
        let n = need(self.n, "n", "Bekker sinkage exponent, range (0, 3]");
        let k_c = need(self.k_c, "k_c", "N/m^(n+1), any finite value");
        let k_phi = need(self.k_phi, "k_phi", "N/m^(n+2), finite");
        let cohesion = need(self.cohesion, "cohesion", "Pa, range [0, inf)");
        let phi_deg = need(
            self.friction_angle_deg,
            "friction_angle_deg",
            "degrees, range [0, 90)",
        );
        if !missing.is_empty() {
            return Err(missing);
        }
        let phi = phi_deg.to_radians();
        let probe = Soil {
            name: Cow::Borrowed("inline"),
            n,
            k_c,
            k_phi,
            cohesion,
            friction_angle: phi,
            repose_angle: phi,
            shear_modulus_k: DEFAULT_SHEAR_MODULUS_K,
            density: DEFAULT_DENSITY,
            interface_friction: phi,
            interface_adhesion: cohesion,
            unloading_stiffness: UnloadingStiffness::Derived,
            damping: DEFAULT_DAMPING,
            shear_damping: DEFAULT_SHEAR_DAMPING,
            plate_width_range: DEFAULT_PLATE_WIDTH_RANGE,
            measured_gravity: DEFAULT_MEASURED_GRAVITY,
            slip_sinkage_n1: DEFAULT_SLIP_SINKAGE_N1,
            excavation_coefficient: DEFAULT_EXCAVATION_COEFFICIENT,
        };
        // keep the default range where the stiffness is positive (DESIGN.md §6.3: 1.5 |k_c|/k_phi)
        let b_floor = 1.5 * probe.min_positive_width();
        let lo = DEFAULT_PLATE_WIDTH_RANGE[0].max(b_floor);
        let hi = DEFAULT_PLATE_WIDTH_RANGE[1].max(2.0 * lo);
        Ok(Soil {
            plate_width_range: if lo.is_finite() {
                [lo, hi]
            } else {
                DEFAULT_PLATE_WIDTH_RANGE
            },
            ..probe
        })
    }

    /// Overwrite every field this table gives.
    fn apply(&self, soil: &mut Soil) {
        fn set(dst: &mut f64, v: Option<f64>) {
            if let Some(v) = v {
                *dst = v;
            }
        }
        fn set_deg(dst: &mut f64, v: Option<f64>) {
            if let Some(v) = v {
                *dst = v.to_radians();
            }
        }
        set(&mut soil.n, self.n);
        set(&mut soil.k_c, self.k_c);
        set(&mut soil.k_phi, self.k_phi);
        set(&mut soil.cohesion, self.cohesion);
        set_deg(&mut soil.friction_angle, self.friction_angle_deg);
        set_deg(&mut soil.repose_angle, self.repose_angle_deg);
        set(&mut soil.shear_modulus_k, self.shear_modulus_k);
        set(&mut soil.density, self.density);
        set_deg(&mut soil.interface_friction, self.interface_friction_deg);
        set(&mut soil.interface_adhesion, self.interface_adhesion);
        if let Some(u) = self.unloading_stiffness {
            soil.unloading_stiffness = u;
        }
        set(&mut soil.damping, self.damping);
        set(&mut soil.shear_damping, self.shear_damping);
        if let Some(r) = self.plate_width_range {
            soil.plate_width_range = r;
        }
        set(&mut soil.measured_gravity, self.measured_gravity);
        set(&mut soil.slip_sinkage_n1, self.slip_sinkage_n1);
        set(
            &mut soil.excavation_coefficient,
            self.excavation_coefficient,
        );
    }
}

fn unknown_name_problem(key: &'static str, name: &str) -> SoilProblem {
    SoilProblem::new(
        key,
        format!(
            "unknown soil '{name}'; the catalogue holds: {}",
            catalogue::names().join(", ")
        ),
    )
}

/// `terrain.soil`: a catalogue name or an inline table.
// parsed once per scene and matched often: boxing the table would buy nothing
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum SoilChoice {
    Named(String),
    Inline(SoilSpec),
}

impl SoilChoice {
    /// The validated soil. An unknown name lists the catalogue.
    pub fn resolve(&self) -> Result<Soil, Vec<SoilProblem>> {
        match self {
            SoilChoice::Named(name) => {
                let soil = catalogue::lookup(name)
                    .ok_or_else(|| vec![unknown_name_problem("soil", name)])?;
                soil.validate()?;
                Ok(soil)
            }
            SoilChoice::Inline(spec) => spec.resolve(),
        }
    }
}

impl Serialize for SoilChoice {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            SoilChoice::Named(name) => s.serialize_str(name),
            SoilChoice::Inline(spec) => spec.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for SoilChoice {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct ChoiceVisitor;
        impl<'de> Visitor<'de> for ChoiceVisitor {
            type Value = SoilChoice;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(
                    f,
                    "a catalogue soil name (one of {}) or an inline table of soil keys",
                    catalogue::names().join(", ")
                )
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<SoilChoice, E> {
                Ok(SoilChoice::Named(v.to_string()))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<SoilChoice, A::Error> {
                SoilSpec::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(SoilChoice::Inline)
            }
        }
        d.deserialize_any(ChoiceVisitor)
    }
}

impl Serialize for UnloadingStiffness {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            UnloadingStiffness::Derived => s.serialize_str("derived"),
            UnloadingStiffness::Infinite => s.serialize_str("inf"),
            UnloadingStiffness::Value(v) => s.serialize_f64(*v),
        }
    }
}

impl<'de> Deserialize<'de> for UnloadingStiffness {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct KeVisitor;
        impl Visitor<'_> for KeVisitor {
            type Value = UnloadingStiffness;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a stiffness in Pa/m, inf (or \"inf\") or \"derived\"")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Self::Value, E> {
                Ok(if v == f64::INFINITY {
                    UnloadingStiffness::Infinite
                } else {
                    UnloadingStiffness::Value(v)
                })
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
                Ok(UnloadingStiffness::Value(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Self::Value, E> {
                Ok(UnloadingStiffness::Value(v as f64))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
                match v.to_ascii_lowercase().as_str() {
                    "inf" | "infinite" | "infinity" => Ok(UnloadingStiffness::Infinite),
                    "derived" => Ok(UnloadingStiffness::Derived),
                    _ => Err(E::invalid_value(de::Unexpected::Str(v), &self)),
                }
            }
        }
        d.deserialize_any(KeVisitor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lunar() -> Soil {
        catalogue::lookup("lunar-nominal").expect("catalogue soil")
    }

    #[test]
    fn bekker_stiffness_adds_the_width_term() {
        let s = lunar();
        let k = s.bekker_k(0.1);
        assert!((k - (1.4e3 / 0.1 + 820e3)).abs() < 1e-6, "k = {k}");
        assert_eq!(s.min_positive_width(), 0.0);
    }

    #[test]
    fn negative_k_c_has_a_minimum_positive_width() {
        let s = catalogue::lookup("grc-1").expect("catalogue soil");
        let b = s.min_positive_width();
        assert!((b - 2.02e5 / 2.99e6).abs() < 1e-12, "b = {b}");
        assert!(s.bekker_k(0.99 * b) < 0.0 && s.bekker_k(1.01 * b) > 0.0);
    }

    #[test]
    fn gravity_warning_fires_only_beyond_five_percent() {
        let s = lunar(); // measured at lunar gravity
        assert!(s.gravity_warning(1.62).is_none());
        assert!(s.gravity_warning(1.62 * 1.049).is_none());
        let w = s.gravity_warning(9.81).expect("warning at 9.81");
        assert!(w.contains("lunar-nominal") && w.contains("9.81"), "{w}");
    }

    #[test]
    fn degrees_round_trip_through_radians_exactly() {
        for deg in [0.0, 21.0, 28.0, 32.0, 35.0, 89.999, 12.345678912] {
            let back = rad_to_deg(f64::to_radians(deg));
            assert_eq!(back, deg, "deg {deg} came back as {back}");
        }
    }

    #[test]
    fn plate_range_below_the_minimum_width_is_a_problem_naming_the_key() {
        let mut s = catalogue::lookup("grc-1").expect("catalogue soil");
        s.plate_width_range = [0.05, 0.3];
        let p = s.validate().expect_err("range below |k_c|/k_phi");
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].key, "plate_width_range");
        assert!(p[0].message.contains("0.0676"), "{}", p[0].message);
    }

    #[test]
    fn inline_soil_with_negative_k_c_gets_a_default_range_above_its_minimum_width() {
        let spec = SoilSpec {
            n: Some(1.27),
            k_c: Some(-2.02e5),
            k_phi: Some(2.99e6),
            cohesion: Some(1587.0),
            friction_angle_deg: Some(21.0),
            ..SoilSpec::default()
        };
        let s = spec.resolve().expect("valid");
        let b_min = s.min_positive_width();
        assert!(s.plate_width_range[0] >= 1.5 * b_min - 1e-15, "{s:?}");
        assert!(s.plate_width_range[1] > s.plate_width_range[0]);
    }
}
