//! Mobility outputs: time series as CSV (columns named after the metrics, optionally with the
//! seed's channel names as alias columns), the drawbar-pull curve as CSV, SVG plots (drawbar
//! pull against slip with sinkage; sinkage per wheel against slip; drive torque per joint and
//! sinkage per wheel over time), the deformed soil (VTK and a top view).
//!
//! Seed aliases (`--seed-names`): extra columns appended after the metric columns, copies of
//! them under the names of the seed's drawbar-pull slides (DLR, ICRA 2010): `DrawbarPull.x` =
//! `drawbar_pull_n`; `Wheel_<link>.z` = `sinkage_m.<link>` (the seed's "Wheel Sinkage"
//! channels); `Drive_<joint>.abs` = |`drive_torque_nm.<joint>`| (the seed's "Joint Torque"
//! channels, magnitudes), for every drive and steering joint.

use std::path::Path;

use serde::Serialize;

use super::mobility_svg::{Line, LinePlot};
use super::write_atomic;
use crate::error::Error;
use crate::model::Model;
use crate::scene::Outcome;
use crate::scene::probes::Series;

/// How one seed alias column is made from a metric column.
#[derive(Debug, Clone, PartialEq)]
pub struct Alias {
    pub alias: String,
    pub column: String,
    pub absolute: bool,
}

/// The seed aliases of a model's channels (module doc).
pub fn seed_aliases(model: &Model) -> Vec<Alias> {
    let mut v = vec![Alias {
        alias: "DrawbarPull.x".into(),
        column: "drawbar_pull_n".into(),
        absolute: false,
    }];
    for w in &model.wheels {
        v.push(Alias {
            alias: format!("Wheel_{}.z", w.name),
            column: format!("sinkage_m.{}", w.name),
            absolute: false,
        });
    }
    for d in &model.drives {
        v.push(Alias {
            alias: format!("Drive_{}.abs", d.name),
            column: format!("drive_torque_nm.{}", d.name),
            absolute: true,
        });
    }
    v
}

/// The series as CSV; with `seed_names` the alias columns are appended.
pub fn series_csv(series: &Series, model: &Model, seed_names: bool) -> String {
    if !seed_names {
        return series.to_csv();
    }
    let aliases: Vec<(Alias, usize)> = seed_aliases(model)
        .into_iter()
        .filter_map(|a| {
            let c = series.names.iter().position(|n| *n == a.column)?;
            Some((a, c))
        })
        .collect();
    let mut s = series.names.join(",");
    for (a, _) in &aliases {
        s.push(',');
        s.push_str(&a.alias);
    }
    s.push('\n');
    let w = series.names.len().max(1);
    for row in series.data.chunks(w) {
        let mut line: Vec<String> = row.iter().map(|x| format!("{x}")).collect();
        for (a, c) in &aliases {
            let x = row[*c];
            line.push(format!("{}", if a.absolute { x.abs() } else { x }));
        }
        s.push_str(&line.join(","));
        s.push('\n');
    }
    s
}

/// One point of a drawbar-pull curve.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct DrawbarPoint {
    pub slip: f64,
    pub drawbar_pull_n: f64,
    pub drawbar_pull_n_stderr: f64,
    pub drawbar_pull_coefficient: f64,
    /// Mean sinkage over the wheels and per wheel (m).
    pub sinkage_mean_m: f64,
    pub sinkage_m: Vec<(String, f64)>,
    pub rut_depth_m: Vec<(String, f64)>,
    /// Drive torque per drive joint: (joint, mean, peak, rms) (N·m).
    pub drive_torque_nm: Vec<(String, f64, f64, f64)>,
    pub drive_power_w: f64,
    pub traction_efficiency: Option<f64>,
    pub wheel_surface_speed_ms: f64,
    pub tether_speed_ms: f64,
    pub complete: bool,
    pub finding: Option<String>,
    pub wall_s: f64,
    /// The runs behind the pull: 1, or `drawbar --repeat N`'s N runs of the same slip, each
    /// with the rig's speed moved by k × [`REPEAT_SPEED_STEP`] (k = 0 … N − 1).
    pub repeats: usize,
    /// The pull of each run (N), and their sample standard deviation (N; NaN for one run).
    pub drawbar_pull_n_runs: Vec<f64>,
    pub drawbar_pull_n_run_sd: f64,
}

