//! `package://` mesh URIs resolved by the ROS convention (issue 22): the package search path
//! (`ROS_PACKAGE_PATH`, which the CLI's `--package-path` extends), the package a URDF ships in,
//! and the old fallback relative to the URDF. One test binary with one environment-changing
//! test, so that no other test sees the variable change.

use std::path::{Path, PathBuf};

use regrasp_sim::objects::ObjectSpec;
use regrasp_sim::package::{package_dir, resolve_uri_in, PACKAGE_PATH_ENV};

/// A 40 × 30 × 20 mm box as an OBJ file.
const BOX_OBJ: &str = "v -0.02 -0.015 -0.01\nv 0.02 -0.015 -0.01\nv 0.02 0.015 -0.01\nv -0.02 0.015 -0.01\n\
v -0.02 -0.015 0.01\nv 0.02 -0.015 0.01\nv 0.02 0.015 0.01\nv -0.02 0.015 0.01\n\
f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";

fn urdf(mesh_uri: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="boxy">
  <link name="boxy">
    <inertial><mass value="0.1"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><geometry><mesh filename="{mesh_uri}"/></geometry></collision>
  </link>
</robot>"#
    )
}

fn write(path: &Path, text: &str) -> PathBuf {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
    path.to_path_buf()
}

#[test]
fn package_uris_resolve_by_the_ros_convention() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path();
    // A package that ships its URDF: ws/src/my_objects/{package.xml, urdf/, meshes/}, its folder
    // named differently from the package (package.xml decides).
    write(
        &root.join("ws/src/objects_pkg/package.xml"),
        "<package format=\"3\">\n  <name>my_objects</name>\n</package>\n",
    );
    write(&root.join("ws/src/objects_pkg/meshes/box.obj"), BOX_OBJ);
    let own = write(
        &root.join("ws/src/objects_pkg/urdf/boxy.urdf"),
        &urdf("package://my_objects/meshes/box.obj"),
    );
    // A mesh in another package, found only through the search path (a workspace's src/).
    write(&root.join("other_ws/src/shared_meshes/box.obj"), BOX_OBJ);
    let elsewhere = write(
        &root.join("loose/boxy.urdf"),
        &urdf("package://shared_meshes/box.obj"),
    );

    std::env::remove_var(PACKAGE_PATH_ENV);
    // 1. The URDF's own package, found above it by its package.xml.
    let spec = ObjectSpec::from_urdf_file(&own).unwrap();
    let size = spec.size_m();
    assert!(
        (size[0] - 0.04).abs() < 1e-4 && (size[2] - 0.02).abs() < 1e-4,
        "{size:?}"
    );
    // 2. Without the search path the other package is not found: one error line naming the
    //    file it looked for.
    let err = ObjectSpec::from_urdf_file(&elsewhere)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("boxy.urdf") && err.contains("box.obj"),
        "{err}"
    );
    assert!(!err.contains('\n'), "{err}");
    // 3. With it (as `--package-path other_ws` sets it), the mesh is found.
    std::env::set_var(PACKAGE_PATH_ENV, root.join("other_ws"));
    let spec = ObjectSpec::from_urdf_file(&elsewhere).unwrap();
    assert!((spec.size_m()[1] - 0.03).abs() < 1e-4);
    std::env::remove_var(PACKAGE_PATH_ENV);

    // The lookup itself: the search path first, then above the URDF.
    let search = [root.join("other_ws/src")];
    assert_eq!(
        package_dir("shared_meshes", &root.join("loose"), &search),
        Some(root.join("other_ws/src/shared_meshes"))
    );
    assert_eq!(
        package_dir("my_objects", &root.join("ws/src/objects_pkg/urdf"), &[]),
        Some(root.join("ws/src/objects_pkg"))
    );
    assert_eq!(package_dir("..", root, &search), None);
    assert_eq!(
        resolve_uri_in("package://absent/m.obj", &root.join("loose"), &search),
        root.join("loose/m.obj")
    );
}
