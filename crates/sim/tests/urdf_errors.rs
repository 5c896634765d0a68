//! Bad URDFs give one clear error naming the file and the problem; good ones (primitives and
//! meshes) load with the declared mass properties.

use std::path::Path;

use regrasp_sim::gripper::GripperSpec;
use regrasp_sim::objects::ObjectSpec;

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn object_urdf(mass: &str, geometry: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="thing">
  <link name="thing">
    <inertial><origin xyz="0.01 0 0"/><mass value="{mass}"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
    <collision><geometry>{geometry}</geometry></collision>
    <contact><lateral_friction value="0.8"/></contact>
  </link>
</robot>"#
    )
}

#[test]
fn missing_file_names_the_file() {
    let err = ObjectSpec::from_urdf_file(Path::new("/nonexistent/dir/cup.urdf")).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("/nonexistent/dir/cup.urdf"), "{msg}");
}

#[test]
fn malformed_xml_names_the_file_and_says_malformed() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "broken.urdf", "<robot name='x'><link name='a'>");
    let msg = ObjectSpec::from_urdf_file(&p).unwrap_err().to_string();
    assert!(
        msg.contains("broken.urdf") && msg.contains("malformed"),
        "{msg}"
    );
}

#[test]
fn non_positive_mass_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    for mass in ["0", "-0.2"] {
        let p = write(
            dir.path(),
            "heavy.urdf",
            &object_urdf(mass, r#"<box size="0.05 0.05 0.05"/>"#),
        );
        let msg = ObjectSpec::from_urdf_file(&p).unwrap_err().to_string();
        assert!(
            msg.contains("heavy.urdf") && msg.contains("non-positive"),
            "{msg}"
        );
    }
}

#[test]
fn missing_mesh_names_the_mesh() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "meshy.urdf",
        &object_urdf(
            "0.2",
            r#"<mesh filename="package://pkg/meshes/nothere.stl"/>"#,
        ),
    );
    let msg = ObjectSpec::from_urdf_file(&p).unwrap_err().to_string();
    assert!(
        msg.contains("meshy.urdf") && msg.contains("nothere.stl"),
        "{msg}"
    );
}

#[test]
fn primitive_object_loads_with_its_mass_com_and_friction() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "cyl.urdf",
        &object_urdf("0.3", r#"<cylinder radius="0.03" length="0.12"/>"#),
    );
    let o = ObjectSpec::from_urdf_file(&p).unwrap();
    assert_eq!(o.name, "thing");
    assert!((o.mass_kg - 0.3).abs() < 1e-12);
    assert!((o.com_in_object_m[0] - 0.01).abs() < 1e-9);
    assert!((o.friction - 0.8).abs() < 1e-12);
    // URDF cylinders run along z.
    let s = o.size_m();
    assert!(
        (s[2] - 0.12).abs() < 1e-4 && (s[0] - 0.06).abs() < 1e-4,
        "{s:?}"
    );
}

#[test]
fn obj_mesh_is_decomposed_into_convex_parts() {
    let dir = tempfile::tempdir().unwrap();
    // A 40 × 20 × 10 mm box as an OBJ mesh.
    let mut obj = String::new();
    for &(x, y, z) in &[
        (-1.0, -1.0, -1.0),
        (1.0, -1.0, -1.0),
        (1.0, 1.0, -1.0),
        (-1.0, 1.0, -1.0),
        (-1.0, -1.0, 1.0),
        (1.0, -1.0, 1.0),
        (1.0, 1.0, 1.0),
        (-1.0, 1.0, 1.0),
    ] {
        obj += &format!("v {} {} {}\n", x * 0.02, y * 0.01, z * 0.005);
    }
    for f in [
        [1, 3, 2],
        [1, 4, 3],
        [5, 6, 7],
        [5, 7, 8],
        [1, 2, 6],
        [1, 6, 5],
        [2, 3, 7],
        [2, 7, 6],
        [3, 4, 8],
        [3, 8, 7],
        [4, 1, 5],
        [4, 5, 8],
    ] {
        obj += &format!("f {} {} {}\n", f[0], f[1], f[2]);
    }
    write(dir.path(), "block.obj", &obj);
    let p = write(
        dir.path(),
        "block.urdf",
        &object_urdf("0.1", r#"<mesh filename="block.obj" scale="1 1 2"/>"#),
    );
    let o = ObjectSpec::from_urdf_file(&p).unwrap();
    assert!(!o.parts.is_empty());
    let s = o.size_m();
    assert!(
        (s[0] - 0.04).abs() < 2e-3 && (s[2] - 0.02).abs() < 2e-3,
        "{s:?}"
    );
}

#[test]
fn non_fixed_joint_in_an_object_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let text = r#"<robot name="r">
  <link name="a"><inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
    <collision><geometry><sphere radius="0.02"/></geometry></collision></link>
  <link name="b"/>
  <joint name="hinge" type="revolute"><parent link="a"/><child link="b"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
</robot>"#;
    let p = write(dir.path(), "hinged.urdf", text);
    let msg = ObjectSpec::from_urdf_file(&p).unwrap_err().to_string();
    assert!(
        msg.contains("hinged.urdf") && msg.contains("hinge"),
        "{msg}"
    );
}

