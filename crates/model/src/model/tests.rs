//! Behaviour of the assembled model on the tiny test configuration.

use burn::module::{ModuleVisitor, Param};
use burn::prelude::*;
use burn::tensor::{Distribution, TensorData};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;
use crate::config::OdgModelConfig;
use crate::data::ActionNormalizer;
use crate::inference::{sample_actions, sample_normalized_actions};
use crate::training::{
    Checkpoint, OptimizerConfig, Trainer, TrainingBatch, flow_diagnostics, training_loss,
};

/// A synthetic batch: each example a box-shaped cloud of its own size and colour, its own
/// views and "instruction" states, its own action and affordance labels (points with x > 0).
fn batch(config: &OdgModelConfig, b: usize, seed: u64, device: &Device) -> TrainingBatch {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = config.num_points;
    let EncoderConfig::MinilmViews(enc) = &config.encoder else {
        unreachable!()
    };
    let mut points = Vec::with_capacity(b * n * 6);
    let mut labels = Vec::with_capacity(b * n);
    for i in 0..b {
        let half = [0.03 + 0.01 * i as f32, 0.05, 0.02 + 0.005 * i as f32];
        for _ in 0..n {
            let x = rng.random_range(-half[0]..half[0]);
            points.extend([
                x,
                rng.random_range(-half[1]..half[1]),
                rng.random_range(-half[2]..half[2]),
            ]);
            points.extend([i as f32 / b as f32, 0.5, 1.0 - i as f32 / b as f32]);
            labels.push(if x > 0.0 { 1.0f32 } else { 0.0 });
        }
    }
    let t = 5;
    let actions: Vec<f32> = (0..b * config.action_dim)
        .map(|_| rng.random_range(-1.5..1.5))
        .collect();
    let text: Vec<f32> = (0..b * t * 384)
        .map(|_| rng.random_range(-1.0..1.0))
        .collect();
    let mut valid = vec![1.0f32; b * t];
    valid[t - 1] = 0.0; // example 0 has a padded last token
    let views: Vec<f32> = (0..b * enc.num_views * 3 * enc.image_size * enc.image_size)
        .map(|_| rng.random_range(0.0..1.0))
        .collect();
    TrainingBatch {
        observation: Observation {
            points: Tensor::from_data(TensorData::new(points, [b, n, 6]), device),
            views: Tensor::from_data(
                TensorData::new(views, [b, enc.num_views, 3, enc.image_size, enc.image_size]),
                device,
            ),
            text_hidden: Tensor::from_data(TensorData::new(text, [b, t, 384]), device),
            text_valid: Tensor::from_data(TensorData::new(valid, [b, t]), device),
            qwen3_vl_prompt: None,
        },
        actions: Tensor::from_data(TensorData::new(actions, [b, config.action_dim]), device),
        affordance: Some(Tensor::from_data(TensorData::new(labels, [b, n]), device)),
    }
}

#[test]
fn shapes_of_every_stage() {
    let config = OdgModelConfig::tiny_for_tests();
    let device = Device::flex();
    device.seed(1);
    let model = OdgModel::try_new(&config, &device).unwrap();
    let batch = batch(&config, 3, 1, &device);
    let encoded = model.encode(&batch.observation).unwrap();
    let l = encoded.conditioning.hidden_states.len();
    assert_eq!(l, config.num_hidden_states());
    let views_tokens = 3 * (16 / 8) * (16 / 8);
    for h in &encoded.conditioning.hidden_states {
        assert_eq!(h.dims(), [3, 5 + views_tokens, config.conditioning_width()]);
    }
    assert_eq!(
        encoded.points.token.dims(),
        [3, config.pointnet.token_dim()]
    );
    assert_eq!(
        encoded.points.level1.features.dims(),
        [3, 16, config.pointnet.stage1.out_channels()]
    );
    assert_eq!(
        encoded.points.level2.features.dims(),
        [3, 4, config.pointnet.stage2.out_channels()]
    );
    let v = model.velocity(
        &encoded,
        batch.actions.clone(),
        Tensor::<1>::full([3], 0.5, &device),
    );
    assert_eq!(v.dims(), [3, 31]);
    assert_eq!(
        model.affordance_logits(&encoded).dims(),
        [3, config.num_points]
    );
}

