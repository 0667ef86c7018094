//! Bad input (issue 12): malformed scene files and out-of-range values are reported with
//! file, line, key and the valid range; and fuzzing — random byte and structure mutations of
//! the shipped URDF, design-TOML and scene files — never makes a parser (or the model
//! compiler behind it) panic. Errors are fine; panics and hangs are not.

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use regolith::InputError;
use regolith::design::Design;
use regolith::model::Model;
use regolith::scene::sim::SimOptions;
use regolith::scene::{Scene, Simulation};

use crate::support::{repo_path, temp_dir};

// ---------------------------------------------------------------------------------------------
// Hand-written malformed scenes (and out-of-range design values)
// ---------------------------------------------------------------------------------------------

/// A valid soft-soil carriage scene; each case breaks one thing in it.
const SCENE: &str = r#"name = "bad-input"
gravity = 9.81
duration = 4.0
window = [2.0, 4.0]

[terrain]
slope_deg = 0.0

[terrain.soil]
base = "mss-d"
n = 1.8
friction_angle_deg = 32.0

[rig]
kind = "carriage"
slip = 0.2
load = 100.0
speed = 0.1

[fidelity]
preset = "normal"
dt = 5e-4
grid_spacing = 0.01
"#;

fn patch(text: &str, from: &str, to: &str) -> String {
    assert_eq!(text.matches(from).count(), 1, "patch target {from:?}");
    text.replacen(from, to, 1)
}

fn line_of(text: &str, marker: &str) -> usize {
    assert_eq!(text.matches(marker).count(), 1, "line marker {marker:?}");
    text[..text.find(marker).unwrap()].matches('\n').count() + 1
}

/// Parse the broken scene and find the error at the marker's line whose key contains `what`
/// and whose message contains every piece of `message`.
fn scene_error(case: &str, text: &str, marker: &str, what: &str, message: &[&str]) -> InputError {
    let path = PathBuf::from(format!("bad-input-{case}.toml"));
    let line = line_of(text, marker);
    let err = match Scene::from_text(&path, text) {
        Ok(_) => panic!("{case}: the broken scene was accepted"),
        Err(e) => e,
    };
    let errors = err.input_errors();
    let found = errors.iter().find(|e| {
        e.path == path
            && e.line == Some(line)
            && e.what.as_deref().is_some_and(|w| w.contains(what))
            && message.iter().all(|m| e.message.contains(m))
    });
    match found {
        Some(e) => {
            eprintln!("{case}: {e}");
            (*e).clone()
        }
        None => panic!(
            "{case}: expected an error at {}:{line} about {what:?} saying {message:?}; got\n{}",
            path.display(),
            errors
                .iter()
                .map(|e| format!("  {e} (what {:?}, line {:?})", e.what, e.line))
                .collect::<Vec<_>>()
                .join("\n")
        ),
    }
}

#[test]
fn the_base_scene_of_these_cases_parses() {
    Scene::from_text(Path::new("bad-input-base.toml"), SCENE).expect("the base scene is valid");
}

#[test]
fn a_zero_time_step_is_rejected_with_its_valid_range() {
    let t = patch(SCENE, "dt = 5e-4", "dt = 0.0");
    scene_error(
        "dt-zero",
        &t,
        "dt = 0.0",
        "fidelity.dt",
        &["valid [1e-6, 0.1] s"],
    );
}

#[test]
fn a_negative_time_step_is_rejected_with_its_valid_range() {
    let t = patch(SCENE, "dt = 5e-4", "dt = -1e-3");
    scene_error(
        "dt-negative",
        &t,
        "dt = -1e-3",
        "fidelity.dt",
        &["-0.001 s is out of range", "valid [1e-6, 0.1] s"],
    );
}

#[test]
fn bulldozing_without_the_soil_flow_is_rejected_at_its_key() {
    let t = format!("{SCENE}\n[scm]\nsoil_flow = false\nbulldozing = true\n");
    scene_error(
        "bulldozing-no-flow",
        &t,
        "bulldozing = true",
        "scm.bulldozing",
        &["needs scm.soil_flow = true"],
    );
}

