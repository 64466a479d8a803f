//! Latency of `Generator::generate` for 10 grasps (32 Euler steps) with the default CPU
//! configuration. The weights are freshly initialised (no trained default model exists yet):
//! latency does not depend on their values. Prints one JSON line.
//!
//! `cargo run --release -p odg-infer --example latency -- [repeats]`

use std::time::Instant;

use burn::prelude::*;
use odg_model::config::OdgModelConfig;
use odg_model::data::ActionNormalizer;
use odg_model::model::OdgModel;
use odg_model::training::Checkpoint;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let repeats: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(3);
    let config = OdgModelConfig::default();
    let device = Device::flex();
    device.seed(0);
    let model = OdgModel::try_new(&config, &device)?;
    let dir = std::env::temp_dir().join(format!("odg-latency-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    odg_train::params::save_safetensors(
        &dir.join(odg_train::checkpoint::WEIGHTS_FILE),
        &odg_train::params::snapshot(&model),
        None,
    )?;
    let meta = Checkpoint {
        config: config.clone(),
        action_normalizer: ActionNormalizer::identity(config.action_dim),
    };
    std::fs::write(
        dir.join(odg_train::checkpoint::META_FILE),
        serde_json::to_string(&meta)?,
    )?;
    let generator = odg_infer::Generator::load(&dir)?;
    let object = odg_infer::ObjectInput::from_pool("mug/000", generator.num_points())?;
    let views = odg_infer::render_views(&object, generator.view_size_px())?;
    let mut times = Vec::new();
    for r in 0..=repeats {
        let t = Instant::now();
        let out = generator.generate(&object, &views, "pour water from the mug", 10, r as u64)?;
        assert_eq!(out.actions.len(), 10);
        if r > 0 {
            times.push(t.elapsed().as_secs_f64());
        }
    }
    times.sort_by(f64::total_cmp);
    println!(
        "{{\"grasps\": 10, \"euler_steps\": {}, \"trainable_params\": {}, \"median_s\": {:.4}, \"min_s\": {:.4}, \"repeats\": {}}}",
        config.flow.num_euler_steps,
        model.num_params(),
        times[times.len() / 2],
        times[0],
        times.len()
    );
    std::fs::remove_dir_all(&dir).ok();
    Ok(())
}
