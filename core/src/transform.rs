//! Model, view and perspective projection in fixed point: the vertex pass.
//!
//! A vertex `p` (16.16, model space) goes to view space by the [`Pose`],
//!
//! ```text
//! v = position + scale * R * (p - pivot)        (camera at the origin, looking down -z)
//! ```
//!
//! in exact 32 x 32-bit products, or, for a mesh whose bounding sphere is
//! far enough from the camera for its size, in 16 x 16-bit ones within
//! half a sub-pixel on screen (the private `NarrowRotation`, chosen per
//! frame by `Transform::for_mesh`),
//! and then to the screen by the [`Camera`]: with `w = -v.z`, the focal
//! constant `K = 8 f H` (`f = 1 / tan(fov_y / 2)`, `H` the viewport height) and
//! 4 sub-pixel bits,
//!
//! ```text
//! x = K v.x / w,   y = -K v.y / w          (sub-pixels from the viewport centre, y down)
//! depth = 65535 * far / (far - near) * (1 - near / w)      (u16, clamped to 1..=65534)
//! ```
//!
//! `depth` and `1/w` are affine in screen space, so the rasterizer
//! interpolates them linearly; `1/w` weights the vertex normals so their
//! interpolation is perspective-correct.
//!
//! Screen coordinates are kept inside a guard band of +-1023 pixels
//! ([`GUARD`]) around the viewport centre, so the rasterizer's edge functions
//! fit an `i32`; vertices outside it, behind the near plane or beyond the far
//! plane are flagged in their [`Outcode`] and their triangles are clipped by
//! the private `clip` module.
//!
//! Lighting is done in model space: the light and half vectors are rotated
//! into the model once per frame ([`Pose::to_model`]), so the mesh normals are
//! used as stored. This needs a uniform scale, which is why [`Pose`] has one.

use core::fmt;

use micromath::F32Ext;

use crate::SetupError;
use crate::math::float::round;
use crate::math::recip::Reciprocal;
use crate::math::wide::{mul_even_u32_high, mul_i32, mul_u31_high, mul_u31_shr31, shr_round_i64};
use crate::math::{Direction, I16F16, Rotation, Vec3, trig::Angle};
use crate::mesh::{MAX_COORDINATE, Mesh};

/// Sub-pixel bits of screen coordinates.
pub const SUBPIXEL_BITS: u32 = 4;
/// Sub-pixels per pixel.
pub const SUBPIXELS: i32 = 1 << SUBPIXEL_BITS;
/// Half-width of the guard band, in sub-pixels from the viewport centre
/// (1023 pixels): every rasterized coordinate is within `[-GUARD, GUARD]`, so
/// differences of coordinates are below 2^15 and products of two below 2^30.
pub const GUARD: i32 = 1023 * SUBPIXELS;
/// Largest viewport side, in pixels: the viewport must fit the guard band.
pub const MAX_VIEWPORT: u16 = 2046;

/// Largest `far / near` ratio a camera may have, so `1/w` keeps at least 4
/// significant bits in a `u16`.
pub const MAX_DEPTH_RATIO: i64 = 4096;

/// Size of the output image, in pixels (1 to [`MAX_VIEWPORT`] on each side).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Viewport {
    width: u16,
    height: u16,
}

impl Viewport {
    /// A viewport of `width` x `height` pixels; `None` if either is 0 or
    /// above [`MAX_VIEWPORT`].
    pub const fn new(width: u16, height: u16) -> Option<Self> {
        if width == 0 || height == 0 || width > MAX_VIEWPORT || height > MAX_VIEWPORT {
            None
        } else {
            Some(Self { width, height })
        }
    }

    /// Width in pixels.
    pub const fn width(&self) -> u16 {
        self.width
    }

    /// Height in pixels.
    pub const fn height(&self) -> u16 {
        self.height
    }

    /// Number of pixels.
    pub const fn pixel_count(&self) -> usize {
        self.width as usize * self.height as usize
    }
}

/// A perspective camera at the origin looking down -z, with +y up; built by
/// [`Camera::perspective`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Camera {
    pub(crate) viewport: Viewport,
    /// `K = 8 f H` in Q8 (sub-pixels per view unit at depth 1, times 256),
    /// in `[2^7, 2^28)`.
    pub(crate) focal_q8: i64,
    /// Near and far distances, 16.16 bits: `far <= 32767` units keeps both
    /// below 2^31, so the vertex pass compares them in 32 bits.
    pub(crate) near: i32,
    pub(crate) far: i32,
    /// `65535 far / (far - near) = depth_scale / 2^(depth_shift - 30)`, with
    /// `depth_scale` in `[2^30, 2^31)` so the depth is one 32 x 32 multiply.
    pub(crate) depth_scale: i32,
    pub(crate) depth_shift: u32,
}

impl Camera {
    /// A perspective camera for `viewport` with a vertical field of view of
    /// `fov_y_degrees` and clipping distances `near < far` (view units), with
    /// square pixels.
    ///
    /// The focal constant is `K = 8 f H` with `f = 1 / tan(fov_y / 2)` (see
    /// [`crate::transform`]), kept in Q8 and bounded by 2^20 so the vertex
    /// pass's products fit an `i64`. `far / near` is bounded by 4096 to keep
    /// 4 significant bits of the perspective weight of the farthest vertex.
    #[allow(clippy::float_arithmetic)] // set-up, once per camera
    pub fn perspective(
        viewport: Viewport,
        fov_y_degrees: f32,
        near: f32,
        far: f32,
    ) -> Result<Self, SetupError> {
        if !(1.0..=170.0).contains(&fov_y_degrees) {
            return Err(SetupError::FieldOfView);
        }
        let finite = near.is_finite() && far.is_finite();
        if !finite
            || near < 1.0 / 256.0
            || far <= near
            || far > 32767.0
            || far > near * MAX_DEPTH_RATIO as f32
        {
            return Err(SetupError::DepthRange);
        }
        let half = fov_y_degrees * (core::f32::consts::PI / 360.0);
        let f = F32Ext::cos(half) / F32Ext::sin(half);
        let k = 8.0 * f * f32::from(viewport.height());
        // K >= 8 cot(85 degrees) > 0.7 for every field of view accepted
        // above, so the lower bound only makes the invariant explicit.
        if !(k >= 0.5 && k < (1 << 20) as f32) {
            return Err(SetupError::FieldOfView);
        }
        let to_bits = |v: f32| round(v * 65536.0);
        let (near, far) = (to_bits(near), to_bits(far));
        // 65535 far / (far - near) in Q8 (below 2^55), then as a mantissa in
        // [2^30, 2^31) and a shift: depth = mantissa (2^30 - near/w) >> shift.
        let q8 = ((65535 * far) << 8) / (far - near).max(1);
        let bits = 64 - q8.leading_zeros(); // 24..=55
        let depth_scale = if bits > 31 {
            q8 >> (bits - 31)
        } else {
            q8 << (31 - bits)
        } as i32;
        let depth_shift = 69 - bits;
        Ok(Self {
            viewport,
            focal_q8: round(k * 256.0),
            near: near as i32,
            far: far as i32,
            depth_scale,
            depth_shift,
        })
    }

