//! `holzer`: torsional vibration analyses of a driveline model file.
//!
//! Exit codes: 0 success, 1 the analysis or an output file failed, 2 bad input (model file, options, an
//! output path that is no place for a file), 130 / 143 interrupted by SIGINT / SIGTERM.

/// What happened to standard output: 0 fine, 1 the reader went away (`holzer ... | head`), 2 a write failed.
pub static STDOUT_STATE: std::sync::atomic::AtomicU8 = std::sync::atomic::AtomicU8::new(0);

/// Writes to standard output without panicking: after a broken pipe further output is dropped (the
/// command still writes its files and exits normally); any other write error makes the command exit 1.
pub fn emit(text: &str) {
    use std::io::Write as _;
    use std::sync::atomic::Ordering;
    if STDOUT_STATE.load(Ordering::Relaxed) != 0 {
        return;
    }
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        let state = if e.kind() == std::io::ErrorKind::BrokenPipe { 1 } else { 2 };
        STDOUT_STATE.store(state, Ordering::Relaxed);
    }
}

/// `print!` through [`emit`].
#[macro_export]
macro_rules! out {
    ($($t:tt)*) => {{
        $crate::emit(&format!($($t)*));
    }};
}

/// `println!` through [`emit`].
#[macro_export]
macro_rules! outln {
    () => {{
        $crate::emit("\n");
    }};
    ($($t:tt)*) => {{
        $crate::emit(&(format!($($t)*) + "\n"));
    }};
}

mod commands;
mod interrupt;
mod load;
mod render;
mod units;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand, ValueEnum};

#[derive(Parser)]
#[command(name = "holzer", version, about = "Torsional vibration of rotating machinery", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Threads for the parallel parts (speeds of a sweep, variants of a study); default:
    /// RAYON_NUM_THREADS, else every core. Results are the same for any number.
    #[arg(long, global = true, value_name = "N")]
    threads: Option<usize>,
}

#[derive(Subcommand)]
enum Command {
    /// Natural frequencies, mode shapes and energy distribution.
    Modes(ModesArgs),
    /// Campbell diagram and critical speeds.
    Campbell(CampbellArgs),
    /// Steady-state forced response over a speed range: per order and synthesised.
    Forced(commands::forced::ForcedArgs),
    /// Engine excitation at one speed: torque over the cycle, orders, vector sums.
    Excitation(commands::excitation::ExcitationArgs),
    /// Time-domain run ([simulation]): traces to CSV and plots.
    Simulate(commands::simulate::SimulateArgs),
    /// Validate a model file and print the assembled system.
    Check(CheckArgs),
    /// Order analysis of traces (CSV): order spectrum, order tracking over a run-up, speed-order map.
    Orders(commands::orders::OrdersArgs),
    /// Engine torque from a measured shaft torque and the speeds of both shaft ends.
    Reconstruct(commands::reconstruct::ReconstructArgs),
    /// Main bearings: loads from the crank mechanism, journal orbits, eccentricity, film thickness.
    Bearings(commands::bearings::BearingsArgs),
    /// The FD Reynolds impedance table of a main bearing (the table film model's force database).
    BearingTable(commands::bearing_table::BearingTableArgs),
    /// Measured natural frequencies (and shapes) against the model's: pairs, errors, MAC.
    Compare(commands::compare::CompareArgs),
    /// Fit model parameters (stiffness, inertia, damping) to measured natural frequencies.
    Calibrate(commands::calibrate::CalibrateArgs),
    /// Design study: model variants in memory (grid, Latin hypercube, Monte Carlo), one row each.
    Study(commands::study::StudyArgs),
    /// Damper design: ring inertia, stiffness and damping minimising an objective's peak over the speeds.
    Tune(commands::tune::TuneArgs),
}

/// Output format of results on standard output.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Readable tables.
    Table,
    /// JSON document.
    Json,
    /// Flat CSV table.
    Csv,
}

/// Options shared by every command that analyses a model.
#[derive(Args, Clone)]
pub struct ModelArgs {
    /// The model file (TOML).
    pub model: PathBuf,
    /// Reduce a geared model to the speed of this node (default: [analysis] reference, else the first
    /// inertia).
    #[arg(long, value_name = "NODE")]
    pub reference: Option<String>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Treat the model's plausibility warnings (values far outside what real machines have, e.g. a bare
    /// number meant in another unit) as errors.
    #[arg(long)]
    pub strict: bool,
}

/// Which modes to keep.
#[derive(Args, Clone)]
pub struct SelectArgs {
    /// Keep the lowest N modes (rigid-body modes included).
    #[arg(long, value_name = "N")]
    pub modes: Option<usize>,
    /// Keep modes at or below this frequency, Hz.
    #[arg(long, value_name = "HZ")]
    pub max_frequency: Option<f64>,
    /// Eigen solver.
    #[arg(long, value_enum, default_value_t = MethodArg::Auto)]
    pub method: MethodArg,
    /// With a [crankshaft]: the modes of its equivalent torsional chain instead of the coupled 3D
    /// (torsion, bending, axial) modes of its frame.
    #[arg(long)]
    pub torsional: bool,
}

