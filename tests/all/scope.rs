//! Model only what a scene needs (issue 11), each shown by a counter: a hard-ground scene
//! builds no soil grid; a single-wheel scene (the optimiser's stand-in bed) builds no rover;
//! bodies that cannot touch anything are skipped by the contact stage (SCM and rigid plane);
//! soil is stored only around the contact objects, so a larger terrain costs nothing; a
//! scene without rocks builds no PCM, and with rocks the PCM stage looks only at the bodies
//! whose bounds reach a rock's tree.

use std::sync::Arc;

use regolith::design::Design;
use regolith::model::Model;
use regolith::optimise::{Evaluator, Objective, Point};
use regolith::scene::sim::SimOptions;
use regolith::scene::{Scene, Simulation};
use regolith::terrain::Dem;

use crate::support::{counter, repo_path, toml_value};

fn scene(path: &str, sets: &[(&str, toml::Value)]) -> Scene {
    let mut s = Scene::load(&repo_path(path)).unwrap();
    for (k, v) in sets {
        s = s.with_key(k, v.clone()).unwrap();
    }
    s
}

fn quiet() -> SimOptions {
    SimOptions {
        record_series: false,
        ..SimOptions::default()
    }
}

#[test]
fn hard_ground_scene_builds_no_soil_grid_and_skips_bodies_clear_of_the_plane() {
    let model =
        Model::compile(&Design::load(&repo_path("designs/exomars/exomars.toml")).unwrap()).unwrap();
    let sc = scene(
        "objectives/scenes/drive-flat-hard.toml",
        &[("duration", toml::Value::Float(0.2))],
    );
    let sim = Simulation::new(&model, &sc, quiet()).unwrap();
    let names: Vec<&str> = sim.contact_models().map(|c| c.name()).collect();
    let objects = sim.objects.len();
    eprintln!("hard ground: contact models {names:?}, {objects} contact objects");
    assert!(sim.scm().is_none(), "a hard-ground scene has no SCM");
    assert_eq!(names, ["rigid plane"]);
    let out = sim.run();
    let steps = out.counters.steps as f64;
    let evaluated = counter(&out.contact_counters, "plane.object_steps");
    let skipped = counter(&out.contact_counters, "plane.skipped_objects");
    let non_wheels = (objects - model.wheels.len()) as f64;
    eprintln!(
        "plane: {evaluated} object-steps, {skipped} skipped (non-wheel objects × steps = {})",
        non_wheels * steps
    );
    assert!(out.soil.is_none(), "no soil grid on hard ground");
    assert_eq!(evaluated, objects as f64 * steps);
    assert!(
        non_wheels > 0.0 && skipped >= non_wheels * steps,
        "chassis and bogies are skipped"
    );
}

#[test]
fn rover_on_soil_skips_bodies_above_the_soil_in_the_scm_stage() {
    let model =
        Model::compile(&Design::load(&repo_path("designs/exomars/exomars.toml")).unwrap()).unwrap();
    let sc = scene(
        "objectives/scenes/drive-flat-hard.toml",
        &[
            ("terrain.soil", toml::Value::String("mss-d".into())),
            ("gravity", toml::Value::Float(3.71)),
            ("fidelity.grid_spacing", toml::Value::Float(0.02)),
            ("duration", toml::Value::Float(0.3)),
        ],
    );
    let sim = Simulation::new(&model, &sc, quiet()).unwrap();
    let objects = sim.objects.len();
    let out = sim.run();
    let steps = out.counters.steps as f64;
    let c = &out.contact_counters;
    let (evaluated, skipped) = (
        counter(c, "scm.object_steps"),
        counter(c, "scm.skipped_objects"),
    );
    let non_wheels = (objects - model.wheels.len()) as f64;
    eprintln!(
        "SCM: {objects} objects, {evaluated} object-steps, {skipped} skipped (non-wheel objects × \
         steps = {}), {} tiles",
        non_wheels * steps,
        counter(c, "scm.tiles")
    );
    assert_eq!(evaluated, objects as f64 * steps);
    assert!(non_wheels > 0.0 && skipped >= non_wheels * steps);
    assert!(skipped < evaluated, "the wheels are not skipped");
}

