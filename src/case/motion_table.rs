//! Tables of a case (motions, reference data): time (s) then a value, one row per line;
//! separated by commas, semicolons, tabs or spaces; lines starting with `#` and a first line of
//! column names are skipped. The DualSPHysics motion files (`#Time;Degrees` then tab-separated
//! rows) read as they are.

use std::path::Path;

/// (times, values) of the motion table at `path` (its first two columns); an error names the
/// file and the line.
pub fn read(path: &Path) -> Result<(Vec<f64>, Vec<f64>), String> {
    Ok(read_columns(path, [0, 1], "motion table")?.into_iter().unzip())
}

/// The rows (t, value) of columns `columns` (counted from 0) of the table at `path`; `what`
/// names the table in errors, which name the file and the line. Values must be finite.
pub fn read_columns(path: &Path, columns: [usize; 2], what: &str) -> Result<Vec<(f64, f64)>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {what} {}: {e}", path.display()))?;
    let mut rows = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cols: Vec<&str> = line.split(|c: char| c == ',' || c == ';' || c.is_whitespace()).filter(|s| !s.is_empty()).collect();
        let get = |k: usize| cols.get(k).and_then(|c| c.parse::<f64>().ok()).filter(|v| v.is_finite());
        match (get(columns[0]), get(columns[1])) {
            (Some(t), Some(v)) => rows.push((t, v)),
            _ if rows.is_empty() && cols.iter().any(|c| c.parse::<f64>().is_err()) => continue, // a header line
            _ => {
                return Err(format!(
                    "{}, line {}: expected finite numbers in columns {} and {} (t, value; counted from 0), got {line:?}",
                    path.display(),
                    n + 1,
                    columns[0],
                    columns[1]
                ))
            }
        }
    }
    Ok(rows)
}
