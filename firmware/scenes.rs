// The scenes the firmware renders, in one place for both sides: the
// firmware's build script includes this file to bake the mesh into flash,
// and the host test `tests/firmware_crc.rs` includes it to render the same
// scene on the host. Both then set up the camera, lights, material and pose
// with the scene's `View` (`src/view.rs`, which both include too), so the
// pixels are the same by construction, and the CRCs in `expected-crc.txt`
// must match on every target.
//
// A scene may have a floor (`FirmwareScene::floor`): a second object,
// drawn with `RenderStorage::render_objects` after the mesh, with its own
// material and pose (`view::floor_pose`).
//
// Plain `std` code (it runs on the host only). The including crate must have
// `src/view.rs` as its module `view` and depend on `glisten-mesh`, the
// workspace's mesh crate (built-in shapes and the one OBJ loader).

use std::path::{Path, PathBuf};

use crate::view::View;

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
    /// Bytes of the chunks' pairs when `binned`. The build adds the
    /// classification memo's `Bins::memo_bytes(triangles)` of each mesh.
    pub bin_bytes: usize,
    /// Whether the bins (when `binned`) also hold the drawable list, so that
    /// the bands walk only the triangles the binning pass did not cull: the
    /// build adds `Bins::list_bytes(triangles)` of each mesh.
    pub drawable_list: bool,
    /// A floor under the mesh, drawn as a second object; `None`: the mesh
    /// alone.
    pub floor: Option<FloorGrid>,
}

/// A square floor grid in the plane y = 0, centred on the origin, normals
/// +y, counter-clockwise seen from above.
#[derive(Clone, Copy, Debug)]
pub struct FloorGrid {
    /// Cells per side (two triangles a cell).
    pub cells: u16,
    /// Half the side, 16.16 bits.
    pub half_side: i32,
}

impl FloorGrid {
    /// The grid as a mesh: `(cells + 1)^2` vertices, `2 cells^2` triangles,
    /// the vertex at column `i` (x) and row `j` (z) at `-half + i side /
    /// cells` (16.16 bits, rounded towards zero).
    pub fn mesh(self) -> Result<glisten_mesh::OwnedMesh, String> {
        let n = i64::from(self.cells);
        let coordinate = |i: i64| ((2 * i - n) * i64::from(self.half_side) / n) as i32;
        let up = glisten::math::Normal::from_bits(0, 1 << 14, 0);
        let mut mesh = glisten_mesh::OwnedMesh {
            name: format!("floor {0}x{0}", self.cells),
            ..Default::default()
        };
        for j in 0..=n {
            for i in 0..=n {
                mesh.positions.push(glisten::math::Vec3::from_bits(
                    coordinate(i),
                    0,
                    coordinate(j),
                ));
                mesh.normals.push(up);
            }
        }
        let index = |i: i64, j: i64| (j * (n + 1) + i) as u16;
        for j in 0..n {
            for i in 0..n {
                // (x, z), (x, z + 1), (x + 1, z): the normal is +y.
                let (a, b) = (index(i, j), index(i, j + 1));
                let (c, d) = (index(i + 1, j + 1), index(i + 1, j));
                mesh.triangles.push([a, b, d]);
                mesh.triangles.push([b, c, d]);
            }
        }
        mesh.mesh().map_err(|e| format!("{}: {e}", mesh.name))?;
        Ok(mesh)
    }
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
    /// so it may be absent), read by the workspace's one OBJ loader
    /// (`glisten_mesh::obj`) with the peer fit, `Fit::PEER`: centred on its
    /// bounding-box centre and scaled to bounding radius 1, one vertex per
    /// position of the file (seams not welded), area-weighted vertex
    /// normals.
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

