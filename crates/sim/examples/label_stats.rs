//! Label statistics of the simulated cell: balance per object, success against the lateral offset
//! from the centre of mass, load-cell detector against ground truth, speed.
//!
//! ```text
//! cargo run --release -p regrasp-sim --example label_stats -- [--per-object N] [--seed S]
//!     [--set train|test|all] [--objects a,b,..] [--threads T] [--noise F] [--dt S]
//!     [--reversal S] [--gel-friction F] [--coulomb 0|1] [--iters N] [--threshold N]
//!     [--lift-mm MM] [--verbose]
//! ```

use std::time::Instant;

use rayon::prelude::*;
use regrasp_sim::cell::CellConfig;
use regrasp_sim::episode::{gap_field_for, run_episode_with_outcome, Outcome};
use regrasp_sim::objects::ObjectLibrary;
use regrasp_sim::record::ObjectSet;

/// (outcome, lateral offset from the COM, CPU seconds), or the error.
type EpisodeResult = Result<(Outcome, Option<f64>, f64), String>;

struct Args {
    per_object: u32,
    seed: u64,
    set: String,
    objects: Option<Vec<String>>,
    threads: usize,
    noise: Option<f64>,
    dt: Option<f64>,
    reversal: Option<f64>,
    gel_friction: Option<f64>,
    coulomb: Option<bool>,
    iters: Option<usize>,
    threshold: Option<f64>,
    lift_mm: Option<f64>,
    verbose: bool,
}

fn parse() -> Args {
    let mut a = Args {
        per_object: 20,
        seed: 1,
        set: "train".into(),
        objects: None,
        threads: 2,
        noise: None,
        dt: None,
        reversal: None,
        gel_friction: None,
        coulomb: None,
        iters: None,
        threshold: None,
        lift_mm: None,
        verbose: false,
    };
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let mut i = 0;
    while i < argv.len() {
        let v = argv.get(i + 1).cloned().unwrap_or_default();
        match argv[i].as_str() {
            "--per-object" => a.per_object = v.parse().expect("--per-object N"),
            "--seed" => a.seed = v.parse().expect("--seed S"),
            "--set" => a.set = v,
            "--objects" => a.objects = Some(v.split(',').map(String::from).collect()),
            "--threads" => a.threads = v.parse().expect("--threads T"),
            "--noise" => a.noise = Some(v.parse().expect("--noise F")),
            "--dt" => a.dt = Some(v.parse().expect("--dt S")),
            "--reversal" => a.reversal = Some(v.parse().expect("--reversal S")),
            "--coulomb" => a.coulomb = Some(v == "1"),
            "--iters" => a.iters = Some(v.parse().expect("--iters N")),
            "--threshold" => a.threshold = Some(v.parse().expect("--threshold N")),
            "--gel-friction" => a.gel_friction = Some(v.parse().expect("--gel-friction F")),
            "--lift-mm" => a.lift_mm = Some(v.parse().expect("--lift-mm MM")),
            "--verbose" => {
                a.verbose = true;
                i += 1;
                continue;
            }
            other => panic!("unknown argument {other}"),
        }
        i += 2;
    }
    a
}

