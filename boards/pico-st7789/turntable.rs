// The board's turntable, in one place for both sides: the firmware includes
// this file (`src/render.rs`) and so does the host test
// `tests/board_crc.rs`, which renders the same frames on the host and writes
// their CRCs to `expected-crc.txt` for the emulator harness. Plain constants,
// `no_std` and `std` alike.

/// Frames per turn of the turntable (10 degrees of yaw a frame).
pub const FRAMES: u32 = 36;

/// Frames the host test computes CRCs for (the harness checks a prefix of
/// the firmware's frames, each against its line of `expected-crc.txt`).
pub const HOST_FRAMES: u32 = 8;

/// Rows per band. Two colour-and-depth bands (one per core) and two
/// byte-order DMA buffers of this height, with two vertex buffers and both
/// stacks, fit in the board's 66 KB of RAM (`memory.x`); 8-row bands cost
/// 5% more than 12-row ones.
pub const BAND_ROWS: usize = 8;

/// Bytes of the bins' chunk pairs (the value `firmware/` measured fastest
/// for this mesh). The bins hold the mesh's classification memo besides
/// (`Bins::memo_bytes`, 2 bits a triangle), so that a triangle that spans
/// several bands is classified once a frame.
pub const CHUNK_BYTES: usize = 512;

/// The clipping check's turntable pose, before the mesh is moved (pose 0,
/// the frame the firmware's demo scene renders, so its pixels are the
/// firmware's `teapot-240 clipped` frame too).
pub const CLIPPED_POSE: u32 = 0;

/// How far beyond the camera's near plane the clipping check puts the
/// mesh's pivot, 16.16 bits: 0.5, half the unit radius the demo pose fits
/// the mesh to, so that the near plane cuts off its front (the firmware's
/// `View::clipped_pose`). No turntable frame clips anything.
pub const CLIPPED_BEYOND_NEAR_BITS: i32 = 1 << 15;
