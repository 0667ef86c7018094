//! Design optimisation: the harness reaches known optima with both solvers, is bit-for-bit
//! deterministic on any thread count, scores failures +inf without stopping, finds the
//! brute-force optimum of a real wheel problem and beats random search, and a run killed
//! with SIGKILL resumes to the uninterrupted result.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use regolith::optimise::{Objective, RunOptions, RunResult, run};

use crate::support::{repo_path, temp_dir};

/// Write an objective into a fresh folder and load it.
fn objective(name: &str, text: &str) -> (Objective, PathBuf) {
    let dir = temp_dir(&format!("opt-{name}"));
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    let obj = Objective::load(&path).unwrap_or_else(|e| panic!("{name} loads: {e}"));
    (obj, dir)
}

fn options(dir: &Path, out: &str, threads: usize) -> RunOptions {
    RunOptions {
        threads,
        out: dir.join(out),
        report: false,
        ..RunOptions::default()
    }
}

fn best_values(r: &RunResult) -> Vec<f64> {
    r.best.as_ref().expect("a best design").point.values.clone()
}

fn best_objective(r: &RunResult) -> f64 {
    r.best.as_ref().expect("a best design").evaluation.objective
}

/// The single-wheel bed on lunar-nominal at lunar gravity, short: `duration` simulated, the
/// steady window from `t0`, grid spacing `h`, carriage speed `speed`.
fn wheel_scene(duration: f64, t0: f64, h: f64, speed: f64) -> String {
    format!(
        r#"
[[scene]]
name = "lunar"
path = "{scene}"
set = ["gravity=1.62", "rig.slip=0.2", "rig.load=50", "fidelity.grid_spacing={h}",
       "fidelity.dt=1e-3", "duration={duration}", "window=[{t0}, {duration}]", "rig.settle=0.5",
       "rig.ramp=0.3", "rig.speed={speed}"]
"#,
        scene = repo_path("objectives/scenes/single-wheel-drawbar.toml").display(),
    )
}

fn single_wheel() -> String {
    format!(
        "[design]\npath = \"{}\"\nset = [\"wheel.grousers={{count=12,height=0.01,thickness=0.01}}\"]\n",
        repo_path("designs/single-wheel/single-wheel.toml").display()
    )
}

// ---------------------------------------------------------------------------------------------
// analytic functions in the same harness

fn analytic(function: &str, optimum: &str, vars: &str, solver: &str, budget: u64) -> String {
    format!(
        "[analytic]\nfunction = \"{function}\"\n{optimum}\n{vars}\n[solver]\nkind = \"{solver}\"\n\
         budget = {budget}\nseed = 7\n[sensitivity]\nenabled = false\n"
    )
}

fn continuous(names: &[&str], lo: f64, hi: f64) -> String {
    names
        .iter()
        .map(|n| format!("[[variable]]\nname = \"{n}\"\nmin = {lo}\nmax = {hi}\n"))
        .collect()
}

