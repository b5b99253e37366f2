//! Replays the fuzz corpora: `tests/fuzz-corpus/` (grown by `cargo run --release --example
//! fuzz_cases`, one input per kind of error message) and `tests/fuzz-corpus-libfuzzer/` (the
//! cargo-fuzz target's corpus after a 10-minute run, minimised with `cargo fuzz cmin`: one input
//! per coverage feature). Every input must parse and validate to `Ok` or to an error value —
//! never a panic — and the refused ones must say what is wrong.

use debris_sph::case::Case;
use std::path::Path;

/// Parse and validate every file of `tests/<folder>`: (files, accepted, refused); a panic or an
/// error without a message fails the test.
fn replay(folder: &str) -> (usize, usize, usize) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = root.join("tests").join(folder);
    let mut files: Vec<_> = std::fs::read_dir(&dir).expect("the corpus folder").filter_map(|e| e.ok().map(|e| e.path())).collect();
    files.sort();
    let (mut accepted, mut refused) = (0, 0);
    for f in &files {
        let text = String::from_utf8_lossy(&std::fs::read(f).unwrap()).into_owned();
        let r = std::panic::catch_unwind(|| Case::from_text_in(&text, "corpus", Some(root.join("cases"))).map(|_| ()).map_err(|e| e.to_string()));
        match r {
            Ok(Ok(())) => accepted += 1,
            Ok(Err(msg)) => {
                assert!(msg.len() > 10, "{}: an error without a message: {msg:?}", f.display());
                refused += 1;
            }
            Err(_) => panic!("{} makes case parsing panic", f.display()),
        }
    }
    println!("{folder}: {} inputs, {accepted} accepted, {refused} refused", files.len());
    (files.len(), accepted, refused)
}

#[test]
fn every_corpus_input_is_accepted_or_refused_without_a_panic() {
    let (files, accepted, refused) = replay("fuzz-corpus");
    assert!(files >= 50, "the corpus has only {files} files");
    assert!(refused > accepted, "the corpus is meant to hold mostly bad inputs");
}

#[test]
fn every_libfuzzer_corpus_input_is_accepted_or_refused_without_a_panic() {
    let (files, _, _) = replay("fuzz-corpus-libfuzzer");
    assert!(files >= 1000, "the corpus has only {files} files");
}
