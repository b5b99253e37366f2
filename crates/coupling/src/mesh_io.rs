//! Triangle meshes from OBJ (`v` and `f` lines; polygons fanned into triangles) and STL (binary
//! or ASCII; coincident vertices merged), so that a body can be any closed surface.

use std::collections::HashMap;
use std::path::Path;

/// A triangle mesh: vertices (m) and triangles (vertex indices).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub vertices: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
}

/// Read an `.obj` or `.stl` file (by extension); the error names the file and the line.
pub fn read(path: &Path) -> Result<Mesh, String> {
    let ext = path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read mesh {}: {e}", path.display()))?;
    let mesh = match ext.as_deref() {
        Some("obj") => obj(&String::from_utf8_lossy(&bytes)).map_err(|e| format!("{}: {e}", path.display()))?,
        Some("stl") => stl(&bytes).map_err(|e| format!("{}: {e}", path.display()))?,
        _ => return Err(format!("mesh {}: the file must end in .obj or .stl", path.display())),
    };
    if mesh.triangles.is_empty() {
        return Err(format!("mesh {} has no triangles", path.display()));
    }
    Ok(mesh)
}

/// Wavefront OBJ text.
pub fn obj(text: &str) -> Result<Mesh, String> {
    let mut m = Mesh::default();
    for (n, line) in text.lines().enumerate() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let v: Result<Vec<f64>, _> = it.take(3).map(str::parse).collect();
                match v {
                    Ok(v) if v.len() == 3 => m.vertices.push([v[0], v[1], v[2]]),
                    _ => return Err(format!("line {}: a vertex needs three numbers", n + 1)),
                }
            }
            Some("f") => {
                let idx: Result<Vec<u32>, String> = it
                    .map(|tok| {
                        let first = tok.split('/').next().unwrap_or("");
                        let i: i64 = first.parse().map_err(|_| format!("line {}: bad face index {tok:?}", n + 1))?;
                        let nv = m.vertices.len() as i64;
                        let k = if i < 0 { nv + i } else { i - 1 };
                        if k < 0 || k >= nv {
                            return Err(format!("line {}: face index {i} out of range (1..{nv})", n + 1));
                        }
                        Ok(k as u32)
                    })
                    .collect();
                let idx = idx?;
                if idx.len() < 3 {
                    return Err(format!("line {}: a face needs at least three vertices", n + 1));
                }
                for k in 1..idx.len() - 1 {
                    m.triangles.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Ok(m)
}

/// STL, binary or ASCII.
pub fn stl(bytes: &[u8]) -> Result<Mesh, String> {
    let ascii = bytes.starts_with(b"solid") && std::str::from_utf8(bytes).is_ok_and(|t| t.contains("facet"));
    let mut tris: Vec<[[f64; 3]; 3]> = Vec::new();
    if ascii {
        let text = std::str::from_utf8(bytes).unwrap();
        let mut corner = Vec::new();
        for (n, line) in text.lines().enumerate() {
            let mut it = line.split_whitespace();
            if it.next() == Some("vertex") {
                let v: Result<Vec<f64>, _> = it.take(3).map(str::parse).collect();
                match v {
                    Ok(v) if v.len() == 3 => corner.push([v[0], v[1], v[2]]),
                    _ => return Err(format!("line {}: a vertex needs three numbers", n + 1)),
                }
                if corner.len() == 3 {
                    tris.push([corner[0], corner[1], corner[2]]);
                    corner.clear();
                }
            }
        }
    } else {
        if bytes.len() < 84 {
            return Err("binary STL shorter than its header".into());
        }
        let n = u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as usize;
        if bytes.len() < 84 + 50 * n {
            return Err(format!("binary STL announces {n} triangles but holds {}", (bytes.len() - 84) / 50));
        }
        for t in 0..n {
            let base = 84 + 50 * t + 12;
            let f = |k: usize| f32::from_le_bytes(bytes[base + 4 * k..base + 4 * k + 4].try_into().unwrap()) as f64;
            tris.push([[f(0), f(1), f(2)], [f(3), f(4), f(5)], [f(6), f(7), f(8)]]);
        }
    }
    let mut index: HashMap<[u64; 3], u32> = HashMap::new();
    let mut m = Mesh::default();
    for t in tris {
        let mut tri = [0u32; 3];
        for (k, v) in t.iter().enumerate() {
            let key = v.map(f64::to_bits);
            tri[k] = *index.entry(key).or_insert_with(|| {
                m.vertices.push(*v);
                (m.vertices.len() - 1) as u32
            });
        }
        m.triangles.push(tri);
    }
    Ok(m)
}