#[test]
fn both_solvers_reach_the_optima_of_sphere_rosenbrock_and_a_mixed_integer_function() {
    let sphere_opt = [0.3, -1.2, 0.7, 1.5];
    let mixed_vars = format!(
        "{}[[variable]]\nname = \"k\"\nmin = 0\nmax = 20\ninteger = true\n\
         [[variable]]\nname = \"m\"\nmin = -5\nmax = 5\ninteger = true\n",
        continuous(&["x"], -2.0, 2.0)
    );
    for solver in ["particle-swarm", "cma-es"] {
        // sphere, 4-D, optimum off-centre
        let (obj, dir) = objective(
            &format!("sphere-{solver}"),
            &analytic(
                "sphere",
                "optimum = [0.3, -1.2, 0.7, 1.5]",
                &continuous(&["a", "b", "c", "d"], -2.0, 2.0),
                solver,
                1200,
            ),
        );
        let r = run(&obj, &options(&dir, "out", 2)).unwrap();
        let x = best_values(&r);
        let dist = x
            .iter()
            .zip(sphere_opt)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
        eprintln!(
            "{solver} sphere: best {x:?}, distance to the optimum {dist:.3e} (tolerance 1e-2), f = {:.3e}, {} evaluations",
            best_objective(&r),
            r.evaluations()
        );
        assert!(
            dist < 1e-2,
            "{solver} sphere: best {x:?} is {dist:.3e} from the optimum"
        );

        // Rosenbrock, 2-D, the curved valley to (1, 1)
        let (obj, dir) = objective(
            &format!("rosenbrock-{solver}"),
            &analytic(
                "rosenbrock",
                "",
                &continuous(&["x", "y"], -2.0, 2.0),
                solver,
                3000,
            ),
        );
        let r = run(&obj, &options(&dir, "out", 2)).unwrap();
        let x = best_values(&r);
        let dist = ((x[0] - 1.0).powi(2) + (x[1] - 1.0).powi(2)).sqrt();
        eprintln!(
            "{solver} rosenbrock: best {x:?}, distance to (1, 1) {dist:.3e} (tolerance 5e-2), f = {:.3e}",
            best_objective(&r)
        );
        assert!(
            dist < 5e-2,
            "{solver} rosenbrock: best {x:?} is {dist:.3e} from (1, 1)"
        );

        // mixed: one continuous and two integer variables; the integers must land exactly
        let (obj, dir) = objective(
            &format!("mixed-{solver}"),
            &analytic(
                "sphere",
                "optimum = [0.3, 7.0, -3.0]",
                &mixed_vars,
                solver,
                600,
            ),
        );
        let r = run(&obj, &options(&dir, "out", 2)).unwrap();
        let x = best_values(&r);
        eprintln!(
            "{solver} mixed-integer: best x = {:.5} (reference 0.3, tolerance 1e-2), k = {} (7), m = {} (-3)",
            x[0], x[1], x[2]
        );
        assert_eq!(
            (x[1], x[2]),
            (7.0, -3.0),
            "{solver}: the integers reach their optimum"
        );
        assert!((x[0] - 0.3).abs() < 1e-2, "{solver}: x = {}", x[0]);
    }
}

#[test]
fn noisy_scenes_share_one_random_seed_per_generation_and_differ_between_generations() {
    let (obj, dir) = objective(
        "crn",
        &(analytic(
            "sphere",
            "optimum = [0.5, 0.5]\nnoise = 0.01",
            &continuous(&["x", "y"], 0.0, 1.0),
            "particle-swarm",
            96,
        ) + "[finalists]\ncount = 2\nseeds = 3\n"),
    );
    let r = run(&obj, &options(&dir, "out", 2)).unwrap();
    let mut per_gen = std::collections::BTreeMap::<u64, std::collections::BTreeSet<u64>>::new();
    for rec in &r.records {
        per_gen
            .entry(rec.generation)
            .or_default()
            .insert(rec.crn_seed);
    }
    let seeds: std::collections::BTreeSet<u64> =
        per_gen.values().flat_map(|s| s.iter().copied()).collect();
    eprintln!(
        "{} generations, random-scene seeds per generation: {:?}; {} distinct seeds",
        per_gen.len(),
        per_gen.values().map(|s| s.len()).collect::<Vec<_>>(),
        seeds.len()
    );
    assert!(
        per_gen.values().all(|s| s.len() == 1),
        "one seed per generation"
    );
    assert_eq!(seeds.len(), per_gen.len(), "a new seed each generation");
    assert!(seeds.iter().all(|&s| s != 0));
}

// ---------------------------------------------------------------------------------------------
// determinism

