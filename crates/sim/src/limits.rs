//! Bounds on what a description (an object's or the gripper's URDF, a mesh) may give: far beyond
//! any real gripper or graspable object, and inside the physics' f32. Values outside are one
//! error line, never a panic or a NaN shape.

/// The largest length a description may give (metres: an origin's coordinate, a primitive's
/// size, a mesh vertex, a joint limit): far beyond any gripper or graspable object, and well
/// inside the physics' f32 (larger values, `1e39` say, became infinite or NaN shapes).
pub const MAX_LENGTH_M: f64 = 100.0;

/// The smallest size of a primitive (metres); smaller ones are zero in the physics' f32.
pub const MIN_LENGTH_M: f64 = 1e-6;

/// The largest mass of one link (kilograms).
pub const MAX_MASS_KG: f64 = 1e4;

/// The largest friction coefficient (an object's, the gel's).
pub const MAX_FRICTION: f64 = 100.0;
