//! A run configuration (TOML text) is validated without panicking: any
//! input either builds or is refused with an error message.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(doc) = text.parse::<toml::Table>() else {
        return;
    };
    if let Err(e) = hil_engine::config::build(doc) {
        assert!(!e.to_string().is_empty());
    }
});
