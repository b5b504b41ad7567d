//! Building a [`Camera`] from a field of view and clipping distances.

use micromath::F32Ext;

use super::{SetupError, round};
use crate::transform::{Camera, MAX_DEPTH_RATIO, Viewport};

impl Camera {
    /// A perspective camera for `viewport` with a vertical field of view of
    /// `fov_y_degrees` and clipping distances `near < far` (view units), with
    /// square pixels.
    ///
    /// The focal constant is `K = 8 f H` with `f = 1 / tan(fov_y / 2)` (see
    /// [`crate::transform`]), kept in Q8 and bounded by 2^20 so the vertex
    /// pass's products fit an `i64`. `far / near` is bounded by 4096 to keep
    /// 4 significant bits of the perspective weight of the farthest vertex.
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
}

#[cfg(test)]
mod tests {
    use super::*;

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
