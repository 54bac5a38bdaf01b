//! Opening the app in a window (wgpu first, OpenGL when no wgpu adapter can draw).

use super::RisLabApp;
use crate::core::Presets;

/// No display to open a window on: the command line reports it as a usage error (exit 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error(
    "no display found (DISPLAY and WAYLAND_DISPLAY are unset); use `ris-lab export --view \
     figure1 --out figure1.png` to render views to PNG headless"
)]
pub struct NoDisplay;

/// Opens the app in a window, on `preset` if given; [`NoDisplay`] without a display.
pub fn run_native(preset: Option<&str>) -> anyhow::Result<()> {
    let has_display = std::env::var_os("DISPLAY").is_some()
        || std::env::var_os("WAYLAND_DISPLAY").is_some()
        || cfg!(any(target_os = "windows", target_os = "macos"));
    if !has_display {
        return Err(NoDisplay.into());
    }
    let preset = preset.map(str::to_string);
    if let Some(name) = &preset {
        // Fail early, on the command line, for an unknown preset.
        Presets::builtin()?.get(name)?;
    }
    let options = |renderer| eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("ris-lab")
            .with_inner_size([1280.0, 800.0])
            .with_min_inner_size([640.0, 400.0]),
        persist_window: true,
        renderer,
        ..Default::default()
    };
    let creator = |preset: Option<String>| -> eframe::AppCreator<'static> {
        Box::new(move |cc| {
            let mut app = RisLabApp::new(cc);
            if let Some(name) = &preset {
                // The preset's complete state, not the persisted options (the name was
                // checked above).
                let _ = app.start_on_preset(name);
            }
            Ok(Box::new(app))
        })
    };
    // wgpu first; OpenGL (glow) when no wgpu adapter can draw to the window.
    match eframe::run_native(
        "ris-lab",
        options(eframe::Renderer::Wgpu),
        creator(preset.clone()),
    ) {
        Ok(()) => Ok(()),
        Err(wgpu_err) => {
            eprintln!("wgpu renderer unavailable ({wgpu_err}); trying OpenGL");
            eframe::run_native("ris-lab", options(eframe::Renderer::Glow), creator(preset))
                .map_err(|e| anyhow::anyhow!("cannot open the window: {e} (wgpu: {wgpu_err})"))
        }
    }
}
