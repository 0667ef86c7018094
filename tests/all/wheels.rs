//! Wheels: flexible rims and grousers (issue 7).

use std::path::Path;

use regolith::design::Design;
use regolith::model::Model;
use regolith::report::mobility::REPEAT_SPEED_STEP;
use regolith::scene::sim::SimOptions;
use regolith::scene::{Outcome, Scene, Simulation};

use crate::support::{assert_rel, repo_path, toml_value};

fn single_wheel(overrides: &[(&str, f64)]) -> Model {
    let mut d = Design::load(&repo_path("designs/single-wheel/single-wheel.toml")).unwrap();
    for (k, v) in overrides {
        d = d.with_key(k, toml::Value::Float(*v)).unwrap();
    }
    Model::compile(&d).unwrap()
}

/// Hub sag, bottom-segment deflection and contact length of the segment model on an elastic
/// plane (DESIGN.md §8): S rigid arcs of angle Δ = 2π/S, each a radial spring k_r r Δ; the
/// plane's layer K/s under the rim width b; penetration along the radius
/// u(θ) = r − δ_i − h/cos θ. Segment i balances k_r r Δ δ_i = ∫ (K/s) b u⁺ r dθ over its arc
/// (bisection), the load is W = Σ ∫ (K/s) b u⁺ cos θ r dθ, and the hub height h is found by
/// bisection on W. Averaged over `phases` positions of the segment boundaries (the wheel
/// rolls through them). In the limit S → ∞: W = k_eff r · 2 (r sin θ₀ − h θ₀), L = 2 r sin θ₀,
/// cos θ₀ = h / r, with k_eff the series of k_r and (K/s) b.
fn segment_closed_form(r: f64, b: f64, kg: f64, kr: f64, s: usize, w: f64) -> [f64; 3] {
    use std::f64::consts::{FRAC_PI_2, TAU};
    let arc = TAU / s as f64;
    let k_seg = kr * r * arc;
    let n = 64;
    // (load, bottom δ, contact length) at hub height h and boundary phase φ
    let state = |h: f64, phase: f64| -> [f64; 3] {
        let (mut load, mut bottom, mut xmin, mut xmax) = (0.0, 0.0, 0.0_f64, 0.0_f64);
        for k in -(s as i64) / 4 - 1..=(s as i64) / 4 + 1 {
            let (a, c) = (k as f64 * arc + phase, (k + 1) as f64 * arc + phase);
            let u = |t: f64, d: f64| {
                if t.abs() < FRAC_PI_2 {
                    r - d - h / t.cos()
                } else {
                    -1.0
                }
            };
            let force = |d: f64, vertical: bool| {
                (0..n)
                    .map(|i| a + (i as f64 + 0.5) * (c - a) / n as f64)
                    .map(|t| {
                        let p = kg * b * u(t, d).max(0.0) * r * (c - a) / n as f64;
                        if vertical { p * t.cos() } else { p }
                    })
                    .sum::<f64>()
            };
            if force(0.0, false) <= 0.0 {
                continue;
            }
            let (mut lo, mut hi) = (0.0, r / 4.0);
            for _ in 0..60 {
                let m = 0.5 * (lo + hi);
                if k_seg * m > force(m, false) {
                    hi = m
                } else {
                    lo = m
                }
            }
            load += force(lo, true);
            if a <= 0.0 && 0.0 < c {
                bottom = lo;
            }
            for i in 0..400 {
                let t = a + (i as f64 + 0.5) * (c - a) / 400.0;
                if u(t, lo) > 0.0 {
                    xmin = xmin.min((r - lo) * t.sin());
                    xmax = xmax.max((r - lo) * t.sin());
                }
            }
        }
        [load, bottom, xmax - xmin]
    };
    let phases = 32;
    let mut mean = [0.0; 3];
    for j in 0..phases {
        let phase = -(j as f64 + 0.5) / phases as f64 * arc;
        let (mut lo, mut hi) = (r - r / 4.0, r);
        for _ in 0..50 {
            let h = 0.5 * (lo + hi);
            if state(h, phase)[0] > w {
                lo = h
            } else {
                hi = h
            }
        }
        let h = 0.5 * (lo + hi);
        let st = state(h, phase);
        mean[0] += (r - h) / phases as f64;
        mean[1] += st[1] / phases as f64;
        mean[2] += st[2] / phases as f64;
    }
    mean
}

/// The towed single wheel on flat hard ground, its flexible rim with stiffness `kr` and `s`
/// segments: window means of (hub sag r − h, bottom deflection, contact length, ground load)
/// and the free-rolling radius (hub travel over wheel rotation in the window).
fn towed_on_hard_ground(kr: f64, s: usize, extra: &str) -> [f64; 5] {
    towed_on(kr, s, "", extra, Path::new("inline-scene.toml"))
}

/// [`towed_on_hard_ground`] with `terrain` lines added to `[terrain]`, the scene read as if
/// it were the file `scene_path` (relative terrain files resolve against its folder).
fn towed_on(kr: f64, s: usize, terrain: &str, extra: &str, scene_path: &Path) -> [f64; 5] {
    let model = single_wheel(&[
        ("wheel.flexible.radial_stiffness", kr),
        ("wheel.flexible.segments", s as f64),
    ]);
    let text = r#"
gravity = 9.81
[terrain]
friction = 0.8
TERRAIN
[rig]
kind = "carriage"
towed = true
load = 150.0
speed = 0.05
settle = 0.5
ramp = 0.5
"#;
    let text = format!("{}{extra}", text.replace("TERRAIN", terrain));
    let scene = Scene::from_text(scene_path, &text).unwrap();
    let mut sim = Simulation::new(&model, &scene, SimOptions::default()).unwrap();
    let n = (sim.timing.duration / sim.dt).round() as usize;
    let w = &model.wheels[0];
    let dof = model.drives[0].dof;
    // samples over the window, then averaged over a whole number of segment pitches of wheel
    // rotation (the contact length jumps as segment boundaries pass the contact edges)
    let mut samples: Vec<(f64, [f64; 5])> = Vec::new();
    for k in 0..n {
        sim.step().unwrap();
        let t = (k + 1) as f64 * sim.dt;
        if t < sim.timing.window[0] || t > sim.timing.window[1] {
            continue;
        }
        let hub = (sim.ws.kin.pose_wb[w.body] * w.pose_bw).translation.vector;
        let f = &sim.forces[0];
        let sample = [
            w.params.radius - hub.z,
            f.rim_deflection,
            f.contact_length,
            f.force_w.z,
            hub.x,
        ];
        samples.push((sim.state.q[dof], sample));
    }
    assert!(sim.finish().complete());
    let pitch = std::f64::consts::TAU / s as f64;
    let a0 = samples[0].0;
    let turned = (samples.last().unwrap().0 - a0).abs();
    let whole = (turned / pitch).floor() * pitch;
    assert!(
        whole >= 3.0 * pitch,
        "the window holds only {turned:.3} rad of rotation"
    );
    let kept: Vec<_> = samples
        .iter()
        .filter(|(a, _)| (a - a0).abs() < whole)
        .collect();
    let mut mean = [0.0; 5];
    for (_, x) in &kept {
        for j in 0..4 {
            mean[j] += x[j] / kept.len() as f64;
        }
    }
    let (first, last) = (kept[0], kept[kept.len() - 1]);
    mean[4] = ((last.1[4] - first.1[4]) / (last.0 - first.0)).abs();
    mean
}

