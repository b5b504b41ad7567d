// The scenes the firmware renders, in one place for both sides: the
// firmware's build script includes this file to bake the mesh into flash,
// and the host test `tests/firmware_crc.rs` includes it to render the same
// scene on the host. Both then set up the camera, lights, material and pose
// with the scene's `View` (`src/setup.rs`, which both include too), so the
// pixels are the same by construction, and the CRCs in `expected-crc.txt`
// must match on every target.
//
// Plain `std` code (it runs on the host only). The including crate must have
// `src/setup.rs` as its module `setup`.

use std::path::{Path, PathBuf};

use crate::setup::View;

/// A scene: a mesh, a view, a viewport and the frames of its turntable that
/// the firmware renders.
#[derive(Clone, Copy, Debug)]
pub struct FirmwareScene {
    /// Name, as in `expected-crc.txt`.
    pub name: &'static str,
    /// The mesh.
    pub mesh: MeshKind,
    /// Camera, lights, material and turntable.
    pub view: View,
    /// Viewport width, pixels.
    pub width: u16,
    /// Viewport height, pixels.
    pub height: u16,
    /// The first frame rendered: the one whose CRC is checked.
    pub frame: u32,
    /// Frames rendered, from `frame` on; the instruction counts are the mean
    /// over them.
    pub frame_count: u32,
    /// Frames per turn of the turntable.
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

/// Which mesh a scene draws.
#[derive(Clone, Copy, Debug)]
pub enum MeshKind {
    /// The Utah teapot (`glisten::setup::teapot`) at `subdivisions` cells
    /// per patch side.
    Teapot {
        /// Cells per patch side.
        subdivisions: u16,
    },
    /// A Wavefront OBJ file of `../shared/meshes/` (beside the repository,
    /// so it may be absent), read with [`parse_obj`], centred on its
    /// bounding-box centre and scaled to bounding radius 1 by [`fit`], with
    /// area-weighted vertex normals (`glisten::setup::normals`).
    SharedObj {
        /// File name in `../shared/meshes/`.
        file: &'static str,
    },
}

impl MeshKind {
    /// The file the mesh is read from, for a repository at `root`; `None`
    /// for a built-in mesh.
    pub fn file(self, root: &Path) -> Option<PathBuf> {
        match self {
            Self::Teapot { .. } => None,
            Self::SharedObj { file } => Some(shared_mesh(root, file)),
        }
    }
}

/// `file` of `../shared/meshes/` beside the repository at `root`.
fn shared_mesh(root: &Path, file: &str) -> PathBuf {
    root.join("../shared/meshes").join(file)
}

/// The demo scene as the simulator renders it by default (`cargo run -p
/// glisten-sim`): the teapot at its default resolution, 240x240, facing the
/// turntable's start, on black. The M4's scene, and the v6-M build's on
/// mps2-an385.
pub const MAIN: FirmwareScene = FirmwareScene {
    name: "teapot-240",
    mesh: MeshKind::Teapot {
        subdivisions: glisten::setup::teapot::DEFAULT_SUBDIVISIONS,
    },
    view: View::Demo,
    width: 240,
    height: 240,
    frame: 0,
    frame_count: 1,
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

/// The peer scene of issue 8, on which other renderers were measured:
/// `../shared/meshes/teapot.obj` (6,320 triangles, 3,644 vertices) in the
/// peer [`View`], 240x240 Rgb565 on black, frames 8..39 of a 40-frame turn
/// (9 degrees a frame). The firmware's `peer` builds render it on mps2-an386
/// (M4F), and on mps2-an385 as thumbv7m (M3) and thumbv6m builds; the
/// micro:bit cannot hold its 36 KB of vertex state.
pub const PEER: FirmwareScene = FirmwareScene {
    name: "peer-teapot",
    mesh: MeshKind::SharedObj { file: "teapot.obj" },
    view: View::Peer,
    frame: 8,
    frame_count: 32,
    frames: 40,
    // The demo scene's 12-row bands and 512 bytes of bins (256 chunks: 25
    // triangles a chunk here), so that the figures compare with it; the
    // mps2 machines' 4 MB of RAM would allow more.
    ..MAIN
};

/// Every scene, for the host test.
pub const SCENES: [FirmwareScene; 3] = [MAIN, MICROBIT, PEER];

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
    /// The mesh of `kind`, for a repository at `root` (where a
    /// [`MeshKind::SharedObj`] is looked for): an error names a file that is
    /// absent, unreadable or not a mesh the core accepts.
    pub fn generate(kind: MeshKind, root: &Path) -> Result<Self, String> {
        match kind {
            MeshKind::Teapot { subdivisions } => Ok(Self::teapot(subdivisions)),
            MeshKind::SharedObj { file } => {
                let path = shared_mesh(root, file);
                let text = std::fs::read_to_string(&path)
                    .map_err(|e| format!("{}: {e}", path.display()))?;
                parse_obj(&text)
                    .and_then(|obj| Self::from_obj(&obj))
                    .map_err(|e| format!("{}: {e}", path.display()))
            }
        }
    }

    /// The built-in teapot at `subdivisions` cells per patch side.
    fn teapot(subdivisions: u16) -> Self {
        use glisten::math::{Normal, Vec3};
        use glisten::mesh::MeshBuilder;
        use glisten::setup::teapot;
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

    /// A mesh from OBJ positions and triangles: every vertex as in the file
    /// (used or not), [`fit`] to the unit sphere and rounded to 16.16, with
    /// area-weighted normals computed from the rounded positions.
    fn from_obj(obj: &ObjMesh) -> Result<Self, String> {
        use glisten::math::{Normal, Vec3};
        use glisten::setup::normals::{NormalWeighting, vertex_normals};
        let positions: Vec<Vec3> = fit(&obj.positions)
            .iter()
            .map(|p| {
                let [x, y, z] = p.map(|c| (c * 65536.0).round() as i32);
                Vec3::from_bits(x, y, z)
            })
            .collect();
        let triangles = obj
            .triangles
            .iter()
            .map(|t| {
                let index = |i: u32| u16::try_from(i).map_err(|_| "more than 65,536 vertices");
                Ok([index(t[0])?, index(t[1])?, index(t[2])?])
            })
            .collect::<Result<Vec<[u16; 3]>, &str>>()?;
        let mut normals = vec![Normal::PLUS_Z; positions.len()];
        let mut scratch = vec![[0.0f32; 3]; positions.len()];
        vertex_normals(
            &positions,
            &triangles,
            NormalWeighting::Area,
            &mut scratch,
            &mut normals,
        )
        .map_err(|e| format!("normals: {e:?}"))?;
        glisten::Mesh::new(&positions, &normals, &triangles).map_err(|e| format!("{e:?}"))?;
        Ok(Self {
            positions,
            normals,
            triangles,
        })
    }
}

/// `points` moved so that the centre of their bounding box is the origin
/// and scaled so that the farthest of them is 1 away (bounding radius 1
/// about that centre). Empty or all-equal points are only moved.
pub fn fit(points: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let centre: [f64; 3] = std::array::from_fn(|k| (lo[k] + hi[k]) / 2.0);
    let moved: Vec<[f64; 3]> = points
        .iter()
        .map(|p| std::array::from_fn(|k| p[k] - centre[k]))
        .collect();
    let radius = moved
        .iter()
        .map(|p| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt())
        .fold(0.0, f64::max);
    let scale = if radius > 0.0 { 1.0 / radius } else { 1.0 };
    moved.iter().map(|p| p.map(|c| c * scale)).collect()
}

/// The vertex positions and triangles of a Wavefront OBJ text: `v x y z`
/// lines (a fourth coordinate is ignored) and `f` lines, whose corners are
/// `i`, `i/t`, `i//n` or `i/t/n` with `i` counted from 1 (or, negative,
/// back from the last vertex read so far). A polygon becomes a fan of
/// triangles from its first corner. Every other line (normals, texture
/// coordinates, groups, materials, lines, comments) is ignored.
pub fn parse_obj(text: &str) -> Result<ObjMesh, String> {
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for (number, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("");
        let at = |what: &str| format!("line {}: {what}", number + 1);
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let mut c = [0.0; 3];
                for ck in &mut c {
                    *ck = words
                        .next()
                        .and_then(|w| w.parse::<f64>().ok())
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| at("a vertex needs three finite coordinates"))?;
                }
                positions.push(c);
            }
            Some("f") => {
                let corners = words
                    .map(|w| {
                        let i: i64 = w
                            .split('/')
                            .next()
                            .and_then(|i| i.parse().ok())
                            .ok_or_else(|| at("a face corner needs a vertex index"))?;
                        let n = positions.len() as i64;
                        let index = if i < 0 { n + i } else { i - 1 };
                        u32::try_from(index)
                            .ok()
                            .filter(|&index| i64::from(index) < n)
                            .ok_or_else(|| at("a face refers to a vertex not read yet"))
                    })
                    .collect::<Result<Vec<u32>, String>>()?;
                if corners.len() < 3 {
                    return Err(at("a face needs three corners"));
                }
                for k in 1..corners.len() - 1 {
                    triangles.push([corners[0], corners[k], corners[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Ok(ObjMesh {
        positions,
        triangles,
    })
}

/// What [`parse_obj`] reads: positions as in the file, and triangles of
/// indices into them.
#[derive(Clone, Debug, Default)]
pub struct ObjMesh {
    /// Vertex positions.
    pub positions: Vec<[f64; 3]>,
    /// Triangles, counted from 0.
    pub triangles: Vec<[u32; 3]>,
}
/// The micro:bit's scene: the largest that fits its 16 KB of RAM. The
/// renderer keeps 10 bytes of vertex state per mesh vertex and needs about
/// 5.5 KB of stack, so the default teapot (1,178 vertices: 11.8 KB) does not
/// fit beside a band; the teapot at 5 cells per patch side (822 vertices,
/// 1,560 triangles) does, at the same 240x240.
pub const MICROBIT: FirmwareScene = FirmwareScene {
    name: "teapot5-240",
    mesh: MeshKind::Teapot { subdivisions: 5 },
    // One row (960 B) and 256 bytes of bins (chunks of 13 triangles): with
    // two rows the stack overflowed the 16 KB by a few hundred bytes since
    // the Gouraud tier and the multi-frame firmware. (256 bytes beat 512:
    // with many bands, checking half as many chunks per band saves more
    // than the finer chunks skip; at commit ff0e801, 12.29M against 12.42M
    // instructions per adaptive frame.)
    band_rows: 1,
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
