//! Hard cases (issue 12): runs at the edge of what the models hold — full slip, a locked
//! wheel, a drop, a wheel sunk past its axle, a 45° slope, zero gravity, a grid coarser than
//! the grousers, a time step above the stability limit, a parked rover, a ten-minute traverse —
//! each with a physical expectation (measured / reference / tolerance printed), never only
//! "no NaN"; and forced divergences that must end as soft failures naming time, body and
//! cause. Grids are coarse and runs short where the physics allows (2 cores).

use std::path::{Path, PathBuf};

use regolith::design::Design;
use regolith::model::Model;
use regolith::scene::sim::SimOptions;
use regolith::scene::{Outcome, Scene, Simulation};
use regolith::terrain::SoilGrid;

use crate::support::{assert_abs, repo_path, toml_value, write_design};

const G: f64 = 9.81;

fn design(name: &str) -> Design {
    Design::load(&repo_path(&format!("designs/{name}/{name}.toml"))).unwrap()
}

fn model(name: &str) -> Model {
    Model::compile(&design(name)).unwrap()
}

/// The single-wheel bed with a vertical slide of ±1 m (the shipped one stops at ±0.3 m), so
/// a wheel may sink past its axle and further.
fn deep_single_wheel(case: &str) -> Model {
    let urdf = std::fs::read_to_string(repo_path("designs/single-wheel/single-wheel.urdf"))
        .unwrap()
        .replace(
            r#"<limit lower="-0.3" upper="0.3""#,
            r#"<limit lower="-1" upper="1""#,
        );
    let toml = std::fs::read_to_string(repo_path("designs/single-wheel/single-wheel.toml"))
        .unwrap()
        .replace("single-wheel.urdf", "robot.urdf");
    let path = write_design(&format!("hard-{case}"), &urdf, &toml);
    Model::compile(&Design::load(&path).unwrap()).unwrap()
}

fn scene(text: &str) -> Scene {
    Scene::from_text(Path::new("inline-scene.toml"), text)
        .unwrap_or_else(|e| panic!("scene parses: {e}\n{text}"))
}

/// Step to the end of the scene (or the first soft failure), calling `each` after every step.
fn run_with(sim: &mut Simulation, mut each: impl FnMut(&Simulation)) {
    let n = (sim.timing.duration / sim.dt).round() as usize;
    for _ in 0..n {
        if sim.step().is_err() {
            break;
        }
        each(sim);
    }
}

fn complete(out: Outcome, case: &str) -> Outcome {
    if let Some(f) = &out.failure {
        panic!(
            "{case}: the run failed at t = {:.4} s on {}: {}",
            f.time, f.body, f.cause
        );
    }
    out
}

fn stat(out: &Outcome, key: &str) -> f64 {
    out.stats
        .get(key)
        .unwrap_or_else(|| panic!("no channel {key}"))
        .mean
}

/// Every recorded sample of every channel is finite.
fn assert_series_finite(out: &Outcome, case: &str) {
    let bad = out.series.data.iter().position(|x| !x.is_finite());
    assert!(
        bad.is_none(),
        "{case}: a non-finite sample in channel {}",
        bad.map(|k| out.series.names[k % out.series.names.len()].clone())
            .unwrap_or_default()
    );
}

/// Dead load for a total vertical load `w` on the single-wheel bed at gravity `g`.
fn dead_load(model: &Model, w: f64, g: f64) -> f64 {
    w - moving_mass(model) * g
}

fn moving_mass(model: &Model) -> f64 {
    let b = model.dof_body[model.vertical_dof.unwrap()];
    (0..model.bodies.len())
        .filter(|&i| model.is_ancestor(b, i))
        .map(|i| model.bodies[i].inertial.mass)
        .sum()
}

/// Assert `lo ≤ measured ≤ hi`, printing all three.
#[track_caller]
fn assert_within(what: &str, measured: f64, lo: f64, hi: f64) {
    assert!(
        measured.is_finite() && measured >= lo && measured <= hi,
        "{what}: measured {measured:.6e}, expected within [{lo:.6e}, {hi:.6e}]"
    );
    eprintln!("{what}: measured {measured:.6e}, expected within [{lo:.6e}, {hi:.6e}]");
}

/// Wheel radius and width of the single-wheel bed (m).
const R: f64 = 0.25;
const B: f64 = 0.15;
/// Vertical load of the driven single-wheel cases (N), as in the grouser tests.
const W: f64 = 150.0;

/// A driven single wheel on dry sand at g: settle 1 s, ramp 0.5 s, ω r_ref 0.2 m/s.
fn carriage_text(model: &Model, soil: &str, rig: &str, duration: f64, extra: &str) -> String {
    format!(
        r#"
gravity = {G}
duration = {duration}
window = [{}, {duration}]
[terrain]
soil = "{soil}"
[rig]
kind = "carriage"
load = {}
speed = 0.2
settle = 1.0
ramp = 0.5
{rig}
{extra}
"#,
        if duration > 4.0 { 2.5 } else { 1.5 },
        dead_load(model, W, G)
    )
}

/// What a driven-wheel run measured: the sinkage after settling and its largest and last
/// values, the window means of drawbar pull and contact length.
struct WheelRun {
    z_settled: f64,
    z_max: f64,
    z_end: f64,
    dp: f64,
    contact_length: f64,
    /// What `at_end` measured on the simulation after its last step.
    at_end: f64,
    out: Outcome,
}

fn wheel_run(model: &Model, text: &str, case: &str) -> WheelRun {
    wheel_run_then(model, text, case, |_| 0.0)
}

fn wheel_run_then(
    model: &Model,
    text: &str,
    case: &str,
    at_end: impl FnOnce(&Simulation) -> f64,
) -> WheelRun {
    let sc = scene(text);
    let mut sim = Simulation::new(model, &sc, SimOptions::default()).unwrap();
    let (mut z_settled, mut z_max, mut z_end) = (0.0, 0.0_f64, 0.0);
    let settle = sim.timing.settle;
    run_with(&mut sim, |sim| {
        let z = sim.wheel_sinkage(0);
        if sim.state.time <= settle {
            z_settled = z;
        }
        z_max = z_max.max(z);
        z_end = z;
    });
    let at_end = at_end(&sim);
    let out = complete(sim.finish(), case);
    assert_series_finite(&out, case);
    WheelRun {
        z_settled,
        z_max,
        z_end,
        dp: stat(&out, "drawbar_pull_n"),
        contact_length: stat(&out, "contact_length_m.wheel"),
        at_end,
        out,
    }
}

/// Mohr–Coulomb limit of the soil's shear traction on a contact of width b and length L
/// under the load W: c b L + W tan φ (N), on the wheel–soil interface values.
fn mohr_coulomb_limit(soil: &str, contact_length: f64) -> f64 {
    let s = regolith::terrain::lookup(soil).unwrap();
    s.interface_adhesion * B * contact_length + W * s.interface_friction.tan()
}