#[test]
fn analytic_parameter_count_matches_the_built_model() {
    let device = Device::flex();
    let mut with_point_context = OdgModelConfig::tiny_for_tests();
    with_point_context.dit.point_context = true;
    for config in [
        OdgModelConfig::tiny_for_tests(),
        OdgModelConfig::default(),
        with_point_context,
    ] {
        let model = OdgModel::try_new(&config, &device).unwrap();
        assert_eq!(
            model.num_params(),
            config.param_count().odg_model(),
            "config {config:?}"
        );
    }
    let minilm = crate::model::encoder::minilm::MiniLmConfig::default().init(&device);
    assert_eq!(
        minilm.num_params(),
        OdgModelConfig::default().param_count().encoder_frozen
    );
}

struct GradientCheck<'a> {
    grads: &'a burn::tensor::Gradients,
    checked: usize,
    without_gradient: Vec<String>,
    path: Vec<String>,
}

impl ModuleVisitor for GradientCheck<'_> {
    fn enter_module(&mut self, name: &str, _container_type: &str) {
        self.path.push(name.to_string());
    }
    fn exit_module(&mut self, _name: &str, _container_type: &str) {
        self.path.pop();
    }
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        self.checked += 1;
        let norm = param
            .val()
            .grad(self.grads)
            .map(|g| g.abs().sum().into_data().try_to_vec::<f32>().unwrap()[0])
            .unwrap_or(0.0);
        if !(norm > 0.0 && norm.is_finite()) {
            self.without_gradient
                .push(format!("{} (|grad| sum {norm})", self.path.join(".")));
        }
    }
}

#[test]
fn every_trainable_parameter_receives_a_nonzero_gradient() {
    let mut with_point_context = OdgModelConfig::tiny_for_tests();
    with_point_context.dit.point_context = true;
    for config in [OdgModelConfig::tiny_for_tests(), with_point_context] {
        gradients_reach_every_parameter(&config);
    }
}

fn gradients_reach_every_parameter(config: &OdgModelConfig) {
    let device = Device::flex().autodiff();
    device.seed(2);
    let model = OdgModel::try_new(config, &device).unwrap();
    let batch = batch(config, 2, 2, &device);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let loss = training_loss(&model, config, &batch, &mut rng).unwrap();
    assert!(loss.affordance.is_some());
    let grads = loss.total.backward();
    let mut check = GradientCheck {
        grads: &grads,
        checked: 0,
        without_gradient: vec![],
        path: vec![],
    };
    model.visit(&mut check);
    assert!(
        check.checked > 50,
        "visited only {} parameters",
        check.checked
    );
    assert!(
        check.without_gradient.is_empty(),
        "parameters without gradient: {:#?}",
        check.without_gradient
    );
}

/// With `point_context` the velocity depends on where the object's points are even when the
/// global token is held fixed: the centres reach the head through cross-attention. Without
/// it, the same change of the centres alone leaves the velocity unchanged.
#[test]
fn point_context_lets_the_head_read_the_centres() {
    for point_context in [false, true] {
        let mut config = OdgModelConfig::tiny_for_tests();
        config.dit.point_context = point_context;
        let device = Device::flex();
        device.seed(9);
        let model = OdgModel::try_new(&config, &device).unwrap();
        let batch = batch(&config, 1, 1, &device);
        let encoded = model.encode(&batch.observation).unwrap();
        let mut moved = encoded.clone();
        let shifted = encoded.points.level2.xyz.clone().add_scalar(0.05);
        moved.dit_context = model.dit.context(
            &encoded.conditioning.hidden_states,
            encoded.conditioning.valid.clone(),
            (shifted, encoded.points.level2.features.clone()),
        );
        let a_t = Tensor::<2>::zeros([1, config.action_dim], &device);
        let t = Tensor::<1>::from_floats([0.3], &device);
        let v0 = model.velocity(&encoded, a_t.clone(), t.clone());
        let v1 = model.velocity(&moved, a_t, t);
        let change: Vec<f32> = (v1 - v0).abs().max().into_data().try_to_vec().unwrap();
        let change = change[0];
        if point_context {
            assert!(change > 1e-4, "velocity moved by {change}");
        } else {
            assert_eq!(change, 0.0);
        }
    }
}

