//! Every call into glisten's rendering API, in one module: the scene setup,
//! a whole frame with `RenderStorage::render_with` (one core), and a
//! frame's alternate bands with `Frame::render_band_binned` (one [`Worker`]
//! per core, each with its own [`Storage`]). The rest of the firmware sees
//! bands of `Rgb565` colours and counters only.

use embedded_graphics::pixelcolor::Rgb565;
use embedded_graphics::prelude::DrawTarget;
use glisten::math::I16F16;
use glisten::math::trig::Angle;
use glisten::setup::{Budget, Material, demo};
use glisten::{
    BandBuffer, Bins, Camera, Frame, Mesh, Pose, RenderError, RenderOptions, RenderParts,
    RenderStorage, Scene, Shading, Stats, Viewport,
};

/// The scene baked in by `build.rs`: its constants and mesh.
pub mod baked {
    include!(concat!(env!("OUT_DIR"), "/baked.rs"));
}

/// The turntable, band height and bins, shared with the host test.
#[allow(dead_code)]
pub mod turntable {
    include!("../turntable.rs");
}

/// Viewport width, pixels.
pub const WIDTH: u16 = baked::WIDTH;
/// Viewport height, pixels.
pub const HEIGHT: u16 = baked::HEIGHT;
/// Rows per band.
pub const BAND_ROWS: u16 = turntable::BAND_ROWS as u16;
/// Pixels in one band.
pub const BAND_PIXELS: usize = WIDTH as usize * turntable::BAND_ROWS;
/// Bands per frame.
#[cfg_attr(not(feature = "emulator"), allow(dead_code))]
pub const BANDS: u16 = HEIGHT / BAND_ROWS;
const _: () = assert!(
    HEIGHT.is_multiple_of(BAND_ROWS),
    "bands must tile the frame"
);

/// The mesh, validated at compile time (in the generated source).
pub const MESH: Mesh<'static> = baked::MESH;

/// Bytes of bins: the chunks' pairs and the classification memo.
pub const BIN_BYTES: usize = turntable::CHUNK_BYTES + Bins::memo_bytes(MESH.triangle_count());
// No drawable list: `Frame::bin` makes one only when the bins hold the memo,
// the list (2 bytes a triangle) and a pair more. So the bands never take
// `walk_listed`, which run.sh's stack figures (`harness/stack.mjs`) leave out.
const _: () = assert!(
    BIN_BYTES
        < Bins::memo_bytes(MESH.triangle_count()) + Bins::list_bytes(MESH.triangle_count()) + 2,
    "the bins hold a drawable list: run.sh's stack figures leave out walk_listed"
);

/// One core's buffers: the vertex pass's (10 bytes per mesh vertex), a
/// band of colour and depth (4 bytes per pixel) and the bins.
pub type Storage = RenderStorage<Rgb565, { baked::VERTICES }, BAND_PIXELS, BIN_BYTES>;

/// Empty buffers, all zero bytes (so they live in `.bss`).
pub const EMPTY_STORAGE: Storage = Storage::new(Rgb565::new(0, 0, 0));

/// Background colour of the frame.
const BACKGROUND: Rgb565 = Rgb565::new(
    baked::BACKGROUND[0],
    baked::BACKGROUND[1],
    baked::BACKGROUND[2],
);

/// What went wrong, for the log.
#[derive(Clone, Copy, Debug)]
pub struct Error(pub &'static str);

/// The scene's camera and shading (material and light), prepared once in
/// fixed point (the only floating point). Each core builds its own.
#[derive(Debug)]
pub struct Prepared {
    camera: Camera,
    shading: Shading<Rgb565>,
}

impl Prepared {
    /// The demo's camera, red plastic and light, as `glisten-sim` has them.
    pub fn new() -> Result<Self, Error> {
        let viewport = Viewport::new(WIDTH, HEIGHT).ok_or(Error("viewport"))?;
        let camera = demo::camera(viewport, demo::DISTANCE).map_err(|_| Error("camera"))?;
        let shading = Shading::new(&Material::PLASTIC, &demo::lighting(), Budget::default())
            .map_err(|_| Error("shading"))?;
        Ok(Self { camera, shading })
    }

    /// The scene.
    fn scene(&self) -> Scene<'_, Rgb565> {
        Scene {
            mesh: MESH,
            shading: &self.shading,
            camera: &self.camera,
        }
    }

    /// The pose of `shot`.
    fn pose(&self, shot: Shot) -> Pose {
        let turntable = |n: u32| {
            demo::pose(
                &MESH,
                Angle::ZERO,
                n % turntable::FRAMES,
                turntable::FRAMES,
                demo::DISTANCE,
            )
        };
        match shot {
            Shot::Turntable(n) => turntable(n),
            Shot::Clipped => {
                let mut pose = turntable(turntable::CLIPPED_POSE);
                let beyond = I16F16::from_bits(turntable::CLIPPED_BEYOND_NEAR_BITS);
                pose.position.z = -(self.camera.near() + beyond);
                pose
            }
        }
    }
}

