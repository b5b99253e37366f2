//! A mutation fuzzer for case parsing and validation (`Case::from_text_in`), on stable Rust.
//!
//! Seeds: every shipped case (`cases/*.toml`, `tests/data/*.toml`) and the kept corpus
//! (`tests/fuzz-corpus/`). Each input is a seed with 1–4 mutations: a byte replaced, a number
//! swapped for an extreme (0, −1, 1e−300, 1e300, nan, inf, 2⁶⁴, …), a line deleted, duplicated,
//! swapped or taken from another seed, a string replaced, an array shortened, the text cut. Parsing
//! and validation must return `Ok` or an error, never panic, and within a second. An input that
//! panics is written to `tests/fuzz-corpus/crash-<hash>.toml` and reported; an input whose error
//! message is of a kind not seen before joins the corpus (up to `CORPUS_MAX` files), so the corpus covers
//! the validator's messages. `tests/fuzz_corpus.rs` replays the corpus in CI.
//!
//! `cargo run --release --example fuzz_cases -- [minutes] [seed]` (defaults: 10 minutes, seed 1).
//! (The coverage-guided counterpart is the cargo-fuzz target `fuzz/fuzz_targets/parse_case.rs`,
//! which also runs on stable without a sanitizer: `scripts/fuzz.sh [seconds]`. This one needs no
//! libFuzzer and writes its finds to the kept corpus.)

use debris_sph::case::Case;
use std::collections::hash_map::DefaultHasher;
use std::collections::HashSet;
use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Most files the fuzzer adds to the corpus.
const CORPUS_MAX: usize = 150;

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        // xorshift64*
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545f4914f6cdd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const NUMBERS: &[&str] = &[
    "0",
    "-0",
    "-1",
    "1",
    "0.0",
    "-0.0",
    "1e-300",
    "1e300",
    "-1e300",
    "nan",
    "inf",
    "-inf",
    "+inf",
    "1e9",
    "4294967296",
    "18446744073709551616",
    "9223372036854775807",
    "-9223372036854775808",
    "0.5",
    "1e-9",
    "2.5e-5",
    "3",
    "[]",
    "\"x\"",
    "true",
];
const STRINGS: &[&str] =
    &["\"\"", "\"../../nonexistent.csv\"", "\"/dev/null\"", "\"\\u0000\"", "\"é\"", "\"mdbc\"", "\"dbc\"", "\"box\"", "\"mesh\"", "\"none\""];

fn mutate(rng: &mut Rng, text: &str, seeds: &[String]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    match rng.below(9) {
        0 if !text.is_empty() => {
            let mut b = text.as_bytes().to_vec();
            let i = rng.below(b.len());
            const BYTES: &[u8] = b" =[]{}\",.#\n0123456789-+eaz_";
            b[i] = BYTES[rng.below(BYTES.len())];
            return String::from_utf8_lossy(&b).into_owned();
        }
        1 => {
            // A number swapped for an extreme.
            let spans: Vec<(usize, usize)> = number_spans(text);
            if let Some(&(a, b)) = spans.get(rng.below(spans.len())) {
                return format!("{}{}{}", &text[..a], NUMBERS[rng.below(NUMBERS.len())], &text[b..]);
            }
        }
        2 if !lines.is_empty() => {
            lines.remove(rng.below(lines.len()));
        }
        3 if !lines.is_empty() => {
            let i = rng.below(lines.len());
            let l = lines[i].clone();
            lines.insert(rng.below(lines.len() + 1), l);
        }
        4 if lines.len() > 1 => {
            let (i, j) = (rng.below(lines.len()), rng.below(lines.len()));
            lines.swap(i, j);
        }
        5 => {
            let other = &seeds[rng.below(seeds.len())];
            let ol: Vec<&str> = other.lines().collect();
            if !ol.is_empty() {
                lines.insert(rng.below(lines.len() + 1), ol[rng.below(ol.len())].to_string());
            }
        }
        6 => {
            // A string value replaced.
            if let Some(a) = text.find('"') {
                if let Some(len) = text[a + 1..].find('"') {
                    return format!("{}{}{}", &text[..a], STRINGS[rng.below(STRINGS.len())], &text[a + len + 2..]);
                }
            }
        }
        7 => {
            // An array element dropped.
            if let Some(a) = text.find('[').filter(|&a| text[a..].starts_with("[ ") || text[a + 1..].starts_with(|c: char| c.is_ascii_digit() || c == '-')) {
                if let Some(c) = text[a..].find(',') {
                    return format!("{}[{}", &text[..a], &text[a + c + 1..]);
                }
            }
        }
        _ if !text.is_empty() => {
            let mut cut = rng.below(text.len());
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            return text[..cut].to_string();
        }
        _ => {}
    }
    lines.join("\n")
}

