//! Soil Contact Model, part 2: soil flow — volume bookkeeping, erosion to repose, no
//! avalanche of a steep base, bulldozing, multi-pass, side-wall pressure in ruts,
//! slip-sinkage, and the deformed-soil outputs.

use std::path::Path;

use regolith::contact::scm::ScmCounters;
use regolith::contact::scm::raster::Window;
use regolith::contact::scm::side_wall::Rankine;
use regolith::contact::scm::soil_flow::{EROSION_TOLERANCE, FlowCounters, erode};
use regolith::design::Design;
use regolith::model::Model;
use regolith::scene::sim::SimOptions;
use regolith::scene::{Outcome, Scene, Simulation};
use regolith::terrain::{BaseShape, SoilGrid};

use crate::support::{assert_abs, assert_rel, counter, repo_path};

fn single_wheel() -> Model {
    Model::compile(&Design::load(&repo_path("designs/single-wheel/single-wheel.toml")).unwrap())
        .unwrap()
}

/// The single-wheel bed with a lateral slide (`test_bed.lateral_joint = "carriage_y"`, +y,
/// 1 kg) between the carriage and the vertical slide, held at `rig.lateral_speed`.
fn single_wheel_with_lateral_slide() -> Model {
    let urdf = std::fs::read_to_string(repo_path("designs/single-wheel/single-wheel.urdf"))
        .unwrap()
        .replace(
            "<parent link=\"carriage\"/>\n    <child link=\"slide\"/>",
            "<parent link=\"lateral\"/>\n    <child link=\"slide\"/>",
        )
        .replace(
            "</robot>",
            r#"  <link name="lateral">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.004167" ixy="0" ixz="0" iyy="0.004167" iyz="0" izz="0.001667"/>
    </inertial>
  </link>
  <joint name="carriage_y" type="prismatic">
    <parent link="carriage"/>
    <child link="lateral"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10000" velocity="1"/>
  </joint>
</robot>"#,
        );
    assert!(
        urdf.contains("<parent link=\"lateral\"/>"),
        "the slide was not re-parented"
    );
    let toml = std::fs::read_to_string(repo_path("designs/single-wheel/single-wheel.toml"))
        .unwrap()
        .replace("single-wheel.urdf", "robot.urdf")
        .replace(
            "vertical_joint = \"slide_z\"",
            "vertical_joint = \"slide_z\"\nlateral_joint = \"carriage_y\"",
        );
    let path = crate::support::write_design("lateral-slide", &urdf, &toml);
    let model = Model::compile(&Design::load(&path).unwrap()).unwrap();
    assert!(model.lateral_dof.is_some(), "no lateral slide");
    model
}

/// The SCM benchmark scene's wheel (the single-wheel bed at b = 0.2 m) with `key` set too.
fn benchmark_wheel(key: Option<(&str, toml::Value)>) -> Model {
    let mut design = Design::load(&repo_path("designs/single-wheel/single-wheel.toml"))
        .unwrap()
        .with_key("wheel.width", toml::Value::Float(0.2))
        .unwrap();
    if let Some((key, value)) = key {
        design = design.with_key(key, value).unwrap();
    }
    Model::compile(&design).unwrap()
}

/// A simulation that records no time series (stepping allocates nothing for it).
fn unrecorded<'a>(model: &'a Model, sc: &'a Scene) -> Simulation<'a> {
    let options = SimOptions {
        record_series: false,
        ..SimOptions::default()
    };
    Simulation::new(model, sc, options).unwrap()
}

fn scene(text: &str) -> Scene {
    Scene::from_text(Path::new("inline-scene.toml"), text).unwrap()
}

/// The SCM step allocates nothing once warm, with every stage on (flow, erosion, loose
/// deposits, side walls): the benchmark scene's driven wheel, 0.2 s counted after 1.5 s.
/// Only a new soil tile may allocate (the sparse grid grows where the wheel goes), so the
/// counted steps are checked to touch none.
#[test]
fn a_soil_contact_step_allocates_nothing_after_warm_up() {
    use crate::rover_hard_ground::{
        allocations_on_this_thread as allocations_so_far, assert_the_allocation_counter_counts,
    };
    assert_the_allocation_counter_counts();
    let model = benchmark_wheel(None);
    let sc = Scene::load(&repo_path("objectives/scenes/scm-benchmark.toml")).unwrap();
    let mut sim = unrecorded(&model, &sc);
    for _ in 0..3000 {
        sim.step().expect("warm-up step");
    }
    let tiles = sim.scm().unwrap().grid.stats().tiles_allocated;
    let before = allocations_so_far();
    for _ in 0..400 {
        sim.step().expect("counted step");
    }
    let allocations = allocations_so_far() - before;
    let scm = sim.scm().unwrap();
    eprintln!(
        "single wheel on SCM: {allocations} allocations in 400 steps after 3000 (to t = {:.3} s; \
         {:.1} contact nodes per step, {} erosion passes)",
        sim.state.time,
        scm.counters.contact_nodes as f64 / scm.counters.steps.max(1) as f64,
        scm.flow.erosion_passes
    );
    assert_eq!(
        scm.grid.stats().tiles_allocated,
        tiles,
        "the counted steps reached a new soil tile (move the window)"
    );
    assert_eq!(allocations, 0, "allocations in 400 SCM steps after warm-up");
}

