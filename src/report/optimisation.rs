//! The optimisation report: `report.md` (with its SVG figures) and a self-contained
//! `report.html` — the run in brief, the best design against the baseline (variables, terms,
//! constraints, the metrics of every scene), convergence, drawbar pull vs slip where the
//! scenes sweep slip, the finalists' re-evaluation, the one-at-a-time sensitivity around the
//! optimum, and the failures.

use std::path::{Path, PathBuf};

use super::page::Page;
use super::plot::Plot;
use crate::error::Error;
use crate::optimise::driver::{RunResult, Scored, concept_name};
use crate::optimise::evaluate::SceneMetrics;
use crate::optimise::objective::ProblemKind;
use crate::scene::RigKind;

/// Four significant digits, `—` for what does not exist.
fn f(x: f64) -> String {
    if x.is_nan() {
        "—".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf".into() } else { "-inf".into() }
    } else if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e5) {
        format!("{x:.4e}")
    } else {
        let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 8) as usize;
        format!("{x:.digits$}")
    }
}

/// A variable's value: whole numbers as such.
fn value(integer: bool, x: f64) -> String {
    if integer && x.is_finite() {
        format!("{}", x.round() as i64)
    } else {
        f(x)
    }
}

/// Build the report page of a run.
pub fn page(result: &RunResult) -> Result<Page, Error> {
    let obj = &result.objective;
    let mut p = Page::new(&format!("Optimisation: {}", obj.name));
    if let Some(d) = &obj.description {
        p.paragraph(d.clone());
    }
    p.paragraph(format!(
        "Solver {} (seed {}, population {}, budget {} evaluations) on {} thread(s): {} evaluations \
         in {} generations ({} simulated, {} from the cache, {} failed), {} more for the baseline, \
         finalists and sensitivity. Search {:.1} s, {:.2} evaluations/s; whole run {:.1} s. {}.",
        result.solver.name(),
        result.seed,
        result.population,
        result.budget,
        result.threads,
        result.evaluations(),
        result.generations,
        result.simulated(),
        result.records.iter().filter(|r| r.cached).count(),
        result.failed(),
        result.final_evaluations,
        result.search_wall_s,
        result.evaluations_per_s(),
        result.wall_s,
        result.termination
    ));
    p.list(result.notes.clone());

    // the best design against the baseline
    p.heading(2, "Best design");
    let best = result.best.as_ref();
    // the baseline at the best design's settings (the finalists')
    let base = result.final_baseline.as_ref().or(result.baseline.as_ref());
    if let Some(b) = best {
        if obj.concept_variable {
            p.paragraph(format!(
                "Concept: {}.",
                concept_name(obj, b.evaluation.concept)
            ));
        }
        let rows = obj
            .space
            .variables
            .iter()
            .enumerate()
            .map(|(i, v)| {
                vec![
                    v.name.clone(),
                    match (v.key.is_empty(), obj.concept_variable && i == 0) {
                        (true, true) => "(concept)".into(),
                        (true, false) => "—".into(),
                        (false, _) => v.key.clone(),
                    },
                    base.map_or("—".into(), |s| value(v.integer, s.point.values[i])),
                    value(v.integer, b.point.values[i]),
                    f(v.min),
                    f(v.max),
                    match (v.integer, v.step) {
                        (true, _) => "integer".into(),
                        (false, Some(s)) => format!("step {}", f(s)),
                        _ => "continuous".into(),
                    },
                ]
            })
            .collect();
        p.table(
            ["variable", "key", "baseline", "best", "min", "max", "kind"]
                .map(String::from)
                .to_vec(),
            rows,
        );
        if !result.baseline_midpoints.is_empty() {
            p.paragraph(format!(
                "The baseline design has no value for {}: its column shows the midpoint.",
                result.baseline_midpoints.join(", ")
            ));
        }
        let mut rows: Vec<Vec<String>> = obj
            .terms
            .iter()
            .enumerate()
            .map(|(k, t)| {
                vec![
                    t.name.clone(),
                    format!(
                        "{} × {}{}",
                        if t.maximise { "maximise" } else { "minimise" },
                        f(t.weight),
                        if t.relative { " (÷ baseline)" } else { "" }
                    ),
                    base.map_or("—".into(), |s| f(s.evaluation.terms[k])),
                    f(b.evaluation.terms[k]),
                ]
            })
            .collect();
        for (k, c) in obj.constraints.iter().enumerate() {
            let limit = match (c.min, c.max) {
                (Some(lo), None) => format!("≥ {}", f(lo)),
                (None, Some(hi)) => format!("≤ {}", f(hi)),
                (Some(lo), Some(hi)) => format!("in [{}, {}]", f(lo), f(hi)),
                _ => String::new(),
            };
            let show = |s: &Scored| {
                format!(
                    "{} (penalty {})",
                    f(s.evaluation.constraints[k]),
                    f(s.evaluation.penalties[k])
                )
            };
            rows.push(vec![
                format!("constraint {}", c.name),
                format!("{limit}, penalty {} per unit", f(c.penalty)),
                base.map_or("—".into(), show),
                show(b),
            ]);
        }
        rows.push(vec![
            "objective".into(),
            "minimised".into(),
            base.map_or("—".into(), |s| f(s.evaluation.objective)),
            f(b.evaluation.objective),
        ]);
        p.table(
            ["term", "goal", "baseline", "best"]
                .map(String::from)
                .to_vec(),
            rows,
        );
    } else {
        p.paragraph("No design without failure was found.");
    }

    // every scene's metrics
    if let ProblemKind::Simulation { scenes, .. } = &obj.problem {
        p.heading(2, "Best vs baseline on each scene");
        let header = [
            "scene",
            "design",
            "DP/W",
            "DP N",
            "sinkage m",
            "sinkage/r_ref",
            "slip",
            "wheel load N",
            "torque mean N·m",
            "torque peak N·m",
            "torque rms N·m",
            "peak/(W r)",
            "power W",
            "wall s",
        ]
        .map(String::from)
        .to_vec();
        let mut rows = Vec::new();
        for (s, entry) in scenes.iter().enumerate() {
            for (label, scored) in [("baseline", base), ("best", best)] {
                let Some(sc) = scored else { continue };
                let Some(r) = sc.evaluation.scenes.get(s) else {
                    continue;
                };
                let m = r.metrics.clone().unwrap_or_else(|| SceneMetrics {
                    drawbar_pull_coefficient: f64::NAN,
                    ..SceneMetrics::default()
                });
                rows.push(vec![
                    entry.name.clone(),
                    match &r.failure {
                        Some(fl) => format!("{label} (failed: {fl})"),
                        None => label.into(),
                    },
                    f(m.drawbar_pull_coefficient),
                    f(m.drawbar_pull_n),
                    f(m.sinkage_m),
                    f(m.sinkage_ratio),
                    f(m.slip),
                    f(m.wheel_load_n),
                    f(m.torque_mean_nm),
                    f(m.torque_peak_nm),
                    f(m.torque_rms_nm),
                    f(m.peak_torque_ratio),
                    f(m.power_w),
                    f(r.wall_s),
                ]);
            }
        }
        p.table(header, rows);
        if !result.finalists.is_empty() && !obj.finalists.set.is_empty() {
            p.paragraph(format!(
                "Both rows are evaluations with the finalists' settings ({}); the search ran \
                 without them, and its objective values differ (see the finalists).",
                obj.finalists.set.join(", ")
            ));
        }

        // drawbar pull vs slip where the scenes sweep it
        let carriage: Vec<usize> = (0..scenes.len())
            .filter(|&s| scenes[s].scene.rig.kind == RigKind::Carriage)
            .collect();
        let mut slips: Vec<f64> = carriage.iter().map(|&s| scenes[s].scene.rig.slip).collect();
        slips.sort_by(f64::total_cmp);
        slips.dedup();
        if slips.len() >= 2 {
            let mut plot = Plot::new("Drawbar pull vs slip", "slip", "DP/W");
            for (label, scored) in [("baseline", base), ("best", best)] {
                let Some(sc) = scored else { continue };
                let mut pts: Vec<(f64, f64)> = carriage
                    .iter()
                    .filter_map(|&s| {
                        sc.evaluation.scenes.get(s).and_then(|r| {
                            r.metrics
                                .as_ref()
                                .map(|m| (scenes[s].scene.rig.slip, m.drawbar_pull_coefficient))
                        })
                    })
                    .collect();
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                plot = plot.line_points(label, pts);
            }
            p.figure(
                "dp-slip.svg",
                plot.to_svg()?,
                "Drawbar-pull coefficient against slip, baseline and best design",
            );
        }
    }

    // convergence
    p.heading(2, "Convergence");
    let mut running = f64::INFINITY;
    let mut best_pts = Vec::new();
    let mut all = Vec::new();
    for r in &result.records {
        let x = r.evaluation as f64 + 1.0;
        if r.objective.is_finite() {
            all.push((x, r.objective));
        }
        if r.objective < running {
            running = r.objective;
        }
        if running.is_finite() {
            best_pts.push((x, running));
        }
    }
    let plot = Plot::new("Convergence", "evaluation", "objective (minimised)")
        .points("each evaluation", all)
        .steps("best so far", best_pts);
    p.figure(
        "convergence.svg",
        plot.to_svg()?,
        "Objective of every evaluation and the best so far (failures, scored +inf, are not drawn)",
    );

    // finalists
    if !result.finalists.is_empty() {
        p.heading(2, "Finalists, re-evaluated");
        let rows = result
            .finalists
            .iter()
            .enumerate()
            .map(|(k, fi)| {
                let vals: Vec<String> = obj
                    .space
                    .variables
                    .iter()
                    .zip(&fi.scored.point.values)
                    .map(|(v, &x)| format!("{} = {}", v.name, value(v.integer, x)))
                    .collect();
                vec![
                    (k + 1).to_string(),
                    fi.record.to_string(),
                    vals.join(", "),
                    f(fi.search_objective),
                    f(fi.scored.evaluation.objective),
                    if fi.reproduced {
                        "yes".into()
                    } else {
                        "no".into()
                    },
                ]
            })
            .collect();
        p.table(
            [
                "rank",
                "evaluation",
                "variables",
                "search objective",
                "re-evaluated",
                "bit-identical",
            ]
            .map(String::from)
            .to_vec(),
            rows,
        );
        if let Some(rr) = &result.reranking {
            let fine: Vec<String> = rr.fine_rank.iter().map(usize::to_string).collect();
            p.paragraph(format!(
                "Multi-fidelity: the search screened at its scenes' fidelity, the finalists were                  re-ranked with {}. In search order their ranks after re-evaluation are {}: {}.",
                if obj.finalists.set.is_empty() {
                    "the same settings".to_string()
                } else {
                    obj.finalists.set.join(", ")
                },
                fine.join(", "),
                rr.summary()
            ));
        }
    }

    // sensitivity
    if let (Some(b), false) = (best, result.sensitivity.is_empty()) {
        p.heading(2, "Sensitivity around the optimum");
        p.paragraph(format!(
            "One variable at a time, ±{} of its range (discrete variables: whole levels), evaluated \
             as the finalists were. The slope is Δobjective per unit of the variable.",
            f(obj.sensitivity.step)
        ));
        let j0 = b.evaluation.objective;
        let mut rows = Vec::new();
        let mut plot = Plot::new(
            "Objective around the optimum",
            "offset from the optimum (fraction of the range)",
            "objective",
        );
        for (i, v) in obj.space.variables.iter().enumerate() {
            let mut pts: Vec<(f64, f64)> = vec![(0.0, j0)];
            for s in result.sensitivity.iter().filter(|s| s.variable == i) {
                let dx = s.value - b.point.values[i];
                rows.push(vec![
                    v.name.clone(),
                    value(v.integer, s.value),
                    f(dx),
                    f(s.objective),
                    f(s.objective - j0),
                    if dx != 0.0 {
                        f((s.objective - j0) / dx)
                    } else {
                        "—".into()
                    },
                    s.failure.clone().unwrap_or_default(),
                ]);
                pts.push((s.offset_u, s.objective));
            }
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            plot = plot.line_points(&v.name, pts);
        }
        p.table(
            [
                "variable",
                "value",
                "Δ value",
                "objective",
                "Δ objective",
                "slope",
                "failure",
            ]
            .map(String::from)
            .to_vec(),
            rows,
        );
        p.figure(
            "sensitivity.svg",
            plot.to_svg()?,
            "Objective against a one-at-a-time change of each variable (0: the optimum)",
        );
    }

    // failures
    let failures: Vec<String> = result
        .records
        .iter()
        .filter_map(|r| {
            r.failure
                .as_ref()
                .filter(|_| !r.cached)
                .map(|m| format!("evaluation {}: {m}", r.evaluation))
        })
        .collect();
    p.heading(2, "Failures");
    if failures.is_empty() {
        p.paragraph("None: every evaluation completed.");
    } else {
        p.paragraph(format!(
            "{} evaluations failed and scored +inf (the search went on without them){}:",
            result.failed(),
            if failures.len() > 10 {
                "; the first ten"
            } else {
                ""
            }
        ));
        p.list(failures.into_iter().take(10).collect());
    }
    p.heading(2, "Files");
    let mut files: Vec<String> = result
        .files
        .iter()
        .map(|f| {
            f.file_name().map_or_else(
                || f.display().to_string(),
                |n| n.to_string_lossy().into_owned(),
            )
        })
        .collect();
    files.extend(p.figures().iter().map(|(n, _)| n.to_string()));
    files.extend(["report.md", "report.html", "result.json"].map(String::from));
    p.list(files);
    Ok(p)
}

/// Write `report.md`, its figures, and `report.html` into `dir`.
pub fn write_report(result: &RunResult, dir: &Path) -> Result<Vec<PathBuf>, Error> {
    page(result)?.write(dir)
}
