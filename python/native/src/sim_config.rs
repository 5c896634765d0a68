//! The configuration of `regrasp._native.Cell`: the Python `config` dict as [`CellOptions`], the
//! cell it gives ([`CellOptions::cell_config`]) and the objects it can drop
//! ([`resolve_object`], [`object_names`]).
//!
//! The options and their checks are those of the CLI's option groups `--noise*` and the contact
//! physics (`crates/cli/src/args/{noise,physics}.rs`), so that `Cell(config)` is the cell of
//! `regrasp collect` with the same options; every option left out keeps the documented default
//! (`CellConfig::builtin()`, the cell `collect` uses).

use std::collections::BTreeMap;
use std::path::Path;

use regrasp_sim::cell::CellConfig;
use regrasp_sim::gripper::GripperSpec;
use regrasp_sim::objects::{ObjectLibrary, ObjectSpec};
use regrasp_sim::pad_contact::PadContactModel;
use regrasp_sim::procedural::{procedural_name, procedural_object, PROCEDURAL_PREFIX};
use regrasp_sim::record::ObjectSet;

/// The keys a `config` dict may hold (anything else is refused, so that a typo is not ignored).
pub const CONFIG_KEYS: [&str; 10] = [
    "gel_friction",
    "solver_iterations",
    "friction_model",
    "pad_contact",
    "gel_skin",
    "noise",
    "border_noise_mm",
    "noise_scale",
    "object_noise_scale",
    "fixed_offset_m",
];

/// The options of a `config` dict, each `None` when left out.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CellOptions {
    /// The gel's friction coefficient (`--gel-friction`).
    pub gel_friction: Option<f64>,
    /// Solver iterations per step (`--solver-iterations`).
    pub solver_iterations: Option<usize>,
    /// `"twist"` or `"coulomb"` (`--friction-model`).
    pub friction_model: Option<String>,
    /// `"soft"` or `"rigid"` (`--pad-contact`).
    pub pad_contact: Option<String>,
    /// `"fabric"` or `"none"` (`--gel-skin`).
    pub gel_skin: Option<String>,
    /// `"border"` or `"uniform"` (`--noise`).
    pub noise: Option<String>,
    /// The border noise's spread, mm (`--border-noise-mm`).
    pub border_noise_mm: Option<f64>,
    /// The uniform noise's amplitude in half lengths (`--noise-scale`).
    pub noise_scale: Option<f64>,
    /// Per-object uniform-noise scales (`--object-noise-scale NAME=F`).
    pub object_noise_scale: BTreeMap<String, f64>,
    /// A fixed lateral offset of every grasp from its proposal, metres, instead of the noise
    /// (`NoiseConfig::fixed_offset_m`: no CLI option; for studies at a known offset).
    pub fixed_offset_m: Option<f64>,
}

/// A value that must be a finite number ≥ 0.
fn non_negative(name: &str, value: f64) -> Result<f64, String> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(format!(
            "config {name:?} must be a finite number >= 0, got {value}"
        ))
    }
}

impl CellOptions {
    /// The cell these options give with `gripper_urdf` (its sensor config
    /// `<stem>.sensor.json` beside it) or the built-in gripper.
    ///
    /// # Errors
    /// A one-line message naming the option (or the gripper file) at fault.
    pub fn cell_config(&self, gripper_urdf: Option<&Path>) -> Result<CellConfig, String> {
        let mut cfg = match gripper_urdf {
            None => CellConfig::builtin().map_err(|e| format!("built-in gripper: {e}"))?,
            Some(urdf) => {
                let sensor = regrasp_sim::gripper::sensor_config_for(urdf);
                let gripper = GripperSpec::from_files(urdf, &sensor)
                    .map_err(|e| format!("gripper {}: {e}", urdf.display()))?;
                CellConfig::with_gripper(gripper)
            }
        };
        if let Some(mu) = self.gel_friction {
            std::sync::Arc::make_mut(&mut cfg.gripper)
                .sensor
                .gel_friction = non_negative("gel_friction", mu)?;
        }
        if let Some(n) = self.solver_iterations {
            if n == 0 {
                return Err("config \"solver_iterations\" must be at least 1, got 0".into());
            }
            cfg.solver_iterations = n;
        }
        match self.friction_model.as_deref() {
            None => {}
            Some("twist") => cfg.coulomb_friction = false,
            Some("coulomb") => cfg.coulomb_friction = true,
            Some(other) => {
                return Err(format!(
                    "config \"friction_model\" must be \"twist\" or \"coulomb\", got {other:?}"
                ))
            }
        }
        match self.pad_contact.as_deref() {
            None => {}
            Some("soft") => cfg.pad_contact = PadContactModel::Soft,
            Some("rigid") => cfg.pad_contact = PadContactModel::Rigid,
            Some(other) => {
                return Err(format!(
                    "config \"pad_contact\" must be \"soft\" or \"rigid\", got {other:?}"
                ))
            }
        }
        match self.gel_skin.as_deref() {
            None => {}
            Some("fabric") => cfg.gel.set_skin(true),
            Some("none") => cfg.gel.set_skin(false),
            Some(other) => {
                return Err(format!(
                    "config \"gel_skin\" must be \"fabric\" or \"none\", got {other:?}"
                ))
            }
        }
        self.apply_noise(&mut cfg)?;
        Ok(cfg)
    }