    /// The viewport this camera renders.
    pub const fn viewport(&self) -> Viewport {
        self.viewport
    }

    /// Near clipping distance.
    pub fn near(&self) -> I16F16 {
        I16F16::from_bits(self.near)
    }

    /// Far clipping distance.
    pub fn far(&self) -> I16F16 {
        I16F16::from_bits(self.far)
    }
}

/// Where the model is: `v = position + scale * rotation * (p - pivot)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Pose {
    /// Rotation of the model about its pivot.
    pub rotation: Rotation,
    /// Uniform scale, in `(0, 128)`.
    pub scale: I16F16,
    /// The model-space point the pose rotates about and places.
    pub pivot: Vec3,
    /// Where the pivot goes in view space (the camera looks down -z).
    pub position: Vec3,
}

#[cfg(feature = "defmt")]
impl defmt::Format for Pose {
    fn format(&self, f: defmt::Formatter<'_>) {
        defmt::write!(
            f,
            "Pose {{ rotation: {}, scale: {=i32} (16.16), pivot: {}, position: {} }}",
            self.rotation,
            self.scale.to_bits(),
            self.pivot,
            self.position
        );
    }
}

/// Why a pose was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum PoseError {
    /// The scale is not in `(0, 128)`.
    ScaleOutOfRange,
    /// The pivot has a coordinate beyond +-4096 units.
    PivotOutOfRange,
}

impl fmt::Display for PoseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::ScaleOutOfRange => "pose scale must be in (0, 128)",
            Self::PivotOutOfRange => "pose pivot must be within +-4096 units",
        })
    }
}

impl core::error::Error for PoseError {}

impl Pose {
    /// A turntable pose: the model, centred on `pivot` and scaled by
    /// `scale`, turned by `yaw` about the vertical axis, then tilted by
    /// `pitch` towards the camera, `distance` in front of it.
    pub fn turntable(
        pivot: Vec3,
        scale: I16F16,
        yaw: Angle,
        pitch: Angle,
        distance: I16F16,
    ) -> Self {
        Self {
            rotation: Rotation::about_x(pitch).then_after(Rotation::about_y(yaw)),
            scale,
            pivot,
            position: Vec3::new(I16F16::ZERO, I16F16::ZERO, -distance),
        }
    }

    /// A turntable pose that fits `mesh` to the unit sphere: its bounding
    /// sphere's centre is the pivot and the scale is `1 / radius` (rounded;
    /// clamped to the valid range), so with a camera `distance` away the
    /// model fills about `2 f / distance` of the view height.
    pub fn fit(mesh: &Mesh<'_>, yaw: Angle, pitch: Angle, distance: I16F16) -> Self {
        let (centre, radius) = mesh.bounding_sphere();
        let r = i64::from(radius.to_bits().max(1));
        let scale = ((1i64 << 32) + r / 2) / r;
        let scale = I16F16::from_bits(scale.clamp(1, (128 << 16) - 1) as i32);
        Self::turntable(centre, scale, yaw, pitch, distance)
    }

    /// Checks the ranges the vertex pass relies on.
    pub fn validate(&self) -> Result<(), PoseError> {
        let s = self.scale.to_bits();
        if s <= 0 || s >= 128 << 16 {
            return Err(PoseError::ScaleOutOfRange);
        }
        if self
            .pivot
            .to_bits()
            .iter()
            .any(|c| c.unsigned_abs() >= MAX_COORDINATE as u32)
        {
            return Err(PoseError::PivotOutOfRange);
        }
        Ok(())
    }

    /// A view-space direction rotated into model space and normalised
    /// again (the rotation rounds); `None` for zero.
    pub fn to_model(&self, view_direction: Direction) -> Option<Direction> {
        view_direction.rotated_back(&self.rotation)
    }

    /// The direction towards the viewer (at infinity, +z in view space), in
    /// model space.
    pub fn viewer_in_model(&self) -> Option<Direction> {
        self.to_model(Direction::PLUS_Z)
    }
}

/// Outcode bits of a projected vertex: which planes it is outside of. The
/// planes are constants of the type; outcodes combine with `|` and `&`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Outcode(u16);

impl Outcode {
    /// Inside every plane.
    pub const NONE: Self = Self(0);
    /// Left of the viewport.
    pub const LEFT: Self = Self(1 << 0);
    /// Right of the viewport.
    pub const RIGHT: Self = Self(1 << 1);
    /// Above the viewport.
    pub const TOP: Self = Self(1 << 2);
    /// Below the viewport.
    pub const BOTTOM: Self = Self(1 << 3);
    /// Closer than the near plane (or behind the camera).
    pub const NEAR: Self = Self(1 << 4);
    /// Beyond the far plane.
    pub const FAR: Self = Self(1 << 5);
    /// Outside the guard band horizontally.
    pub const GUARD_X: Self = Self(1 << 6);
    /// Outside the guard band vertically.
    pub const GUARD_Y: Self = Self(1 << 7);
    /// Planes a triangle is rejected for when all three vertices are beyond
    /// the same one.
    pub const REJECT: Self = Self(
        Self::LEFT.0 | Self::RIGHT.0 | Self::TOP.0 | Self::BOTTOM.0 | Self::NEAR.0 | Self::FAR.0,
    );
    /// Planes a triangle must be clipped against when any vertex is beyond
    /// them.
    pub const CLIP: Self = Self(Self::NEAR.0 | Self::FAR.0 | Self::GUARD_X.0 | Self::GUARD_Y.0);

