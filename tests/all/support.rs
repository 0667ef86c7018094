//! Shared test helpers: tolerances in one place, temporary design folders.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// Assert |measured − reference| ≤ tol·|reference| and print all three on failure.
#[track_caller]
pub fn assert_rel(what: &str, measured: f64, reference: f64, tol: f64) {
    let err = (measured - reference).abs() / reference.abs().max(1e-300);
    assert!(
        err <= tol && measured.is_finite(),
        "{what}: measured {measured:.6e}, reference {reference:.6e}, relative error {err:.3e} > tolerance {tol:.1e}"
    );
    eprintln!(
        "{what}: measured {measured:.6e}, reference {reference:.6e}, relative error {err:.3e} (tolerance {tol:.1e})"
    );
}

/// Assert |measured − reference| ≤ tol and print all three on failure.
#[track_caller]
pub fn assert_abs(what: &str, measured: f64, reference: f64, tol: f64) {
    let err = (measured - reference).abs();
    assert!(
        err <= tol && measured.is_finite(),
        "{what}: measured {measured:.6e}, reference {reference:.6e}, error {err:.3e} > tolerance {tol:.1e}"
    );
    eprintln!(
        "{what}: measured {measured:.6e}, reference {reference:.6e}, error {err:.3e} (tolerance {tol:.1e})"
    );
}

/// A fresh temporary folder for one test.
pub fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("regolith-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Write a design (URDF + TOML) into a temporary folder and return the TOML path.
pub fn write_design(name: &str, urdf: &str, toml: &str) -> PathBuf {
    let d = temp_dir(name);
    std::fs::write(d.join("robot.urdf"), urdf).unwrap();
    let toml_path = d.join("robot.toml");
    std::fs::write(&toml_path, toml).unwrap();
    toml_path
}

/// A TOML value written inline (`{ count = 16, … }`, `[ … ]`, a number), for `with_key`.
#[allow(dead_code)]
pub fn toml_value(text: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {text}")).unwrap()["v"].clone()
}

#[allow(dead_code)]
pub fn repo_path(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// The value of the contact counter `name` (an `Outcome`'s `contact_counters`); panics
/// naming it when there is none.
#[track_caller]
pub fn counter(counters: &[(String, f64)], name: &str) -> f64 {
    counters
        .iter()
        .find(|(n, _)| n == name)
        .map(|(_, v)| *v)
        .unwrap_or_else(|| panic!("no counter {name} in {counters:?}"))
}