#[test]
fn a_flexible_rim_on_hard_ground_matches_the_segment_model_closed_form() {
    // rim r = 0.25 m, b = 0.15 m on the default hard ground K/s = 2e8 Pa/m; 150 N dead load
    let (r, b, kg) = (0.25, 0.15, 2e8);
    for (kr, s) in [(3e5, 48), (1e6, 48), (1e6, 144), (3e6, 96)] {
        let [sag, delta, length, load, rolling] = towed_on_hard_ground(kr, s, "");
        let [sag_ref, delta_ref, length_ref] = segment_closed_form(r, b, kg, kr, s, load);
        let [sag_inf, delta_inf, length_inf] = segment_closed_form(r, b, kg, kr, 2048, load);
        eprintln!(
            "k_r {kr:.0e} N/m², S {s}, W {load:.2} N: sag {:.3} mm (segment model {:.3}, S→∞ {:.3}), \
             bottom deflection {:.3} mm ({:.3}, {:.3}), contact length {:.2} mm ({:.2}, {:.2})",
            sag * 1e3,
            sag_ref * 1e3,
            sag_inf * 1e3,
            delta * 1e3,
            delta_ref * 1e3,
            delta_inf * 1e3,
            length * 1e3,
            length_ref * 1e3,
            length_inf * 1e3
        );
        assert_rel("hub sag r − h (m)", sag, sag_ref, 0.03);
        assert_rel("bottom segment deflection (m)", delta, delta_ref, 0.03);
        assert_rel("contact length (m)", length, length_ref, 0.03);
        // the free-rolling radius lies between the loaded radius r − sag and r
        eprintln!(
            "free-rolling radius {:.3} mm: loaded radius {:.3} mm, r {:.3} mm",
            rolling * 1e3,
            (r - sag) * 1e3,
            r * 1e3
        );
        assert!(
            rolling > r - sag - 1e-5 && rolling < r + 1e-5,
            "free-rolling radius: measured {rolling:.6} m, reference in [{:.6}, {r}] m",
            r - sag
        );
    }
    // a near-rigid rim rolls freely on its unloaded radius
    let [.., rolling] = towed_on_hard_ground(1e12, 48, "");
    assert_rel(
        "free-rolling radius of a rim with k_r = 1e12 (m)",
        rolling,
        r,
        1e-3,
    );
}

#[test]
fn a_flexible_rim_on_a_flat_pcm_mesh_matches_the_segment_model_and_the_plane() {
    // the same towed wheel on a flat DEM (a PCM terrain mesh with the hard ground's layer,
    // K/s = 2e8 Pa/m): the rim solves its segments against the PCM's elastic force, so
    // load–deflection and contact length follow the segment model as on the rigid plane
    // (measured: the same figures as the plane's to four digits)
    let dir = crate::support::temp_dir("flex-pcm");
    let mut grid = String::from("ncols 61\nnrows 21\nxllcenter -1\nyllcenter -1\ncellsize 0.1\n");
    for _ in 0..21 {
        grid.push_str(&vec!["0"; 61].join(" "));
        grid.push('\n');
    }
    std::fs::write(dir.join("flat.asc"), grid).unwrap();
    let (r, b, kg) = (0.25, 0.15, 2e8);
    for (kr, s) in [(3e5, 48), (1e6, 96)] {
        let [sag, delta, length, load, _] =
            towed_on(kr, s, "dem = \"flat.asc\"", "", &dir.join("scene.toml"));
        let [sag_ref, delta_ref, length_ref] = segment_closed_form(r, b, kg, kr, s, load);
        eprintln!(
            "PCM, k_r {kr:.0e} N/m², S {s}, W {load:.2} N: sag {:.3} mm (segment model {:.3}), \
             bottom deflection {:.3} mm ({:.3}), contact length {:.2} mm ({:.2})",
            sag * 1e3,
            sag_ref * 1e3,
            delta * 1e3,
            delta_ref * 1e3,
            length * 1e3,
            length_ref * 1e3,
        );
        assert!(delta > 0.0, "the rim deflects on the PCM");
        assert_rel("PCM: hub sag r − h (m)", sag, sag_ref, 0.03);
        assert_rel(
            "PCM: largest segment deflection (m)",
            delta,
            delta_ref,
            0.03,
        );
        assert_rel("PCM: contact length (m)", length, length_ref, 0.03);
    }
}

/// Grousers of the grouser tests: 16 straight grousers 10 mm high, 8 mm thick on the
/// single-wheel rim (r = 0.25 m, b = 0.15 m; tip radius 0.26 m).
const GROUSERS: &str = "{ count = 16, height = 0.01, thickness = 0.008 }";

/// `scene` run with `model` over its whole duration, every step recorded if `record_series`.
fn stepped<'a>(model: &'a Model, scene: &'a Scene, record_series: bool) -> Simulation<'a> {
    let options = SimOptions {
        sample_interval: 0.0,
        record_series,
    };
    let mut sim = Simulation::new(model, scene, options).unwrap();
    let n = (sim.timing.duration / sim.dt).round() as usize;
    for _ in 0..n {
        sim.step().unwrap();
    }
    sim
}

/// A driven single wheel at slip `s` on `soil` (g = 9.81, where mss-d and dry-sand were
/// measured), 150 N dead load, ω r_ref = 0.2 m/s: (drawbar pull mean, its per-step series
/// over the window, grid spacing, trapped-soil area per step).
struct DrawbarRun {
    dp: f64,
    /// Mean drive torque (N·m).
    torque: f64,
    series: Vec<(f64, f64)>,
    spacing: f64,
    trapped_area: f64,
    load: f64,
    /// Mean sinkage (m).
    sinkage: f64,
}

fn drawbar(soil: &str, s: f64, grousers: bool, grid: Option<f64>) -> DrawbarRun {
    drawbar_with(soil, s, grousers, grid, None, "")
}

/// [`drawbar`] with the rim's interface friction angle `rim_delta_deg` (None: the soil's φ)
/// and `extra` appended to the scene (an `[scm]` table, say).
fn drawbar_with(
    soil: &str,
    s: f64,
    grousers: bool,
    grid: Option<f64>,
    rim_delta_deg: Option<f64>,
    extra: &str,
) -> DrawbarRun {
    let mut d = Design::load(&repo_path("designs/single-wheel/single-wheel.toml")).unwrap();
    if let Some(delta) = rim_delta_deg {
        d = d
            .with_key("wheel.interface_friction_deg", toml::Value::Float(delta))
            .unwrap();
    }
    if grousers {
        d = d.with_key("wheel.grousers", toml_value(GROUSERS)).unwrap();
    }
    drawbar_of(&d, soil, s, grid, extra)
}

/// [`drawbar_with`] for the design `d`.
fn drawbar_of(d: &Design, soil: &str, s: f64, grid: Option<f64>, extra: &str) -> DrawbarRun {
    drawbar_at(d, soil, s, grid, extra, 0.2)
}

