//! `regrasp eval quality`: the paper's Table I (grasp-quality accuracy on known objects and,
//! leave-one-object-out, on unknown ones), by running `python -m regrasp.quality`.

use std::path::PathBuf;

use crate::train::{push_list, push_opt, push_paths};

/// Arguments of `regrasp eval quality`, forwarded to `python -m regrasp.quality`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Collected grasp files (`regrasp collect` output).
    #[arg(long, num_args = 1.., required = true, value_name = "FILE.mcap")]
    pub data: Vec<PathBuf>,
    /// Directory for table1.md, table1.csv, table1.json and table1.png.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Fixed training epochs of every model.
    #[arg(long)]
    pub epochs: Option<u32>,
    /// Backbone: `small` (default), `resnet18` or `resnet50`.
    #[arg(long, value_name = "NAME")]
    pub backbone: Option<String>,
    /// Model input size in pixels (rows, columns); default: the sensor's image size.
    #[arg(long, num_args = 2, value_names = ["H", "W"])]
    pub input_size: Option<Vec<u32>>,
    /// Local torchvision ResNet state dict to start every model from.
    #[arg(long, value_name = "PATH")]
    pub pretrained: Option<PathBuf>,
    /// Seed of the initialisation, the shuffling and the train/test split.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Grasps per batch.
    #[arg(long)]
    pub batch_size: Option<u32>,
    /// Adam learning rate.
    #[arg(long)]
    pub lr: Option<f64>,
    /// Known objects: fraction of each object's grasps held out for testing, in [0, 1).
    #[arg(long)]
    pub test_fraction: Option<f64>,
    /// Leave-one-object-out over these objects (default: the paper's 12 present in the data).
    #[arg(long, num_args = 1..)]
    pub objects: Option<Vec<String>>,
    /// Torch threads (default 1).
    #[arg(long)]
    pub threads: Option<u32>,
    /// Use only the grasps with id below N of each object (a smaller, seed-identical subset).
    #[arg(long, value_name = "N")]
    pub grasps_per_object: Option<u32>,
    /// Skip the known-objects part.
    #[arg(long)]
    pub skip_known: bool,
    /// Skip the leave-one-object-out part.
    #[arg(long)]
    pub skip_unknown: bool,
}

impl Args {
    /// The `python -m regrasp.quality` command line.
    pub fn to_python_args(&self) -> Vec<String> {
        let mut a = Vec::new();
        push_paths(&mut a, "--data", &self.data);
        a.push("--out".into());
        a.push(self.out.display().to_string());
        push_opt(&mut a, "--epochs", &self.epochs);
        push_opt(&mut a, "--backbone", &self.backbone);
        push_list(&mut a, "--input-size", &self.input_size);
        push_opt(
            &mut a,
            "--pretrained",
            &self.pretrained.as_ref().map(|p| p.display().to_string()),
        );
        push_opt(&mut a, "--seed", &self.seed);
        push_opt(&mut a, "--batch-size", &self.batch_size);
        push_opt(&mut a, "--lr", &self.lr);
        push_opt(&mut a, "--test-fraction", &self.test_fraction);
        push_list(&mut a, "--objects", &self.objects);
        push_opt(&mut a, "--threads", &self.threads);
        push_opt(&mut a, "--grasps-per-object", &self.grasps_per_object);
        if self.skip_known {
            a.push("--skip-known".into());
        }
        if self.skip_unknown {
            a.push("--skip-unknown".into());
        }
        a
    }
}

/// Runs `python -m regrasp.quality` with the arguments.
pub fn run(args: Args) -> anyhow::Result<()> {
    crate::python::run_module("regrasp.quality", &args.to_python_args())
}
