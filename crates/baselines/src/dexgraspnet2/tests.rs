//! Tests of DexGraspNet 2.0* on tiny synthetic clouds (real MiniLM and Shadow Hand limits;
//! both from `.deps`: run `bash scripts/setup`).

use std::path::PathBuf;
use std::sync::Arc;

use burn::prelude::*;
use burn::tensor::TensorData;
use odg_core::GraspAction;
use odg_core::rotation::Rot6d;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::config::{Dgn2Config, Dgn2TrainConfig, NUM_JOINTS, POSE_DIM, TEXT_EMBEDDING_DIM};
use super::data::{Dgn2Example, SentenceEncoder};
use super::diffusion::{NoiseSchedule, ddim_sample, initial_noise};
use super::model::Dgn2Model;
use super::sample::Dgn2Sampler;
use super::train::{Dgn2TrainOptions, relative_pose, train_dgn2};

fn minilm() -> PathBuf {
    let dir = odg_core::paths::minilm_dir();
    assert!(
        dir.join("model.safetensors").is_file(),
        "{} missing: run bash scripts/setup",
        dir.display()
    );
    dir
}

fn limits() -> Vec<(f64, f64)> {
    odg_hand::HandModel::try_shadow_default()
        .expect("the Shadow Hand MJCF: run bash scripts/setup")
        .joint_limits_rad()
        .to_vec()
}

/// `n` points on a 4 cm sphere (Fibonacci lattice), red where x > 0, blue elsewhere.
fn sphere(n: usize, shift_x: f32) -> Vec<f32> {
    let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
    let mut v = Vec::with_capacity(n * 6);
    for i in 0..n {
        let y = 1.0 - 2.0 * (i as f32 + 0.5) / n as f32;
        let r = (1.0 - y * y).sqrt();
        let th = golden * i as f32;
        let (x, z) = (r * th.cos(), r * th.sin());
        v.extend([0.04 * x + shift_x, 0.04 * y, 0.04 * z]);
        v.extend(if x > 0.0 {
            [0.9, 0.1, 0.1]
        } else {
            [0.1, 0.1, 0.9]
        });
    }
    v
}

/// Examples: "hold the red side" contacts the +x cap with the hand 8 cm out along +x;
/// "hold the blue side" the −x cap. `k` objects (slightly shifted spheres) per side.
fn examples(n: usize, k: usize) -> Vec<Dgn2Example> {
    let lim = limits();
    let mut out = Vec::new();
    for o in 0..k {
        let pts = Arc::new(sphere(n, 0.005 * o as f32));
        for (side, text) in [(1.0f32, "hold the red side"), (-1.0, "hold the blue side")] {
            let contact: Vec<f32> = (0..n)
                .map(|i| {
                    let x = (pts[i * 6] - 0.005 * o as f32) * side;
                    if x > 0.025 { 1.0 } else { 0.0 }
                })
                .collect();
            let joints: [f64; NUM_JOINTS] = std::array::from_fn(|j| {
                let (lo, hi) = lim[j];
                lo + (hi - lo) * if side > 0.0 { 0.3 } else { 0.6 }
            });
            let angle = if side > 0.0 {
                0.0f64
            } else {
                std::f64::consts::PI
            };
            out.push(Dgn2Example {
                object_id: format!("sphere{o}"),
                points: pts.clone(),
                instruction: text.into(),
                grasp: GraspAction {
                    translation_m: [0.12 * side as f64 + 0.005 * o as f64, 0.01, 0.0],
                    rot6d: Rot6d([
                        angle.cos(),
                        angle.sin(),
                        0.0,
                        -angle.sin(),
                        angle.cos(),
                        0.0,
                    ]),
                    joints_rad: joints,
                },
                contact: Arc::new(contact),
            });
        }
    }
    out
}

fn options(dir: &std::path::Path) -> Dgn2TrainOptions {
    Dgn2TrainOptions {
        out_dir: dir.to_path_buf(),
        resume: false,
        stop_after: None,
        progress: false,
        minilm_dir: minilm(),
    }
}

