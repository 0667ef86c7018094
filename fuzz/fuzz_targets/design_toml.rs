//! Any bytes as a design TOML, next to the shipped single-wheel URDF under its own name (so
//! the shipped `designs/single-wheel/single-wheel.toml` is a valid seed).
#![no_main]

use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    static URDF: OnceLock<String> = OnceLock::new();
    let urdf =
        URDF.get_or_init(|| regolith_fuzz::shipped("designs/single-wheel/single-wheel.urdf"));
    regolith_fuzz::load_design("single-wheel.urdf", urdf, &String::from_utf8_lossy(data));
});
