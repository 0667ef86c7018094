//! The built-in soil catalogue (`terrain.soil = "<name>"`), SI units inside.
//!
//! Every number names its source; numbers marked ASSUMED have none we could verify and say
//! why the value was chosen. Angles are written in degrees and converted at compile time.
//!
//! Conventions shared by all entries, because no source measures them per soil:
//! - `interface_friction = φ`, `interface_adhesion = c`: the DESIGN.md §6.6 defaults (no
//!   wheel–soil interface tests in the sources); a design's wheel may override them.
//! - `unloading_stiffness = Derived` (DESIGN.md §6.5); `"inf"` gives the seed's plastic law.
//! - `damping = 2e4 Pa·s/m`: ASSUMED, the Chrono SCM single-wheel benchmark's `damping_R`;
//!   numerical damping of the elastic branch, not a soil measurement.
//! - `shear_damping = 0.01 s`: ASSUMED, see [`crate::terrain::soil::DEFAULT_SHEAR_DAMPING`].
//! - `excavation_coefficient = 0.2`: calibrated on the single-wheel bed (see
//!   [`crate::terrain::Soil::excavation_coefficient`]), the same for every soil.
//! - `slip_sinkage_n1`: ASSUMED. Ding et al. (2011, J. Terramechanics 48(1) 27–45) fit
//!   n = n₀ + n₁ s per wheel and soil, but we could not read their table, and their n₀ belongs
//!   to their own (Reece-type) pressure law, so their n₁ would not transfer to these Bekker
//!   sets anyway. We anchor n₁ to the measured effect instead: Ding et al. (2010, J. Cent.
//!   South Univ. Technol. 17, 129–135) report that at slip 0.6 the sinkage is 3–7 times the
//!   static sinkage. n₁ is chosen so that a plate of the reference width b_ref at the
//!   reference pressure p_ref = 10 kPa (a light rover wheel) sinks R = 3 times deeper at
//!   s = 0.6 than at s = 0 (the lower end, for smooth wheels; grousers dig by geometry here):
//!   z = (p/k)^(1/n), so 1/(n₀ + 0.6 n₁) = 1/n₀ + ln R / ln(p_ref/k(b_ref)). The unit test
//!   `catalogue_n1_reproduces_the_slip_sinkage_ratio` checks each entry against this.

use std::borrow::Cow;

use super::soil::{
    DEFAULT_DAMPING as DAMPING, DEFAULT_EXCAVATION_COEFFICIENT as EXCAVATION,
    DEFAULT_SHEAR_DAMPING as SHEAR_DAMPING, Soil, UnloadingStiffness,
};

/// Reference pressure (Pa) and sinkage ratio at s = 0.6 behind the catalogue's `slip_sinkage_n1`
/// (see the module doc).
pub const N1_REFERENCE_PRESSURE: f64 = 1.0e4;
pub const N1_REFERENCE_RATIO: f64 = 3.0;
pub const N1_REFERENCE_SLIP: f64 = 0.6;

const fn deg(d: f64) -> f64 {
    d.to_radians()
}