/// With one action for the whole batch, rolling the observations changes nothing: the
/// shuffled loss equals the matched one (same noise and times), and the groups and time bins
/// partition the loss.
#[test]
fn diagnostics_pair_observations_with_other_actions_under_the_same_noise() {
    let config = OdgModelConfig::tiny_for_tests();
    let device = Device::flex().autodiff();
    device.seed(5);
    let model = OdgModel::try_new(&config, &device).unwrap();
    let mut batch = batch(&config, 6, 5, &device);
    let one = batch.actions.clone().slice([0..1, 0..config.action_dim]);
    batch.actions = one.repeat_dim(0, 6);
    let d = flow_diagnostics(&model, &config, &batch, &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
    assert!(
        (d.shuffled_action - d.action).abs() < 1e-6 * d.action.max(1.0),
        "{d:?}"
    );
    let groups = (3.0 * d.translation + 6.0 * d.rotation + 22.0 * d.joints) / 31.0;
    assert!(
        (groups - d.action).abs() < 1e-6 * d.action.max(1.0),
        "{d:?}"
    );
    let examples: usize = d.time_bins.iter().map(|b| b.examples).sum();
    assert_eq!(examples, 6);
    let binned: f64 = d
        .time_bins
        .iter()
        .map(|b| b.loss.unwrap_or(0.0) * b.examples as f64)
        .sum::<f64>()
        / 6.0;
    assert!(
        (binned - d.action).abs() < 1e-6 * d.action.max(1.0),
        "{d:?}"
    );
    // A one-example batch has nothing to pair with.
    let single = super::super::training::TrainingBatch {
        observation: Observation {
            points: batch.observation.points.clone().slice([0..1]),
            views: batch.observation.views.clone().slice([0..1]),
            text_hidden: batch.observation.text_hidden.clone().slice([0..1]),
            text_valid: batch.observation.text_valid.clone().slice([0..1]),
            qwen3_vl_prompt: None,
        },
        actions: batch.actions.clone().slice([0..1]),
        affordance: None,
    };
    assert!(flow_diagnostics(&model, &config, &single, &mut ChaCha8Rng::seed_from_u64(1)).is_err());
}

#[test]
fn overfits_eight_examples_and_the_sampler_reproduces_their_actions() {
    let mut config = OdgModelConfig::tiny_for_tests();
    config.dit.hidden_size = 64;
    config.dit.num_heads = 4;
    let device = Device::flex().autodiff();
    device.seed(3);
    let mut model = OdgModel::try_new(&config, &device).unwrap();
    let mut batch = batch(&config, 8, 3, &device);
    batch.affordance = None; // the flow loss alone, as the test names it
    let mut trainer = Trainer::new(OptimizerConfig {
        grad_clip_norm: None,
        weight_decay: 0.0,
        ..OptimizerConfig::default()
    });
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut first = None;
    let mut recent = Vec::new();
    let steps: usize = std::env::var("ODG_OVERFIT_STEPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3000);
    let lr0 = 3e-3;
    for step in 0..steps {
        // Cosine decay to 5% of the initial rate: the last steps settle the memorised field.
        let progress = step as f64 / steps as f64;
        trainer.config.learning_rate =
            lr0 * (0.05 + 0.95 * 0.5 * (1.0 + (std::f64::consts::PI * progress).cos()));
        let (m, losses) = trainer.step(model, &config, &batch, &mut rng).unwrap();
        model = m;
        first.get_or_insert(losses.action);
        if step >= steps - 50 {
            recent.push(losses.action);
        }
    }
    let first = first.unwrap();
    let last = recent.iter().sum::<f64>() / recent.len() as f64;
    eprintln!("flow loss {first} -> {last}");
    assert!(
        last < 0.05 * first && last < 0.1,
        "flow loss {first} -> {last} (mean of the last 50 steps)"
    );
    // A field that memorised eight distinct observation–action pairs reads the observation:
    // paired with another example's action, its loss is many times the matched one.
    let d = flow_diagnostics(&model, &config, &batch, &mut ChaCha8Rng::seed_from_u64(4)).unwrap();
    eprintln!("diagnostics after overfitting: {d:?}");
    assert!(
        d.shuffled_action > 5.0 * d.action && d.conditioning_gap > 0.5,
        "conditioning gap {} (matched {}, shuffled {})",
        d.conditioning_gap,
        d.action,
        d.shuffled_action
    );
    let inference = model.valid();
    let sampled = sample_normalized_actions(
        &inference,
        &batch.observation.clone().without_autodiff(),
        31,
        32,
        11,
    )
    .unwrap();
    let target = batch.actions.clone().without_autodiff();
    let err = (sampled - target.clone())
        .abs()
        .mean()
        .into_data()
        .try_to_vec::<f32>()
        .unwrap()[0];
    let spread = target.abs().mean().into_data().try_to_vec::<f32>().unwrap()[0];
    eprintln!("sampled actions: mean |error| {err}, targets' mean |a| {spread}");
    assert!(
        err < 0.1 * spread,
        "sampled actions off by {err} on average (targets' mean |a| {spread})"
    );
}

impl Observation {
    fn without_autodiff(self) -> Self {
        Self {
            points: self.points.without_autodiff(),
            views: self.views.without_autodiff(),
            text_hidden: self.text_hidden.without_autodiff(),
            text_valid: self.text_valid.without_autodiff(),
            qwen3_vl_prompt: self.qwen3_vl_prompt,
        }
    }
}

#[test]
fn sampler_is_deterministic_per_seed_and_checkpoints_round_trip() {
    let config = OdgModelConfig::tiny_for_tests();
    let device = Device::flex();
    device.seed(4);
    let model = OdgModel::try_new(&config, &device).unwrap();
    let batch = batch(&config, 2, 4, &device);
    let norm = ActionNormalizer {
        mean: vec![0.5; 31],
        std: vec![2.0; 31],
    };
    let a = sample_actions(&model, &batch.observation, &norm, 8, 5).unwrap();
    let b = sample_actions(&model, &batch.observation, &norm, 8, 5).unwrap();
    let c = sample_actions(&model, &batch.observation, &norm, 8, 6).unwrap();
    assert_eq!(a, b);
    assert_ne!(a, c);
    let dir = std::env::temp_dir().join(format!("odg-model-ckpt-{}", std::process::id()));
    let checkpoint = Checkpoint {
        config: config.clone(),
        action_normalizer: norm.clone(),
    };
    checkpoint.save(&model, &dir).unwrap();
    let (loaded_meta, loaded) = Checkpoint::load(&dir, &device).unwrap();
    assert_eq!(loaded_meta, checkpoint);
    let d = sample_actions(
        &loaded,
        &batch.observation,
        &loaded_meta.action_normalizer,
        8,
        5,
    )
    .unwrap();
    let worst = a
        .iter()
        .flatten()
        .zip(d.iter().flatten())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-6, "reloaded model samples differ by {worst}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_inputs_are_named() {
    let config = OdgModelConfig::tiny_for_tests();
    let device = Device::flex();
    let model = OdgModel::try_new(&config, &device).unwrap();
    let mut b = batch(&config, 2, 5, &device);
    b.observation.points = Tensor::<3>::random([2, 8, 6], Distribution::Default, &device);
    let err = model.encode(&b.observation).unwrap_err().to_string();
    assert!(err.contains("points") && err.contains("N >= 16"), "{err}");
    let mut b = batch(&config, 2, 5, &device);
    b.actions = Tensor::<2>::zeros([2, 30], &device);
    let err = training_loss(&model, &config, &b, &mut ChaCha8Rng::seed_from_u64(0))
        .unwrap_err()
        .to_string();
    assert!(err.contains("actions") && err.contains("[2, 31]"), "{err}");
    let mut b = batch(&config, 2, 5, &device);
    b.affordance = Some(Tensor::<2>::ones([2, 64], &device).slice_fill([1..2, 3..4], 1.5));
    let err = training_loss(&model, &config, &b, &mut ChaCha8Rng::seed_from_u64(0))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("affordance[1][3]") && err.contains("1.5") && err.contains("[0, 1]"),
        "{err}"
    );
    let mut b = batch(&config, 2, 5, &device);
    b.observation.views = Tensor::<5>::zeros([2, 2, 3, 16, 16], &device);
    let err = model.encode(&b.observation).unwrap_err().to_string();
    assert!(err.contains("views"), "{err}");
    // The paper config names no weights folder: the error says which field to set.
    let err = OdgModel::try_new(&OdgModelConfig::paper(), &device)
        .unwrap_err()
        .to_string();
    assert!(err.contains("weights_dir"), "{err}");
}

/// The tiny config with the tiny random Qwen3-VL of `tests/fixtures/qwen3_vl_tiny_odg` as its
/// encoder (all 3 text layers' outputs as conditioning; three 16-px views = 3 × 4 image tokens).
fn qwen3_vl_config(trainable: bool) -> OdgModelConfig {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/qwen3_vl_tiny_odg");
    let arch = encoder::qwen3_vl::Qwen3VlArch::from_file(&dir.join("config.json")).unwrap();
    let mut q = arch.to_model_config(3, Some(dir));
    q.num_views = 3;
    q.image_size = 16;
    q.max_text_tokens = 16;
    q.trainable = trainable;
    let mut config = OdgModelConfig::tiny_for_tests();
    config.encoder = EncoderConfig::Qwen3Vl(q);
    config
}

/// [`batch`]'s points, views, actions and labels, with Qwen3-VL prompts of two instructions.
fn qwen3_vl_batch(config: &OdgModelConfig, model: &OdgModel, device: &Device) -> TrainingBatch {
    let minilm = batch(&OdgModelConfig::tiny_for_tests(), 2, 9, device);
    let prompt = model.prompter(config).unwrap().prompt(&[
        "hand over the knife",
        "pour the tea from the kettle by the handle",
    ]);
    assert_ne!(prompt.input_ids[0].len(), 0);
    assert!(!prompt.valid[0][0], "the shorter prompt is left-padded");
    TrainingBatch {
        observation: Observation::with_prompt(
            minilm.observation.points,
            minilm.observation.views,
            prompt,
        ),
        ..minilm
    }
}

fn without_gradient(model: &OdgModel, grads: &burn::tensor::Gradients) -> (usize, Vec<String>) {
    let mut check = GradientCheck {
        grads,
        checked: 0,
        without_gradient: vec![],
        path: vec![],
    };
    model.visit(&mut check);
    (check.checked, check.without_gradient)
}

#[test]
fn qwen3_vl_odg_model_trains_samples_and_round_trips() {
    let device = Device::flex().autodiff();
    device.seed(21);
    let config = qwen3_vl_config(true);
    let model = OdgModel::try_new(&config, &device).unwrap();
    assert!(model.encoder.is_none() && model.qwen3_vl.is_some());
    let qbatch = qwen3_vl_batch(&config, &model, &device);
    let encoded = model.encode(&qbatch.observation).unwrap();
    assert_eq!(encoded.conditioning.hidden_states.len(), 3);
    let s = qbatch
        .observation
        .qwen3_vl_prompt
        .as_ref()
        .unwrap()
        .input_ids[0]
        .len();
    assert_eq!(encoded.conditioning.hidden_states[0].dims(), [2, s, 64]);

    // Trainable backbone: the flow + affordance loss reaches every parameter, Qwen3-VL's too.
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let loss = training_loss(&model, &config, &qbatch, &mut rng).unwrap();
    let grads = loss.total.backward();
    let (checked, missing) = without_gradient(&model, &grads);
    assert!(checked > 100, "visited only {checked} parameters");
    assert!(
        missing.is_empty(),
        "parameters without gradient: {missing:#?}"
    );

    // Frozen backbone: no gradient reaches it, the rest still trains.
    let frozen_config = qwen3_vl_config(false);
    let frozen = OdgModel::try_new(&frozen_config, &device).unwrap();
    let loss = training_loss(&frozen, &frozen_config, &qbatch, &mut rng).unwrap();
    let grads = loss.total.backward();
    let (_, missing) = without_gradient(&frozen, &grads);
    assert!(!missing.is_empty());
    assert!(
        missing.iter().all(|p| p.starts_with("qwen3_vl.")),
        "non-backbone parameters without gradient: {missing:#?}"
    );

    // An Euler sample, then save + reload: the same samples.
    let norm = ActionNormalizer {
        mean: vec![0.1; 31],
        std: vec![1.5; 31],
    };
    let obs = qbatch.observation.clone().without_autodiff();
    let plain = Device::flex();
    let inference = model.valid();
    let a = sample_actions(&inference, &obs, &norm, 4, 3).unwrap();
    assert_eq!((a.len(), a[0].len()), (2, 31));
    assert!(a.iter().flatten().all(|v| v.is_finite()));
    let dir = std::env::temp_dir().join(format!("odg-model-qwen-ckpt-{}", std::process::id()));
    let checkpoint = Checkpoint {
        config: config.clone(),
        action_normalizer: norm,
    };
    checkpoint.save(&inference, &dir).unwrap();
    let (meta, loaded) = Checkpoint::load(&dir, &plain).unwrap();
    assert_eq!(meta, checkpoint);
    let b = sample_actions(&loaded, &obs, &meta.action_normalizer, 4, 3).unwrap();
    let worst = a
        .iter()
        .flatten()
        .zip(b.iter().flatten())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-6, "reloaded model samples differ by {worst}");
    std::fs::remove_dir_all(&dir).ok();

    // A MiniLM observation is refused by name.
    let minilm = batch(&OdgModelConfig::tiny_for_tests(), 2, 9, &plain);
    let err = loaded.encode(&minilm.observation).unwrap_err().to_string();
    assert!(err.contains("qwen3_vl_prompt"), "{err}");
}

#[test]
fn qwen3_vl_parameter_count_from_the_config_matches_the_loaded_backbone() {
    // The formula that sizes the 4B paper model, checked on a real (tiny) Qwen3-VL.
    let device = Device::flex();
    for trainable in [false, true] {
        let config = qwen3_vl_config(trainable);
        let model = OdgModel::try_new(&config, &device).unwrap();
        let backbone = model.qwen3_vl.as_ref().unwrap().num_params();
        let count = config.param_count();
        let (expected, other) = if trainable {
            (count.encoder_trainable, count.encoder_frozen)
        } else {
            (count.encoder_frozen, count.encoder_trainable)
        };
        assert_eq!(backbone, expected, "trainable {trainable}");
        assert_eq!(other, 0);
        assert_eq!(
            model.num_params(),
            backbone + count.pointnet + count.dit + count.affordance
        );
    }
}
