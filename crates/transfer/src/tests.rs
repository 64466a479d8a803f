//! End-to-end tests on the built-in pool (Shadow Hand, MuJoCo, real meshes).

use crate::deepsdf::chamfer_distance_m;
use crate::demos::{DemoConfig, DemoInit, DemoProgress, curate_demos, share_on};
use crate::error::TransferError;
use crate::pipeline::{TransferConfig, fit_pair, prepare, transfer_one};
use crate::track::project_to_surface;
use odg_objects::{ObjectPool, Split};
use odg_synth::pipeline::SynthConfig;
use std::time::Instant;

/// The stated reconstruction bound: symmetric Chamfer distance under 3 mm.
const CHAMFER_BOUND_M: f64 = 0.003;

fn pair(pool: &ObjectPool, category: &str) -> odg_objects::CategorySizePair {
    pool.category(category).unwrap().pairs[0].clone()
}

fn train_ids(pool: &ObjectPool, p: &odg_objects::CategorySizePair) -> Vec<String> {
    p.instance_ids
        .iter()
        .filter(|id| !matches!(pool.info(id).unwrap().split, Split::Test | Split::Reserve))
        .cloned()
        .collect()
}

#[test]
fn deepsdf_reconstructs_a_builtin_instance_under_the_chamfer_bound() {
    let pool = ObjectPool::builtin();
    let p = pair(&pool, "can");
    let ids = train_ids(&pool, &p);
    let t = Instant::now();
    let shapes = fit_pair(&pool, &ids, &TransferConfig::default(), 7).unwrap();
    println!(
        "pair {ids:?}: trained in {:.1} s, loss {:.4}, chamfer {:?}",
        t.elapsed().as_secs_f64(),
        shapes.decoder.final_loss,
        shapes.chamfer_m
    );
    let c = shapes.chamfer_m[&p.representative_id];
    assert!(
        c < CHAMFER_BOUND_M,
        "Chamfer of {} is {c} m, bound {CHAMFER_BOUND_M} m",
        p.representative_id
    );
    // Sanity of the measure itself: a shape against a shifted copy is about the shift.
    let a: Vec<_> = (0..50)
        .map(|i| odg_core::math::Point3::new(i as f64 * 0.01, 0.0, 0.0))
        .collect();
    let b: Vec<_> = a
        .iter()
        .map(|q| q + odg_core::math::Vec3::new(0.0, 0.002, 0.0))
        .collect();
    assert!((chamfer_distance_m(&a, &b) - 0.002).abs() < 1e-9);
    // Projection lands on the decoded zero level set.
    let code = shapes.decoder.code(&p.representative_id).unwrap();
    let x = project_to_surface(
        &shapes.decoder,
        code,
        &odg_core::math::Point3::new(0.08, 0.0, 0.05),
        20,
        1e-5,
    );
    let d = shapes.decoder.evaluate(code, &x).signed_distance_m;
    assert!(
        d.abs() < 1e-4,
        "projected point is {d} m off the zero level set"
    );
    // Auto-decoding the representative's samples finds a code that fits them.
    let asset = pool.asset(&p.representative_id).unwrap();
    let shape = pool.shape(&p.representative_id).unwrap();
    let f = |q: &odg_core::math::Point3| shape.signed_distance(q);
    let s = crate::samples::sample_sdf(
        &p.representative_id,
        &asset.mesh,
        &f,
        &Default::default(),
        99,
    )
    .unwrap();
    let (_, loss) = shapes
        .decoder
        .auto_decode(&s, &Default::default(), 3)
        .unwrap();
    assert!(
        loss < 3.0 * shapes.decoder.final_loss + 1e-3,
        "auto-decoding loss {loss} vs training {}",
        shapes.decoder.final_loss
    );
}