#[test]
fn same_seed_gives_a_bit_identical_history_and_best_design_on_one_and_two_threads() {
    let text = format!(
        "{}{}\n[[variable]]\nname = \"radius\"\nkey = \"wheel.radius\"\nmin = 0.10\nmax = 0.25\n\
         [[variable]]\nname = \"grousers\"\nkey = \"wheel.grousers.count\"\nmin = 0\nmax = 24\ninteger = true\n\
         [[term]]\nmetric = \"drawbar_pull_coefficient\"\ngoal = \"maximise\"\n\
         [[term]]\nmetric = \"sinkage\"\ngoal = \"minimise\"\nweight = 0.5\n\
         [[term]]\nmetric = \"rms_torque\"\ngoal = \"minimise\"\nweight = 0.05\n\
         [solver]\nkind = \"particle-swarm\"\nbudget = 16\npopulation = 8\nseed = 11\n\
         [finalists]\ncount = 2\n[sensitivity]\nenabled = false\n",
        single_wheel(),
        wheel_scene(1.6, 0.6, 0.02, 0.1)
    );
    let (obj, dir) = objective("determinism", &text);
    let one = run(&obj, &options(&dir, "one", 1)).unwrap();
    let two = run(&obj, &options(&dir, "two", 2)).unwrap();
    let read = |d: &str, f: &str| std::fs::read(dir.join(d).join(f)).unwrap();
    for f in ["history.csv", "best.toml", "best.urdf"] {
        let (a, b) = (read("one", f), read("two", f));
        eprintln!(
            "{f}: {} bytes on 1 thread, {} bytes on 2 threads, identical: {}",
            a.len(),
            b.len(),
            a == b
        );
        assert!(a == b, "{f} differs between 1 and 2 threads");
    }
    let bits =
        |r: &RunResult| -> Vec<u64> { r.records.iter().map(|x| x.objective.to_bits()).collect() };
    assert_eq!(bits(&one), bits(&two));
    assert_eq!(
        best_objective(&one).to_bits(),
        best_objective(&two).to_bits()
    );
    eprintln!(
        "evaluations per second: {:.2} on 1 thread, {:.2} on 2 threads (best objective {:.6})",
        one.evaluations_per_s(),
        two.evaluations_per_s(),
        best_objective(&one)
    );
    assert!(one.failed() == 0, "no evaluation fails here");

    // CMA-ES on an analytic function: the same contract
    let (obj, dir) = objective(
        "determinism-cma",
        &analytic(
            "rosenbrock",
            "",
            &continuous(&["x", "y", "z"], -2.0, 2.0),
            "cma-es",
            300,
        ),
    );
    let a = run(&obj, &options(&dir, "one", 1)).unwrap();
    let b = run(&obj, &options(&dir, "two", 2)).unwrap();
    assert_eq!(
        std::fs::read(dir.join("one/history.csv")).unwrap(),
        std::fs::read(dir.join("two/history.csv")).unwrap(),
        "CMA-ES history differs between 1 and 2 threads"
    );
    assert_eq!(bits(&a), bits(&b));
}

// ---------------------------------------------------------------------------------------------
// failures

