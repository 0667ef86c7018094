//! Convergence studies (issue 11): the Richardson estimate of the finest level's
//! discretisation error is within a factor of two of its true error, on two cheap scenes —
//! the plate sinkage test (true value: Bekker's closed form, the exact limit of the SCM's
//! plate as h, dt → 0) and the single-wheel drawbar test with the closed-form SCM switches
//! (true value: a run 2× finer than the finest level, i.e. 4× finer than the middle one).
//! Also: the analytic fidelity runs without a simulation and `converge` reports its error, and
//! `run --estimate-error` adds an `error_estimate` to its JSON.

use std::process::Command;

use regolith::design::Design;
use regolith::model::Model;
use regolith::scene::converge::{ConvergeOptions, OrderStatus, converge, run_level};
use regolith::scene::{Preset, Scene};

use crate::support::{assert_rel, repo_path, temp_dir};

fn load(design: &str, scene: &str, sets: &[(&str, toml::Value)]) -> (Model, Scene) {
    let d = Design::load(&repo_path(design)).unwrap();
    let mut s = Scene::load(&repo_path(scene)).unwrap();
    for (k, v) in sets {
        s = s.with_key(k, v.clone()).unwrap();
    }
    (Model::compile(&d).unwrap(), s)
}

/// Assert the estimate is within a factor `f` of the true error, printing both.
#[track_caller]
fn assert_within_factor(what: &str, estimate: f64, truth: f64, f: f64) {
    let ratio = estimate / truth;
    eprintln!(
        "{what}: estimated error {estimate:.4e}, true error {truth:.4e}, ratio {ratio:.3} \
         (tolerance: within a factor {f})"
    );
    assert!(
        ratio.is_finite() && ratio >= 1.0 / f && ratio <= f,
        "{what}: estimated error {estimate:.4e}, true error {truth:.4e}, ratio {ratio:.3} not \
         within a factor {f}"
    );
}

#[test]
fn plate_sinkage_richardson_estimate_is_within_a_factor_two_of_the_true_error() {
    // levels h = 1 cm, 5 mm, 2.5 mm (dt 2, 1, 0.5 ms; r = 5 cm)
    let (model, scene) = load(
        "designs/plate/plate.toml",
        "objectives/scenes/plate-sinkage.toml",
        &[],
    );
    let opts = ConvergeOptions {
        levels: 3,
        ratio: 2.0,
        coarsen: 4.0,
        metrics: vec!["sinkage_m.plate".into(), "load_n.plate".into()],
    };
    let study = converge(&model, &scene, &opts, |_| {}).unwrap();
    let m = &study.metrics[0];
    let r = m.richardson.unwrap();
    eprintln!(
        "plate sinkage by level {:?}, order {:?} ({:?})",
        m.values, r.order, r.status
    );
    assert_eq!(r.status, OrderStatus::Asymptotic, "{r:?}");
    let soil = scene.soil().unwrap();
    let radius = 0.05;
    let load = study.metrics[1].values[2];
    let p = load / (std::f64::consts::PI * radius * radius);
    let exact = (p / (soil.k_c / radius + soil.k_phi)).powf(1.0 / soil.n);
    let truth = (m.values[2] - exact).abs();
    assert_within_factor("plate sinkage at h = 2.5 mm", r.error_estimate, truth, 2.0);
}

#[test]
fn single_wheel_drawbar_richardson_estimate_is_within_a_factor_two_of_a_much_finer_run() {
    // the closed-form switches (uniform γ, no soil flow, erosion or slip-sinkage), levels
    // h = 2, 1, 0.5 cm with dt 1, 0.5, 0.25 ms; reference h = 2.5 mm, dt 0.125 ms
    let f = |x: f64| toml::Value::Float(x);
    let st = |x: &str| toml::Value::String(x.into());
    let (model, scene) = load(
        "designs/single-wheel/single-wheel.toml",
        "objectives/scenes/single-wheel-drawbar.toml",
        &[
            ("duration", f(4.0)),
            ("window", toml::Value::Array(vec![f(2.5), f(4.0)])),
            ("rig.settle", f(0.5)),
            ("rig.ramp", f(0.5)),
            ("scm.pressure_distribution", st("uniform")),
            ("scm.soil_flow", toml::Value::Boolean(false)),
            ("scm.erosion", toml::Value::Boolean(false)),
            ("scm.slip_sinkage", st("off")),
        ],
    );
    let metrics = vec!["drawbar_pull_n".to_string()];
    let opts = ConvergeOptions {
        levels: 3,
        ratio: 2.0,
        coarsen: 2.0,
        metrics: metrics.clone(),
    };
    let study = converge(&model, &scene, &opts, |_| {}).unwrap();
    let m = &study.metrics[0];
    let r = m.richardson.unwrap();
    eprintln!(
        "drawbar pull by level {:?} ± {:?}, order {:?} ({:?})",
        m.values, m.stderr, r.order, r.status
    );
    let reference = run_level(&model, &scene, 0.25, &metrics).unwrap();
    assert!(reference.failure.is_none(), "{:?}", reference.failure);
    let truth = (m.values[2] - reference.values["drawbar_pull_n"]).abs();
    eprintln!(
        "reference h {} m: drawbar pull {:.4} N ± {:.4} in {:.1} s",
        reference.grid_spacing_m,
        reference.values["drawbar_pull_n"],
        reference.stderr["drawbar_pull_n"],
        reference.wall_s
    );
    assert_within_factor("drawbar pull at h = 5 mm", r.error_estimate, truth, 2.0);
}

