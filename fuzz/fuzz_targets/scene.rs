//! Any bytes as a scene TOML.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use regolith::scene::Scene;

fuzz_target!(|data: &[u8]| {
    let _ = Scene::from_text(Path::new("fuzz.toml"), &String::from_utf8_lossy(data));
});