#[test]
fn a_simulation_forced_to_fail_mid_run_scores_infinity_is_reported_and_the_run_completes() {
    // dt = 0.02 s diverges part-way through the 3 s scene; 200 grousers do not fit the rim
    let text = format!(
        "{}{}\n[[variable]]\nname = \"dt\"\nkey = \"fidelity.dt\"\nmin = 0.001\nmax = 0.02\nstep = 0.019\n\
         [[variable]]\nname = \"grousers\"\nkey = \"wheel.grousers.count\"\nmin = 12\nmax = 200\ninteger = true\nstep = 188\n\
         [[term]]\nmetric = \"drawbar_pull_coefficient\"\ngoal = \"maximise\"\n\
         [solver]\nkind = \"grid\"\nbudget = 4\npopulation = 4\n\
         [finalists]\ncount = 1\n[sensitivity]\nenabled = false\n",
        single_wheel(),
        // a grid that resolves the 10 mm grousers and the wheel on its grouser tips alone
        // (gap fill off): on a coarser grid the wheel is their tip cylinder, and with its
        // gaps full of soil it bears on that cylinder too, and neither diverges at dt = 0.02 s
        wheel_scene(3.0, 2.0, 0.01, 0.1).replace(
            "\"rig.ramp=0.3\"",
            "\"rig.ramp=0.3\", \"scm.gap_fill=false\""
        )
    );
    let (obj, dir) = objective("failures", &text);
    let r = run(&obj, &options(&dir, "out", 2)).unwrap();
    for rec in &r.records {
        eprintln!(
            "dt = {}, grousers = {}: objective {}, {}",
            rec.values[0],
            rec.values[1],
            rec.objective,
            rec.failure.as_deref().unwrap_or("ok")
        );
    }
    let diverged = r
        .records
        .iter()
        .find(|x| x.values[0] > 0.01 && x.values[1] == 12.0)
        .expect("the diverging point was evaluated");
    let msg = diverged.failure.as_deref().expect("dt = 0.02 s fails");
    assert_eq!(diverged.objective, f64::INFINITY);
    let t: f64 = msg
        .split("at t = ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("the failure names its time: {msg}"));
    eprintln!("diverged at t = {t} s of 3 s (mid-run: 0 < t < 3)");
    assert!(t > 0.0 && t < 3.0, "{msg}");
    let invalid: Vec<_> = r.records.iter().filter(|x| x.values[1] == 200.0).collect();
    assert_eq!(invalid.len(), 2);
    for x in &invalid {
        assert_eq!(x.objective, f64::INFINITY);
        assert!(
            x.failure
                .as_deref()
                .is_some_and(|m| m.contains("invalid design")),
            "{:?}",
            x.failure
        );
    }
    assert_eq!(r.failed(), 3, "three of four evaluations fail");
    let best = r.best.as_ref().expect("the one good design is the best");
    assert_eq!((best.point.values[0], best.point.values[1]), (0.001, 12.0));
    assert!(best.evaluation.objective.is_finite());
    let history = std::fs::read_to_string(dir.join("out/history.csv")).unwrap();
    assert_eq!(history.matches("failed: ").count(), 3, "{history}");
    assert!(r.records.iter().all(|x| !x.objective.is_nan()));
    let json = r.to_json();
    assert_eq!(json["failed"], 3);
}

// ---------------------------------------------------------------------------------------------
// a real problem against brute force and random search

#[test]
fn wheel_radius_and_grouser_count_optimum_matches_brute_force_and_beats_random_search() {
    // 13 radii × 9 grouser counts on lunar-nominal, a 1 cm grid (the 1 cm grousers resolved)
    // and a 2 s window covering several grouser pitches at 0.16 m/s. Sinkage falls and mass
    // grows with the radius; grousers buy drawbar pull with mass. Drawbar pull is weighted
    // down: at this fidelity it scatters by ±0.03 from design to design (grouser phase in
    // the window), which would otherwise put isolated spikes on the landscape.
    let text = format!(
        "{}{}\n[[variable]]\nname = \"radius\"\nkey = \"wheel.radius\"\nmin = 0.10\nmax = 0.22\nstep = 0.01\n\
         [[variable]]\nname = \"grousers\"\nkey = \"wheel.grousers.count\"\nmin = 4\nmax = 20\ninteger = true\nstep = 2\n\
         [[term]]\nmetric = \"drawbar_pull_coefficient\"\ngoal = \"maximise\"\nweight = 0.1\n\
         [[term]]\nmetric = \"sinkage\"\ngoal = \"minimise\"\nweight = 1.5\n\
         [[term]]\nmetric = \"mass\"\ngoal = \"minimise\"\nweight = 1.0\n\
         [solver]\nkind = \"grid\"\nbudget = 117\npopulation = 6\nseed = 5\n\
         [finalists]\ncount = 1\n[sensitivity]\nenabled = false\n",
        single_wheel(),
        wheel_scene(3.2, 1.2, 0.01, 0.2)
    );
    let (grid_obj, dir) = objective("brute-force", &text);
    let grid = run(&grid_obj, &options(&dir, "grid", 2)).unwrap();
    assert_eq!(grid.evaluations(), 117);
    let table: std::collections::HashMap<Vec<u64>, f64> = grid
        .records
        .iter()
        .map(|r| (r.values.iter().map(|v| v.to_bits()).collect(), r.objective))
        .collect();
    let g = &grid.records[grid.best_record.unwrap()];
    eprintln!(
        "brute force over 117 designs: best radius {} m, {} grousers, objective {:.6} ({:.1} s)",
        g.values[0], g.values[1], g.objective, grid.search_wall_s
    );

    let budget = 30;
    let mut found = Vec::new();
    for solver in ["particle-swarm", "cma-es"] {
        let text = text.replace(
            "kind = \"grid\"\nbudget = 117",
            &format!("kind = \"{solver}\"\nbudget = {budget}"),
        );
        let (obj, dir) = objective(&format!("wheel-{solver}"), &text);
        let r = run(&obj, &options(&dir, "out", 2)).unwrap();
        let b = &r.records[r.best_record.unwrap()];
        // every evaluation agrees bit for bit with the brute-force table
        for rec in &r.records {
            let key: Vec<u64> = rec.values.iter().map(|v| v.to_bits()).collect();
            assert_eq!(
                table[&key].to_bits(),
                rec.objective.to_bits(),
                "{solver}: {:?} evaluates as in the grid",
                rec.values
            );
        }
        let dr = ((b.values[0] - g.values[0]) / 0.01).abs();
        let dg = ((b.values[1] - g.values[1]) / 2.0).abs();
        eprintln!(
            "{solver} with {budget} evaluations ({} simulated): radius {} m, {} grousers, objective {:.6}; \
             {dr:.0} radius step(s) and {dg:.0} grouser step(s) from brute force (tolerance 1)",
            r.simulated(),
            b.values[0],
            b.values[1],
            b.objective
        );
        assert!(
            dr <= 1.0 + 1e-9 && dg <= 1.0 + 1e-9,
            "{solver} lands within one grid step of the brute-force optimum"
        );
        found.push((solver, b.objective));
    }

    // random search with the same budget, from the same table: 2000 draws
    let values: Vec<f64> = grid.records.iter().map(|r| r.objective).collect();
    let mut rng = StdRng::seed_from_u64(99);
    let trials = 2000;
    let mut sum = 0.0;
    let mut bests = Vec::with_capacity(trials);
    for _ in 0..trials {
        let best = (0..budget)
            .map(|_| values[rng.random_range(0..values.len())])
            .fold(f64::INFINITY, f64::min);
        sum += best;
        bests.push(best);
    }
    let mean = sum / trials as f64;
    for (solver, obj) in &found {
        let beaten = bests.iter().filter(|&&b| *obj <= b).count() as f64 / trials as f64;
        eprintln!(
            "{solver}: objective {obj:.6} vs random search with {budget} evaluations: mean best {mean:.6}; \
             as good as or better than {:.0} % of random searches",
            100.0 * beaten
        );
        assert!(*obj <= mean, "{solver} beats random search on average");
    }
}

// ---------------------------------------------------------------------------------------------
// SIGKILL and resume

fn regolith(args: &[&str]) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_regolith"))
        .args(args)
        .env("NO_COLOR", "1")
        .output()
        .expect("the regolith binary runs");
    if !out.status.success() {
        eprintln!("{}", String::from_utf8_lossy(&out.stderr));
    }
    out
}