    /// The noise options, resolved as the CLI's `NoiseArgs` does: `noise` if given, else the
    /// uniform noise when a uniform-noise option is given, else the border noise.
    fn apply_noise(&self, cfg: &mut CellConfig) -> Result<(), String> {
        let uniform_given = self.noise_scale.is_some() || !self.object_noise_scale.is_empty();
        let border = match self.noise.as_deref() {
            None => !uniform_given,
            Some("border") if uniform_given => {
                return Err(
                    "config \"noise_scale\" and \"object_noise_scale\" set the uniform noise; \
                     drop them or drop \"noise\": \"border\""
                        .into(),
                )
            }
            Some("border") => true,
            Some("uniform") if self.border_noise_mm.is_some() => {
                return Err(
                    "config \"border_noise_mm\" sets the border noise; drop it or use \
                            \"noise\": \"border\""
                        .into(),
                )
            }
            Some("uniform") => false,
            Some(other) => {
                return Err(format!(
                    "config \"noise\" must be \"border\" or \"uniform\", got {other:?}"
                ))
            }
        };
        if let Some(scale) = self.noise_scale {
            cfg.noise.fraction_of_half_extent = non_negative("noise_scale", scale)?;
        }
        cfg.noise.border_spread_m = if border {
            let default_mm = regrasp_sim::grasp::DEFAULT_BORDER_SPREAD_M * 1e3;
            let mm = non_negative(
                "border_noise_mm",
                self.border_noise_mm.unwrap_or(default_mm),
            )?;
            Some(mm * 1e-3)
        } else {
            None
        };
        for (name, &scale) in &self.object_noise_scale {
            non_negative(&format!("object_noise_scale[{name:?}]"), scale)?;
        }
        if let Some(offset_m) = self.fixed_offset_m {
            if !(offset_m.is_finite() && offset_m.abs() <= 0.2) {
                return Err(format!(
                    "config \"fixed_offset_m\" must be a finite number in [-0.2, 0.2] m, got \
                     {offset_m}"
                ));
            }
            cfg.noise.fixed_offset_m = Some(offset_m);
        }
        Ok(())
    }
}

/// The object called `name`: one of the library's, or a generated one by its name
/// `proc_<seed>_<index>` (`regrasp objects --procedural N` lists them), with its uniform-noise
/// scale replaced by `noise_scales[name]` when given.
///
/// # Errors
/// A one-line message for an unknown name (listing the library's names).
pub fn resolve_object(
    library: &ObjectLibrary,
    name: &str,
    noise_scales: &BTreeMap<String, f64>,
) -> Result<ObjectSpec, String> {
    let mut spec = match library.get(name) {
        Ok(spec) => spec.clone(),
        Err(_) => match parse_procedural(name) {
            Some((seed, index)) => procedural_object(seed, index).map_err(|e| e.to_string())?,
            None => {
                let known: Vec<&str> = library.objects().iter().map(|o| o.name.as_str()).collect();
                return Err(format!(
                    "unknown object {name:?} (known: {}, or a generated proc_<seed>_<index>)",
                    known.join(", ")
                ));
            }
        },
    };
    if let Some(&scale) = noise_scales.get(name) {
        spec.lateral_noise_scale = scale;
    }
    Ok(spec)
}

/// `(seed, index)` of a generated object's name, if `name` is exactly one
/// (`procedural_name(seed, index)`).
fn parse_procedural(name: &str) -> Option<(u64, u32)> {
    let rest = name.strip_prefix(PROCEDURAL_PREFIX)?.strip_prefix('_')?;
    let (seed, index) = rest.split_once('_')?;
    let (seed, index) = (seed.parse().ok()?, index.parse().ok()?);
    (procedural_name(seed, index) == name).then_some((seed, index))
}

