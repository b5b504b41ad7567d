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
}

/// Which mesh a scene draws.
#[derive(Clone, Copy, Debug)]
pub enum MeshKind {
    /// A UV sphere of `slices` x `stacks`, generated here (until the
    /// built-in shapes land in the core).
    UvSphere {
        /// Segments around the axis.
        slices: u16,
        /// Segments from pole to pole.
        stacks: u16,
    },
}

/// The 240x240 scene of the M4 and the v6-M build on mps2-an385.
pub const MAIN: SceneSpec = SceneSpec {
    name: "sphere-240",
    mesh: MeshKind::UvSphere {
        slices: 48,
        stacks: 24,
    },
    width: 240,
    height: 240,
    frame: 1,
    frames: 8,
    background: [2, 5, 8],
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
        match kind {
            MeshKind::UvSphere { slices, stacks } => uv_sphere(slices, stacks),
        }
    }
}

/// A unit UV sphere: poles on +-y, rings of `slices` vertices (the seam
/// vertex duplicated is not needed: indices wrap).
fn uv_sphere(slices: u16, stacks: u16) -> MeshData {
    use glisten::math::{Normal, Vec3};
    let mut m = MeshData::default();
    let push = |m: &mut MeshData, d: [f64; 3]| {
        let bits = d.map(|c| (c * 65536.0).round() as i32);
        m.positions.push(Vec3::from_bits(bits[0], bits[1], bits[2]));
        let n = Normal::from_direction(d.map(|c| (c * (1u64 << 30) as f64).round() as i64))
            .expect("sphere normals are non-zero");
        m.normals.push(n);
    };
    push(&mut m, [0.0, 1.0, 0.0]);
    for j in 1..stacks {
        let theta = std::f64::consts::PI * f64::from(j) / f64::from(stacks);
        for i in 0..slices {
            let phi = 2.0 * std::f64::consts::PI * f64::from(i) / f64::from(slices);
            push(
                &mut m,
                [theta.sin() * phi.cos(), theta.cos(), -theta.sin() * phi.sin()],
            );
        }
    }
    push(&mut m, [0.0, -1.0, 0.0]);
    let ring = |j: u16, i: u16| 1 + (j - 1) * slices + i % slices;
    let bottom = m.positions.len() as u16 - 1;
    for i in 0..slices {
        m.triangles.push([0, ring(1, i), ring(1, i + 1)]);
        m.triangles.push([ring(stacks - 1, i), bottom, ring(stacks - 1, i + 1)]);
    }
    for j in 1..stacks - 1 {
        for i in 0..slices {
            let (a, b, c, d) = (ring(j, i), ring(j, i + 1), ring(j + 1, i), ring(j + 1, i + 1));
            m.triangles.push([a, c, b]);
            m.triangles.push([b, c, d]);
        }
    }
    m
}

/// Band height of the 240x240 scene's default build: 15 KB of band.
pub const MAIN_BAND_ROWS: usize = 16;

/// The micro:bit's scene: the largest that fits its 16 KB of RAM.
pub const MICROBIT: SceneSpec = SceneSpec {
    name: "sphere-mb",
    mesh: MeshKind::UvSphere {
        slices: 40,
        stacks: 20,
    },
    ..MAIN
};

/// Band height of the micro:bit build.
pub const MICROBIT_BAND_ROWS: usize = 1;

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
