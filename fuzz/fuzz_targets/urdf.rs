//! Any bytes as a URDF: the parser alone, then the whole design loader behind a minimal TOML.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use regolith::source::SourceFile;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data).into_owned();
    let src = SourceFile::from_text(Path::new("fuzz.urdf"), text.clone());
    let _ = regolith::design::urdf::parse(&src);
    regolith_fuzz::load_design(
        "fuzz.urdf",
        &text,
        "[design]\nname = \"fuzz\"\nurdf = \"fuzz.urdf\"\n",
    );
});
