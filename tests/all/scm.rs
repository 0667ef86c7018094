//! Soil Contact Model, part 1, against closed forms: plate sinkage (circular, rectangular,
//! step load), the rigid wheel at rest, the towed wheel, node-fixed shear, drawbar pull vs
//! slip against the model's own front-half integrals, γ, and first touch on fitted soils.
//! Closed-form checks run with soil flow and erosion off and say which unloading stiffness
//! they use.

use std::path::Path;

use regolith::contact::analytic::{
    ShearKinematics, WheelCase, scm_front_half, shear_displacement, wong_reece,
};
use regolith::contact::scm::patch::Patch;
use regolith::contact::scm::pressure::{GammaScratch, gamma_exponent, gamma_patch};
use regolith::contact::scm::raster::Window;
use regolith::design::Design;
use regolith::model::Model;
use regolith::scene::sim::SimOptions;
use regolith::scene::{Outcome, Scene, Simulation};

use crate::support::{assert_abs, assert_rel, repo_path};

fn design(name: &str) -> Design {
    Design::load(&repo_path(&format!("designs/{name}/{name}.toml"))).unwrap()
}

/// Run a scene given as text to its end; `inspect` sees the simulation before it finishes.
fn run(model: &Model, scene_text: &str, mut inspect: impl FnMut(&Simulation)) -> Outcome {
    let scene = Scene::from_text(Path::new("inline-scene.toml"), scene_text).unwrap();
    let mut sim = Simulation::new(model, &scene, SimOptions::default()).unwrap();
    let n = (sim.timing.duration / sim.dt).round() as usize;
    for _ in 0..n {
        if sim.step().is_err() {
            break;
        }
    }
    inspect(&sim);
    let out = sim.finish();
    assert!(out.complete(), "the run failed: {:?}", out.failure);
    out
}

fn mean(out: &Outcome, name: &str) -> f64 {
    out.metrics.get(name).copied().unwrap_or_else(|| {
        panic!(
            "no metric {name}; have {:?}",
            out.metrics.keys().collect::<Vec<_>>()
        )
    })
}

/// Γ by Lanczos (g = 7, n = 9), for the rigid-wheel closed form.
fn gamma_fn(x: f64) -> f64 {
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + 7.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    (2.0 * std::f64::consts::PI).sqrt() * t.powf(x + 0.5) * (-t).exp() * a
}

const CLOSED_FORM_SCM: &str = r#"
[scm]
pressure_distribution = "uniform"
soil_flow = false
erosion = false
slip_sinkage = "off"
"#;

fn plate_scene(soil: &str, shape: &str, load: f64, rig: &str, extra: &str) -> String {
    format!(
        r#"
gravity = 9.81
duration = 1.8
window = [1.5, 1.8]
[terrain]
soil = {soil}
[rig]
kind = "{rig}"
load = {load}
settle = 1.5
[plate]
{shape}
{extra}
{CLOSED_FORM_SCM}
"#
    )
}

#[test]
fn plate_sinkage_matches_bekker_closed_form() {
    // derived unloading stiffness (20 max(n, 1) k z_s^(n−1)); the load ramps over 1.5 s,
    // more than 20 natural periods of the 0.5 kg slide; h = r/20
    let model = Model::compile(&design("plate")).unwrap();
    for soil in ["lunar-nominal", "dry-sand", "mss-d"] {
        let s = regolith::terrain::lookup(soil).unwrap();
        for r in [0.05, 0.1] {
            let text = plate_scene(
                &format!("\"{soil}\""),
                &format!("radius = {r}"),
                150.0,
                "plate",
                "",
            );
            let out = run(&model, &text, |_| {});
            let w = mean(&out, "load_n.plate");
            let p = w / (std::f64::consts::PI * r * r);
            let reference = (p / (s.k_c / r + s.k_phi)).powf(1.0 / s.n);
            assert_rel(
                &format!("plate sinkage, {soil}, r = {r} m (m)"),
                mean(&out, "sinkage_m.plate"),
                reference,
                0.02,
            );
        }
    }
}

