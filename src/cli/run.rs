//! `regolith run DESIGN.toml --scene SCENE.toml [--set key=value]... [--json] [--out DIR]`:
//! run one scene, write the time series as CSV, print a summary (or one JSON object).

use std::collections::BTreeMap;
use std::path::PathBuf;

use regolith::design::Design;
use regolith::design::variables::{is_design_key, parse_value};
use regolith::error::Error;
use regolith::model::Model;
use regolith::report::{MIN_FREE_BYTES, prepare_output_dir, require_free_space, write_atomic};
use regolith::scene::sim::SimOptions;
use regolith::scene::{Outcome, Scene, Simulation};
use serde_json::{Value, json};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The design TOML file.
    pub design: PathBuf,
    /// The scene TOML file.
    #[arg(long)]
    pub scene: PathBuf,
    /// Override a scene or design key, e.g. `--set terrain.slope_deg=15` or
    /// `--set wheel.radius=0.14` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Print one JSON object with the metrics instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Write the time series (series.csv), the summary (summary.json) and, on soil, the
    /// deformed soil (soil.vtk, soil.svg) here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print per-stage counters and timers.
    #[arg(long)]
    pub stats: bool,
    /// Time between rows of series.csv (s); 0 writes every step.
    #[arg(long, value_name = "S", default_value_t = 0.01, value_parser = non_negative)]
    pub sample_interval: f64,
    /// Also run one level coarser (h, dt and mesh spacing × 2) and add a Richardson
    /// `error_estimate` (assumed order 1, stated) to the JSON and the summary.
    #[arg(long)]
    pub estimate_error: bool,
}

/// A finite number ≥ 0 (clap value parser).
fn non_negative(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
        Ok(x) => Err(format!("{x} is not a finite number ≥ 0")),
        Err(e) => Err(format!("{text:?}: {e}")),
    }
}

/// Apply `--set` overrides to a design and a scene.
pub fn apply_overrides(
    mut design: Design,
    mut scene: Scene,
    sets: &[String],
) -> Result<(Design, Scene), Error> {
    for (key, value) in parse_overrides(sets)? {
        if is_design_key(&key) {
            design = design.with_key(&key, value)?;
        } else {
            scene = scene.with_key(&key, value)?;
        }
    }
    Ok((design, scene))
}

/// `--set` arguments as (key, value) pairs.
pub fn parse_overrides(sets: &[String]) -> Result<Vec<(String, toml::Value)>, Error> {
    sets.iter()
        .map(|s| {
            let (key, value) = s.split_once('=').ok_or_else(|| Error::Override {
                key: s.clone(),
                message: "expected KEY=VALUE".into(),
            })?;
            Ok((key.trim().to_string(), parse_value(value.trim())))
        })
        .collect()
}