/// Byte ranges of the numbers in `text` (not inside names).
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = (b[i].is_ascii_digit() || b[i] == b'-') && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if starts {
            let s = i;
            i += 1;
            while i < b.len() && (b[i].is_ascii_digit() || b"._eE-+".contains(&b[i])) {
                i += 1;
            }
            out.push((s, i));
        } else {
            i += 1;
        }
    }
    out
}

/// The kind of an error message: the first words of its last line (a TOML parse error ends with
/// its description, after the quoted source line), numbers and quoted parts removed.
fn kind_of(message: &str) -> String {
    let last = message.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("");
    let mut s = String::new();
    let mut quoted = false;
    for c in last.chars() {
        if c == '\'' || c == '"' || c == '`' {
            quoted = !quoted;
        } else if !quoted && !c.is_ascii_digit() {
            s.push(c);
        }
    }
    s.split_whitespace().take(12).collect::<Vec<_>>().join(" ")
}

fn hash(s: &str) -> u64 {
    let mut h = DefaultHasher::new();
    s.hash(&mut h);
    h.finish()
}

fn toml_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir).map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect()).unwrap_or_default();
    v.retain(|p| p.extension().is_some_and(|e| e == "toml"));
    v.sort();
    v
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let minutes: f64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(10.0);
    let seed: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cases_dir = root.join("cases");
    let corpus_dir = root.join("tests/fuzz-corpus");
    std::fs::create_dir_all(&corpus_dir).expect("the corpus folder");
    let mut seeds: Vec<String> = Vec::new();
    for dir in [root.join("cases"), root.join("tests/data"), corpus_dir.clone()] {
        for p in toml_files(&dir) {
            seeds.push(std::fs::read_to_string(&p).unwrap_or_default());
        }
    }
    let mut corpus_files = toml_files(&corpus_dir).len();
    let mut kinds: HashSet<String> = HashSet::new();
    for s in &seeds {
        if let Err(e) = Case::from_text_in(s, "fuzz", Some(cases_dir.clone())) {
            kinds.insert(kind_of(&e.to_string()));
        }
    }
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if std::env::var_os("FUZZ_VERBOSE").is_some() {
            default_hook(info)
        }
    }));
    let mut rng = Rng(seed.wrapping_mul(0x9e3779b97f4a7c15) | 1);
    let (t0, limit) = (Instant::now(), Duration::from_secs_f64(minutes * 60.0));
    let (mut execs, mut ok, mut errors, mut crashes, mut slow) = (0u64, 0u64, 0u64, 0u64, 0u64);
    while t0.elapsed() < limit {
        let mut text = seeds[rng.below(seeds.len())].clone();
        for _ in 0..1 + rng.below(4) {
            text = mutate(&mut rng, &text, &seeds);
        }
        let t = Instant::now();
        let r = std::panic::catch_unwind(|| Case::from_text_in(&text, "fuzz", Some(cases_dir.clone())).map(|_| ()).map_err(|e| e.to_string()));
        execs += 1;
        if t.elapsed() > Duration::from_secs(1) {
            slow += 1;
            eprintln!("slow input ({:.1} s), kept as slow-{:016x}.toml", t.elapsed().as_secs_f64(), hash(&text));
            let _ = std::fs::write(corpus_dir.join(format!("slow-{:016x}.toml", hash(&text))), &text);
        }
        match r {
            Ok(Ok(())) => ok += 1,
            Ok(Err(msg)) => {
                errors += 1;
                let k = kind_of(&msg);
                if corpus_files < CORPUS_MAX && text.len() <= 4096 && kinds.insert(k) {
                    let _ = std::fs::write(corpus_dir.join(format!("{:016x}.toml", hash(&text))), &text);
                    corpus_files += 1;
                }
            }
            Err(_) => {
                crashes += 1;
                let path = corpus_dir.join(format!("crash-{:016x}.toml", hash(&text)));
                let _ = std::fs::write(&path, &text);
                eprintln!("PANIC: input kept as {}", path.display());
            }
        }
        if execs % 20000 == 0 {
            eprintln!("{execs} inputs, {:.0} s: {ok} accepted, {errors} refused, {crashes} panics, {} message kinds", t0.elapsed().as_secs_f64(), kinds.len());
        }
    }
    println!(
        "{execs} inputs in {:.0} s ({:.0}/s): {ok} accepted, {errors} refused with an error, {crashes} panics, {slow} slower than 1 s; {} kinds of error message; corpus {corpus_files} files",
        t0.elapsed().as_secs_f64(),
        execs as f64 / t0.elapsed().as_secs_f64(),
        kinds.len()
    );
    if crashes > 0 {
        std::process::exit(1);
    }
}
