//! Generated objects: every one of them can be grasped in the cell (a proposal exists after the
//! drop), and the same (seed, index) gives the same object.

use regrasp_sim::cell::CellConfig;
use regrasp_sim::episode::Episode;
use regrasp_sim::procedural::{procedural_object, procedural_urdf};

#[test]
fn generated_objects_get_a_grasp_proposal() {
    let cfg = CellConfig::builtin().unwrap();
    for seed in [0_u64, 1] {
        for index in 0..24 {
            let generated = procedural_urdf(seed, index);
            let object = generated.object().unwrap();
            if let Err(e) = Episode::new(&cfg, &object, 3, 0) {
                panic!("{}: {e}\n{}", object.name, generated.urdf);
            }
        }
    }
}

#[test]
fn generated_object_is_a_pure_function_of_seed_and_index() {
    let a = procedural_object(5, 17).unwrap();
    let b = procedural_object(5, 17).unwrap();
    assert_eq!(a.name, "proc_5_017");
    assert_eq!(a.mass_kg, b.mass_kg);
    assert_eq!(a.com_in_object_m, b.com_in_object_m);
    assert_eq!(a.size_m(), b.size_m());
    assert_eq!(a.source, "procedural:5:17");
}

#[test]
fn written_urdf_loads_back_as_the_same_object() {
    use regrasp_sim::objects::ObjectSpec;
    let dir = tempfile::tempdir().unwrap();
    for index in 0..8 {
        let generated = procedural_urdf(2, index);
        let path = dir.path().join(format!("{}.urdf", generated.name));
        std::fs::write(&path, &generated.urdf).unwrap();
        let loaded = ObjectSpec::from_urdf_file(&path).unwrap();
        let spec = procedural_object(2, index).unwrap();
        assert_eq!(loaded.name, spec.name);
        assert_eq!(loaded.friction, spec.friction, "{}", spec.name);
        assert_eq!(loaded.mass_kg, spec.mass_kg);
        assert_eq!(loaded.com_in_object_m, spec.com_in_object_m);
        assert_eq!(loaded.size_m(), spec.size_m());
    }
}