#[test]
fn a_negative_flow_interval_is_rejected_with_its_valid_range() {
    let t = format!("{SCENE}\n[scm]\nflow_interval = -0.01\n");
    scene_error(
        "flow-interval-negative",
        &t,
        "flow_interval = -0.01",
        "scm.flow_interval",
        &["-0.01 is out of range", "valid [0, 0.1] s"],
    );
}

#[test]
fn a_grid_finer_than_half_a_millimetre_is_rejected_with_its_valid_range() {
    let t = patch(SCENE, "grid_spacing = 0.01", "grid_spacing = 1e-7");
    scene_error(
        "grid-fine",
        &t,
        "grid_spacing = 1e-7",
        "fidelity.grid_spacing",
        &["valid [5e-4, 1] m"],
    );
}

#[test]
fn an_unknown_soil_name_lists_the_catalogue() {
    let t = patch(
        SCENE,
        "[terrain.soil]\nbase = \"mss-d\"\nn = 1.8\nfriction_angle_deg = 32.0\n",
        "soil = \"mars-dust\"\n",
    );
    scene_error(
        "soil-name",
        &t,
        "soil = \"mars-dust\"",
        "terrain.soil",
        &[
            "unknown soil 'mars-dust'",
            "mss-d, lunar-nominal, dry-sand, grc-1",
        ],
    );
}

#[test]
fn an_unknown_base_soil_lists_the_catalogue() {
    let t = patch(SCENE, "base = \"mss-d\"", "base = \"regolith-x\"");
    scene_error(
        "soil-base",
        &t,
        "base = \"regolith-x\"",
        "terrain.soil",
        &["unknown soil 'regolith-x'", "grc-1"],
    );
}

#[test]
fn a_friction_angle_of_90_degrees_is_rejected_with_its_valid_range() {
    let t = patch(
        SCENE,
        "friction_angle_deg = 32.0",
        "friction_angle_deg = 90.0",
    );
    scene_error(
        "phi-90",
        &t,
        "friction_angle_deg = 90.0",
        "terrain.soil.friction_angle_deg",
        &["[0, 90) degrees"],
    );
}

#[test]
fn a_friction_angle_above_90_degrees_is_rejected_with_its_valid_range() {
    let t = patch(
        SCENE,
        "friction_angle_deg = 32.0",
        "friction_angle_deg = 120.0",
    );
    scene_error(
        "phi-120",
        &t,
        "friction_angle_deg = 120.0",
        "terrain.soil.friction_angle_deg",
        &["[0, 90) degrees"],
    );
}

#[test]
fn a_zero_sinkage_exponent_is_rejected_with_its_valid_range() {
    let t = patch(SCENE, "n = 1.8", "n = 0.0");
    scene_error(
        "n-zero",
        &t,
        "n = 0.0",
        "terrain.soil.n",
        &["n = 0 is outside the valid range (0, 3]"],
    );
}

#[test]
fn a_negative_sinkage_exponent_is_rejected_with_its_valid_range() {
    let t = patch(SCENE, "n = 1.8", "n = -1.0");
    scene_error("n-negative", &t, "n = -1.0", "terrain.soil.n", &["(0, 3]"]);
}

#[test]
fn a_slope_beyond_80_degrees_is_rejected_with_its_valid_range() {
    let t = patch(SCENE, "slope_deg = 0.0", "slope_deg = 95.0");
    scene_error(
        "slope",
        &t,
        "slope_deg = 95.0",
        "terrain.slope_deg",
        &["valid [-80, 80]"],
    );
}

#[test]
fn a_slip_beyond_one_is_rejected_with_its_valid_range() {
    let t = patch(SCENE, "slip = 0.2", "slip = 1.5");
    scene_error("slip", &t, "slip = 1.5", "rig.slip", &["valid [-1, 1]"]);
}

#[test]
fn a_negative_gravity_is_rejected_with_its_valid_range() {
    let t = patch(SCENE, "gravity = 9.81", "gravity = -9.81");
    scene_error(
        "gravity",
        &t,
        "gravity = -9.81",
        "gravity",
        &["valid [0, 100]"],
    );
}

#[test]
fn a_negative_dead_load_is_rejected_with_its_valid_range() {
    let t = patch(SCENE, "load = 100.0", "load = -5.0");
    scene_error("load", &t, "load = -5.0", "rig.load", &["valid [0, 1e6]"]);
}

