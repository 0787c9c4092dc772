//! The extent of a collision mesh: the axis-aligned box of its (scaled) vertices in the mesh's
//! own frame, read from an STL file (binary or ASCII) or a Wavefront OBJ file. Only the vertices
//! matter for a bounding capsule, so no mesh library is needed; other formats (COLLADA .dae, ...)
//! are refused with their name.

use std::path::{Path, PathBuf};

/// Largest mesh file read (bytes): a collision mesh is a few MB at most; the bound keeps a wrong
/// path (a disk image, a device) from being read whole.
pub const MAX_MESH_BYTES: u64 = 256 << 20;

/// The smallest and largest vertex coordinates (m, the mesh frame, after `scale`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    pub min_m: [f64; 3],
    pub max_m: [f64; 3],
}

/// Where a URDF mesh `filename` is: an absolute path, a `file://` URI, or a path relative to the
/// URDF's folder `base_dir`. `package://` needs a ROS package path, which an FMU does not have.
pub fn mesh_path(filename: &str, base_dir: Option<&Path>) -> Result<PathBuf, String> {
    if filename.starts_with("package://") {
        return Err(format!(
            "mesh '{filename}': package:// paths need a ROS package path, which the FMU does \
             not have; give the mesh as a path relative to the URDF file or an absolute path"
        ));
    }
    let path = Path::new(filename.strip_prefix("file://").unwrap_or(filename));
    if path.is_absolute() {
        return Ok(path.to_path_buf());
    }
    match base_dir {
        Some(dir) => Ok(dir.join(path)),
        None => Err(format!(
            "mesh '{filename}': a relative path needs the URDF file's folder (the URDF was given \
             as text)"
        )),
    }
}

/// The bounds of the mesh at `path`, each vertex multiplied by `scale` per axis.
pub fn mesh_bounds(path: &Path, scale: [f64; 3]) -> Result<Bounds, String> {
    let name = path.display();
    let bytes = rigid_body::user_file::read_regular_bytes(path, MAX_MESH_BYTES, "MAX_MESH_BYTES")
        .map_err(|e| format!("mesh {name}: {e}"))?;
    let extension = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let mut bounds = Accumulator::new(scale);
    match extension.as_str() {
        "stl" => read_stl(&bytes, &mut bounds).map_err(|e| format!("mesh {name}: {e}"))?,
        "obj" => read_obj(&bytes, &mut bounds).map_err(|e| format!("mesh {name}: {e}"))?,
        other => {
            return Err(format!(
                "mesh {name}: format '.{other}' is not read (STL and OBJ are): convert it, or give \
                 the link a box, cylinder, sphere or capsule collision element"
            ));
        }
    }
    bounds
        .finish()
        .ok_or_else(|| format!("mesh {name}: no vertices"))
}

struct Accumulator {
    scale: [f64; 3],
    min: [f64; 3],
    max: [f64; 3],
    count: usize,
}

impl Accumulator {
    fn new(scale: [f64; 3]) -> Self {
        Self {
            scale,
            min: [f64::INFINITY; 3],
            max: [f64::NEG_INFINITY; 3],
            count: 0,
        }
    }

    fn add(&mut self, v: [f64; 3]) -> Result<(), String> {
        if !v.iter().all(|x| x.is_finite()) {
            return Err(format!("vertex {} is not finite: {v:?}", self.count + 1));
        }
        for (i, (x, s)) in v.iter().zip(self.scale).enumerate() {
            let x = x * s;
            self.min[i] = self.min[i].min(x);
            self.max[i] = self.max[i].max(x);
        }
        self.count += 1;
        Ok(())
    }

    fn finish(self) -> Option<Bounds> {
        (self.count > 0).then_some(Bounds {
            min_m: self.min,
            max_m: self.max,
        })
    }
}

/// Binary STL: an 80-byte header, a triangle count, 50 bytes per triangle (normal, three
/// vertices as f32, an attribute word). ASCII STL starts with "solid" and lists `vertex x y z`;
/// a binary header may start with "solid" too, so the size decides.
fn read_stl(bytes: &[u8], out: &mut Accumulator) -> Result<(), String> {
    if bytes.len() >= 84 {
        let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
        if 84 + 50 * count == bytes.len() as u64 {
            for triangle in bytes[84..].chunks_exact(50) {
                for k in 0..3 {
                    let at = 12 + 12 * k;
                    let f = |i: usize| {
                        let o = at + 4 * i;
                        f64::from(f32::from_le_bytes([
                            triangle[o],
                            triangle[o + 1],
                            triangle[o + 2],
                            triangle[o + 3],
                        ]))
                    };
                    out.add([f(0), f(1), f(2)])?;
                }
            }
            return Ok(());
        }
    }
    let text = std::str::from_utf8(bytes).map_err(
        |_| "neither a binary STL (its size does not match its triangle count) nor ASCII",
    )?;
    if !text.trim_start().starts_with("solid") {
        return Err(
            "neither a binary STL (its size does not match its triangle count) nor an \
                    ASCII one (no 'solid')"
                .into(),
        );
    }
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        if words.next() == Some("vertex") {
            out.add(three_numbers(words, n + 1)?)?;
        }
    }
    Ok(())
}

