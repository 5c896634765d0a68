//! `regrasp export ros2 IN.mcap --out DIR`: a grasp log as a ROS 2 bag (rosbag2 directory,
//! MCAP storage, CDR messages), for `ros2 bag`, `rosbags`, Foxglove and a lab's own tools.
//!
//! The topics and types are listed in `regrasp_sim::log::ros2`. A damaged or truncated input
//! tail ends the export after the complete grasps before it (they are in the bag) and exits 2
//! with one line saying so; an input that is no grasp log, or an output that exists as a file
//! or a non-empty directory, leaves no bag and exits 2.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{anyhow, Result};
use regrasp_sim::log::ros2::export_ros2;

/// Subcommands of `regrasp export`.
#[derive(clap::Subcommand, Debug)]
pub enum Command {
    /// Write a collect file as a ROS 2 bag (rosbag2 with MCAP storage: sensor_msgs/Image,
    /// geometry_msgs/WrenchStamped, tf2_msgs/TFMessage, regrasp_msgs/Grasp).
    #[command(after_long_help = "Examples:\n  \
        regrasp export ros2 data/train.mcap --out bags/train   # then: ros2 bag info bags/train")]
    Ros2(Ros2Args),
}

/// Arguments of `regrasp export ros2`.
#[derive(clap::Args, Debug)]
pub struct Ros2Args {
    /// A `regrasp collect` MCAP file.
    pub input: PathBuf,
    /// The bag directory to create (must not exist, or be empty).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Runs `regrasp export ...`.
pub fn run(command: Command) -> Result<()> {
    match command {
        Command::Ros2(args) => run_ros2(args),
    }
}

fn run_ros2(args: Ros2Args) -> Result<()> {
    let started = Instant::now();
    // The library's errors name the file already.
    let report = export_ros2(&args.input, &args.out, |_| {})?;
    let elapsed_s = started.elapsed().as_secs_f64();
    let (t0, t1) = report.bag.time_range_ns;
    println!(
        "exported {} grasps ({} messages on {} topics, {:.1} s of log time) to {} in {:.2} s ({:.0} grasps/s)",
        report.grasps,
        report.bag.message_count,
        report.bag.topics.len(),
        (t1 - t0) as f64 * 1e-9,
        args.out.display(),
        elapsed_s,
        report.grasps as f64 / elapsed_s.max(1e-9),
    );
    if let Some(tail) = report.tail {
        return Err(anyhow!(
            "{tail} (the bag {} holds the {} complete grasps before it)",
            args.out.display(),
            report.grasps
        ));
    }
    Ok(())
}