#[test]
fn gripper_sensor_config_must_name_existing_pads() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = std::fs::read_to_string(regrasp_sim::gripper::builtin_urdf_path()).unwrap();
    let u = write(dir.path(), "g.urdf", &urdf);
    let s = write(
        dir.path(),
        "g.sensor.json",
        r#"{"left_pad_link": "left_pad", "right_pad_link": "nope", "resolution_px": [96, 128], "active_area_m": [0.024, 0.032]}"#,
    );
    let msg = GripperSpec::from_files(&u, &s).unwrap_err().to_string();
    assert!(msg.contains("g.urdf") && msg.contains("nope"), "{msg}");
    // And a pad frame that breaks the convention is caught.
    let flipped = urdf.replace(
        r#"rpy="1.5707963267948966 0 1.5707963267948966""#,
        r#"rpy="0 0 0""#,
    );
    let u2 = write(dir.path(), "flipped.urdf", &flipped);
    let s2 = write(
        dir.path(),
        "ok.sensor.json",
        r#"{"left_pad_link": "left_pad", "right_pad_link": "right_pad", "resolution_px": [96, 128], "active_area_m": [0.024, 0.032]}"#,
    );
    let msg = GripperSpec::from_files(&u2, &s2).unwrap_err().to_string();
    assert!(
        msg.contains("flipped.urdf") && msg.contains("left pad frame"),
        "{msg}"
    );
    // The shipped files load.
    let g = GripperSpec::from_files(&u, &s2).unwrap();
    assert!((g.stroke_m() - 0.11).abs() < 1e-6);
}

#[test]
fn library_noise_scale_is_read_defaults_to_one_and_must_be_valid() {
    use regrasp_sim::objects::ObjectLibrary;
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "thing.urdf",
        &object_urdf("0.1", r#"<box size="0.05 0.05 0.05"/>"#),
    );
    let lib = |extra: &str| {
        format!(
            r#"{{"objects": [{{"name": "a", "set": "train", "urdf": "thing.urdf", "friction": 0.5{extra}}},
                {{"name": "b", "set": "test", "urdf": "thing.urdf", "friction": 0.5}}]}}"#
        )
    };
    write(dir.path(), "library.json", &lib(r#", "noise_scale": 1.4"#));
    let l = ObjectLibrary::load_dir(dir.path()).unwrap();
    assert_eq!(l.get("a").unwrap().lateral_noise_scale, 1.4);
    assert_eq!(l.get("b").unwrap().lateral_noise_scale, 1.0);
    write(dir.path(), "library.json", &lib(r#", "noise_scale": -2"#));
    let msg = ObjectLibrary::load_dir(dir.path()).unwrap_err().to_string();
    assert!(
        msg.contains("library.json") && msg.contains("noise_scale"),
        "{msg}"
    );
    // The built-in library widens the noise of the light, short objects.
    let builtin = ObjectLibrary::builtin().unwrap();
    assert!(builtin.get("conair_brush").unwrap().lateral_noise_scale > 1.0);
}

/// PyBullet's object collection writes inertias no rigid body has (`random_urdfs/008/008.urdf`:
/// `ixx=1 iyy=1 izz=0`) and expects the simulator to compute them from the collision geometry:
/// the object loads with the geometry's inertia and one warning line naming the file.
#[test]
fn non_physical_inertia_is_computed_from_the_geometry_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = |inertia: &str| {
        format!(
            r#"<robot name="pyb"><link name="base">
  <contact><lateral_friction value="0.8"/></contact>
  <inertial><origin xyz="0 0 0"/><mass value="0.2"/><inertia {inertia}/></inertial>
  <collision><geometry><box size="0.04 0.10 0.03"/></geometry></collision>
</link></robot>"#
        )
    };
    let p = write(
        dir.path(),
        "008.urdf",
        &urdf(r#"ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="0""#),
    );
    let spec = ObjectSpec::from_urdf_file(&p).unwrap();
    assert_eq!(spec.warnings.len(), 1, "{:?}", spec.warnings);
    let w = &spec.warnings[0];
    assert!(
        w.contains("008.urdf") && w.contains("non-physical inertia"),
        "{w}"
    );
    assert!(!w.contains('\n'), "{w}");
    // The box's own inertia at 0.2 kg: m (b² + c²) / 12 about x.
    let ixx = 0.2 * (0.10f64.powi(2) + 0.03f64.powi(2)) / 12.0;
    assert!(
        (spec.inertia_kg_m2[0][0] - ixx).abs() < 1e-6 * ixx.max(1.0),
        "{:?}",
        spec.inertia_kg_m2
    );
    assert!((spec.friction - 0.8).abs() < 1e-12);
    // The triangle inequality broken (a rod cannot have izz > ixx + iyy) is replaced too; a
    // physical inertia is kept, silently.
    let p = write(
        dir.path(),
        "rod.urdf",
        &urdf(r#"ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="5e-4""#),
    );
    let spec = ObjectSpec::from_urdf_file(&p).unwrap();
    assert!(
        spec.warnings[0].contains("exceeds the sum"),
        "{:?}",
        spec.warnings
    );
    let p = write(
        dir.path(),
        "ok.urdf",
        &urdf(r#"ixx="2e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="2e-4""#),
    );
    let spec = ObjectSpec::from_urdf_file(&p).unwrap();
    assert!(spec.warnings.is_empty(), "{:?}", spec.warnings);
    assert!((spec.inertia_kg_m2[0][0] - 2e-4).abs() < 1e-12);
}

/// The built-in library loads without remarks.
#[test]
fn the_library_loads_without_warnings() {
    let library = regrasp_sim::objects::ObjectLibrary::builtin().unwrap();
    for o in library.objects() {
        assert!(o.warnings.is_empty(), "{}: {:?}", o.name, o.warnings);
    }
}