/// Eigen solver choice.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// From the structure of the model.
    Auto,
    /// Dense symmetric solver (any topology).
    Dense,
    /// Tridiagonal solver (unbranched chains).
    Tridiagonal,
    /// Sturm bisection on the tree (lowest modes of large models).
    Bisection,
}

#[derive(Args)]
pub struct ModesArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub select: SelectArgs,
    /// Draw the mode shapes along the driveline, one panel per mode, branches as branches (.svg or .png).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// The modes to draw, by number, e.g. 1,2,5 or 1:6 (default: the first six elastic modes; at most 16).
    #[arg(long, value_name = "LIST", requires = "plot")]
    pub plot_modes: Option<String>,
}

#[derive(Args)]
pub struct CampbellArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub select: SelectArgs,
    /// Orders: start:stop:step (both ends included) or a comma list, e.g. 0.5:12:0.5 or 1,2,4.5
    /// (default: [analysis] orders, else 0.5:12:0.5).
    #[arg(long, value_name = "ORDERS")]
    pub orders: Option<String>,
    /// Speed range of the reference node, min:max in rpm (default: [analysis] speed_range, else 0:3000);
    /// min:max:step as forced takes it is accepted too (the step is not needed here).
    #[arg(long, value_name = "MIN:MAX")]
    pub speed: Option<String>,
    /// Draw the Campbell diagram (.svg or .png).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Only modes of this kind (the coupled 3D modes of a [crankshaft]; default: all).
    #[arg(long, value_enum)]
    pub kind: Option<KindArg>,
    /// Recompute the modes at every speed (MIN:MAX:STEP of --speed, else 200 steps) with the couplings
    /// linearised there (progressive couplings at their mean torque, damping tables), tracked by MAC.
    #[arg(long)]
    pub speed_dependent: bool,
}

/// A mode's kind: the direction with most kinetic energy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum KindArg {
    /// Rotation about the crank axis.
    Torsion,
    /// Lateral motion and rocking.
    Bending,
    /// Motion along the axis.
    Axial,
}

#[derive(Args)]
pub struct CheckArgs {
    #[command(flatten)]
    pub model: ModelArgs,
}

/// An error and the exit code it maps to.
#[derive(Debug)]
pub enum Failure {
    /// Bad input: exit 2.
    Input(String),
    /// Analysis or output failed: exit 1.
    Run(String),
}

impl From<holzer::Error> for Failure {
    fn from(e: holzer::Error) -> Self {
        match e {
            holzer::Error::Model(m) => Failure::Input(load::render_model_error(&m)),
            holzer::Error::Input(s) => Failure::Input(format!("error: {s}")),
            holzer::Error::Analysis(s) => Failure::Run(format!("error: {s}")),
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    interrupt::install();
    if let Some(n) = cli.threads {
        // 0 keeps rayon's default, as RAYON_NUM_THREADS=0 does.
        if let Err(e) = rayon::ThreadPoolBuilder::new().num_threads(n).build_global() {
            eprintln!("error: --threads: {e}");
            return ExitCode::from(1);
        }
    }
    let result = match cli.command {
        Command::Modes(a) => commands::modes::run(&a),
        Command::Campbell(a) => commands::campbell::run(&a),
        Command::Forced(a) => commands::forced::run(&a),
        Command::Excitation(a) => commands::excitation::run(&a),
        Command::Simulate(a) => commands::simulate::run(&a),
        Command::Check(a) => commands::check::run(&a),
        Command::Orders(a) => commands::orders::run(&a),
        Command::Reconstruct(a) => commands::reconstruct::run(&a),
        Command::Bearings(a) => commands::bearings::run(&a),
        Command::BearingTable(a) => commands::bearing_table::run(&a),
        Command::Compare(a) => commands::compare::run(&a),
        Command::Calibrate(a) => commands::calibrate::run(&a),
        Command::Study(a) => commands::study::run(&a),
        Command::Tune(a) => commands::tune::run(&a),
    };
    let result = result.and_then(|()| {
        if STDOUT_STATE.load(std::sync::atomic::Ordering::Relaxed) == 2 {
            Err(Failure::Run("error: cannot write to standard output".into()))
        } else {
            Ok(())
        }
    });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(msg)) => {
            eprintln!("{msg}");
            ExitCode::from(2)
        }
        Err(Failure::Run(msg)) => {
            eprintln!("{msg}");
            ExitCode::from(1)
        }
    }
}