    /// The outcode with these bits (those of the constants above).
    pub const fn from_bits(bits: u16) -> Self {
        Self(bits)
    }

    /// Its bits.
    pub const fn bits(self) -> u16 {
        self.0
    }

    /// Whether it is inside every plane.
    pub const fn is_none(self) -> bool {
        self.0 == 0
    }

    /// Whether it is outside any of `planes`.
    pub const fn intersects(self, planes: Self) -> bool {
        self.0 & planes.0 != 0
    }
}

impl core::ops::BitOr for Outcode {
    type Output = Self;

    #[inline(always)]
    fn bitor(self, other: Self) -> Self {
        Self(self.0 | other.0)
    }
}

impl core::ops::BitOrAssign for Outcode {
    #[inline(always)]
    fn bitor_assign(&mut self, other: Self) {
        self.0 |= other.0;
    }
}

impl core::ops::BitAnd for Outcode {
    type Output = Self;

    #[inline(always)]
    fn bitand(self, other: Self) -> Self {
        Self(self.0 & other.0)
    }
}

/// A vertex after the vertex pass: 10 bytes, one per mesh vertex, kept for the
/// whole frame so that banded rendering transforms each vertex once.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ProjectedVertex {
    /// Sub-pixels from the viewport centre, +x right (valid when the outcode
    /// has no [`Outcode::CLIP`] bit).
    pub x: i16,
    /// Sub-pixels from the viewport centre, +y down.
    pub y: i16,
    /// Depth, 1 at the near plane, 65534 at the far plane.
    pub depth: u16,
    /// `near / w` in Q16 (at most 65535): the perspective weight.
    pub inv_w: u16,
    /// Which planes the vertex is outside of.
    pub outcode: Outcode,
}

/// A vertex in view space, oriented for the screen: the input of clipping
/// and projection.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct ClipVertex {
    /// `v.x` and `-v.y` (screen y points down), 16.16 bits.
    pub x: i32,
    pub y: i32,
    /// `w = -v.z`, 16.16 bits.
    pub w: i32,
}

/// The per-frame transform: pose and camera combined.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Transform {
    /// `scale * R` in Q24, below 2^31 (scale below 128).
    m: [[i32; 3]; 3],
    /// 16.16 bits, within the coordinate range (validated with the pose).
    pivot: [i32; 3],
    position: [i64; 3],
    /// The screen rows of the rotation in 16 x 16-bit products, when the
    /// mesh allows it.
    narrow: Option<NarrowRotation>,
    camera: Camera,
    /// Bits of `K` in Q8: `(K r) >> k_shift` is in `[2^29, 2^31)` for a
    /// reciprocal mantissa `r` in `[2^30, 2^31)`.
    k_shift: u32,
    /// `K` in Q8 shifted up into `[2^30, 2^31)`: `K 2^(31 - k_shift)`
    /// (`8 <= k_shift <= 28`).
    focal_top: u32,
    /// The near distance (16.16 bits) shifted up into `[2^31, 2^32)`:
    /// `near 2^near_lz`, `near_lz` its leading zeros (at least 1: `near <
    /// 2^31`, so it is even).
    near_top: u32,
    near_lz: u32,
}

/// View coordinates in 32-bit products of 16-bit factors (one `MULS` each on
/// a Cortex-M0, where the exact path needs four and a 64-bit sum), for the
/// vertices of one mesh:
///
/// ```text
/// d16  = round((p - pivot) / 2^d_shift)           |d16|  < 46000 (L2)
/// m16  = round(scale R 2^24 / 2^m_shift)          |row|  < 46000 (L2)
/// view = round(m16 . d16 / 2^sum_shift) + position,  sum_shift = 24 - m_shift - d_shift
/// ```
///
/// so each dot product is below `46000^2 < 2^31 - 2^23` (Cauchy-Schwarz:
/// the bounds are on the vectors' norms). With the rounding errors `e_d <=
/// 2^(d_shift - 1)` and `e_m <= 2^(m_shift - 1)` per component, a view
/// coordinate is within
///
/// ```text
/// E = (sqrt 3 (|row| e_d + e_m D) + 3 e_m e_d) / 2^24 + 1/2     (16.16 units)
/// ```
///
/// of the exact one, `D` bounding `|p - pivot|`: 5 units (2^-14) for a mesh
/// of radius 1 at scale 1. [`Transform::for_mesh`] takes this path only
/// when `E` moves no vertex of the mesh's bounding sphere by more than half
/// a sub-pixel on screen; the depth and perspective weight move by about
/// `E / w` of themselves, less than their own rounding to 16 bits.
#[derive(Clone, Copy, Debug)]
struct NarrowRotation {
    m: [[i32; 3]; 3],
    d_shift: u32,
    /// `2^(d_shift - 1)`, or 0 without a shift.
    d_half: i32,
    sum_shift: u32,
    /// `2^(sum_shift - 1)`, or 0 without a shift.
    sum_half: i32,
    /// 16.16 bits; `|position| + |view - position| < 2^31` for the mesh.
    position: [i32; 3],
}

impl NarrowRotation {
    /// `NarrowRotation::new` for rows of Q24 `m` of norm at most
    /// `row_norm` and vertices within `extent` of the pivot (both in 16.16
    /// units), with the error bound `E` in 16.16 units rounded up; `None`
    /// where the shifts would leave no room.
    fn new(
        m: [[i32; 3]; 3],
        row_norm: u64,
        extent: u64,
        position: [i32; 3],
    ) -> Option<(Self, u64)> {
        // Smallest shifts with both norms below 45999 before rounding, which
        // adds at most sqrt(3) / 2 to each.
        let m_shift = (0..=24).find(|&t| row_norm < 45_999 << t)?;
        let d_shift = (0..=24).find(|&t| extent < 45_999 << t)?;
        let sum_shift = 24u32.checked_sub(m_shift + d_shift)?;
        let m16 = m.map(|row| row.map(|c| shr_round(c, m_shift)));
        // 2^24 (E - 1/2) <= 7/8 (row_norm 2^d_shift + 2^m_shift extent)
        // + 3 2^(m_shift + d_shift) / 4, as 7/8 > sqrt(3) / 2; E is that
        // rounded up, plus 1/2 rounded up.
        let e = ((u128::from(row_norm) << d_shift) + (u128::from(extent) << m_shift)) * 7 / 8
            + ((3u128 << (m_shift + d_shift)) >> 2);
        let error = (e >> 24) as u64 + 2;
        // |view - position| <= row_norm extent / 2^24 + E per coordinate.
        let reach = ((u128::from(row_norm) * u128::from(extent)) >> 24) as u64 + error;
        if position
            .iter()
            .any(|&c| u64::from(c.unsigned_abs()) + reach >= i32::MAX as u64)
        {
            return None;
        }
        let half = |shift: u32| (1i32 << shift) >> 1;
        Some((
            Self {
                m: m16,
                d_shift,
                d_half: half(d_shift),
                sum_shift,
                sum_half: half(sum_shift),
                position,
            },
            error,
        ))
    }

