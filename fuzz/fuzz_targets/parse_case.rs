//! Case parsing and validation (`Case::from_text_in`) under libFuzzer: any input must give `Ok`
//! or an error, never a panic. Relative data paths resolve against the repository's `cases/`.
//! `scripts/fuzz.sh [seconds]` runs it (stable Rust, `--sanitizer none`).

#![no_main]

use debris_sph::case::Case;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let cases = Path::new(env!("CARGO_MANIFEST_DIR")).join("../cases");
    let _ = Case::from_text_in(&text, "fuzz", Some(cases));
});
