//! Development check: `cargo run -p odg-dexgraspbench --example npy_roundtrip -- IN.npy OUT.npy`
//! reads a DexGraspBench grasp `.npy`, prints it, and writes it back (to load with NumPy:
//! `python scripts/dexgraspbench_npy_fixture.py --check OUT.npy`).
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let g = odg_dexgraspbench::npy::GraspNpy::try_read(std::path::Path::new(&a[1]))
        .unwrap_or_else(|e| panic!("{e}"));
    println!("{g:?}");
    g.write(std::path::Path::new(&a[2]))
        .unwrap_or_else(|e| panic!("{e}"));
}
