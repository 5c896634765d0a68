//! The aggregated results of a run as data: per (object, policy) counts, means, relative
//! improvements, the direction table, the similarity bins and the failure diagnostics. The
//! renderers ([`crate::markdown`], [`crate::csv`], [`crate::json`]) turn it into text.

use std::collections::BTreeMap;

use regrasp_sim::collect::Shard;

use crate::failures::{FailureDiagnostics, FailureSample};
use crate::trial::GraspTrial;
use crate::{is_success, EvalPolicy, RunConfig};

/// The paper's Table II (percent): none, tactile; and the centroid baseline where reported.
const PAPER_TABLE2: [(&str, f64, Option<f64>, f64); 8] = [
    ("black_pepper", 61.0, None, 85.0),
    ("heavy_playdoh", 38.0, None, 61.0),
    ("logitech_mouse", 64.0, None, 78.0),
    ("metal_bar", 75.0, None, 93.0),
    ("satin_care", 46.0, None, 63.0),
    ("soy_milk", 61.0, None, 83.0),
    ("tomato_can", 36.0, Some(53.0), 72.0),
    ("zzzquil_bottle", 17.0, None, 49.0),
];

/// The paper's success rate of `policy` on `object`, percent, where the paper reports it.
pub fn paper_success_percent(object: &str, policy: EvalPolicy) -> Option<f64> {
    let &(_, none, centroid, tactile) = PAPER_TABLE2.iter().find(|(name, ..)| *name == object)?;
    match policy {
        EvalPolicy::NONE => Some(none),
        EvalPolicy::CENTROID => centroid,
        EvalPolicy::TACTILE => Some(tactile),
        _ => None,
    }
}

/// Similarity bins: |motion| rounded to the nearest 6 mm (the paper's step).
const BIN_MM: f64 = 6.0;

/// Counts of one (object, policy) cell.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Cell {
    /// Grasps.
    pub n: usize,
    /// Of them, successes (label > 0.5).
    pub successes: usize,
    /// Sum of their labels.
    pub label_sum: f64,
    /// Of them, grasps where the policy moved the hand.
    pub moved: usize,
}

impl Cell {
    /// Success rate (0 for no grasp).
    pub fn rate(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            self.successes as f64 / self.n as f64
        }
    }

    /// Mean label (0 for no grasp).
    pub fn mean_label(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            self.label_sum / self.n as f64
        }
    }
}

/// One row of the direction table: (grasps, successes) per kind of motion.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct DirectionRow {
    /// The policy.
    pub policy: EvalPolicy,
    /// Whether an initial imprint showed an end of the object.
    pub end_visible: bool,
    /// Grasps in this row.
    pub grasps: usize,
    /// Moved toward the true centre of mass: (grasps, successes).
    pub toward: (usize, usize),
    /// Moved away from it.
    pub away: (usize, usize),
    /// Kept the grasp (no lateral motion).
    pub kept: (usize, usize),
    /// `none`'s successes on the same grasps.
    pub none_successes: usize,
}

/// One similarity bin: motions of about `motion_mm`, their count and mean NCCs.
#[derive(Clone, Copy, Debug)]
pub struct SimilarityBin {
    /// The bin's motion length, mm.
    pub motion_mm: f64,
    /// Executed regrasps in the bin.
    pub n: usize,
    /// Mean NCC of the simulated imprint with the recorded one.
    pub simulated: f64,
    /// Mean NCC of the unshifted initial imprint with the recorded one.
    pub unshifted: f64,
}

/// The aggregated results of a run (or of a part, or of merged parts).
#[derive(Clone, Debug)]
pub struct Report {
    /// What the run was asked to do.
    pub run: RunConfig,
    /// The parts this report covers: `[None]` for a whole run, `[Some(k/N)]` for one part, the
    /// merged parts' shards after `--merge`.
    pub parts: Vec<Option<Shard>>,
    /// Every evaluated grasp, sorted by (object, index).
    pub trials: Vec<GraspTrial>,
    /// The grasps that failed, one message each.
    pub failures: Vec<String>,
    /// Wall time, seconds (summed over the parts after a merge).
    pub wall_s: f64,
    cells: BTreeMap<(String, EvalPolicy), Cell>,
}

impl Report {
    /// Aggregates `trials` of `run`.
    pub fn new(
        run: RunConfig,
        parts: Vec<Option<Shard>>,
        trials: &[GraspTrial],
        failures: &[String],
        wall_s: f64,
    ) -> Self {
        let mut cells: BTreeMap<(String, EvalPolicy), Cell> = BTreeMap::new();
        for g in trials {
            for t in &g.trials {
                let c = cells.entry((g.object.clone(), t.policy)).or_default();
                c.n += 1;
                c.successes += usize::from(is_success(t.label));
                c.label_sum += t.label;
                c.moved += usize::from(!t.motion.is_zero());
            }
        }
        let mut sorted = trials.to_vec();
        sorted.sort_by(|a, b| a.object.cmp(&b.object).then(a.index.cmp(&b.index)));
        Self {
            run,
            parts,
            cells,
            trials: sorted,
            failures: failures.to_vec(),
            wall_s,
        }
    }

    /// Grasps the report's parts ask for: every object's indices of each part (the whole run for
    /// `None`).
    pub fn expected_grasps(&self) -> usize {
        let per_object: usize = self
            .parts
            .iter()
            .map(|part| match part {
                Some(shard) => shard.indices(self.run.grasps_per_object).len(),
                None => self.run.grasps_per_object as usize,
            })
            .sum();
        self.run.objects.len() * per_object
    }

