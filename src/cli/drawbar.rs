//! `regolith drawbar DESIGN --soil NAME --slip 0:0.9:0.1 [--repeat N] [--json] [--out DIR]`:
//! the drawbar pull of the whole rover against slip on the tether rig
//! (objectives/scenes/drawbar-mss-d.toml unless `--scene`), one run per slip (N with
//! `--repeat`, the rig's speed moved by k × 0.025 % in run k, DP their mean ± the standard
//! error from their spread), in parallel (rayon), with a progress bar.
//!
//! Outputs (`--out`): drawbar.csv and drawbar.json (the curve), drawbar_pull.svg (DP/W ± its
//! standard error against slip, mean sinkage on the right axis), sinkage_vs_slip.svg (per
//! wheel), and per slip `slip_<s>.csv` (time series), `slip_<s>_torque.svg`,
//! `slip_<s>_sinkage.svg`, `slip_<s>_soil.vtk` and `slip_<s>_soil.svg`.

use std::time::Instant;

use rayon::prelude::*;
use regolith::error::Error;
use regolith::model::Model;
use regolith::report::mobility::{self as report, DrawbarPoint};
use regolith::report::{prepare_output_dir, write_atomic};
use regolith::scene::mobility::parse_sweep;
use regolith::scene::sim::SimOptions;
use regolith::scene::{Outcome, Simulation};
use serde_json::json;

use super::mobility_common::{self as common, Common};

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub common: Common,
    /// Slips to run: start:stop:step (inclusive) or a comma-separated list.
    #[arg(long, default_value = "0:0.9:0.1")]
    pub slip: String,
    /// Runs per slip (1–20). With N > 1 each slip runs N times, the rig's speed moved by
    /// k × 0.025 % in run k, and DP is their mean, ± the standard error of that mean from
    /// the runs' spread (also printed: the runs' standard deviation). A whole rover can
    /// settle into one vibration state or another, which one run's ± cannot show.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=20))]
    pub repeat: u32,
}

