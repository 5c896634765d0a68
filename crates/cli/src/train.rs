//! `regrasp train`: trains the grasp-quality network by running `python -m regrasp.train` (the
//! learning lives in the `regrasp` Python package; see `python/regrasp/train.py`).

use std::path::PathBuf;

/// Arguments of `regrasp train`, forwarded to `python -m regrasp.train`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Collected grasp files (`regrasp collect` output).
    #[arg(long, num_args = 1.., required = true, value_name = "FILE.mcap")]
    pub data: Vec<PathBuf>,
    /// TorchScript model to write (checkpoints and metrics go to `<out>.ckpt/`).
    #[arg(long, value_name = "MODEL.pt")]
    pub out: PathBuf,
    /// Training epochs.
    #[arg(long)]
    pub epochs: Option<u32>,
    /// Backbone: `small` (CPU-sized, default), `resnet18` or `resnet50` (the paper's).
    #[arg(long, value_name = "NAME")]
    pub backbone: Option<String>,
    /// Model input size in pixels (rows, columns); default: the sensor's image size.
    #[arg(long, num_args = 2, value_names = ["H", "W"])]
    pub input_size: Option<Vec<u32>>,
    /// Local torchvision ResNet state dict (ImageNet weights) to start from; never downloaded.
    #[arg(long, value_name = "PATH")]
    pub pretrained: Option<PathBuf>,
    /// Seed of the initialisation, the shuffling and the validation split.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Grasps per batch.
    #[arg(long)]
    pub batch_size: Option<u32>,
    /// Adam learning rate.
    #[arg(long)]
    pub lr: Option<f64>,
    /// Fraction of each object's grasps held out for validation, in [0, 1).
    #[arg(long)]
    pub val_fraction: Option<f64>,
    /// Stop after this many epochs without a lower validation loss.
    #[arg(long)]
    pub patience: Option<u32>,
    /// Torch threads (default 1).
    #[arg(long)]
    pub threads: Option<u32>,
    /// Train on these objects only.
    #[arg(long, num_args = 1..)]
    pub objects: Option<Vec<String>>,
    /// Do not subtract the background images.
    #[arg(long)]
    pub no_background: bool,
    /// No progress output.
    #[arg(long)]
    pub quiet: bool,
}

/// Appends `--flag value` when the option is set.
pub(crate) fn push_opt<T: ToString>(out: &mut Vec<String>, flag: &str, value: &Option<T>) {
    if let Some(v) = value {
        out.push(flag.to_string());
        out.push(v.to_string());
    }
}

/// Appends `--flag v1 v2 ...` when the list option is set.
pub(crate) fn push_list<T: ToString>(out: &mut Vec<String>, flag: &str, values: &Option<Vec<T>>) {
    if let Some(vs) = values {
        out.push(flag.to_string());
        out.extend(vs.iter().map(ToString::to_string));
    }
}

/// Appends `--data f1 f2 ...`.
pub(crate) fn push_paths(out: &mut Vec<String>, flag: &str, paths: &[PathBuf]) {
    out.push(flag.to_string());
    out.extend(paths.iter().map(|p| p.display().to_string()));
}

impl Args {
    /// The `python -m regrasp.train` command line.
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
        push_opt(&mut a, "--val-fraction", &self.val_fraction);
        push_opt(&mut a, "--patience", &self.patience);
        push_opt(&mut a, "--threads", &self.threads);
        push_list(&mut a, "--objects", &self.objects);
        if self.no_background {
            a.push("--no-background".into());
        }
        if self.quiet {
            a.push("--quiet".into());
        }
        a
    }
}

/// Runs `python -m regrasp.train` with the arguments.
pub fn run(args: Args) -> anyhow::Result<()> {
    crate::python::run_module("regrasp.train", &args.to_python_args())
}
