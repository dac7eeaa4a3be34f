//! Command-line arguments (clap derive).

use std::path::PathBuf;

use clap::{Parser, Subcommand};

/// Simulate a planar N-link space manipulator with flexible, frictional joints on a moving
/// spacecraft base.
///
/// A scenario file (TOML) describes one simulation: the arm, its joints, the base motion, ender
/// load pulses and target captures. `run` simulates one scenario, `paper` all the cases of the
/// paper, and `check` validates a scenario without running it. Exit codes: 0 success, 1
/// simulation or output failure, 2 bad input (scenario, arguments or output directory), 130,
/// 143, 129 interrupted by SIGINT, SIGTERM, SIGHUP (nothing is left behind).
#[derive(Debug, Parser)]
#[command(name = "spacearm", version, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    Run(RunArgs),
    Paper(PaperArgs),
    Check(CheckArgs),
    Modes(ModesArgs),
    Frf(FrfArgs),
    Linearize(LinearizeArgs),
    Sweep(SweepArgs),
    Ensemble(EnsembleArgs),
    View(ViewArgs),
    Fit(FitArgs),
}

/// Simulate one scenario and write its output directory.
///
/// Reads SCENARIO, validates it, simulates it and writes into DIR: `timeseries.csv` (one row per
/// output sample, every signal of the simulation, shortest round-trip decimals), `summary.json`
/// (peaks, final values, solver statistics, captures, energy balance) and `scenario.toml` (the
/// resolved scenario, every default filled in), and with `--view` `view.html`, the interactive
/// viewer (see `spacearm view --help`). The output is built in a temporary sibling
/// `DIR.tmp-<pid>` and renamed into place, so DIR is either the complete new output or left as
/// it was. An existing DIR is replaced only if it is empty or a previous `run` output whose
/// manifest `.spacearm-output` lists every file in it; anything else (a folder with a file
/// spacearm did not write, another command's output) is refused with exit code 2, and so is a
/// DIR that another spacearm process is writing. A DIR that is a link to a folder is followed.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The scenario file (TOML).
    #[arg(value_name = "SCENARIO.toml")]
    pub scenario: PathBuf,
    /// The output directory (created or replaced).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Print nothing but errors: no progress bar and no final message.
    #[arg(long, short)]
    pub quiet: bool,
    /// Also draw the figures (PNG and SVG): displacement, spectrogram and spectrum of ender_dy.
    #[arg(long)]
    pub figures: bool,
    /// Also write `view.html`, the interactive viewer of the run (as `spacearm view DIR` does).
    #[arg(long)]
    pub view: bool,
    /// The columns of the time series, comma-separated: groups (`joints`, `ender`, `base`,
    /// `loads`, `torques`, `energy`, `momentum`) and column names (`theta1`, `tau_spring{i}` for every
    /// joint); `t` is always written. Replaces `[output] columns` [default: every column].
    #[arg(long, value_name = "NAMES", value_delimiter = ',')]
    pub columns: Option<Vec<String>>,
    /// The time series file: `csv` (timeseries.csv), `parquet` (timeseries.parquet, zstd) or
    /// `npz` (timeseries.npz, one float64 array per column). Replaces `[output] format`
    /// [default: csv].
    #[arg(long, value_name = "FORMAT",
          value_parser = clap::builder::PossibleValuesParser::new(spacearm::columns::Format::NAMES))]
    pub format: Option<String>,
}