// ---------------------------------------------------------------------------------------------
// 100 % slip, and a locked wheel dragged (s = −1)
// ---------------------------------------------------------------------------------------------

#[test]
fn a_wheel_spinning_at_full_slip_digs_in_but_stays_above_its_axle_within_the_shear_limit() {
    let m = model("single-wheel");
    let soil = "dry-sand";
    let s = regolith::terrain::lookup(soil).unwrap();
    let mut last_dp = 0.0;
    let run = wheel_run_then(
        &m,
        &carriage_text(&m, soil, "slip = 1.0", 6.0, ""),
        "100 % slip",
        |sim| {
            last_dp = sim.drawbar_pull();
            shear_limit_now(sim, s.interface_adhesion, s.interface_friction.tan())
        },
    );
    let flat = mohr_coulomb_limit(soil, run.contact_length);
    eprintln!(
        "100 % slip on {soil}: sinkage settled {:.4} m, largest {:.4} m, last {:.4} m; DP {:.2} N \
         (last step {last_dp:.2} N), contact length {:.4} m; flat-track c b L + W tan φ = \
         {flat:.2} N, Mohr–Coulomb over the curved contact {:.2} N",
        run.z_settled, run.z_max, run.z_end, run.dp, run.contact_length, run.at_end
    );
    // digs in: slip-sinkage and excavation deepen the rut beyond the static sinkage
    assert_within(
        "100 % slip: last sinkage / settled sinkage",
        run.z_end / run.z_settled,
        1.2,
        f64::INFINITY,
    );
    // bounded: the hub never goes below the original surface
    assert_within(
        "100 % slip: largest sinkage (m), below the axle",
        run.z_max,
        0.0,
        R,
    );
    // the soil cannot give more thrust than its shear strength over the contact: with every
    // node at failure, Σ (c + σ tan φ) dA over the rim surface in contact (dA = h²/cos θ)
    assert_within(
        "100 % slip: last-step drawbar pull (N) ≤ Σ (c + σ tan φ) dA",
        last_dp,
        0.0,
        run.at_end,
    );
    assert_within(
        "100 % slip: mean drawbar pull (N) ≤ Σ (c + σ tan φ) dA (2 % for the window)",
        run.dp,
        0.0,
        1.02 * run.at_end,
    );
}

/// The Mohr–Coulomb limit of the shear the soil can put on the wheel in the last step:
/// Σ (c_a + σ tan δ) h²/cos θ over the nodes in contact, σ their yield pressure (the stress
/// of a yielding node, an upper bound on an unloading one), θ the rim slope at the node.
fn shear_limit_now(sim: &Simulation, c_a: f64, tan_delta: f64) -> f64 {
    let scm = sim.scm().unwrap();
    let grid = &scm.grid;
    let h = grid.spacing();
    let wheel = &sim.model.wheels[0];
    let hub = (sim.ws.kin.pose_wb[wheel.body] * wheel.pose_bw)
        .translation
        .vector;
    let last = grid
        .tiles()
        .flat_map(|t| t.nodes.iter())
        .map(|n| n.stamp)
        .max()
        .unwrap();
    let cos_min = 75f64.to_radians().cos();
    let mut limit = 0.0;
    for t in grid.tiles() {
        for (k, n) in t.nodes.iter().enumerate() {
            if n.stamp != last || !n.in_contact {
                continue;
            }
            let (x, _) = grid.node_xy(t.origin.0 + (k % 32) as i64, t.origin.1 + (k / 32) as i64);
            let sin = ((x - hub.x) / wheel.params.radius).clamp(-1.0, 1.0);
            let cos = (1.0 - sin * sin).sqrt().max(cos_min);
            limit += (c_a + n.sigma_y * tan_delta) * h * h / cos;
        }
    }
    limit
}

#[test]
fn a_locked_wheel_dragged_resists_more_than_a_rolling_one_and_stays_finite() {
    let m = model("single-wheel");
    let soil = "dry-sand";
    let towed = wheel_run(
        &m,
        &carriage_text(&m, soil, "towed = true", 5.0, ""),
        "towed",
    );
    let locked = wheel_run(
        &m,
        &carriage_text(&m, soil, "slip = -1.0", 5.0, ""),
        "locked",
    );
    let (r_roll, r_lock) = (-towed.dp, -locked.dp);
    eprintln!(
        "{soil}: towed rolling resistance {r_roll:.3} N (sinkage {:.4} m), locked-wheel \
         resistance {r_lock:.3} N (sinkage {:.4} m, contact length {:.4} m)",
        towed.z_end, locked.z_end, locked.contact_length
    );
    assert!(
        r_roll > 0.0,
        "a towed wheel on soil meets resistance: {r_roll}"
    );
    // a skidding wheel meets the compaction resistance and the interface shear at failure
    // (at most c b L + W tan φ): never less than rolling, never more than both together
    let limit = mohr_coulomb_limit(soil, locked.contact_length.max(1e-3));
    assert_within(
        "locked wheel: resistance (N) between rolling resistance and rolling + c b L + W tan φ",
        r_lock,
        r_roll,
        r_roll + limit,
    );
    assert_within(
        "locked wheel: sinkage (m), below the axle",
        locked.z_max,
        0.0,
        R,
    );
}

// ---------------------------------------------------------------------------------------------
// A wheel dropped onto soft soil (first touch at impact speed, also on the fitted soils)
// ---------------------------------------------------------------------------------------------

