//! `opendexgrasp metrics` (being written; see the issue tracker).

/// Flags of `metrics`.
#[derive(clap::Args, Debug)]
pub struct Args {}

pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`metrics` is not built yet in this checkout")
}
