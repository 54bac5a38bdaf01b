//! Preset files: presets that all build, or one line of error naming the file.
#![no_main]

use libfuzzer_sys::fuzz_target;
use ris_lab::core::Presets;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match Presets::parse(text, "fuzz.toml") {
        Ok(p) => {
            for preset in p.all() {
                preset.spec.build().expect("a parsed preset builds");
            }
        }
        Err(e) => {
            let msg = e.to_string();
            assert!(!msg.contains('\n'), "{msg}");
        }
    }
});