#[test]
fn a_wheel_dropped_from_20_cm_comes_to_rest_having_dissipated_no_more_than_its_fall() {
    let m = model("single-wheel");
    let v = m.vertical_dof.unwrap();
    let h = 0.2;
    for soil in ["lunar-nominal", "mss-d", "grc-1"] {
        let text = format!(
            r#"
gravity = {G}
duration = 2.5
window = [2.0, 2.5]
[terrain]
soil = "{soil}"
[rig]
kind = "carriage"
load = {}
speed = 0.0
settle = 0.0
ramp = 0.0
[fidelity]
grid_spacing = 0.0125
"#,
            dead_load(&m, W, G)
        );
        let sc = scene(&text);
        let mut sim = Simulation::new(&m, &sc, SimOptions::default()).unwrap();
        let bed = m.base_dofs + v;
        sim.state.q[v] += h;
        let q0 = sim.state.q[v];
        let (mut dissipated, mut min_load) = (0.0, f64::INFINITY);
        let (mut v_touch, mut v_late) = (None, 0.0_f64);
        let k = sim
            .objects
            .iter()
            .position(|o| o.kind == regolith::contact::ObjectKind::Wheel(0))
            .unwrap();
        run_with(&mut sim, |sim| {
            let f = &sim.forces[k];
            dissipated += f.dissipated_j;
            min_load = min_load.min(f.normal_force);
            if f.normal_force > 0.0 && v_touch.is_none() {
                v_touch = Some(-sim.state.v[bed]);
            }
            if sim.state.time > 2.0 {
                v_late = v_late.max(sim.state.v[bed].abs());
            }
        });
        let v_touch = v_touch.expect("the wheel touched the soil");
        let z = sim.wheel_sinkage(0);
        let v_end = sim.state.v[bed];
        let fall = q0 - sim.state.q[v];
        let out = complete(sim.finish(), soil);
        assert_series_finite(&out, soil);
        eprintln!(
            "{soil}: dropped {h} m, touched at {v_touch:.3} m/s (free fall under W on the moving \
             mass √(2 W h / m) = {:.3}), sinkage {z:.4} m, hub fell {fall:.4} m, soil \
             dissipated {dissipated:.2} J, load ≥ {min_load:.2} N, largest speed after 2 s \
             {v_late:.2e} m/s",
            (2.0 * W * h / moving_mass(&m)).sqrt()
        );
        crate::support::assert_rel(
            &format!("{soil}: speed at first touch (m/s) = free fall"),
            v_touch,
            (2.0 * W * h / moving_mass(&m)).sqrt(),
            0.02,
        );
        // the weight's work over the fall bounds what the soil can dissipate
        // and takes nearly all of it: what is left is stored elastically in the soil (the
        // derived unloading stiffness 20 max(n, 1) k z^(n−1) keeps a few per cent)
        let work = W * fall;
        assert_within(
            &format!("{soil}: energy dissipated by the soil (J) within [0.85, 1.01] W · fall"),
            dissipated,
            0.85 * work,
            1.01 * work,
        );
        assert_abs(
            &format!("{soil}: largest slide speed after 2 s (m/s), at rest"),
            v_late,
            0.0,
            1e-3,
        );
        let _ = v_end;
        assert_within(
            &format!("{soil}: sinkage after the drop (m), below the axle"),
            z,
            0.0,
            R,
        );
        assert!(min_load >= 0.0, "{soil}: the soil pulled on the wheel");
    }
}

// ---------------------------------------------------------------------------------------------
// Very soft soil: the wheel sinks past its axle and rests where the full chord carries it
// ---------------------------------------------------------------------------------------------

#[test]
fn on_very_soft_soil_a_wheel_sinks_past_its_axle_to_the_full_chord_balance() {
    // n = 1, k_c = 0, φ = c = 0, γ uniform, flow off: every node under the wheel carries
    // p = k_phi z(x); past the axle (z > r) the soil-facing profile is the lower half circle,
    // so W = k_phi b (2 r (z − r) + π r²/2) and z = r + (W/(k_phi b) − π r²/2)/(2 r)
    let m = deep_single_wheel("very-soft");
    let k_phi = 5000.0;
    let w = 100.0;
    let text = format!(
        r#"
gravity = {G}
duration = 9.0
window = [8.5, 9.0]
[terrain]
soil = {{ base = "lunar-nominal", n = 1.0, k_c = 0.0, k_phi = {k_phi}, cohesion = 0.0, friction_angle_deg = 0.0 }}
[rig]
kind = "carriage"
load = {}
speed = 0.0
settle = 8.0
[fidelity]
dt = 1e-3
[scm]
pressure_distribution = "uniform"
soil_flow = false
erosion = false
slip_sinkage = "off"
"#,
        dead_load(&m, w, G)
    );
    let run = wheel_run(&m, &text, "very soft soil");
    let reference = R + (w / (k_phi * B) - std::f64::consts::PI * R * R / 2.0) / (2.0 * R);
    eprintln!(
        "very soft soil (k_phi {k_phi} Pa/m): sinkage {:.4} m (largest {:.4} m), full-chord \
         balance {reference:.4} m, load {:.2} N; warnings {:?}",
        run.z_end,
        run.z_max,
        stat(&run.out, "wheel_load_n.wheel"),
        run.out.warnings
    );
    assert!(run.z_end > R, "the wheel did not sink past its axle");
    crate::support::assert_rel(
        "very soft soil: sinkage past the axle (m)",
        stat(&run.out, "sinkage_m.wheel"),
        reference,
        0.05,
    );
    crate::support::assert_rel(
        "very soft soil: load carried (N)",
        stat(&run.out, "wheel_load_n.wheel"),
        w,
        0.02,
    );
}

// ---------------------------------------------------------------------------------------------
// A 45° slope on hard ground: friction cannot hold the rover
// ---------------------------------------------------------------------------------------------

#[test]
fn a_rover_parked_on_45_degrees_slides_down_between_the_coulomb_and_frictionless_rates() {
    // μ 0.8 < tan 45°: no friction force can hold it. Whatever the wheels do (locked or
    // turning against their drives), the ground pushes back with at most μ N, so the
    // acceleration down the slope lies between g (sin θ − μ cos θ) and g sin θ
    let m = model("mer");
    let (theta, mu) = (45f64.to_radians(), 0.8);
    let sc = scene(&format!(
        "gravity = {G}\nduration = 2.0\nwindow = [0.5, 2.0]\n[terrain]\nslope_deg = 45.0\n\
         friction = {mu}\n[rig]\nkind = \"park\"\nsettle = 0.5\n"
    ));
    let out = Simulation::new(&m, &sc, SimOptions::default())
        .unwrap()
        .run();
    assert_series_finite(&out, "45°");
    if let Some(f) = &out.failure {
        // a finding, not a NaN: the run must say when, what and why
        eprintln!(
            "45°: ended with a finding at t = {:.3} s on {}: {}",
            f.time, f.body, f.cause
        );
        assert!(!f.cause.is_empty() && !f.body.is_empty());
        return;
    }
    let t = out.series.column("time").unwrap();
    let x = out.series.column("chassis.x").unwrap();
    let z = out.series.column("chassis.z").unwrap();
    // distance along the slope (the slope rises along +x)
    let at = |tt: f64| t.iter().position(|&s| s >= tt - 1e-9).unwrap();
    let s = |k: usize| -((x[k] - x[0]) * theta.cos() + (z[k] - z[0]) * theta.sin());
    let speed = |tt: f64| {
        let (a, b) = (at(tt - 0.05), at(tt + 0.05));
        (s(b) - s(a)) / (t[b] - t[a])
    };
    let accel = (speed(1.9) - speed(1.0)) / 0.9;
    let lo = G * (theta.sin() - mu * theta.cos());
    let hi = G * theta.sin();
    eprintln!(
        "45°: slid {:.3} m in 2 s, acceleration {accel:.3} m/s² (Coulomb sliding {lo:.3}, \
         frictionless {hi:.3})",
        s(t.len() - 1)
    );
    assert_within(
        "45°: acceleration down the slope (m/s²)",
        accel,
        0.95 * lo,
        1.01 * hi,
    );
}

// ---------------------------------------------------------------------------------------------
// Resolution limits: warned, never silent
// ---------------------------------------------------------------------------------------------

