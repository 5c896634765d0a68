//! `--ray`, `--parts`, `--cpus-per-part`, `--retries`, `--staging`: running `collect` or `eval
//! regrasp` as parts on a Ray cluster, shared by both. The Ray driver is the Python package's
//! `regrasp.cluster` (Ray's API is Python); this module checks the options, resolves the input
//! files and hands the run over to it with the command line minus the options it sets per part.
//!
//! Each part runs `regrasp <subcommand> <the same options> --shard K/N --threads C --out <part>`
//! on a node of the cluster (the node's `python -m regrasp`, or this binary when the node has
//! it), its inputs (model, URDFs) shipped through Ray's object store unless the node holds the
//! same file at the same path, its output shipped back; the driver then joins the parts here with
//! `--merge`, which gives what the single-machine run writes.

use std::path::{Path, PathBuf};

use anyhow::{bail, Result};

/// The Ray options of `collect` and `eval regrasp`.
#[derive(clap::Args, Debug, Clone)]
#[command(next_help_heading = "Ray cluster")]
pub struct ClusterArgs {
    /// Run the parts on a Ray cluster (`pip install regrasp[ray]`): `local` (a cluster started
    /// on this machine for the run, sized to it), `auto` (the running cluster of this machine,
    /// e.g. on one of its nodes) or the head node's address `HOST:PORT`. The result equals the
    /// single-machine run's.
    #[arg(long, value_name = "ADDRESS")]
    pub ray: Option<String>,
    /// Parts of the run (default: the cluster's CPUs over `--cpus-per-part`, at most the grasps
    /// per object). Each part costs a process start on its node (for `eval regrasp` with torch,
    /// seconds), so fewer, larger parts are cheaper.
    #[arg(long, value_name = "N", requires = "ray")]
    pub parts: Option<u32>,
    /// CPUs each part reserves on its node, and its worker threads.
    #[arg(long, value_name = "N", default_value_t = 1, requires = "ray")]
    pub cpus_per_part: u32,
    /// Attempts of a failed part (a killed worker or node, a crash) after its first.
    #[arg(long, value_name = "N", default_value_t = 2, requires = "ray")]
    pub retries: u32,
    /// Keep the parts' outputs in this folder on this machine (default: a temporary folder,
    /// removed after the merge).
    #[arg(long, value_name = "DIR", requires = "ray")]
    pub staging: Option<PathBuf>,
}

/// Options of the subcommand that the driver sets per part or ships as files; they are taken
/// out of the command line handed to the parts.
const DRIVER_OPTIONS: [&str; 10] = [
    "--ray",
    "--parts",
    "--cpus-per-part",
    "--retries",
    "--staging",
    "--out",
    "--threads",
    "--model",
    "--gripper-urdf",
    "--package-path",
];

/// An input file of the run: the option that names it and its path on this machine.
pub struct Input<'a> {
    /// The option, e.g. `--model`.
    pub option: &'static str,
    /// The file.
    pub path: &'a Path,
    /// The mesh files an object URDF names ([`regrasp_sim::package::urdf_mesh_files`]),
    /// shipped with it and laid out on a node so that its URIs resolve there.
    pub meshes: Vec<regrasp_sim::package::MeshFile>,
}

/// What the driver needs besides the command line.
pub struct ClusterRun<'a> {
    /// `collect` or `eval-regrasp` (the driver's subcommand).
    pub kind: &'static str,
    /// The subcommand's words in this process's command line (`["collect"]` or `["eval",
    /// "regrasp"]`), taken out of what the parts get (global options before them are kept).
    pub subcommand: &'static [&'static str],
    /// Grasps per object of the run.
    pub grasps_per_object: u32,
    /// Grasps of the whole run (objects × grasps per object), for the progress bar and the
    /// driver's check of the merged result.
    pub grasps: usize,
    /// The run's output (a file for `collect`, a folder for `eval regrasp`).
    pub out: &'a Path,
    /// Files the parts read.
    pub inputs: Vec<Input<'a>>,
    /// Options of the subcommand that are also taken out (repeatable ones shipped as inputs,
    /// e.g. `collect`'s `--object-urdf`).
    pub extra_driver_options: &'a [&'static str],
}

impl ClusterArgs {
    /// Checks the options that the driver does not: positive counts, and that none of
    /// `conflicting` (e.g. `--shard`, `--merge`, `--resume`, by name) was given with `--ray`.
    pub fn check(&self, conflicting: &[(&str, bool)]) -> Result<()> {
        if self.ray.as_deref().is_some_and(|a| a.trim().is_empty()) {
            bail!("--ray: empty address (local, auto or HOST:PORT)");
        }
        if self.parts == Some(0) {
            bail!("--parts must be at least 1");
        }
        if self.cpus_per_part == 0 {
            bail!("--cpus-per-part must be at least 1");
        }
        if let Some((name, _)) = conflicting.iter().find(|(_, given)| *given) {
            bail!("--ray runs the parts itself: it cannot be combined with {name}");
        }
        Ok(())
    }

