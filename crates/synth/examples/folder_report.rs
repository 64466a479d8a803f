//! `opendexgrasp synth report` without the CLI binary: `cargo run --release -p odg-synth
//! --example folder_report -- DIR` prints the folder's per-category figures as JSON.
fn main() {
    let dir = std::env::args().nth(1).expect("usage: folder_report DIR");
    let report = odg_synth::report::try_report(std::path::Path::new(&dir)).expect("report");
    println!(
        "{}",
        serde_json::to_string_pretty(&report).expect("plain data")
    );
}
