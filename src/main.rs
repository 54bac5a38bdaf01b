//! ris-lab command line. No subcommand opens the desktop app.

mod cli;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// A laboratory for importance resampling (SIR / RIS, Talbot, Cline & Egbert, EGSR 2005).
#[derive(Debug, Parser)]
#[command(name = "ris-lab", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Draw SIR outputs and compare their histogram with the exact density and the target.
    Sample(cli::sample::SampleArgs),
    /// Estimate ∫f by uniform MC, importance sampling, RIS and streaming RIS.
    Integrate(cli::integrate::IntegrateArgs),
    /// Measure variance and cost against M, fit the models, find the best M.
    Tradeoff(cli::tradeoff::TradeoffArgs),
    /// Flatland direct lighting: IS vs RIS per receiver pixel against the exact reference.
    Scene(cli::scene::SceneArgs),
    /// Open the desktop app (also what `ris-lab` alone does).
    #[cfg(feature = "gui")]
    Gui(cli::gui::GuiArgs),
    /// Render a view of the app to PNG without a window.
    #[cfg(feature = "gui")]
    Export(cli::export::ExportArgs),
    /// Run the battery of extreme cases; exit code 0 only if all pass.
    Stability(cli::stability::StabilityArgs),
    /// List the shipped presets.
    Presets(cli::presets::PresetsArgs),
    /// Measure candidates per second and memory (run with a release build).
    Bench(cli::bench::BenchArgs),
    #[command(hide = true)]
    BenchMemoryChild(cli::bench::MemoryChildArgs),
}

/// Without `XDG_RUNTIME_DIR` (a headless session, CI), Mesa's Vulkan device-select layer probes
/// for a Wayland display and libwayland prints `error: XDG_RUNTIME_DIR is invalid …` twice on
/// stderr, which would break the promise of one `error:` line. The layer only reorders adapters
/// (the headless renderer picks its own), so it is switched off there. This runs first, while
/// the process has one thread, which is what makes changing the environment sound.
fn quiet_display_probe() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none()
        && std::env::var_os("NODEVICE_SELECT").is_none()
    {
        // SAFETY: no other thread exists yet (nothing has been spawned before `main` runs this).
        unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
    }
}

fn main() -> ExitCode {
    quiet_display_probe();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage_error(e),
    };
    let result = match &cli.command {
        Some(Command::Sample(a)) => cli::sample::run(a),
        Some(Command::Presets(a)) => cli::presets::run(a),
        Some(Command::Stability(a)) => cli::stability::run(a),
        Some(Command::Integrate(a)) => cli::integrate::run(a),
        Some(Command::Tradeoff(a)) => cli::tradeoff::run(a),
        Some(Command::Scene(a)) => cli::scene::run(a),
        Some(Command::Bench(a)) => cli::bench::run(a),
        Some(Command::BenchMemoryChild(a)) => cli::bench::memory_child(a),
        #[cfg(feature = "gui")]
        Some(Command::Gui(a)) => cli::gui::run(a),
        #[cfg(feature = "gui")]
        Some(Command::Export(a)) => cli::export::run(a),
        #[cfg(feature = "gui")]
        None => cli::gui::run(&cli::gui::GuiArgs::default()),
        #[cfg(not(feature = "gui"))]
        None => {
            use clap::CommandFactory;
            let _ = Cli::command().print_help();
            Ok(())
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(cli::exit_code(&e))
        }
    }
}

/// Help and version are printed as clap prints them (exit 0); a value that a flag refuses is
/// one `error:` line (exit 2), and so is every other usage error.
/// The most characters of clap's line a usage error echoes (the line may quote the user's text).
const USAGE_LINE: usize = 200;

fn usage_error(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    match e.kind() {
        ErrorKind::ValueValidation | ErrorKind::InvalidValue => {
            eprintln!("{}", refusal_line(&e));
            ExitCode::from(2)
        }
        _ if e.use_stderr() => {
            // Any other usage error is clap's first line too (an unknown flag, a missing
            // one), the user's text in it shortened, and where to look.
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("error: invalid usage");
            let first = first.trim_end();
            match first.char_indices().nth(USAGE_LINE) {
                None => eprintln!("{first} (see --help)"),
                Some((cut, _)) => eprintln!("{}… (see --help)", &first[..cut]),
            }
            ExitCode::from(2)
        }
        _ => {
            let _ = e.print();
            ExitCode::SUCCESS
        }
    }
}

/// The one line of a refused value: clap's own first line, with the value it echoes
/// shortened as every echo of user text is (a value of 10 000 characters stays a short line).
fn refusal_line(e: &clap::Error) -> String {
    use clap::error::{ContextKind, ContextValue};
    let context = |kind| match e.get(kind) {
        Some(ContextValue::String(s)) => Some(s.clone()),
        _ => None,
    };
    let (Some(value), Some(arg)) = (
        context(ContextKind::InvalidValue),
        context(ContextKind::InvalidArg),
    ) else {
        let text = e.render().to_string();
        return text
            .lines()
            .next()
            .unwrap_or("error: invalid value")
            .to_string();
    };
    let choices = match e.get(ContextKind::ValidValue) {
        Some(ContextValue::Strings(valid)) if !valid.is_empty() => Some(valid.join(", ")),
        _ => None,
    };
    // An option given last without its value.
    if value.is_empty() && std::error::Error::source(e).is_none() {
        return match choices {
            Some(c) => format!("error: '{arg}' needs a value: one of {c}"),
            None => format!("error: '{arg}' needs a value"),
        };
    }
    let value = ris_lab::core::text::shorten(&value);
    // A value outside a fixed set of choices: say the choices.
    if let Some(valid) = choices {
        return format!("error: invalid value '{value}' for '{arg}': expected one of {valid}");
    }
    match std::error::Error::source(e) {
        Some(why) => format!("error: invalid value '{value}' for '{arg}': {why}"),
        None => {
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("error: invalid value");
            format!(
                "error: invalid value '{value}' for '{arg}'{}",
                first
                    .rsplit_once("':")
                    .map(|(_, r)| format!(":{r}"))
                    .unwrap_or_default()
            )
        }
    }
}

/// `ris-lab sample | head` closes our stdout early: that is not an error.
fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}
