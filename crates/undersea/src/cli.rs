//! Argument parsing, dispatch and the exit-code policy:
//! 0 success, 1 a run-time failure (I/O), 2 bad input (one line on stderr
//! naming the flag and its allowed range).

use std::ffi::OsString;
use std::io::Write;

use clap::{Parser, Subcommand};

use crate::optics_cmd::OpticsArgs;

#[derive(Debug, Parser)]
#[command(name = "undersea", version, about = "Undersea: a physically based renderer of underwater scenes")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print the spectral Case-1 water model (absorption, scattering, K_d) at a depth.
    Optics(OpticsArgs),
    /// Simulate the FFT ocean surface and write it as .npy / statistics / a preview.
    Ocean(crate::ocean_cmd::OceanArgs),
    /// Render a scene to a PNG (and linear XYZ .npy).
    Render(crate::render_cmd::RenderArgs),
    /// Render the animated scene offline to a video (ffmpeg) or to PNG frames.
    Video(crate::video_cmd::VideoArgs),
    /// Render the ground truth: a spectral Monte Carlo path tracer of the same scene on the CPU.
    Reference(crate::reference_cmd::ReferenceArgs),
    /// Compare two XYZ images (.npy): ΔE2000, luminance error, 8×8 block RMSE, per region; false-colour difference.
    Compare(crate::compare_cmd::CompareArgs),
    /// Render a parameter sweep into a dataset (PNG, XYZ .npy, scene, manifest); resumable, shardable.
    Batch(crate::batch_cmd::BatchArgs),
    /// Real-time against the reference on scenes that isolate each effect; writes docs/EVALUATION.md.
    Evaluate(crate::evaluate_cmd::EvaluateArgs),
    /// Open the interactive viewer: FPS camera, every setting live, profiler, screenshots.
    View(crate::view::ViewArgs),
    /// Print the default scene (`--print-default`) or the effective scene after --set.
    Scene(crate::render_cmd::SceneCmdArgs),
    /// Time parts of Undersea.
    #[command(subcommand)]
    Bench(crate::bench_cmd::BenchCommand),
}

/// Why a command did not succeed.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad input: exit code 2, the message is one line.
    #[error("{0}")]
    Usage(String),
    /// The input was fine but the work failed (e.g. a file could not be written): exit code 1.
    #[error("{0:#}")]
    Runtime(#[from] anyhow::Error),
}

impl CliError {
    /// A validation error with its field renamed by `rename` (settings key → flag).
    pub fn from_validation(e: undersea_validate::ValidationError, rename: impl FnOnce(&str) -> String) -> Self {
        Self::Usage(e.map_field(rename).to_string())
    }

    pub fn exit_code(&self) -> i32 {
        match self {
            Self::Usage(_) => 2,
            Self::Runtime(_) => 1,
        }
    }
}

/// The CLI flag of a settings key: `chl_mg_m3` → `--chl-mg-m3`.
pub fn flag_for(key: &str) -> String {
    format!("--{}", key.replace('_', "-"))
}

/// Parses a number for clap; a non-number's message states the allowed range.
/// NaN and ±∞ parse here and are rejected (naming the range) by validation.
pub fn number_parser(limit: undersea_validate::Limit) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync + 'static {
    move |s: &str| s.trim().parse::<f64>().map_err(|_| format!("not a number (allowed range {})", limit.describe()))
}

/// Parses `args` (program name first) and runs the command, writing to
/// `out` and `err`; returns the process exit code. Never panics on input.
pub fn run<I, T>(args: I, out: &mut dyn Write, err: &mut dyn Write) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind::*;
            return match e.kind() {
                DisplayHelp | DisplayVersion => {
                    let _ = write!(out, "{}", e.render());
                    0
                }
                DisplayHelpOnMissingArgumentOrSubcommand => {
                    let _ = write!(err, "{}", e.render());
                    2
                }
                _ => {
                    let text = e.render().to_string();
                    let first = text.lines().next().unwrap_or("error: invalid arguments");
                    let _ = writeln!(err, "{first}");
                    2
                }
            };
        }
    };
    let result = match cli.command {
        Command::Optics(args) => crate::optics_cmd::run(&args, out),
        Command::Ocean(args) => crate::ocean_cmd::run(&args, out),
        Command::Bench(cmd) => crate::bench_cmd::run(&cmd, out),
        Command::Render(args) => crate::render_cmd::run_render(&args, out),
        Command::Scene(args) => crate::render_cmd::run_scene(&args, out),
        Command::Video(args) => crate::video_cmd::run(&args, out),
        Command::View(args) => crate::view::run(&args, out),
        Command::Compare(args) => crate::compare_cmd::run(&args, out),
        Command::Evaluate(args) => crate::evaluate_cmd::run(&args, out),
        Command::Batch(args) => crate::batch_cmd::run(&args, out),
        Command::Reference(args) => crate::reference_cmd::run(&args, out),
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            let msg = e.to_string().replace('\n', " ");
            let _ = writeln!(err, "error: {msg}");
            e.exit_code()
        }
    }
}