fn main() {
    let args = parse();
    let mut cfg = CellConfig::builtin().expect("built-in cell");
    if let Some(f) = args.noise {
        cfg.noise.fraction_of_half_extent = f;
    }
    if let Some(dt) = args.dt {
        cfg.dt_s = dt;
    }
    if let Some(mu) = args.gel_friction {
        let mut g = (*cfg.gripper).clone();
        g.sensor.gel_friction = mu;
        cfg.gripper = std::sync::Arc::new(g);
    }
    if let Some(c) = args.coulomb {
        cfg.coulomb_friction = c;
    }
    if let Some(n) = args.iters {
        cfg.solver_iterations = n;
    }
    if let Some(th) = args.threshold {
        cfg.detector.threshold_n = th;
    }
    if let Some(r) = args.reversal {
        cfg.shake.reversal_s = r;
    }
    if let Some(mm) = args.lift_mm {
        cfg.lift_height_m = mm / 1000.0;
    }
    let lib = ObjectLibrary::builtin().expect("built-in library");
    let objects: Vec<_> = lib
        .objects()
        .iter()
        .filter(|o| match &args.objects {
            Some(names) => names.contains(&o.name),
            None => match args.set.as_str() {
                "train" => o.set == ObjectSet::Train,
                "test" => o.set == ObjectSet::Test,
                _ => true,
            },
        })
        .collect();
    let jobs: Vec<(usize, u32)> = (0..objects.len())
        .flat_map(|o| (0..args.per_object).map(move |i| (o, i)))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads)
        .build()
        .expect("thread pool");
    let start = Instant::now();
    let results: Vec<(usize, u32, EpisodeResult)> = pool.install(|| {
        jobs.par_iter()
            .map(|&(o, i)| {
                let t = Instant::now();
                let r = run_episode_with_outcome(&cfg, objects[o], args.seed, i)
                    .map(|(_, out, off)| (out, off, t.elapsed().as_secs_f64()))
                    .map_err(|e| e.to_string());
                (o, i, r)
            })
            .collect()
    });
    let wall_s = start.elapsed().as_secs_f64();

    let mut cpu_s = 0.0;
    let mut n_ok = 0usize;
    let mut n_success = 0usize;
    let mut agree = 0usize;
    // Disagreements: labelled held but the physics says it dropped, and the reverse.
    let (mut false_held, mut false_drop) = (0usize, 0usize);
    let mut ti_err_ms = Vec::new();
    let mut offsets: Vec<(f64, bool)> = Vec::new();
    println!("object                 n   success  fail  label0  mean_label  errors");
    for (oi, o) in objects.iter().enumerate() {
        let mine: Vec<_> = results.iter().filter(|r| r.0 == oi).collect();
        let (mut s, mut f, mut z, mut err, mut sum) = (0, 0, 0, 0, 0.0);
        for (_, i, r) in &mine {
            match r {
                Ok((out, off, secs)) => {
                    cpu_s += secs;
                    n_ok += 1;
                    sum += out.label;
                    let success = out.label >= 1.0;
                    let gt_success = out.ground_truth_label >= 1.0;
                    match (success, gt_success) {
                        (a, b) if a == b => agree += 1,
                        (true, false) => false_held += 1,
                        _ => false_drop += 1,
                    }
                    if let (Some(ti), Some(gt)) = (out.ti_s, out.drop_time_s) {
                        ti_err_ms.push(((ti - gt) * 1000.0).abs());
                    }
                    if let Some(off) = off {
                        offsets.push((off.abs(), success));
                    }
                    if success {
                        s += 1;
                        n_success += 1;
                    } else {
                        f += 1;
                    }
                    if out.label == 0.0 {
                        z += 1;
                    }
                    if args.verbose {
                        println!(
                            "  {}/{i}: label {:.3} gt {:.3} lifted {} t0 {:.3} ti {:?} impact {:?} drop {:?} offset {:?}",
                            o.name, out.label, out.ground_truth_label, out.lifted, out.t0_s,
                            out.ti_s, out.impact_s, out.drop_time_s, off
                        );
                    }
                }
                Err(e) => {
                    err += 1;
                    if args.verbose {
                        println!("  {}/{i}: error {e}", o.name);
                    }
                }
            }
        }
        let n = s + f;
        println!(
            "{:<20} {:>4} {:>8.0}% {:>5} {:>7} {:>10.3} {:>7}",
            o.name,
            n,
            100.0 * s as f64 / n.max(1) as f64,
            f,
            z,
            sum / n.max(1) as f64,
            err
        );
    }
    println!(
        "overall: {n_ok} grasps, success {:.1}%",
        100.0 * n_success as f64 / n_ok.max(1) as f64
    );
    // Success against |lateral offset from the centre of mass|, binned.
    let edges = [0.0, 0.01, 0.02, 0.03, 0.045, 0.06, 0.08, 1.0];
    println!("|offset from COM| bin      n   success");
    for w in edges.windows(2) {
        let inside: Vec<_> = offsets
            .iter()
            .filter(|(d, _)| *d >= w[0] && *d < w[1])
            .collect();
        let s = inside.iter().filter(|(_, ok)| *ok).count();
        println!(
            "  [{:>3.0}, {:>3.0}) mm   {:>5} {:>8.1}%",
            w[0] * 1000.0,
            (w[1] * 1000.0).min(999.0),
            inside.len(),
            100.0 * s as f64 / inside.len().max(1) as f64
        );
    }
    ti_err_ms.sort_by(f64::total_cmp);
    let median = ti_err_ms
        .get(ti_err_ms.len() / 2)
        .copied()
        .unwrap_or(f64::NAN);
    println!(
        "detector vs ground truth: {false_held} labelled held that dropped, {false_drop} labelled dropped that held"
    );
    println!(
        "detector vs ground truth: agreement {:.2}% on fail/success; median |ti - drop| {:.1} ms over {} drops",
        100.0 * agree as f64 / n_ok.max(1) as f64,
        median,
        ti_err_ms.len()
    );
    println!(
        "speed: {:.3} s CPU per grasp (one core), wall {:.1} s for {} grasps on {} threads -> 3000 grasps in {:.0} s",
        cpu_s / n_ok.max(1) as f64,
        wall_s,
        n_ok,
        args.threads,
        wall_s / n_ok.max(1) as f64 * 3000.0
    );

    // Gap-field ray casting speed (one pad, the default stride, an object in contact).
    let geometry = cfg.gripper.sensor.geometry;
    let obj = lib.get("glucose_bottle").expect("object");
    let shape = obj.shape();
    let mesh = obj.ray_mesh.clone().expect("ray mesh");
    let pose = rapier3d::math::Pose::from_translation(rapier3d::math::Vector::new(0.0, 0.0, 0.034));
    let t = Instant::now();
    for _ in 0..20 {
        std::hint::black_box(gap_field_for(shape.as_ref(), &pose, &geometry, 1).expect("gap"));
    }
    println!(
        "gap field ray casting against the primitive compound (stride 1): {:.0} fields/s",
        20.0 / t.elapsed().as_secs_f64()
    );
    for stride in [1usize, cfg.gap_stride_px] {
        let n = 300;
        let t = Instant::now();
        for _ in 0..n {
            let g = gap_field_for(mesh.as_ref(), &pose, &geometry, stride).expect("gap field");
            std::hint::black_box(g);
        }
        println!(
            "gap field ray casting against the ray mesh (stride {stride}): {:.0} fields/s on one core",
            n as f64 / t.elapsed().as_secs_f64()
        );
    }
}
