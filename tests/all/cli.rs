//! The `regolith` binary: `mesh` exports a wheel surface that reads back closed, `check --json`
//! prints the design summary, and a malformed design exits with code 2 naming file and line.

use std::path::Path;
use std::process::{Command, Output};

use regolith::geometry::io::load_mesh;

use crate::support::{repo_path, temp_dir, write_design};

fn regolith(args: &[&str]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_regolith"))
        .args(args)
        // plain text: no colours in what the tests read
        .env("NO_COLOR", "1")
        .output()
        .expect("the regolith binary runs");
    eprintln!(
        "regolith {}: exit {:?}\n{}{}",
        args.join(" "),
        out.status.code(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn path_str(p: &Path) -> &str {
    p.to_str().expect("UTF-8 temp path")
}

fn assert_closed_mesh(file: &Path, min_vertices: usize) -> usize {
    let mesh = load_mesh(file).unwrap_or_else(|e| panic!("{} reads back: {e}", file.display()));
    assert!(
        mesh.vertices.len() >= min_vertices,
        "{}: {} vertices, expected at least {min_vertices}",
        file.display(),
        mesh.vertices.len()
    );
    if let Err(d) = mesh.check_closed() {
        panic!("{} is not a closed mesh: {d:?}", file.display());
    }
    assert!(
        mesh.volume() > 0.0,
        "outward orientation: volume {}",
        mesh.volume()
    );
    mesh.vertices.len()
}

#[test]
fn mesh_exports_a_closed_wheel_surface_as_obj_and_stl() {
    let dir = temp_dir("cli-mesh");
    let design = repo_path("designs/mer/mer.toml");
    let obj = dir.join("wheel_ml.obj");
    let out = regolith(&[
        "mesh",
        path_str(&design),
        "--wheel",
        "wheel_ml",
        "--vertex-spacing",
        "0.004",
        "--out",
        path_str(&obj),
    ]);
    assert!(out.status.success(), "mesh to OBJ succeeds");
    let n_obj = assert_closed_mesh(&obj, 1);

    // the default wheel, default spacing, binary STL
    let stl = dir.join("wheel.STL");
    let out = regolith(&["mesh", path_str(&design), "--out", path_str(&stl)]);
    assert!(out.status.success(), "mesh to STL succeeds");
    let n_stl = assert_closed_mesh(&stl, 1);
    eprintln!("mer wheel_ml OBJ at 4 mm: {n_obj} vertices; default wheel STL: {n_stl} vertices");

    // the written file is the only thing left in the folder (atomic write: no temporary)
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names.len(),
        2,
        "only the two meshes in {}: {names:?}",
        dir.display()
    );
}

#[test]
fn mesh_of_an_unknown_wheel_link_lists_the_wheel_links() {
    let dir = temp_dir("cli-mesh-unknown");
    let obj = dir.join("w.obj");
    let design = repo_path("designs/lunar-4w/lunar-4w.toml");
    let out = regolith(&[
        "mesh",
        path_str(&design),
        "--wheel",
        "wheel_ml",
        "--out",
        path_str(&obj),
    ]);
    // a request the design cannot satisfy (not an input-file error)
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("wheel_ml"), "names the link asked for: {err}");
    for w in ["wheel_fl", "wheel_fr", "wheel_rl", "wheel_rr"] {
        assert!(err.contains(w), "lists wheel link {w}: {err}");
    }
    assert!(!obj.exists(), "no output file on failure");
}

#[test]
fn mesh_refuses_an_output_that_is_neither_obj_nor_stl() {
    let dir = temp_dir("cli-mesh-ext");
    let out_file = dir.join("wheel.ply");
    let design = repo_path("designs/mer/mer.toml");
    let out = regolith(&["mesh", path_str(&design), "--out", path_str(&out_file)]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains(".obj or .stl"));
    assert!(!out_file.exists());
}

#[test]
fn check_json_reports_mass_gravity_and_the_load_of_every_wheel() {
    let design = repo_path("designs/mer/mer.toml");
    let out = regolith(&["check", path_str(&design), "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value =
        serde_json::from_slice(&out.stdout).expect("check --json prints one JSON object");
    let mass = v["mass_kg"].as_f64().expect("mass_kg is a number");
    assert!((mass - 180.0).abs() < 1e-3, "mer weighs 180 kg, got {mass}");
    assert_eq!(v["gravity"].as_f64(), Some(9.81));
    let loads = v["wheel_load_n"]
        .as_object()
        .expect("wheel_load_n is an object");
    let wheels = [
        "wheel_fl", "wheel_fr", "wheel_ml", "wheel_mr", "wheel_rl", "wheel_rr",
    ];
    assert_eq!(loads.len(), 6, "six wheels: {loads:?}");
    let mut sum = 0.0;
    for w in wheels {
        let f = loads[w]
            .as_f64()
            .unwrap_or_else(|| panic!("a load for {w}"));
        assert!(f > 0.0, "{w} carries load: {f}");
        sum += f;
    }
    let weight = mass * 9.81;
    assert!(
        (sum - weight).abs() < 1e-6 * weight,
        "wheel loads sum {sum} N, weight {weight} N"
    );
}

#[test]
fn a_malformed_design_exits_with_code_2_and_names_file_and_line() {
    let urdf = std::fs::read_to_string(repo_path("designs/lunar-4w/lunar-4w.urdf")).unwrap();
    let toml = std::fs::read_to_string(repo_path("designs/lunar-4w/lunar-4w.toml"))
        .unwrap()
        .replace("urdf = \"lunar-4w.urdf\"", "urdf = \"robot.urdf\"")
        .replace("width = 0.15", "width = \"wide\"");
    let line = toml
        .lines()
        .position(|l| l.contains("\"wide\""))
        .expect("patched")
        + 1;
    let path = write_design("cli-malformed", &urdf, &toml);
    let out = regolith(&["check", path_str(&path)]);
    assert_eq!(out.status.code(), Some(2), "bad input exits with 2");
    let err = String::from_utf8_lossy(&out.stderr);
    let at = format!("{}:{line}", path.display());
    assert!(err.contains(&at), "stderr names {at}: {err}");
    assert!(err.contains("wheel.width"), "stderr names the key: {err}");
}

/// `drawbar --repeat N` runs each slip N times, the rig's speed moved by k × 0.025 % in run
/// k, and gives DP as the runs' mean ± the standard error of that mean from their spread
/// (the first run's figures elsewhere); `--repeat 0` is refused naming the option.
#[test]
fn drawbar_repeat_gives_the_mean_pull_of_the_runs_and_the_standard_error_of_their_spread() {
    let design = repo_path("designs/mer/mer.toml");
    let out = regolith(&[
        "drawbar",
        path_str(&design),
        "--soil",
        "hard",
        "--slip",
        "0.3",
        "--repeat",
        "2",
        "--json",
        "--quiet",
    ]);
    assert!(out.status.success(), "drawbar --repeat 2 failed");
    let v: serde_json::Value =
        serde_json::from_slice(&out.stdout).expect("drawbar --json prints one JSON object");
    assert_eq!(v["repeat"], 2);
    assert_eq!(v["runs"].as_array().map(|r| r.len()), Some(2), "two runs");
    let p = &v["points"][0];
    assert_eq!(p["repeats"], 2);
    let runs: Vec<f64> = p["drawbar_pull_n_runs"]
        .as_array()
        .expect("the runs' pulls")
        .iter()
        .map(|x| x.as_f64().expect("a pull"))
        .collect();
    assert_eq!(runs.len(), 2);
    // each run's own pull, as its run record gives it
    for (k, dp) in runs.iter().enumerate() {
        let own = v["runs"][k]["drawbar_pull_n"]
            .as_f64()
            .expect("a run's pull");
        assert_eq!(*dp, own, "run {k}: {dp} against its record {own}");
    }
    let f = |k: &str| p[k].as_f64().unwrap_or_else(|| panic!("{k} is a number"));
    let mean = 0.5 * (runs[0] + runs[1]);
    let sd = (runs[0] - runs[1]).abs() / 2f64.sqrt();
    assert!(
        (f("drawbar_pull_n") - mean).abs() <= 1e-9 * mean.abs(),
        "{p}"
    );
    assert!(
        (f("drawbar_pull_n_run_sd") - sd).abs() <= 1e-9 * (1.0 + sd),
        "{p}"
    );
    assert!(
        (f("drawbar_pull_n_stderr") - sd / 2f64.sqrt()).abs() <= 1e-9 * (1.0 + sd),
        "{p}"
    );
    // the second run's rig is 0.025 % faster
    let speed = |k: usize| v["runs"][k]["metrics"]["tether_speed_ms"].as_f64();
    eprintln!("runs {runs:?}, tether speeds {:?} {:?}", speed(0), speed(1));
    let (v0, v1) = (
        speed(0).expect("a tether speed"),
        speed(1).expect("a tether speed"),
    );
    assert!(
        (v1 / v0 - 1.00025).abs() < 1e-9,
        "the second run's tether {v1} m/s against the first's {v0} m/s: not 0.025 % faster"
    );
    let refused = regolith(&["drawbar", path_str(&design), "--repeat", "0"]);
    assert_eq!(refused.status.code(), Some(2), "--repeat 0 is refused");
    assert!(
        String::from_utf8_lossy(&refused.stderr).contains("--repeat"),
        "the error names --repeat"
    );
}