fn tiny_train(steps: u64, batch: usize, lr: f64) -> Dgn2TrainConfig {
    Dgn2TrainConfig {
        seed: 5,
        batch_size: batch,
        steps,
        warmup_steps: 2,
        min_lr_ratio: 0.1,
        lr_backbone: lr,
        lr_heads: lr,
        checkpoint_every: 1000,
        ..Default::default()
    }
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = v.collect();
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn shapes_of_every_stage() {
    let c = Dgn2Config::tiny_for_tests();
    let device = Device::flex();
    let model = Dgn2Model::try_new(&c, &device).unwrap();
    let (b, n) = (2, c.num_points);
    let mut pts = sphere(n, 0.0);
    pts.extend(sphere(n, 0.01));
    let points = Tensor::<3>::from_data(TensorData::new(pts, [b, n, 6]), &device);
    let text = Tensor::<2>::zeros([b, TEXT_EMBEDDING_DIM], &device);
    let enc = model.encode(&c, points, text).unwrap();
    assert_eq!(
        enc.fused.dims(),
        [b, n, c.point_feature_dim() + TEXT_EMBEDDING_DIM]
    );
    assert_eq!(enc.graspness_logits.dims(), [b, n]);
    assert_eq!(enc.xyz_host.len(), b);
    let cond = model.seed_condition(enc.fused, &[0, 3, 1, 2, 5, 7], 3);
    assert_eq!(cond.dims(), [b * 3, c.seed_dim]);
    let x = Tensor::<2>::zeros([b * 3, POSE_DIM], &device);
    let eps = model
        .dit
        .denoiser
        .forward(x.clone(), &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0], cond.clone());
    assert_eq!(eps.dims(), [b * 3, POSE_DIM]);
    let lim = limits();
    let q = model.dit.joints.forward(cond, x, &lim);
    assert_eq!(q.dims(), [b * 3, NUM_JOINTS]);
    // Wrong inputs are named.
    let bad = Tensor::<3>::zeros([1, 4, 6], &device);
    let e = model
        .encode(
            &c,
            bad,
            Tensor::<2>::zeros([1, TEXT_EMBEDDING_DIM], &device),
        )
        .unwrap_err()
        .to_string();
    assert!(e.contains("points") && e.contains("[1, 4, 6]"), "{e}");
    let mut nan = sphere(n, 0.0);
    nan[6 * 5 + 1] = f32::NAN;
    let e = model
        .encode(
            &c,
            Tensor::<3>::from_data(TensorData::new(nan, [1, n, 6]), &device),
            Tensor::<2>::zeros([1, TEXT_EMBEDDING_DIM], &device),
        )
        .unwrap_err()
        .to_string();
    assert!(e.contains("point 5") && e.contains("NaN"), "{e}");
    let e = model
        .encode(
            &c,
            Tensor::<3>::from_data(TensorData::new(sphere(n, 0.0), [1, n, 6]), &device),
            Tensor::<2>::zeros([1, 10], &device),
        )
        .unwrap_err()
        .to_string();
    assert!(e.contains("text"), "{e}");
}

#[test]
fn graspness_loss_decreases_on_a_tiny_set() {
    let c = Dgn2Config::tiny_for_tests();
    let ex = examples(c.num_points, 2);
    let dir = tempfile::tempdir().unwrap();
    let out = train_dgn2(
        &c,
        &tiny_train(150, 4, 5e-3),
        &ex,
        &limits(),
        &options(dir.path()),
    )
    .unwrap();
    let first = mean(out.losses[..5].iter().map(|l| l.graspness));
    let last = mean(out.losses[145..].iter().map(|l| l.graspness));
    assert!(
        last < 0.6 * first,
        "graspness loss {first:.4} (first 5 steps) -> {last:.4} (last 5)"
    );
    // Language conditioning: the same cloud gets its high graspness on the side the instruction names.
    let mut sampler = Dgn2Sampler::load(&out.checkpoint_dir, &minilm()).unwrap();
    let pts: Vec<[f32; 6]> = ex[0]
        .points
        .chunks(6)
        .map(|p| p.try_into().unwrap())
        .collect();
    let red = sampler
        .sample(&pts, "hold the red side", 1, 0)
        .unwrap()
        .graspness;
    let blue = sampler
        .sample(&pts, "hold the blue side", 1, 0)
        .unwrap()
        .graspness;
    let side_mean = |g: &[f32], positive: bool| {
        mean(
            (0..g.len())
                .filter(|&i| (pts[i][0] > 0.025) == positive && pts[i][0].abs() > 0.025)
                .map(|i| g[i] as f64),
        )
    };
    assert!(
        side_mean(&red, true) > side_mean(&red, false)
            && side_mean(&blue, false) > side_mean(&blue, true),
        "red: +x {:.3} −x {:.3}; blue: +x {:.3} −x {:.3}",
        side_mean(&red, true),
        side_mean(&red, false),
        side_mean(&blue, true),
        side_mean(&blue, false)
    );
}

