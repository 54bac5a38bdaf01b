//! `ris-lab presets`: the shipped presets, one line each.

use anyhow::Result;
use clap::Args;
use ris_lab::core::Presets;

/// List presets.
#[derive(Debug, Args)]
pub struct PresetsArgs {
    /// Also list the presets of this file.
    #[arg(long, value_name = "PATH")]
    pub preset_file: Option<std::path::PathBuf>,
    /// Print the presets as TOML (a starting point for your own preset file).
    #[arg(long)]
    pub toml: bool,
}

pub fn run(args: &PresetsArgs) -> Result<()> {
    let mut presets = Presets::builtin()?;
    if let Some(p) = &args.preset_file {
        presets.extend(Presets::from_file(p)?);
    }
    if args.toml {
        print!("{}", Presets::to_toml(presets.all())?);
        return Ok(());
    }
    let width = presets
        .all()
        .iter()
        .map(|p| p.name.len())
        .max()
        .unwrap_or(0);
    for p in presets.all() {
        println!("{:width$}  {}", p.name, p.description);
    }
    Ok(())
}