pub fn run(args: &Args) -> Result<(), Error> {
    let started = Instant::now();
    let slips = parse_sweep(&args.slip).map_err(|m| Error::Override {
        key: "--slip".into(),
        message: m,
    })?;
    if slips.iter().any(|s| !(-1.0..=1.0).contains(s)) {
        return Err(Error::Override {
            key: "--slip".into(),
            message: "slips must lie in [-1, 1]".into(),
        });
    }
    let c = &args.common;
    let (design, scene) = common::load(
        c,
        &common::DRAWBAR,
        &[("rig.kind".into(), toml::Value::String("tether".into()))],
    )?;
    if let Some(dir) = &c.out {
        prepare_output_dir(dir)?;
    }
    let model = Model::compile(&design)?;
    let repeat = args.repeat as usize;
    // run k of a slip: the rig's speeds moved by k steps (the tether's and the wheel's cap
    // where the scene sets a tether speed, so that a capped wheel moves too; else the wheel's)
    let rig = &scene.rig;
    let speeds: Vec<(&str, f64)> = match rig.tether_speed {
        Some(v) => vec![
            ("rig.tether_speed", v),
            ("rig.max_wheel_speed", rig.max_wheel_speed),
        ],
        None => vec![("rig.speed", rig.speed)],
    };
    let scenes = slips
        .iter()
        .flat_map(|s| (0..repeat).map(move |k| (*s, k)))
        .map(|(s, k)| {
            let mut sc = scene.with_key("rig.slip", toml::Value::Float(s))?;
            if k > 0 {
                let f = 1.0 + k as f64 * report::REPEAT_SPEED_STEP;
                for &(key, v) in &speeds {
                    sc = sc.with_key(key, toml::Value::Float(v * f))?;
                }
            }
            Ok(sc)
        })
        .collect::<Result<Vec<_>, Error>>()?;
    // fail early on a rig the design cannot take
    Simulation::new(&model, &scenes[0], SimOptions::default())?;
    let bar = common::bar(c, scenes.len() as u64, &format!("drawbar {}", design.name));
    let outcomes: Vec<Result<Outcome, Error>> = scenes
        .par_iter()
        .map(|sc| {
            let r = Simulation::new(&model, sc, SimOptions::default()).map(|s| s.run());
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    let outcomes: Vec<Outcome> = outcomes.into_iter().collect::<Result<_, _>>()?;
    let points: Vec<DrawbarPoint> = slips
        .iter()
        .zip(outcomes.chunks(repeat))
        .map(|(s, o)| DrawbarPoint::over_runs(*s, &model, o))
        .collect();
    // the first (unperturbed) run of each slip, for the per-slip outputs
    let firsts: Vec<&Outcome> = outcomes.iter().step_by(repeat).collect();
    let wall = started.elapsed().as_secs_f64();
    let weight = model.mass * scene.gravity;
    let soil = common::soil_name(&scene);
    let title = format!("{} on {soil}: drawbar pull", design.name);
    let summary = json!({
        "design": design.name,
        "scene": scene.name,
        "soil": soil,
        "gravity": scene.gravity,
        "weight_n": weight,
        "tether_height_m": outcomes.first().map(|o| common::metric(o, "tether_height_m")),
        "repeat": repeat,
        "points": points,
        "runs": outcomes
            .iter()
            .zip(&scenes)
            .map(|(o, sc)| common::run_json(&design, &model, sc, o))
            .collect::<Vec<_>>(),
        "wall_s": wall,
    });
    if let Some(dir) = &c.out {
        write_atomic(
            &dir.join("drawbar.csv"),
            report::drawbar_csv(&points).as_bytes(),
        )?;
        write_atomic(
            &dir.join("drawbar.json"),
            super::json_text(&summary)?.as_bytes(),
        )?;
        write_atomic(
            &dir.join("drawbar_pull.svg"),
            report::drawbar_plot(&title, &points).as_bytes(),
        )?;
        write_atomic(
            &dir.join("sinkage_vs_slip.svg"),
            report::sinkage_vs_slip_plot(&format!("{} on {soil}: sinkage", design.name), &points)
                .as_bytes(),
        )?;
        for (s, o) in slips.iter().zip(&firsts) {
            let stem = format!("slip_{s:.2}");
            report::write_run(
                dir,
                &stem,
                &format!("{} s = {s:.2}", design.name),
                &model,
                o,
                c.seed_names,
            )?;
        }
    }
    if c.json {
        println!("{}", super::json_text(&summary)?);
    } else {
        println!(
            "{} on {} ({soil}, g = {} m/s², W = {:.1} N), tether at {:.3} m height: {} slips in \
             {:.1} s wall",
            design.name,
            scene.name,
            scene.gravity,
            weight,
            outcomes
                .first()
                .map_or(f64::NAN, |o| common::metric(o, "tether_height_m")),
            slips.len(),
            wall
        );
        if repeat > 1 {
            println!(
                "{repeat} runs per slip (rig speed moved by k × {} % in run k): DP is their \
                 mean ± its standard error, `runs s.d.` their spread; the other columns are \
                 the first run's",
                100.0 * report::REPEAT_SPEED_STEP
            );
        }
        println!(
            "{:>6} {:>10} {:>9}{} {:>9} {:>11} {:>11} {:>9} {:>8}",
            "slip",
            "DP N",
            "± N",
            if repeat > 1 {
                format!(" {:>10}", "runs s.d.")
            } else {
                String::new()
            },
            "DP/W",
            "sinkage mm",
            "torque N·m",
            "η",
            "wall s"
        );
        for p in &points {
            let tq = p.drive_torque_nm.iter().map(|t| t.1).sum::<f64>()
                / p.drive_torque_nm.len().max(1) as f64;
            println!(
                "{:>6.2} {:>10.2} {:>9.2}{} {:>9.4} {:>11.2} {:>11.3} {:>9.3} {:>8.1}{}",
                p.slip,
                p.drawbar_pull_n,
                p.drawbar_pull_n_stderr,
                if repeat > 1 {
                    format!(" {:>10.2}", p.drawbar_pull_n_run_sd)
                } else {
                    String::new()
                },
                p.drawbar_pull_coefficient,
                1e3 * p.sinkage_mean_m,
                tq,
                p.traction_efficiency.unwrap_or(f64::NAN),
                p.wall_s,
                p.finding
                    .as_ref()
                    .map_or(String::new(), |f| format!("  [{f}]"))
            );
        }
        // (the first run's of each slip: a repeat's differ in their last digits only)
        let mut warnings: Vec<String> = Vec::new();
        for o in &firsts {
            warnings.extend(o.warnings.iter().cloned());
        }
        common::print_warnings(&warnings);
    }
    for o in &outcomes {
        common::failure_error(o)?;
    }
    Ok(())
}
