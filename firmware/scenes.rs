// The scenes the firmware renders, in one place for both sides: the
// firmware's build script includes this file to bake the mesh into flash,
// and the host test `tests/firmware_crc.rs` includes it to render the same
// scene on the host. Both then set up the camera, lights and material with
// `glisten::setup::demo`, so the pixels are the same by construction, and
// the CRCs in `expected-crc.txt` must match on every target.
//
// Plain `std` code (it runs on the host only).

/// A scene: a mesh, a viewport and a frame of the demo turntable.
#[derive(Clone, Copy, Debug)]
pub struct SceneSpec {
    /// Name, as in `expected-crc.txt`.
    pub name: &'static str,
    /// The mesh.
    pub mesh: MeshKind,
    /// Viewport width, pixels.
    pub width: u16,
    /// Viewport height, pixels.
    pub height: u16,
    /// Frame `frame` of a turntable of `frames` frames.
    pub frame: u32,
    /// Frames per turn.
    pub frames: u32,
    /// Background colour, Rgb565 channel codes.
    pub background: [u8; 3],
    /// Rows per band of the firmware's default build (the pixels do not
    /// depend on it; the host test renders with it too).
    pub band_rows: usize,
    /// Render with `Frame::draw_binned`, with `bin_bytes` bytes of bins (a
    /// pair of bytes per chunk of consecutive triangles: fewer bytes, coarser
    /// chunks).
    pub binned: bool,
    /// Bytes of bins when `binned`.
    pub bin_bytes: usize,
}

/// Which mesh a scene draws: one of the core's built-in meshes.
#[derive(Clone, Copy, Debug)]
pub enum MeshKind {
    /// The Utah teapot (`glisten::setup::teapot`) at `subdivisions` cells
    /// per patch side.
    Teapot {
        /// Cells per patch side.
        subdivisions: u16,
    },
}

/// The demo scene as the simulator renders it by default (`cargo run -p
/// glisten-sim`): the teapot at its default resolution, 240x240, facing the
/// turntable's start, on black. The M4's scene, and the v6-M build's on
/// mps2-an385.
pub const MAIN: SceneSpec = SceneSpec {
    name: "teapot-240",
    mesh: MeshKind::Teapot {
        subdivisions: glisten::setup::teapot::DEFAULT_SUBDIVISIONS,
    },
    width: 240,
    height: 240,
    frame: 0,
    frames: 1,
    background: [0, 0, 0],
    // 11.5 KB of band: with the vertex state, the bins and the stack, under
    // 32 KB. 512 bytes of bins (chunks of nine triangles) are the fastest
    // measured on both cores (at commit ff0e801: v6-M adaptive 10.05M
    // instructions per frame, against 10.07M with 256, 10.09M with 1,024 and
    // 10.30M with 2,256).
    band_rows: 12,
    binned: true,
    bin_bytes: 512,
};

/// Every scene, for the host test.
pub const SCENES: [SceneSpec; 2] = [MAIN, MICROBIT];

/// A mesh as plain vectors, ready to validate with `glisten::Mesh::new` or to
/// write out as `static` arrays.
#[derive(Clone, Debug, Default)]
pub struct MeshData {
    /// Positions, 16.16 bits.
    pub positions: Vec<glisten::math::Vec3>,
    /// Unit normals, Q1.14.
    pub normals: Vec<glisten::math::Normal>,
    /// Triangles, counter-clockwise from the front.
    pub triangles: Vec<[u16; 3]>,
}

impl MeshData {
    /// The mesh of `kind`.
    pub fn generate(kind: MeshKind) -> Self {
        use glisten::math::{Normal, Vec3};
        use glisten::mesh::MeshBuilder;
        use glisten::setup::teapot;
        let MeshKind::Teapot { subdivisions } = kind;
        let (vertices, triangles) = teapot::teapot_size(subdivisions);
        let mut m = Self {
            positions: vec![Vec3::ZERO; vertices],
            normals: vec![Normal::PLUS_Z; vertices],
            triangles: vec![[0; 3]; triangles],
        };
        let mut scratch = vec![[0.0f32; 3]; vertices];
        let mut builder = MeshBuilder::new(&mut m.positions, &mut m.normals, &mut m.triangles);
        teapot::teapot(&mut builder, subdivisions, &mut scratch).expect("teapot");
        let (v, t) = (builder.vertex_count(), builder.triangle_count());
        m.positions.truncate(v);
        m.normals.truncate(v);
        m.triangles.truncate(t);
        m
    }
}
/// The micro:bit's scene: the largest that fits its 16 KB of RAM. The
/// renderer keeps 10 bytes of vertex state per mesh vertex and needs about
/// 5.5 KB of stack, so the default teapot (1,178 vertices: 11.8 KB) does not
/// fit beside a band; the teapot at 5 cells per patch side (822 vertices,
/// 1,560 triangles) does, at the same 240x240.
pub const MICROBIT: SceneSpec = SceneSpec {
    name: "teapot5-240",
    mesh: MeshKind::Teapot { subdivisions: 5 },
    // Two rows (1.9 KB) and 256 bytes of bins (chunks of 13 triangles)
    // leave about 400 B of the 16 KB free as a margin for the stack. (256
    // bytes beat 512: with 120 bands, checking half as many chunks per band
    // saves more than the finer chunks skip; at commit ff0e801, 12.29M
    // against 12.42M instructions per adaptive frame.)
    band_rows: 2,
    binned: true,
    bin_bytes: 256,
    ..MAIN
};

/// The CRC of `scene` in `mode` in the text of `expected-crc.txt` (lines of
/// `scene mode 0xCRC`; `#` starts a comment).
pub fn expected_crc(text: &str, scene: &str, mode: &str) -> Option<u32> {
    text.lines()
        .map(|line| line.split('#').next().unwrap_or(""))
        .find_map(|line| {
            let mut words = line.split_whitespace();
            match (words.next(), words.next(), words.next()) {
                (Some(s), Some(m), Some(crc)) if s == scene && m == mode => {
                    u32::from_str_radix(crc.trim_start_matches("0x"), 16).ok()
                }
                _ => None,
            }
        })
}
