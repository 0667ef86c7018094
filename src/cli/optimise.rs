//! `regolith optimise FILE [--seed S] [--budget EVALUATIONS] [--threads N] [--resume]
//! [--json] [--out DIR] [--quiet]`: search an objective file's design space; write the best
//! design (TOML + URDF), the history, timings, checkpoint and report into the output folder.

use std::path::PathBuf;

use regolith::error::Error;
use regolith::optimise::{self, Objective, RunOptions, interrupt};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The objective TOML file (`objectives/*.toml`).
    pub objective: PathBuf,
    /// Seed of every random stream (overrides `[solver] seed`).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Evaluations of the search (overrides `[solver] budget`).
    #[arg(long, value_name = "EVALUATIONS")]
    pub budget: Option<u64>,
    /// Evaluation threads (default: the available cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Continue from the checkpoint in the output folder.
    #[arg(long)]
    pub resume: bool,
    /// Print one JSON object with the result instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Output folder. Default: `optimise-<objective name>` in the current folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

pub fn run(args: &Args) -> Result<(), Error> {
    let objective = Objective::load(&args.objective)?;
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if threads == 0 {
        return Err(Error::Invalid("--threads must be at least 1".into()));
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("optimise-{}", objective.name)));
    // said before the search (it may take minutes), and again in the notes of the result
    let unseen = optimise::unseen_variables(&objective);
    if !args.json {
        for m in &unseen {
            eprintln!("warning: {m}");
        }
    }
    interrupt::install();
    let options = RunOptions {
        seed: args.seed,
        budget: args.budget,
        threads,
        resume: args.resume,
        out,
        progress: !args.quiet && !args.json,
        stop: Some(&interrupt::REQUESTED),
        report: true,
    };
    let result = optimise::run(&objective, &options)?;
    if args.json {
        let text = super::json_text(&result.to_json())?;
        println!("{text}");
    } else {
        print_summary(&result, &unseen);
    }
    if result.interrupted {
        eprintln!(
            "interrupted: the best design so far, the history and the report are written; \
             continue with --resume --out {}",
            result.out.display()
        );
        // 128 + SIGINT, as a shell reports a process stopped by Ctrl-C
        std::process::exit(130);
    }
    Ok(())
}

/// The summary of a run; `warned`: notes already printed as warnings before it.
fn print_summary(r: &optimise::RunResult, warned: &[String]) {
    let obj = &r.objective;
    println!(
        "{}: {} (seed {}) — {} evaluations in {} generations on {} thread(s), {} failed; \
         search {:.1} s ({:.2} evaluations/s), total {:.1} s",
        obj.name,
        r.solver.name(),
        r.seed,
        r.evaluations(),
        r.generations,
        r.threads,
        r.failed(),
        r.search_wall_s,
        r.evaluations_per_s(),
        r.wall_s
    );
    match &r.best {
        None => println!("no design without failure was found"),
        Some(b) => {
            if obj.concept_variable {
                println!(
                    "concept: {}",
                    optimise::driver::concept_name(obj, b.evaluation.concept)
                );
            }
            for (k, v) in obj.space.variables.iter().enumerate() {
                let base = r
                    .final_baseline
                    .as_ref()
                    .or(r.baseline.as_ref())
                    .map_or(String::new(), |s| {
                        format!("  (baseline {})", s.point.values[k])
                    });
                println!("  {:<24} {}{base}", v.name, b.point.values[k]);
            }
            for (k, t) in obj.terms.iter().enumerate() {
                println!("  term {:<24} {:.6}", t.name, b.evaluation.terms[k]);
            }
            for (k, c) in obj.constraints.iter().enumerate() {
                println!(
                    "  constraint {:<18} {:.6} (penalty {:.4})",
                    c.name, b.evaluation.constraints[k], b.evaluation.penalties[k]
                );
            }
            let base = r
                .final_baseline
                .as_ref()
                .or(r.baseline.as_ref())
                .map_or(String::new(), |s| {
                    format!(" (baseline {:.6})", s.evaluation.objective)
                });
            println!("  objective {:.6}{base}", b.evaluation.objective);
        }
    }
    if let Some(rr) = &r.reranking {
        println!("{}", rr.summary());
    }
    for n in r.notes.iter().filter(|n| !warned.contains(n)) {
        eprintln!("note: {n}");
    }
    let failures: Vec<_> = r
        .records
        .iter()
        .filter(|x| !x.cached)
        .filter_map(|x| x.failure.as_ref().map(|m| (x.evaluation, m)))
        .collect();
    for (i, m) in failures.iter().take(3) {
        eprintln!("failed: evaluation {i}: {m}");
    }
    if failures.len() > 3 {
        eprintln!("failed: … {} more in history.csv", failures.len() - 3);
    }
    println!("output: {}", r.out.display());
}