/// The relative change of the rig's speed from one repeated run to the next (`drawbar
/// --repeat`): far too small to change the pull by itself (the soil law is rate-independent
/// but for its damping), enough to start a whole rover on another trajectory.
pub const REPEAT_SPEED_STEP: f64 = 2.5e-4;

impl DrawbarPoint {
    /// The point of `outs`, the runs of one slip (the first unperturbed): the pull, its
    /// coefficient and its standard error are over the runs (the mean, and the standard
    /// error of the mean from the runs' spread, which holds the rover's switching between
    /// vibration states that one run's time average cannot show); every other figure is
    /// the first run's. One run gives [`DrawbarPoint::from_outcome`].
    pub fn over_runs(slip: f64, model: &Model, outs: &[Outcome]) -> DrawbarPoint {
        let runs: Vec<DrawbarPoint> = outs
            .iter()
            .map(|o| DrawbarPoint::from_outcome(slip, model, o))
            .collect();
        let mut p = runs[0].clone();
        if runs.len() < 2 {
            return p;
        }
        let n = runs.len() as f64;
        let dp: Vec<f64> = runs.iter().map(|r| r.drawbar_pull_n).collect();
        let mean = dp.iter().sum::<f64>() / n;
        let sd = (dp.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        p.drawbar_pull_n = mean;
        p.drawbar_pull_coefficient =
            runs.iter().map(|r| r.drawbar_pull_coefficient).sum::<f64>() / n;
        p.drawbar_pull_n_stderr = sd / n.sqrt();
        p.drawbar_pull_n_run_sd = sd;
        p.drawbar_pull_n_runs = dp;
        p.repeats = runs.len();
        p.complete = runs.iter().all(|r| r.complete);
        p.finding = runs.iter().find_map(|r| r.finding.clone());
        p.wall_s = runs.iter().map(|r| r.wall_s).sum();
        p
    }

    /// The point of a tether run at `slip`.
    pub fn from_outcome(slip: f64, model: &Model, out: &Outcome) -> DrawbarPoint {
        let m = |k: &str| out.metrics.get(k).copied().unwrap_or(f64::NAN);
        let stat = |k: &str| out.stats.get(k);
        let sinkage: Vec<(String, f64)> = model
            .wheels
            .iter()
            .map(|w| (w.name.clone(), m(&format!("sinkage_m.{}", w.name))))
            .collect();
        DrawbarPoint {
            slip,
            drawbar_pull_n: m("drawbar_pull_n"),
            drawbar_pull_n_stderr: stat("drawbar_pull_n").map_or(f64::NAN, |s| s.stderr),
            drawbar_pull_coefficient: m("drawbar_pull_coefficient"),
            sinkage_mean_m: sinkage.iter().map(|(_, z)| z).sum::<f64>()
                / sinkage.len().max(1) as f64,
            sinkage_m: sinkage,
            rut_depth_m: model
                .wheels
                .iter()
                .map(|w| (w.name.clone(), m(&format!("rut_depth_m.{}", w.name))))
                .collect(),
            drive_torque_nm: model
                .drives
                .iter()
                .filter(|d| d.role == crate::design::DriveRole::Drive)
                .map(|d| {
                    let s = stat(&format!("drive_torque_nm.{}", d.name));
                    (
                        d.name.clone(),
                        s.map_or(f64::NAN, |s| s.mean),
                        s.map_or(f64::NAN, |s| s.peak),
                        s.map_or(f64::NAN, |s| s.rms),
                    )
                })
                .collect(),
            drive_power_w: m("drive_power_w"),
            traction_efficiency: out.metrics.get("traction_efficiency").copied(),
            wheel_surface_speed_ms: m("wheel_surface_speed_ms"),
            tether_speed_ms: m("tether_speed_ms"),
            complete: out.complete() && out.finding.is_none(),
            finding: out
                .finding
                .as_ref()
                .map(|f| format!("{} at {:.2} s: {}", f.kind, f.time, f.cause))
                .or_else(|| out.failure.as_ref().map(|f| f.cause.clone())),
            wall_s: out.wall_s,
            repeats: 1,
            drawbar_pull_n_runs: vec![m("drawbar_pull_n")],
            drawbar_pull_n_run_sd: f64::NAN,
        }
    }
}

/// The drawbar-pull curve as CSV: slip, DP, its standard error, DP/W, efficiency, power,
/// then sinkage and mean drive torque per wheel (columns named after the metrics).
pub fn drawbar_csv(points: &[DrawbarPoint]) -> String {
    let mut s = String::from(
        "slip,drawbar_pull_n,drawbar_pull_n_stderr,drawbar_pull_coefficient,traction_efficiency,\
         drive_power_w,sinkage_mean_m,repeats,drawbar_pull_n_run_sd",
    );
    if let Some(p) = points.first() {
        for (w, _) in &p.sinkage_m {
            s.push_str(&format!(",sinkage_m.{w}"));
        }
        for (w, _) in &p.rut_depth_m {
            s.push_str(&format!(",rut_depth_m.{w}"));
        }
        for (d, ..) in &p.drive_torque_nm {
            s.push_str(&format!(",drive_torque_nm.{d}"));
        }
    }
    s.push_str(",complete\n");
    for p in points {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{}",
            p.slip,
            p.drawbar_pull_n,
            p.drawbar_pull_n_stderr,
            p.drawbar_pull_coefficient,
            p.traction_efficiency.unwrap_or(f64::NAN),
            p.drive_power_w,
            p.sinkage_mean_m,
            p.repeats,
            p.drawbar_pull_n_run_sd
        ));
        for (_, z) in &p.sinkage_m {
            s.push_str(&format!(",{z}"));
        }
        for (_, z) in &p.rut_depth_m {
            s.push_str(&format!(",{z}"));
        }
        for (_, mean, ..) in &p.drive_torque_nm {
            s.push_str(&format!(",{mean}"));
        }
        s.push_str(&format!(",{}\n", p.complete as u8));
    }
    s
}