#[test]
fn an_unknown_rig_lists_the_rigs() {
    let t = patch(SCENE, "kind = \"carriage\"", "kind = \"hover\"");
    scene_error(
        "rig",
        &t,
        "kind = \"hover\"",
        "rig.kind",
        &["unknown rig \"hover\"", "drive, park, carriage"],
    );
}

#[test]
fn an_unknown_preset_lists_the_presets() {
    let t = patch(SCENE, "preset = \"normal\"", "preset = \"ultra\"");
    scene_error(
        "preset",
        &t,
        "preset = \"ultra\"",
        "fidelity.preset",
        &["coarse, normal or fine"],
    );
}

#[test]
fn an_inverted_window_is_rejected() {
    let t = patch(SCENE, "window = [2.0, 4.0]", "window = [4.0, 2.0]");
    scene_error(
        "window",
        &t,
        "window = [4.0, 2.0]",
        "window",
        &["0 ≤ t0 < t1"],
    );
}

#[test]
fn a_misspelt_scene_key_is_named_with_its_line_and_the_expected_keys() {
    let t = patch(SCENE, "speed = 0.1", "sped = 0.1");
    scene_error(
        "typo",
        &t,
        "sped = 0.1",
        "rig.sped",
        &["unknown field `sped`", "speed"],
    );
}

#[test]
fn a_word_where_a_scene_number_belongs_is_named_with_its_line() {
    let t = patch(SCENE, "gravity = 9.81", "gravity = \"high\"");
    scene_error(
        "type",
        &t,
        "gravity = \"high\"",
        "gravity",
        &["invalid type"],
    );
}

#[test]
fn broken_scene_syntax_is_reported_where_the_parser_stopped() {
    let t = patch(SCENE, "[rig]", "[rig");
    scene_error("syntax", &t, "[rig", "rig", &[]);
}

/// Design values out of physical range name the key and the valid range.
fn design_error(key: &str, value: f64, message: &[&str]) {
    let d = Design::load(&repo_path("designs/single-wheel/single-wheel.toml")).unwrap();
    let err = match d.with_key(key, toml::Value::Float(value)) {
        Ok(_) => panic!("{key} = {value} was accepted"),
        Err(e) => e.to_string(),
    };
    eprintln!("{key} = {value}: {err}");
    for m in message {
        assert!(err.contains(m), "{key} = {value}: {err:?} should say {m:?}");
    }
}

#[test]
fn a_negative_wheel_radius_is_rejected_with_its_valid_range() {
    design_error(
        "wheel.radius",
        -0.1,
        &["wheel.radius", "out of range: valid"],
    );
}

#[test]
fn a_zero_wheel_width_is_rejected_with_its_valid_range() {
    design_error("wheel.width", 0.0, &["wheel.width", "out of range: valid"]);
}

// ---------------------------------------------------------------------------------------------
// Fuzzing: mutations of the shipped files
// ---------------------------------------------------------------------------------------------

