//! Development driver: `cargo run -p odg-dexgraspbench --example peer_eval -- <data dir> [limit] [per_direction]`.
//! Prints the agreement summary and each disagreement (the CLI `opendexgrasp peer eval` is the user-facing form).
use odg_dexgraspbench::{ApproachMode, PeerData, ProtocolConfig, RunOptions, compare_with_peer};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let data = PeerData::try_load(std::path::Path::new(&args[1])).expect("peer data");
    let limit: usize = args
        .get(2)
        .map(|s| s.parse().expect("limit"))
        .unwrap_or(usize::MAX);
    let mut cfg = ProtocolConfig::default();
    if args.get(3).is_some_and(|s| s == "per_direction") {
        cfg.approach = ApproachMode::PerDirection;
    }
    let idx = data.spread_sample(limit);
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
            "{} ours {} {:.5} {:.3} rej {} dir {:?} | peer {} {:.5} {:.3}",
            d.id,
            d.ours.success,
            d.ours.delta_pos_m,
            d.ours.delta_angle_deg,
            d.ours.rejected_for_penetration,
            d.ours.failed_direction,
            d.peer.success,
            d.peer.delta_pos_m,
            d.peer.delta_angle_deg
        );
    }
}
