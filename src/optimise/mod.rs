//! Design optimisation (DESIGN.md §10): objective files, the design space encoded in
//! [0, 1]^n, the argmin harness (particle swarm, CMA-ES, random and grid search) evaluating
//! each generation in parallel, checkpoints and resume, and progress.
//!
//! Contracts: a failed or diverged evaluation scores +inf (never NaN) and is reported; the
//! same objective and seed give a bit-identical history and best design on any thread
//! count; a run killed at any moment and resumed with `--resume` ends as the uninterrupted
//! run would.

pub mod checkpoint;
pub mod cmaes;
pub mod driver;
pub mod evaluate;
pub mod harness;
pub mod interrupt;
pub mod objective;
pub mod progress;
pub mod rerank;
pub mod sampling;
pub mod seeds;
pub mod space;
pub mod swarm;
pub mod unseen;

pub use driver::{RunOptions, RunResult, run};
pub use evaluate::{Evaluation, Evaluator, Point};
pub use objective::{Objective, SolverKind};
pub use space::{Space, SpaceVariable};
pub use unseen::unseen_variables;
