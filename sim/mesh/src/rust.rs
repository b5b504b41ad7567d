//! A mesh as Rust source that firmware can `include!`: the one generator,
//! used by `glisten-sim convert` and by the build scripts of `firmware/` and
//! `boards/`.
//!
//! The output defines `POSITIONS`, `NORMALS` and `TRIANGLES` as `pub static`
//! arrays, with fully qualified paths (it needs no `use`), and a
//! `pub const MESH: glisten::Mesh<'static>` built with `Mesh::new` in a
//! `match`, so a mesh that does not validate fails to compile (the largest,
//! 65,536 vertices, compiles too: the const allows the lint
//! `long_running_const_eval`):
//!
//! ```text
//! mod teapot {
//!     include!("teapot.rs");
//! }
//! let mesh = teapot::MESH;
//! ```

use std::fmt::Write as _;

use crate::OwnedMesh;

/// The Rust source for `mesh`, after a header comment: each line of
/// `header` as a `//` line, then a blank line.
pub fn rust_source(mesh: &OwnedMesh, header: &str) -> String {
    let (v, t) = (mesh.positions.len(), mesh.triangles.len());
    let mut out = String::new();
    for line in header.lines() {
        let _ = writeln!(out, "// {line}");
    }
    let _ = writeln!(out);
    let _ = writeln!(out, "/// Vertex positions (16.16 bits).");
    let _ = writeln!(out, "pub static POSITIONS: [glisten::math::Vec3; {v}] = [");
    for p in &mesh.positions {
        let [x, y, z] = p.to_bits();
        let _ = writeln!(out, "    glisten::math::Vec3::from_bits({x}, {y}, {z}),");
    }
    let _ = writeln!(out, "];\n");
    let _ = writeln!(out, "/// Unit vertex normals (Q1.14).");
    let _ = writeln!(out, "pub static NORMALS: [glisten::math::Normal; {v}] = [");
    for n in &mesh.normals {
        let _ = writeln!(
            out,
            "    glisten::math::Normal::from_bits({}, {}, {}),",
            n.x, n.y, n.z
        );
    }
    let _ = writeln!(out, "];\n");
    let _ = writeln!(out, "/// Triangles (vertex indices, counter-clockwise).");
    let _ = writeln!(out, "pub static TRIANGLES: [[u16; 3]; {t}] = [");
    for [a, b, c] in &mesh.triangles {
        let _ = writeln!(out, "    [{a}, {b}, {c}],");
    }
    let _ = writeln!(out, "];\n");
    let _ = writeln!(
        out,
        "/// The mesh, validated when it is compiled (a big mesh takes more\n\
         /// steps of constant evaluation than the compiler's default patience).\n\
         #[allow(long_running_const_eval)]\n\
         pub const MESH: glisten::Mesh<'static> =\n    \
         match glisten::Mesh::new(&POSITIONS, &NORMALS, &TRIANGLES) {{\n        \
         Ok(mesh) => mesh,\n        \
         Err(_) => panic!(\"invalid mesh data\"),\n    \
         }};"
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_comes_first_and_every_array_is_written() {
        let mesh = OwnedMesh::uv_sphere(4, 3).unwrap();
        let source = rust_source(&mesh, "Made by a test.\nSecond line.");
        assert!(source.starts_with("// Made by a test.\n// Second line.\n\n/// Vertex"));
        let v = mesh.positions.len();
        let t = mesh.triangles.len();
        assert!(source.contains(&format!("POSITIONS: [glisten::math::Vec3; {v}]")));
        assert!(source.contains(&format!("NORMALS: [glisten::math::Normal; {v}]")));
        assert!(source.contains(&format!("TRIANGLES: [[u16; 3]; {t}]")));
        assert!(source.contains("pub const MESH: glisten::Mesh<'static>"));
        assert_eq!(source.matches("from_bits(").count(), 2 * v);
    }
}