#[test]
fn a_grid_coarser_than_the_grouser_thickness_is_warned_about_and_the_run_stays_finite() {
    let mut d = design("single-wheel");
    let g = toml_value("{ count = 16, height = 0.01, thickness = 0.008 }");
    d = d.with_key("wheel.grousers", g).unwrap();
    let m = Model::compile(&d).unwrap();
    let text = carriage_text(
        &m,
        "dry-sand",
        "slip = 0.3",
        2.5,
        "[fidelity]\ngrid_spacing = 0.02",
    );
    let run = wheel_run(&m, &text, "coarse grid");
    let expected = "grid spacing 0.0200 m is coarser than the grouser thickness 0.0080 m of wheel: \
                    the wheel is modelled as the cylinder through its grouser tips, shearing soil \
                    on soil, which loses pull in the rut of a wheel ahead where resolved grousers \
                    gain it (README, known limitations); use --set fidelity.grid_spacing=0.0080 \
                    to resolve the grousers";
    eprintln!("warnings: {:?}", run.out.warnings);
    assert!(
        run.out.warnings.iter().any(|w| w == expected),
        "expected the warning {expected:?}, got {:?}",
        run.out.warnings
    );
    // the default grid is fine enough: no such warning
    let fine = scene(&carriage_text(&m, "dry-sand", "slip = 0.3", 2.5, ""));
    let sim = Simulation::new(&m, &fine, SimOptions::default()).unwrap();
    let w = sim.finish().warnings;
    assert!(!w.iter().any(|w| w.contains("grouser thickness")), "{w:?}");
    assert_within("coarse grid: drawbar pull (N) bounded by ±W", run.dp, -W, W);
}

/// A flexible rim's segments shorter than the grid spacing can cover no soil node. Such a
/// segment's deflection flickers: at 192 segments of 4.7 mm on a 13.3 mm grid, the rim
/// deflection of exomars' wheels swung by its whole mean, and a single wheel's sinkage read
/// 44 mm against 20 mm. The fidelity stage warns and says how many segments the grid holds.
#[test]
fn flexible_rim_segments_shorter_than_the_grid_spacing_are_warned_about() {
    let flexible = |segments: u32| {
        let d = design("single-wheel");
        let f = toml_value(&format!(
            "{{ radial_stiffness = 5.26e5, damping = 1.37e3, segments = {segments} }}"
        ));
        Model::compile(&d.with_key("wheel.flexible", f).unwrap()).unwrap()
    };
    let warnings = |m: &Model| {
        let text = carriage_text(
            m,
            "mss-d",
            "slip = 0.3",
            2.5,
            "[fidelity]\ngrid_spacing = 0.03",
        );
        let sc = scene(&text);
        let sim = Simulation::new(m, &sc, SimOptions::default()).unwrap();
        sim.finish().warnings
    };
    // r = 0.25 m: 64 segments of 24.5 mm on a 30 mm grid; 32 of 49 mm
    let w = warnings(&flexible(64));
    let expected = "wheel's flexible rim has 64 segments of 0.0245 m arc, shorter than the grid \
                    spacing 0.0300 m: a segment may cover no soil node and its deflection \
                    flickers; use at most 52 segments or a grid of 0.0245 m";
    assert!(
        w.iter().any(|x| x == expected),
        "expected {expected:?}, got {w:?}"
    );
    let w = warnings(&flexible(32));
    assert!(!w.iter().any(|x| x.contains("flexible rim has")), "{w:?}");
}