/// Simulate every case of the paper (or of any scenario directory) into one output directory.
///
/// Runs every `*.toml` of the scenario directory, sorted by file name and in parallel, and writes
/// each into `DIR/<case name>/` exactly as `run` would, plus `DIR/index.json` listing the cases
/// with their peak and final ender displacements, the figures and `view.html` of every case,
/// `DIR/index.html` (every case with a thumbnail and key metrics, linking its view), an overview
/// figure of all cases, and the report (`report.md`, and a self-contained `report.html`): the
/// reproduction report comparing every number the paper states with ours when every case is
/// one of the paper's own scenarios (compared by content, not by path), otherwise a general
/// report with each case's modes, metrics and figures. The output does not depend on the number of
/// threads (except the measured `timing` of each summary). DIR is replaced as a whole and only on success:
/// if any case fails, nothing is written and the exit code is that case's. At the end a table
/// of the cases is printed to stdout.
///
/// With `--free`, the same cases are also run on a free-floating spacecraft (the cases of
/// `--free-scenarios`, paired with the prescribed-base cases by name) into `DIR/free/<case>/`,
/// and the report gains a section comparing the two bases case by case (first mode, peak and
/// final offset, as a table and the figure `free_vs_prescribed.png`).
#[derive(Debug, clap::Args)]
pub struct PaperArgs {
    /// The output directory (created or replaced).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The directory of scenario files [default: ./scenarios/paper if it exists, else the
    /// paper's cases shipped with the source].
    #[arg(long, value_name = "SCENARIO_DIR")]
    pub scenarios: Option<PathBuf>,
    /// Number of cases simulated at the same time [default: the number of available cores].
    #[arg(long, short, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
    /// Print nothing but errors: no progress bar, no table and no final message.
    #[arg(long, short)]
    pub quiet: bool,
    /// Also run every case on a free-floating spacecraft and compare the two bases in the
    /// report (see `--free-scenarios`).
    #[arg(long)]
    pub free: bool,
    /// The directory of the free-floating cases, one per case of the scenario directory and of
    /// the same `name`, each with `[base] free = true` [default: ./scenarios/free-floating if it
    /// exists, else the paper's cases on a spacecraft shipped with the source].
    #[arg(long, value_name = "FREE_DIR", requires = "free")]
    pub free_scenarios: Option<PathBuf>,
}

/// Validate a scenario without simulating it.
///
/// Parses SCENARIO and builds the model, checking every parameter, then prints
/// `ok: NAME (N links, DURATION s, K samples)`. An invalid scenario prints
/// `error: FILE:LINE:COLUMN: KEY: MESSAGE` to stderr and exits with code 2.
#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// The scenario file (TOML).
    #[arg(value_name = "SCENARIO.toml")]
    pub scenario: PathBuf,
}

/// Natural frequencies, damping ratios and mode shapes of a scenario's arm.
///
/// Linearizes the arm about rest at its joints' rest angles (docs/model.md §9), with each
/// friction law replaced by a viscous coefficient chosen by `--linearization`, and prints one
/// row per mode: undamped frequency (Hz), damped frequency (Hz), damping ratio and joint-space
/// shape, then the poles. Each mode's damped frequency and damping ratio come from the two
/// poles whose eigenvectors move it most; an overdamped mode has f_d = 0 and ζ > 1. If the
/// scenario captures targets, the modes with every target attached follow. `--json` prints
/// `{"linearization", "poles": [{"real", "imag"}], "modes": [...], "modes_captured": [...]}`
/// (poles in rad/s sorted by |λ|; mode keys `frequency_hz`, `damped_frequency_hz`,
/// `damping_ratio`, `shape`; `amplitude` with `equivalent`; `poles_captured` and
/// `modes_captured` only with a capture).
#[derive(Debug, clap::Args)]
pub struct ModesArgs {
    /// The scenario file (TOML).
    #[arg(value_name = "SCENARIO.toml")]
    pub scenario: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub linearization: LinearizationArgs,
}