    /// View `x` and `y` of `d = p - pivot` (16.16 bits, below 2^29).
    #[inline(always)]
    fn apply(&self, d: [i32; 3]) -> [i32; 3] {
        let d16 = d.map(|c| (c + self.d_half) >> self.d_shift);
        core::array::from_fn(|i| {
            let r = self.m[i];
            let sum = r[0] * d16[0] + r[1] * d16[1] + r[2] * d16[2];
            ((sum + self.sum_half) >> self.sum_shift) + self.position[i]
        })
    }
}

/// `v / 2^shift`, rounded half up (`shift < 32`).
fn shr_round(v: i32, shift: u32) -> i32 {
    ((i64::from(v) + ((1i64 << shift) >> 1)) >> shift) as i32
}

impl Transform {
    pub(crate) fn new(camera: &Camera, pose: &Pose) -> Self {
        let s = i64::from(pose.scale.to_bits());
        let focal = camera.focal_q8.max(1);
        let k_shift = 64 - focal.leading_zeros();
        let near_lz = (camera.near.max(1) as u32).leading_zeros();
        Self {
            m: pose
                .rotation
                .0
                .map(|row| row.map(|r| ((s * i64::from(r)) >> 22) as i32)),
            pivot: pose.pivot.to_bits(),
            position: pose.position.to_bits().map(i64::from),
            narrow: None,
            camera: *camera,
            k_shift,
            focal_top: (focal << (31 - k_shift)) as u32,
            near_top: (camera.near.max(1) as u32) << near_lz,
            near_lz,
        }
    }

    /// [`Self::new`] for the vertices of `mesh`, with the [`NarrowRotation`]
    /// when its error `E` keeps every vertex within half a sub-pixel of its
    /// exact screen position and no triangle of the mesh is clipped (a
    /// clipped vertex moves further when its edge meets the plane at a
    /// grazing angle). With the mesh's bounding sphere (centre `c`, radius
    /// `r`) at `(x_c, y_c, w_c)` in view space, each view coordinate of a
    /// vertex is within `rho = |row| r` of the centre's, so `w >= w_e =
    /// w_c - rho - E`, which must exceed `near` (and `w_c + rho + E` stay
    /// below `far`), and `|x|, |y| <= X = max(|x_c|, |y_c|) + rho`, for which
    /// `K (X + E) / (w_e - E)` must stay inside the guard band. Moving `x`
    /// by at most `E` (and `w`, exact, by less) moves `K x / w` by at most
    ///
    /// ```text
    /// K E (w_e + X) / (w_e (w_e - E))      sub-pixels,
    /// ```
    ///
    /// which must be at most 1/2. A mesh close to the camera for its size
    /// (a floor through the near plane) keeps the exact path.
    pub(crate) fn for_mesh(camera: &Camera, pose: &Pose, mesh: &Mesh<'_>) -> Self {
        let mut t = Self::new(camera, pose);
        let (centre, radius) = mesh.bounding_sphere();
        let squared = |v: [i64; 3]| v.iter().map(|&c| (c * c) as u64).sum::<u64>();
        let row_norm =
            t.m.iter()
                .map(|row| ceil_sqrt(squared(row.map(i64::from))))
                .max()
                .unwrap_or(0);
        let c = centre.to_bits();
        let offset = ceil_sqrt(squared(core::array::from_fn(|k| {
            i64::from(c[k]) - i64::from(t.pivot[k])
        })));
        let extent = offset + radius.to_bits().unsigned_abs() as u64;
        let position = pose.position.to_bits();
        let Some((narrow, error)) = NarrowRotation::new(t.m, row_norm, extent, position) else {
            return t;
        };
        let view = t.clip_coords(centre);
        let radius = u128::from(radius.to_bits().unsigned_abs());
        // The exact path's centre is within 1 unit: 2 more.
        let rho = ((u128::from(row_norm) * radius) >> 24) as i64 + 2;
        let error = error as i64;
        let w_e = i64::from(view.w) - rho - error;
        let reach = i64::from(view.x.unsigned_abs().max(view.y.unsigned_abs())) + rho;
        let (k, w_e, e, x) = (
            i128::from(camera.focal_q8),
            i128::from(w_e),
            i128::from(error),
            i128::from(reach),
        );
        let clipped = w_e <= i128::from(camera.near)
            || i128::from(view.w) + i128::from(rho) + e >= i128::from(camera.far)
            || k * (x + e) >= 256 * i128::from(GUARD) * (w_e - e);
        if !clipped && 2 * k * e * (w_e + x) <= 256 * w_e * (w_e - e) {
            t.narrow = Some(narrow);
        }
        t
    }

    /// Model space to view space. With coordinates and the pivot below 2^28
    /// bits (so their differences below 2^29) and the scale below 128 (so
    /// `scale R` in Q24 below 2^31), each product is a 32 x 32 multiply and the
    /// sums fit an `i64`; view coordinates saturate at +-(32768 - 2^-16)
    /// units, so they and their negations fit an `i32`.
    ///
    /// This and [`Self::screen`] are inlined into the vertex pass (and the
    /// clipper): as calls, their arguments and results went through the
    /// stack. Measured at 088d866: 0.2-0.9% fewer instructions a frame on
    /// the demo, 0.7% (M4F) and 1.7% (v6-M) on the peer scene, and 130 B
    /// less stack.
    #[inline(always)]
    pub(crate) fn clip_coords(&self, p: Vec3) -> ClipVertex {
        // Both below 2^28 in magnitude: the difference fits an i32.
        let p = p.to_bits();
        let d: [i32; 3] = core::array::from_fn(|k| p[k] - self.pivot[k]);
        // |m| < 2^31 (scale below 128) and |d| < 2^29: 32 x 32 products.
        let exact = |i: usize| {
            let r = self.m[i];
            let sum = mul_i32(r[0], d[0]) + mul_i32(r[1], d[1]) + mul_i32(r[2], d[2]);
            saturate_i32((sum >> 24) + self.position[i])
        };
        let [x, y, z] = match &self.narrow {
            Some(narrow) => narrow.apply(d),
            None => [exact(0), exact(1), exact(2)],
        };
        ClipVertex { x, y: -y, w: -z }
    }

