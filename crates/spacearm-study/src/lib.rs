//! # spacearm-study
//!
//! What is computed *about* simulations: the summary of one run (`summary.json`), its response
//! metrics, the `modes --json` document, Monte Carlo ensembles over the random base
//! disturbances and parameter sweeps — one implementation, used by the `spacearm` binary and
//! by the Python module, so both give the same numbers bit for bit.
//!
//! ```text
//! Model ──simulate──▶ Simulation ──summary::summarize──▶ Summary (summary.json)
//! Model ──ensemble::Ensemble::run(k)──▶ EnsembleRun ──ensemble::Reduction::push──▶ ensemble.csv, psd.csv
//! Model + sweep::SweepSpec ──sweep::Plan::run(k)──▶ Run ──sweep::row──▶ Row (one line of results.csv)
//! Model + fit::FitSpec ──fit::Problem::new──▶ Problem ──fit::fit──▶ Fit (fit.json, the fitted model)
//! ```
//!
//! [`runner::run`] is the one parallel runner (an index pool with cancellation, results in
//! index order) of `paper`, `ensemble`, `sweep` and Python's `ensemble`/`sweep`.
//!
//! This crate touches no file system and prints nothing: the CLI reads inputs, stages and
//! writes the outputs; Python builds its arrays and DataFrames from the same values. It depends
//! on the core (`spacearm`) and on `spacearm-signal`, which stay independent of each other.

pub mod ensemble;
pub mod error;
pub mod fit;
pub mod modes;
pub mod quantile;
pub mod runner;
pub mod summary;
pub mod sweep;

pub use error::StudyError;

/// The version written into every output (the workspace version, shared by the core).
pub const SPACEARM_VERSION: &str = spacearm::VERSION;
