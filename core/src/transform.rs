//! Model, view and perspective projection in fixed point: the vertex pass.
//!
//! A vertex `p` (16.16, model space) goes to view space by the [`Pose`],
//!
//! ```text
//! v = position + scale * R * (p - pivot)        (camera at the origin, looking down -z)
//! ```
//!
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
use crate::math::wide::mul_i32;
use crate::math::{I16F16, Q15_ONE, Rotation, Vec3, normalize_q15, trig::Angle};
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
    /// `K = 8 f H` in Q8 (sub-pixels per view unit at depth 1, times 256).
    pub(crate) focal_q8: i64,
    /// Near and far distances, 16.16 bits.
    pub(crate) near: i64,
    pub(crate) far: i64,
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
        if !(k > 0.0 && k < (1 << 20) as f32) {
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
            near,
            far,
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
        I16F16::from_bits(self.near as i32)
    }

    /// Far clipping distance.
    pub fn far(&self) -> I16F16 {
        I16F16::from_bits(self.far as i32)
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

    /// A view-space direction (Q15, any length) rotated into model space and
    /// normalised to a Q15 unit vector; `None` for zero.
    pub fn to_model(&self, view_direction: [i32; 3]) -> Option<[i32; 3]> {
        let d = self.rotation.transpose_apply(view_direction);
        normalize_q15(d.map(i64::from))
    }

    /// The direction towards the viewer (at infinity, +z in view space), in
    /// model space, Q15.
    pub fn viewer_in_model(&self) -> Option<[i32; 3]> {
        self.to_model([0, 0, Q15_ONE])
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
    camera: Camera,
    /// Bits of `K` in Q8: `(K r) >> k_shift` is in `[2^29, 2^31)` for a
    /// reciprocal mantissa `r` in `[2^30, 2^31)`.
    k_shift: u32,
}

impl Transform {
    pub(crate) fn new(camera: &Camera, pose: &Pose) -> Self {
        let s = i64::from(pose.scale.to_bits());
        Self {
            m: pose
                .rotation
                .0
                .map(|row| row.map(|r| ((s * i64::from(r)) >> 22) as i32)),
            pivot: pose.pivot.to_bits(),
            position: pose.position.to_bits().map(i64::from),
            camera: *camera,
            k_shift: 64 - camera.focal_q8.max(1).leading_zeros(),
        }
    }

    /// Model space to view space. With coordinates and the pivot below 2^28
    /// bits (so their differences below 2^29) and the scale below 128 (so
    /// `scale R` in Q24 below 2^31), each product is a 32 x 32 multiply and the
    /// sums fit an `i64`; view coordinates saturate at +-(32768 - 2^-16)
    /// units, so they and their negations fit an `i32`.
    pub(crate) fn clip_coords(&self, p: Vec3) -> ClipVertex {
        // Both below 2^28 in magnitude: the difference fits an i32.
        let p = p.to_bits();
        let d: [i32; 3] = core::array::from_fn(|k| p[k] - self.pivot[k]);
        // |m| < 2^31 (scale below 128) and |d| < 2^29: 32 x 32 products.
        let view: [i32; 3] = core::array::from_fn(|i| {
            let r = self.m[i];
            let sum = mul_i32(r[0], d[0]) + mul_i32(r[1], d[1]) + mul_i32(r[2], d[2]);
            saturate_i32((sum >> 24) + self.position[i])
        });
        ClipVertex {
            x: view[0],
            y: -view[1],
            w: -view[2],
        }
    }

    /// Screen coordinates (sub-pixels from the centre) of a vertex with
    /// `w >= near`, through `rc = 1 / w = r / 2^e`: `x = K v.x / w`, rounded,
    /// and the outcode bits of the viewport sides and the guard band. With
    /// `kr = (K r) >> k_shift` (in `[2^29, 2^31)`, once per vertex) each
    /// coordinate is one 32 x 32 multiply: `x = v.x kr / 2^(e + 8 - k_shift)`.
    fn screen(&self, c: &ClipVertex, rc: Reciprocal) -> (i32, i32, Outcode) {
        let vp = self.camera.viewport;
        let kr = (mul_i32(self.camera.focal_q8 as i32, rc.mantissa()) >> self.k_shift) as i32;
        let shift = rc.exponent() + 8 - self.k_shift;
        let mut code = Outcode::NONE;
        let mut axis = |v: i32, half: i32, low: Outcode, high: Outcode, out: Outcode| -> i32 {
            // Saturated: beyond the guard band either way, same outcode.
            let s = saturate_i32((mul_i32(v, kr) + (1 << (shift - 1))) >> shift);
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
        let w = c.w.max(self.camera.near.max(1) as i32);
        let rc = Reciprocal::new(w as u32);
        let (x, y, _) = self.screen(c, rc);
        self.project_with(x, y, rc, outcode)
    }

    /// [`Self::project`] with the screen position and the reciprocal of `w`
    /// already at hand.
    fn project_with(&self, x: i32, y: i32, rc: Reciprocal, outcode: Outcode) -> ProjectedVertex {
        let cam = &self.camera;
        // near / w <= 1 (w >= near) to within 2^-28: the ratio fits an i32.
        let near_w = (rc.ratio(cam.near as i32, 30) as i32).min(1 << 30); // Q30
        let inv_w = (((mul_i32(near_w, 65535) + (1 << 29)) >> 30) as i32).clamp(1, 65535) as u16;
        // Kept within 1..=65534 so interpolation (exact to within a fraction
        // of a unit between the vertices) never leaves 0..=65535, and 65535
        // stays free for empty pixels.
        let shift = cam.depth_shift;
        // Below 65535 * 4096 / 4095 < 2^17 (far / near <= 4096): an i32.
        let depth = (((mul_i32(cam.depth_scale, (1 << 30) - near_w) + (1 << (shift - 1))) >> shift)
            as i32)
            .clamp(1, 65534) as u16;
        ProjectedVertex {
            x: x.clamp(-GUARD, GUARD) as i16,
            y: y.clamp(-GUARD, GUARD) as i16,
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
        if i64::from(c.w) < cam.near {
            return flagged(Outcode::NEAR);
        }
        let far = if i64::from(c.w) > cam.far {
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
        assert_eq!(p.viewer_in_model(), Some([-Q15_ONE, 0, 0]));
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

    #[test]
    fn focal_constant() {
        let vp = Viewport::new(240, 240).unwrap();
        // fov 90: f = 1, K = 8 * 240 = 1920.
        let c = Camera::perspective(vp, 90.0, 1.0, 5.0).unwrap();
        assert!((c.focal_q8 - 1920 * 256).abs() <= 256, "{}", c.focal_q8);
        assert_eq!((c.near, c.far), (1 << 16, 5 << 16));
    }
}