#[test]
fn a_curated_demo_transfers_to_another_instance_of_its_pair() {
    let pool = ObjectPool::builtin();
    let p = pair(&pool, "can");
    let ids = train_ids(&pool, &p);
    let hand = odg_synth::adapters::hand::synth_hand(
        odg_hand::HandModel::try_shadow_default().expect("run bash scripts/setup"),
    )
    .unwrap();
    let mut source = prepare(&pool, &p.representative_id, 0).unwrap();
    let use_parts: Vec<String> = pool
        .category("can")
        .unwrap()
        .parts
        .iter()
        .filter(|q| q.role == odg_objects::PartRole::Use)
        .map(|q| q.name.clone())
        .collect();
    let t = Instant::now();
    let demos = curate_demos(
        &hand,
        &mut source,
        &use_parts,
        &DemoConfig {
            per_pair: 2,
            ..Default::default()
        },
        &SynthConfig::default(),
        0,
        None,
        &mut |_| Ok(()),
    )
    .unwrap();
    println!(
        "{} demos from {} candidates in {:.1} s",
        demos.records.len(),
        demos.candidates,
        t.elapsed().as_secs_f64()
    );
    // Every candidate is counted once, at the first filter that dropped it.
    let f = demos.funnel;
    println!("{f:?}");
    assert_eq!(DemoConfig::default().init, DemoInit::UsePartNormal);
    assert!(demos.approach_sites >= 8, "{} sites", demos.approach_sites);
    assert_eq!(f.candidates, demos.candidates);
    assert_eq!(f.passed_energy, f.depth + f.passed_depth);
    assert_eq!(f.passed_depth, f.use_part_share + f.simulated);
    assert_eq!(
        f.simulated,
        f.sim_error + f.paper + f.six_direction + f.passed_all
    );
    assert_eq!(demos.records.len(), f.passed_all.min(2));
    assert!(
        !demos.records.is_empty(),
        "no curated demonstration on {}: {:?}",
        p.representative_id,
        demos.no_demo_reason
    );
    for r in &demos.records {
        assert!(
            share_on(r, &use_parts) >= 0.7 && r.penetration_depth_m < 0.001 && r.sim_six_success
        );
    }
    // A shorter DeepSDF schedule than the default keeps the test fast; the transfer must still
    // keep its contacts on the same part and hold in simulation.
    let mut config = TransferConfig::default();
    config.deepsdf.steps = 250;
    config.deepsdf.batch = 2048;
    let shapes = fit_pair(&pool, &ids, &config, 1).unwrap();
    let target_id = ids.iter().find(|i| **i != p.representative_id).unwrap();
    let target = prepare(&pool, target_id, 0).unwrap();
    let mut kept = 0;
    for (i, r) in demos.records.iter().enumerate() {
        let demo = odg_core::GraspAction::try_from_slice(&r.grasp, "demo").unwrap();
        let (rep, rec) =
            transfer_one(&hand, &shapes, &source, &target, &demo, i, &config, 0).unwrap();
        println!("{rep:?}");
        if let Some(rec) = rec {
            assert!(rep.same_part_share >= 0.7 && rec.sim_paper_success);
            kept += 1;
        }
    }
    assert!(
        kept >= 1,
        "no transfer to {target_id} kept ≥ 70 % of contacts on the same part and passed simulation"
    );
}