    /// `(grasps evaluated, grasps asked for)` when the report does not hold every grasp its parts
    /// ask for (a run stopped early, failed grasps, a merge of some of the parts); None when it
    /// is complete.
    pub fn incomplete(&self) -> Option<(usize, usize)> {
        let expected = self.expected_grasps();
        (self.trials.len() < expected).then_some((self.trials.len(), expected))
    }

    /// The counts of `policy` on `object` (empty if it never ran there).
    pub fn cell(&self, object: &str, policy: EvalPolicy) -> Cell {
        self.cells
            .get(&(object.to_string(), policy))
            .copied()
            .unwrap_or_default()
    }

    /// Whether `none` is among the run's policies (the reference of the relative improvements).
    pub fn has_none(&self) -> bool {
        self.run.policies.contains(&EvalPolicy::NONE)
    }

    /// The run's policies other than `none`.
    pub fn moving_policies(&self) -> impl Iterator<Item = EvalPolicy> + '_ {
        self.run
            .policies
            .iter()
            .copied()
            .filter(|p| *p != EvalPolicy::NONE)
    }

    /// Mean over objects of the success rate and the mean label.
    pub fn mean_row(&self, policy: EvalPolicy) -> (f64, f64) {
        let rows: Vec<Cell> = self
            .run
            .objects
            .iter()
            .map(|o| self.cell(o, policy))
            .filter(|c| c.n > 0)
            .collect();
        let n = rows.len().max(1) as f64;
        (
            rows.iter().map(Cell::rate).sum::<f64>() / n,
            rows.iter().map(Cell::mean_label).sum::<f64>() / n,
        )
    }

    /// Per policy other than `none`: the mean over objects of `(rate − none) / none` (objects
    /// where `none` never succeeded are left out); empty without `none`.
    pub fn per_object_improvements(&self) -> Vec<(EvalPolicy, f64)> {
        if !self.has_none() {
            return Vec::new();
        }
        self.moving_policies()
            .filter_map(|p| {
                let rel: Vec<f64> = self
                    .run
                    .objects
                    .iter()
                    .filter_map(|o| {
                        relative(
                            self.cell(o, p).rate(),
                            self.cell(o, EvalPolicy::NONE).rate(),
                        )
                    })
                    .collect();
                (!rel.is_empty()).then(|| (p, rel.iter().sum::<f64>() / rel.len() as f64))
            })
            .collect()
    }

    /// The executed regrasps' similarity samples, binned by motion length.
    pub fn similarity_bins(&self) -> Vec<SimilarityBin> {
        let mut bins: BTreeMap<i64, (usize, f64, f64)> = BTreeMap::new();
        for s in self.trials.iter().flat_map(|t| &t.similarity) {
            let e = bins
                .entry((s.motion_mm / BIN_MM).round() as i64)
                .or_default();
            e.0 += 1;
            e.1 += s.simulated;
            e.2 += s.unshifted;
        }
        bins.into_iter()
            .map(|(k, (n, sim, raw))| SimilarityBin {
                motion_mm: k as f64 * BIN_MM,
                n,
                simulated: sim / n as f64,
                unshifted: raw / n as f64,
            })
            .collect()
    }

    /// Per moving policy, split by whether an end of the object was in view: how often it
    /// moved toward the true centre of mass, away from it, or kept the grasp, and how those
    /// grasps ended (with `none`'s outcome on the same initial grasps for reference).
    pub fn direction_rows(&self) -> Vec<DirectionRow> {
        let mut rows = Vec::new();
        for policy in self.moving_policies() {
            for end_visible in [true, false] {
                let mut row = DirectionRow {
                    policy,
                    end_visible,
                    grasps: 0,
                    toward: (0, 0),
                    away: (0, 0),
                    kept: (0, 0),
                    none_successes: 0,
                };
                for g in self.trials.iter().filter(|g| g.end_visible == end_visible) {
                    let (Some(offset_m), Some(t)) = (g.offset_from_com_m, g.of(policy)) else {
                        continue;
                    };
                    let none = g.of(EvalPolicy::NONE);
                    let slot = if t.motion.dy_m.abs() < 1e-9 {
                        &mut row.kept
                    } else if t.motion.dy_m * -offset_m > 0.0 {
                        &mut row.toward
                    } else {
                        &mut row.away
                    };
                    slot.0 += 1;
                    slot.1 += usize::from(is_success(t.label));
                    row.grasps += 1;
                    row.none_successes += none.map_or(0, |n| usize::from(is_success(n.label)));
                }
                if row.grasps > 0 {
                    rows.push(row);
                }
            }
        }
        rows
    }

    /// `none`'s failures by what the initial imprints show, and their repairs.
    pub fn failure_diagnostics(&self) -> Option<FailureDiagnostics> {
        let held = |g: &GraspTrial, p: EvalPolicy| g.of(p).map(|t| is_success(t.label));
        let samples: Vec<FailureSample> = self
            .trials
            .iter()
            .filter_map(|g| {
                Some(FailureSample {
                    contact: g.imprint_contact,
                    none_failed: !held(g, EvalPolicy::NONE)?,
                    hindsight_held: held(g, EvalPolicy::Hindsight),
                    tactile_held: held(g, EvalPolicy::TACTILE),
                })
            })
            .collect();
        FailureDiagnostics::of(&samples)
    }

    /// Grasps per second of wall time.
    pub fn grasps_per_s(&self) -> f64 {
        self.trials.len() as f64 / self.wall_s.max(1e-9)
    }
}

/// `(rate − base) / base`, None when `base` is 0.
pub fn relative(rate: f64, base: f64) -> Option<f64> {
    (base > 0.0).then(|| (rate - base) / base)
}
