//! `--package-path` (issue 22): a URDF whose mesh is `package://pkg/...` in another folder loads
//! once that folder is given, and a bad folder is one error line, exit 2.

mod common;
use common::regrasp;

const BOX_OBJ: &str = "v -0.02 -0.015 -0.01\nv 0.02 -0.015 -0.01\nv 0.02 0.015 -0.01\n\
v -0.02 0.015 -0.01\nv -0.02 -0.015 0.01\nv 0.02 -0.015 0.01\nv 0.02 0.015 0.01\n\
v -0.02 0.015 0.01\nf 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\n\
f 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";

#[test]
fn package_path_finds_a_mesh_in_another_package() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    std::fs::create_dir_all(dir.join("meshes_ws/box_meshes")).unwrap();
    std::fs::write(dir.join("meshes_ws/box_meshes/box.obj"), BOX_OBJ).unwrap();
    std::fs::write(
        dir.join("boxy.urdf"),
        r#"<?xml version="1.0"?>
<robot name="boxy"><link name="boxy">
  <inertial><mass value="0.1"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  <collision><geometry><mesh filename="package://box_meshes/box.obj"/></geometry></collision>
</link></robot>"#,
    )
    .unwrap();
    // Without the folder: the mesh is not found, one line naming the URDF and the mesh.
    let out = regrasp(&["objects", "--object-urdf", "boxy.urdf"], dir);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("boxy.urdf") && stderr.contains("box.obj"),
        "{stderr}"
    );
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    // With it (a global option: before or after the subcommand).
    for args in [
        &[
            "--package-path",
            "meshes_ws",
            "objects",
            "--object-urdf",
            "boxy.urdf",
        ][..],
        &[
            "objects",
            "--object-urdf",
            "boxy.urdf",
            "--package-path",
            "meshes_ws",
        ][..],
    ] {
        let out = regrasp(args, dir);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(stdout.contains("boxy"), "{stdout}");
    }
    // A folder that does not exist: one line, exit 2.
    let out = regrasp(
        &[
            "objects",
            "--object-urdf",
            "boxy.urdf",
            "--package-path",
            "nowhere",
        ],
        dir,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("--package-path") && stderr.contains("nowhere"),
        "{stderr}"
    );
}