#[test]
fn pcm_is_built_only_for_rocks_and_looks_only_at_bodies_that_reach_one() {
    let model =
        Model::compile(&Design::load(&repo_path("designs/exomars/exomars.toml")).unwrap()).unwrap();
    let soil = |rocks: Option<toml::Value>| {
        let mut sets = vec![
            ("terrain.soil", toml::Value::String("mss-d".into())),
            ("gravity", toml::Value::Float(3.71)),
            ("fidelity.grid_spacing", toml::Value::Float(0.02)),
            ("duration", toml::Value::Float(0.3)),
        ];
        if let Some(r) = rocks {
            sets.push(("terrain.rocks", r));
        }
        scene("objectives/scenes/drive-flat-hard.toml", &sets)
    };

    // no rocks: no PCM stage at all
    let plain_scene = soil(None);
    let plain = Simulation::new(&model, &plain_scene, quiet()).unwrap();
    let names: Vec<&str> = plain.contact_models().map(|m| m.name()).collect();
    eprintln!("contact stages without rocks: {names:?}");
    assert!(
        !names.iter().any(|n| n.contains("PCM")),
        "no PCM without rocks: {names:?}"
    );
    let out = plain.run();
    assert!(
        !out.contact_counters
            .iter()
            .any(|(n, _)| n.starts_with("pcm.")),
        "no PCM counters without rocks"
    );

    // one small rock under the first wheel: the PCM looks at that wheel only
    let mut probe = Simulation::new(&model, &plain_scene, quiet()).unwrap();
    probe.step().unwrap();
    let wheel = &model.wheels[0];
    let hub = (probe.ws.kin.pose_wb[wheel.body] * wheel.pose_bw)
        .translation
        .vector;
    let rock = toml_value(&format!(
        "[{{ kind = \"rock\", x = {:.4}, y = {:.4}, radius = 0.04, buried = 0.5 }}]",
        hub.x, hub.y
    ));
    let rocky = soil(Some(rock));
    let sim = Simulation::new(&model, &rocky, quiet()).unwrap();
    let objects = sim.objects.len() as f64;
    let out = sim.run();
    let steps = out.counters.steps as f64;
    let c = &out.contact_counters;
    let (evaluated, skipped, pairs) = (
        counter(c, "pcm.object_steps"),
        counter(c, "pcm.skipped_objects"),
        counter(c, "pcm.candidate_pairs"),
    );
    eprintln!(
        "PCM with one rock under wheel 0 at ({:.3}, {:.3}): {objects} objects × {steps} steps = \
         {evaluated} object-steps, {skipped} skipped (reference (objects − 1) × steps = {}), \
         {pairs} candidate pairs",
        hub.x,
        hub.y,
        (objects - 1.0) * steps
    );
    assert_eq!(evaluated, objects * steps);
    assert_eq!(
        skipped,
        (objects - 1.0) * steps,
        "every body but the wheel on the rock is skipped at its tree's root box"
    );
    assert!(pairs > 0.0, "the wheel on the rock meets its triangles");
}

#[test]
fn single_wheel_stand_in_builds_no_rover() {
    // the ExoMars wheel study simulates the single-wheel bed, never the rover
    let objective = Arc::new(Objective::load(&repo_path("objectives/exomars-mssd.toml")).unwrap());
    let evaluator = Evaluator::new(objective.clone());
    let u = vec![0.5; objective.space.dim()];
    let p = Point {
        values: objective.space.decode(&u),
        u,
        crn_seed: 1,
    };
    let concept = match &objective.problem {
        regolith::optimise::objective::ProblemKind::Simulation { concepts, .. } => &concepts[0],
        _ => unreachable!(),
    };
    let (rover, bed) = evaluator.designs_at(&p, concept).unwrap();
    let bed = bed.expect("the study has a stand-in bed");
    let model = Model::compile(&bed).unwrap();
    let sc = scene("objectives/scenes/single-wheel-drawbar.toml", &[]);
    let sim = Simulation::new(&model, &sc, quiet()).unwrap();
    eprintln!(
        "rover {} has {} wheels; the simulated model {} has {} wheel(s), {} bodies, fixed base {}, \
         {} contact object(s)",
        rover.name,
        rover.wheels.len(),
        model.name,
        model.wheels.len(),
        model.bodies.len(),
        model.fixed_base,
        sim.objects.len()
    );
    assert_eq!(rover.wheels.len(), 6);
    assert_eq!(model.wheels.len(), 1);
    assert!(model.fixed_base);
    assert_eq!(sim.objects.len(), 1, "only the wheel is a contact object");
}

#[test]
fn soil_is_stored_only_around_the_wheel_whatever_the_terrain_extent() {
    let model = Model::compile(
        &Design::load(&repo_path("designs/single-wheel/single-wheel.toml")).unwrap(),
    )
    .unwrap();
    let base = scene(
        "objectives/scenes/scm-benchmark.toml",
        &[
            ("duration", toml::Value::Float(1.5)),
            ("fidelity.grid_spacing", toml::Value::Float(0.02)),
        ],
    );
    let mut tiles = Vec::new();
    for extent in [None, Some(2.0), Some(40.0)] {
        let mut sc = base.clone();
        if let Some(e) = extent {
            let n = (e / 0.05_f64).round() as usize;
            sc.terrain.dem =
                Dem::from_rows_south_to_north(-0.5 * e, -0.5 * e, 0.05, n, vec![0.0; n * n]);
        }
        let out = Simulation::new(&model, &sc, quiet()).unwrap().run();
        let t = counter(&out.contact_counters, "scm.tiles");
        let bytes = counter(&out.contact_counters, "scm.grid_bytes");
        eprintln!("terrain extent {extent:?} m: {t} soil tiles, {bytes} bytes");
        tiles.push(t);
    }
    assert!(tiles[0] > 0.0);
    assert!(tiles.iter().all(|&t| t == tiles[0]), "tiles {tiles:?}");
}