/// Each wheel keeps the soil of its window from step to step, reading the grid again only
/// when the window moves or another write (erosion, a gap's soil laid behind) touched it:
/// after every step the kept windows equal the grid. A grousered wheel on a grid that
/// resolves its grousers, so that full gaps take soil in the evaluation (written back at the
/// commit) and lay it behind, with soil flow, erosion and loose deposits on. (One wheel: the
/// soil laid behind lands outside its own window; the windows of other wheels it may land in
/// are read again whenever any gap lays soil.)
#[test]
fn the_soil_windows_kept_between_steps_equal_the_grid() {
    let grousers: toml::Value =
        toml::from_str::<toml::Table>("g = { count = 12, height = 0.015, thickness = 0.012 }")
            .unwrap()["g"]
            .clone();
    let model = benchmark_wheel(Some(("wheel.grousers", grousers)));
    let sc = Scene::load(&repo_path("objectives/scenes/scm-benchmark.toml"))
        .unwrap()
        .with_key("rig.slip", toml::Value::Float(0.5))
        .unwrap();
    let mut sim = unrecorded(&model, &sc);
    for step in 0..8000 {
        sim.step().expect("step");
        let off = sim.scm().unwrap().kept_windows_off_the_grid();
        assert_eq!(
            off, 0,
            "step {step}: {off} kept window nodes differ from the grid"
        );
    }
    let scm = sim.scm().unwrap();
    eprintln!(
        "8000 steps: {} full-gap node-steps, {:.3e} m³ taken by gaps and {:.3e} m³ laid \
         behind, {} erosion passes; the kept windows always equal the grid",
        scm.counters.full_gap_nodes,
        scm.counters.gap_taken_m3,
        scm.counters.gap_laid_m3,
        scm.flow.erosion_passes
    );
    assert!(
        scm.counters.full_gap_nodes > 0,
        "no gap filled: the case tests too little"
    );
    assert!(
        scm.counters.gap_laid_m3 > 0.0,
        "no gap laid its soil behind"
    );
    assert!(
        scm.flow.erosion_passes > 0 && scm.flow.eroded > 0.0,
        "no erosion moved soil"
    );
}

/// Step a simulation to its end.
fn run_to_end(sim: &mut Simulation) {
    let n = (sim.timing.duration / sim.dt).round() as usize;
    for _ in 0..n {
        if sim.step().is_err() {
            break;
        }
    }
}

fn mean(out: &Outcome, name: &str) -> f64 {
    *out.metrics
        .get(name)
        .unwrap_or_else(|| panic!("no metric {name}"))
}

/// Dead load for a total vertical load W on the bed at gravity g.
fn dead_load(model: &Model, w: f64, g: f64) -> f64 {
    let b = model.dof_body[model.vertical_dof.unwrap()];
    let moving: f64 = (0..model.bodies.len())
        .filter(|&i| model.is_ancestor(b, i))
        .map(|i| model.bodies[i].inertial.mass)
        .sum();
    w - moving * g
}

fn wheel_text(model: &Model, rig: &str, scm: &str) -> String {
    let g = 1.62;
    format!(
        r#"
gravity = {g}
[terrain]
soil = "lunar-nominal"
[rig]
kind = "carriage"
load = {}
speed = 0.1
{rig}
[fidelity]
grid_spacing = 0.01
[scm]
pressure_distribution = "uniform"
{scm}
"#,
        dead_load(model, 62.1, g)
    )
}

/// Σ (z_ref − z0) h² over the grid: the volume above the original surface (m³).
fn volume_above_z0(grid: &SoilGrid) -> f64 {
    let h = grid.spacing();
    grid.tiles()
        .flat_map(|t| t.nodes.iter())
        .map(|n| (n.z_ref - n.z0) * h * h)
        .sum()
}

