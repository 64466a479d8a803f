//! `opendexgrasp peer` (being written; see the issue tracker).

/// Flags of `peer`.
#[derive(clap::Args, Debug)]
pub struct Args {}

pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`peer` is not built yet in this checkout")
}