/// Wavefront OBJ: `v x y z [w]` lines.
fn read_obj(bytes: &[u8], out: &mut Accumulator) -> Result<(), String> {
    let text = std::str::from_utf8(bytes).map_err(|_| "not UTF-8 text")?;
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        if words.next() == Some("v") {
            out.add(three_numbers(words, n + 1)?)?;
        }
    }
    Ok(())
}

fn three_numbers<'a>(
    mut words: impl Iterator<Item = &'a str>,
    line: usize,
) -> Result<[f64; 3], String> {
    let mut v = [0.0; 3];
    for x in &mut v {
        *x = words
            .next()
            .and_then(|w| w.parse().ok())
            .ok_or_else(|| format!("line {line}: a vertex needs three numbers"))?;
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn binary_stl(triangles: &[[[f32; 3]; 3]]) -> Vec<u8> {
        let mut b = vec![0u8; 80];
        b[..5].copy_from_slice(b"solid"); // a binary header may start so
        b.extend((triangles.len() as u32).to_le_bytes());
        for t in triangles {
            b.extend([0u8; 12]);
            for v in t {
                for x in v {
                    b.extend(x.to_le_bytes());
                }
            }
            b.extend([0u8; 2]);
        }
        b
    }

    #[test]
    fn binary_and_ascii_stl_and_obj_give_the_scaled_vertex_box() {
        let dir = tempfile::tempdir().unwrap();
        let tri = [[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 2.0, -1.0]]];
        std::fs::write(dir.path().join("a.stl"), binary_stl(&tri)).unwrap();
        std::fs::write(
            dir.path().join("b.STL"),
            "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 2 -1\n  endloop\n endfacet\nendsolid x\n",
        )
        .unwrap();
        std::fs::write(
            dir.path().join("c.obj"),
            "# c\nv 0 0 0\nv 1 0 0\nv 0 2 -1\nf 1 2 3\n",
        )
        .unwrap();
        for f in ["a.stl", "b.STL", "c.obj"] {
            let b = mesh_bounds(&dir.path().join(f), [0.5, 1.0, 2.0]).unwrap();
            assert_eq!(b.min_m, [0.0, 0.0, -2.0], "{f}");
            assert_eq!(b.max_m, [0.5, 2.0, 0.0], "{f}");
        }
    }

    #[test]
    fn paths_and_bad_files_are_named() {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(
            mesh_path("m/l1.stl", Some(dir.path())).unwrap(),
            dir.path().join("m/l1.stl")
        );
        assert_eq!(
            mesh_path("file:///x/l1.stl", None).unwrap(),
            Path::new("/x/l1.stl")
        );
        assert!(
            mesh_path("package://p/l1.stl", Some(dir.path()))
                .unwrap_err()
                .contains("package://")
        );
        assert!(mesh_path("l1.stl", None).unwrap_err().contains("relative"));
        std::fs::write(dir.path().join("l1.dae"), "<COLLADA/>").unwrap();
        let e = mesh_bounds(&dir.path().join("l1.dae"), [1.0; 3]).unwrap_err();
        assert!(e.contains("l1.dae") && e.contains("'.dae'"), "{e}");
        std::fs::write(dir.path().join("short.stl"), [0u8; 90]).unwrap();
        let e = mesh_bounds(&dir.path().join("short.stl"), [1.0; 3]).unwrap_err();
        assert!(e.contains("short.stl") && e.contains("binary STL"), "{e}");
        std::fs::write(dir.path().join("empty.obj"), "# nothing\n").unwrap();
        assert!(
            mesh_bounds(&dir.path().join("empty.obj"), [1.0; 3])
                .unwrap_err()
                .contains("no vertices")
        );
        std::fs::write(dir.path().join("bad.obj"), "v 1 2\n").unwrap();
        assert!(
            mesh_bounds(&dir.path().join("bad.obj"), [1.0; 3])
                .unwrap_err()
                .contains("line 1")
        );
        let e = mesh_bounds(&dir.path().join("missing.stl"), [1.0; 3]).unwrap_err();
        assert!(e.contains("missing.stl"), "{e}");
    }
}
