//! The analytic fidelity (`fidelity.preset = "analytic"`, issue 11): a quasi-static
//! per-wheel Wong–Reece model (Wong & Reece 1967; Wong, "Theory of Ground Vehicles", ch. 2;
//! [`crate::contact::analytic::wong_reece_quick`]) on the static wheel loads, with no time
//! stepping, for screening designs in microseconds. A plate takes Bekker's closed form
//! z = (p / (k_c/b + k_phi))^(1/n).
//!
//! What it leaves out, against the SCM: the pressure distribution γ, the elastic unloading
//! and rear contact, soil flow (bulldozing), the load transfer of a moving rover, multi-pass,
//! grousers (the wheel is a smooth cylinder at r_ref), flexible rims. Where the scene turns
//! empirical slip-sinkage on, the exponent is n₀ + n₁ max(s, 0) as in the SCM. Wheel loads:
//! the rig's load on a test bed; the static loads of the design on flat ground (the
//! minimum-norm solution where indeterminate) on a rover, at the scene's gravity. Slip: the
//! rig's on the carriage, 0 on a rover. `regolith converge` reports its error against the
//! extrapolated SCM values.

use std::collections::BTreeMap;
use std::time::Instant;

use super::converge::Convergence;
use super::probes::{Series, Stat};
use super::sim::{Counters, SimOptions};
use super::{Outcome, Preset, RigKind, Scene, Simulation, SlipSinkage};
use crate::contact::analytic::{WheelCase, wong_reece_quick};
use crate::design::{DriveRole, PlateShape};
use crate::error::Error;
use crate::model::Model;

/// Run a scene at its fidelity: the analytic model for `preset = "analytic"`, else the
/// simulation.
pub fn run_scene(model: &Model, scene: &Scene, options: SimOptions) -> Result<Outcome, Error> {
    if scene.fidelity.preset == Preset::Analytic {
        outcome(model, scene)
    } else {
        Ok(Simulation::new(model, scene, options)?.run())
    }
}

fn stat(v: f64) -> Stat {
    Stat {
        mean: v,
        stderr: 0.0,
        peak: v.abs(),
        rms: v.abs(),
        min: v,
        max: v,
    }
}

/// The analytic model's metrics (DESIGN.md §9 names) as an outcome with no steps.
pub fn outcome(model: &Model, scene: &Scene) -> Result<Outcome, Error> {
    let t0 = Instant::now();
    let metrics = evaluate(model, scene)?;
    let wall_s = t0.elapsed().as_secs_f64();
    let stats: BTreeMap<String, Stat> =
        metrics.iter().map(|(k, &v)| (k.clone(), stat(v))).collect();
    let mut m = metrics;
    m.insert("wall_s".into(), wall_s);
    m.insert("steps".into(), 0.0);
    Ok(Outcome {
        metrics: m,
        stats,
        series: Series::new(vec!["time".into()]),
        counters: Counters::default(),
        warnings: vec![
            "analytic fidelity: quasi-static Wong–Reece per wheel on the static loads (no \
             γ, soil flow but for the bulldozing wedge of `scm.bulldozing`, grousers, load \
             transfer or multi-pass); screening only"
                .into(),
        ],
        wall_s,
        dt: 0.0,
        duration: 0.0,
        window: [0.0, 0.0],
        failure: None,
        finding: None,
        contact_counters: Vec::new(),
        soil: None,
    })
}

