//! `opendexgrasp objects` (being written; see the issue tracker).

/// Flags of `objects`.
#[derive(clap::Args, Debug)]
pub struct Args {}

pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`objects` is not built yet in this checkout")
}