/// What a frame shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shot {
    /// Frame `n` of the turntable (its pose `n % turntable::FRAMES`).
    Turntable(u32),
    /// The clipping check: turntable pose `turntable::CLIPPED_POSE` with
    /// the mesh's pivot `turntable::CLIPPED_BEYOND_NEAR_BITS` beyond the
    /// near plane, so that the near plane cuts the mesh and the clipper
    /// runs (no turntable frame clips).
    Clipped,
}

impl Shot {
    /// The shot as one word, for the SIO FIFO: the turntable pose, or
    /// `u32::MAX` for the clipping check.
    #[cfg_attr(feature = "emulator", allow(dead_code))]
    pub fn to_word(self) -> u32 {
        match self {
            Self::Turntable(n) => n % turntable::FRAMES,
            Self::Clipped => u32::MAX,
        }
    }

    /// The shot of [`Self::to_word`]'s word.
    #[cfg_attr(feature = "emulator", allow(dead_code))]
    pub fn from_word(word: u32) -> Self {
        if word == u32::MAX {
            Self::Clipped
        } else {
            Self::Turntable(word)
        }
    }
}

/// Renders `shot` on one core through `storage` (binned),
/// writing each band to `target` with one `fill_contiguous`. `vertex_pass`
/// is called between the vertex pass and the first band (for timing).
pub fn draw_frame<D: DrawTarget<Color = Rgb565>>(
    prepared: &Prepared,
    shot: Shot,
    storage: &mut Storage,
    target: &mut D,
    vertex_pass: impl FnOnce(),
) -> Result<Stats, Error> {
    let options = RenderOptions::new(BACKGROUND);
    storage
        .render_with(
            &prepared.scene(),
            &prepared.pose(shot),
            options,
            target,
            vertex_pass,
        )
        .map_err(|e| match e {
            RenderError::Draw(_) => Error("display"),
            _ => Error("render"),
        })
}

/// One core's share of a frame rendered on two: the bands whose index is
/// `parity` modulo 2, each with `Frame::render_band_binned` (each core bins
/// the frame once, before its first band, and its bands skip the triangles
/// outside them).
#[derive(Debug)]
pub struct Worker<'a> {
    frame: Frame<'a, 'a, Rgb565>,
    band: BandBuffer<'a, Rgb565>,
    /// The bins' bytes until the binning pass, then its result.
    bytes: Option<&'a mut [u8]>,
    bins: Option<Bins<'a>>,
    next_row: u16,
}

impl<'a> Worker<'a> {
    /// Runs the vertex pass of `shot` (each core runs its own, into its
    /// own storage, at the same time) for the bands of `parity`.
    pub fn new(
        prepared: &'a Prepared,
        shot: Shot,
        parity: u16,
        storage: &'a mut Storage,
    ) -> Result<Self, Error> {
        let RenderParts {
            vertices,
            band,
            bins,
        } = storage
            .buffers()
            .into_parts(WIDTH)
            .map_err(|_| Error("band"))?;
        let options = RenderOptions::new(BACKGROUND);
        let frame = Frame::new(&prepared.scene(), &prepared.pose(shot), options, vertices)
            .map_err(|_| Error("vertex pass"))?;
        Ok(Self {
            frame,
            band,
            bytes: Some(bins),
            bins: None,
            next_row: parity * BAND_ROWS,
        })
    }

    /// Renders this worker's next band: its first row and its colours, row
    /// by row, or `None` when the frame has no more bands for it.
    pub fn next_band(&mut self) -> Result<Option<(u16, &[Rgb565])>, Error> {
        if self.next_row >= HEIGHT {
            return Ok(None);
        }
        let row = self.next_row;
        if let Some(bytes) = self.bytes.take() {
            let bins = self.frame.bin(bytes, self.band.rows());
            self.bins = Some(bins.map_err(|_| Error("bins"))?);
        }
        let bins = self.bins.as_ref().ok_or(Error("bins"))?;
        let rows = self
            .frame
            .render_band_binned(&mut self.band, row, bins)
            .map_err(|_| Error("render"))?;
        self.next_row += 2 * BAND_ROWS;
        Ok(Some((row, self.band.colors(rows))))
    }

    /// The counters of the bands rendered so far.
    pub fn stats(&self) -> Stats {
        self.frame.stats()
    }
}