#[test]
fn rectangular_plate_sinkage_uses_b_eff_of_its_area_and_contour() {
    let model = Model::compile(&design("plate")).unwrap();
    let (a, b) = (0.2, 0.1);
    for soil in ["lunar-nominal", "mss-d"] {
        let s = regolith::terrain::lookup(soil).unwrap();
        let text = plate_scene(
            &format!("\"{soil}\""),
            &format!("length = {a}\nwidth = {b}"),
            300.0,
            "plate",
            "",
        );
        let out = run(&model, &text, |_| {});
        let w = mean(&out, "load_n.plate");
        let b_eff = 2.0 * a * b / (2.0 * (a + b));
        let reference = (w / (a * b) / (s.k_c / b_eff + s.k_phi)).powf(1.0 / s.n);
        assert_rel(
            &format!("rectangular plate sinkage, {soil}, {a} × {b} m (m)"),
            mean(&out, "sinkage_m.plate"),
            reference,
            0.02,
        );
    }
}

#[test]
fn step_load_sinks_to_n_plus_one_to_the_one_over_n_of_static_and_stays() {
    // purely plastic soil (unloading_stiffness = inf): energy balance W z = ∫ F dz gives
    // z_max = (n + 1)^(1/n) z_static
    let model = Model::compile(&design("plate")).unwrap();
    for base in ["lunar-nominal", "dry-sand"] {
        let s = regolith::terrain::lookup(base).unwrap();
        let r = 0.1;
        let soil = format!("{{ base = \"{base}\", unloading_stiffness = \"inf\" }}");
        let text = plate_scene(&soil, &format!("radius = {r}"), 300.0, "step-load", "")
            .replace("duration = 1.8", "duration = 1.0")
            .replace("window = [1.5, 1.8]", "window = [0.6, 1.0]")
            .replace("settle = 1.5", "settle = 0.0")
            .replace("[scm]", "[fidelity]\ndt = 1e-4\n[scm]");
        let mut peak: f64 = 0.0;
        let out = run(&model, &text, |_| {});
        let series = out.series.column("sinkage_m.plate").unwrap();
        for z in &series {
            peak = peak.max(*z);
        }
        let w = mean(&out, "load_n.plate");
        let p = w / (std::f64::consts::PI * r * r);
        let z_static = (p / (s.k_c / r + s.k_phi)).powf(1.0 / s.n);
        let reference = (s.n + 1.0).powf(1.0 / s.n) * z_static;
        assert_rel(
            &format!("step-load peak sinkage, {base} (m)"),
            peak,
            reference,
            0.03,
        );
        assert_rel(
            &format!("step-load final sinkage stays at the peak, {base} (m)"),
            mean(&out, "sinkage_m.plate"),
            peak,
            0.03,
        );
    }
}

fn wheel_scene(soil: &str, gravity: f64, load: f64, rig: &str, scm: &str) -> String {
    format!(
        r#"
gravity = {gravity}
[terrain]
soil = {soil}
[rig]
kind = "carriage"
load = {load}
{rig}
[fidelity]
grid_spacing = 0.01
{scm}
"#
    )
}

/// Dead load giving a total vertical load W on the single-wheel bed at gravity g.
fn dead_load(model: &Model, w: f64, g: f64) -> f64 {
    let v = model.vertical_dof.unwrap();
    let b = model.dof_body[v];
    let moving: f64 = (0..model.bodies.len())
        .filter(|&i| model.is_ancestor(b, i))
        .map(|i| model.bodies[i].inertial.mass)
        .sum();
    w - moving * g
}

#[test]
fn rigid_wheel_at_rest_matches_the_full_chord_closed_form() {
    // φ = c = 0, γ uniform, derived unloading stiffness: every node yields while the load
    // ramps, so the whole chord carries p = k z(x)^n with z(x) = z − x²/2r
    let model = Model::compile(&design("single-wheel")).unwrap();
    for (base, w) in [("lunar-nominal", 100.0), ("dry-sand", 200.0)] {
        let s = regolith::terrain::lookup(base).unwrap();
        let soil = format!("{{ base = \"{base}\", friction_angle_deg = 0.0, cohesion = 0.0 }}");
        let text = wheel_scene(
            &soil,
            9.81,
            dead_load(&model, w, 9.81),
            "speed = 0.0\nsettle = 1.5\nramp = 0.0",
            CLOSED_FORM_SCM,
        )
        .replace(
            "gravity = 9.81",
            "gravity = 9.81\nduration = 2.0\nwindow = [1.6, 2.0]",
        );
        let mut b_eff = 0.0;
        let out = run(&model, &text, |sim| {
            b_eff = sim.scm().unwrap().object_state(0).b_eff;
        });
        let z = mean(&out, "sinkage_m.wheel");
        let (r, b, n) = (0.25_f64, 0.15, s.n);
        let k = s.k_c / b_eff + s.k_phi;
        let shape = std::f64::consts::PI.sqrt() * gamma_fn(n + 1.0) / gamma_fn(n + 1.5);
        let w_formula = b * k * z.powf(n + 0.5) * (2.0 * r).sqrt() * shape;
        eprintln!(
            "{base}: z = {z:.5} m (z/r = {:.3}), b_eff = {b_eff:.4} m",
            z / r
        );
        assert!(z / r <= 0.06, "z/r = {} exceeds 0.06", z / r);
        assert_rel(
            &format!("rigid wheel at rest, {base}: load from the full-chord closed form (N)"),
            w_formula,
            mean(&out, "wheel_load_n.wheel"),
            0.03,
        );
    }
}