/// The frequency response of the arm's linear model about rest, from one input to one output.
///
/// H(jΩ) = C (jΩ I − A)⁻¹ B + D of the linearization of `spacearm linearize` (docs/model.md §9),
/// at N log-spaced frequencies from `--from` to `--to`. Inputs: `base.rotation_rate` (rad/s;
/// it acts through its derivative, so H = jΩ·H_α), `base.angular_acceleration` (rad/s²),
/// `base.acceleration_x`, `base.acceleration_y` (m/s², world frame), `load.force_x`,
/// `load.force_y` (N, world frame), `load.moment` (N·m). Outputs: `theta{i}` (rad, from the rest
/// angle), `ender_dx`, `ender_dy` (m, from the rest position, base frame). Prints a table, or with
/// `--json` `{"input", "output", "linearization", "frequency_hz", "magnitude", "phase_deg",
/// "real", "imag"}` (phase unwrapped along frequency); `--out DIR` also writes `frf.csv` (those
/// columns) and the Bode diagram `bode.png`/`bode.svg` with the modes marked.
#[derive(Debug, clap::Args)]
pub struct FrfArgs {
    /// The scenario file (TOML).
    #[arg(value_name = "SCENARIO.toml")]
    pub scenario: PathBuf,
    /// The input channel.
    #[arg(long, value_name = "IN")]
    pub input: String,
    /// The output channel.
    #[arg(long, value_name = "OUT")]
    pub output: String,
    /// Lowest frequency (Hz) [default: 0.1].
    #[arg(long, value_name = "HZ")]
    pub from: Option<f64>,
    /// Highest frequency (Hz) [default: 5× the highest undamped mode].
    #[arg(long, value_name = "HZ")]
    pub to: Option<f64>,
    /// Number of frequencies, log-spaced [default: 400].
    #[arg(long, value_name = "N", default_value_t = 400, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub points: u32,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also write `frf.csv` and the Bode diagram into DIR (created or replaced).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Linearize the arm with every captured target attached.
    #[arg(long)]
    pub captured: bool,
    #[command(flatten)]
    pub linearization: LinearizationArgs,
}

/// The linear state-space model of the arm about rest: ẋ = A x + B u, y = C x + D u.
///
/// State x = (θ − θ_rest, θ̇); inputs u the acceleration-level channels `base.angular_acceleration`,
/// `base.acceleration_x`, `base.acceleration_y`, `load.force_x`, `load.force_y`, `load.moment`;
/// outputs `theta{i}`, `ender_dx`, `ender_dy` (docs/model.md §9). `--json` prints
/// `{"linearization", "state", "inputs", "outputs", "A", "B", "C", "D"}` (row-major nested
/// lists, SI units), ready for python-control's `ss(A, B, C, D)` or MATLAB's `ss`; `--npz FILE`
/// writes the same as a NumPy `.npz` archive (`numpy.load(FILE)["A"]`). Without either it
/// prints the matrices as text.
#[derive(Debug, clap::Args)]
pub struct LinearizeArgs {
    /// The scenario file (TOML).
    #[arg(value_name = "SCENARIO.toml")]
    pub scenario: PathBuf,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Write a NumPy .npz archive with A, B, C, D, state, inputs, outputs.
    #[arg(long, value_name = "FILE")]
    pub npz: Option<PathBuf>,
    /// Linearize the arm with every captured target attached.
    #[arg(long)]
    pub captured: bool,
    #[command(flatten)]
    pub linearization: LinearizationArgs,
}

/// How friction enters a linearization (`modes`, `frf`, `linearize`).
#[derive(Debug, Clone, clap::Args)]
pub struct LinearizationArgs {
    /// Friction rule: `tangent` (each law's slope at zero rate), `viscous` (its viscous
    /// coefficient alone) or `equivalent` (its describing function at `--amplitude`).
    #[arg(long, value_name = "RULE", default_value = "tangent",
          value_parser = clap::builder::PossibleValuesParser::new(spacearm::linearize::Linearization::NAMES))]
    pub linearization: String,
    /// Joint-rate amplitude of the `equivalent` rule (rad/s, > 0).
    #[arg(long, value_name = "RAD_PER_S", allow_negative_numbers = true)]
    pub amplitude: Option<f64>,
}