    /// Screen coordinates (sub-pixels from the centre) of a vertex with
    /// `w >= near`, through `rc = 1 / w = r / 2^e`: `x = K v.x / w`, rounded,
    /// and the outcode bits of the viewport sides and the guard band. With
    /// `kr = (K r) >> k_shift` (in `[2^29, 2^31)`, once per vertex) each
    /// coordinate is one 32 x 32 multiply: `x = v.x kr / 2^(e + 8 - k_shift)`.
    ///
    /// Both shifts are found without a 64-bit shift by a variable amount in
    /// the usual case. `kr` is `(K 2^(31 - k_shift) r) >> 31`, the same
    /// integer, from two factors below 2^31 (`mul_u31_shr31`). For the
    /// product `p = v.x kr` (`|p| < 2^62`) and `shift >= 33` (every `w`
    /// above `2^(30 - k_shift)`, which the viewing distances of a mesh in
    /// 16.16 units are), rounding to nearest is `((p >>
    /// (shift - 1)) + 1) >> 1`, and `p >> (shift - 1)` is the product's high
    /// word shifted by `shift - 33`: 32-bit work, below 2^30, which needs no
    /// saturation.
    #[inline(always)]
    fn screen(&self, c: &ClipVertex, rc: Reciprocal) -> (i32, i32, Outcode) {
        let vp = self.camera.viewport;
        let kr = mul_u31_shr31(self.focal_top, rc.mantissa() as u32) as i32;
        let shift = rc.exponent() + 8 - self.k_shift;
        // At most 61 + 8 - 8 - 33 = 28: K >= 2^7 in Q8 makes k_shift >= 8.
        let high_shift = shift.wrapping_sub(33); // read only when shift >= 33
        let project = |v: i32| -> i32 {
            let p = mul_i32(v, kr);
            if shift >= 33 {
                ((((p >> 32) as i32) >> high_shift) + 1) >> 1
            } else {
                // Saturated: beyond the guard band either way, same outcode.
                saturate_i32(shr_round_i64(p, shift))
            }
        };
        let mut code = Outcode::NONE;
        let mut axis = |v: i32, half: i32, low: Outcode, high: Outcode, out: Outcode| -> i32 {
            let s = project(v);
            if s < -half {
                code |= low;
            } else if s > half {
                code |= high;
            }
            if s.unsigned_abs() > GUARD as u32 {
                code |= out;
            }
            s
        };
        let x = axis(
            c.x,
            i32::from(vp.width) * 8,
            Outcode::LEFT,
            Outcode::RIGHT,
            Outcode::GUARD_X,
        );
        let y = axis(
            c.y,
            i32::from(vp.height) * 8,
            Outcode::TOP,
            Outcode::BOTTOM,
            Outcode::GUARD_Y,
        );
        (x, y, code)
    }

    /// Screen position, depth and perspective weight of a vertex inside the
    /// near, far and guard planes (after clipping), each rounded to nearest,
    /// from one reciprocal of `w` (no 64-bit division):
    ///
    /// ```text
    /// near / w = r near / 2^e                          (Q30)
    /// inv_w    = 65535 near / w
    /// depth    = 65535 far / (far - near) * (1 - near / w)
    /// ```
    pub(crate) fn project(&self, c: &ClipVertex, outcode: Outcode) -> ProjectedVertex {
        let w = c.w.max(self.camera.near.max(1));
        let rc = Reciprocal::new(w as u32);
        let (x, y, _) = self.screen(c, rc);
        // A clipped vertex is on or inside the guard planes up to rounding.
        self.project_with(x.clamp(-GUARD, GUARD), y.clamp(-GUARD, GUARD), rc, outcode)
    }

    /// [`Self::project`] with the screen position (within `[-GUARD,
    /// GUARD]`, so it fits an `i16`; the vertex pass's outcode says so with
    /// no clamp) and the reciprocal of `w` already at hand.
    #[inline(always)]
    fn project_with(&self, x: i32, y: i32, rc: Reciprocal, outcode: Outcode) -> ProjectedVertex {
        debug_assert!(x.abs() <= GUARD && y.abs() <= GUARD);
        let cam = &self.camera;
        // near / w in Q30, `rc.ratio(near, 30)` = floor(near r / 2^(e - 30)),
        // with no 64-bit shift: near = near_top / 2^near_lz exactly, so it
        // is floor(near_top r / 2^(32 + near_lz - s)) for s = 62 - e, the
        // leading zeros of w; w >= near makes s <= near_lz, so that is the
        // product's high word shifted right by near_lz - s.
        let s = 62 - rc.exponent();
        debug_assert!(s <= self.near_lz, "w below near");
        let high = mul_even_u32_high(self.near_top, rc.mantissa() as u32);
        // near / w <= 1 (w >= near) to within 2^-28: the ratio fits an i32.
        let near_w = ((high >> (self.near_lz - s)) as i32).min(1 << 30); // Q30
        let inv_w = perspective_weight(near_w);
        // Kept within 1..=65534 so interpolation (exact to within a fraction
        // of a unit between the vertices) never leaves 0..=65535, and 65535
        // stays free for empty pixels.
        let shift = cam.depth_shift;
        // Below 65535 * 4096 / 4095 < 2^17 (far / near <= 4096): an i32.
        // The product is in [0, 2^61); for shift >= 33 (every far / near
        // above about 1.0001) it is rounded from its high word, as in
        // `screen`, and both factors are below 2^31 for `mul_u31_high`.
        let (scale, unit_depth) = (cam.depth_scale, (1 << 30) - near_w); // 1 - near / w
        let depth = if shift >= 33 {
            let high = mul_u31_high(scale as u32, unit_depth as u32) as i32;
            ((high >> (shift - 33)) + 1) >> 1
        } else {
            shr_round_i64(mul_i32(scale, unit_depth), shift) as i32
        };
        let depth = depth.clamp(1, 65534) as u16;
        ProjectedVertex {
            x: x as i16,
            y: y as i16,
            depth,
            inv_w,
            outcode,
        }
    }