#[test]
fn the_pose_diffusion_overfits_a_few_examples() {
    let mut c = Dgn2Config::tiny_for_tests();
    c.loss.graspness = 0.0;
    c.loss.joints = 0.0;
    c.train_seed_top_k = 1;
    let ex = examples(c.num_points, 1);
    let dir = tempfile::tempdir().unwrap();
    let out = train_dgn2(
        &c,
        &tiny_train(600, 2, 3e-3),
        &ex,
        &limits(),
        &options(dir.path()),
    )
    .unwrap();
    let first = mean(out.losses[..20].iter().map(|l| l.pose));
    let last = mean(out.losses[580..].iter().map(|l| l.pose));
    eprintln!("pose loss {first:.4} -> {last:.4}");
    assert!(
        last < 0.35 * first,
        "pose denoising loss {first:.4} (first 20 steps) -> {last:.4} (last 20)"
    );
    // DDIM from fresh noise at each example's training seed lands near its pose.
    let device = Device::flex();
    let (meta, model) = super::train::load_model(&out.checkpoint_dir, &device).unwrap();
    let mut text = SentenceEncoder::load(&minilm()).unwrap();
    let schedule = NoiseSchedule::cosine(c.diffusion.train_steps);
    for (i, e) in ex.iter().enumerate() {
        let seed = (0..c.num_points)
            .max_by(|&a, &b| e.contact[a].total_cmp(&e.contact[b]).then(b.cmp(&a)))
            .unwrap();
        let points = Tensor::<3>::from_data(
            TensorData::new((*e.points).clone(), [1, c.num_points, 6]),
            &device,
        );
        let enc = model
            .encode(&c, points, text.batch(&[e.instruction.as_str()], &device))
            .unwrap();
        let cond = model.seed_condition(enc.fused, &[seed; 4], 4);
        let noise = initial_noise(4, &mut ChaCha8Rng::seed_from_u64(11 + i as u64));
        let x0 = ddim_sample(
            &model.dit.denoiser,
            &schedule,
            c.diffusion.sample_steps,
            5.0,
            cond,
            noise,
        );
        let got: Vec<f32> = x0.into_data().convert::<f32>().try_to_vec().unwrap();
        let target = meta.pose_normalizer.normalize(&relative_pose(e, seed));
        let err = mean((0..4 * POSE_DIM).map(|k| (got[k] as f64 - target[k % POSE_DIM]).abs()));
        eprintln!("example {i}: got {:?} target {target:?}", &got[..POSE_DIM]);
        assert!(
            err < 0.35,
            "example {i}: mean |x̂0 − x0| = {err:.3} (normalised units)"
        );
    }
}

