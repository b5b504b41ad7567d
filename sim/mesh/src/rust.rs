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
//!
//! A mesh loaded with materials ([`crate::Loaded::materials`] not empty;
//! [`rust_source_with_materials`]) also gets, after `MESH`, one entry per
//! material range: `MATERIALS` (`glisten::setup::Material`s, as
//! [`crate::obj::material`] maps them), `RANGES` (each range's first and
//! one-past-last triangle in `TRIANGLES`) and `MESHES` (each range's
//! `glisten::Mesh` over all the positions and normals, validated when it
//! is compiled). Render them with `render_objects`, one `glisten::Object`
//! per entry with the `Shading` of `MATERIALS[k]` and one pose for all
//! (computed from `MESH`); its vertex buffer holds `MESHES.len() *
//! POSITIONS.len()` entries, since each object runs the vertex pass over
//! all the positions. Without materials the source is exactly what
//! [`rust_source`] writes.

use std::fmt::Write as _;

use crate::{MaterialRange, OwnedMesh};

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

/// The Rust source for `mesh` with its `materials` (the ranges of
/// [`crate::Loaded::materials`], covering the triangles in order): what
/// [`rust_source`] writes, then `MATERIALS`, `RANGES` and `MESHES` (see the
/// module documentation). A range without a material of the file's gets
/// the demo material, `glisten::setup::Material::PLASTIC`. No materials:
/// exactly [`rust_source`].
pub fn rust_source_with_materials(
    mesh: &OwnedMesh,
    materials: &[MaterialRange],
    header: &str,
) -> String {
    let mut out = rust_source(mesh, header);
    if materials.is_empty() {
        return out;
    }
    let n = materials.len();
    let _ = writeln!(
        out,
        "\n/// The materials, one per range of `TRIANGLES` (`RANGES`): `Kd` as the\n\
         /// colour (with kd = 1), the means of `Ka` and `Ks` as ka and ks, `Ns` as\n\
         /// the shininess (see `glisten_mesh::obj::material`); the faces without a\n\
         /// material get the demo material.\n\
         pub const MATERIALS: [glisten::setup::Material; {n}] = ["
    );
    for range in materials {
        match range.material {
            Some(m) => {
                let [r, g, b] = m.color;
                let _ = writeln!(out, "    // {:?}", range.name);
                let _ = writeln!(
                    out,
                    "    glisten::setup::Material::new([{r:?}, {g:?}, {b:?}], {:?}, {:?}, {:?}, {}),",
                    m.ka, m.kd, m.ks, m.shininess
                );
            }
            None => {
                let _ = writeln!(out, "    // The faces without a material.");
                let _ = writeln!(out, "    glisten::setup::Material::PLASTIC,");
            }
        }
    }
    let _ = writeln!(out, "];\n");
    let _ = writeln!(
        out,
        "/// The triangles of each material: `MATERIALS[k]` shades `TRIANGLES`\n\
         /// from `RANGES[k].0` up to, not including, `RANGES[k].1`.\n\
         pub const RANGES: [(u32, u32); {n}] = ["
    );
    for range in materials {
        let _ = writeln!(
            out,
            "    ({}, {}),",
            range.triangles.start, range.triangles.end
        );
    }
    let _ = writeln!(out, "];\n");
    let _ = writeln!(
        out,
        "/// The mesh of each material: all of `POSITIONS` and `NORMALS`, and its\n\
         /// range of `TRIANGLES`, validated when it is compiled. Render them with\n\
         /// `render_objects`, one object each with the shading of `MATERIALS[k]`\n\
         /// and one pose for all; the vertex buffer needs `MESHES.len()` times\n\
         /// `POSITIONS.len()` entries.\n\
         #[allow(long_running_const_eval)]\n\
         pub const MESHES: [glisten::Mesh<'static>; {n}] = ["
    );
    for range in materials {
        let (start, end) = (range.triangles.start, range.triangles.end);
        let _ = writeln!(
            out,
            "    match glisten::Mesh::new(&POSITIONS, &NORMALS, TRIANGLES.split_at({end}).0.split_at({start}).1) {{\n        \
             Ok(mesh) => mesh,\n        \
             Err(_) => panic!(\"invalid mesh data\"),\n    \
             }},"
        );
    }
    let _ = writeln!(out, "];");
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
