//! Where a URDF's `package://` and relative URIs point, by the ROS convention.
//!
//! `package://pkg/rest` names `rest` inside the folder of ROS package `pkg`. The folder is
//! looked up, in this order:
//! 1. in the search path: each folder `D` of `ROS_PACKAGE_PATH` (`:`-separated; the CLI's
//!    `--package-path` prepends to it), as `D` itself when its name is `pkg` or its
//!    `package.xml` names `pkg`, else as `D/pkg` or `D/*/pkg` (a workspace's `src/` layout) when
//!    that folder exists;
//! 2. above the URDF: the nearest folder holding the URDF whose name is `pkg` or whose
//!    `package.xml` names `pkg` (a package that ships its own URDFs, e.g. `pkg/urdf/x.urdf`);
//! 3. otherwise, as before this lookup existed, `rest` relative to the URDF's folder.
//!
//! `file://` URIs and absolute paths are taken as they are; other relative paths are relative
//! to the URDF's folder.
//!
//! ```
//! use std::path::{Path, PathBuf};
//! use regrasp_sim::package::resolve_uri_in;
//! let urdf_dir = Path::new("/data/objects/urdf");
//! assert_eq!(resolve_uri_in("meshes/a.obj", urdf_dir, &[]), PathBuf::from("/data/objects/urdf/meshes/a.obj"));
//! assert_eq!(resolve_uri_in("file:///m/a.stl", urdf_dir, &[]), PathBuf::from("/m/a.stl"));
//! // No package folder found anywhere: relative to the URDF, as a plain path.
//! assert_eq!(
//!     resolve_uri_in("package://nowhere/meshes/a.obj", urdf_dir, &[]),
//!     PathBuf::from("/data/objects/urdf/meshes/a.obj")
//! );
//! ```

use std::path::{Path, PathBuf};

use crate::SimError;

/// The environment variable that holds the package search path (ROS's).
pub const PACKAGE_PATH_ENV: &str = "ROS_PACKAGE_PATH";

/// The package search path from [`PACKAGE_PATH_ENV`] (empty when unset).
pub fn search_path_from_env() -> Vec<PathBuf> {
    std::env::var_os(PACKAGE_PATH_ENV)
        .map(|v| {
            std::env::split_paths(&v)
                .filter(|p| !p.as_os_str().is_empty())
                .collect()
        })
        .unwrap_or_default()
}

/// Whether `dir` is ROS package `name`: its folder name is `name` or its `package.xml` says
/// `<name>name</name>`.
fn is_package(dir: &Path, name: &str) -> bool {
    if dir.file_name().is_some_and(|n| n == name) && dir.is_dir() {
        return true;
    }
    let Ok(xml) = std::fs::read_to_string(dir.join("package.xml")) else {
        return false;
    };
    xml.split("<name>")
        .nth(1)
        .and_then(|rest| rest.split("</name>").next())
        .is_some_and(|n| n.trim() == name)
}

/// The folder of ROS package `name` for a URDF in `urdf_dir`, with `search` as the package
/// search path (see the [module docs](self)), or `None`.
pub fn package_dir(name: &str, urdf_dir: &Path, search: &[PathBuf]) -> Option<PathBuf> {
    if name.is_empty() || name.contains(['/', '\\']) || name == "." || name == ".." {
        return None;
    }
    for dir in search {
        if is_package(dir, name) {
            return Some(dir.clone());
        }
        let direct = dir.join(name);
        if direct.is_dir() {
            return Some(direct);
        }
        if let Ok(entries) = std::fs::read_dir(dir) {
            let mut nested: Vec<PathBuf> = entries
                .flatten()
                .map(|e| e.path().join(name))
                .filter(|p| p.is_dir())
                .collect();
            nested.sort();
            if let Some(found) = nested.into_iter().next() {
                return Some(found);
            }
        }
    }
    urdf_dir
        .ancestors()
        .find(|dir| is_package(dir, name))
        .map(Path::to_path_buf)
}

/// The file a URDF URI names, for a URDF in `base_dir`, with `search` as the package search path
/// (see the [module docs](self)).
pub fn resolve_uri_in(uri: &str, base_dir: &Path, search: &[PathBuf]) -> PathBuf {
    if let Some(rest) = uri.strip_prefix("package://") {
        let (name, inside) = rest.split_once('/').unwrap_or((rest, ""));
        if let Some(dir) = package_dir(name, base_dir, search) {
            return dir.join(inside);
        }
        return base_dir.join(inside);
    }
    let path = Path::new(uri.strip_prefix("file://").unwrap_or(uri));
    if path.is_absolute() {
        path.to_path_buf()
    } else {
        base_dir.join(path)
    }
}

/// [`resolve_uri_in`] with the search path from [`PACKAGE_PATH_ENV`].
pub fn resolve_uri(uri: &str, base_dir: &Path) -> PathBuf {
    resolve_uri_in(uri, base_dir, &search_path_from_env())
}

/// A mesh file that a URDF's collision geometry names: the URI as written in the file and the
/// file it resolves to on this machine ([`resolve_uri`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MeshFile {
    /// `<mesh filename>` as written, e.g. `meshes/a.obj` or `package://pkg/meshes/a.obj`.
    pub uri: String,
    /// Where it resolves to here.
    pub path: PathBuf,
}

/// The mesh files of the collision geometry of the URDF at `urdf_path`, each URI once, in the
/// file's order: what a copy of the object needs beside the URDF (`collect --ray` ships them to
/// the nodes). Primitive geometry names no file.
///
/// ```
/// use regrasp_sim::package::urdf_mesh_files;
/// let dir = std::env::temp_dir().join(format!("mesh-files-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let urdf = dir.join("o.urdf");
/// std::fs::write(&urdf, r#"<robot name="o"><link name="l">
///   <collision><geometry><mesh filename="meshes/a.obj"/></geometry></collision>
///   <collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
/// </link></robot>"#).unwrap();
/// let files = urdf_mesh_files(&urdf).unwrap();
/// assert_eq!(files.len(), 1);
/// assert_eq!(files[0].uri, "meshes/a.obj");
/// assert_eq!(files[0].path, dir.join("meshes/a.obj"));
/// ```
///
/// # Errors
/// [`SimError::Io`] for an unreadable file, [`SimError::Urdf`] naming it for malformed XML.
pub fn urdf_mesh_files(urdf_path: &Path) -> Result<Vec<MeshFile>, SimError> {
    let text = std::fs::read_to_string(urdf_path).map_err(|source| SimError::Io {
        path: urdf_path.to_path_buf(),
        source,
    })?;
    let robot = urdf_rs::read_from_string(&text).map_err(|e| SimError::Urdf {
        path: urdf_path.to_path_buf(),
        reason: format!("malformed URDF: {}", crate::error::one_line(&e.to_string())),
    })?;
    let base_dir = urdf_path.parent().unwrap_or(Path::new("."));
    let mut out: Vec<MeshFile> = Vec::new();
    for link in &robot.links {
        for collision in &link.collision {
            if let urdf_rs::Geometry::Mesh { filename, .. } = &collision.geometry {
                if !out.iter().any(|m| &m.uri == filename) {
                    out.push(MeshFile {
                        uri: filename.clone(),
                        path: resolve_uri(filename, base_dir),
                    });
                }
            }
        }
    }
    Ok(out)
}
