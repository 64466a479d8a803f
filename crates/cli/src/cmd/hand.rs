//! `opendexgrasp hand` (being written; see the issue tracker).

/// Flags of `hand`.
#[derive(clap::Args, Debug)]
pub struct Args {}

pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`hand` is not built yet in this checkout")
}
