//! `regrasp demo`: the main job end to end on the embedded defaults, small enough to finish in a
//! few minutes on a laptop-class CPU.
//!
//! Each step runs this same command (the binary, or `python -m regrasp` in a Python host) with an
//! ordinary subcommand, so the demo exercises exactly what a user types, and prints every command
//! before it runs it.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use anyhow::{bail, Context};

/// Arguments of `regrasp demo`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Folder for every output of the demo.
    #[arg(long, default_value = "out/demo")]
    pub out: PathBuf,
    /// Grasps per training object in the small collected set.
    #[arg(long, default_value_t = 12)]
    pub train_grasps_per_object: u32,
    /// Grasps per test object in the closed-loop evaluation.
    #[arg(long, default_value_t = 10)]
    pub eval_grasps_per_object: u32,
    /// Training epochs of the demo's own model (the evaluation uses the shipped default model).
    #[arg(long, default_value_t = 2)]
    pub epochs: usize,
    /// Seed of every step.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// Runs the demo.
pub fn run(args: Args) -> anyhow::Result<()> {
    if args.train_grasps_per_object == 0 || args.eval_grasps_per_object == 0 {
        bail!("--train-grasps-per-object and --eval-grasps-per-object must be positive");
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create output folder {}", args.out.display()))?;
    let command = crate::host::self_command().context("cannot locate the regrasp executable")?;
    let Some((exe, exe_args)) = command.split_first() else {
        bail!("cannot locate the regrasp executable");
    };
    let out = &args.out;
    let seed = args.seed.to_string();
    let train_mcap = out.join("train.mcap");
    let model = out.join("demo_model.pt");
    let show_png = out.join("grasp0.png");
    let results = out.join("table2");
    let started = Instant::now();

    let steps: Vec<(&str, Vec<String>)> = vec![
        (
            "collect a small self-labelled training set in the simulated cell, each grasp also \
             regrasped by a random lateral motion (exploration data)",
            vec![
                "collect".into(),
                "--objects".into(),
                "train".into(),
                "--grasps-per-object".into(),
                args.train_grasps_per_object.to_string(),
                "--random-regrasp-mm".into(),
                "30".into(),
                "--seed".into(),
                seed.clone(),
                "--out".into(),
                path_arg(&train_mcap),
            ],
        ),
        (
            "draw the imprints and load-cell trace of the first grasp",
            vec![
                "show".into(),
                path_arg(&train_mcap),
                "--grasp".into(),
                "0".into(),
                "--out".into(),
                path_arg(&show_png),
            ],
        ),
        (
            "train a grasp-quality network on it and its simulated regrasps (a few epochs, to show \
             training works)",
            vec![
                "train".into(),
                "--data".into(),
                path_arg(&train_mcap),
                "--out".into(),
                path_arg(&model),
                "--epochs".into(),
                args.epochs.to_string(),
                "--regrasp-samples".into(),
                "simulated".into(),
                "--seed".into(),
                seed.clone(),
            ],
        ),
        (
            "closed-loop evaluation of the three policies on the 8 test objects, shipped model",
            vec![
                "eval".into(),
                "regrasp".into(),
                "--objects".into(),
                "test".into(),
                "--grasps-per-object".into(),
                args.eval_grasps_per_object.to_string(),
                "--policies".into(),
                "none,centroid,tactile".into(),
                "--seed".into(),
                seed,
                "--out".into(),
                path_arg(&results),
            ],
        ),
    ];

    let total = steps.len();
    for (k, (what, argv)) in steps.into_iter().enumerate() {
        println!(
            "\n[{}/{total}] {what}\n  $ regrasp {}",
            k + 1,
            argv.join(" ")
        );
        let status = Command::new(exe)
            .args(exe_args)
            .args(&argv)
            .status()
            .with_context(|| format!("cannot run {}", Path::new(exe).display()))?;
        if !status.success() {
            bail!(
                "step {}/{total} (regrasp {}) failed with {status}",
                k + 1,
                argv[0]
            );
        }
    }

    println!(
        "\ndemo finished in {:.0} s. Outputs:\n  dataset       {}\n  grasp picture {}\n  demo model    {}\n  Table II      {} (table2.md, table2.csv, table2.json, table2.png, grasps.csv, trials.jsonl)",
        started.elapsed().as_secs_f64(),
        train_mcap.display(),
        show_png.display(),
        model.display(),
        results.display(),
    );
    Ok(())
}

fn path_arg(path: &Path) -> String {
    path.to_string_lossy().into_owned()
}