#[test]
fn displaced_volume_is_compacted_or_deposited_exactly_and_erosion_reaches_repose() {
    let model = single_wheel();
    let sc = scene(&wheel_text(
        &model,
        "slip = 0.2",
        "soil_flow = true\nerosion = true",
    ));
    let mut sim = Simulation::new(&model, &sc, SimOptions::default()).unwrap();
    run_to_end(&mut sim);
    // erosion runs every `scm.erosion_interval` (2.5 ms, five steps): the slopes below are
    // checked just after a pass
    let mut extra = 0;
    while !sim.scm().unwrap().eroded_last_step() {
        sim.step().unwrap();
        extra += 1;
        assert!(extra < 10, "no erosion pass in 10 steps");
    }
    let scm = sim.scm().unwrap();
    let f = scm.flow;
    assert!(
        f.erosion_passes > 0 && f.erosion_passes < scm.counters.steps,
        "erosion passes {} in {} steps: not every step",
        f.erosion_passes,
        scm.counters.steps
    );
    eprintln!(
        "displaced {:.4e} m³, compacted {:.4e}, deposited {:.4e}, eroded {:.4e}, erosion residual {:.2e}",
        f.displaced, f.compacted, f.deposited, f.eroded, f.erosion_residual
    );
    assert!(
        f.deposited > 0.0 && f.eroded > 0.0,
        "no flow happened: {f:?}"
    );
    assert!(
        f.residual <= 1e-9 * f.displaced,
        "per-step |displaced − compacted − deposited| {:.3e} m³ exceeds 1e-9 of the displaced volume {:.3e}",
        f.residual,
        f.displaced
    );
    assert_rel(
        "total displaced = compacted + deposited (m³)",
        f.compacted + f.deposited,
        f.displaced,
        1e-9,
    );
    // erosion only moves soil: the volume above z0 is what was deposited, less the loose soil
    // pressed out again (none unless `scm.loose_deposits`)
    assert_rel(
        "volume above z0 after erosion (m³)",
        volume_above_z0(&scm.grid),
        f.deposited - f.pressed,
        1e-9,
    );
    // no pair whose upper node holds soil that may slide is steeper than repose (+ tolerance):
    // soil above z0, or with `scm.loose_deposits` (the default) loose soil; the rest (a
    // compacted rut's wall) stands as the wheel left it
    let tan_psi = scm.cfg.soil.repose_angle.tan();
    let h = scm.grid.spacing();
    let loose = scm.cfg.options.loose_deposits;
    let movable = |n: &regolith::terrain::Node| {
        if loose { n.loose } else { n.z_ref - n.z0 }
    };
    // nodes held by the wheel in the last step are out of erosion's reach
    let nodes = || {
        scm.grid.tiles().flat_map(|t| {
            t.nodes.iter().enumerate().map(move |(k, n)| {
                (
                    t.origin.0 + (k % 32) as i64,
                    t.origin.1 + (k / 32) as i64,
                    n,
                )
            })
        })
    };
    let last = nodes().map(|(_, _, n)| n.stamp).max().unwrap();
    // with loose deposits, soil slides under the wheel only up to its underside: the
    // nodes within a radius of the last patch, across its width, are under that roof
    let (mut i0, mut i1, mut j0, mut j1) = (i64::MAX, i64::MIN, i64::MAX, i64::MIN);
    for (i, j, n) in nodes() {
        if n.stamp == last {
            (i0, i1, j0, j1) = (i0.min(i), i1.max(i), j0.min(j), j1.max(j));
        }
    }
    let reach = (model.wheels[0].params.radius / h).ceil() as i64;
    let roofed =
        |i: i64, j: i64| loose && (i0 - reach..=i1 + reach).contains(&i) && (j0..=j1).contains(&j);
    let mut worst: f64 = 0.0;
    let mut checked = 0;
    for (i, j, n) in nodes() {
        for (di, dj, run) in [
            (1, 0, h),
            (0, 1, h),
            (1, 1, h * 2f64.sqrt()),
            (-1, 1, h * 2f64.sqrt()),
        ] {
            let m = scm.grid.node(i + di, j + dj);
            if n.stamp == last || m.stamp == last || roofed(i, j) || roofed(i + di, j + dj) {
                continue;
            }
            let (hn, hm) = (n.z_ref - n.z_p, m.z_ref - m.z_p);
            let (up, dh) = if hn >= hm {
                (n, hn - hm)
            } else {
                (&m, hm - hn)
            };
            if movable(up) > 0.0 {
                worst = worst.max(dh / run - tan_psi);
                checked += 1;
            }
        }
    }
    eprintln!(
        "{checked} pairs with soil that may slide on their upper node (loose deposits: {loose}); \
         steepest {worst:+.3e} against tan ψ"
    );
    assert!(
        checked > 100,
        "only {checked} pairs had soil that may slide"
    );
    assert!(
        worst <= EROSION_TOLERANCE,
        "a slope exceeds tan ψ by {worst:.3e} (tolerance {EROSION_TOLERANCE:.1e})"
    );
}

#[test]
fn a_base_slope_steeper_than_repose_does_not_avalanche() {
    // a 40° plane under soil of repose 32°: pristine soil holds nothing above z0, so it stays;
    // a deposit on it slides down and conserves its volume
    let slope = 40f64.to_radians();
    let mut grid = SoilGrid::new(0.01, BaseShape::Plane { slope }).unwrap();
    for i in 0..3 {
        let n = grid.node_mut(20 + i, 20);
        n.z_ref += 0.004;
        n.loose += 0.004;
    }
    let before = volume_above_z0(&grid);
    let win = Window {
        i0: 0,
        j0: 0,
        ni: 48,
        nj: 40,
    };
    let up = grid.rot_wb().inverse() * nalgebra::Vector3::z();
    let mut c = FlowCounters::default();
    let mut scratch = Default::default();
    for _ in 0..20 {
        erode(
            &mut grid,
            &win,
            0.01,
            32f64.to_radians().tan(),
            [up.x, up.y, up.z],
            1,
            None,
            true,
            &mut scratch,
            &mut c,
        );
    }
    assert_rel(
        "volume above z0 on a 40° base (m³)",
        volume_above_z0(&grid),
        before,
        1e-9,
    );
    let mut lowest: f64 = 0.0;
    for j in 0..40 {
        for i in 0..48 {
            let n = grid.node(i, j);
            lowest = lowest.min(n.z_ref - n.z0);
        }
    }
    assert_abs(
        "lowest z_ref − z0 (no pristine soil moved) (m)",
        lowest,
        0.0,
        1e-15,
    );
    assert!(c.eroded > 0.0, "the deposit did not slide");
    let far = grid.node(5, 5);
    assert_eq!(far.z_ref, far.z0, "soil far from the deposit moved");
}

/// The soil volume above z0 ahead of the wheel's footprint at the end of a run (m³).
fn hump_ahead(sim: &Simulation, model: &Model) -> f64 {
    let scm = sim.scm().unwrap();
    let wheel = &model.wheels[0];
    let hub = (sim.ws.kin.pose_wb[wheel.body] * wheel.pose_bw)
        .translation
        .vector;
    let h = scm.grid.spacing();
    let front = hub.x + 0.5 * scm.object_state(0).extent[0];
    let mut ahead = 0.0;
    for t in scm.grid.tiles() {
        for (q, n) in t.nodes.iter().enumerate() {
            let x = (t.origin.0 + (q % 32) as i64) as f64 * h;
            if x > front {
                ahead += (n.z_ref - n.z0) * h * h;
            }
        }
    }
    ahead
}

