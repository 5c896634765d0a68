//! `regrasp cam`: class-activation maps of the grasp-quality model over one grasp's two
//! imprints (the paper's "what is the network looking at?"), by running `python -m regrasp.cam`.

use std::path::PathBuf;

/// Arguments of `regrasp cam`, forwarded to `python -m regrasp.cam`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// TorchScript model (`regrasp train` output).
    #[arg(long, value_name = "MODEL.pt")]
    pub model: PathBuf,
    /// Collected grasp file holding the grasp.
    #[arg(long, value_name = "FILE.mcap")]
    pub data: PathBuf,
    /// Grasp id in the file.
    #[arg(long, value_name = "K")]
    pub grasp: u64,
    /// Object name, when several objects share the grasp id.
    #[arg(long)]
    pub object: Option<String>,
    /// PNG to write.
    #[arg(long, value_name = "CAM.png")]
    pub out: PathBuf,
}

impl Args {
    /// The `python -m regrasp.cam` command line.
    pub fn to_python_args(&self) -> Vec<String> {
        let mut a = vec![
            "--model".to_string(),
            self.model.display().to_string(),
            "--data".to_string(),
            self.data.display().to_string(),
            "--grasp".to_string(),
            self.grasp.to_string(),
            "--out".to_string(),
            self.out.display().to_string(),
        ];
        crate::train::push_opt(&mut a, "--object", &self.object);
        a
    }
}

/// Runs `python -m regrasp.cam` with the arguments.
pub fn run(args: Args) -> anyhow::Result<()> {
    crate::python::run_module("regrasp.cam", &args.to_python_args())
}