#[test]
fn towed_smooth_wheel_matches_the_front_half_bekker_integrals() {
    // φ = c = 0 and a frictionless interface, γ uniform, unloading_stiffness = inf: only the
    // front half carries load; lunar-nominal, r 0.25 m, b 0.15 m, 62.1 N, lunar gravity:
    // sinkage 10.43 mm and motion resistance 6.77 N (exact integrals with b = 0.15 m)
    let model = Model::compile(&design("single-wheel")).unwrap();
    let g = 1.62;
    let soil = "{ base = \"lunar-nominal\", friction_angle_deg = 0.0, cohesion = 0.0, \
                interface_friction_deg = 0.0, interface_adhesion = 0.0, unloading_stiffness = \"inf\" }";
    let text = wheel_scene(
        soil,
        g,
        dead_load(&model, 62.1, g),
        "speed = 0.1\ntowed = true",
        CLOSED_FORM_SCM,
    );
    let out = run(&model, &text, |_| {});
    assert_rel(
        "towed wheel sinkage (m)",
        mean(&out, "sinkage_m.wheel"),
        0.01043,
        0.05,
    );
    assert_rel(
        "towed wheel motion resistance (N)",
        -mean(&out, "drawbar_pull_n"),
        6.77,
        0.05,
    );
}

#[test]
fn node_shear_displacements_follow_the_node_fixed_janosi_kinematics() {
    // a rigid wheel at s = 0.3 on lunar-nominal (lunar gravity, purely plastic soil, γ
    // uniform): along the patch centre line each node's |j| matches
    // j(θ) = r[(sin θ₁ − sin θ)/(1 − s) − (θ₁ − θ)/2 − (sin 2θ₁ − sin 2θ)/4]
    let model = Model::compile(&design("single-wheel")).unwrap();
    let g = 1.62;
    let soil = "{ base = \"lunar-nominal\", unloading_stiffness = \"inf\" }";
    let text = wheel_scene(
        soil,
        g,
        dead_load(&model, 62.1, g),
        "speed = 0.1\nslip = 0.3",
        CLOSED_FORM_SCM,
    );
    let mut rows: Vec<(f64, f64, f64)> = Vec::new();
    let r = 0.25;
    let _ = run(&model, &text, |sim| {
        let scm = sim.scm().unwrap();
        let wheel = &model.wheels[0];
        let hub = (sim.ws.kin.pose_wb[wheel.body] * wheel.pose_bw)
            .translation
            .vector;
        let z = sim.wheel_sinkage(0);
        let theta1 = (1.0 - z / r).acos();
        let h = scm.grid.spacing();
        let last = (0..=i64::MAX)
            .take(1)
            .map(|_| {
                (-40..40)
                    .map(|di| scm.grid.node((hub.x / h) as i64 + di, 0).stamp)
                    .max()
                    .unwrap_or(0)
            })
            .next()
            .unwrap();
        let i0 = (hub.x / h).floor() as i64 - 20;
        for i in i0..i0 + 40 {
            let node = scm.grid.node(i, 0);
            let x = i as f64 * h - hub.x;
            // front half, in contact in the last step (the purely plastic soil leaves the rear)
            if node.stamp != last || x <= 0.0 || x > r * theta1.sin() {
                continue;
            }
            let theta = (x / r).asin();
            let j = (node.shear[0].powi(2) + node.shear[1].powi(2) + node.shear[2].powi(2)).sqrt();
            let reference = shear_displacement(ShearKinematics::NodeFixed, r, 0.3, theta1, theta);
            rows.push((theta, j, reference));
        }
    });
    let jmax = rows.iter().map(|r| r.2).fold(0.0, f64::max);
    let mut checked = 0;
    for (theta, j, reference) in &rows {
        if *reference < 0.2 * jmax {
            continue;
        }
        assert_rel(
            &format!("node shear at θ = {theta:.4} rad (m)"),
            *j,
            *reference,
            0.05,
        );
        checked += 1;
    }
    assert!(checked >= 4, "only {checked} nodes checked: {rows:?}");
}

