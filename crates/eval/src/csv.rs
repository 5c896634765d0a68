//! `table2.csv` (a row per object and policy, then the means) and `grasps.csv` (a row per
//! grasp and policy).

use crate::report::{paper_success_percent, relative, Report};
use crate::{is_success, wilson_95, EvalPolicy};

/// `table2.csv`.
pub fn table2(report: &Report) -> String {
    let run = &report.run;
    let mut s = String::from(
        "object,policy,n,successes,success_rate,wilson_lo,wilson_hi,mean_label,relative_to_none,paper_success_rate\n",
    );
    for o in &run.objects {
        for &p in &run.policies {
            let c = report.cell(o, p);
            let (lo, hi) = wilson_95(c.successes, c.n);
            let rel = if report.has_none() && p != EvalPolicy::NONE {
                relative(c.rate(), report.cell(o, EvalPolicy::NONE).rate())
                    .map(|r| format!("{r:.4}"))
                    .unwrap_or_default()
            } else {
                String::new()
            };
            let paper = paper_success_percent(o, p)
                .map(|v| format!("{:.2}", v / 100.0))
                .unwrap_or_default();
            s.push_str(&format!(
                "{o},{p},{},{},{:.4},{lo:.4},{hi:.4},{:.4},{rel},{paper}\n",
                c.n,
                c.successes,
                c.rate(),
                c.mean_label()
            ));
        }
    }
    for p in &run.policies {
        let (rate, label) = report.mean_row(*p);
        s.push_str(&format!("mean,{p},,,{rate:.4},,,{label:.4},,\n"));
    }
    s
}

/// `grasps.csv`.
pub fn grasps(report: &Report) -> String {
    let mut s = String::from(
        "object,index,policy,dy_m,dz_m,label,success,predicted_quality,end_visible,offset_from_com_m\n",
    );
    for g in &report.trials {
        for t in &g.trials {
            s.push_str(&format!(
                "{},{},{},{:.4},{:.4},{:.4},{},{},{},{}\n",
                g.object,
                g.index,
                t.policy,
                t.motion.dy_m,
                t.motion.dz_m,
                t.label,
                u8::from(is_success(t.label)),
                t.predicted_quality
                    .map(|q| format!("{q:.4}"))
                    .unwrap_or_default(),
                u8::from(g.end_visible),
                g.offset_from_com_m
                    .map(|m| format!("{m:.4}"))
                    .unwrap_or_default()
            ));
        }
    }
    s
}