    /// The vertex pass for one vertex: a vertex behind the near plane is
    /// only flagged `NEAR` (its side bits are not needed: a triangle with
    /// such a vertex is rejected only if all three are behind it, and
    /// otherwise clipped); others get their side, far and guard bits.
    pub(crate) fn project_vertex(&self, p: Vec3) -> ProjectedVertex {
        let c = self.clip_coords(p);
        let cam = &self.camera;
        let flagged = |outcode: Outcode| ProjectedVertex {
            outcode,
            ..ProjectedVertex::default()
        };
        if c.w < cam.near {
            return flagged(Outcode::NEAR);
        }
        let far = if c.w > cam.far {
            Outcode::FAR
        } else {
            Outcode::NONE
        };
        let rc = Reciprocal::new(c.w as u32);
        let (x, y, sides) = self.screen(&c, rc);
        let code = sides | far;
        if code.intersects(Outcode::CLIP) {
            // Not projectable here: the clipper recomputes it from the model.
            flagged(code)
        } else {
            self.project_with(x, y, rc, code)
        }
    }

    pub(crate) fn camera(&self) -> &Camera {
        &self.camera
    }
}

/// The perspective weight `65535 near / w` from `near_w = near / w` in
/// Q30 (`0 <= near_w <= 2^30`), rounded to nearest and kept at least 1:
/// `round(65535 near_w / 2^30)` in 32-bit arithmetic. `65535 near_w / 2^16
/// = near_w - near_w / 2^16`, whose floor is `near_w + floor(-near_w /
/// 2^16)`, the arithmetic shift; and rounding that floor to `2^14` is
/// rounding the exact value (for an integer `c`, `floor((x + c) / 2^14) =
/// floor((floor(x) + c) / 2^14)`). It is at most `(2^30 - 2^14 + 2^13) >>
/// 14 = 65535`, so a `u16`. Six instructions on a Cortex-M0, 21 fewer a
/// vertex than the 32 x 32 -> 64 product and 64-bit rounding (measured
/// on the peer scene); fewer on the M4F too.
#[inline(always)]
fn perspective_weight(near_w: i32) -> u16 {
    let weight_q14 = near_w + (-near_w >> 16); // floor(65535 near_w / 2^16)
    ((weight_q14 + (1 << 13)) >> 14).max(1) as u16
}

/// `ceil(sqrt(v))`.
fn ceil_sqrt(v: u64) -> u64 {
    let r = v.isqrt();
    if r * r < v { r + 1 } else { r }
}

