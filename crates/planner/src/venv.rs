//! Finding the project's Python environment for the embedded interpreter.
//!
//! The embedded interpreter does not read `VIRTUAL_ENV`, so the planner looks for the venv
//! itself and adds its `site-packages` with `site.addsitedir` before importing torch. Order:
//!
//! 1. the running executable's venv (`<venv>/bin/regrasp`, `<venv>/pyvenv.cfg` present);
//! 2. `$REGRASP_VENV`;
//! 3. a `.venv` (with `pyvenv.cfg`) in the current directory or one above it;
//! 4. a `.venv` in or above this crate's source directory (for `cargo run`/`cargo test`).

use std::path::{Path, PathBuf};

/// A venv root: a folder holding `pyvenv.cfg`.
fn is_venv(dir: &Path) -> bool {
    dir.join("pyvenv.cfg").is_file()
}

fn venv_above(start: &Path) -> Option<PathBuf> {
    start
        .ancestors()
        .map(|dir| dir.join(".venv"))
        .find(|candidate| is_venv(candidate))
}

/// The venv the planner will use, found as described in the module docs; `None` if none is found
/// (the interpreter then only sees its own site-packages).
pub fn find_venv() -> Option<PathBuf> {
    if let Ok(exe) = std::env::current_exe() {
        let exe = exe.canonicalize().unwrap_or(exe);
        if let Some(root) = exe.parent().and_then(Path::parent) {
            if is_venv(root) {
                return Some(root.to_path_buf());
            }
        }
    }
    if let Some(dir) = std::env::var_os("REGRASP_VENV") {
        let dir = PathBuf::from(dir);
        if is_venv(&dir) {
            return Some(dir);
        }
    }
    if let Some(found) = std::env::current_dir()
        .ok()
        .and_then(|cwd| venv_above(&cwd))
    {
        return Some(found);
    }
    venv_above(Path::new(env!("CARGO_MANIFEST_DIR")))
}

/// The repository root that holds `venv` (its parent folder), if it looks like this project
/// (has `assets/`).
pub fn repo_root_of(venv: &Path) -> Option<PathBuf> {
    let root = venv.parent()?;
    root.join("assets").is_dir().then(|| root.to_path_buf())
}

/// Candidate locations of the default model, in the order they are tried: `$REGRASP_MODEL`,
/// then `assets/models/default.pt` under the venv's repository, the current directory or one
/// above it, and this crate's repository.
pub fn default_model_candidates() -> Vec<PathBuf> {
    const REL: &str = "assets/models/default.pt";
    let mut out = Vec::new();
    if let Some(p) = std::env::var_os("REGRASP_MODEL") {
        out.push(PathBuf::from(p));
    }
    if let Some(root) = find_venv().as_deref().and_then(repo_root_of) {
        out.push(root.join(REL));
    }
    if let Ok(cwd) = std::env::current_dir() {
        out.extend(cwd.ancestors().map(|dir| dir.join(REL)));
    }
    out.extend(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .ancestors()
            .map(|dir| dir.join(REL)),
    );
    let mut seen = std::collections::HashSet::new();
    out.retain(|p| seen.insert(p.clone()));
    out
}

/// The default model: the first existing file of [`default_model_candidates`].
/// `$REGRASP_MODEL`, when set, is used as is (a missing file is then reported by the loader).
pub fn default_model_path() -> Result<PathBuf, crate::PlannerError> {
    if let Some(p) = std::env::var_os("REGRASP_MODEL") {
        return Ok(PathBuf::from(p));
    }
    let candidates = default_model_candidates();
    candidates
        .iter()
        .find(|p| p.is_file())
        .cloned()
        .ok_or_else(|| {
            crate::PlannerError::NoDefaultModel(
                candidates
                    .first()
                    .map(|p| p.display().to_string())
                    .unwrap_or_else(|| "assets/models/default.pt".into()),
            )
        })
}
