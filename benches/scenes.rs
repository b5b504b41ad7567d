//! The benchmark scenes, shared by `ops.rs`, `instructions.rs` and
//! `time.rs`: which meshes, shininesses and lights, and a [`Fixture`] that
//! owns everything one scene needs so a frame costs only rendering.
//!
//! Every scene is the demo scene of `glisten::setup::demo` (camera, ambient,
//! turntable) at 240x240 Rgb565 with `Material::PLASTIC` at shininess `n`,
//! lit by the demo light or by [`three_lights`], rendered in bands of
//! [`BAND_ROWS`] rows (15 KiB of band memory, as on a microcontroller) with
//! `Frame::draw_binned` into a [`FrameSink`].
//!
//! Each benchmark binary compiles this module and uses its own part of it,
//! so items unused by one binary are not dead code.
#![allow(dead_code)]

use embedded_graphics::pixelcolor::{Rgb565, RgbColor};
use embedded_graphics::prelude::{DrawTarget, OriginDimensions, Pixel, Size};
use embedded_graphics::primitives::Rectangle;
use glisten::math::trig::Angle;
use glisten::setup::{DirectionalLight, Material, demo};
use glisten::{
    Bins, Camera, Pose, ProjectedVertex, RenderBuffers, RenderOptions, Scene, Shading, ShadingMode,
    Stats,
};
use glisten_tests::meshes::{self, OwnedMesh};
use glisten_tests::scene::{Stage, light_for_half_vector};

/// Width and height of every frame, pixels.
pub const SIZE: u16 = 240;
/// Frames in the turntable (one full turn).
pub const FRAMES: u32 = 36;
/// Rows per band.
pub const BAND_ROWS: usize = 16;
/// The criterion group of `time.rs`, read back by the report.
pub const TIME_GROUP: &str = "teapot";
/// The shininesses of the op-count table.
pub const SHININESS: [u16; 3] = [8, 64, 512];

/// A mesh of the benchmarks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Model {
    /// glisten's built-in Utah teapot (2,256 triangles).
    Teapot,
    /// An OBJ file of `../shared/meshes/`, loaded as the simulator loads it
    /// (`glisten_mesh::obj::Fit::SIMULATOR`: seams welded, angle-weighted
    /// normals).
    Obj(&'static str),
    /// A UV sphere of `slices` x `stacks`.
    Sphere(u16, u16),
}

impl Model {
    /// Every mesh, in table order: the built-in teapot, the shared meshes, a
    /// UV sphere and a coarse sphere (where the paper's edges-only test
    /// misses highlights).
    pub const ALL: [Self; 6] = [
        Self::Teapot,
        Self::Obj("teapot.obj"),
        Self::Obj("suzanne.obj"),
        Self::Obj("spot.obj"),
        Self::Sphere(48, 24),
        Self::Sphere(12, 6),
    ];

    /// The name the tables use.
    pub fn name(self) -> String {
        match self {
            Self::Teapot => "teapot".into(),
            Self::Obj(file) => file.into(),
            Self::Sphere(12, 6) => "coarse sphere 12x6".into(),
            Self::Sphere(s, t) => format!("UV sphere {s}x{t}"),
        }
    }

    /// The mesh, or `None` (with a line on stderr) for an OBJ file that is
    /// absent.
    pub fn load(self) -> Option<OwnedMesh> {
        match self {
            Self::Teapot => Some(meshes::teapot()),
            Self::Obj(file) => meshes::shared_obj(file),
            Self::Sphere(s, t) => Some(meshes::sphere(s, t)),
        }
    }
}

/// The lights of a scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lights {
    /// The demo light (white, full scale, upper left front).
    One,
    /// [`three_lights`].
    Three,
    /// One white light placed so that in the turntable's first frame the
    /// half vector points through the centre of the face most facing the
    /// camera (as in `tests/paper.rs`): the case the paper's edges-only test
    /// gets wrong.
    FaceCentre,
}

impl Lights {
    /// How many lights.
    pub fn count(self) -> u32 {
        match self {
            Self::One | Self::FaceCentre => 1,
            Self::Three => 3,
        }
    }

    /// The lights for `mesh` in the turntable, whose first pose is `first`.
    fn lights(self, mesh: &OwnedMesh, first: &Pose) -> Vec<DirectionalLight> {
        match self {
            Self::One => vec![demo::LIGHT],
            Self::Three => three_lights().to_vec(),
            Self::FaceCentre => vec![DirectionalLight::white(
                light_for_half_vector(facing_face_centre(mesh, first)),
                1.0,
            )],
        }
    }
}

