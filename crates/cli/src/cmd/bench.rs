//! `opendexgrasp bench` (being written; see the issue tracker).

/// Flags of `bench`.
#[derive(clap::Args, Debug)]
pub struct Args {}

pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`bench` is not built yet in this checkout")
}
