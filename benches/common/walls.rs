//! The wall variants of `cases/dambreak-3d.toml` that the mDBC benches compare: `layers` of
//! wall particles, `boundary` = "dbc" or "mdbc", `extra` more formulation lines.

use debris_sph::case::Case;
use std::path::Path;

pub fn variant(layers: u32, boundary: &str, extra: &str) -> Case {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/dambreak-3d.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let text =
        text.replacen("layers = 1\n", &format!("layers = {layers}\n"), 1).replace("delta = 0.1\n", &format!("delta = 0.1\nboundary = \"{boundary}\"\n{extra}"));
    Case::from_text(&text, "dambreak-3d variant").unwrap()
}