/// Run a parameter sweep over any scalars of a scenario.
///
/// SWEEP.toml names a scenario (relative to the sweep file) and `[[parameter]]` tables, each
/// with a `key` path into the resolved scenario (`joint[0].stiffness`, `link[1].mass`,
/// `base.rotation.frequency`, `capture[0].mass`, indices from 0) and either `values = [...]` or
/// `range = [low, high]` (with `count` in grid mode: evenly spaced, ends included). Mode `grid`
/// runs every combination; mode `random` draws `samples` runs (seeded by `seed`). Every run is
/// validated before anything runs. `DIR/results.csv` gets one row per run — `run`, the
/// parameters, then the response metrics — in run order; a restarted sweep keeps the finished
/// runs and does only the rest. `--shard K/N` runs only the runs with index ≡ K−1 (mod N);
/// concatenating the shards' rows (without their headers) and sorting by `run` gives the
/// unsharded result. At most 1 000 000 runs; a key may be swept by one parameter only. DIR
/// must be new, empty or an earlier output of `sweep`. Ctrl-C (or SIGTERM, SIGHUP) stops the
/// runs under way, keeps the finished rows and exits with 130 (143, 129); rerun to resume.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// The sweep file (TOML).
    #[arg(value_name = "SWEEP.toml")]
    pub sweep: PathBuf,
    /// The output directory (created; an existing results.csv of the same sweep is resumed).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Run only part K of N (1 ≤ K ≤ N).
    #[arg(long, value_name = "K/N", value_parser = parse_shard)]
    pub shard: Option<(usize, usize)>,
    /// Number of runs simulated at the same time [default: the number of available cores].
    #[arg(long, short, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
    /// Also write `DIR/results.parquet` (same columns) when the sweep is complete. Needs a
    /// build with the cargo feature `parquet`.
    #[arg(long)]
    pub parquet: bool,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Monte Carlo ensemble over the scenario's random base disturbances.