/// The aimed initial poses ([`DemoInit::UsePartNormal`]) start the palm outside the object,
/// nearest its use part, more often than odg-synth's hull sampler on the use part's convex
/// hull (the earlier source) does; and odg-synth's optimiser starts from the predicted pose.
#[test]
fn aimed_initial_poses_face_the_use_part() {
    use crate::demos::{aimed_candidate, approach_sites, use_part_points};
    use rand::SeedableRng;
    let pool = ObjectPool::builtin();
    let hand = odg_synth::adapters::hand::synth_hand(
        odg_hand::HandModel::try_shadow_default().expect("run bash scripts/setup"),
    )
    .unwrap();
    let geom = &hand.geometry;
    let p = pair(&pool, "teapot");
    let use_parts: Vec<String> = pool
        .category("teapot")
        .unwrap()
        .parts
        .iter()
        .filter(|q| q.role == odg_objects::PartRole::Use)
        .map(|q| q.name.clone())
        .collect();
    assert_eq!(use_parts, ["handle"]);
    assert_eq!(
        crate::demos::demo_target_parts(pool.category("teapot").unwrap()),
        use_parts
    );
    // A category without a use part (all neutral) aims at the whole object.
    let ball = pool.category("ball").unwrap();
    assert!(
        ball.parts
            .iter()
            .all(|q| q.role != odg_objects::PartRole::Use)
    );
    assert_eq!(
        crate::demos::demo_target_parts(ball),
        ball.parts
            .iter()
            .map(|q| q.name.clone())
            .collect::<Vec<_>>()
    );
    // Exact signed-distance queries (no grid to build: this test only draws poses).
    let asset = pool.asset(&p.representative_id).unwrap();
    let names: Vec<String> = asset.parts.iter().map(|q| q.name.clone()).collect();
    let object = odg_synth::pipeline::PreparedObject::try_new(
        &p.representative_id,
        "teapot",
        &asset.mesh,
        &asset.face_parts,
        &names,
        &SynthConfig {
            use_sdf_grid: false,
            ..Default::default()
        },
        0,
    )
    .unwrap();
    let part_of = |x: &odg_core::math::Point3| {
        let q = object.solid.query(x);
        (
            q.signed_distance_m,
            object.parts.names[object.parts.face_part[q.face as usize] as usize].clone(),
        )
    };
    let clearance = DemoConfig::default().approach_clearance_m;
    let sites = approach_sites(&object, &use_parts, clearance);
    assert!(sites.len() >= 8, "{} approach sites", sites.len());
    for s in &sites {
        assert_eq!(part_of(&s.point).1, "handle");
        let (d, _) = part_of(&(s.point + s.normal * clearance));
        assert!(d >= 0.7 * clearance, "site {:?}: {d} m free", s.point);
    }
    // The palm centre of an initial pose: outside, and nearest the use part?
    let on_use_part = |a: &odg_core::GraspAction| {
        let c = a.try_root_pose().unwrap() * geom.palm.center_in_root;
        let (d, part) = part_of(&c);
        d > 0.0 && use_parts.contains(&part)
    };
    // odg-synth's initial-pose settings with the demonstrations' flexion and standoff.
    let demo = DemoConfig::default();
    let init = odg_synth::init::InitConfig {
        joint_mean_fraction: demo.init_joint_mean_fraction,
        standoff_m: demo.init_standoff_m,
        ..SynthConfig::default().init
    };
    let n = 48;
    let mut aimed = 0;
    for i in 0..n {
        let (_, _, a) = aimed_candidate(&hand, &sites, &init, &object.id, 3, i).unwrap();
        aimed += on_use_part(&a) as usize;
    }
    let hull =
        odg_synth::init::Hull::try_from_points(&use_part_points(&object, &use_parts), &object.id)
            .unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let hulled = (0..n)
        .filter(|_| {
            on_use_part(&odg_synth::init::sample_initial_action(
                geom, &hull, &init, &mut rng,
            ))
        })
        .count();
    println!(
        "palm centres nearest the handle, outside: aimed {aimed}/{n}, use-part hull {hulled}/{n}"
    );
    assert!(
        aimed >= n * 2 / 3 && aimed >= hulled + n / 4,
        "aimed {aimed}/{n}, use-part hull {hulled}/{n}"
    );
    // odg-synth's optimiser draws that pose first from the stream (one iteration here).
    let (stream, hull, predicted) =
        aimed_candidate(&hand, &sites, &init, &object.id, 3, 5).unwrap();
    let surface = object.energy_surface();
    let optimizer = odg_synth::optimize::OptimizerConfig {
        iterations: 1,
        ..Default::default()
    };
    let c = odg_synth::optimize::optimize_candidate(
        &hand,
        &object.synth_object(&surface),
        &hull,
        &SynthConfig::default().weights,
        &init,
        &optimizer,
        stream,
        5,
    )
    .unwrap();
    assert_eq!(c.initial, predicted);
}

