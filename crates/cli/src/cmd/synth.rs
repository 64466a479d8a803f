//! `opendexgrasp synth` (being written; see the issue tracker).

/// Flags of `synth`.
#[derive(clap::Args, Debug)]
pub struct Args {}

pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`synth` is not built yet in this checkout")
}
