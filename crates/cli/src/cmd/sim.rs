//! `opendexgrasp sim` (being written; see the issue tracker).

/// Flags of `sim`.
#[derive(clap::Args, Debug)]
pub struct Args {}

pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`sim` is not built yet in this checkout")
}