/// The JSON object of an outcome, with DESIGN.md §9 metric names.
pub fn outcome_json(design: &Design, model: &Model, scene: &Scene, out: &Outcome) -> Value {
    let stat = |name: &str| out.stats.get(name);
    let mean = |name: &str| {
        out.metrics
            .get(name)
            .copied()
            .or_else(|| stat(name).map(|s| s.mean))
            .unwrap_or(0.0)
    };
    let per_wheel = |metric: &str| -> BTreeMap<String, f64> {
        model
            .wheels
            .iter()
            .map(|w| (w.name.clone(), mean(&format!("{metric}.{}", w.name))))
            .collect()
    };
    let torques: BTreeMap<String, Value> = model
        .drives
        .iter()
        .map(|d| {
            let s = stat(&format!("drive_torque_nm.{}", d.name));
            (
                d.name.clone(),
                json!({
                    "mean": s.map_or(0.0, |s| s.mean),
                    "peak": s.map_or(0.0, |s| s.peak),
                    "rms": s.map_or(0.0, |s| s.rms),
                    "stderr": s.map_or(0.0, |s| s.stderr),
                }),
            )
        })
        .collect();
    let power: BTreeMap<String, f64> = model
        .drives
        .iter()
        .map(|d| (d.name.clone(), mean(&format!("drive_power_w.{}", d.name))))
        .collect();
    // per wheel: r_ref and the window means of its probes (DESIGN.md §8)
    let wheels: BTreeMap<String, Value> = model
        .wheels
        .iter()
        .map(|w| {
            let m = |metric: &str| mean(&format!("{metric}.{}", w.name));
            (
                w.name.clone(),
                json!({
                    "r_ref_m": w.params.r_ref,
                    "sinkage_m": m("sinkage_m"),
                    "slip": m("slip"),
                    "load_n": m("wheel_load_n"),
                    "rim_deflection_m": m("rim_deflection_m"),
                    "contact_length_m": m("contact_length_m"),
                    "rolling_radius_m": m("rolling_radius_m"),
                }),
            )
        })
        .collect();
    json!({
        "design": design.name,
        "scene": scene.name,
        "rig": scene.rig.kind.name(),
        "gravity": scene.gravity,
        "complete": out.complete(),
        "failure": out.failure,
        "drawbar_pull_n": mean("drawbar_pull_n"),
        "drawbar_pull_n_stderr": stat("drawbar_pull_n").map_or(0.0, |s| s.stderr),
        "drawbar_pull_coefficient": mean("drawbar_pull_coefficient"),
        "sinkage_m": per_wheel("sinkage_m"),
        "slip": per_wheel("slip"),
        "wheel_load_n": per_wheel("wheel_load_n"),
        "wheels": wheels,
        "plate_sinkage_m": model.plate.map(|_| mean("sinkage_m.plate")),
        "plate_load_n": model.plate.map(|_| mean("load_n.plate")),
        "drive_torque_nm": torques,
        "drive_power_w": power,
        "chassis_travel_m": chassis_travel(out),
        "chassis_speed_ms": mean("chassis.speed"),
        "wall_s": out.wall_s,
        "steps": out.counters.steps,
        "dt": out.dt,
        "duration_s": out.duration,
        "window_s": out.window,
        "warnings": out.warnings,
        "counters": out.counters,
        "finding": out.finding,
        "metrics": out
            .metrics
            .iter()
            .filter(|(_, x)| x.is_finite())
            .map(|(k, x)| (k.clone(), json!(x)))
            .collect::<serde_json::Map<String, Value>>(),
    })
}

/// Distance the chassis moved over the run (m), from the series.
fn chassis_travel(out: &Outcome) -> f64 {
    let (Some(x), Some(y)) = (
        out.series.column("chassis.x"),
        out.series.column("chassis.y"),
    ) else {
        return 0.0;
    };
    match (x.first(), x.last(), y.first(), y.last()) {
        (Some(x0), Some(x1), Some(y0), Some(y1)) => ((x1 - x0).powi(2) + (y1 - y0).powi(2)).sqrt(),
        _ => 0.0,
    }
}

pub fn run(args: &Args) -> Result<(), Error> {
    let design = Design::load(&args.design)?;
    let scene = Scene::load(&args.scene)?;
    let (design, scene) = apply_overrides(design, scene, &args.set)?;
    if let Some(dir) = &args.out {
        prepare_output_dir(dir)?;
    }
    let model = Model::compile(&design)?;
    let out = if scene.fidelity.preset == regolith::scene::Preset::Analytic {
        regolith::scene::analytic::outcome(&model, &scene)?
    } else {
        let options = SimOptions {
            sample_interval: args.sample_interval,
            ..SimOptions::default()
        };
        let sim = Simulation::new(&model, &scene, options)?;
        if let Some(dir) = &args.out {
            // room for the series on top of the minimum, still before the work starts
            require_free_space(dir, MIN_FREE_BYTES + sim.series_bytes_estimate())?;
        }
        sim.run()
    };
    let mut summary = outcome_json(&design, &model, &scene, &out);
    let estimate = if args.estimate_error && out.complete() {
        if scene.fidelity.preset == regolith::scene::Preset::Analytic {
            return Err(Error::Invalid(
                "--estimate-error needs a simulated fidelity: the analytic preset has no grid \
                 or time step to refine (compare it with `regolith converge`)"
                    .into(),
            ));
        }
        let e = regolith::scene::converge::estimate_error(&model, &scene, &out)?;
        summary["error_estimate"] =
            serde_json::to_value(&e).map_err(|e| Error::Invalid(e.to_string()))?;
        Some(e)
    } else {
        None
    };
    if let Some(dir) = &args.out {
        let csv_name = if out.complete() {
            "series.csv"
        } else {
            "series.incomplete.csv"
        };
        write_atomic(&dir.join(csv_name), out.series.to_csv().as_bytes())?;
        let text = super::json_text(&summary)?;
        write_atomic(&dir.join("summary.json"), text.as_bytes())?;
        if let Some(grid) = &out.soil {
            regolith::report::soil::write_vtk(grid, &dir.join("soil.vtk"))?;
            regolith::report::soil::write_top_view(grid, &dir.join("soil.svg"))?;
        }
    }
    if args.json {
        println!("{}", super::json_text(&summary)?);
    } else {
        print_summary(&design, &model, &scene, &out);
        if let Some(e) = &estimate {
            println!("error estimate: {}", e.method);
            for (name, m) in &e.metrics {
                println!(
                    "  {name:<28} {:>12.5e} ± {:.3e} (discretisation) ± {:.3e} (stderr)",
                    m.value, m.error, m.stderr
                );
            }
        }
    }
    if args.stats {
        print_stats(&out);
    }
    if let Some(f) = &out.failure {
        return Err(Error::Simulation {
            time: f.time,
            message: format!(
                "{}: {} (partial output kept, marked incomplete)",
                f.body, f.cause
            ),
        });
    }
    Ok(())
}