/// Bulldozing (issue 5): a towed wheel and a driven one (s = 0.2) push a hump ahead of their
/// footprint, and the soil above z0 is the deposited volume less the loose soil pressed out
/// again. The flow alone does not raise the towed wheel's rolling resistance: it rides on what
/// it pushed ahead (it sinks less below z0), and its resistance stays within 1 % of the
/// resistance without. That is the Winkler soil's answer, not noise: the Bekker pressure at a
/// node is γ k z^n of the sinkage below its own surface, so soil laid ahead of the wheel
/// pre-loads nothing, the wheel carries its load at the same sinkage below the raised surface,
/// and the compaction work per metre, b ∫ γ k z^n dz, the towed wheel's resistance, is the
/// same. Measured: here (62 N in all) 4.863 → 4.848 N (−0.3 %); on the benchmark scene's wheel
/// (r 0.25 m, b 0.2 m, lunar-nominal at Earth gravity, 10 s) 22.913 → 22.939 N (+0.1 %) at
/// 150 N with the sinkage 16.88 → 15.91 mm, and 64.503 → 64.566 N (+0.1 %) at 400 N with
/// 28.41 → 25.93 mm. The soil the wheel's front pushes ahead fails in passive shear, which the
/// columns do not resist: `scm.bulldozing` adds it (Rankine on the front, `contact::scm::
/// bulldoze`), and with it the flow raises the resistance by b F' of the front's height: here
/// 4.863 → 5.703 N (+17 %); on the benchmark wheel 22.913 → 26.197 N (+14.3 %) at 150 N and
/// 64.503 → 71.474 N (+10.8 %) at 400 N, its force 3.085 N on a 1 cm grid and 3.078 N on a
/// 5 mm one (0.2 %).
#[test]
fn a_towed_wheel_bulldozes_a_hump_and_meets_more_rolling_resistance_from_the_soil_it_pushes() {
    let model = single_wheel();
    let mut resistance = [0.0; 3];
    let mut sinkage = [0.0; 3];
    // (force, b F' of the mean height, mean height) on the 1 cm and the 5 mm grid
    let mut front = [(0.0, 0.0, 0.0); 2];
    for (k, (rig, scm)) in [
        ("towed = true", "soil_flow = false\nerosion = false"),
        ("towed = true", "soil_flow = true\nerosion = true"),
        (
            "towed = true",
            "soil_flow = true\nerosion = true\nbulldozing = true",
        ),
        ("slip = 0.2", "soil_flow = true\nerosion = true"),
        (
            "towed = true",
            "soil_flow = true\nerosion = true\nbulldozing = true",
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let flow = k > 0;
        let mut text = wheel_text(&model, rig, scm);
        if k == 4 {
            text = text.replace("grid_spacing = 0.01", "grid_spacing = 0.005");
        }
        let sc = scene(&text);
        let mut sim = Simulation::new(&model, &sc, SimOptions::default()).unwrap();
        // the bulldozing counters from the window's start on
        let n = (sim.timing.duration / sim.dt).round() as usize;
        let n0 = (sim.timing.window[0] / sim.dt).round() as usize;
        let mut before = ScmCounters::default();
        for step in 0..n {
            if step == n0 {
                before = sim.scm().unwrap().counters.clone();
            }
            if sim.step().is_err() {
                break;
            }
        }
        if flow {
            let ahead = hump_ahead(&sim, &model);
            let scm = sim.scm().unwrap();
            let (deposited, pressed) = (scm.flow.deposited, scm.flow.pressed);
            let above = volume_above_z0(&scm.grid);
            eprintln!(
                "{rig}: hump ahead {ahead:.3e} m³; soil above z0 {above:.4e} m³, deposited \
                 {deposited:.4e} m³, pressed {pressed:.4e} m³"
            );
            assert!(ahead > 0.0, "{rig}: no hump ahead of the wheel");
            assert_rel(
                &format!("{rig}: soil above z0 = deposited − pressed (m³)"),
                above,
                deposited - pressed,
                1e-9,
            );
        }
        if k == 2 || k == 4 {
            let scm = sim.scm().unwrap();
            let (c, b): (&ScmCounters, &ScmCounters) = (&scm.counters, &before);
            let steps = (c.bulldozing_steps - b.bulldozing_steps).max(1) as f64;
            let z_w = (c.bulldozing_height_m - b.bulldozing_height_m) / steps;
            let width = scm.cfg.wheel_width[0].unwrap();
            front[k / 4] = (
                (c.bulldozing_force_n - b.bulldozing_force_n) / steps,
                width * scm.cfg.rankine.per_length(z_w).0,
                z_w,
            );
        }
        if k < 3 {
            let out = sim.finish();
            resistance[k] = -mean(&out, "drawbar_pull_n");
            sinkage[k] = mean(&out, "sinkage_m.wheel");
        }
    }
    eprintln!(
        "motion resistance flow off {:.3} N, on {:.3} N, on with bulldozing {:.3} N; sinkage \
         below z0 {:.2}, {:.2}, {:.2} mm; the front {:.2} mm high pushed {:.3} N (b F' of its \
         mean height {:.3} N), on a 5 mm grid {:.2} mm and {:.3} N",
        resistance[0],
        resistance[1],
        resistance[2],
        sinkage[0] * 1e3,
        sinkage[1] * 1e3,
        sinkage[2] * 1e3,
        front[0].2 * 1e3,
        front[0].0,
        front[0].1,
        front[1].2 * 1e3,
        front[1].0
    );
    // the Winkler columns alone: the soil pushed ahead is overrun and compacted again, which
    // raises the track rather than pushing back
    assert!(
        sinkage[1] < sinkage[0],
        "with the flow on the wheel sank {:.3} mm below z0, not less than {:.3} mm with it off",
        sinkage[1] * 1e3,
        sinkage[0] * 1e3
    );
    assert!(
        (resistance[1] - resistance[0]).abs() <= 0.01 * resistance[0],
        "the flow without bulldozing changed the rolling resistance by more than 1 %: {:.4} → \
         {:.4} N",
        resistance[0],
        resistance[1]
    );
    // the front's passive wedge: the tether carries it whole (it acts through the axle, so
    // the towed wheel's free-rolling balance does not change), and it is Rankine's b F'
    assert!(
        resistance[2] > 1.05 * resistance[0],
        "with bulldozing the rolling resistance {:.4} N does not exceed {:.4} N (flow off) by \
         5 %",
        resistance[2],
        resistance[0]
    );
    assert_rel(
        "resistance gained by bulldozing (N) against the front's mean force",
        resistance[2] - resistance[1],
        front[0].0,
        0.01,
    );
    assert_rel(
        "the front's mean force (N) against b F' of its mean height",
        front[0].0,
        front[0].1,
        0.01,
    );
    assert_rel(
        "the front's mean force (N) on a grid refined once against the 1 cm grid's",
        front[1].0,
        front[0].0,
        0.03,
    );
}

#[test]
fn a_second_pass_in_its_own_rut_meets_little_compaction_resistance() {
    // towed wheel, flow on, erosion off. Stated unloading stiffness: k_e = 2e6 Pa/m (about
    // 2.4 × the Bekker secant k of lunar-nominal) and no soil damping, so that the flat floor
    // the first pass leaves can carry the wheel elastically: a wheel pressed into a flat
    // Winkler floor peaks at k_e^(1/3) (3W / 4b√(2r))^(2/3), which stays under the floor's
    // yield pressure only for k_e ≲ 2.6 k. With the stiffer default k_e (20 × k) the second
    // pass yields again (the multi-pass effect of real sand: printed below).
    let model = single_wheel();
    let passes = |soil: &str, extra: &str| {
        let text = wheel_text(
            &model,
            "towed = true",
            &format!("soil_flow = true\nerosion = false{extra}"),
        )
        .replace("soil = \"lunar-nominal\"", &format!("soil = {soil}"))
        .replace(
            "gravity = 1.62",
            "gravity = 1.62\nduration = 14.0\nwindow = [4.0, 14.0]",
        );
        let sc = scene(&text);
        let mut sim = Simulation::new(&model, &sc, SimOptions::default()).unwrap();
        run_to_end(&mut sim);
        let first = sim.snapshot();
        sim.restart_keeping_terrain();
        run_to_end(&mut sim);
        (first, sim.finish())
    };
    let stated = "{ base = \"lunar-nominal\", unloading_stiffness = 2e6, damping = 0.0 }";
    let (first, second) = passes(stated, "");
    let rc = |o: &Outcome| mean(o, "compaction_resistance_n.wheel");
    let (r1, r2) = (
        -mean(&first, "drawbar_pull_n"),
        -mean(&second, "drawbar_pull_n"),
    );
    let (z1, z2) = (
        mean(&first, "sinkage_m.wheel"),
        mean(&second, "sinkage_m.wheel"),
    );
    eprintln!(
        "k_e 2e6: pass 1 compaction resistance {:.3} N (motion {r1:.3} N), sinkage {:.2} mm; \
         pass 2 {:.3} N (motion {r2:.3} N), {:.2} mm",
        rc(&first),
        z1 * 1e3,
        rc(&second),
        z2 * 1e3
    );
    assert!(
        rc(&second) <= 0.2 * rc(&first),
        "second-pass compaction resistance {:.4} N exceeds 20 % of the first {:.4} N",
        rc(&second),
        rc(&first)
    );
    assert!(
        r2 <= 0.2 * r1,
        "second-pass motion resistance {r2:.4} N exceeds 20 % of the first {r1:.4} N"
    );
    assert!(
        z2 - z1 <= 0.15 * z1,
        "the second pass sank {:.2} mm further (more than 15 % of {:.2} mm)",
        (z2 - z1) * 1e3,
        z1 * 1e3
    );
    // with the bulldozing wedge (its work is in the compaction resistance): the rut's floor
    // carries the second pass mostly elastically, and the elastic give pushes no wedge
    let (first_b, second_b) = passes(stated, "\nbulldozing = true");
    eprintln!(
        "k_e 2e6 with bulldozing: compaction resistance pass 1 {:.3} N, pass 2 {:.3} N (×{:.3})",
        rc(&first_b),
        rc(&second_b),
        rc(&second_b) / rc(&first_b)
    );
    assert!(
        rc(&first_b) > rc(&first) && rc(&second_b) <= 0.2 * rc(&first_b),
        "with bulldozing: second-pass compaction resistance {:.4} N exceeds 20 % of the first \
         {:.4} N (or the wedge added nothing to the first: {:.4} N without)",
        rc(&second_b),
        rc(&first_b),
        rc(&first)
    );
    // the default unloading stiffness: the second pass still meets less resistance
    let (first, second) = passes("\"lunar-nominal\"", "");
    eprintln!(
        "default k_e: compaction resistance pass 1 {:.3} N, pass 2 {:.3} N (×{:.2}); sinkage {:.2} → {:.2} mm",
        rc(&first),
        rc(&second),
        rc(&second) / rc(&first),
        mean(&first, "sinkage_m.wheel") * 1e3,
        mean(&second, "sinkage_m.wheel") * 1e3
    );
    assert!(
        rc(&second) < rc(&first),
        "with the default k_e the second pass met more compaction resistance"
    );
}

#[test]
fn a_wheel_sliding_sideways_in_its_rut_meets_the_rut_walls_passive_pressure() {
    // A towed wheel (lunar-nominal, 62.1 N, 0.1 m/s) makes a rut in a straight first pass;
    // the same run restarted on the deformed soil then slides sideways at 5 mm/s (a 2.9° slip
    // angle) in it; the same slide on fresh soil is the reference. The SCM's vertical rays
    // never reach the rim's side faces: without the side-wall term the rut wall gives no
    // lateral normal force and the lateral force is the rim's Janosi shear alone.
    let model = single_wheel_with_lateral_slide();
    let v_lat = 0.005;
    let text = |lateral: f64, walls: bool| {
        wheel_text(
            &model,
            &format!("towed = true\nlateral_speed = {lateral}"),
            &format!("soil_flow = true\nerosion = true\nside_walls = {walls}"),
        )
    };
    // [walls on, off][fresh, rut, straight first pass]
    let mut lateral = [[0.0; 3]; 2];
    let mut resistance = [[0.0; 3]; 2];
    let mut sinkage = [[0.0; 3]; 2];
    let mut wall_work = [[0.0; 3]; 2];
    for (k, walls) in [true, false].into_iter().enumerate() {
        let straight = scene(&text(0.0, walls));
        let sliding = scene(&text(v_lat, walls));
        let mut sim = Simulation::new(&model, &sliding, SimOptions::default()).unwrap();
        run_to_end(&mut sim);
        wall_work[k][0] = sim.scm().unwrap().counters.side_wall_dissipated_j;
        let fresh = sim.finish();
        let mut sim = Simulation::new(&model, &straight, SimOptions::default()).unwrap();
        run_to_end(&mut sim);
        wall_work[k][2] = sim.scm().unwrap().counters.side_wall_dissipated_j;
        let first = sim.snapshot();
        sim.restart_with_scene(&sliding);
        run_to_end(&mut sim);
        wall_work[k][1] = sim.scm().unwrap().counters.side_wall_dissipated_j - wall_work[k][2];
        let rut = sim.finish();
        for (c, out) in [&fresh, &rut, &first].into_iter().enumerate() {
            // the soil pushes the wheel against the slide (−y)
            lateral[k][c] = -mean(out, "lateral_force_n");
            resistance[k][c] = -mean(out, "drawbar_pull_n");
            sinkage[k][c] = mean(out, "sinkage_m.wheel");
        }
        eprintln!(
            "side walls {walls}: lateral force fresh {:.3} N, rut {:.3} N (rut/fresh {:.2}); \
             straight first pass {:.3} N; motion resistance fresh {:.3} N, rut {:.3} N, first \
             pass {:.3} N; sinkage fresh {:.2} mm, rut {:.2} mm, first pass {:.2} mm; wall work \
             fresh {:.4} J, rut {:.4} J, first pass {:.4} J",
            lateral[k][0],
            lateral[k][1],
            lateral[k][1] / lateral[k][0],
            lateral[k][2],
            resistance[k][0],
            resistance[k][1],
            resistance[k][2],
            sinkage[k][0] * 1e3,
            sinkage[k][1] * 1e3,
            sinkage[k][2] * 1e3,
            wall_work[k][0],
            wall_work[k][1],
            wall_work[k][2]
        );
    }
    // Rankine's passive force on the rut wall the rim slides into, without berms: the wall
    // stands z_w(x) = z − x²/2r above the rim (z the wheel's sinkage below z0) over
    // |x| < √(2 r z), ahead of and behind the bottom
    let soil = regolith::terrain::lookup("lunar-nominal").unwrap();
    let rankine = Rankine::new(&soil, soil.density * 1.62);
    let (r, z) = (0.25, sinkage[0][1]);
    let half = (2.0 * r * z).sqrt();
    let steps = 2000;
    let closed_form: f64 = (0..steps)
        .map(|s| {
            let x = -half + (s as f64 + 0.5) * 2.0 * half / steps as f64;
            rankine.per_length(z - x * x / (2.0 * r)).0 * 2.0 * half / steps as f64
        })
        .sum();
    let wall = lateral[0][1] - lateral[1][1];
    eprintln!(
        "rut wall force (walls on − off) {wall:.3} N; Rankine on a berm-free wall of the rut's \
         sinkage {:.2} mm: {closed_form:.3} N (×{:.2}); fresh soil: {:.3} N",
        z * 1e3,
        wall / closed_form,
        lateral[0][0] - lateral[1][0]
    );
    // at least the berm-free wall; berms (flow deposits beside the rim) add up to as much again
    assert!(
        (0.9..=2.0).contains(&(wall / closed_form)),
        "rut wall force {wall:.4} N is not within [0.9, 2.0] × Rankine's {closed_form:.4} N"
    );
    // with the term off a rut wall gives nothing: the rim shear alone, lower in the rut (its
    // second-pass patch is shorter, so each node's lateral shear displacement is smaller)
    assert!(
        lateral[1][1] < lateral[1][0],
        "without side walls the rut's lateral force {:.4} N is not below fresh soil's {:.4} N",
        lateral[1][1],
        lateral[1][0]
    );
    // a wheel rolling straight moves along its side walls: the term gives nothing
    assert_rel(
        "straight first pass: motion resistance with side walls (N) = without",
        resistance[0][2],
        resistance[1][2],
        1e-12,
    );
    assert_abs(
        "straight first pass: side-wall work (J)",
        wall_work[0][2],
        0.0,
        0.0,
    );
}

#[test]
fn slip_sinkage_makes_a_slipping_wheel_dig_in_and_only_then() {
    let model = single_wheel();
    let sinkage = |s: f64, mode: &str| {
        let sc = scene(&wheel_text(
            &model,
            &format!("slip = {s}"),
            &format!("soil_flow = true\nerosion = true\nslip_sinkage = \"{mode}\""),
        ));
        let out = Simulation::new(&model, &sc, SimOptions::default())
            .unwrap()
            .run();
        mean(&out, "sinkage_m.wheel")
    };
    for mode in ["empirical", "excavation"] {
        let (lo, hi) = (sinkage(0.1, mode), sinkage(0.7, mode));
        eprintln!(
            "{mode}: sinkage at s = 0.1 {:.2} mm, at s = 0.7 {:.2} mm (×{:.2})",
            lo * 1e3,
            hi * 1e3,
            hi / lo
        );
        assert!(
            hi >= 1.3 * lo,
            "{mode}: sinkage at s = 0.7 ({hi:.4} m) is not 30 % above s = 0.1 ({lo:.4} m)"
        );
    }
    let (lo, hi) = (sinkage(0.1, "off"), sinkage(0.7, "off"));
    eprintln!(
        "off: sinkage at s = 0.1 {:.2} mm, at s = 0.7 {:.2} mm",
        lo * 1e3,
        hi * 1e3
    );
    assert!(
        hi <= 1.05 * lo,
        "with slip-sinkage off sinkage grew with slip: {lo:.4} → {hi:.4} m"
    );
}

#[test]
fn the_deformed_soil_is_written_as_vtk_and_an_svg_top_view() {
    let model = single_wheel();
    let sc = scene(&wheel_text(
        &model,
        "slip = 0.2",
        "soil_flow = true\nerosion = true",
    ));
    let out = Simulation::new(&model, &sc, SimOptions::default())
        .unwrap()
        .run();
    let grid = out.soil.as_ref().expect("a soil scene returns its soil");
    let dir = crate::support::temp_dir("soil-out");
    regolith::report::soil::write_vtk(grid, &dir.join("soil.vtk")).unwrap();
    regolith::report::soil::write_top_view(grid, &dir.join("soil.svg")).unwrap();
    let vtk = std::fs::read_to_string(dir.join("soil.vtk")).unwrap();
    assert!(vtk.starts_with("# vtk DataFile Version 3.0"));
    for field in [
        "SCALARS z0",
        "SCALARS z_ref",
        "SCALARS z_p",
        "SCALARS surface_change",
    ] {
        assert!(vtk.contains(field), "the VTK file lacks {field}");
    }
    let svg = std::fs::read_to_string(dir.join("soil.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("surface change") && svg.contains("rgb("));
}

/// Lateral guidance (issue 5): a wheel in a rut, pushed sideways, meets more lateral force
/// than on fresh soil — in the rut of a driven wheel. The first pass drives at s = 0.5 (the
/// rovers' drawbar range): slip-sinkage and the soil it throws aside leave a rut deeper than
/// the towed wheel's own sinkage, with berms. The towed wheel then slides sideways in it at
/// 5 mm/s (a 2.9° slip angle), as in the test above; the same slide on fresh soil is the
/// reference. Measured (lunar-nominal, 62.1 N): fresh 6.62 N, rut 8.45 N with side walls;
/// 5.65 and 6.34 N without them (the rim's cornering shear alone). In a towed wheel's own
/// one-pass rut the lateral force is lower than on fresh soil (4.77 against 6.62 N, the test
/// above): that rut is only 2 mm deeper than the wheel sinks anyway, and the compacted floor
/// shortens the rim's second-pass patch (the shear modulus K does not fall with compaction
/// here), so the rim's cornering shear loses more than the wall adds.
#[test]
fn a_wheel_pushed_sideways_in_a_driven_wheels_rut_meets_more_lateral_force_than_on_fresh_soil() {
    use rayon::prelude::*;
    let model = single_wheel_with_lateral_slide();
    let v_lat = 0.005;
    let text = |rig: &str, walls: bool| {
        wheel_text(
            &model,
            rig,
            &format!("soil_flow = true\nerosion = true\nside_walls = {walls}"),
        )
    };
    let measured: Vec<(bool, [f64; 2], [f64; 2])> = [true, false]
        .par_iter()
        .map(|&walls| {
            let sliding = scene(&text(
                &format!("towed = true\nlateral_speed = {v_lat}"),
                walls,
            ));
            let mut sim = Simulation::new(&model, &sliding, SimOptions::default()).unwrap();
            run_to_end(&mut sim);
            let fresh = sim.finish();
            let driven = scene(&text("slip = 0.5", walls));
            let mut sim = Simulation::new(&model, &driven, SimOptions::default()).unwrap();
            run_to_end(&mut sim);
            sim.restart_with_scene(&sliding);
            run_to_end(&mut sim);
            let rut = sim.finish();
            let lateral = |o: &Outcome| -mean(o, "lateral_force_n");
            let sinkage = |o: &Outcome| mean(o, "sinkage_m.wheel");
            (
                walls,
                [lateral(&fresh), lateral(&rut)],
                [sinkage(&fresh), sinkage(&rut)],
            )
        })
        .collect();
    for (walls, lateral, sinkage) in measured {
        eprintln!(
            "side walls {walls}: lateral force fresh {:.3} N (sinkage {:.2} mm), in a driven \
             wheel's rut {:.3} N (sinkage {:.2} mm), rut/fresh {:.3}",
            lateral[0],
            sinkage[0] * 1e3,
            lateral[1],
            sinkage[1] * 1e3,
            lateral[1] / lateral[0]
        );
        assert!(
            lateral[1] > 1.05 * lateral[0],
            "side walls {walls}: lateral force in the rut {:.4} N is not 5 % above fresh \
             soil's {:.4} N",
            lateral[1],
            lateral[0]
        );
    }
}

/// A driven wheel at s = 0.5 (it throws soil behind and beside it) run with `key = 0` (every
/// step) and with the key at its default (2.5 ms: every fifth step at dt 0.5 ms), in parallel.
fn every_step_and_every_fifth(key: &str) -> (Outcome, Outcome) {
    let model = single_wheel();
    let run = |interval: &str| {
        let sc = scene(&wheel_text(
            &model,
            "slip = 0.5",
            &format!("soil_flow = true\nerosion = true\n{interval}"),
        ));
        let sim = Simulation::new(&model, &sc, SimOptions::default()).unwrap();
        assert_eq!(sim.dt, 5e-4, "the scene's time step");
        sim.run()
    };
    rayon::join(|| run(&format!("{key} = 0")), || run(""))
}

/// `fifth` ran at most about a fifth of the passes (counter `passes`) of `every`, and some.
fn assert_a_fifth_of_the_passes(every: &Outcome, fifth: &Outcome, passes: &str) {
    let [a, b] = [every, fifth].map(|o| counter(&o.contact_counters, passes));
    assert!(
        b > 0.0 && b < 0.21 * a,
        "{passes}: {a} every step, {b} at the interval"
    );
}

/// `every` and `fifth` agree on the pull and the sinkage within 0.5 %, and on `volumes`
/// (counters, m³) within 2 %.
fn assert_same_pull_sinkage_and(every: &Outcome, fifth: &Outcome, volumes: &[&str]) {
    let pulls = [every, fifth].map(|o| mean(o, "drawbar_pull_n"));
    let sinkages = [every, fifth].map(|o| mean(o, "sinkage_m.wheel"));
    let mut cases = vec![
        ("drawbar pull (N)".to_string(), pulls, 0.005),
        ("sinkage (m)".to_string(), sinkages, 0.005),
    ];
    for v in volumes {
        cases.push((
            v.to_string(),
            [every, fifth].map(|o| counter(&o.contact_counters, v)),
            0.02,
        ));
    }
    for (name, [a, b], tol) in cases {
        eprintln!(
            "{name}: every step {a:.6e}, every fifth {b:.6e} ({:+.3} %)",
            100.0 * (b / a - 1.0)
        );
        assert_rel(&name, b, a, tol);
    }
}

#[test]
fn erosion_every_five_steps_gives_the_pull_sinkage_and_eroded_volume_of_erosion_every_step() {
    let (every, fifth) = every_step_and_every_fifth("erosion_interval");
    assert_a_fifth_of_the_passes(&every, &fifth, "scm.flow.erosion_passes");
    assert!(
        counter(&every.contact_counters, "scm.flow.eroded_m3") > 0.0,
        "nothing eroded"
    );
    assert_same_pull_sinkage_and(&every, &fifth, &["scm.flow.eroded_m3"]);
}

#[test]
fn soil_flow_spread_every_five_steps_gives_the_pull_sinkage_and_deposits_of_a_spread_every_step() {
    // between flow passes the horizontal flow is held at its source nodes and spread at the
    // next pass as one source per node (`scm.flow_interval`)
    let (every, fifth) = every_step_and_every_fifth("flow_interval");
    assert_a_fifth_of_the_passes(&every, &fifth, "scm.flow.passes");
    let held = counter(&fifth.contact_counters, "scm.flow.pending_m3");
    let deposited = counter(&fifth.contact_counters, "scm.flow.deposited_m3");
    eprintln!("held at the end {held:.3e} m³ of {deposited:.3e} m³ deposited");
    assert!(
        deposited > 0.0 && (0.0..0.01 * deposited).contains(&held),
        "held {held:e} m³ against {deposited:e} m³ deposited"
    );
    assert_eq!(
        counter(&every.contact_counters, "scm.flow.pending_m3"),
        0.0,
        "nothing held"
    );
    assert_same_pull_sinkage_and(
        &every,
        &fifth,
        &[
            "scm.flow.deposited_m3",
            "scm.flow.roofed_m3",
            "scm.flow.eroded_m3",
        ],
    );
}