/// [`drawbar_of`] with the carriage at `speed` (m/s).
fn drawbar_at(
    d: &Design,
    soil: &str,
    s: f64,
    grid: Option<f64>,
    extra: &str,
    speed: f64,
) -> DrawbarRun {
    let model = Model::compile(d).unwrap();
    let grid = grid.map_or(String::new(), |h| {
        format!("[fidelity]\ngrid_spacing = {h}\n")
    });
    let text = format!(
        r#"
gravity = 9.81
[terrain]
soil = "{soil}"
[rig]
kind = "carriage"
slip = {s}
load = 150.0
speed = {speed}
settle = 1.0
ramp = 0.5
{grid}
{extra}"#
    );
    let scene = Scene::from_text(Path::new("inline-scene.toml"), &text).unwrap();
    let sim = stepped(&model, &scene, true);
    let scm = sim.scm().unwrap();
    let spacing = scm.grid.spacing();
    let trapped_area =
        scm.counters.trapped_nodes as f64 / scm.counters.steps.max(1) as f64 * spacing * spacing;
    let load = sim.rig_weight();
    let window = sim.timing.window;
    let out = sim.finish();
    assert!(out.complete(), "the run failed: {:?}", out.failure);
    let t = out.series.column("time").unwrap();
    let f = out.series.column("drawbar_pull_n").unwrap();
    let series = t
        .into_iter()
        .zip(f)
        .filter(|(t, _)| *t >= window[0] && *t <= window[1])
        .collect();
    DrawbarRun {
        dp: out.stats["drawbar_pull_n"].mean,
        torque: out.stats["drive_torque_nm.drive"].mean,
        series,
        spacing,
        trapped_area,
        load,
        sinkage: out.metrics["sinkage_m.wheel"],
    }
}

/// The rim interface of the gain comparison: δ = ⅔ φ, c_a = c. A perfectly rough rim
/// (δ = φ, the default of DESIGN.md §6.6) already shears on the soil's own strength, so
/// grousers could add only cohesion and face thrust; a real rim is smooth metal, for which
/// Potyondy (1961, *Géotechnique* 11(4): 339–353) measured δ/φ = 0.54 (smooth steel) to
/// 0.76 (rough steel) on dry sand, and ⅔ is the value retaining-wall practice takes for
/// smooth walls (EN 1997-1 §9.5.1).
const RIM_DELTA_RATIO: f64 = 2.0 / 3.0;

/// Drawbar-pull coefficients of the smooth and the grousered wheel at s = 0.5, 0.7, 0.9, both
/// with the rim interface [`RIM_DELTA_RATIO`] and on the grousered wheel's normal grid (on
/// its own 1 cm grid the smooth wheel pulls 1.5 % less on mss-d at s = 0.5). Also tan φ and
/// tan δ.
fn grouser_gains(soil: &str) -> (Vec<(f64, DrawbarRun, DrawbarRun)>, f64, f64) {
    use rayon::prelude::*;
    let slips = [0.5, 0.7, 0.9];
    let h = grouser_grid(1.0);
    let phi = regolith::terrain::lookup(soil).unwrap().friction_angle;
    let delta = RIM_DELTA_RATIO * phi;
    let runs: Vec<(DrawbarRun, DrawbarRun)> = slips
        .par_iter()
        .map(|&s| {
            let run = |grousers: bool, grid: Option<f64>| {
                drawbar_with(soil, s, grousers, grid, Some(delta.to_degrees()), "")
            };
            (run(false, Some(h)), run(true, None))
        })
        .collect();
    let runs = slips
        .into_iter()
        .zip(runs)
        .map(|(s, (a, b))| (s, a, b))
        .collect();
    (runs, phi.tan(), delta.tan())
}

/// The gain band (DESIGN.md §8, stated here). The smooth rim slides on its interface,
/// τ ≤ c_a + σ tan δ. Grousers carry the soil between them with the wheel, so where the rim
/// presses between two grousers the soil shears on soil at the tip radius (c + σ tan φ); the
/// soil trapped between them untouched by the rim adds its cohesion c over the trapped area A;
/// the faces carry thrust. So, with W the load,
///   c A / (2 W) ≤ Δ(DP/W) ≤ (tan φ − tan δ) + c A / W + 0.1, and Δ(DP/W) > 0:
/// the first term of the upper bound is the whole load sheared on soil instead of the
/// interface, the 0.1 W bounds the face thrust and the larger tip radius. `held` lists the
/// slips where the band does not hold yet: their figures are printed, not asserted.
fn check_gain_band(soil: &str, cohesion: f64, held: &[f64]) {
    let mut failures = Vec::new();
    let (runs, tan_phi, tan_delta) = grouser_gains(soil);
    for (s, smooth, grousered) in runs {
        let gain = grousered.dp / grousered.load - smooth.dp / smooth.load;
        let cohesive = cohesion * grousered.trapped_area / grousered.load;
        let (lower, upper) = (0.5 * cohesive, tan_phi - tan_delta + cohesive + 0.1);
        eprintln!(
            "{soil} s = {s}: DP/W smooth {:.4} (h {:.4} m, sinkage {:.1} mm), grousered {:.4} \
             (h {:.4} m, sinkage {:.1} mm), gain {gain:.4}; tan φ − tan δ = {:.4}; trapped area \
             {:.4} m², c A / W = {cohesive:.4}; band [{lower:.4}, {upper:.4}]",
            smooth.dp / smooth.load,
            smooth.spacing,
            smooth.sinkage * 1e3,
            grousered.dp / grousered.load,
            grousered.spacing,
            grousered.sinkage * 1e3,
            tan_phi - tan_delta,
            grousered.trapped_area,
        );
        if held.contains(&s) {
            eprintln!("{soil} s = {s}: band not asserted (open, issue 7)");
        } else if gain <= 0.0 {
            failures.push(format!("s = {s}: grousers lowered DP/W by {:.4}", -gain));
        } else if gain < lower || gain > upper {
            failures.push(format!(
                "s = {s}: gain {gain:.4} outside the band [{lower:.4}, {upper:.4}]"
            ));
        }
    }
    assert!(failures.is_empty(), "{soil}: {}", failures.join("; "));
}

/// mss-d (c = 13.4 Pa, φ = 32°) holds the band at all three slips. Measured (δ = 21.3°,
/// W = the rig's weight, `scm.gap_fill` on): gains +0.139, +0.137 and +0.008 at s = 0.5, 0.7
/// and 0.9 against tan φ − tan δ = 0.234 (at s = 0.9 twelve runs of the grousered wheel give
/// +0.016 ± 0.004: one run scatters by 0.01–0.02 W); the smooth wheel pulls DP/W 0.26–0.28, below
/// tan δ = 0.39. At s = 0.9 the grousered wheel carries the soil between its grousers out
/// behind it and digs in (62 mm against the smooth wheel's 26 mm), so its gain is small.
/// Without the gap fill it stood on its grouser tips, dug to 99 mm and lost 0.14 W.
#[test]
fn grousers_raise_drawbar_pull_on_mss_d_within_the_stated_band() {
    check_gain_band("mss-d", 13.4, &[]);
}