fn print_summary(design: &Design, model: &Model, scene: &Scene, out: &Outcome) {
    let mean = |name: &str| {
        out.metrics
            .get(name)
            .copied()
            .or_else(|| out.stats.get(name).map(|s| s.mean))
            .unwrap_or(0.0)
    };
    println!(
        "{} on {} (rig {}, g = {} m/s²): {} steps of {:.2e} s, {:.2} s simulated in {:.2} s wall",
        design.name,
        scene.name,
        scene.rig.kind.name(),
        scene.gravity,
        out.counters.steps,
        out.dt,
        out.duration,
        out.wall_s
    );
    println!(
        "steady window {:.2}–{:.2} s; chassis travel {:.4} m",
        out.window[0],
        out.window[1],
        chassis_travel(out)
    );
    if matches!(scene.rig.kind, regolith::scene::RigKind::Carriage) {
        let s = out.stats.get("drawbar_pull_n");
        println!(
            "drawbar pull {:.3} N ± {:.3} (coefficient {:.4})",
            mean("drawbar_pull_n"),
            s.map_or(0.0, |s| s.stderr),
            mean("drawbar_pull_coefficient")
        );
    }
    if !model.wheels.is_empty() {
        println!(
            "{:<12} {:>10} {:>10} {:>12}",
            "wheel", "slip", "sinkage m", "load N"
        );
        for w in &model.wheels {
            println!(
                "{:<12} {:>10.4} {:>10.5} {:>12.3}",
                w.name,
                mean(&format!("slip.{}", w.name)),
                mean(&format!("sinkage_m.{}", w.name)),
                mean(&format!("wheel_load_n.{}", w.name)),
            );
        }
    }
    if !model.drives.is_empty() {
        println!(
            "{:<12} {:>12} {:>12} {:>12}",
            "drive", "mean N·m", "peak N·m", "rms N·m"
        );
        for d in &model.drives {
            let s = out.stats.get(&format!("drive_torque_nm.{}", d.name));
            println!(
                "{:<12} {:>12.4} {:>12.4} {:>12.4}",
                d.name,
                s.map_or(0.0, |s| s.mean),
                s.map_or(0.0, |s| s.peak),
                s.map_or(0.0, |s| s.rms)
            );
        }
    }
    for w in &out.warnings {
        println!("warning: {w}");
    }
}

fn print_stats(out: &Outcome) {
    let c = &out.counters;
    let per = |s: f64| 1e3 * s / c.steps.max(1) as f64;
    println!("stage timers (ms per step)");
    println!("  kinematics {:.4}", per(c.time_kinematics_s));
    println!("  contact    {:.4}", per(c.time_contact_s));
    println!("  dynamics   {:.4}", per(c.time_dynamics_s));
    println!("  probes     {:.4}", per(c.time_probes_s));
    println!("counters");
    println!("  steps {}", c.steps);
    println!(
        "  max ω·dt {:.3} ({}), steps above 0.4: {}",
        c.max_omega_dt, c.omega_source, c.dt_unstable_steps
    );
    println!("  slip clamps {}", c.slip_clamps);
    for (name, value) in &out.contact_counters {
        println!("  {name} {value:.6}");
    }
    println!(
        "  drive speed clamps {}, torque saturations {}, steps with saturated rows {}",
        c.drive_speed_clamps, c.drive_torque_saturations, c.saturated_rows
    );
}