///
/// Runs the scenario `--runs` times; run k gives every `[[base.disturbance]]` a seed derived
/// from (`--seed`, k) with ChaCha8 (stream k), so the output depends only on the scenario, N and
/// S — byte for byte, whatever the number of threads. Writes into DIR: `ensemble.csv` (per
/// output time: mean, standard deviation and 5/50/95 % percentiles of ender_dx and ender_dy),
/// `runs.csv` (one row of metrics per run, with its seeds), `psd.csv` (the ensemble-averaged
/// Welch PSD of ender_dy), `band.png`/`psd.png` (and SVG) and `ensemble.json`. DIR is written
/// atomically; Ctrl-C (SIGTERM, SIGHUP) stops cleanly, writes nothing and exits with 130 (143,
/// 129).
#[derive(Debug, clap::Args)]
pub struct EnsembleArgs {
    /// The scenario file (TOML); it must have at least one [[base.disturbance]].
    #[arg(value_name = "SCENARIO.toml")]
    pub scenario: PathBuf,
    /// Number of runs.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub runs: u32,
    /// The ensemble seed S.
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// The output directory (created or replaced).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Number of runs simulated at the same time [default: the number of available cores].
    #[arg(long, short, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Fit parameters of a scenario to a measured response or to published numbers.
///
/// Each `--parameter KEY` (a key path of the resolved scenario, as `sweep` uses; `[*]` sets
/// every index to one value; `KEY=LOW:HIGH` bounds it, either side may be empty) starts at the
/// scenario's value. The residuals are the simulation minus MEASURED.csv (a column `t`, s,
/// increasing, any spacing, inside [0, duration]; any output columns of `timeseries.csv`; NaN
/// or empty cells are missing) at the measured times themselves (the integrator's dense
/// output), each signal scaled by 1/its measured standard deviation, and each `--target
/// METRIC=VALUE` (a scalar of `summary.json` or `modes --json`: `metrics.ender_dy.final_offset`,
/// `modes[0].frequency_hz`) as (value − VALUE)/|VALUE|; `--weights NAME=W` replaces a weight.
/// Levenberg–Marquardt (bounds by a smooth transformation), the Jacobian by forward differences
/// on `--jobs` threads (the result does not depend on their number). Prints the parameters with
/// standard errors, 95 % intervals, correlations and warnings (strongly correlated or
/// unidentifiable parameters), or with `--json` `{"converged", "iterations", "evaluations",
/// "cost", "rms_residual", "parameters": {KEY: {"value", "initial", "stderr", "ci95"}},
/// "correlation", "warnings"}`. `--out DIR` also writes `scenario.toml` (fitted), `fit.json` and
/// `fit.png`/`fit.svg` (measured vs fitted signals and residuals). Bad input exits with 2; a fit
/// that does not converge prints its last state, writes no DIR and exits with 1. See
/// docs/identification.md.
#[derive(Debug, clap::Args)]
pub struct FitArgs {
    /// The scenario file (TOML): the model and the initial guess.
    #[arg(value_name = "SCENARIO.toml")]
    pub scenario: PathBuf,
    /// The measured response (CSV); may be left out with targets alone.
    #[arg(long, value_name = "MEASURED.csv")]
    pub data: Option<PathBuf>,
    /// A parameter to fit: KEY or KEY=LOW:HIGH (repeat for several).
    #[arg(long = "parameter", value_name = "KEY", required = true)]
    pub parameter: Vec<String>,
    /// The measured columns that enter the residual [default: every output column present].
    #[arg(long, value_name = "NAMES", value_delimiter = ',')]
    pub signals: Option<Vec<String>>,
    /// A number to reproduce: METRIC=VALUE (repeat for several).
    #[arg(long = "target", value_name = "METRIC=VALUE")]
    pub target: Vec<String>,
    /// Weights replacing the defaults: NAME=W for a signal or a target metric (comma-separated
    /// or repeated).
    #[arg(long, value_name = "NAME=W", value_delimiter = ',')]
    pub weights: Vec<String>,
    /// Also write the fitted `scenario.toml`, `fit.json` and the figures into DIR (created or
    /// replaced).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Most Levenberg–Marquardt iterations (Jacobians).
    #[arg(long, value_name = "N", default_value_t = 50, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub max_iterations: u32,
    /// Threads for the Jacobian's columns [default: the available cores, at most one per
    /// parameter].
    #[arg(long, short, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
    /// Print nothing but the result and errors.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Write the interactive viewer of a run folder: `DIR/view.html`.
///
/// Reads DIR's `scenario.toml` and `timeseries.csv` (the output of `run`, or a case folder of
/// `paper`) and writes `DIR/view.html`: one self-contained page, loading nothing from any
/// network, that animates the arm (base, links, joints, ender trail, captured targets, load
/// arrows, scale bar, deflection exaggerated ×k about the rest pose) above plots of its signals
/// linked to the animation. At most 2000 frames are embedded: every s-th sample and the last,
/// s = ⌈(samples − 1)/1999⌉. Nothing else in DIR changes but its manifest, which then lists
/// `view.html`. See docs/viewer.md.
#[derive(Debug, clap::Args)]
pub struct ViewArgs {
    /// The run folder.
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Parse `--shard K/N`.
pub fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let (k, n) = s.split_once('/').ok_or("expected K/N, e.g. 2/8")?;
    let k: usize = k
        .trim()
        .parse()
        .map_err(|_| format!("K in K/N must be an integer, got {k:?}"))?;
    let n: usize = n
        .trim()
        .parse()
        .map_err(|_| format!("N in K/N must be an integer, got {n:?}"))?;
    if n == 0 || k == 0 || k > n {
        return Err(format!("need 1 ≤ K ≤ N, got {k}/{n}"));
    }
    Ok((k, n))
}
