//! The `regrasp` command line as a library: [`run`] parses a command line and runs it, for the
//! `regrasp` binary (`src/main.rs`) and for the Python package's `regrasp` command, which runs the
//! same code inside its interpreter (`regrasp._native.run_cli`, [`Host::Python`]).
//!
//! Every failure is reported as one line on stderr and exit code 2; a run stopped by SIGINT or
//! SIGTERM says on one line what it left and how to continue, and exits 130 or 143.

use clap::error::ErrorKind;
use clap::{Parser, Subcommand};

pub use host::Host;

mod args;
mod cam;
mod collect;
mod demo;
mod eval_choice;
mod eval_model;
mod eval_quality;
mod eval_regrasp;
mod export;
mod figure;
mod host;
mod interrupt;
mod objects;
mod output_lock;
mod plan;
mod python;
mod show;
mod train;

/// Tactile regrasp: grasp adjustments via simulated tactile transformations.
#[derive(Parser, Debug)]
#[command(name = "regrasp", version, about, long_about = None)]
struct Cli {
    /// A folder to look ROS packages up in, for `package://` mesh URIs in URDFs (repeatable;
    /// searched before `ROS_PACKAGE_PATH`; see `regrasp_sim::package`).
    #[arg(long = "package-path", value_name = "DIR", global = true)]
    package_path: Vec<std::path::PathBuf>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Collect self-labelled grasps in the simulated cell into an MCAP file.
    #[command(after_long_help = "Examples:\n  \
        regrasp collect --objects train --grasps-per-object 250 --seed 1 --out data/train.mcap\n  \
        regrasp collect --objects train --grasps-per-object 250 --seed 4 --random-regrasp-mm 30 --out data/explore.mcap   # + one regrasp per grasp (the shipped model's data)\n  \
        regrasp collect --objects train --seed 1 --shard 0/4 --out part0.mcap   # part 0 of 4\n  \
        regrasp collect --merge part0.mcap part1.mcap part2.mcap part3.mcap --out data/train.mcap   # = the whole run's file\n  \
        regrasp collect --objects train --seed 1 --out data/train.mcap --ray auto   # the parts on a Ray cluster")]
    Collect(collect::Args),
    /// List the object library (name, set, mass, size).
    Objects(objects::Args),
    /// Draw the two imprints and the load-cell trace of one grasp.
    Show(show::Args),
    /// Train the grasp-quality network (runs `python -m regrasp.train`).
    Train(train::Args),
    /// Rank candidate regrasp motions for one grasp.
    Plan(plan::Args),
    /// Evaluations: `quality` (Table I), `regrasp` (Table II), `choice` (Table II's offline
    /// proxy on densely explored grasps) and `model` (trained models scored on collected grasps).
    #[command(subcommand)]
    Eval(EvalCommand),
    /// Class-activation maps of the model over one grasp's imprints.
    Cam(cam::Args),
    /// The whole main job end to end on the embedded defaults.
    Demo(demo::Args),
    /// Write collected grasps in other formats: `ros2` (a rosbag2 directory).
    #[command(subcommand)]
    Export(export::Command),
}

#[derive(Subcommand, Debug)]
enum EvalCommand {
    /// Grasp-quality accuracy on known and unknown objects (the paper's Table I).
    Quality(eval_quality::Args),
    /// Closed-loop regrasp success per policy (the paper's Table II).
    #[command(after_long_help = "Examples:\n  \
        regrasp eval regrasp --objects test --grasps-per-object 100 --policies none,centroid,tactile --seed 1 --out results/table2   # the paper's Table II\n  \
        regrasp eval regrasp --policies none,tactile,hindsight --grasps-per-object 50 --out r/   # + the best of the 11 candidates executed (simulation only)\n  \
        regrasp eval regrasp --min-gain 0 --smooth-mm 0 --out r/   # the paper's plain argmax instead of the model's choice rule\n  \
        regrasp eval regrasp --objects test --grasps-per-object 100 --out results/table2 --ray HEAD:6379 --parts 8 --cpus-per-part 4   # on a Ray cluster")]
    Regrasp(Box<eval_regrasp::Args>),
    /// The planner's choice replayed on densely explored grasps (an offline Table II proxy).
    Choice(eval_choice::Args),
    /// Trained grasp-quality models scored on the initial grasps of collect files.
    Model(eval_model::Args),
}