#[test]
fn drawbar_pull_vs_slip_matches_the_models_own_front_half_integrals() {
    // lunar-nominal, r 0.25 m, b 0.15 m, 62.1 N, lunar gravity, γ uniform, unloading = inf,
    // flow off; the reference integrates the same laws (node-fixed j, the patch's b_eff), so
    // the shear damping is off: the integrals are quasi-static (with it, the torque at s = 0,
    // where j is small, is 10.5 % above them)
    let model = Model::compile(&design("single-wheel")).unwrap();
    let g = 1.62;
    let w = 62.1;
    let soil_spec =
        "{ base = \"lunar-nominal\", unloading_stiffness = \"inf\", shear_damping = 0 }";
    let soil = regolith::terrain::lookup("lunar-nominal").unwrap();
    for s in [0.0, 0.2, 0.5] {
        let text = wheel_scene(
            soil_spec,
            g,
            dead_load(&model, w, g),
            &format!("speed = 0.1\nslip = {s}"),
            CLOSED_FORM_SCM,
        );
        let mut b_eff = 0.0;
        let out = run(&model, &text, |sim| {
            b_eff = sim.scm().unwrap().object_state(0).b_eff;
        });
        let case = WheelCase {
            radius: 0.25,
            width: 0.15,
            bekker_width: b_eff,
            load: w,
            slip: s,
        };
        let own = scm_front_half(
            &soil,
            &case,
            soil.interface_friction.tan(),
            soil.interface_adhesion,
        );
        let wr = wong_reece(
            &soil,
            &WheelCase {
                bekker_width: 0.15,
                ..case
            },
        );
        let dp = mean(&out, "drawbar_pull_n");
        let tq = mean(&out, "drive_torque_nm.drive");
        let z = mean(&out, "sinkage_m.wheel");
        eprintln!(
            "s = {s}: SCM DP/W {:.4}, T {tq:.3} N·m, z {:.2} mm | front-half DP/W {:.4}, T {:.3}, z {:.2} mm | \
             Wong–Reece DP/W {:.4}, T {:.3}, z {:.2} mm (comparison only)",
            dp / w,
            z * 1e3,
            own.drawbar_pull / w,
            own.torque,
            own.sinkage * 1e3,
            wr.drawbar_pull / w,
            wr.torque,
            wr.sinkage * 1e3,
        );
        // DP crosses zero near s = 0.05: compare it on the scale of the load
        assert_abs(
            &format!("DP/W at s = {s}"),
            dp / w,
            own.drawbar_pull / w,
            0.1 * (own.drawbar_pull / w).abs().max(0.05),
        );
        assert_rel(
            &format!("drive torque at s = {s} (N·m)"),
            tq,
            own.torque,
            0.10,
        );
        assert_rel(&format!("sinkage at s = {s} (m)"), z, own.sinkage, 0.10);
        if s == 0.0 {
            assert!(
                (-0.16..=-0.03).contains(&(dp / w)),
                "DP/W at s = 0: {} not in [-0.16, -0.03]",
                dp / w
            );
            assert!(
                (0.008..=0.012).contains(&z),
                "sinkage at s = 0: {z} m not in [8, 12] mm"
            );
        }
        if s == 0.5 {
            assert!(
                (0.40..=0.60).contains(&(dp / w)),
                "DP/W at s = 0.5: {} not in [0.40, 0.60]",
                dp / w
            );
        }
    }
}

/// A square patch of `side` nodes in a window with a one-node margin.
fn square_patch(side: usize) -> (Window, Vec<u32>, Patch) {
    let n = side + 2;
    let win = Window {
        i0: 0,
        j0: 0,
        ni: n,
        nj: n,
    };
    let mut label = vec![u32::MAX; n * n];
    for j in 1..=side {
        for i in 1..=side {
            label[j * n + i] = 0;
        }
    }
    let patch = Patch {
        nodes: side * side,
        ..Patch::default()
    };
    (win, label, patch)
}

