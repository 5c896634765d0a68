//! `table2.json`: the report as JSON, with the run's configuration (what `--merge` and
//! `--resume` read back, `part`).

use serde_json::{json, Map, Value};

use crate::report::{paper_success_percent, Report};
use crate::wilson_95;

/// `table2.json`'s value.
pub fn table2(report: &Report) -> Value {
    let run = &report.run;
    let objects: Vec<Value> = run
        .objects
        .iter()
        .zip(&run.object_noise_scales)
        .map(|(o, object_noise_scale)| {
            let per: Map<String, Value> = run
                .policies
                .iter()
                .map(|p| {
                    let c = report.cell(o, *p);
                    let (lo, hi) = wilson_95(c.successes, c.n);
                    (
                        p.name().to_string(),
                        json!({
                            "n": c.n, "successes": c.successes, "success_rate": c.rate(),
                            "wilson95": [lo, hi], "mean_label": c.mean_label(),
                            "moved": c.moved,
                            "paper_success_rate": paper_success_percent(o, *p).map(|v| v / 100.0),
                        }),
                    )
                })
                .collect();
            json!({"object": o, "noise_scale": object_noise_scale, "policies": per})
        })
        .collect();
    let mean: Map<String, Value> = run
        .policies
        .iter()
        .map(|p| {
            let (rate, label) = report.mean_row(*p);
            (
                p.name().to_string(),
                json!({"success_rate": rate, "mean_label": label}),
            )
        })
        .collect();
    let bins: Vec<Value> = report
        .similarity_bins()
        .into_iter()
        .map(|b| {
            json!({"motion_mm": b.motion_mm, "n": b.n, "ncc_simulated": b.simulated,
                   "ncc_unshifted": b.unshifted})
        })
        .collect();
    json!({
        "run": run,
        "parts": report.parts,
        "model": run.model,
        "seed": run.seed,
        "grasps_per_object": run.grasps_per_object,
        "candidates": run.candidates.name(),
        "noise_scale": run.noise_scale,
        "border_noise_mm": run.border_noise_mm,
        "border_inside_mm": run.border_inside_mm,
        "success_rule": "label > 0.5",
        "policies": run.policies.iter().map(|p| p.name()).collect::<Vec<_>>(),
        "objects": objects,
        "mean": mean,
        "mean_per_object_improvement": report
            .per_object_improvements()
            .into_iter()
            .map(|(p, r)| (p.name().to_string(), json!(r)))
            .collect::<Map<String, Value>>(),
        "similarity_by_motion": bins,
        "direction": report.direction_rows(),
        "none_failures_by_contact": report.failure_diagnostics(),
        "grasps_evaluated": report.trials.len(),
        "grasps_expected": report.expected_grasps(),
        "complete": report.incomplete().is_none(),
        "failures": report.failures,
        "pairing_identical": report.trials.iter().all(|t| t.pairing_ok),
        "wall_s": report.wall_s,
        "grasps_per_s": report.grasps_per_s(),
    })
}