    /// The mesh of this kind, for a repository at `root` (where a
    /// [`MeshKind::SharedObj`] is looked for): an error names a file that is
    /// absent, unreadable or not a mesh the core accepts.
    pub fn load(self, root: &Path) -> Result<glisten_mesh::OwnedMesh, String> {
        match self {
            Self::Teapot { subdivisions } => {
                glisten_mesh::OwnedMesh::teapot(subdivisions).map_err(|e| format!("teapot: {e}"))
            }
            Self::SharedObj { file } => {
                let path = shared_mesh(root, file);
                glisten_mesh::obj::load_obj(&path, glisten_mesh::obj::Fit::PEER)
                    .map(|loaded| loaded.mesh)
            }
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
    // 14.4 KB of band: with the vertex state (11.8 KB), the bins (512 B
    // of chunks and the 564 B classification memo) and the stack (5.0 KB
    // at 6a1c648; the core keeps room for point and spot lights), 32,316 B,
    // under 32 KB. 15 rows (16 bands) cost the same as 16 rows
    // (M4F adaptive 5,250,960 against 5,251,080 instructions), which no
    // longer fit; 12 rows cost 1.8% more (5,473,080 against 5,372,680 at
    // 9a789e0). 512 bytes of bins (chunks of nine triangles) are the
    // fastest measured on both cores (at commit ff0e801: v6-M adaptive
    // 10.05M instructions per frame, against 10.07M with 256, 10.09M with
    // 1,024 and 10.30M with 2,256).
    band_rows: 15,
    binned: true,
    bin_bytes: 512,
    // 2 bytes a triangle (4.5 KB) that the 32 KB do not have.
    drawable_list: false,
    floor: None,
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
    // The demo scene's 15-row bands and 512 bytes of chunks (256 chunks: 25
    // triangles a chunk here), so that the figures compare with it; the
    // mps2 machines' 4 MB of RAM would allow more (`run.sh --bands`).
    // Smaller chunks barely help: 1,024 bytes give M4F adaptive 7,930,866
    // instructions against 7,941,644 at 2ab3371. With the memo (1,580 B)
    // and the drawable list (12,640 B), 14,732 B of bins: two thirds of the
    // triangles face away, and the bands no longer walk them (frame 8, M4F
    // adaptive 7,325,080 instructions against 7,453,320 without the list;
    // v6-M 11,236,360 against 11,531,240).
    drawable_list: true,
    ..MAIN
};

/// The floor scene of issue 9: the default teapot (2,256 triangles, 1,178
/// vertices, 2 units long) standing on an 8x8 grid 8 units square (128
/// triangles, 81 vertices) under a point light, the camera low over the
/// floor so that the floor crosses the near plane ([`View::Floor`]),
/// 240x240 Rgb565 on dark blue; frames 0..7 of an 8-frame turn of the
/// teapot (45 degrees a frame). The firmware's `floor` builds render it on
/// mps2-an386 (M4F) and, as the v6-M build, on mps2-an385.
pub const FLOOR: FirmwareScene = FirmwareScene {
    name: "floor",
    view: View::Floor,
    frame: 0,
    frame_count: 8,
    frames: 8,
    background: [2, 5, 8],
    floor: Some(FloorGrid {
        cells: 8,
        half_side: 4 << 16,
    }),
    // The demo scene's 15-row bands and 512 bytes of chunks, with both
    // memos (the bins are shared between the objects by triangle count).
    ..MAIN
};

/// Every scene, for the host test.
pub const SCENES: [FirmwareScene; 4] = [MAIN, MICROBIT, PEER, FLOOR];

/// The micro:bit's scene: the largest that fits its 16 KB of RAM. The
/// renderer keeps 10 bytes of vertex state per mesh vertex and needs about
/// 5.5 KB of stack, so the default teapot (1,178 vertices: 11.8 KB) does not
/// fit beside a band; the teapot at 5 cells per patch side (822 vertices,
/// 1,560 triangles) does, at the same 240x240.
pub const MICROBIT: FirmwareScene = FirmwareScene {
    name: "teapot5-240",
    mesh: MeshKind::Teapot { subdivisions: 5 },
    // Two rows (1,920 B) and 256 bytes of chunks (13 triangles each), with
    // the 390-byte classification memo (adaptive 13.68 M to 12.45 M at
    // 6a1c648: each triangle classified once, not in every row). Two rows
    // fit again once the clipper's and the frame's stack copies went
    // (measured with the firmware's clipping check, which the stack figure
    // covers): 26% fewer instructions than one row in every mode. (256
    // bytes beat 512 at one row: with many bands, checking half as many
    // chunks per band saves more than the finer chunks skip; at commit
    // ff0e801, 12.29M against 12.42M instructions per adaptive frame. At two
    // rows 128 bytes cost 2.6% more and 384 bytes 0.2% more.)
    band_rows: 2,
    binned: true,
    bin_bytes: 256,
    ..MAIN
};

/// The name that stands for a mode in `expected-crc.txt` for the clipping
/// check: one adaptive frame with the mesh cut by the near plane
/// (`View::clipped_pose`), which the firmware renders after the modes.
pub const CLIPPED: &str = "clipped";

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