#[test]
fn a_continued_demo_run_ends_where_one_run_with_the_larger_budget_ends() {
    let pool = ObjectPool::builtin();
    let p = pair(&pool, "lemon");
    let hand = odg_synth::adapters::hand::synth_hand(
        odg_hand::HandModel::try_shadow_default().expect("run bash scripts/setup"),
    )
    .unwrap();
    let mut source = prepare(&pool, &p.representative_id, 0).unwrap();
    let parts = crate::demos::demo_target_parts(pool.category("lemon").unwrap());
    // Rounds of 6 candidates in batches of 4 (a round's last batch is short), few iterations:
    // what is compared is the bookkeeping, not the grasps' quality.
    let mut synth = SynthConfig::default();
    synth.optimizer.iterations = 120;
    synth.batch_size = 4;
    synth.max_candidates_per_grasp = 2;
    let config = |rounds| DemoConfig {
        per_pair: 3,
        max_rounds: rounds,
        extra_rounds_when_empty: 0,
        ..Default::default()
    };
    // The straight run's state after its first round is what a checkpoint writes.
    let mut checkpoint = None;
    let straight = curate_demos(
        &hand,
        &mut source,
        &parts,
        &config(2),
        &synth,
        7,
        None,
        &mut |round| {
            if round.rounds == 1 {
                checkpoint = Some(round.snapshot());
            }
            Ok(())
        },
    )
    .unwrap();
    let first = curate_demos(
        &hand,
        &mut source,
        &parts,
        &config(1),
        &synth,
        7,
        None,
        &mut |_| Ok(()),
    )
    .unwrap();
    // A checkpoint after round 1 is the result of a run with a budget of 1 round (so a rerun
    // resumes from it as from that run, which is continued below).
    let checkpoint = checkpoint.expect("the straight run reports its first round");
    assert_eq!(checkpoint.rounds, first.rounds);
    assert_eq!(checkpoint.funnel, first.funnel);
    assert_eq!(checkpoint.force_closures, first.force_closures);
    assert_eq!(checkpoint.no_demo_reason, first.no_demo_reason);
    let grasps =
        |r: &[odg_synth::shard::GraspRecord]| r.iter().map(|g| g.grasp).collect::<Vec<_>>();
    assert_eq!(grasps(&checkpoint.records), grasps(&first.records));
    let progress = DemoProgress {
        kept: first.records.len(),
        rounds: first.rounds,
        funnel: first.funnel,
        force_closures: first.force_closures.clone(),
    };
    let rest = curate_demos(
        &hand,
        &mut source,
        &parts,
        &config(2),
        &synth,
        7,
        Some(&progress),
        &mut |_| Ok(()),
    )
    .unwrap();
    assert_eq!(first.candidates, 6.min(straight.candidates));
    assert_eq!(rest.candidates, straight.candidates);
    assert_eq!(rest.rounds, straight.rounds);
    assert_eq!(rest.funnel, straight.funnel);
    assert_eq!(rest.force_closures, straight.force_closures);
    assert_eq!(rest.force_closures.len(), straight.candidates);
    let mut joined = grasps(&first.records);
    joined.extend(grasps(&rest.records));
    assert_eq!(joined, grasps(&straight.records));
    // A budget already spent adds nothing.
    let again = curate_demos(
        &hand,
        &mut source,
        &parts,
        &config(1),
        &synth,
        7,
        Some(&progress),
        &mut |_| Ok(()),
    )
    .unwrap();
    assert_eq!(again.candidates, first.candidates);
    assert!(again.records.is_empty());
    // An error of the round callback (a checkpoint that could not be written) ends the run.
    let failed = curate_demos(
        &hand,
        &mut source,
        &parts,
        &config(2),
        &synth,
        7,
        None,
        &mut |_| {
            Err(TransferError::Io {
                path: "pair.yield.json".into(),
                reason: "disk full".into(),
            })
        },
    );
    assert!(
        matches!(&failed, Err(TransferError::Io { reason, .. }) if reason == "disk full"),
        "{:?}",
        failed.map(|c| c.rounds)
    );
}