/// One structural edit of a text.
#[derive(Debug, Clone)]
enum Mutation {
    /// Replace the byte at (fraction of the length) by this byte.
    Byte(f64, u8),
    /// Delete this many bytes from there.
    Delete(f64, usize),
    /// Insert these bytes there.
    Insert(f64, Vec<u8>),
    /// Drop the line at this fraction of the lines.
    DropLine(f64),
    /// Duplicate it.
    DupLine(f64),
    /// Swap two lines.
    SwapLines(f64, f64),
    /// Replace the k-th number (fraction of the count) with an extreme value.
    Number(f64, &'static str),
    /// Cut the text here.
    Truncate(f64),
}

const EXTREMES: [&str; 16] = [
    "0",
    "-0",
    "-1",
    "1e308",
    "-1e308",
    "1e-308",
    "nan",
    "inf",
    "-inf",
    "NaN",
    "1e999",
    "99999999999999999999",
    "-0.0",
    "\"x\"",
    "true",
    "[]",
];

/// Structural tokens of XML and TOML, inserted whole.
const TOKENS: [&[u8]; 15] = [
    b"<",
    b">",
    b"\"",
    b"=",
    b"[",
    b"]",
    b"{",
    b"}",
    b"/>",
    b"\n",
    b"<link name=\"x\"/>",
    b"<joint",
    b"[[variable]]\n",
    b"[wheel]\n",
    b"#",
];

fn mutation() -> impl Strategy<Value = Mutation> {
    let f = 0.0..1.0f64;
    prop_oneof![
        (f.clone(), any::<u8>()).prop_map(|(a, b)| Mutation::Byte(a, b)),
        (f.clone(), 1usize..40).prop_map(|(a, n)| Mutation::Delete(a, n)),
        (f.clone(), proptest::collection::vec(any::<u8>(), 1..12))
            .prop_map(|(a, b)| Mutation::Insert(a, b)),
        (f.clone(), proptest::sample::select(&TOKENS[..]))
            .prop_map(|(a, b)| Mutation::Insert(a, b.to_vec())),
        f.clone().prop_map(Mutation::DropLine),
        f.clone().prop_map(Mutation::DupLine),
        (f.clone(), f.clone()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        (f.clone(), proptest::sample::select(&EXTREMES[..]))
            .prop_map(|(a, v)| Mutation::Number(a, v)),
        (f.clone(), proptest::sample::select(&EXTREMES[..]))
            .prop_map(|(a, v)| Mutation::Number(a, v)),
        f.prop_map(Mutation::Truncate),
    ]
}

fn at(frac: f64, len: usize) -> usize {
    ((frac * len as f64) as usize).min(len)
}

/// Byte ranges of the decimal numbers in a text.
fn numbers(text: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut k = 0;
    while k < text.len() {
        let c = text[k];
        let starts =
            c.is_ascii_digit() || (c == b'-' && text.get(k + 1).is_some_and(u8::is_ascii_digit));
        if starts && (k == 0 || !(text[k - 1].is_ascii_alphanumeric() || text[k - 1] == b'_')) {
            let s = k;
            k += 1;
            while k < text.len()
                && (text[k].is_ascii_digit() || matches!(text[k], b'.' | b'e' | b'E' | b'-' | b'+'))
            {
                k += 1;
            }
            out.push((s, k));
        } else {
            k += 1;
        }
    }
    out
}

fn apply(text: &str, mutations: &[Mutation]) -> String {
    let mut b = text.as_bytes().to_vec();
    for m in mutations {
        match m {
            Mutation::Byte(a, v) => {
                if !b.is_empty() {
                    let k = at(*a, b.len() - 1);
                    b[k] = *v;
                }
            }
            Mutation::Delete(a, n) => {
                let k = at(*a, b.len());
                let e = (k + n).min(b.len());
                b.drain(k..e);
            }
            Mutation::Insert(a, v) => {
                let k = at(*a, b.len());
                b.splice(k..k, v.iter().copied());
            }
            Mutation::DropLine(a) | Mutation::DupLine(a) => {
                let mut lines: Vec<Vec<u8>> =
                    b.split(|c| *c == b'\n').map(<[u8]>::to_vec).collect();
                let k = at(*a, lines.len().saturating_sub(1));
                if matches!(m, Mutation::DropLine(_)) {
                    lines.remove(k);
                } else {
                    let l = lines[k].clone();
                    lines.insert(k, l);
                }
                b = lines.join(&b'\n');
            }
            Mutation::SwapLines(x, y) => {
                let mut lines: Vec<Vec<u8>> =
                    b.split(|c| *c == b'\n').map(<[u8]>::to_vec).collect();
                let n = lines.len().saturating_sub(1);
                lines.swap(at(*x, n), at(*y, n));
                b = lines.join(&b'\n');
            }
            Mutation::Number(a, v) => {
                let nums = numbers(&b);
                if !nums.is_empty() {
                    let (s, e) = nums[at(*a, nums.len() - 1)];
                    b.splice(s..e, v.bytes());
                }
            }
            Mutation::Truncate(a) => {
                let k = at(*a, b.len());
                b.truncate(k);
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

fn shipped(rel: &str) -> String {
    std::fs::read_to_string(repo_path(rel)).unwrap()
}

/// The shipped designs, as (URDF text, TOML text with `urdf = "robot.urdf"`).
fn shipped_designs() -> Vec<(String, String)> {
    ["mer", "exomars", "msl", "lunar-4w", "single-wheel", "plate"]
        .iter()
        .map(|n| {
            let urdf = shipped(&format!("designs/{n}/{n}.urdf"));
            let toml = shipped(&format!("designs/{n}/{n}.toml"))
                .replace(&format!("{n}.urdf"), "robot.urdf");
            (urdf, toml)
        })
        .collect()
}

/// Load (and, when it loads, compile) a design from a folder holding these two texts.
fn load_design(dir: &Path, urdf: &str, toml: &str) {
    std::fs::write(dir.join("robot.urdf"), urdf).unwrap();
    std::fs::write(dir.join("robot.toml"), toml).unwrap();
    if let Ok(d) = Design::load(&dir.join("robot.toml"))
        && let Ok(m) = Model::compile(&d)
    {
        // and a few steps on hard ground: what loads must simulate or fail softly
        let sc = Scene::from_text(Path::new("fuzz.toml"), "duration = 0.005\n").unwrap();
        if let Ok(sim) = Simulation::new(&m, &sc, SimOptions::default()) {
            let out = sim.run();
            assert!(
                out.series.data.iter().all(|x| x.is_finite()),
                "a NaN was handed on"
            );
        }
    }
}

#[test]
fn every_fuzzing_base_is_valid_before_it_is_mutated() {
    let dir = temp_dir("fuzz-base");
    for (urdf, toml) in shipped_designs() {
        std::fs::write(dir.join("robot.urdf"), &urdf).unwrap();
        std::fs::write(dir.join("robot.toml"), &toml).unwrap();
        let d = Design::load(&dir.join("robot.toml")).expect("a shipped design loads from a copy");
        Model::compile(&d).unwrap();
    }
    for name in SCENES {
        let rel = format!("objectives/scenes/{name}.toml");
        Scene::from_text(&repo_path(&rel), &shipped(&rel)).expect("a shipped scene parses");
    }
}

/// The shipped scenes the scene fuzzer mutates.
const SCENES: [&str; 8] = [
    "drive-flat-hard",
    "rock-field-soft-soil",
    "scm-benchmark",
    "plate-sinkage",
    "step-obstacle",
    "single-wheel-drawbar",
    "free-carriage-step",
    "park-slope-15",
];

/// Cases per parser: enough to find the easy panics, few enough for seconds on 2 cores.
/// `REGOLITH_FUZZ_CASES=N` fuzzes longer.
const CASES: u32 = 300;

fn config() -> ProptestConfig {
    let cases = std::env::var("REGOLITH_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(CASES);
    ProptestConfig {
        cases,
        // shrinking a design through Design::load writes files: keep it short
        max_shrink_iters: 200,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn fuzzed_urdf_files_never_panic_the_design_loader(
        which in 0usize..6,
        mutations in proptest::collection::vec(mutation(), 1..6),
    ) {
        let designs = shipped_designs();
        let (urdf, toml) = &designs[which];
        let dir = temp_dir("fuzz-urdf");
        load_design(&dir, &apply(urdf, &mutations), toml);
    }

    #[test]
    fn fuzzed_design_toml_files_never_panic_the_design_loader(
        which in 0usize..6,
        mutations in proptest::collection::vec(mutation(), 1..6),
    ) {
        let designs = shipped_designs();
        let (urdf, toml) = &designs[which];
        let dir = temp_dir("fuzz-toml");
        load_design(&dir, urdf, &apply(toml, &mutations));
    }

    #[test]
    fn fuzzed_scene_files_never_panic_the_scene_parser(
        which in 0usize..8,
        mutations in proptest::collection::vec(mutation(), 1..6),
    ) {

        let rel = format!("objectives/scenes/{}.toml", SCENES[which]);
        let text = apply(&shipped(&rel), &mutations);
        let _ = Scene::from_text(&repo_path(&rel), &text);
    }

    #[test]
    fn random_bytes_never_panic_any_parser(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes).into_owned();
        let _ = Scene::from_text(Path::new("random.toml"), &text);
        let src = regolith::source::SourceFile::from_text(Path::new("random.urdf"), text.clone());
        let _ = regolith::design::urdf::parse(&src);
        let dir = temp_dir("fuzz-bytes");
        load_design(&dir, &text, "[design]\nname = \"x\"\nurdf = \"robot.urdf\"\n");
    }
}
