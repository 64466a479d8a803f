//! Development driver: `cargo run -p odg-dexgraspbench --example peer_eval -- <data dir> [first N | id-substring] [per_direction]`.
//! Prints the agreement summary and every grasp's verdicts (the CLI `opendexgrasp peer eval` is the user-facing form).
use odg_dexgraspbench::{ApproachMode, PeerData, ProtocolConfig, RunOptions, compare_with_peer};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let data = PeerData::try_load(std::path::Path::new(&args[1])).expect("peer data");
    let sel = args.get(2).cloned().unwrap_or_default();
    let idx: Vec<usize> = match sel.parse::<usize>() {
        Ok(n) => data.spread_sample(n),
        Err(_) => (0..data.grasps.len())
            .filter(|&i| data.grasps[i].id.contains(&sel))
            .collect(),
    };
    let mut cfg = ProtocolConfig::default();
    if args.get(3).is_some_and(|s| s == "per_direction") {
        cfg.approach = ApproachMode::PerDirection;
    }
    if args.get(3).is_some_and(|s| s == "settled") {
        cfg.settled_stop = Some(Default::default());
    }
    let r = compare_with_peer(
        &data,
        &idx,
        &cfg,
        RunOptions {
            threads: None,
            progress: true,
        },
    )
    .expect("eval");
    println!("{:?}", r.confusion);
    println!(
        "agreement {:.4} ours {:.4} peer {:.4} dpos {:?} dang {:?} {:.2} grasps/s",
        r.agreement,
        r.ours_success_rate,
        r.peer_success_rate,
        r.mean_abs_delta_pos_diff_m,
        r.mean_abs_delta_angle_diff_deg,
        r.grasps_per_s
    );
    for d in &r.details {
        println!(
            "{} ours {} {:.7} {:.5} rej {} dir {:?} steps {} | peer {} {:.7} {:.5}",
            d.id,
            d.ours.success,
            d.ours.delta_pos_m,
            d.ours.delta_angle_deg,
            d.ours.rejected_for_penetration,
            d.ours.failed_direction,
            d.ours.steps,
            d.peer.success,
            d.peer.delta_pos_m,
            d.peer.delta_angle_deg
        );
    }
}