/// Drawbar pull coefficient against slip (± standard error), with the mean sinkage on the
/// right axis.
pub fn drawbar_plot(title: &str, points: &[DrawbarPoint]) -> String {
    let x: Vec<f64> = points.iter().map(|p| p.slip).collect();
    LinePlot {
        title: title.into(),
        x_label: "slip s = 1 − v_tether / (ω r_ref)".into(),
        y_label: "drawbar pull coefficient DP / W".into(),
        y2_label: Some("mean sinkage (mm)".into()),
        lines: vec![
            Line {
                name: "DP / W".into(),
                x: x.clone(),
                y: points.iter().map(|p| p.drawbar_pull_coefficient).collect(),
                err: Some(
                    points
                        .iter()
                        .map(|p| {
                            let w = p.drawbar_pull_n / p.drawbar_pull_coefficient;
                            if w.is_finite() && w != 0.0 {
                                (p.drawbar_pull_n_stderr / w).abs()
                            } else {
                                0.0
                            }
                        })
                        .collect(),
                ),
                markers: true,
                ..Line::default()
            },
            Line {
                name: "mean sinkage".into(),
                x,
                y: points.iter().map(|p| 1e3 * p.sinkage_mean_m).collect(),
                right: true,
                markers: true,
                dashed: true,
                ..Line::default()
            },
        ],
    }
    .to_svg()
}