static CATALOGUE: [Soil; 4] = [
    // MSS-D, DLR Mars soil simulant of the ExoMars Phase B1 drawbar-pull campaign.
    // Source: the seed slides (shared/seeds/, "MBS Simulations and Performance Testing of
    // Planetary Rover Locomotion", DLR, ICRA 2010 Planetary Rover Workshop), slide "MSS-D".
    Soil {
        name: Cow::Borrowed("mss-d"),
        n: 1.8,                    // seed
        k_c: -6.675e5,             // N/m^(n+1), seed
        k_phi: 1.920e8,            // N/m^(n+2), seed
        cohesion: 13.4,            // Pa, seed
        friction_angle: deg(32.0), // seed: φ = ψ = 32°
        repose_angle: deg(32.0),   // seed: φ = ψ = 32°
        // ASSUMED: the seed gives no K. 0.015 m, the middle of the 0.01–0.025 m quoted for
        // sands (Wong, Theory of Ground Vehicles: ~1 cm firm sand; Iagnemma et al. 2004,
        // IEEE T-RO 20(5): 2.5 cm dry sand), for a fine, nearly cohesionless Mars sand.
        shear_modulus_k: 0.015,
        // ASSUMED: loose dry sand / Mars simulant bulk density; the seed gives none.
        density: 1500.0,
        interface_friction: deg(32.0), // = φ (DESIGN.md §6.6)
        interface_adhesion: 13.4,      // = c (DESIGN.md §6.6)
        unloading_stiffness: UnloadingStiffness::Derived,
        damping: DAMPING,
        shear_damping: SHEAR_DAMPING,
        // ASSUMED: the seed gives no plate sizes. 2–30 cm covers bevameter plates and the
        // ExoMars breadboard wheel width; the lower end is above 1.5 |k_c|/k_phi = 5.2 mm.
        plate_width_range: [0.02, 0.30],
        measured_gravity: 9.81, // Earth laboratory (ExoMars B1 test campaign)
        slip_sinkage_n1: 0.76,  // ASSUMED, module doc (b_ref = 0.10 m)
        excavation_coefficient: EXCAVATION,
    },
    // Bekker's nominal lunar soil (the estimate of the lunar surface soil used for Lunar
    // Roving Vehicle mobility studies): Bekker, Introduction to Terrain-Vehicle Systems
    // (1969); tabulated by Wong, Theory of Ground Vehicles. Values as commonly quoted:
    // n = 1, k_c = 1.4 kN/m², k_phi = 820 kN/m³, c = 0.17 kPa, φ = 35°, K = 1.78 cm.
    Soil {
        name: Cow::Borrowed("lunar-nominal"),
        n: 1.0,
        k_c: 1.4e3,   // N/m^(n+1) = N/m²
        k_phi: 820e3, // N/m^(n+2) = N/m³
        cohesion: 170.0,
        friction_angle: deg(35.0),
        // ASSUMED ψ = φ (the SCM seed's convention for a loose granular soil).
        repose_angle: deg(35.0),
        shear_modulus_k: 0.0178,
        // Lunar Sourcebook (Carrier, Olhoeft & Mendell 1991): 1.50 ± 0.05 g/cm³, top 15 cm.
        density: 1500.0,
        interface_friction: deg(35.0), // = φ (DESIGN.md §6.6)
        interface_adhesion: 170.0,     // = c (DESIGN.md §6.6)
        unloading_stiffness: UnloadingStiffness::Derived,
        damping: DAMPING,
        shear_damping: SHEAR_DAMPING,
        // ASSUMED: a set meant for vehicle wheels and tracks; 5–50 cm.
        plate_width_range: [0.05, 0.50],
        // The set describes the lunar surface (inferred from lunar observations, not a 1 g
        // bevameter), so it stands for lunar gravity: running it at 9.81 warns.
        measured_gravity: 1.62,
        slip_sinkage_n1: 0.55, // ASSUMED, module doc (b_ref = 0.10 m)
        excavation_coefficient: EXCAVATION,
    },
    // Dry sand, Land Locomotion Laboratory (LLL), as tabulated by Wong, Theory of Ground
    // Vehicles (table of terrain values, "Dry sand (LLL)", moisture 0 %): n 1.1,
    // k_c 0.99 kN/m^(n+1), k_phi 1528.43 kN/m^(n+2), c 1.04 kPa, φ 28°.
    Soil {
        name: Cow::Borrowed("dry-sand"),
        n: 1.1,
        k_c: 0.99e3,
        k_phi: 1528.43e3,
        cohesion: 1.04e3,
        friction_angle: deg(28.0),
        // ASSUMED ψ = φ (seed convention for loose granular soil).
        repose_angle: deg(28.0),
        // K = 0.025 m: the literature gives 0.010–0.025 m; we take 0.025 because the
        // published sets that pair K with these LLL moduli use it (Iagnemma et al. 2004,
        // IEEE T-RO 20(5), dry sand: k_c 0.9 kN/m^(n+1), k_phi 1523.4 kN/m^(n+2), n 1.1,
        // K 2.5 cm), while Wong's ~1 cm belongs to firm (compacted) sand.
        shear_modulus_k: 0.025,
        // ASSUMED: typical loose dry quartz sand, 1500–1700 kg/m³; Wong's table gives none.
        density: 1600.0,
        interface_friction: deg(28.0), // = φ (DESIGN.md §6.6)
        interface_adhesion: 1.04e3,    // = c (DESIGN.md §6.6)
        unloading_stiffness: UnloadingStiffness::Derived,
        damping: DAMPING,
        shear_damping: SHEAR_DAMPING,
        // ASSUMED: LLL bevameter plates, 5–30 cm.
        plate_width_range: [0.05, 0.30],
        measured_gravity: 9.81, // Earth laboratory
        slip_sinkage_n1: 0.58,  // ASSUMED, module doc (b_ref = 0.10 m)
        excavation_coefficient: EXCAVATION,
    },
    // GRC-1, NASA Glenn lunar terramechanics simulant (Oravec, Zeng & Asnani 2010,
    // J. Terramechanics 47, 361–377), with an SCM-calibrated parameter set: n 1.27,
    // k_c −2.02e5, k_phi 2.99e6, c 1587 Pa, φ 21°, K 0.0184 m, as given in the project brief
    // (an SCM calibration for wide wheels; we could not trace the set to its paper — the
    // closest published work is the Chrono SCM calibration against a DEM bevameter of
    // Zhang, Dai, Hu & Negrut 2024, arXiv:2407.18903 — so verify before quoting it).
    // φ = 21° is a model-effective value of that calibration, not a direct-shear result.
    Soil {
        name: Cow::Borrowed("grc-1"),
        n: 1.27,
        k_c: -2.02e5,
        k_phi: 2.99e6,
        cohesion: 1587.0,
        friction_angle: deg(21.0),
        // ASSUMED: ψ is a free-surface property of the loose silica sand, not of the fitted
        // shear law; silica sands repose at 30–35°, take 30°.
        repose_angle: deg(30.0),
        shear_modulus_k: 0.0184,
        // Oravec et al. 2010 (via the planetary simulant database): minimum density
        // 1.60 g/cm³, maximum 1.89 g/cm³; we take the loose state (ASSUMED preparation).
        density: 1600.0,
        interface_friction: deg(21.0), // = φ (DESIGN.md §6.6)
        interface_adhesion: 1587.0,    // = c (DESIGN.md §6.6)
        unloading_stiffness: UnloadingStiffness::Derived,
        damping: DAMPING,
        shear_damping: SHEAR_DAMPING,
        // Calibrated for wide wheels: the stiffness is negative below |k_c|/k_phi = 67.6 mm
        // and DESIGN.md §6.3 keeps b ≥ 1.5 |k_c|/k_phi = 101 mm. ASSUMED 0.15–0.40 m, around
        // VIPER-class wheel widths (about 0.3 m).
        plate_width_range: [0.15, 0.40],
        measured_gravity: 9.81, // Earth (SLOPE laboratory soil, 1 g calibration)
        slip_sinkage_n1: 0.74,  // ASSUMED, module doc (b_ref = 0.25 m)
        excavation_coefficient: EXCAVATION,
    },
];

