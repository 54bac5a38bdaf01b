//! Scene files: a valid scene, or one line of error naming the file.
#![no_main]

use libfuzzer_sys::fuzz_target;
use ris_lab::core::scene::Scene;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match Scene::from_toml(text, "fuzz.toml") {
        Ok(s) => s.validate().expect("a parsed scene is valid"),
        Err(e) => {
            let msg = e.to_string();
            assert!(!msg.contains('\n'), "{msg}");
        }
    }
});