/// The library's object names of `set` (`"train"`, `"test"` or `"all"`), in library order.
///
/// # Errors
/// A one-line message for another set name.
pub fn object_names(library: &ObjectLibrary, set: &str) -> Result<Vec<String>, String> {
    let wanted = match set {
        "all" => None,
        "train" => Some(ObjectSet::Train),
        "test" => Some(ObjectSet::Test),
        other => {
            return Err(format!(
                "unknown object set {other:?} (expected \"train\", \"test\" or \"all\")"
            ))
        }
    };
    Ok(library
        .objects()
        .iter()
        .filter(|o| wanted.is_none_or(|s| o.set == s))
        .map(|o| o.name.clone())
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_options_is_the_collect_cell() {
        let cfg = CellOptions::default().cell_config(None).unwrap();
        let builtin = CellConfig::builtin().unwrap();
        assert_eq!(cfg.noise, builtin.noise);
        assert_eq!(cfg.solver_iterations, builtin.solver_iterations);
        assert_eq!(cfg.pad_contact, builtin.pad_contact);
        assert_eq!(cfg.coulomb_friction, builtin.coulomb_friction);
    }

    #[test]
    fn options_set_the_cell_as_the_cli_does() {
        let options = CellOptions {
            gel_friction: Some(0.5),
            solver_iterations: Some(4),
            friction_model: Some("coulomb".into()),
            pad_contact: Some("rigid".into()),
            noise_scale: Some(1.0),
            ..CellOptions::default()
        };
        let cfg = options.cell_config(None).unwrap();
        assert_eq!(cfg.gripper.sensor.gel_friction, 0.5);
        assert_eq!(cfg.solver_iterations, 4);
        assert!(cfg.coulomb_friction);
        assert_eq!(cfg.pad_contact, PadContactModel::Rigid);
        assert_eq!(
            cfg.noise.border_spread_m, None,
            "a scale selects the uniform noise"
        );
        assert_eq!(cfg.noise.fraction_of_half_extent, 1.0);
        let border = CellOptions {
            border_noise_mm: Some(30.0),
            ..CellOptions::default()
        };
        let spread = border.cell_config(None).unwrap().noise.border_spread_m;
        assert!((spread.unwrap() - 0.03).abs() < 1e-12);
    }

    #[test]
    fn bad_options_are_one_line_errors() {
        let bad = [
            CellOptions {
                gel_friction: Some(f64::NAN),
                ..CellOptions::default()
            },
            CellOptions {
                solver_iterations: Some(0),
                ..CellOptions::default()
            },
            CellOptions {
                friction_model: Some("viscous".into()),
                ..CellOptions::default()
            },
            CellOptions {
                noise: Some("border".into()),
                noise_scale: Some(1.0),
                ..CellOptions::default()
            },
            CellOptions {
                noise: Some("uniform".into()),
                border_noise_mm: Some(10.0),
                ..CellOptions::default()
            },
            CellOptions {
                fixed_offset_m: Some(1.0),
                ..CellOptions::default()
            },
        ];
        for options in bad {
            let err = options.cell_config(None).unwrap_err();
            assert!(!err.contains('\n') && err.starts_with("config"), "{err}");
        }
        let missing = Path::new("/nonexistent/gripper.urdf");
        let err = CellOptions::default()
            .cell_config(Some(missing))
            .unwrap_err();
        assert!(err.contains("/nonexistent/gripper.urdf"), "{err}");
    }

    #[test]
    fn objects_resolve_by_name_set_and_generated_name() {
        let library = ObjectLibrary::builtin().unwrap();
        let scales = BTreeMap::from([("metal_bar".to_string(), 0.25)]);
        assert_eq!(
            resolve_object(&library, "metal_bar", &scales)
                .unwrap()
                .lateral_noise_scale,
            0.25
        );
        let generated = procedural_name(7, 3);
        assert_eq!(
            resolve_object(&library, &generated, &scales).unwrap().name,
            generated
        );
        for bad in ["mugg", "proc_7_3", "proc_x_003", ""] {
            let err = resolve_object(&library, bad, &scales).unwrap_err();
            assert!(err.starts_with("unknown object"), "{err}");
        }
        let train = object_names(&library, "train").unwrap();
        let test = object_names(&library, "test").unwrap();
        assert_eq!(train.len() + test.len(), library.objects().len());
        assert!(object_names(&library, "known").is_err());
    }
}
