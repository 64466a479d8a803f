//! End-to-end tests on the built-in pool (Shadow Hand, MuJoCo, real meshes).

use crate::deepsdf::chamfer_distance_m;
use crate::demos::{DemoConfig, curate_demos, share_on};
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
        .filter(|id| pool.info(id).unwrap().split != Split::Test)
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
    )
    .unwrap();
    println!(
        "{} demos from {} candidates in {:.1} s",
        demos.records.len(),
        demos.candidates,
        t.elapsed().as_secs_f64()
    );
    assert!(
        !demos.records.is_empty(),
        "no curated demonstration on {}",
        p.representative_id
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
