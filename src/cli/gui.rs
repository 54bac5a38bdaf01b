//! `ris-lab gui` (and `ris-lab` alone): the desktop app.

use anyhow::Result;
use clap::Args;

/// Open the desktop app.
#[derive(Debug, Args, Default)]
pub struct GuiArgs {
    /// Start on this preset instead of the last session's.
    #[arg(long)]
    pub preset: Option<String>,
}

pub fn run(args: &GuiArgs) -> Result<()> {
    ris_lab::app::run_native(args.preset.as_deref())
}