/// The view-space direction of the centre (normalised sum of the vertex
/// normals) of the face of `mesh` that most faces the camera at `pose`.
fn facing_face_centre(mesh: &OwnedMesh, pose: &Pose) -> [f64; 3] {
    let rot = pose
        .rotation
        .0
        .map(|r| r.map(|x| f64::from(x) / f64::from(1u32 << 30)));
    let centre = |t: &[u16; 3]| -> [f64; 3] {
        let mut c = [0.0; 3];
        for &i in t {
            let n = mesh.normals[usize::from(i)].to_i32();
            for (ck, nk) in c.iter_mut().zip(n) {
                *ck += f64::from(nk);
            }
        }
        let view: [f64; 3] = core::array::from_fn(|i| (0..3).map(|k| rot[i][k] * c[k]).sum());
        let len = view.iter().map(|x| x * x).sum::<f64>().sqrt();
        view.map(|x| x / len)
    };
    mesh.triangles
        .iter()
        .map(centre)
        .max_by(|a, b| a[2].total_cmp(&b[2]))
        .unwrap_or([0.0, 0.0, 1.0])
}

/// The three-light set: the demo key light, a warm fill from the right and a
/// cool rim light from behind. The error budget is split between them.
pub fn three_lights() -> [DirectionalLight; 3] {
    [
        demo::LIGHT,
        DirectionalLight::new([0.8, -0.1, 0.6], [0.6, 0.5, 0.4]),
        DirectionalLight::new([-0.3, 0.4, -0.9], [0.3, 0.4, 0.7]),
    ]
}

/// One scene: a mesh, a shininess and a light set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Case {
    /// The mesh.
    pub model: Model,
    /// Shininess `n`.
    pub shininess: u16,
    /// The lights.
    pub lights: Lights,
}

impl Case {
    /// The scene the headline numbers quote: the teapot, n = 64, one light.
    pub const HEADLINE: Self = Self::new(Model::Teapot, 64, Lights::One);

    /// A scene.
    pub const fn new(model: Model, shininess: u16, lights: Lights) -> Self {
        Self {
            model,
            shininess,
            lights,
        }
    }

    /// Every mesh at every shininess with one light, then the teapot with
    /// three lights at n = 64 and the coarse sphere with the half vector
    /// through a face at n = 1000 (as in `tests/paper.rs`): the rows of the op-count table.
    pub fn all() -> Vec<Self> {
        let mut cases: Vec<Self> = Model::ALL
            .iter()
            .flat_map(|&m| SHININESS.map(|n| Self::new(m, n, Lights::One)))
            .collect();
        cases.push(Self::new(Model::Teapot, 64, Lights::Three));
        cases.push(Self::new(Model::Sphere(12, 6), 1000, Lights::FaceCentre));
        cases
    }

    /// The rows of the instruction table, in `instructions.rs`'s bench
    /// order: every mesh at n = 64 with one light, then the teapot at n = 8
    /// and 512, and with three lights.
    pub fn instruction_rows() -> [Self; 9] {
        let m = Model::ALL.map(|m| Self::new(m, 64, Lights::One));
        [
            m[0],
            m[1],
            m[2],
            m[3],
            m[4],
            m[5],
            Self::new(Model::Teapot, 8, Lights::One),
            Self::new(Model::Teapot, 512, Lights::One),
            Self::new(Model::Teapot, 64, Lights::Three),
        ]
    }
}

/// The target directory the running benchmark was built in (its
/// executable is `TARGET/release/deps/NAME`): where criterion and gungraun
/// keep their results.
pub fn target_dir() -> std::path::PathBuf {
    let exe = std::env::current_exe().expect("the benchmark's path");
    exe.ancestors()
        .nth(3)
        .map(std::path::Path::to_path_buf)
        .unwrap_or_else(|| "target".into())
}

/// A `DrawTarget` standing for the display: a whole-frame buffer that each
/// band is copied into (one `fill_contiguous` per band, as an SPI driver
/// would stream it). That copy is the only output cost in the benchmarks.
#[derive(Clone, Debug)]
pub struct FrameSink {
    width: u32,
    height: u32,
    /// The frame, row-major.
    pub pixels: Vec<Rgb565>,
}

impl FrameSink {
    /// A black `width` x `height` frame.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            pixels: vec![Rgb565::BLACK; (width * height) as usize],
        }
    }
}

impl OriginDimensions for FrameSink {
    fn size(&self) -> Size {
        Size::new(self.width, self.height)
    }
}

impl DrawTarget for FrameSink {
    type Color = Rgb565;
    type Error = core::convert::Infallible;

