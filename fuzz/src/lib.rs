//! What the fuzz targets share: loading a design from two texts, as the proptest fuzzers
//! in `tests/all/bad_input.rs` do. Errors are fine; a panic is a finding.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use regolith::design::Design;
use regolith::model::Model;

/// One folder per fuzzing process for the design files (Design::load reads paths).
fn dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = std::env::temp_dir().join(format!("regolith-fuzz-{}", std::process::id()));
        std::fs::create_dir_all(&d).expect("a temporary folder for the fuzzed design");
        d
    })
}

/// Load (and, when it loads, compile) a design from its URDF and TOML texts, the URDF
/// written as `urdf_name` (the name the TOML gives it).
pub fn load_design(urdf_name: &str, urdf: &str, toml: &str) {
    let dir = dir();
    std::fs::write(dir.join(urdf_name), urdf).expect("the fuzzed URDF is written");
    std::fs::write(dir.join("design.toml"), toml).expect("the fuzzed TOML is written");
    if let Ok(d) = Design::load(&dir.join("design.toml")) {
        let _ = Model::compile(&d);
    }
}

/// A shipped file of the repository, as a base to fuzz around.
pub fn shipped(rel: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel);
    std::fs::read_to_string(&path).expect("a shipped file of the repository")
}
