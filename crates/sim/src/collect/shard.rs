//! A part of a run (`--shard K/N`): a contiguous range of every object's grasp indices.

use crate::SimError;

/// Part `index` of a run split into `count` disjoint parts (`--shard index/count`): grasp indices
/// `⌊index·G/count⌋ .. ⌊(index+1)·G/count⌋` of every object, `G` the grasps per object. Every
/// grasp being a function of `(seed, object, index)` alone, the parts can run anywhere (e.g. as
/// Ray tasks) and together hold exactly the grasps of the whole run.
///
/// ```
/// use regrasp_sim::collect::Shard;
/// let parts: Vec<Shard> = (0..3).map(|k| Shard::new(k, 3).unwrap()).collect();
/// assert_eq!(parts[0].indices(10), 0..3);
/// assert_eq!(parts[1].indices(10), 3..6);
/// assert_eq!(parts[2].indices(10), 6..10);
/// assert_eq!("2/3".parse::<Shard>().unwrap(), parts[2]);
/// assert!("3/3".parse::<Shard>().is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// Which part, `0..count`.
    pub index: u32,
    /// Number of parts (≥ 1).
    pub count: u32,
}

impl Shard {
    /// A validated shard.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] unless `count ≥ 1` and `index < count`.
    pub fn new(index: u32, count: u32) -> Result<Self, SimError> {
        if count == 0 || index >= count {
            return Err(SimError::InvalidParameter {
                name: "shard".into(),
                reason: format!("{index}/{count}: need K/N with N >= 1 and 0 <= K < N"),
            });
        }
        Ok(Self { index, count })
    }

    /// The grasp indices of each object in this part, for `grasps_per_object` grasps per object.
    pub fn indices(&self, grasps_per_object: u32) -> std::ops::Range<u32> {
        let bound =
            |k: u32| (u64::from(k) * u64::from(grasps_per_object) / u64::from(self.count)) as u32;
        bound(self.index)..bound(self.index + 1)
    }

    /// [`Shard::indices`], or an error when this part holds no grasp (more parts than grasps).
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for an empty part.
    pub fn nonempty_indices(
        &self,
        grasps_per_object: u32,
    ) -> Result<std::ops::Range<u32>, SimError> {
        let indices = self.indices(grasps_per_object);
        if indices.is_empty() {
            return Err(SimError::InvalidParameter {
                name: "shard".into(),
                reason: format!(
                    "{self} of {grasps_per_object} grasps per object holds no grasp (use fewer parts)"
                ),
            });
        }
        Ok(indices)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl std::str::FromStr for Shard {
    type Err = SimError;
    /// Parses `K/N`.
    fn from_str(s: &str) -> Result<Self, SimError> {
        let bad = || SimError::InvalidParameter {
            name: "shard".into(),
            reason: format!("{s:?}: expected K/N, e.g. 0/4"),
        };
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let k: u32 = k.trim().parse().map_err(|_| bad())?;
        let n: u32 = n.trim().parse().map_err(|_| bad())?;
        Self::new(k, n)
    }
}