/// The analytic metrics of a scene.
pub fn evaluate(model: &Model, scene: &Scene) -> Result<BTreeMap<String, f64>, Error> {
    let soil = scene.soil().ok_or_else(|| {
        Error::Invalid(format!(
            "the analytic fidelity models soft soil; scene {} has hard ground",
            scene.name
        ))
    })?;
    let g = scene.gravity;
    let mut out = BTreeMap::new();
    // a plate: Bekker's closed form
    if model.wheels.is_empty() {
        let shape = match (scene.plate.radius, scene.plate.length, scene.plate.width) {
            (Some(radius), _, _) => Some(PlateShape::Circle { radius }),
            (None, Some(length), Some(width)) => Some(PlateShape::Rectangle { length, width }),
            _ => model.plate.map(|p| p.shape),
        }
        .ok_or_else(|| Error::Invalid("the analytic fidelity needs wheels or a plate".into()))?;
        let (area, b) = match shape {
            PlateShape::Circle { radius } => (std::f64::consts::PI * radius * radius, radius),
            PlateShape::Rectangle { length, width } => {
                (length * width, length * width / (length + width))
            }
        };
        let w = super::soil::reference_load(model, scene);
        let k = soil.bekker_k(b);
        if k <= 0.0 {
            return Err(Error::Invalid(format!(
                "k_c/b + k_phi = {k} ≤ 0 for the plate: no Bekker sinkage"
            )));
        }
        out.insert(
            "sinkage_m.plate".into(),
            ((w / area) / k).powf(1.0 / soil.n),
        );
        out.insert("load_n.plate".into(), w);
        return Ok(out);
    }
    let (loads, slip) = match scene.rig.kind {
        RigKind::Carriage | RigKind::FreeCarriage => (
            vec![super::soil::reference_load(model, scene); model.wheels.len()],
            scene.rig.slip,
        ),
        _ => (
            crate::model::statics::static_wheel_loads(model, g)?
                .per_wheel
                .iter()
                .map(|(_, l)| *l)
                .collect(),
            0.0,
        ),
    };
    let n_exp = if scene.scm.slip_sinkage == SlipSinkage::Empirical {
        soil.n + soil.slip_sinkage_n1 * slip.max(0.0)
    } else {
        soil.n
    };
    // `scm.bulldozing`: Rankine's passive wedge on each wheel's front, b F'(z) at the sinkage
    // (the SCM's front height on fresh soil), with γ = ρ g cos β
    let wedge = scene.scm.bulldozing.then(|| {
        crate::contact::scm::side_wall::Rankine::new(
            soil,
            soil.density * g * scene.terrain.slope.cos(),
        )
    });
    let (mut dp_total, mut weight) = (0.0, 0.0);
    let mut torque = vec![0.0; model.wheels.len()];
    for (k, w) in model.wheels.iter().enumerate() {
        let case = WheelCase {
            radius: w.params.r_ref,
            width: w.params.width,
            bekker_width: w.params.width,
            load: loads[k].max(0.0),
            slip,
        };
        let st = wong_reece_quick(soil, &case, n_exp);
        out.insert(format!("sinkage_m.{}", w.name), st.sinkage);
        out.insert(format!("wheel_load_n.{}", w.name), loads[k]);
        out.insert(format!("slip.{}", w.name), slip);
        let bulldozing = wedge.map_or(0.0, |r| case.width * r.per_length(st.sinkage).0);
        if wedge.is_some() {
            out.insert(format!("bulldozing_resistance_n.{}", w.name), bulldozing);
        }
        dp_total += st.drawbar_pull - bulldozing;
        weight += loads[k];
        torque[k] = st.torque;
    }
    for d in &model.drives {
        let t = match (d.role, model.wheels.iter().position(|w| w.dof == d.dof)) {
            (DriveRole::Drive, Some(k)) => torque[k],
            _ => 0.0,
        };
        out.insert(format!("drive_torque_nm.{}", d.name), t);
    }
    if matches!(scene.rig.kind, RigKind::Carriage) {
        out.insert("drawbar_pull_n".into(), dp_total);
        out.insert(
            "drawbar_pull_coefficient".into(),
            if weight > 0.0 { dp_total / weight } else { 0.0 },
        );
    }
    Ok(out)
}

/// Add the analytic model's values and its error against the extrapolated SCM values to a
/// study (where the scene is on soil), with the wall time of one evaluation (the mean of 200).
pub fn attach(model: &Model, scene: &Scene, study: &mut Convergence) {
    let Ok(values) = evaluate(model, scene) else {
        return;
    };
    let reps = 200;
    let t0 = Instant::now();
    for _ in 0..reps {
        std::hint::black_box(evaluate(model, scene).ok());
    }
    study.analytic_wall_s = Some(t0.elapsed().as_secs_f64() / reps as f64);
    for m in &mut study.metrics {
        if let (Some(&a), Some(r)) = (values.get(&m.name), &m.richardson) {
            m.analytic = Some(a);
            m.analytic_error = Some((a - r.extrapolated).abs());
        }
    }
}