#[test]
fn analytic_fidelity_runs_no_simulation_and_converge_reports_its_error() {
    let (model, scene) = load(
        "designs/single-wheel/single-wheel.toml",
        "objectives/scenes/scm-benchmark.toml",
        &[("fidelity.preset", toml::Value::String("analytic".into()))],
    );
    assert_eq!(scene.fidelity.preset, Preset::Analytic);
    let t0 = std::time::Instant::now();
    let out = regolith::scene::analytic::run_scene(&model, &scene, Default::default()).unwrap();
    let wall = t0.elapsed().as_secs_f64();
    eprintln!(
        "analytic: {} steps, {:.1} µs, DP {:.3} N, sinkage {:.5} m",
        out.counters.steps,
        wall * 1e6,
        out.metrics["drawbar_pull_n"],
        out.metrics["sinkage_m.wheel"]
    );
    assert_eq!(out.counters.steps, 0);
    assert!(out.metrics["drawbar_pull_n"] > 0.0 && out.metrics["sinkage_m.wheel"] > 0.0);
    assert!(wall < 0.05, "an analytic evaluation took {wall} s");
    // with `scm.bulldozing` the analytic level subtracts the same wedge as the SCM: b F' of
    // the sinkage (lunar-nominal: c 170 Pa, φ 35°, ρ 1500 kg/m³, at g = 9.81)
    let (model_b, scene_b) = load(
        "designs/single-wheel/single-wheel.toml",
        "objectives/scenes/scm-benchmark.toml",
        &[
            ("fidelity.preset", toml::Value::String("analytic".into())),
            ("scm.bulldozing", toml::Value::Boolean(true)),
        ],
    );
    let out_b =
        regolith::scene::analytic::run_scene(&model_b, &scene_b, Default::default()).unwrap();
    let z = out_b.metrics["sinkage_m.wheel"];
    let k_p = (std::f64::consts::FRAC_PI_4 + 0.5 * 35f64.to_radians())
        .tan()
        .powi(2);
    let wedge = model_b.wheels[0].params.width
        * (0.5 * 1500.0 * 9.81 * z * z * k_p + 2.0 * 170.0 * z * k_p.sqrt());
    assert_rel(
        "analytic bulldozing resistance (N) against b F' of the sinkage",
        out_b.metrics["bulldozing_resistance_n.wheel"],
        wedge,
        1e-9,
    );
    assert_rel(
        "analytic drawbar pull with bulldozing (N) against the pull without, less the wedge",
        out_b.metrics["drawbar_pull_n"],
        out.metrics["drawbar_pull_n"] - wedge,
        1e-9,
    );
    // converge on the plate at a coarse start: its analytic value (Bekker) is reported
    let (model, scene) = load(
        "designs/plate/plate.toml",
        "objectives/scenes/plate-sinkage.toml",
        &[],
    );
    let opts = ConvergeOptions {
        levels: 2,
        ratio: 2.0,
        coarsen: 8.0,
        metrics: vec!["sinkage_m.plate".into()],
    };
    let mut study = converge(&model, &scene, &opts, |_| {}).unwrap();
    regolith::scene::analytic::attach(&model, &scene, &mut study);
    let m = &study.metrics[0];
    eprintln!(
        "analytic {:?}, error against the SCM {:?}, {:?} s per evaluation",
        m.analytic, m.analytic_error, study.analytic_wall_s
    );
    assert!(m.analytic.is_some() && m.analytic_error.is_some());
    assert!(study.analytic_wall_s.unwrap() < 1e-3);
}

#[test]
fn run_estimate_error_adds_an_error_estimate_and_converge_writes_its_plot() {
    let dir = temp_dir("converge-cli");
    let design = repo_path("designs/plate/plate.toml");
    let scene = repo_path("objectives/scenes/plate-sinkage.toml");
    let out = Command::new(env!("CARGO_BIN_EXE_regolith"))
        .args([
            "run",
            design.to_str().unwrap(),
            "--scene",
            scene.to_str().unwrap(),
            "--set",
            "fidelity.grid_spacing=0.01",
            "--set",
            "fidelity.dt=2e-3",
            "--json",
            "--estimate-error",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let e = &v["error_estimate"]["metrics"]["sinkage_m.plate"];
    eprintln!("error_estimate: {}", v["error_estimate"]);
    assert!(e["error"].as_f64().unwrap() > 0.0, "{e}");
    assert!(
        v["error_estimate"]["method"]
            .as_str()
            .unwrap()
            .contains("assumed order")
    );
    let out = Command::new(env!("CARGO_BIN_EXE_regolith"))
        .args([
            "converge",
            design.to_str().unwrap(),
            "--scene",
            scene.to_str().unwrap(),
            "--coarsen",
            "8",
            "--levels",
            "3",
            "--out",
            dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    eprintln!("{text}");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("observed order"), "{text}");
    let svg = std::fs::read_to_string(dir.join("convergence.svg")).unwrap();
    assert!(svg.starts_with("<svg"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("convergence.json")).unwrap())
            .unwrap();
    assert_eq!(json["levels"].as_array().unwrap().len(), 3);
}