/// Sinkage of every wheel against slip.
pub fn sinkage_vs_slip_plot(title: &str, points: &[DrawbarPoint]) -> String {
    let x: Vec<f64> = points.iter().map(|p| p.slip).collect();
    let wheels: Vec<String> = points
        .first()
        .map(|p| p.sinkage_m.iter().map(|(w, _)| w.clone()).collect())
        .unwrap_or_default();
    LinePlot {
        title: title.into(),
        x_label: "slip".into(),
        y_label: "sinkage (mm)".into(),
        y2_label: None,
        lines: wheels
            .iter()
            .enumerate()
            .map(|(k, w)| Line {
                name: w.clone(),
                x: x.clone(),
                y: points.iter().map(|p| 1e3 * p.sinkage_m[k].1).collect(),
                markers: true,
                ..Line::default()
            })
            .collect(),
    }
    .to_svg()
}

/// Channels `prefix.<name>` of a series over time (scaled), one line each.
pub fn time_plot(
    title: &str,
    y_label: &str,
    series: &Series,
    prefix: &str,
    names: &[String],
    scale: f64,
) -> String {
    let t = series.column("time").unwrap_or_default();
    LinePlot {
        title: title.into(),
        x_label: "time (s)".into(),
        y_label: y_label.into(),
        y2_label: None,
        lines: names
            .iter()
            .filter_map(|n| {
                let y = series.column(&format!("{prefix}.{n}"))?;
                Some(Line {
                    name: n.clone(),
                    x: t.clone(),
                    y: y.iter().map(|v| v * scale).collect(),
                    ..Line::default()
                })
            })
            .collect(),
    }
    .to_svg()
}

/// Write one run's files into `dir` with a file-name stem: `<stem>.csv` (series, `.incomplete`
/// when the run did not finish), `<stem>_torque.svg` (drive torque per drive joint over time),
/// `<stem>_sinkage.svg` (sinkage per wheel over time), and on soil `<stem>_soil.vtk` and
/// `<stem>_soil.svg` (the deformed soil).
pub fn write_run(
    dir: &Path,
    stem: &str,
    title: &str,
    model: &Model,
    out: &Outcome,
    seed_names: bool,
) -> Result<(), Error> {
    let csv = if out.complete() {
        format!("{stem}.csv")
    } else {
        format!("{stem}.incomplete.csv")
    };
    write_atomic(
        &dir.join(csv),
        series_csv(&out.series, model, seed_names).as_bytes(),
    )?;
    let drives: Vec<String> = model
        .drives
        .iter()
        .filter(|d| d.role == crate::design::DriveRole::Drive)
        .map(|d| d.name.clone())
        .collect();
    write_atomic(
        &dir.join(format!("{stem}_torque.svg")),
        time_plot(
            &format!("{title}: drive torque"),
            "drive torque (N·m)",
            &out.series,
            "drive_torque_nm",
            &drives,
            1.0,
        )
        .as_bytes(),
    )?;
    let steering: Vec<String> = model
        .drives
        .iter()
        .filter(|d| d.role == crate::design::DriveRole::Steering)
        .map(|d| d.name.clone())
        .collect();
    if !steering.is_empty() {
        write_atomic(
            &dir.join(format!("{stem}_steering.svg")),
            time_plot(
                &format!("{title}: steering torque"),
                "steering torque (N·m)",
                &out.series,
                "drive_torque_nm",
                &steering,
                1.0,
            )
            .as_bytes(),
        )?;
    }
    let wheels: Vec<String> = model.wheels.iter().map(|w| w.name.clone()).collect();
    write_atomic(
        &dir.join(format!("{stem}_sinkage.svg")),
        time_plot(
            &format!("{title}: sinkage"),
            "sinkage (mm)",
            &out.series,
            "sinkage_m",
            &wheels,
            1e3,
        )
        .as_bytes(),
    )?;
    if let Some(grid) = &out.soil {
        super::soil::write_vtk(grid, &dir.join(format!("{stem}_soil.vtk")))?;
        super::soil::write_top_view(grid, &dir.join(format!("{stem}_soil.svg")))?;
    }
    Ok(())
}