#[test]
fn sampling_is_deterministic_per_seed_and_grasps_are_finite_and_within_limits() {
    let c = Dgn2Config::tiny_for_tests();
    let ex = examples(c.num_points, 1);
    let dir = tempfile::tempdir().unwrap();
    let out = train_dgn2(
        &c,
        &tiny_train(6, 2, 1e-3),
        &ex,
        &limits(),
        &options(dir.path()),
    )
    .unwrap();
    let mut sampler = Dgn2Sampler::load(&out.checkpoint_dir, &minilm()).unwrap();
    let pts: Vec<[f32; 6]> = ex[0]
        .points
        .chunks(6)
        .map(|p| p.try_into().unwrap())
        .collect();
    // More grasps than seed candidates: the seeds cycle.
    let n = c.seed_candidates + 4;
    let a = sampler.sample(&pts, "hold the red side", n, 3).unwrap();
    let b = sampler.sample(&pts, "hold the red side", n, 3).unwrap();
    let other = sampler.sample(&pts, "hold the red side", n, 4).unwrap();
    assert_eq!(a, b, "same seed, same grasps");
    assert_ne!(a.actions, other.actions, "another seed, other grasps");
    assert_eq!(a.actions.len(), n);
    let lim = limits();
    for (i, g) in a.actions.iter().enumerate() {
        assert!(g.to_vec().iter().all(|v| v.is_finite()), "grasp {i}: {g:?}");
        for (j, q) in g.joints_rad.iter().enumerate() {
            assert!(
                *q >= lim[j].0 - 1e-6 && *q <= lim[j].1 + 1e-6,
                "grasp {i} joint {j} = {q} outside {:?}",
                lim[j]
            );
        }
        let r = g.try_rotation().unwrap();
        assert!((r.transpose() * r - odg_core::math::Mat3::identity()).norm() < 1e-6);
        // The translation is the seed point plus the denormalised offset, whose normalised
        // value DDIM clips to ±x0_clip.
        let p = pts[a.seeds[i]];
        let pn = &sampler.meta.pose_normalizer;
        for k in 0..3 {
            let off = g.translation_m[k] - p[k] as f64 - pn.mean[k];
            let bound = c.diffusion.x0_clip * pn.std[k] + 1e-6;
            assert!(
                off.abs() <= bound,
                "grasp {i} axis {k}: offset {off} beyond {bound}"
            );
        }
    }
    // The source of the eval harness names bad requests.
    let e = sampler.sample(&pts, "   ", 2, 0).unwrap_err().to_string();
    assert!(e.contains("instruction"), "{e}");
    let e = sampler
        .sample(&pts, "hold it", 0, 0)
        .unwrap_err()
        .to_string();
    assert!(e.contains('n') && e.contains("1 to"), "{e}");
}

#[test]
fn resume_matches_the_uninterrupted_run_and_foreign_checkpoints_are_refused() {
    let c = Dgn2Config::tiny_for_tests();
    let ex = examples(c.num_points, 1);
    let tc = tiny_train(4, 2, 1e-3);
    let lim = limits();
    let straight = tempfile::tempdir().unwrap();
    let a = train_dgn2(&c, &tc, &ex, &lim, &options(straight.path())).unwrap();
    let split = tempfile::tempdir().unwrap();
    let mut o = options(split.path());
    o.stop_after = Some(2);
    let first = train_dgn2(&c, &tc, &ex, &lim, &o).unwrap();
    assert_eq!(first.steps, 2);
    o.stop_after = None;
    o.resume = true;
    let b = train_dgn2(&c, &tc, &ex, &lim, &o).unwrap();
    assert_eq!(b.steps, 4);
    let sa = odg_train::params::snapshot(&a.model);
    let sb = odg_train::params::snapshot(&b.model);
    assert_eq!(sa.keys().collect::<Vec<_>>(), sb.keys().collect::<Vec<_>>());
    for (k, ta) in &sa {
        let d = ta
            .values
            .iter()
            .zip(&sb[k].values)
            .map(|(x, y)| (x - y).abs())
            .fold(0f32, f32::max);
        assert!(d < 1e-6, "{k} differs by {d} after resume");
    }
    for (l1, l2) in a.losses[2..].iter().zip(&b.losses) {
        assert!((l1.total - l2.total).abs() < 1e-6, "{l1:?} vs {l2:?}");
    }
    // Resuming with other training settings is refused.
    let mut other = tc.clone();
    other.lr_heads = 5e-4;
    let e = train_dgn2(&c, &other, &ex, &lim, &o)
        .unwrap_err()
        .to_string();
    assert!(e.contains("training config"), "{e}");
    // A checkpoint of another configuration is refused naming a tensor.
    let mut bigger = c.clone();
    bigger.seed_dim = 48;
    let meta_path = a.checkpoint_dir.join(super::train::META_FILE);
    let mut meta: super::train::Dgn2Meta =
        serde_json::from_str(&std::fs::read_to_string(&meta_path).unwrap()).unwrap();
    meta.config = bigger;
    std::fs::write(&meta_path, serde_json::to_string(&meta).unwrap()).unwrap();
    let e = super::train::load_model(&a.checkpoint_dir, &Device::flex())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("dit.") && e.contains("another model configuration"),
        "{e}"
    );
    // A bad example is named.
    let mut bad = ex.clone();
    let mut pts = (*bad[1].points).clone();
    pts[7] = f32::INFINITY;
    bad[1].points = Arc::new(pts);
    let e = train_dgn2(
        &c,
        &tc,
        &bad,
        &lim,
        &options(tempfile::tempdir().unwrap().path()),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("example 1") && e.contains("points"), "{e}");
}
