//! Yield diagnosis: optimises candidates on pool objects once, then simulates the grasps that
//! pass energy and depth under several squeeze settings, printing per setting how many hold
//! under each protocol (and per grasp the numbers behind it).
//! `cargo run --release -p odg-synth --example squeeze_diag -- SEED CANDIDATES CONFIG.json|- ID...`
//! Environment: `VARIANTS=default` (only the config's squeeze) or `pregrasp` (nearer
//! pregrasps); `SETTLE=1` / `CLOSE=1` settle / close each grasp in MuJoCo before the depth
//! check, as `post.settle_in_simulator` / `close_in_simulator` do; `VERBOSE=1` prints each
//! grasp, with MuJoCo's hand–object contacts at the reset to it (`t0`, geom:distance mm).
use odg_core::grasp_file::ParsedGrasp;
use odg_sim::Protocol;
use odg_synth::pipeline::{
    PostConfig, PreparedObject, SqueezeMode, SynthConfig, grasp_contacts,
    pregrasp_and_squeeze_at_contacts,
};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 5 {
        eprintln!("usage: squeeze_diag SEED CANDIDATES CONFIG.json|- ID...");
        std::process::exit(2);
    }
    let seed: u64 = args[1].parse().expect("SEED");
    let n: usize = args[2].parse().expect("CANDIDATES");
    let config: SynthConfig = if args[3] == "-" {
        SynthConfig::default()
    } else {
        serde_json::from_str(&std::fs::read_to_string(&args[3]).expect("CONFIG readable"))
            .expect("CONFIG: a SynthConfig")
    };
    let verbose = std::env::var("VERBOSE").is_ok();
    let pool = odg_objects::ObjectPool::builtin();
    let hand = odg_synth::adapters::hand::synth_hand(
        config
            .hand_surface
            .hand(odg_hand::HandModel::try_shadow_default().unwrap()),
    )
    .unwrap();
    let variants: Vec<(&str, PostConfig)> = vec![
        (
            "joint-push 0.15",
            PostConfig {
                squeeze_mode: SqueezeMode::JointPush,
                ..config.post
            },
        ),
        (
            "contact 2 N",
            PostConfig {
                squeeze_force_n: 2.0,
                ..config.post
            },
        ),
        (
            "contact 4 N",
            PostConfig {
                squeeze_force_n: 4.0,
                ..config.post
            },
        ),
        (
            "contact 4 N cap 0.3",
            PostConfig {
                squeeze_force_n: 4.0,
                squeeze_rad: 0.3,
                ..config.post
            },
        ),
    ];
    // VARIANTS=default: only the config's own post settings.
    // VARIANTS=pregrasp: the config's squeeze from pregrasps nearer the grasp.
    let variants: Vec<(&str, PostConfig)> = match std::env::var("VARIANTS").as_deref() {
        Ok("default") => vec![("config", config.post)],
        Ok("pregrasp") => vec![
            ("config", config.post),
            (
                "pregrasp 0.25 open, 1.5 cm",
                PostConfig {
                    pregrasp_open_fraction: 0.25,
                    pregrasp_backoff_m: 0.015,
                    ..config.post
                },
            ),
            (
                "pregrasp 0.1 open, 0.5 cm",
                PostConfig {
                    pregrasp_open_fraction: 0.1,
                    pregrasp_backoff_m: 0.005,
                    ..config.post
                },
            ),
        ],
        _ => variants,
    };
    let mut totals = vec![(0usize, 0usize, 0usize); variants.len()];
    let (mut all, mut energy_ok, mut depth_ok) = (0, 0, 0);
    let (mut t_opt, mut t_sim) = (0.0, 0.0);
    for id in &args[4..] {
        let asset = pool.asset(id).unwrap();
        let names: Vec<String> = asset.parts.iter().map(|p| p.name.clone()).collect();
        let prepared = PreparedObject::try_new(
            id,
            &asset.category,
            &asset.mesh,
            &asset.face_parts,
            &names,
            &config,
            seed,
        )
        .unwrap();
        let surface = prepared.energy_surface();
        let obj = prepared.synth_object(&surface);
        let t = Instant::now();
        let mut batch = odg_synth::optimize::optimize_batch(
            &hand,
            &obj,
            &prepared.hull,
            &config.weights,
            &config.init,
            &config.optimizer,
            seed,
            0,
            n,
        )
        .unwrap();
        t_opt += t.elapsed().as_secs_f64();
        let f = &config.filters;
        let pass = |c: &odg_synth::optimize::Candidate| {
            c.terms.force_closure <= f.max_force_closure && c.terms.distance_m <= f.max_distance_m
        };
        let before_snap = batch.iter().filter(|c| pass(c)).count();
        if config.post.snap_to_surface {
            for c in batch.iter_mut() {
                let s = odg_synth::pipeline::snap_contacts_to_surface(
                    &hand,
                    &prepared.solid,
                    &c.action,
                    &c.contacts,
                    &config.post,
                )
                .unwrap();
                c.terms =
                    odg_synth::energy::evaluate(&hand, &obj, &config.weights, &s, &c.contacts, 0.0)
                        .unwrap()
                        .terms;
                c.action = s;
            }
        }
        print!("{id}: energy {before_snap} before snap;");
        all += batch.len();
        let energetic: Vec<odg_synth::optimize::Candidate> =
            batch.iter().filter(|c| pass(c)).cloned().collect();
        // SETTLE=1 / CLOSE=1: what `post.settle_in_simulator` / `close_in_simulator` do, before
        // the depth check as in the pipeline (without its second energy check): each grasp
        // settled in MuJoCo (fixed object, the drives holding the grasp's joints, penetrating
        // links pushed out), then each finger joint closed towards the squeeze target until its
        // link, or one beyond it, touches the object (the collision capsules, not the meshes).
        let energetic: Vec<_> = energetic
            .into_iter()
            .map(|mut c| {
                if std::env::var("SETTLE").is_ok() {
                    if let Ok(s) = prepared.simulator.settle(&c.action) {
                        c.action = s.settled;
                    }
                }
                if std::env::var("CLOSE").is_ok() {
                    let (_, sq) = pregrasp_and_squeeze_at_contacts(
                        &hand,
                        &prepared,
                        &c.action,
                        &c.contacts,
                        &config.post,
                    )
                    .unwrap();
                    if let Ok((closed, _)) = prepared.simulator.close_until_contact(
                        &c.action,
                        &sq.joints_rad,
                        config.post.close_step_rad,
                        2,
                        config.post.close_max_increments,
                    ) {
                        c.action = closed.settled;
                    }
                }
                c
            })
            .collect();
        let good: Vec<_> = energetic
            .into_iter()
            .filter_map(|c| {
                let (depth, _) = grasp_contacts(&hand, &prepared, &c.action, &config.post).ok()?;
                Some((c, depth))
            })
            .collect();
        energy_ok += good.len();
        let good: Vec<_> = good
            .into_iter()
            .filter(|g| g.1 <= f.max_penetration_depth_m)
            .collect();
        depth_ok += good.len();
        print!("{id}: {} of {} pass energy+depth;", good.len(), batch.len());
        for (v, (name, post)) in variants.iter().enumerate() {
            let parsed: Vec<ParsedGrasp> = good
                .iter()
                .map(|(c, _)| {
                    let (pre, sq) = pregrasp_and_squeeze_at_contacts(
                        &hand,
                        &prepared,
                        &c.action,
                        &c.contacts,
                        post,
                    )
                    .unwrap();
                    ParsedGrasp {
                        grasp: c.action,
                        pregrasp: Some(pre),
                        squeeze: Some(sq),
                    }
                })
                .collect();
            let t = Instant::now();
            let sims = prepared.simulator.evaluate_batch(&parsed, Protocol::Both);
            t_sim += t.elapsed().as_secs_f64();
            let paper = sims.iter().filter(|s| s.paper_success()).count();
            let six = sims.iter().filter(|s| s.six_dir_success()).count();
            let both = sims
                .iter()
                .filter(|s| s.paper_success() && s.six_dir_success())
                .count();
            totals[v].0 += paper;
            totals[v].1 += six;
            totals[v].2 += both;
            print!(" [{name}: paper {paper} six {six} both {both}]");
            if verbose {
                println!();
                let mut rollout = odg_sim::rollout::Rollout::new(prepared.simulator.paper_scene());
                for ((c, depth), (s, p)) in good.iter().zip(sims.iter().zip(&parsed)) {
                    // MuJoCo's hand-object contacts at the grasp, before any step.
                    let t0: Vec<(String, f64)> = match c.action.try_root_pose() {
                        Ok(root) if rollout.reset(&root, &c.action.joints_rad).is_ok() => {
                            rollout.hand_object_contact_list()
                        }
                        _ => Vec::new(),
                    };
                    let t0_names: Vec<String> = t0
                        .iter()
                        .map(|(n, d)| format!("{}:{:.1}", n.trim_start_matches("robot0:"), d * 1e3))
                        .collect();
                    let dq: f64 = (0..22)
                        .map(|k| (p.squeeze.unwrap().joints_rad[k] - c.action.joints_rad[k]).abs())
                        .fold(0.0, f64::max);
                    println!(
                        "    #{:<3} efc {:.3} edis {:.4} depth {:.4} | init_pen {:.4} paper {} disp {:.3} contacts {} six {} dirs {} | max dq {:.3} | t0 {}",
                        c.index,
                        c.terms.force_closure,
                        c.terms.distance_m,
                        depth,
                        s.initial_penetration_m.unwrap_or(f64::NAN),
                        s.paper_success(),
                        s.paper.as_ref().map_or(f64::NAN, |p| p.displacement_m),
                        s.paper.as_ref().map_or(0, |p| p.final_contacts),
                        s.six_dir_success(),
                        s.six_dir.as_ref().map_or(0, |s| s
                            .directions
                            .iter()
                            .filter(|d| d.success)
                            .count()),
                        dq,
                        t0_names.join(" ")
                    );
                }
            }
        }
        println!();
    }
    println!(
        "total: {all} candidates, {energy_ok} pass energy, {depth_ok} pass depth; optimise {t_opt:.1} s, simulate {t_sim:.1} s"
    );
    for ((name, _), (p, s, b)) in variants.iter().zip(&totals) {
        println!("  {name:<22} paper {p:>3}  six {s:>3}  both {b:>3}  of {depth_ok}");
    }
}
