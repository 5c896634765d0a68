//! Mesh collisions of a URDF (`<mesh filename scale>`): OBJ and STL files read, checked and split
//! into convex parts with parry's VHACD.
//!
//! parry's decomposition panics on some inputs (an empty decomposition, vertices far from the
//! origin whose voxelisation overflows, flat or degenerate hulls: found by
//! `tests/urdf_mutations.rs`), so every mesh is checked before it reaches VHACD and the parts are
//! assembled here rather than by `SharedShape::convex_decomposition`: an unusable mesh is an
//! error naming the file, never a panic.

use std::path::{Path, PathBuf};

use rapier3d::math::{Pose, Vector};
use rapier3d::parry::shape::SharedShape;
use rapier3d::parry::transformation::try_convex_hull;
use rapier3d::parry::transformation::vhacd::{VHACDParameters, VHACD};

/// The largest vertex coordinate (object frame, metres, after scaling) a mesh may have
/// ([`MAX_LENGTH_M`](crate::limits::MAX_LENGTH_M)): far beyond any graspable object, and well
/// inside what VHACD's voxelisation handles.
pub const MAX_COORDINATE_M: f32 = crate::limits::MAX_LENGTH_M as f32;

/// The smallest extent (metres, along each axis of the mesh's bounding box) of a solid mesh.
pub const MIN_EXTENT_M: f32 = 1e-5;

/// The convex parts of the mesh at `path` scaled by `scale`, in the mesh's frame.
///
/// # Errors
/// A one-line reason: the file is missing or unreadable, not OBJ/STL, empty, out of range,
/// flat, or has no convex decomposition.
pub(crate) fn mesh_parts(path: &Path, scale: [f64; 3]) -> Result<Vec<(Pose, SharedShape)>, String> {
    let (vertices, indices) = read_mesh(path, scale)?;
    let (lo, hi) = vertices.iter().fold(
        (
            Vector::splat(f32::INFINITY),
            Vector::splat(f32::NEG_INFINITY),
        ),
        |(lo, hi), v| (lo.min(*v), hi.max(*v)),
    );
    let extent = hi - lo;
    if extent.min_element() < MIN_EXTENT_M {
        return Err(format!(
            "the mesh is flat or degenerate (bounding box {:?} m): a solid needs an extent of at \
             least {MIN_EXTENT_M} m along every axis",
            extent
        ));
    }
    if try_convex_hull(&vertices).is_err() {
        return Err("the vertices have no convex hull (degenerate mesh)".into());
    }
    let decomposition = VHACD::decompose(&VHACDParameters::default(), &vertices, &indices, true);
    let parts: Vec<(Pose, SharedShape)> = decomposition
        .compute_exact_convex_hulls(&vertices, &indices)
        .into_iter()
        .filter_map(|(v, i)| SharedShape::convex_mesh(v, &i))
        .map(|s| (Pose::IDENTITY, s))
        .collect();
    if parts.is_empty() {
        return Err("no convex part (degenerate mesh)".into());
    }
    Ok(parts)
}

/// The file a URDF `<mesh filename>` names ([`crate::package::resolve_uri`]: `package://` by
/// the ROS convention, `file://` and relative paths from `base_dir`, the URDF's folder).
pub(crate) fn resolve_mesh(filename: &str, base_dir: &Path) -> PathBuf {
    crate::package::resolve_uri(filename, base_dir)
}

type MeshData = (Vec<Vector>, Vec<[u32; 3]>);

/// The vertices (scaled) and triangles of an OBJ or STL file, checked: at least one triangle,
/// indices in range, finite coordinates within [`MAX_COORDINATE_M`], a solid extent.
fn read_mesh(path: &Path, scale: [f64; 3]) -> Result<MeshData, String> {
    if !path.exists() {
        return Err("file not found".into());
    }
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    let s = |p: [f32; 3]| {
        Vector::new(
            p[0] * scale[0] as f32,
            p[1] * scale[1] as f32,
            p[2] * scale[2] as f32,
        )
    };
    let (vertices, indices): MeshData = match ext.as_str() {
        "obj" => {
            let options = tobj::LoadOptions {
                triangulate: true,
                single_index: true,
                ..Default::default()
            };
            let (models, _) = tobj::load_obj(path, &options).map_err(|e| e.to_string())?;
            let mut vertices = Vec::new();
            let mut indices = Vec::new();
            for m in models {
                let offset = vertices.len() as u32;
                vertices.extend(
                    m.mesh
                        .positions
                        .chunks_exact(3)
                        .map(|p| s([p[0], p[1], p[2]])),
                );
                indices.extend(
                    m.mesh
                        .indices
                        .chunks_exact(3)
                        .map(|t| [t[0] + offset, t[1] + offset, t[2] + offset]),
                );
            }
            (vertices, indices)
        }
        "stl" => {
            let mut file = std::fs::File::open(path).map_err(|e| e.to_string())?;
            let mesh = stl_io::read_stl(&mut file).map_err(|e| e.to_string())?;
            let vertices = mesh
                .vertices
                .iter()
                .map(|v| s([v[0], v[1], v[2]]))
                .collect();
            let indices = mesh
                .faces
                .iter()
                .map(|f| f.vertices.map(|i| i as u32))
                .collect();
            (vertices, indices)
        }
        other => {
            return Err(format!(
                "unsupported mesh format '.{other}' (use OBJ or STL)"
            ))
        }
    };
    if indices.is_empty() || vertices.iter().any(|v| !v.is_finite()) {
        return Err("no triangles, or non-finite vertices".into());
    }
    if let Some(v) = vertices
        .iter()
        .find(|v| v.abs().max_element() > MAX_COORDINATE_M)
    {
        return Err(format!(
            "vertex {v:?} (after scaling) lies more than {MAX_COORDINATE_M} m from the origin"
        ));
    }
    if indices
        .iter()
        .flatten()
        .any(|&i| i as usize >= vertices.len())
    {
        return Err("a face index is out of range".into());
    }
    Ok((vertices, indices))
}