#[test]
fn gamma_has_mean_one_is_flat_for_frictional_soil_and_peaks_near_two_when_cohesive() {
    let mut scratch = GammaScratch::default();
    for side in [5, 20] {
        let (win, label, patch) = square_patch(side);
        let h = 0.01;
        let b_eff = side as f64 * h / 2.0; // 2A/L of a square
        // purely frictional soil: χ = 1, f = 0
        let f = gamma_exponent(1.0, 5e3, 35f64.to_radians().tan(), 0.0);
        assert_eq!(f, 0.0);
        let mut gamma = vec![0.0_f64; win.len()];
        gamma_patch(
            &win,
            h,
            &label,
            0,
            &patch,
            f,
            0.25 * b_eff,
            1.0,
            &mut gamma,
            &mut scratch,
        );
        let dev = (0..win.len())
            .filter(|&k| label[k] == 0)
            .map(|k| (gamma[k] - 1.0).abs())
            .fold(0.0, f64::max);
        assert_abs("largest |γ − 1| of frictional soil", dev, 0.0, 1e-12);
        // cohesive soil: χ = 0, f = f_c = 1
        gamma_patch(
            &win,
            h,
            &label,
            0,
            &patch,
            1.0,
            0.25 * b_eff,
            3.4,
            &mut gamma,
            &mut scratch,
        );
        let vals: Vec<f64> = (0..win.len())
            .filter(|&k| label[k] == 0)
            .map(|k| gamma[k])
            .collect();
        let m = vals.iter().sum::<f64>() / vals.len() as f64;
        assert_abs(&format!("mean γ on a {side}×{side} patch"), m, 1.0, 1e-12);
        if side == 20 {
            let max = vals.iter().cloned().fold(0.0, f64::max);
            assert_abs("largest γ of a 20 × 20 cohesive patch", max, 2.0, 0.4);
        }
    }
}

#[test]
fn gamma_profile_converges_when_the_grid_is_halved() {
    // the same 0.2 m square cohesive patch at h = 1 cm and 0.5 cm (ℓ physical, b_eff/4):
    // mean γ over the same physical regions (centre, edge strip, corner) agree within 2 %
    let regions = |side: usize| {
        let (win, label, patch) = square_patch(side);
        let h = 0.2 / side as f64;
        let mut gamma = vec![0.0; win.len()];
        let mut sc = GammaScratch::default();
        gamma_patch(
            &win,
            h,
            &label,
            0,
            &patch,
            1.0,
            0.25 * 0.1,
            3.4,
            &mut gamma,
            &mut sc,
        );
        // node (i, j) of the patch covers [(i−1) h, i h] × [(j−1) h, j h]
        let avg = |x0: f64, x1: f64, y0: f64, y1: f64| {
            let (mut s, mut n) = (0.0, 0.0);
            for j in 1..=side {
                for i in 1..=side {
                    let (x, y) = ((i as f64 - 0.5) * h, (j as f64 - 0.5) * h);
                    if x > x0 && x < x1 && y > y0 && y < y1 {
                        s += gamma[j * win.ni + i];
                        n += 1.0;
                    }
                }
            }
            s / n
        };
        [
            avg(0.05, 0.15, 0.05, 0.15),
            avg(0.05, 0.15, 0.0, 0.04),
            avg(0.0, 0.04, 0.0, 0.04),
            avg(0.0, 0.2, 0.08, 0.12),
        ]
    };
    let coarse = regions(20);
    let fine = regions(40);
    // γ has mean 1, so its changes are read on that scale: |Δγ| ≤ 0.02
    for (k, (c, f)) in coarse.iter().zip(&fine).enumerate() {
        assert_abs(&format!("mean γ of region {k} when h halves"), *c, *f, 0.02);
    }
}

#[test]
fn gamma_kernel_sums_alone_cannot_reach_the_seeds_peak_of_two() {
    // the reason for the sharpening power q (src/contact/scm/pressure.rs): with q = 1 the
    // largest γ of a square patch stays near 1.3 for every f and ℓ
    let mut sc = GammaScratch::default();
    let (win, label, patch) = square_patch(20);
    let mut best: f64 = 0.0;
    for f in [0.5, 1.0, 2.0, 4.0] {
        for ratio in [0.1, 0.25, 1.0] {
            let mut gamma = vec![0.0; win.len()];
            gamma_patch(
                &win,
                0.01,
                &label,
                0,
                &patch,
                f,
                ratio * 0.1,
                1.0,
                &mut gamma,
                &mut sc,
            );
            best = best.max(gamma.iter().cloned().fold(0.0, f64::max));
        }
    }
    eprintln!("largest γ of a 20 × 20 patch without sharpening: {best:.3}");
    assert!(best < 1.5, "kernel sums reached {best}");
}

