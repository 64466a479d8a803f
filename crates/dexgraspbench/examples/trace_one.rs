//! Development check: `cargo run -p odg-dexgraspbench --example trace_one -- <data dir> <id suffix>` prints the
//! object pose after each stage of one grasp (to compare with DexGraspBench's own code step by step).
use odg_dexgraspbench::{Evaluator, ObjectAssets, PeerData, ProtocolConfig, scene::DgbScene};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let data = PeerData::try_load(std::path::Path::new(&a[1])).expect("data");
    let g = data
        .grasps
        .iter()
        .find(|g| g.id.ends_with(&a[2]))
        .expect("grasp");
    let cfg = ProtocolConfig::default();
    let assets = ObjectAssets::try_load(&g.obj_path, cfg.piece_order).expect("object");
    let scene = DgbScene::try_build(&data.hand_xml, &assets, g.obj_scale, &cfg).expect("scene");
    let m = scene.model();
    println!(
        "mass {:?} ngeom {} dens {:?}",
        scene.object_mass_kg,
        m.ffi().ngeom,
        scene.object_density
    );
    if let Ok(p) = std::env::var("SAVE_MJB") {
        m.save_to_file(&p).expect("save");
    }
    for (k, v) in Evaluator::new(&scene, &cfg)
        .trace(g)
        .expect("MuJoCo rollout")
    {
        println!("{k} {v:?}");
    }
}