#[test]
fn a_time_step_at_and_above_the_stability_limit_on_soil_is_warned_and_never_hands_on_nan() {
    let m = model("single-wheel");
    let base = carriage_text(&m, "dry-sand", "slip = 0.2", 2.0, "");
    let out = Simulation::new(&m, &scene(&base), SimOptions::default())
        .unwrap()
        .run();
    let out = complete(out, "default dt");
    let omega = out.counters.max_omega_dt / out.dt;
    eprintln!(
        "single wheel on dry sand, default dt {:.1e} s: max ω·dt {:.3} ({}), ω_max {omega:.1} \
         rad/s, stability limit 2/ω_max {:.3e} s",
        out.dt,
        out.counters.max_omega_dt,
        out.counters.omega_source,
        2.0 / omega
    );
    assert_eq!(out.counters.dt_unstable_steps, 0, "{:?}", out.warnings);
    for factor in [1.0, 4.0] {
        let dt = factor * 2.0 / omega;
        let text = format!("{base}\n[fidelity]\ndt = {dt:.6e}\n");
        let out = Simulation::new(&m, &scene(&text), SimOptions::default())
            .unwrap()
            .run();
        let warned: Vec<&String> = out
            .warnings
            .iter()
            .filter(|w| w.starts_with("time step") && w.contains("exceeds 0.2 · 2/ω_max"))
            .collect();
        eprintln!(
            "dt = {factor} × 2/ω_max = {dt:.3e} s: warnings {warned:?}, failure {:?}, DP {:?}",
            out.failure,
            out.stats.get("drawbar_pull_n").map(|s| s.mean)
        );
        assert_eq!(warned.len(), 1, "warned once: {:?}", out.warnings);
        assert_series_finite(&out, "large dt");
        for (k, v) in &out.metrics {
            assert!(v.is_finite(), "dt {dt:.3e}: metric {k} is {v}");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Zero gravity and parking
// ---------------------------------------------------------------------------------------------

#[test]
fn in_zero_gravity_a_wheel_placed_on_soil_and_a_parked_rover_stay_where_they_are() {
    let m = model("single-wheel");
    let v = m.vertical_dof.unwrap();
    let text = "gravity = 0.0\nduration = 2.0\n[terrain]\nsoil = \"mss-d\"\n[rig]\n\
                kind = \"carriage\"\nload = 0.0\nspeed = 0.0\n";
    let sc = scene(text);
    let mut sim = Simulation::new(&m, &sc, SimOptions::default()).unwrap();
    let q0 = sim.state.q[v];
    let mut drift: f64 = 0.0;
    run_with(&mut sim, |sim| {
        drift = drift.max((sim.state.q[v] - q0).abs())
    });
    let out = complete(sim.finish(), "zero gravity wheel");
    assert_series_finite(&out, "zero gravity wheel");
    assert_abs(
        "zero gravity: wheel drift on soil in 2 s (m)",
        drift,
        0.0,
        1e-6,
    );

    let m = model("lunar-4w");
    let sc = scene("gravity = 0.0\nduration = 5.0\n[rig]\nkind = \"park\"\n");
    let out = complete(
        Simulation::new(&m, &sc, SimOptions::default())
            .unwrap()
            .run(),
        "zero gravity rover",
    );
    assert_series_finite(&out, "zero gravity rover");
    let d = chassis_displacement(&out, 0.0);
    assert_abs("zero gravity: parked rover drift in 5 s (m)", d, 0.0, 1e-6);
}

/// Chassis displacement (m) from the first sample at or after `t0` to the last.
fn chassis_displacement(out: &Outcome, t0: f64) -> f64 {
    let t = out.series.column("time").unwrap();
    let start = t.iter().position(|&x| x >= t0 - 1e-9).unwrap();
    let end = t.len() - 1;
    ["chassis.x", "chassis.y", "chassis.z"]
        .iter()
        .map(|c| {
            let c = out.series.column(c).unwrap();
            (c[end] - c[start]).powi(2)
        })
        .sum::<f64>()
        .sqrt()
}

#[test]
fn a_rover_parked_on_a_15_degree_slope_for_a_minute_creeps_less_than_a_millimetre() {
    let m = model("lunar-4w");
    let sc = scene(
        "gravity = 9.81\nduration = 61.0\nwindow = [1.0, 61.0]\n[terrain]\nslope_deg = 15.0\n\
         friction = 0.8\n[rig]\nkind = \"park\"\nsettle = 1.0\n",
    );
    let out = complete(
        Simulation::new(&m, &sc, SimOptions::default())
            .unwrap()
            .run(),
        "parked 60 s",
    );
    assert_series_finite(&out, "parked 60 s");
    let d = chassis_displacement(&out, 1.0);
    assert_abs("lunar-4w creep in 60 s parked on 15° (m)", d, 0.0, 1e-3);
}

// ---------------------------------------------------------------------------------------------
// A ten-minute traverse: soil volume and energy bookkeeping stay bounded, nothing drifts
// ---------------------------------------------------------------------------------------------

/// Σ (z_ref − z0) h² over the grid: the volume above the original surface (m³).
fn volume_above_z0(grid: &SoilGrid) -> f64 {
    let h = grid.spacing();
    grid.tiles()
        .flat_map(|t| t.nodes.iter())
        .map(|n| (n.z_ref - n.z0) * h * h)
        .sum()
}

/// The books of one minute of a long traverse.
#[derive(Debug, Default, Clone, Copy)]
struct Minute {
    /// Drive input, drawbar work and soil dissipation over the minute (J).
    drive_j: f64,
    drawbar_j: f64,
    soil_j: f64,
    /// At the minute's end: |compacted + deposited − displaced| / displaced, and
    /// |volume above z0 − deposited| / deposited.
    volume_error: f64,
    surface_error: f64,
    /// At the minute's end: the largest per-step bookkeeping residual so far (m³).
    residual: f64,
    closed: bool,
}

/// Mean of a series channel over the rows with `t0 ≤ time < t1`.
fn series_mean(out: &Outcome, channel: &str, t0: f64, t1: f64) -> f64 {
    let t = out.series.column("time").unwrap();
    let x = out.series.column(channel).unwrap();
    let (sum, n) = t
        .iter()
        .zip(&x)
        .filter(|(t, _)| (t0..t1).contains(*t))
        .fold((0.0, 0_usize), |(s, n), (_, x)| (s + x, n + 1));
    sum / n.max(1) as f64
}

#[test]
fn a_ten_minute_single_wheel_traverse_keeps_its_books_balanced_and_does_not_drift() {
    // lunar-nominal at lunar gravity, s = 0.2, coarse preset at dt 1.4 ms (ω_max dt ≈ 0.37,
    // below the 0.4 at which the time-step check warns) and h = b/7 = 2.1 cm (the preset's
    // 1.7 cm takes 2.3× the time; 3 cm no longer erodes, and erosion is one of the books
    // under test). After 10 s of settling and ramping, ten steady minutes at ω r_ref
    // 0.075 m/s: the carriage travels 37 m, short of the bed's 50 m rail (carriage_x's upper
    // limit: past it the end stop, not the soil, sets the drawbar pull), and since the grid
    // grows by tiles on demand the wheel runs on fresh soil all the way, never over its own
    // track.
    let m = model("single-wheel");
    let g = 1.62;
    let (settled, minute, minutes_n) = (10.0, 60.0, 10);
    let duration = settled + minute * minutes_n as f64;
    let text = format!(
        r#"
gravity = {g}
duration = {duration}
window = [{settled}, {duration}]
[terrain]
soil = "lunar-nominal"
[rig]
kind = "carriage"
load = {}
slip = 0.2
speed = 0.075
settle = 1.0
ramp = 1.0
[fidelity]
preset = "coarse"
dt = 1.4e-3
grid_spacing = {}
"#,
        dead_load(&m, 62.1, g),
        B / 7.0
    );
    let sc = scene(&text);
    let options = SimOptions {
        sample_interval: 0.1,
        record_series: true,
    };
    let mut sim = Simulation::new(&m, &sc, options).unwrap();
    let k = sim
        .objects
        .iter()
        .position(|o| o.kind == regolith::contact::ObjectKind::Wheel(0))
        .unwrap();
    let drive_dof = m.base_dofs + m.drives[0].dof;
    let h_dof = m.base_dofs + m.horizontal_dof.unwrap();
    let dt = sim.dt;
    let mut minutes = vec![Minute::default(); minutes_n];
    run_with(&mut sim, |sim| {
        // a step belongs to the minute holding its midpoint
        let mid = sim.state.time - 0.5 * dt - settled;
        if mid < 0.0 {
            return;
        }
        let i = ((mid / minute) as usize).min(minutes_n - 1);
        let b = &mut minutes[i];
        b.drive_j += sim.drive_torque(0) * sim.state.v[drive_dof] * dt;
        b.drawbar_j += sim.drawbar_pull() * sim.state.v[h_dof] * dt;
        b.soil_j += sim.forces[k].dissipated_j;
        if mid + dt >= minute * (i + 1) as f64 && !b.closed {
            let scm = sim.scm().unwrap();
            let f = scm.flow;
            b.volume_error = (f.compacted + f.deposited - f.displaced).abs() / f.displaced;
            // loose soil pressed out again (`scm.loose_deposits`; none by default) left z_ref
            b.surface_error =
                (volume_above_z0(&scm.grid) - (f.deposited - f.pressed)).abs() / f.deposited;
            b.residual = f.residual;
            b.closed = true;
        }
    });
    let scm = sim.scm().unwrap();
    let f = scm.flow;
    let volume = volume_above_z0(&scm.grid);
    let out = complete(sim.finish(), "ten-minute traverse");
    assert_series_finite(&out, "ten-minute traverse");
    eprintln!(
        "traverse: {} steps of {dt:.1e} s, ω_max dt {:.3}, {} unstable; displaced {:.4e} m³, \
         compacted {:.4e}, deposited {:.4e}, eroded {:.4e}, above z0 {volume:.4e}, residual \
         {:.2e}",
        out.counters.steps,
        out.counters.max_omega_dt,
        out.counters.dt_unstable_steps,
        f.displaced,
        f.compacted,
        f.deposited,
        f.eroded,
        f.residual
    );
    let dp: Vec<f64> = (0..minutes_n)
        .map(|i| {
            let t0 = settled + minute * i as f64;
            series_mean(&out, "drawbar_pull_n", t0, t0 + minute)
        })
        .collect();
    let sinkage: Vec<f64> = (0..minutes_n)
        .map(|i| {
            let t0 = settled + minute * i as f64;
            series_mean(&out, "sinkage_m.wheel", t0, t0 + minute)
        })
        .collect();
    for (i, b) in minutes.iter().enumerate() {
        eprintln!(
            "minute {i}: DP {:.4} N, sinkage {:.3} mm, drive {:.3} J, drawbar {:.3} J, soil \
             {:.3} J; books error {:.2e} (volume), {:.2e} (surface), residual {:.2e} m³",
            dp[i],
            sinkage[i] * 1e3,
            b.drive_j,
            b.drawbar_j,
            b.soil_j,
            b.volume_error,
            b.surface_error,
            b.residual
        );
    }
    assert!(
        !out.warnings.iter().any(|w| w.contains("rail")),
        "the carriage stays on its rail: {:?}",
        out.warnings
    );
    assert_eq!(
        out.counters.dt_unstable_steps, 0,
        "dt {dt:.1e} s stays below the stability limit (ω_max dt {:.3} ≤ 0.4)",
        out.counters.max_omega_dt
    );

    // the soil-volume books, at the end and at every minute's end
    crate::support::assert_rel(
        "traverse: compacted + deposited = displaced (m³)",
        f.compacted + f.deposited,
        f.displaced,
        1e-9,
    );
    crate::support::assert_rel(
        "traverse: volume above z0 = deposited − pressed (m³)",
        volume,
        f.deposited - f.pressed,
        1e-6,
    );
    let worst = |e: fn(&Minute) -> f64| minutes.iter().map(e).fold(0.0, f64::max);
    assert_within(
        "traverse: worst minute-end |compacted + deposited − displaced| / displaced",
        worst(|b| b.volume_error),
        0.0,
        1e-9,
    );
    assert_within(
        "traverse: worst minute-end |above z0 − (deposited − pressed)| / deposited",
        worst(|b| b.surface_error),
        0.0,
        1e-6,
    );
    // no growth: the largest per-step residual of the last nine minutes is that of the first
    // within rounding
    assert_within(
        "traverse: largest per-step residual after ten minutes vs after one (m³)",
        minutes[minutes_n - 1].residual,
        0.0,
        10.0 * minutes[0].residual.max(1e-18),
    );

    // the energy books over the two halves
    let half = |h: usize| {
        minutes[h * minutes_n / 2..(h + 1) * minutes_n / 2]
            .iter()
            .fold([0.0; 3], |[d, w, s], b| {
                [d + b.drive_j, w + b.drawbar_j, s + b.soil_j]
            })
    };
    let books = [half(0), half(1)];
    for (h, [input, drawbar, soil]) in books.iter().enumerate() {
        assert_within(
            &format!("traverse half {h}: soil dissipation (J) ≤ drive input − drawbar work"),
            *soil,
            0.0,
            1.01 * (input - drawbar),
        );
    }
    crate::support::assert_rel(
        "traverse: drive energy of the second half vs the first (J)",
        books[1][0],
        books[0][0],
        0.10,
    );

    // drift: the last minute against the first after settling
    let last = minutes_n - 1;
    crate::support::assert_rel(
        "traverse: drawbar pull, last minute vs first (N)",
        dp[last],
        dp[0],
        DRIFT_BAND,
    );
    crate::support::assert_rel(
        "traverse: sinkage, last minute vs first (m)",
        sinkage[last],
        sinkage[0],
        DRIFT_BAND,
    );
    crate::support::assert_rel(
        "traverse: drive energy, last minute vs first (J)",
        minutes[last].drive_j,
        minutes[0].drive_j,
        DRIFT_BAND,
    );
}

#[test]
fn a_carriage_run_past_the_end_of_its_rail_is_warned_about() {
    // the ten-minute traverse at 0.2 m/s would run the carriage 96 m along a 50 m rail
    let m = model("single-wheel");
    let text = "gravity = 1.62\nduration = 610.0\n[terrain]\nsoil = \"lunar-nominal\"\n[rig]\n\
                kind = \"carriage\"\nslip = 0.2\nspeed = 0.2\nsettle = 1.0\nramp = 1.0\n";
    let warnings = Simulation::new(&m, &scene(text), SimOptions::default())
        .unwrap()
        .finish()
        .warnings;
    eprintln!("{warnings:#?}");
    let rail: Vec<_> = warnings.iter().filter(|w| w.contains("rail")).collect();
    assert_eq!(rail.len(), 1, "one warning about the rail: {warnings:?}");
    assert!(
        rail[0].starts_with("the carriage travels 97.4 m in 610 s but its rail (joint carriage_x) ends at 50 m: from t ≈ 314 s"),
        "{}",
        rail[0]
    );
}

/// Largest relative change of a steady quantity from the first to the last minute of the
/// ten-minute traverse (fresh homogeneous soil: nothing should change but noise).
const DRIFT_BAND: f64 = 0.01;

// ---------------------------------------------------------------------------------------------
// Divergence: a run that blows up stops with a soft failure naming time, body and cause
// ---------------------------------------------------------------------------------------------

/// A rover on an absurdly stiff ground (K/s 1e13 Pa/m) at a 10 ms step: far beyond the
/// contact's stability limit, so the run must diverge.
const DIVERGING_SCENE: &str = "gravity = 9.81\nduration = 2.0\n[terrain]\nground_stiffness = 1e13\n\
                               ground_damping = 0.0\n[rig]\nkind = \"drive\"\nspeed = 0.0\n\
                               [fidelity]\ndt = 0.01\n";

#[test]
fn a_diverging_run_stops_with_a_soft_failure_naming_time_body_and_cause() {
    let m = model("mer");
    let sc = scene(DIVERGING_SCENE);
    let out = Simulation::new(&m, &sc, SimOptions::default())
        .unwrap()
        .run();
    let f = out
        .failure
        .clone()
        .expect("an absurd stiffness at a 10 ms step diverges");
    eprintln!(
        "diverged at t = {:.4} s on {}: {} ({} steps, warnings {:?})",
        f.time, f.body, f.cause, out.counters.steps, out.warnings
    );
    assert!(!out.complete());
    assert!(f.time > 0.0 && f.time < 2.0, "time {}", f.time);
    assert!(
        m.bodies.iter().any(|b| b.name == f.body),
        "the failure names a body of the model: {}",
        f.body
    );
    assert!(
        [
            "non-finite state",
            "runaway energy",
            "penetrates the ground"
        ]
        .iter()
        .any(|c| f.cause.contains(c)),
        "the cause says what went wrong: {}",
        f.cause
    );
    // the partial series is kept, up to the failure, and holds no NaN
    let t = out.series.column("time").unwrap();
    assert!(!t.is_empty(), "the partial series is kept");
    assert!(*t.last().unwrap() <= f.time + 1e-12);
    assert_series_finite(&out, "diverged run");
    // the stability warning came first
    assert!(
        out.warnings.iter().any(|w| w.starts_with("time step")),
        "{:?}",
        out.warnings
    );
}

#[test]
fn a_wheel_buried_deeper_than_its_diameter_stops_the_run_naming_the_wheel() {
    // soil a thousand times softer than the very-soft case: nothing holds 150 N
    let m = deep_single_wheel("buried");
    let text = format!(
        r#"
gravity = {G}
duration = 3.0
[terrain]
soil = {{ base = "lunar-nominal", n = 1.0, k_c = 0.0, k_phi = 5.0, cohesion = 0.0, friction_angle_deg = 0.0 }}
[rig]
kind = "carriage"
load = {}
speed = 0.0
settle = 0.0
"#,
        dead_load(&m, W, G)
    );
    let sc = scene(&text);
    let out = Simulation::new(&m, &sc, SimOptions::default())
        .unwrap()
        .run();
    let f = out.failure.clone().expect("the wheel is buried");
    eprintln!("buried: t = {:.4} s, {}: {}", f.time, f.body, f.cause);
    assert!(!out.complete());
    assert_eq!(f.body, "wheel");
    assert!(
        f.cause
            .contains("into the soil, deeper than its own height (bound 0.5000 m)"),
        "{}",
        f.cause
    );
    assert_series_finite(&out, "buried");
}

#[test]
fn the_cli_keeps_the_partial_output_of_a_diverged_run_marked_incomplete() {
    let dir = crate::support::temp_dir("hard-cli-diverged");
    let scene_path = dir.join("diverging.toml");
    std::fs::write(&scene_path, DIVERGING_SCENE).unwrap();
    let out_dir = dir.join("out");
    let design = repo_path("designs/mer/mer.toml");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_regolith"))
        .args([
            "run",
            design.to_str().unwrap(),
            "--scene",
            scene_path.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ])
        .env("NO_COLOR", "1")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    eprintln!("exit {:?}\n{stderr}", out.status.code());
    assert_eq!(out.status.code(), Some(4), "a failed simulation exits 4");
    assert!(
        stderr.contains("simulation failed at t = ") && stderr.contains("partial output kept"),
        "{stderr}"
    );
    assert!(out_dir.join("series.incomplete.csv").is_file());
    assert!(!out_dir.join("series.csv").exists());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["complete"], serde_json::Value::Bool(false));
    assert!(
        summary["failure"]["cause"]
            .as_str()
            .is_some_and(|c| !c.is_empty())
    );
    assert!(
        summary["failure"]["body"]
            .as_str()
            .is_some_and(|c| !c.is_empty())
    );
}

#[test]
fn an_unwritable_output_folder_is_an_error_before_the_work_starts() {
    let dir = crate::support::temp_dir("hard-cli-unwritable");
    // a path under a regular file can never be a folder (the tests may run as root, who
    // writes into read-only folders)
    let file = dir.join("a-file");
    std::fs::write(&file, "not a folder").unwrap();
    let scene_path = dir.join("long.toml");
    // a long run: if the check came after the work, the test would take minutes
    std::fs::write(&scene_path, "duration = 600.0\n[rig]\nkind = \"park\"\n").unwrap();
    let design = repo_path("designs/mer/mer.toml");
    let objective = repo_path("objectives/lunar-wheel.toml");
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let cases: Vec<(Vec<String>, PathBuf)> = vec![
        (
            vec![
                "run".into(),
                s(&design),
                "--scene".into(),
                s(&scene_path),
                "--out".into(),
                s(&file.join("out")),
            ],
            file.join("out"),
        ),
        (
            vec![
                "run".into(),
                s(&design),
                "--scene".into(),
                s(&scene_path),
                "--out".into(),
                s(&file),
            ],
            file.clone(),
        ),
        (
            vec![
                "mesh".into(),
                s(&design),
                "--out".into(),
                s(&file.join("wheel.obj")),
            ],
            file.clone(),
        ),
        (
            vec![
                "optimise".into(),
                s(&objective),
                "--quiet".into(),
                "--out".into(),
                s(&file.join("opt")),
            ],
            file.join("opt"),
        ),
    ];
    for (args, named) in cases {
        let started = std::time::Instant::now();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_regolith"))
            .args(&args)
            .env("NO_COLOR", "1")
            .output()
            .unwrap();
        let wall = started.elapsed().as_secs_f64();
        let stderr = String::from_utf8_lossy(&out.stderr);
        eprintln!(
            "regolith {}: exit {:?} in {wall:.2} s\n{stderr}",
            args.join(" "),
            out.status.code()
        );
        assert_eq!(out.status.code(), Some(3), "an output problem exits 3");
        assert!(
            stderr.contains(&format!("cannot write {}", named.display())),
            "{stderr}"
        );
        assert!(wall < 5.0, "the error came after the work ({wall:.1} s)");
    }
}

#[test]
fn a_full_disk_is_an_error_before_the_work_starts() {
    let dir = crate::support::temp_dir("hard-cli-full-disk");
    let scene_path = dir.join("long.toml");
    // a long run: if the check came after the work, the test would take minutes
    std::fs::write(&scene_path, "duration = 600.0\n[rig]\nkind = \"park\"\n").unwrap();
    let design = repo_path("designs/mer/mer.toml");
    let out_dir = dir.join("out");
    // the free space statvfs would report: none at all fails the 16 MiB every command
    // needs; 20 MB pass that but not the 10-minute series of mer on top
    let cases = [
        (
            0_u64,
            "0 bytes (0.0 MiB) free",
            "16777216 bytes (16.0 MiB) needed",
        ),
        (20_000_000, "20000000 bytes (19.1 MiB) free", "MiB) needed"),
    ];
    for (free, says_free, says_needed) in cases {
        let started = std::time::Instant::now();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_regolith"))
            .arg("run")
            .arg(&design)
            .arg("--scene")
            .arg(&scene_path)
            .arg("--out")
            .arg(&out_dir)
            .env("NO_COLOR", "1")
            .env("REGOLITH_FAKE_FREE_BYTES", free.to_string())
            .output()
            .unwrap();
        let wall = started.elapsed().as_secs_f64();
        let stderr = String::from_utf8_lossy(&out.stderr);
        eprintln!(
            "{free} bytes free: exit {:?} in {wall:.2} s\n{stderr}",
            out.status.code()
        );
        assert_eq!(out.status.code(), Some(3), "an output problem exits 3");
        let expected = format!("cannot write {}: the disk is too full: ", out_dir.display());
        assert!(stderr.contains(&expected), "{stderr}");
        assert!(
            stderr.contains(says_free) && stderr.contains(says_needed),
            "{stderr}"
        );
        assert!(wall < 5.0, "the error came after the work ({wall:.1} s)");
        assert_eq!(
            std::fs::read_dir(&out_dir).unwrap().count(),
            0,
            "nothing written"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Contact singularities: a wheel landing on a rock edge, a rover tipped onto its side
// ---------------------------------------------------------------------------------------------

/// Vertical load of the rock-edge case (N).
const W_EDGE: f64 = 150.0;

#[test]
fn a_wheel_dropped_onto_a_step_edge_ends_on_the_step_or_the_floor_with_no_energy_gained() {
    // the free carriage (x and z free, no drive torque to speak of): the hub sits exactly
    // above the near face of a 5 cm step, so the rim lands on the edge, where the contact
    // normal is undefined. It must end supported by the top (hub at r + h) or the floor (hub
    // at r), pressed in by no more than the penalty contact's few millimetres, and whatever
    // it rolls away with comes from its fall: kinetic energy ≤ W · (release − final height)
    let m = model("single-wheel");
    let (v, hx) = (m.vertical_dof.unwrap(), m.horizontal_dof.unwrap());
    let step = 0.05;
    let sc = scene(&format!(
        "gravity = {G}\nduration = 3.0\n[terrain]\nfriction = 0.8\nrocks = [\n  {{ kind = \"step\", \
         x = 0.0, height = {step}, width = 1.0, depth = 1.0 }},\n]\n[rig]\nkind = \"free-carriage\"\n\
         load = {}\nsettle = 0.0\ntorque_rate = 1e-6\ntorque = 1e-6\n[fidelity]\n\
         vertex_spacing = 0.002\n",
        dead_load(&m, W_EDGE, G)
    ));
    let mut sim = Simulation::new(&m, &sc, SimOptions::default()).unwrap();
    sim.state.q[v] += step + 0.01;
    let z_start = sim.state.q[v];
    let mut z_max_after: f64 = f64::NEG_INFINITY;
    let mut touched = false;
    let mut v_late: f64 = 0.0;
    run_with(&mut sim, |sim| {
        let touching = sim.forces.iter().any(|f| f.elements > 0);
        touched |= touching;
        if touched {
            z_max_after = z_max_after.max(sim.state.q[v]);
        }
        if sim.state.time > 2.5 {
            let b = sim.model.base_dofs;
            v_late = v_late
                .max(sim.state.v[b + v].abs())
                .max(sim.state.v[b + hx].abs());
        }
    });
    let wheel = &m.wheels[0];
    let hub = (sim.ws.kin.pose_wb[wheel.body] * wheel.pose_bw)
        .translation
        .vector;
    let ke = sim.ws.kinetic_energy(&sim.state.v);
    let released = W_EDGE * (z_start - sim.state.q[v]);
    let out = complete(sim.finish(), "rock edge");
    assert_series_finite(&out, "rock edge");
    let on_top = (hub.z - (R + step)).abs();
    let on_floor = (hub.z - R).abs();
    eprintln!(
        "rock edge: hub ends at x {:.4} m, z {:.4} m ({:.2} mm from r + h, {:.2} mm from r), \
         largest speed after 2.5 s {v_late:.2e} m/s, kinetic energy {ke:.3} J of {released:.3} J \
         released by the fall",
        hub.x,
        hub.z,
        1e3 * on_top,
        1e3 * on_floor
    );
    assert_abs(
        "rock edge: hub height from the nearer support level (m)",
        on_top.min(on_floor),
        0.0,
        5e-3,
    );
    assert_within(
        "rock edge: kinetic energy at the end (J) ≤ W · fall",
        ke,
        0.0,
        released,
    );
    // no energy from nowhere: after first touch the hub never rises above where it fell from
    assert_within(
        "rock edge: highest hub after touching (m) ≤ release height",
        z_max_after,
        f64::NEG_INFINITY,
        z_start,
    );
}

#[test]
fn a_rover_tipped_onto_its_side_comes_to_rest_no_higher_than_it_was_released() {
    // mer rolled 90° about its heading and released 2 cm above the plane: its chassis and
    // wheels land (collision shapes) and it comes to rest. Where it ends (on its side, on its
    // back) is its own business; it must never rise above its release height, which would
    // need energy it does not have
    use nalgebra::{Isometry3, UnitQuaternion, Vector3};
    let m = model("mer");
    let sc = scene("gravity = 9.81\nduration = 4.0\n[rig]\nkind = \"park\"\nsettle = 0.5\n");
    let mut sim = Simulation::new(&m, &sc, SimOptions::default()).unwrap();
    let rot = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
    let mut poses = Vec::new();
    let pose = Isometry3::from_parts(Default::default(), rot);
    m.body_poses(&pose, &sim.state.q, &mut poses);
    let lowest = sim
        .objects
        .iter()
        .flat_map(|o| {
            let p = poses[o.body] * o.pose_bo;
            o.mesh.vertices.iter().map(move |x| (p * x).z)
        })
        .fold(f64::INFINITY, f64::min);
    sim.state.root_pose = Isometry3::from_parts(Vector3::new(0.0, 0.0, 0.02 - lowest).into(), rot);
    m.body_poses(&sim.state.root_pose, &sim.state.q, &mut poses);
    let chassis_z0 = (poses[m.chassis.body] * m.chassis.pose_bl).translation.z;
    let mut touched = false;
    let mut z_max_after: f64 = f64::NEG_INFINITY;
    run_with(&mut sim, |sim| {
        touched |= sim.forces.iter().any(|f| f.elements > 0);
        if touched {
            let c = sim.ws.kin.pose_wb[m.chassis.body] * m.chassis.pose_bl;
            z_max_after = z_max_after.max(c.translation.z);
        }
    });
    let out = complete(sim.finish(), "tipped rover");
    assert_series_finite(&out, "tipped rover");
    let roll = out.series.column("chassis.roll").unwrap();
    let speed = out.series.column("chassis.speed").unwrap();
    let z = out.series.column("chassis.z").unwrap();
    let n = roll.len();
    let late_speed = speed[n * 3 / 4..]
        .iter()
        .fold(0.0_f64, |a, s| a.max(s.abs()));
    let drift = (z[n - 1] - z[n * 3 / 4]).abs();
    eprintln!(
        "tipped rover: chassis roll {:.1}° at the end, chassis height {:.4} m (released at \
         {chassis_z0:.4} m, highest after touching {z_max_after:.4} m), speed over the last \
         second ≤ {late_speed:.2e} m/s, height drift {drift:.2e} m",
        roll[n - 1].to_degrees(),
        z[n - 1]
    );
    assert_within(
        "tipped rover: highest chassis after touching (m) ≤ release height",
        z_max_after,
        f64::NEG_INFINITY,
        chassis_z0 + 1e-3,
    );
    assert_abs(
        "tipped rover: chassis speed over the last second (m/s)",
        late_speed,
        0.0,
        1e-2,
    );
}