#[test]
fn fitted_soils_with_negative_k_c_touch_down_without_negative_pressure_or_nan() {
    // mss-d and grc-1 from the very first touch: tiny patches need the b_eff clamps
    let model = Model::compile(&design("single-wheel")).unwrap();
    for soil in ["mss-d", "grc-1"] {
        let text = wheel_scene(
            &format!("\"{soil}\""),
            9.81,
            100.0,
            "speed = 0.1\nslip = 0.2\nsettle = 0.3\nramp = 0.2",
            "",
        )
        .replace(
            "gravity = 9.81",
            "gravity = 9.81\nduration = 1.0\nwindow = [0.5, 1.0]",
        );
        let mut clamps = 0;
        let out = run(&model, &text, |sim| {
            let c = &sim.scm().unwrap().counters;
            clamps = c.clamp_b_min + c.clamp_k_c;
        });
        let loads = out.series.column("wheel_load_n.wheel").unwrap();
        assert!(
            loads.iter().all(|x| x.is_finite() && *x >= 0.0),
            "{soil}: a load went negative or NaN"
        );
        assert!(
            clamps > 0,
            "{soil}: no b_eff clamp was counted at first touch"
        );
        eprintln!("{soil}: {clamps} patch-steps clamped");
    }
}

#[test]
fn rasterised_rays_equal_rays_cast_through_the_aabb_tree() {
    // the z-buffer of downward facets is the ray result itself: same hit nodes, same heights
    use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
    use regolith::contact::objects::{plate_mesh, wheel_surface};
    use regolith::contact::scm::raster::{NO_HIT, rasterise, ray_reference};
    use regolith::design::PlateShape;
    use regolith::geometry::Bvh;
    let wheel = design("mer").wheels[0].params;
    let meshes = [
        wheel_surface(&wheel, Some(0.004)).unwrap().mesh,
        plate_mesh(&PlateShape::Circle { radius: 0.05 }, 0.02, None),
    ];
    let mut rng = 12345u64;
    let mut next = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng % 1_000_000) as f64 / 1_000_000.0
    };
    let h = 0.0071;
    let mut compared = 0;
    for mesh in &meshes {
        let bvh = Bvh::build(mesh);
        let normals: Vec<_> = (0..mesh.triangles.len() as u32)
            .map(|t| mesh.triangle_normal(t))
            .collect();
        let all: Vec<u32> = (0..mesh.triangles.len() as u32).collect();
        for _ in 0..6 {
            let pose = Isometry3::from_parts(
                Translation3::new(next() * 0.1, next() * 0.1, 0.05 + next() * 0.05),
                UnitQuaternion::from_scaled_axis(
                    Vector3::new(next() - 0.5, next() - 0.5, next() - 0.5) * 0.6,
                ),
            );
            let win = Window {
                i0: -60,
                j0: -60,
                ni: 140,
                nj: 140,
            };
            let mut z = vec![f64::INFINITY; win.len()];
            let mut tri = vec![NO_HIT; win.len()];
            rasterise(
                mesh,
                &mesh.vertices,
                &normals,
                &all,
                &pose,
                h,
                &win,
                &mut z,
                &mut tri,
            );
            let reference = ray_reference(mesh, &bvh, &pose, h, &win, -1.0);
            for k in 0..win.len() {
                let (zr, tr) = reference[k];
                assert_eq!(
                    tri[k] == NO_HIT,
                    tr == NO_HIT,
                    "node {k}: raster hit {} vs ray hit {}",
                    tri[k] != NO_HIT,
                    tr != NO_HIT
                );
                if tr != NO_HIT {
                    assert!(
                        (z[k] - zr).abs() < 1e-9,
                        "node {k}: raster height {} vs ray {}",
                        z[k],
                        zr
                    );
                    compared += 1;
                }
            }
        }
    }
    eprintln!("{compared} node heights compared, all equal to 1e-9 m");
    assert!(compared > 1000);
}