    /// Hands the run to the Ray driver (`python -m regrasp.cluster`), which prints its progress
    /// and the merged result, and reports its errors itself (one line, exit status 2).
    pub fn run(&self, address: &str, run: ClusterRun<'_>) -> Result<()> {
        let mut args: Vec<String> = vec![
            run.kind.into(),
            "--address".into(),
            address.into(),
            "--cpus-per-part".into(),
            self.cpus_per_part.to_string(),
            "--retries".into(),
            self.retries.to_string(),
            "--grasps-per-object".into(),
            run.grasps_per_object.to_string(),
            "--grasps".into(),
            run.grasps.to_string(),
            "--out".into(),
            lossy(run.out),
        ];
        if let Some(parts) = self.parts {
            args.extend(["--parts".into(), parts.to_string()]);
        }
        if let Some(dir) = &self.staging {
            args.extend(["--staging".into(), lossy(dir)]);
        }
        for word in crate::host::self_command()? {
            // `=`: a word such as `-m` (the wheel's `python -m regrasp`) is a value, not an option.
            args.push(format!("--regrasp-command={}", word.to_string_lossy()));
        }
        let mut meshes = Vec::new();
        for (k, input) in run.inputs.iter().enumerate() {
            let path = lossy(&std::path::absolute(input.path)?);
            args.push(format!("--input={}={path}", input.option));
            for mesh in &input.meshes {
                meshes.push(serde_json::json!({
                    "input": k,
                    "uri": mesh.uri,
                    "path": lossy(&std::path::absolute(&mesh.path)?),
                }));
            }
        }
        if !meshes.is_empty() {
            args.push(format!("--meshes-json={}", serde_json::Value::from(meshes)));
        }
        args.push("--".into());
        let skip: Vec<&str> = DRIVER_OPTIONS
            .iter()
            .chain(run.extra_driver_options)
            .copied()
            .collect();
        let tokens: Vec<String> = crate::host::args()
            .into_iter()
            .skip(1)
            .map(|a| a.to_string_lossy().into_owned())
            .collect();
        args.extend(without_options(
            &without_subcommand(&tokens, run.subcommand),
            &skip,
        ));
        crate::python::run_module("regrasp.cluster", &args)
    }
}

/// The environment variable under which `collect` and `eval regrasp` report every finished
/// grasp on stderr as one line `regrasp-progress DONE TOTAL` (value `lines`): the Ray driver sets
/// it for its parts and forwards the counts to the cluster run's one progress bar.
pub const PROGRESS_ENV: &str = "REGRASP_PROGRESS";

/// Reports `done` of `total` grasps on stderr when [`PROGRESS_ENV`] is `lines` (a part of a Ray
/// run); nothing otherwise.
pub fn report_progress(done: u64, total: u64) {
    static LINES: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    if *LINES.get_or_init(|| std::env::var_os(PROGRESS_ENV).is_some_and(|v| v == "lines")) {
        eprintln!("regrasp-progress {done} {total}");
    }
}

fn lossy(path: &Path) -> String {
    path.to_string_lossy().into_owned()
}

/// `tokens` (a command line after the program's name) without the first occurrence of the
/// subcommand's words: the global options before them and the subcommand's options after them.
fn without_subcommand(tokens: &[String], subcommand: &[&str]) -> Vec<String> {
    let n = subcommand.len();
    let at = (0..tokens.len().saturating_sub(n) + 1).find(|&i| {
        tokens
            .get(i..i + n)
            .is_some_and(|w| w.iter().eq(subcommand.iter()))
    });
    match at {
        Some(i) => tokens[..i]
            .iter()
            .chain(&tokens[i + n..])
            .cloned()
            .collect(),
        None => tokens.to_vec(),
    }
}

/// `words` without the options of `skip` and their values (`--opt VALUE` or `--opt=VALUE`);
/// everything after a `--` is kept as it is.
fn without_options(words: &[String], skip: &[&str]) -> Vec<String> {
    let mut out = Vec::new();
    let mut it = words.iter();
    while let Some(word) = it.next() {
        if word == "--" {
            out.push(word.clone());
            out.extend(it.cloned());
            break;
        }
        let name = word.split_once('=').map_or(word.as_str(), |(n, _)| n);
        if skip.contains(&name) {
            if !word.contains('=') {
                it.next();
            }
            continue;
        }
        out.push(word.clone());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn driver_options_and_their_values_are_taken_out() {
        let words: Vec<String> = [
            "--objects",
            "train",
            "--ray",
            "local",
            "--out=x.mcap",
            "--seed",
            "3",
            "--threads",
            "2",
            "--object-urdf",
            "a.urdf",
            "--parts",
            "4",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let kept = without_options(
            &words,
            &["--ray", "--out", "--threads", "--object-urdf", "--parts"],
        );
        assert_eq!(kept, ["--objects", "train", "--seed", "3"]);
    }

    #[test]
    fn the_subcommand_is_found_after_global_options() {
        let tokens: Vec<String> = ["--package-path", "p", "eval", "regrasp", "--seed", "3"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        assert_eq!(
            without_subcommand(&tokens, &["eval", "regrasp"]),
            ["--package-path", "p", "--seed", "3"]
        );
        assert_eq!(
            without_options(
                &without_subcommand(&tokens, &["eval", "regrasp"]),
                &["--package-path"]
            ),
            ["--seed", "3"]
        );
    }
}