/// `v` saturated to `+-(2^31 - 1)`: the symmetric range, so the result
/// negates without overflow. One comparison of the high word when `v`
/// already fits.
#[inline(always)]
fn saturate_i32(v: i64) -> i32 {
    let low = v as i32;
    if i64::from(low) == v && low != i32::MIN {
        low
    } else if v < 0 {
        -i32::MAX
    } else {
        i32::MAX
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn camera_240() -> Camera {
        // f = 2, near 1, far 5: K = 8 * 2 * 240 = 3840.
        Camera {
            viewport: Viewport::new(240, 240).unwrap(),
            focal_q8: 3840 << 8,
            near: 1 << 16,
            far: 5 << 16,
            // 65535 * 5 / 4 = 81918.75 = 1342156800 / 2^14.
            depth_scale: 1_342_156_800,
            depth_shift: 44,
        }
    }

    fn pose(distance: i32) -> Pose {
        Pose::turntable(
            Vec3::ZERO,
            I16F16::ONE,
            Angle::ZERO,
            Angle::ZERO,
            I16F16::from_num(distance),
        )
    }

    /// The screen coordinates' 32-bit shortcuts (see `Transform::screen`)
    /// against the rounding they stand for, worked in `i128`, over cameras
    /// from the widest to the narrowest focal constant and `w` from the
    /// nearest plane to the coordinate limit, both sides of `shift = 33`.
    #[test]
    fn screen_coordinates_round_as_the_wide_formula() {
        let mut next = crate::math::xorshift64(0x2545_F491_4F6C_DD1D);
        for focal_q8 in [1i64 << 7, 179, 3840 << 8, 1 << 27, (1 << 28) - 1] {
            let camera = Camera {
                focal_q8,
                near: 1 << 8,
                ..camera_240()
            };
            let t = Transform::new(&camera, &pose(3));
            for _ in 0..20_000 {
                let w = ((next() >> 33) as i32 >> (next() % 24)).max(256);
                let c = ClipVertex {
                    x: (next() as i32) >> (next() % 31),
                    y: (next() as i32) >> (next() % 31),
                    w,
                };
                let rc = Reciprocal::new(w as u32);
                let kr = (i128::from(focal_q8) * i128::from(rc.mantissa())) >> t.k_shift;
                let shift = rc.exponent() + 8 - t.k_shift;
                let want = |v: i32| {
                    let s = (i128::from(v) * kr + (1i128 << (shift - 1))) >> shift;
                    s.clamp(-i128::from(i32::MAX), i128::from(i32::MAX)) as i32
                };
                let (sx, sy, _) = t.screen(&c, rc);
                assert_eq!((sx, sy), (want(c.x), want(c.y)), "K {focal_q8} {c:?}");
            }
        }
    }

    /// The perspective weight and depth of `project_with` (high words, no
    /// 64-bit shifts) against the wide formulas of its doc comment, for
    /// `w` from near to far, near distances of many bit lengths, and depth
    /// shifts both sides of 33 (a depth range of a few units in the last
    /// place makes the shift small).
    #[test]
    fn weight_and_depth_round_as_the_wide_formula() {
        let mut next = crate::math::xorshift64(0x9E37_79B9_7F4A_7C15);
        let viewport = Viewport::new(240, 240).unwrap();
        let ranges = [
            (1.0 / 256.0, 16.0),
            (0.5, 10.0),
            (1.0, 1.00002),
            (3.0, 3.0001),
            (100.0, 32767.0),
        ];
        let mut shifts = [false; 2];
        for (near, far) in ranges {
            let camera = Camera::perspective(viewport, 60.0, near, far).unwrap();
            shifts[usize::from(camera.depth_shift >= 33)] = true;
            let t = Transform::new(&camera, &pose(3));
            let span = (camera.far - camera.near) as u64 + 1;
            for _ in 0..20_000 {
                let w = camera.near + (next() % span) as i32;
                let rc = Reciprocal::new(w as u32);
                let near_w = ((i128::from(camera.near) * i128::from(rc.mantissa()))
                    >> (rc.exponent() - 30))
                    .min(1 << 30);
                let inv_w = ((near_w * 65535 + (1 << 29)) >> 30).clamp(1, 65535) as u16;
                let shift = camera.depth_shift;
                let product = i128::from(camera.depth_scale) * ((1 << 30) - near_w);
                let depth = ((product + (1 << (shift - 1))) >> shift).clamp(1, 65534) as u16;
                let v = t.project_with(0, 0, rc, Outcode::NONE);
                assert_eq!((v.inv_w, v.depth), (inv_w, depth), "{near}..{far}, w {w}");
            }
        }
        assert_eq!(shifts, [true; 2], "both sides of shift 33");
    }

    /// The perspective weight's 32-bit form against the 64-bit rounding,
    /// at its ends and either side of every rounding boundary (`65535
    /// near_w = (k + 1/2) 2^30`): a wrong rounding constant or a floor
    /// taken the wrong way fails at some boundary.
    #[test]
    fn perspective_weight_rounds_as_the_wide_formula() {
        let wide = |n: i32| ((i64::from(n) * 65535 + (1 << 29)) >> 30).clamp(1, 65535) as u16;
        let boundaries = (0..65535u64).map(|k| ((2 * k + 1) << 29).div_ceil(65535) as i32);
        for n0 in boundaries.chain([0, 1 << 14, 1 << 16, (1 << 30) - 1]) {
            for n in [n0 - 1, n0, n0 + 1] {
                let n = n.clamp(0, 1 << 30);
                assert_eq!(perspective_weight(n), wide(n), "{n}");
            }
        }
        assert_eq!(perspective_weight(1 << 30), 65535);
    }

    #[test]
    fn projects_centre_and_corners() {
        let t = Transform::new(&camera_240(), &pose(3));
        let p = t.project_vertex(Vec3::ZERO);
        assert_eq!((p.x, p.y), (0, 0));
        assert_eq!(p.outcode, Outcode::NONE);
        // (1 - 1/3) * 65535 * 5/4 = 54612.5
        assert!((54612..=54613).contains(&p.depth), "{}", p.depth);
        assert_eq!(p.inv_w, 21845);
        // x = 1 at depth 3: K / 3 = 1280 sub-pixels = 80 px right; y up is screen up.
        let q = t.project_vertex(Vec3::from_bits(1 << 16, 1 << 16, 0));
        assert_eq!((q.x, q.y), (1280, -1280));
    }

    #[test]
    fn flags_near_far_and_guard() {
        let t = Transform::new(&camera_240(), &pose(3));
        let behind = t.project_vertex(Vec3::from_bits(0, 0, 3 << 16));
        assert!(behind.outcode.intersects(Outcode::NEAR));
        let far = t.project_vertex(Vec3::from_bits(0, 0, -3 << 16));
        assert!(far.outcode.intersects(Outcode::FAR));
        let wide = t.project_vertex(Vec3::from_bits(20 << 16, 0, 0));
        assert!(wide.outcode.intersects(Outcode::GUARD_X));
        assert!(wide.outcode.intersects(Outcode::RIGHT));
        assert!(!wide.outcode.intersects(Outcode::GUARD_Y));
    }

    #[test]
    fn pose_validation() {
        let mut p = pose(3);
        assert!(p.validate().is_ok());
        p.scale = I16F16::ZERO;
        assert_eq!(p.validate(), Err(PoseError::ScaleOutOfRange));
        p.scale = I16F16::ONE;
        p.pivot = Vec3::from_bits(MAX_COORDINATE, 0, 0);
        assert_eq!(p.validate(), Err(PoseError::PivotOutOfRange));
    }

    #[test]
    fn viewer_direction_follows_the_rotation() {
        let p = Pose::turntable(
            Vec3::ZERO,
            I16F16::ONE,
            Angle::from_degrees(90),
            Angle::ZERO,
            I16F16::from_num(3),
        );
        // R_y(90) turns model +x to view -z (away from the camera), so the
        // side facing the camera is model -x.
        let minus_x = Direction::normalize([-1, 0, 0]);
        assert_eq!(p.viewer_in_model(), minus_x);
    }

    #[test]
    fn rejects_bad_parameters() {
        let vp = Viewport::new(240, 240).unwrap();
        assert!(Camera::perspective(vp, 40.0, 0.1, 10.0).is_ok());
        assert_eq!(
            Camera::perspective(vp, 0.5, 0.1, 10.0),
            Err(SetupError::FieldOfView)
        );
        assert_eq!(
            Camera::perspective(vp, f32::NAN, 0.1, 10.0),
            Err(SetupError::FieldOfView)
        );
        assert_eq!(
            Camera::perspective(vp, 40.0, 0.0, 10.0),
            Err(SetupError::DepthRange)
        );
        assert_eq!(
            Camera::perspective(vp, 40.0, 1.0, 1.0),
            Err(SetupError::DepthRange)
        );
        assert_eq!(
            Camera::perspective(vp, 40.0, 0.01, 100.0),
            Err(SetupError::DepthRange)
        );
        assert_eq!(
            Camera::perspective(vp, 40.0, 1.0, f32::INFINITY),
            Err(SetupError::DepthRange)
        );
    }

    /// xorshift64*, for the cases below.
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
        }

        /// Uniform in `[-1, 1)`, 16.16 bits.
        fn unit(&mut self) -> i32 {
            (self.next() >> 47) as i32 - (1 << 16)
        }
    }

    /// Where the narrow rotation is chosen, every vertex lands within one
    /// sub-pixel of where the exact path puts it (half a sub-pixel of
    /// error, and each path's own rounding), and its depth and perspective
    /// weight within a few units.
    #[test]
    fn narrow_rotation_stays_within_half_a_sub_pixel() {
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        let mut narrow = 0;
        let cases = 2000;
        for case in 0..cases {
            // Meshes of radius 2^-3 to 2^5 units about a centre within 8
            // units of the pivot, at scales 2^-3 to 2^3.
            let radius_bits = 13 + (rng.next() % 9) as u32; // 2^-3 .. 2^5 units
            let centre = [rng.unit() * 8, rng.unit() * 8, rng.unit() * 8];
            let mut positions = [Vec3::ZERO; 8];
            for (k, p) in positions.iter_mut().enumerate() {
                let c: [i32; 3] = core::array::from_fn(|i| {
                    let r = i64::from(rng.unit()) << radius_bits >> 16;
                    // Corners of the box first, so the sphere is reached.
                    let r = if k < 2 {
                        (1i64 << radius_bits) * (k as i64 * 2 - 1) / 2
                    } else {
                        r
                    };
                    (i64::from(centre[i]) + r) as i32
                });
                *p = Vec3::from_bits(c[0], c[1], c[2]);
            }
            let normals = [crate::math::Normal::PLUS_Z; 8];
            let mesh = Mesh::new(&positions, &normals, &[[0, 1, 2]]).unwrap();
            let scale = I16F16::from_bits(1 << (13 + rng.next() % 7));
            let (c, r) = mesh.bounding_sphere();
            let extent = (i64::from(r.to_bits()) * i64::from(scale.to_bits())) >> 16;
            let distance = (extent * (2 + (rng.next() % 16) as i64)) / 2 + (1 << 16);
            let pose = Pose {
                rotation: Rotation::about_x(Angle::from_degrees((rng.next() % 360) as i32))
                    .then_after(Rotation::about_y(Angle::from_degrees(
                        (rng.next() % 360) as i32,
                    ))),
                scale,
                pivot: if case % 2 == 0 { c } else { Vec3::ZERO },
                position: Vec3::from_bits(
                    rng.unit() / 4,
                    rng.unit() / 4,
                    -(distance.min(i64::from(i32::MAX / 4)) as i32),
                ),
            };
            let far = ((distance + 2 * extent) as f32 / 65536.0).min(32000.0);
            let near = (far / 4000.0).max(1.0 / 200.0);
            let vp = Viewport::new(240, 240).unwrap();
            let Ok(camera) = Camera::perspective(vp, 60.0, near, far) else {
                continue;
            };
            let fast = Transform::for_mesh(&camera, &pose, &mesh);
            if fast.narrow.is_none() {
                continue;
            }
            narrow += 1;
            let exact = Transform::new(&camera, &pose);
            for &p in &positions {
                let (a, b) = (fast.project_vertex(p), exact.project_vertex(p));
                // A side bit may flip only for a vertex on the viewport's edge.
                let on_edge = |v: i16| (i32::from(v).abs() - 240 * 8).abs() <= 1;
                assert!(
                    a.outcode == b.outcode
                        || (a.outcode & Outcode::CLIP == b.outcode & Outcode::CLIP
                            && (on_edge(b.x) || on_edge(b.y))),
                    "case {case}: {p:?}: {a:?} against {b:?}"
                );
                assert!(
                    (a.x - b.x).abs() <= 1 && (a.y - b.y).abs() <= 1,
                    "case {case}: {a:?} against {b:?}"
                );
                assert!(
                    (i32::from(a.depth) - i32::from(b.depth)).abs() <= 4
                        && (i32::from(a.inv_w) - i32::from(b.inv_w)).abs() <= 4,
                    "case {case}: {a:?} against {b:?}"
                );
            }
        }
        assert!(narrow * 4 > cases, "only {narrow} of {cases} cases narrow");
    }

    /// A floor through the near plane, near the camera for its size, keeps
    /// the exact path; the demo's teapot takes the narrow one.
    #[test]
    fn narrow_rotation_only_where_its_bound_holds() {
        let vp = Viewport::new(64, 64).unwrap();
        let camera = Camera::perspective(vp, 60.0, 0.1, 20.0).unwrap();
        let floor = [
            Vec3::from_bits(-10 << 16, -2 << 16, -10 << 16),
            Vec3::from_bits(10 << 16, -2 << 16, -10 << 16),
            Vec3::from_bits(0, -2 << 16, 10 << 16),
        ];
        let normals = [crate::math::Normal::PLUS_Z; 3];
        let mesh = Mesh::new(&floor, &normals, &[[0, 1, 2]]).unwrap();
        let identity = Pose {
            rotation: Rotation::IDENTITY,
            scale: I16F16::ONE,
            pivot: Vec3::ZERO,
            position: Vec3::ZERO,
        };
        assert!(
            Transform::for_mesh(&camera, &identity, &mesh)
                .narrow
                .is_none()
        );
        let far = Pose {
            position: Vec3::from_bits(0, 0, -15 << 16),
            ..identity
        };
        assert!(Transform::for_mesh(&camera, &far, &mesh).narrow.is_none());

        use crate::setup::{demo, shapes};
        const SIZE: (usize, usize) = shapes::icosphere_size(2);
        let mut storage = crate::mesh::MeshStorage::<{ SIZE.0 }, { SIZE.1 }>::new();
        let mut builder = storage.builder();
        shapes::icosphere(&mut builder, 2).unwrap();
        let sphere = builder.finish().unwrap();
        let camera = demo::camera(Viewport::new(240, 240).unwrap(), demo::DISTANCE).unwrap();
        for frame in 0..8 {
            let pose = demo::pose(&sphere, Angle::ZERO, frame, 8, demo::DISTANCE);
            assert!(
                Transform::for_mesh(&camera, &pose, &sphere)
                    .narrow
                    .is_some()
            );
        }
    }

    #[test]
    fn focal_constant() {
        let vp = Viewport::new(240, 240).unwrap();
        // fov 90: f = 1, K = 8 * 240 = 1920.
        let c = Camera::perspective(vp, 90.0, 1.0, 5.0).unwrap();
        assert!((c.focal_q8 - 1920 * 256).abs() <= 256, "{}", c.focal_q8);
        assert_eq!((c.near, c.far), (1 << 16, 5 << 16));
    }
}