/// Reference widths (m) behind each entry's `slip_sinkage_n1`, in catalogue order.
pub const N1_REFERENCE_WIDTHS: [f64; 4] = [0.10, 0.10, 0.10, 0.25];

static NAMES: [&str; 4] = ["mss-d", "lunar-nominal", "dry-sand", "grc-1"];

/// Every catalogue soil, in a fixed order.
pub fn catalogue() -> &'static [Soil] {
    &CATALOGUE
}

/// The catalogue names, in catalogue order.
pub fn names() -> &'static [&'static str] {
    &NAMES
}

/// The catalogue soil of this name (ASCII case-insensitive), if any.
pub fn lookup(name: &str) -> Option<Soil> {
    CATALOGUE
        .iter()
        .find(|s| s.name.eq_ignore_ascii_case(name.trim()))
        .cloned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_match_the_catalogue_in_order() {
        let from_soils: Vec<&str> = catalogue().iter().map(|s| s.name.as_ref()).collect();
        assert_eq!(from_soils, names());
    }

    #[test]
    fn lookup_ignores_case_and_rejects_unknown_names() {
        assert_eq!(lookup("MSS-D").map(|s| s.n), Some(1.8));
        assert!(lookup("regolith-x").is_none());
    }

    #[test]
    fn catalogue_n1_reproduces_the_slip_sinkage_ratio() {
        for (soil, b) in catalogue().iter().zip(N1_REFERENCE_WIDTHS) {
            let p_over_k = N1_REFERENCE_PRESSURE / soil.bekker_k(b);
            let z0 = p_over_k.powf(1.0 / soil.n);
            let z1 = p_over_k.powf(1.0 / (soil.n + N1_REFERENCE_SLIP * soil.slip_sinkage_n1));
            let ratio = z1 / z0;
            let tol = 0.05;
            assert!(
                (ratio - N1_REFERENCE_RATIO).abs() < tol,
                "{}: sinkage ratio at s = {} measured {ratio:.3}, reference {}, tolerance {tol}",
                soil.name,
                N1_REFERENCE_SLIP,
                N1_REFERENCE_RATIO
            );
        }
    }
}