    fn draw_iter<I: IntoIterator<Item = Pixel<Rgb565>>>(
        &mut self,
        pixels: I,
    ) -> Result<(), Self::Error> {
        for Pixel(p, c) in pixels {
            if let (Ok(x), Ok(y)) = (u32::try_from(p.x), u32::try_from(p.y))
                && x < self.width
                && y < self.height
            {
                self.pixels[(y * self.width + x) as usize] = c;
            }
        }
        Ok(())
    }

    /// The renderer writes whole-width bands: copy them row-major.
    fn fill_contiguous<I: IntoIterator<Item = Rgb565>>(
        &mut self,
        area: &Rectangle,
        colors: I,
    ) -> Result<(), Self::Error> {
        let start = (area.top_left.y.max(0) as u32 * self.width) as usize;
        for (dst, c) in self.pixels[start..].iter_mut().zip(colors) {
            *dst = c;
        }
        Ok(())
    }
}

/// Everything one scene needs, built once: the mesh, the shading, the
/// camera, the turntable's poses and the vertex, band and frame buffers.
#[derive(Debug)]
pub struct Fixture {
    /// The mesh.
    pub mesh: OwnedMesh,
    /// The scene's material, lights and viewport.
    pub stage: Stage,
    shading: Shading<Rgb565>,
    camera: Camera,
    poses: Vec<Pose>,
    vertices: Vec<ProjectedVertex>,
    /// [`BIN_BYTES`] of bins, and the mesh's classification memo.
    bins: Vec<u8>,
    colors: Vec<Rgb565>,
    depths: Vec<u16>,
    /// The last frame rendered.
    pub sink: FrameSink,
}

/// Bytes of bins (`Frame::bin`): the firmware's choice for the
/// 240x240 teapot (256 chunks; the fastest there of 256 to 2,256 bytes).
pub const BIN_BYTES: usize = 512;

impl Fixture {
    /// The fixture for `case` in bands of `band_rows` rows (at most
    /// [`SIZE`]), or `None` when its mesh is absent.
    pub fn new(case: Case, band_rows: usize) -> Option<Self> {
        let mesh = case.model.load()?;
        let material = Material::PLASTIC.with_shininess(case.shininess);
        let stage = Stage::demo(SIZE, material);
        let m = mesh.mesh().expect("valid mesh");
        let poses: Vec<Pose> = (0..FRAMES)
            .map(|f| demo::pose(&m, Angle::ZERO, f, FRAMES, stage.distance))
            .collect();
        let stage = stage.with_lights(&case.lights.lights(&mesh, &poses[0]));
        let pixels = usize::from(SIZE) * band_rows.clamp(1, usize::from(SIZE));
        Some(Self {
            shading: stage.shading(),
            camera: stage.camera(),
            poses,
            vertices: vec![ProjectedVertex::default(); mesh.positions.len()],
            bins: vec![0; BIN_BYTES + Bins::memo_bytes(mesh.triangles.len())],
            colors: vec![Rgb565::BLACK; pixels],
            depths: vec![0; pixels],
            sink: FrameSink::new(u32::from(SIZE), u32::from(SIZE)),
            mesh,
            stage,
        })
    }

    /// The pose of turntable frame `index`.
    pub fn pose(&self, index: usize) -> &Pose {
        &self.poses[index % self.poses.len()]
    }

    /// Renders turntable frame `index` in `mode` into [`Self::sink`] through
    /// [`RenderBuffers`] with bins (each band visits only its own
    /// triangles); in
    /// blinn mode with `audit`, also checks the exact classifier
    /// ([`Stats::specular_missed`]).
    pub fn frame(&mut self, index: usize, mode: ShadingMode, audit: bool) -> Stats {
        let scene = Scene {
            mesh: self.mesh.mesh().expect("valid mesh"),
            shading: &self.shading,
            camera: &self.camera,
        };
        let mut options = RenderOptions::new(Rgb565::BLACK).with_mode(mode);
        options.audit = audit;
        let pose = &self.poses[index % self.poses.len()];
        RenderBuffers::new(
            &mut self.vertices,
            &mut self.colors,
            &mut self.depths,
            &mut self.bins,
        )
        .render(&scene, pose, options, &mut self.sink)
        .expect("the benchmark scenes render")
    }

    /// Renders the whole turntable in `mode` (no audit); returns the summed
    /// counters.
    pub fn turntable(&mut self, mode: ShadingMode) -> Stats {
        let mut total = Stats::default();
        for f in 0..self.poses.len() {
            total += self.frame(f, mode, false);
        }
        total
    }
}