/// Puts `dirs` in front of the package search path (`ROS_PACKAGE_PATH`, which the URDF loaders
/// read and the Python subcommands inherit), before any thread starts.
fn prepend_package_path(dirs: &[std::path::PathBuf]) -> Result<(), String> {
    if dirs.is_empty() {
        return Ok(());
    }
    for dir in dirs {
        if !dir.is_dir() {
            return Err(format!("{}: not a folder", dir.display()));
        }
    }
    let var = regrasp_sim::package::PACKAGE_PATH_ENV;
    let mut all: Vec<std::path::PathBuf> = dirs.to_vec();
    all.extend(regrasp_sim::package::search_path_from_env());
    let joined = std::env::join_paths(&all).map_err(|e| e.to_string())?;
    std::env::set_var(var, joined);
    Ok(())
}

/// Runs the command line `args` (`args[0]` is the program's name, as in `std::env::args_os`) in
/// `host` and returns the process's exit code: 0, 2 after a one-line error on stderr, or 128 + the
/// signal's number for a run stopped by SIGINT or SIGTERM. `--help` and `--version` print and
/// exit the process (status 0), as clap does. Call it once per process: the host and the command
/// line are recorded for the rest of the process.
pub fn run<I, T>(args: I, host: Host) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString>,
{
    restore_default_sigpipe();
    let args: Vec<std::ffi::OsString> = args.into_iter().map(Into::into).collect();
    host::record(host, &args);
    let cli = match Cli::try_parse_from(&args) {
        Ok(cli) => cli,
        Err(err) => return usage_error(err),
    };
    if let Err(err) = prepend_package_path(&cli.package_path) {
        eprintln!("regrasp: error: --package-path: {err}");
        return 2;
    }
    let result = match cli.command {
        Command::Collect(args) => collect::run(args),
        Command::Objects(args) => objects::run(args),
        Command::Show(args) => show::run(args),
        Command::Train(args) => train::run(args),
        Command::Plan(args) => plan::run(args),
        Command::Eval(EvalCommand::Quality(args)) => eval_quality::run(args),
        Command::Eval(EvalCommand::Regrasp(args)) => eval_regrasp::run(*args),
        Command::Eval(EvalCommand::Choice(args)) => eval_choice::run(args),
        Command::Eval(EvalCommand::Model(args)) => eval_model::run(args),
        Command::Cam(args) => cam::run(args),
        Command::Demo(args) => demo::run(args),
        Command::Export(command) => export::run(command),
    };
    match result {
        Ok(()) => 0,
        Err(err) => {
            if let Some(stopped) = err.downcast_ref::<interrupt::Interrupted>() {
                // A clean stop on SIGINT/SIGTERM: what is in the output, how to continue.
                eprintln!("regrasp: {stopped}");
                return stopped.exit_code;
            }
            if err.downcast_ref::<python::Reported>().is_some() {
                // A Python subprocess already printed its one-line error.
                return 2;
            }
            // One line: the chain of causes joined by ": ".
            eprintln!("regrasp: error: {err:#}");
            2
        }
    }
}

/// Output piped into a reader that stops early (`regrasp objects | head -3`) ends the program
/// quietly, as for other Unix tools, instead of a panic in `println!` (Rust ignores SIGPIPE by
/// default, so the write fails with EPIPE). Files being written are flushed grasp by grasp, so
/// nothing complete is lost.
fn restore_default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called first thing in `run`, before this code starts any thread (the binary has
    // none yet; a Python host may, but none of them handles SIGPIPE: Python ignores it); it
    // only restores the default disposition of one signal.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// `--help` and `--version` print as clap renders them; any other command-line mistake becomes
/// the same single `regrasp: error: ...` line (exit 2) as every other failure.
fn usage_error(err: clap::Error) -> i32 {
    if matches!(
        err.kind(),
        ErrorKind::DisplayHelp
            | ErrorKind::DisplayVersion
            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        err.exit();
    }
    // clap's first paragraph, joined: a missing-argument error names the arguments on the
    // indented lines below its first line.
    let rendered = err.render().to_string();
    let paragraph: Vec<&str> = rendered
        .lines()
        .map(str::trim)
        .skip_while(|line| line.is_empty())
        .take_while(|line| !line.is_empty())
        .collect();
    let joined = if paragraph.is_empty() {
        "invalid command line".to_string()
    } else {
        paragraph.join(" ")
    };
    let message = joined.strip_prefix("error: ").unwrap_or(&joined);
    eprintln!("regrasp: error: {message} (see --help)");
    2
}