fn checkpoint_generations(path: &Path) -> u64 {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| v["generations"].as_u64())
        .unwrap_or(0)
}

#[test]
fn a_run_killed_with_sigkill_and_resumed_ends_as_the_uninterrupted_run() {
    for solver in ["particle-swarm", "cma-es"] {
        let dir = temp_dir(&format!("opt-sigkill-{solver}"));
        let file = dir.join("slow.toml");
        // 30 generations of 8, each evaluation sleeping 10 ms
        std::fs::write(
            &file,
            format!(
                "[analytic]\nfunction = \"rosenbrock\"\ndelay_ms = 10\n{}\n[solver]\nkind = \"{solver}\"\n\
                 budget = 240\npopulation = 8\nseed = 3\n",
                continuous(&["x", "y", "z"], -2.0, 2.0)
            ),
        )
        .unwrap();
        let f = file.to_str().unwrap();
        let a = dir.join("a");
        let out = regolith(&[
            "optimise",
            f,
            "--threads",
            "2",
            "--json",
            "--out",
            a.to_str().unwrap(),
        ]);
        assert!(out.status.success());
        let ja: serde_json::Value =
            serde_json::from_slice(&out.stdout).expect("--json prints one object");

        // the same run, killed once a checkpoint of 5 generations exists
        let b = dir.join("b");
        let bs = b.to_str().unwrap();
        let mut child = Command::new(env!("CARGO_BIN_EXE_regolith"))
            .args(["optimise", f, "--threads", "2", "--quiet", "--out", bs])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let started = Instant::now();
        let ckpt = b.join("checkpoint.json");
        while checkpoint_generations(&ckpt) < 5 {
            assert!(
                child.try_wait().unwrap().is_none(),
                "the run ended before it could be killed"
            );
            assert!(
                started.elapsed() < Duration::from_secs(60),
                "no checkpoint appeared"
            );
            std::thread::sleep(Duration::from_millis(5));
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "still running when killed"
        );
        child.kill().unwrap(); // SIGKILL on Unix
        child.wait().unwrap();
        let at_kill = checkpoint_generations(&ckpt);
        let out = regolith(&[
            "optimise",
            f,
            "--threads",
            "1",
            "--json",
            "--resume",
            "--out",
            bs,
        ]);
        assert!(out.status.success());
        let jb: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        eprintln!(
            "{solver}: killed with {at_kill} of 30 generations checkpointed; resumed ({}) → objective {} vs uninterrupted {}, \
             variables {} vs {}",
            jb["notes"][0], jb["objective"], ja["objective"], jb["variables"], ja["variables"]
        );
        assert!(jb["resumed_generations"].as_u64().unwrap() >= 5);
        for k in [
            "objective",
            "variables",
            "terms",
            "evaluations",
            "generations",
            "search_objective",
        ] {
            assert_eq!(ja[k], jb[k], "{solver}: {k} after SIGKILL and resume");
        }
        assert_eq!(
            std::fs::read(a.join("history.csv")).unwrap(),
            std::fs::read(b.join("history.csv")).unwrap(),
            "{solver}: the resumed history is the uninterrupted one"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// objective files

#[test]
fn objective_file_errors_name_the_file_line_and_key() {
    let cases: [(&str, &str, usize, &str); 4] = [
        (
            "[analytic]\nfunction = \"sphere\"\n[[variable]]\nname = \"x\"\nmin = 0\nmax = 1\nstep_size = 2\n",
            "variable[0].step_size",
            7,
            "unknown field",
        ),
        (
            "[analytic]\nfunction = \"sphere\"\n[[variable]]\nname = \"x\"\nmin = 1\nmax = 0\n",
            "variable[0].max",
            6,
            "max > min",
        ),
        (
            "[analytic]\nfunction = \"cube\"\n[[variable]]\nname = \"x\"\nmin = 0\nmax = 1\n",
            "analytic.function",
            2,
            "unknown function",
        ),
        (
            "[analytic]\nfunction = \"sphere\"\n[[variable]]\nname = \"x\"\nmin = 0\nmax = 1\n[solver]\nkind = \"simplex\"\n",
            "solver.kind",
            8,
            "unknown solver",
        ),
    ];
    for (text, key, line, message) in cases {
        let err = Objective::from_text(Path::new("bad.toml"), text).unwrap_err();
        let e = err
            .input_errors()
            .into_iter()
            .next()
            .cloned()
            .unwrap_or_else(|| panic!("{err}"));
        eprintln!("{e}");
        assert_eq!(e.what.as_deref(), Some(key), "{e}");
        assert_eq!(e.line, Some(line), "{e}");
        assert!(e.message.contains(message), "{e}");
        assert_eq!(e.path, Path::new("bad.toml"));
    }
    // the shipped objectives load
    for f in [
        "objectives/lunar-wheel.toml",
        "objectives/exomars-mssd.toml",
    ] {
        let o = Objective::load(&repo_path(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        eprintln!(
            "{f}: {} variables, {} scenes, {} terms, {} constraints, {} with budget {}",
            o.space.dim(),
            o.scenes().len(),
            o.terms.len(),
            o.constraints.len(),
            o.solver.kind.name(),
            o.solver.budget
        );
    }
}

#[test]
fn several_concepts_become_one_integer_variable_and_the_winner_is_named() {
    // a smooth wheel and a grousered one on the same bed; the choice is the first variable
    let bed = repo_path("designs/single-wheel/single-wheel.toml");
    let text = format!(
        "[[concept]]\nname = \"smooth\"\npath = \"{b}\"\n\
         [[concept]]\nname = \"grousered\"\npath = \"{b}\"\nset = [\"wheel.grousers={{count=16,height=0.01,thickness=0.01}}\"]\n\
         {scene}\n[[variable]]\nname = \"radius\"\nkey = \"wheel.radius\"\nmin = 0.12\nmax = 0.20\nstep = 0.04\n\
         [[term]]\nmetric = \"drawbar_pull_coefficient\"\ngoal = \"maximise\"\n\
         [solver]\nkind = \"grid\"\nbudget = 6\npopulation = 6\n[finalists]\ncount = 1\n[sensitivity]\nenabled = false\n",
        b = bed.display(),
        scene = wheel_scene(1.6, 0.6, 0.02, 0.1)
    );
    let (obj, dir) = objective("concepts", &text);
    assert!(obj.concept_variable);
    assert_eq!(obj.space.variables[0].name, "concept");
    let r = run(&obj, &options(&dir, "out", 2)).unwrap();
    for rec in &r.records {
        eprintln!(
            "concept {} ({}), radius {}: DP/W {:.4}",
            rec.values[0],
            regolith::optimise::driver::concept_name(&obj, rec.concept),
            rec.values[1],
            rec.terms[0]
        );
        assert_eq!(rec.concept, rec.values[0] as usize);
    }
    let best = r.best.as_ref().unwrap();
    let json = r.to_json();
    eprintln!(
        "winner: {} (objective {})",
        json["concept"], json["objective"]
    );
    assert_eq!(
        json["concept"],
        regolith::optimise::driver::concept_name(&obj, best.evaluation.concept)
    );
    // the saved design is the winning concept's, with its radius
    let saved = regolith::design::Design::load(&dir.join("out/best.toml")).unwrap();
    assert_eq!(saved.wheels[0].params.radius, best.point.values[1]);
    assert_eq!(
        saved.wheels[0].params.grousers.is_some(),
        best.evaluation.concept == 1
    );
}

// ---------------------------------------------------------------------------------------------
// multi-fidelity: screen analytically, re-rank the finalists on the SCM

#[test]
fn an_analytic_screen_re_ranked_on_the_scm_reports_how_the_order_changed() {
    // 25 wheel radii screened by the quasi-static Wong–Reece level; the five best distinct
    // designs re-evaluated on the SCM at 1 cm. The objective trades sinkage (falls with the
    // radius) against mass (grows with it), both smooth at either level, so the SCM should
    // keep the screen's order broadly (τ > 0) while costing orders of magnitude more.
    let scene = wheel_scene(3.2, 1.2, 0.01, 0.2).replace(
        "\"rig.speed=0.2\"]",
        "\"rig.speed=0.2\", \"fidelity.preset=analytic\"]",
    );
    let text = format!(
        "{}{scene}\n[[variable]]\nname = \"radius\"\nkey = \"wheel.radius\"\nmin = 0.10\nmax = 0.22\nstep = 0.005\n\
         [[term]]\nmetric = \"sinkage\"\ngoal = \"minimise\"\nweight = 1.5\n\
         [[term]]\nmetric = \"mass\"\ngoal = \"minimise\"\nweight = 1.0\n\
         [solver]\nkind = \"grid\"\nbudget = 25\npopulation = 5\nseed = 3\n\
         [finalists]\ncount = 5\nset = [\"fidelity.preset=normal\"]\n[sensitivity]\nenabled = false\n",
        single_wheel(),
    );
    let (obj, dir) = objective("screened", &text);
    let r = run(&obj, &options(&dir, "out", 2)).unwrap();
    let rr = r
        .reranking
        .as_ref()
        .expect("five finalists give a re-ranking");
    eprintln!("{}", rr.summary());
    for f in &r.finalists {
        eprintln!(
            "  radius {:.3} m: screen {:.5}, SCM {:.5}",
            f.scored.point.values[0], f.search_objective, f.scored.evaluation.objective
        );
    }
    assert_eq!(r.finalists.len(), 5);
    // the finalists are the screen's best five, in its order
    let screen: Vec<f64> = r.finalists.iter().map(|f| f.search_objective).collect();
    assert!(screen.windows(2).all(|w| w[0] <= w[1]), "search order");
    // the fine ranks order the SCM objectives, and the chosen design is the SCM's best
    let fine: Vec<f64> = r
        .finalists
        .iter()
        .map(|f| f.scored.evaluation.objective)
        .collect();
    for a in 0..5 {
        for b in 0..5 {
            if rr.fine_rank[a] < rr.fine_rank[b] {
                assert!(fine[a] <= fine[b], "rank {a} before {b}: {fine:?}");
            }
        }
    }
    let chosen = &r.finalists[rr.chosen_search_rank - 1];
    assert_eq!(
        chosen.scored.evaluation.objective.to_bits(),
        best_objective(&r).to_bits(),
        "the design chosen is the best after re-evaluation"
    );
    assert!(
        rr.kendall_tau > 0.0,
        "the SCM keeps the analytic screen's order broadly: τ = {:.2} (reference > 0)",
        rr.kendall_tau
    );
    assert!(
        rr.cost_ratio() > 100.0,
        "an SCM evaluation costs more than 100 screening ones: {:.0}×",
        rr.cost_ratio()
    );
    let json = r.to_json();
    assert_eq!(
        json["reranking"]["chosen_search_rank"].as_u64(),
        Some(rr.chosen_search_rank as u64)
    );
    assert!(json["reranking"]["kendall_tau"].is_number());
}

#[test]
fn a_grouser_variable_the_grid_cannot_see_is_named_before_the_search() {
    // 12 grousers 10 mm thick on the single-wheel bed: a 2 cm grid takes the wheel as the
    // cylinder through their tips (the count changes only its mass), a 1 cm grid resolves them
    let text = |h: f64, finalists: &str| {
        format!(
            "{}{}\n[[variable]]\nname = \"grousers\"\nkey = \"wheel.grousers.count\"\nmin = 4\n\
             max = 20\ninteger = true\n[[variable]]\nname = \"radius\"\nkey = \"wheel.radius\"\n\
             min = 0.12\nmax = 0.2\n[[term]]\nmetric = \"drawbar_pull_coefficient\"\n\
             goal = \"maximise\"\n[finalists]\ncount = 1\n{finalists}\n",
            single_wheel(),
            wheel_scene(1.6, 0.6, h, 0.1)
        )
    };
    let (coarse, _) = objective("unseen-coarse", &text(0.02, ""));
    let notes = regolith::optimise::unseen_variables(&coarse);
    eprintln!("2 cm grid: {notes:#?}");
    assert_eq!(
        notes.len(),
        1,
        "one note for the one grouser variable: {notes:?}"
    );
    for part in [
        "variable grousers (wheel.grousers.count) is unseen at the search's settings",
        "on scene lunar the grid spacing 0.0200 m is coarser than the baseline's 0.0100 m grousers",
        "fidelity.grid_spacing=0.0100",
    ] {
        assert!(notes[0].contains(part), "{part:?} is not in {:?}", notes[0]);
    }
    // resolved at the search, not at the finalists' coarser settings
    let (mixed, _) = objective(
        "unseen-finalists",
        &text(0.01, "set = [\"fidelity.grid_spacing=0.02\"]"),
    );
    let notes = regolith::optimise::unseen_variables(&mixed);
    eprintln!("1 cm search, 2 cm finalists: {notes:#?}");
    assert_eq!(notes.len(), 1, "{notes:?}");
    assert!(
        notes[0].contains("at the finalists' settings"),
        "{}",
        notes[0]
    );
    // resolved everywhere: nothing to say; the radius alone is never named
    let (fine, _) = objective("unseen-fine", &text(0.01, ""));
    assert_eq!(
        regolith::optimise::unseen_variables(&fine),
        Vec::<String>::new()
    );
    // and the run carries the note in its result
    let (obj, dir) = objective(
        "unseen-run",
        &text(0.02, "").replace("[finalists]", "[solver]\nkind = \"random\"\nbudget = 2\npopulation = 2\n[sensitivity]\nenabled = false\n[finalists]"),
    );
    let r = run(&obj, &options(&dir, "out", 2)).unwrap();
    assert!(
        r.notes.iter().any(|n| n.contains("is unseen")),
        "the run's notes {:?} do not name the unseen variable",
        r.notes
    );
}