/// The runaway of a grousered wheel slipping at 90 % on mss-d, and what ends it. With
/// neither the gap fill nor the passive faces, the grousers dig a hole whose walls the Bekker
/// law holds at the column's strength at that depth (100–200 kPa on a grouser's face), and
/// the wheel pulled DP/W = 1.53 (317 N, 95 N·m; measured), far above tan φ + c A / W = 0.63.
/// Holding the faces to the passive earth pressure of the soil they push
/// (`scm.passive_faces`, Rankine with the wheel's ground pressure as surcharge) ended it:
/// DP/W 0.25, the wheel standing on its tips and digging in (103 mm). With the soil carried
/// between the grousers (`scm.gap_fill`, on by default) the gaps bear on the tip cylinder:
/// measured DP/W 0.32 (67 N, 26 N·m, 62 mm), 0.36 without the passive faces, 0.52 with the
/// loose deposits off. Each case on by default or with one switch off stays below the
/// Coulomb limit tan φ + c A / W plus the passive resistance of the grouser faces (bounded
/// here by 0.2 W) and pulls; the default also stays below T / r_tip. DP is not bounded by
/// T / r_tip in general (the normal resultant lies behind the axle of a wheel that digs in
/// at the rear).
#[test]
fn a_grousered_wheel_slipping_at_90_percent_is_held_to_coulomb_by_the_passive_faces() {
    let h = grouser_grid(1.0);
    let run = |scm: &str| drawbar_with("mss-d", 0.9, true, Some(h), None, scm);
    let ((bare, tips), (on, firm)) = rayon::join(
        || {
            rayon::join(
                || {
                    run("[scm]
passive_faces = false
gap_fill = false
")
                },
                || {
                    run("[scm]
gap_fill = false
")
                },
            )
        },
        || {
            rayon::join(
                || run(""),
                || {
                    run("[scm]
loose_deposits = false
")
                },
            )
        },
    );
    let r_tip = 0.26;
    let coulomb = 32f64.to_radians().tan() + 0.2;
    for (name, r) in [
        ("gap fill and passive faces off", &bare),
        ("gap fill off (passive faces on)", &tips),
        ("default (gap fill, passive faces, loose deposits)", &on),
        ("loose deposits off", &firm),
    ] {
        eprintln!(
            "mss-d s = 0.9, grousered, {name}: DP {:.2} N (DP/W {:.4}), torque {:.2} N·m, \
             T/r_tip {:.2} N, sinkage {:.1} mm",
            r.dp,
            r.dp / r.load,
            r.torque,
            r.torque / r_tip,
            r.sinkage * 1e3
        );
    }
    for (name, r) in [
        ("gap fill off", &tips),
        ("default", &on),
        ("loose deposits off", &firm),
    ] {
        assert!(
            r.dp / r.load < coulomb,
            "{name}: DP/W {:.4} exceeds tan φ + 0.2 = {coulomb:.4}",
            r.dp / r.load
        );
        assert!(
            r.dp > 0.0,
            "{name}: DP {:.2} N: the wheel does not pull",
            r.dp
        );
    }
    assert!(
        on.dp < on.torque / r_tip,
        "default: DP {:.2} N exceeds T / r_tip = {:.2} N",
        on.dp,
        on.torque / r_tip
    );
}

/// dry-sand (c = 1.04 kPa, φ = 28°) holds the band at all three slips (measured gains
/// +0.132, +0.118, +0.129 at s = 0.5, 0.7, 0.9; the grousered wheel sinks 44, 63, 124 mm,
/// the smooth one 34, 42, 50 mm).
#[test]
fn grousers_raise_drawbar_pull_on_dry_sand_within_the_stated_band() {
    check_gain_band("dry-sand", 1.04e3, &[]);
}

/// The grid of the grousered test wheel at a preset factor (1 normal, ½ fine: half the normal
/// target, odd across the width, clear of the grouser pitch — the grid "refined once").
/// Halving the normal spacing itself would put the wheel's side edges on node columns, where
/// the covered width jumps by a column.
fn grouser_grid(factor: f64) -> f64 {
    use regolith::scene::fidelity::{GrouserSpacing, wheel_grid_spacing};
    let model = grousered_wheel();
    let w = &model.wheels[0].params;
    let g = w.grousers.expect("the test wheel has grousers");
    let grousers = GrouserSpacing {
        thickness: g.thickness,
        height: g.height,
        count: g.count,
    };
    wheel_grid_spacing(w.radius, w.width, Some(grousers), factor)
}

/// Issue 7: under 5 % when the grid is refined once. Measured (the default window of 8
/// pitches, gap fill, loose deposits and passive faces on; b_eff at least the soil's smallest
/// plate, one b_eff per wheel): at s = 0.7 mss-d 86.35 N at the normal 7.14 mm, 87.36 N at
/// the fine 3.85 mm (1.2 %), dry-sand 78.97 and 81.31 N (2.9 %); at s = 0.5 mss-d 87.82 and
/// 87.61 N (0.2 %), dry-sand 79.06 and 82.06 N (3.7 %). With b_eff ≥ 2h alone mss-d was
/// 83.8 N at s = 0.7 (2.7 %) and 86.2 N at s = 0.5 (1.6 %) on the fine grid. At s = 0.9 the
/// window mean's standard error (3.8–5.6 N, 6–10 %) exceeds the tolerance itself; twelve runs
/// per grid pull 2.4 ± 1.7 % apart (see the s = 0.9 test below), which one run cannot show. Without the gap fill at s = 0.7: mss-d 86.4 and 84.4 N,
/// dry-sand 99.3 and 99.1 N. Before the normal grid kept clear of the grouser pitch it was
/// 7.9 mm, p/h = 12.9, and mss-d pulled 5.3–7 % above the fine grid there (old soil flow).
const GRID_TOLERANCE: f64 = 0.05;

/// The grousered test wheel on `soil` at slip `s` on the normal grid and on one refined once
/// (checked to be about half the normal spacing), both printed.
fn refined_pair(soil: &str, s: f64) -> (DrawbarRun, DrawbarRun) {
    let (coarse, fine) = rayon::join(
        || drawbar(soil, s, true, None),
        || drawbar(soil, s, true, Some(grouser_grid(0.5))),
    );
    eprintln!(
        "{soil} s = {s}: DP {:.3} N, sinkage {:.2} mm at h = {:.4} m; {:.3} N, {:.2} mm at h = \
         {:.4} m",
        coarse.dp,
        coarse.sinkage * 1e3,
        coarse.spacing,
        fine.dp,
        fine.sinkage * 1e3,
        fine.spacing
    );
    assert!(
        fine.spacing < 0.6 * coarse.spacing,
        "the fine grid {:.4} m is not about half the normal {:.4} m",
        fine.spacing,
        coarse.spacing
    );
    (coarse, fine)
}

#[test]
fn grousered_drawbar_pull_under_one_grid_refinement_and_over_two_window_lengths() {
    use rayon::prelude::*;
    let cases = [
        ("mss-d", 0.5),
        ("mss-d", 0.7),
        ("dry-sand", 0.5),
        ("dry-sand", 0.7),
    ];
    let runs: Vec<(DrawbarRun, DrawbarRun)> = cases
        .par_iter()
        .map(|&(soil, s)| refined_pair(soil, s))
        .collect();
    for ((soil, s), (coarse, fine)) in cases.iter().zip(&runs) {
        assert_rel(
            "grousered drawbar pull, grid refined once (N)",
            coarse.dp,
            fine.dp,
            GRID_TOLERANCE,
        );
        // the window spans whole grouser pitches: its last half agrees with the whole
        let half: Vec<f64> = {
            let t_mid = 0.5 * (coarse.series[0].0 + coarse.series.last().unwrap().0);
            coarse
                .series
                .iter()
                .filter(|(t, _)| *t >= t_mid)
                .map(|(_, f)| *f)
                .collect()
        };
        let whole = coarse.series.iter().map(|(_, f)| *f).sum::<f64>() / coarse.series.len() as f64;
        let last = half.iter().sum::<f64>() / half.len() as f64;
        eprintln!("{soil} s = {s}: DP over 8 pitches {whole:.3} N, over the last 4 {last:.3} N");
        assert_rel(
            "DP over the last 4 grouser pitches vs all 8 (N)",
            last,
            whole,
            0.03,
        );
    }
}

/// Issue 7 at 90 % slip, where the grousered wheel digs in over the whole window: its pull
/// and its sinkage change by less than [`GRID_TOLERANCE`] when the grid is refined once, as
/// means over four runs per grid with the carriage speed moved by k × 0.025 % in run k (one
/// run's pull scatters by 2–4 N, s.d.: the digging is chaotic, and the mean of perturbed runs
/// is its estimator; the standard error of the means' difference is printed). Measured with
/// the CLI's scenes (twelve runs per grid at 7.14 and 3.85 mm, four at 2.72 mm): 60.11, 58.73
/// and 60.52 mm, 65.66 ± 0.90, 64.09 ± 0.66 and 62.96 ± 1.72 N (2.4 ± 1.7 % and 1.8 ± 2.9 %
/// apart). It did not hold while each patch of a wheel took its own b_eff: the finer the
/// grid, the more of the contact fell into small patches at b_min (mss-d, k_c < 0: 15 %
/// softer), and twelve runs per grid pulled 65.43 ± 0.65 and 61.91 ± 0.85 N (5.4 %), four at
/// 2.72 mm 55.8 ± 1.5 N; nor while a patch narrower than the soil's smallest calibrated plate
/// took b_eff = 2h (six runs: 65.4 ± 0.5 and 53.9 ± 2.1 N, 62.2 and 68.4 mm).
#[test]
fn a_grousered_wheel_at_90_percent_slip_pulls_and_sinks_alike_on_a_grid_refined_once() {
    use rayon::prelude::*;
    let d = Design::load(&repo_path("designs/single-wheel/single-wheel.toml"))
        .unwrap()
        .with_key("wheel.grousers", toml_value(GROUSERS))
        .unwrap();
    let runs = 4;
    let jobs: Vec<(Option<f64>, usize)> = [None, Some(grouser_grid(0.5))]
        .into_iter()
        .flat_map(|g| (0..runs).map(move |k| (g, k)))
        .collect();
    let out: Vec<DrawbarRun> = jobs
        .par_iter()
        .map(|&(g, k)| {
            drawbar_at(
                &d,
                "mss-d",
                0.9,
                g,
                "",
                0.2 * (1.0 + k as f64 * REPEAT_SPEED_STEP),
            )
        })
        .collect();
    let (coarse, fine) = out.split_at(runs);
    assert!(
        fine[0].spacing < 0.6 * coarse[0].spacing,
        "the fine grid {:.4} m is not about half the normal {:.4} m",
        fine[0].spacing,
        coarse[0].spacing
    );
    // mean and standard error of the mean over the runs
    let stat = |r: &[DrawbarRun], f: fn(&DrawbarRun) -> f64| {
        let n = r.len() as f64;
        let m = r.iter().map(f).sum::<f64>() / n;
        let var = r.iter().map(|x| (f(x) - m).powi(2)).sum::<f64>() / (n - 1.0);
        (m, (var / n).sqrt())
    };
    let (dp_c, se_c) = stat(coarse, |r| r.dp);
    let (dp_f, se_f) = stat(fine, |r| r.dp);
    let (z_c, _) = stat(coarse, |r| r.sinkage);
    let (z_f, _) = stat(fine, |r| r.sinkage);
    eprintln!(
        "mss-d s = 0.9 over {runs} runs: DP {dp_c:.3} ± {se_c:.3} N, sinkage {:.2} mm at h = \
         {:.4} m; {dp_f:.3} ± {se_f:.3} N, {:.2} mm at h = {:.4} m; the difference's standard \
         error {:.1} % (runs {:?} and {:?} N)",
        z_c * 1e3,
        coarse[0].spacing,
        z_f * 1e3,
        fine[0].spacing,
        100.0 * (se_c * se_c + se_f * se_f).sqrt() / dp_c,
        coarse
            .iter()
            .map(|r| (r.dp * 100.0).round() / 100.0)
            .collect::<Vec<_>>(),
        fine.iter()
            .map(|r| (r.dp * 100.0).round() / 100.0)
            .collect::<Vec<_>>()
    );
    assert_rel(
        "grousered drawbar pull at s = 0.9, mean of four runs, grid refined once (N)",
        dp_c,
        dp_f,
        GRID_TOLERANCE,
    );
    assert_rel(
        "grousered sinkage at s = 0.9, mean of four runs, grid refined once (m)",
        z_c,
        z_f,
        GRID_TOLERANCE,
    );
}

/// (drawbar pull, sinkage) of each of `passes` passes of the grousered test wheel driven at
/// s = 0.3 under 150 N on mss-d over the same track, the terrain kept between them, on a grid
/// of spacing `h`.
fn grousered_passes(h: f64, passes: usize) -> Vec<(f64, f64)> {
    let model = grousered_wheel();
    let text = format!(
        "gravity = 9.81\n[terrain]\nsoil = \"mss-d\"\n[rig]\nkind = \"carriage\"\nslip = 0.3\n\
         load = 150.0\nspeed = 0.2\nsettle = 1.0\nramp = 0.5\n[fidelity]\ngrid_spacing = {h}\n"
    );
    let scene = Scene::from_text(Path::new("inline-scene.toml"), &text).unwrap();
    let mut sim = Simulation::new(&model, &scene, SimOptions::default()).unwrap();
    let n = (sim.timing.duration / sim.dt).round() as usize;
    let mut out = Vec::new();
    for _ in 0..passes {
        for _ in 0..n {
            sim.step().unwrap();
        }
        let o = sim.snapshot();
        assert!(o.complete(), "the run failed: {:?}", o.failure);
        out.push((o.stats["drawbar_pull_n"].mean, o.metrics["sinkage_m.wheel"]));
        sim.restart_keeping_terrain();
    }
    out
}

/// A grousered wheel in its own rut, on grids that resolve its grousers: the passes of a
/// rover's middle and rear wheels, where the gap fill takes soil a wheel has already loosened
/// and laid behind. Each pass changes by less than [`GRID_TOLERANCE`] when the grid is refined
/// once. Measured (s = 0.3, mss-d): pass 1 72.04 N / 16.77 mm at 7.14 mm and 73.28 N /
/// 16.52 mm at 3.85 mm; pass 2 87.92 N / 19.00 mm and 87.70 N / 18.73 mm. The grousers dig
/// the rut deeper at each pass and pull more in it (the first pass compacted the soil they
/// bear on). Measured over 6 s passes (window 3–6 s), on a grid too coarse for the grousers
/// the wheel is the cylinder through their tips and behaves otherwise (1.33 cm: 84.39 N /
/// 13.17 mm, then 68.42 N / 14.86 mm, against 71.78 and 87.31 N at 7.14 mm): it
/// loses pull in its rut, as a smooth wheel does (82.20 → 63.55 N on a 1 cm grid), since it
/// bears on the rut floor over a shorter patch and mobilises less Janosi shear there. The
/// exomars-size wheel (r 0.1425 m, 12 grousers 8 × 3 mm, flexible, 376 N) over three passes:
/// 169.6, 201.7, 204.0 N on a 3 mm grid, 168.2, 197.6, 206.5 N on a 2 mm grid, and 163.0,
/// 129.4, 115.7 N on the coarse preset's 1.33 cm.
#[test]
fn a_grousered_wheel_in_its_own_rut_converges_under_one_grid_refinement() {
    use rayon::prelude::*;
    let grids = [grouser_grid(1.0), grouser_grid(0.5)];
    let runs: Vec<Vec<(f64, f64)>> = grids.par_iter().map(|&h| grousered_passes(h, 2)).collect();
    for (pass, (coarse, fine)) in runs[0].iter().zip(&runs[1]).enumerate() {
        eprintln!(
            "pass {}: DP {:.3} N, sinkage {:.2} mm at h = {:.4} m; {:.3} N, {:.2} mm at h = {:.4} m",
            pass + 1,
            coarse.0,
            coarse.1 * 1e3,
            grids[0],
            fine.0,
            fine.1 * 1e3,
            grids[1]
        );
        assert_rel(
            &format!("pass {}: drawbar pull, grid refined once (N)", pass + 1),
            coarse.0,
            fine.0,
            GRID_TOLERANCE,
        );
        assert_rel(
            &format!("pass {}: sinkage, grid refined once (m)", pass + 1),
            coarse.1,
            fine.1,
            GRID_TOLERANCE,
        );
    }
    // the second pass digs deeper into the rut the first left
    let (first, second) = (runs[1][0], runs[1][1]);
    assert!(
        second.1 > first.1,
        "the second pass sank {:.2} mm, no deeper than the first's {:.2} mm",
        second.1 * 1e3,
        first.1 * 1e3
    );
}

/// Issue 7, the flexible rim as a continuous band (`scm.continuous_rim`): each node's
/// deflection interpolated between the two segment centres beside it, its force shared by
/// the same weights, the coupled equilibria solved by Gauss–Seidel. The smooth test wheel
/// with exomars' rim properties per circumference (k_r 5.26e5 N/m², c 1.37e3 N·s/m²) under
/// 150 N on mss-d at s = 0.3, 1 cm grid. Independent segments (the default) step at their
/// boundaries, and the steps pass the patch at the segment pitch: their pull depends on the
/// segment count (90.4, 87.4 N at 48, 96 segments; at 192, arcs of 8.2 mm under the 1 cm grid,
/// the rim sinks 22 mm where 16 mm is right) and swings step to step. The continuous band
/// measured 95.0, 97.5 and 97.9 N at 48, 96 and 192 segments (0.4 % from 96 to 192; 98.0 N
/// at 96 and 192 segments on a 5 mm grid), a per-step standard deviation of the pull of
/// 1.08 N against the segmented rim's 5.81 N at 96 (the rigid wheel's 1.80 N), sinkage
/// 10.3 mm against the rigid wheel's 12.9 mm, and with k_r = 1e10 the rigid wheel's pull to
/// 0.004 %.
#[test]
fn a_continuous_flexible_rim_converges_with_its_segment_count_and_does_not_swing_with_it() {
    use rayon::prelude::*;
    let flexible = |k_r: f64, segments: u32| {
        let d = Design::load(&repo_path("designs/single-wheel/single-wheel.toml")).unwrap();
        let spec =
            format!("{{ radial_stiffness = {k_r}, damping = 1.37e3, segments = {segments} }}");
        d.with_key("wheel.flexible", toml_value(&spec)).unwrap()
    };
    let rigid = Design::load(&repo_path("designs/single-wheel/single-wheel.toml")).unwrap();
    let continuous = "[scm]\ncontinuous_rim = true\n";
    let cases: Vec<(Design, &str)> = vec![
        (flexible(5.26e5, 96), continuous),
        (flexible(5.26e5, 192), continuous),
        (flexible(5.26e5, 96), ""),
        (flexible(1e10, 48), continuous),
        (rigid, ""),
    ];
    let runs: Vec<DrawbarRun> = cases
        .par_iter()
        .map(|(d, extra)| drawbar_of(d, "mss-d", 0.3, None, extra))
        .collect();
    let spread = |r: &DrawbarRun| {
        let n = r.series.len() as f64;
        let mean = r.series.iter().map(|p| p.1).sum::<f64>() / n;
        (r.series.iter().map(|p| (p.1 - mean).powi(2)).sum::<f64>() / n).sqrt()
    };
    let [c96, c192, s96, stiff, rigid] = &runs[..] else {
        unreachable!()
    };
    for (what, r) in [
        ("continuous, 96 segments", c96),
        ("continuous, 192 segments", c192),
        ("segmented, 96 segments", s96),
        ("continuous, k_r = 1e10", stiff),
        ("rigid", rigid),
    ] {
        eprintln!(
            "{what}: DP {:.3} N (per-step standard deviation {:.3} N), sinkage {:.2} mm",
            r.dp,
            spread(r),
            r.sinkage * 1e3
        );
    }
    assert_rel(
        "continuous rim: DP at 192 against 96 segments (N)",
        c192.dp,
        c96.dp,
        0.01,
    );
    assert_rel(
        "continuous rim with k_r = 1e10 against the rigid wheel: DP (N)",
        stiff.dp,
        rigid.dp,
        0.01,
    );
    assert_rel(
        "continuous rim with k_r = 1e10 against the rigid wheel: sinkage (m)",
        stiff.sinkage,
        rigid.sinkage,
        0.01,
    );
    assert!(
        spread(c96) < 0.3 * spread(s96),
        "the continuous rim's pull swings {:.3} N per step against the segmented rim's {:.3} N \
         (expected below 0.3 of it)",
        spread(c96),
        spread(s96)
    );
    assert!(
        c96.sinkage < 0.9 * rigid.sinkage,
        "the continuous rim sinks {:.2} mm against the rigid wheel's {:.2} mm (expected 10 % less)",
        c96.sinkage * 1e3,
        rigid.sinkage * 1e3
    );
}

/// The SCM counters of the grousered test wheel driven at slip `s` under 150 N on `soil` (a
/// scene value: a name in quotes or an inline table) for `duration` seconds (resolved grid,
/// default switches but the `scm` keys in `extra`).
fn gap_counters(
    soil: &str,
    s: f64,
    duration: f64,
    extra: &str,
) -> std::collections::HashMap<String, f64> {
    let model = grousered_wheel();
    let text = format!(
        "gravity = 9.81\nduration = {duration}\nwindow = [{}, {duration}]\n[terrain]\n\
         soil = {soil}\n[rig]\nkind = \"carriage\"\nslip = {s}\nload = 150.0\n\
         speed = 0.2\nsettle = 1.0\nramp = 0.5\n[fidelity]\ngrid_spacing = {}\n[scm]\n{extra}\n",
        duration - 1.0,
        grouser_grid(1.0)
    );
    let scene = Scene::from_text(Path::new("inline-scene.toml"), &text).unwrap();
    completed_scm_counters(stepped(&model, &scene, false))
}

/// The SCM counters of a finished simulation, which must have completed.
fn completed_scm_counters(sim: Simulation) -> std::collections::HashMap<String, f64> {
    use regolith::contact::ContactModel;
    let counters = sim.scm().unwrap().counters().into_iter().collect();
    let out = sim.finish();
    assert!(out.complete(), "the run failed: {:?}", out.failure);
    counters
}

/// The single-wheel test design with the grousers [`GROUSERS`].
fn grousered_wheel() -> Model {
    let d = Design::load(&repo_path("designs/single-wheel/single-wheel.toml")).unwrap();
    Model::compile(&d.with_key("wheel.grousers", toml_value(GROUSERS)).unwrap()).unwrap()
}

/// The soil the gaps of an exomars-size grousered wheel (r 0.1425 m, b 0.12 m, 12 grousers
/// 8 × 3 mm) take in on mss-d at s = 0.3 on a 3 mm grid that resolves them, with the rim
/// radial stiffness `k_r` (N/m per m of rim) and 48 segments, segmented or (`continuous`)
/// as a continuous band, under 75 N (m³; the run must complete).
fn flexible_gap_taken(k_r: f64, continuous: bool) -> f64 {
    let d = Design::load(&repo_path("designs/single-wheel/single-wheel.toml")).unwrap();
    let d = d
        .with_key("wheel.radius", toml::Value::Float(0.1425))
        .unwrap()
        .with_key("wheel.width", toml::Value::Float(0.12))
        .unwrap()
        .with_key(
            "wheel.grousers",
            toml_value("{ count = 12, height = 0.008, thickness = 0.003 }"),
        )
        .unwrap()
        .with_key(
            "wheel.flexible",
            toml_value(&format!(
                "{{ radial_stiffness = {k_r}, damping = 1.37e3, segments = 48 }}"
            )),
        )
        .unwrap();
    let model = Model::compile(&d).unwrap();
    let text = "gravity = 9.81\nduration = 3.0\nwindow = [2.5, 3.0]\n[terrain]\nsoil = \"mss-d\"\n\
                [rig]\nkind = \"carriage\"\nslip = 0.3\nload = 75.0\nspeed = 0.2\nsettle = 1.0\n\
                ramp = 0.5\n[fidelity]\ngrid_spacing = 0.003\n";
    let text = format!("{text}[scm]\ncontinuous_rim = {continuous}\n");
    let scene = Scene::from_text(Path::new("inline-scene.toml"), &text).unwrap();
    completed_scm_counters(stepped(&model, &scene, false))["scm.gap.taken_m3"]
}

/// A flexible rim's full gaps take in the soil inside them, not the soil the deflected rim
/// bears on. With the deflection left out of the gaps' reference the soft rim took the
/// soil under every deflection increase: 16 times the stiff rim's volume here (4.5e-3
/// against 2.8e-4 m³, measured), and an exomars rover on a 3 mm grid sank through its soil
/// in 0.4 s. Measured now: soft rim (exomars' 5.26e5 N/m²) 2.00e-4 m³ against the stiff
/// one's (× 1000) 1.79e-4 m³; asserted within 2 times.
///
/// The same with the rim a continuous band (`scm.continuous_rim`): the gaps' reference must
/// lift with the band's interpolated deflection at the node's wheel angle, as the band
/// does. With the facet's own segment's deflection there the band's gaps took 9.13e-4 m³
/// (4.6 times the segmented rim's), pulled 36.2 N against 43.0 N, and a grousered single wheel
/// (r 0.25 m, 16 grousers 10 × 8 mm, 150 N, s = 0.5, 3.85 mm grid) sank 41.6 mm against
/// 22.9 mm in 6 s. Measured now: 1.88e-4 m³ against the segmented rim's 2.00e-4 m³ (44.9 N
/// against 43.0 N; the single wheel 22.7 mm and 105.2 N against 22.9 mm and 104.6 N);
/// asserted within 1.5 times.
#[test]
fn a_flexible_grousered_rim_takes_into_its_gaps_about_what_a_stiff_one_does() {
    use rayon::prelude::*;
    let runs: Vec<f64> = [(5.26e5, false), (5.26e8, false), (5.26e5, true)]
        .par_iter()
        .map(|&(k_r, continuous)| flexible_gap_taken(k_r, continuous))
        .collect();
    let [soft, stiff, band] = runs[..] else {
        unreachable!()
    };
    eprintln!(
        "gap soil taken in: soft rim {soft:.4e} m³, stiff rim {stiff:.4e} m³, soft continuous \
         rim {band:.4e} m³"
    );
    assert!(stiff > 0.0, "the stiff rim's gaps took nothing");
    assert!(
        soft <= 2.0 * stiff,
        "soft rim {soft:.4e} m³ against stiff {stiff:.4e} m³ (tolerance 2×)"
    );
    assert!(
        band <= 1.5 * soft && band >= soft / 1.5,
        "soft continuous rim {band:.4e} m³ against the segmented one's {soft:.4e} m³ \
         (tolerance 1.5×)"
    );
}

/// `scm.gap_fill`: on mss-d at 90 % slip the rim presses the soil between the grousers, the
/// gaps fill, and the soil they take in is carried and laid behind the wheel with its volume
/// kept to round-off (taken = laid + still carried). On a firm soil (mss-d's strength with
/// n = 1, k_φ = 2e8 Pa/m, no slip-sinkage; measured sinkage 4.1 mm at s = 0.5) the wheel
/// sinks less than its 10 mm grousers: the rim never reaches the soil and no gap fills (the
/// tips and flanks alone carry the wheel).
#[test]
fn the_soil_between_grousers_is_carried_and_laid_behind_and_a_shallow_wheel_fills_no_gap() {
    let firm = r#"{ base = "mss-d", n = 1.0, k_c = 0.0, k_phi = 2e8 }"#;
    let (heavy, light) = rayon::join(
        || gap_counters("\"mss-d\"", 0.9, 4.0, ""),
        || gap_counters(firm, 0.5, 3.0, "slip_sinkage = \"off\""),
    );
    let c = |m: &std::collections::HashMap<String, f64>, k: &str| m.get(k).copied().unwrap();
    let (taken, laid, carried) = (
        c(&heavy, "scm.gap.taken_m3"),
        c(&heavy, "scm.gap.laid_m3"),
        c(&heavy, "scm.gap.carried_m3"),
    );
    eprintln!(
        "mss-d, s = 0.9: full-gap node-steps {}, taken {taken:.4e} m³, laid {laid:.4e} m³, \
         carried {carried:.4e} m³; firm soil, s = 0.5: full-gap node-steps {}, gap node-steps {}",
        c(&heavy, "scm.full_gap_nodes"),
        c(&light, "scm.full_gap_nodes"),
        c(&light, "scm.gap_nodes"),
    );
    assert!(
        c(&heavy, "scm.full_gap_nodes") > 0.0,
        "no gap filled on mss-d"
    );
    assert!(taken > 0.0 && laid > 0.0, "taken {taken:e}, laid {laid:e}");
    // (each counter sums millions of node-steps, each rounded at 1e-16: the identity is
    // exact per transfer, and the sums' round-off, 1.0e-12 of `taken` here, grows with their
    // length)
    assert!(
        (taken - laid - carried).abs() <= 1e-10 * taken,
        "volume: taken {taken:e} against laid + carried {:e}",
        laid + carried
    );
    assert_eq!(
        c(&light, "scm.full_gap_nodes"),
        0.0,
        "a gap filled on firm soil"
    );
}

/// The shipped single-wheel drawbar scene (lunar-nominal, s = 0.2) for a rigid wheel or a
/// flexible rim of stiffness `kr`, every step recorded.
fn lunar_drawbar(kr: Option<f64>) -> Outcome {
    let model = match kr {
        Some(kr) => single_wheel(&[("wheel.flexible.radial_stiffness", kr)]),
        None => single_wheel(&[]),
    };
    let text =
        std::fs::read_to_string(repo_path("objectives/scenes/single-wheel-drawbar.toml")).unwrap();
    let scene = Scene::from_text(Path::new("single-wheel-drawbar.toml"), &text).unwrap();
    let sim = stepped(&model, &scene, true);
    let out = sim.finish();
    assert!(out.complete(), "the run failed: {:?}", out.failure);
    out
}

fn window_column(out: &Outcome, name: &str) -> Vec<f64> {
    let t = out.series.column("time").unwrap();
    let x = out
        .series
        .column(name)
        .unwrap_or_else(|| panic!("no channel {name}"));
    t.into_iter()
        .zip(x)
        .filter(|(t, _)| *t >= out.window[0] && *t <= out.window[1])
        .map(|(_, x)| x)
        .collect()
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// Rigid, very stiff (k_r = 1e12 N/m²) and soft (k_r = 2e5 N/m²) rims on the lunar drawbar
/// scene, run once for the three tests below.
fn rim_runs() -> &'static [Outcome; 3] {
    use std::sync::OnceLock;
    static RUNS: OnceLock<[Outcome; 3]> = OnceLock::new();
    RUNS.get_or_init(|| {
        let (rigid, (stiff, soft)) = rayon::join(
            || lunar_drawbar(None),
            || rayon::join(|| lunar_drawbar(Some(1e12)), || lunar_drawbar(Some(2e5))),
        );
        [rigid, stiff, soft]
    })
}

#[test]
fn a_rim_of_near_infinite_stiffness_equals_the_rigid_wheel_within_one_percent() {
    let [rigid, stiff, _] = rim_runs();
    for key in ["sinkage_m.wheel", "drawbar_pull_n", "drive_torque_nm.drive"] {
        assert_rel(
            &format!("{key}, k_r = 1e12 N/m² vs the rigid wheel"),
            stiff.metrics[key],
            rigid.metrics[key],
            0.01,
        );
    }
}

/// The case: the rim's critical pressure p_cr = k_r (0.01 r) / b is the ground pressure that
/// deflects its bottom by 1 % of the radius (below it the rim acts rigid). The rigid wheel's
/// mean ground pressure p_g = W / (b L), L its contact length on the soil, exceeds it for
/// k_r = 2e5 N/m² on lunar-nominal, so the rim flattens, spreads the load over a longer contact
/// and sinks less (sinkage from the deflected lowest rim point); the margin stated: at least
/// 10 % less sinkage than the rigid wheel at the same load.
#[test]
fn a_soft_rim_above_its_critical_pressure_sinks_less_than_the_rigid_wheel_at_equal_load() {
    let [rigid, _, soft] = rim_runs();
    let (r, b, kr) = (0.25, 0.15, 2e5);
    let length = rigid.metrics["contact_length_m.wheel"];
    let load = rigid.metrics["wheel_load_n.wheel"];
    let p_g = load / (b * length);
    let p_cr = kr * 0.01 * r / b;
    eprintln!(
        "rigid: W {load:.1} N, L {length:.4} m, p_g {p_g:.0} Pa; rim k_r {kr:.0e}: p_cr {p_cr:.0} Pa; \
         soft rim: W {:.1} N, L {:.4} m, deflection {:.4} m",
        soft.metrics["wheel_load_n.wheel"],
        soft.metrics["contact_length_m.wheel"],
        soft.metrics["rim_deflection_m.wheel"],
    );
    assert!(p_g > p_cr, "the case: p_g {p_g:.0} Pa ≤ p_cr {p_cr:.0} Pa");
    assert_rel(
        "wheel load, soft rim vs rigid (N)",
        soft.metrics["wheel_load_n.wheel"],
        load,
        0.01,
    );
    let (zs, zr) = (
        soft.metrics["sinkage_m.wheel"],
        rigid.metrics["sinkage_m.wheel"],
    );
    eprintln!(
        "sinkage: soft rim {zs:.5} m, rigid {zr:.5} m, {:.1} % less",
        100.0 * (1.0 - zs / zr)
    );
    assert!(
        zs <= 0.9 * zr,
        "soft-rim sinkage: measured {zs:.5} m, reference ≤ 0.9 × rigid {zr:.5} m"
    );
}

/// The segment equilibrium is solved each step, never lagged: a flip-flop between steps would
/// reverse the deflection's change at every step. The bottom deflection jumps when the lowest
/// point passes from one segment to the next (48 times a turn), so the measure is the median
/// second difference (the jumps are rare) and the count of reversals.
#[test]
fn a_soft_rim_shows_no_step_to_step_oscillation_of_deflection() {
    let [_, _, soft] = rim_runs();
    let d = window_column(soft, "rim_deflection_m.wheel");
    let m = mean(&d);
    let mut second: Vec<f64> = d
        .windows(3)
        .map(|w| (w[2] - 2.0 * w[1] + w[0]).abs())
        .collect();
    second.sort_by(f64::total_cmp);
    let median = second[second.len() / 2];
    // reversals of the step-to-step change larger than 1e-4 of the deflection
    let flips = d
        .windows(3)
        .filter(|w| {
            let (a, b) = (w[1] - w[0], w[2] - w[1]);
            a * b < 0.0 && a.abs().min(b.abs()) > 1e-4 * m
        })
        .count();
    eprintln!(
        "soft rim over {} steps: mean deflection {m:.3e} m, median second difference {median:.3e} m, \
         {flips} reversals above 1e-4 δ",
        d.len()
    );
    assert!(m > 1e-3, "the soft rim deflects: mean {m:.3e} m");
    assert!(
        median < 1e-4 * m,
        "median second difference of deflection: measured {median:.3e} m, tolerance {:.3e} m (1e-4 δ)",
        1e-4 * m
    );
    assert!(
        flips < d.len() / 100,
        "step-to-step reversals of deflection: measured {flips}, tolerance {} (1 % of steps)",
        d.len() / 100
    );
}
