//! Rendering helpers for tests and benchmarks.

use embedded_graphics::pixelcolor::RgbColor;
use glisten::setup::{Budget, DirectionalLight, Lighting, Material};
use glisten::{
    Camera, Mesh, OutputColor, Pose, ProjectedVertex, RenderBuffers, RenderOptions, Scene, Shading,
    ShadingMode, Stats, Viewport,
};

use crate::image::Image;

/// One rendered frame.
#[derive(Debug)]
pub struct Rendered<C> {
    /// The frame.
    pub image: Image<C>,
    /// The renderer's counters for it.
    pub stats: Stats,
    /// The vertex pass's output, for the reference renderer.
    pub vertices: Vec<ProjectedVertex>,
}

/// Everything but the mesh and the pose.
#[derive(Clone, Debug)]
pub struct Stage {
    /// The surface.
    pub material: Material,
    /// Ambient and lights.
    pub lighting: Lighting,
    /// The frame's size.
    pub viewport: Viewport,
    /// Vertical field of view, degrees.
    pub fov_y_degrees: f32,
    /// Camera distance from the model's centre.
    pub distance: f32,
}

impl Stage {
    /// The demo scene at `size` x `size`, with `material`.
    pub fn demo(size: u16, material: Material) -> Self {
        Self {
            material,
            lighting: glisten::setup::demo::lighting(),
            viewport: Viewport::new(size, size).expect("viewport"),
            fov_y_degrees: glisten::setup::demo::FOV_Y_DEGREES,
            distance: glisten::setup::demo::DISTANCE,
        }
    }

    /// The same with these lights (and the demo ambient).
    pub fn with_lights(mut self, lights: &[DirectionalLight]) -> Self {
        let mut lighting = Lighting::new(glisten::setup::demo::AMBIENT);
        for &l in lights {
            lighting = lighting.with_light(l).expect("at most 4 lights");
        }
        self.lighting = lighting;
        self
    }

    /// The perspective camera, its clip planes 1.5 either side of the
    /// model's centre.
    pub fn camera(&self) -> Camera {
        let (near, far) = glisten::setup::demo::clip_planes(self.distance);
        Camera::perspective(self.viewport, self.fov_y_degrees, near, far).expect("camera")
    }

    /// The shading of the material and lights, with the default error
    /// budget.
    pub fn shading<C: OutputColor>(&self) -> Shading<C> {
        Shading::new(&self.material, &self.lighting, Budget::default()).expect("shading")
    }
}

/// Renders `mesh` at `pose` in `mode`, in bands of `band_rows` rows
/// (`0`: the whole frame) with per-triangle bins, auditing the classifier
/// in blinn mode.
pub fn render<C: OutputColor + RgbColor>(
    mesh: Mesh<'_>,
    shading: &Shading<C>,
    camera: &Camera,
    pose: &Pose,
    mode: ShadingMode,
    band_rows: usize,
) -> Rendered<C> {
    render_with(
        mesh,
        shading,
        camera,
        pose,
        mode,
        band_rows,
        Some(2 * mesh.triangle_count()),
    )
}

/// [`render`] through [`RenderBuffers`] with `bins` bytes of bins (none
/// for `None`: every band walks every triangle).
pub fn render_with<C: OutputColor + RgbColor>(
    mesh: Mesh<'_>,
    shading: &Shading<C>,
    camera: &Camera,
    pose: &Pose,
    mode: ShadingMode,
    band_rows: usize,
    bins: Option<usize>,
) -> Rendered<C> {
    let vp = camera.viewport();
    let (w, h) = (usize::from(vp.width()), usize::from(vp.height()));
    let rows = if band_rows == 0 { h } else { band_rows };
    let mut colors = vec![C::BLACK; w * rows];
    let mut depths = vec![0u16; w * rows];
    let mut vertices = vec![ProjectedVertex::default(); mesh.vertex_count()];
    let mut image = Image::new(w as u32, h as u32);
    let scene = Scene {
        mesh,
        shading,
        camera,
    };
    let mut options = RenderOptions::new(C::BLACK).with_mode(mode);
    options.audit = true;
    let mut bins = vec![0u8; bins.unwrap_or(0)];
    let stats = RenderBuffers::new(&mut vertices, &mut colors, &mut depths, &mut bins)
        .render(&scene, pose, options, &mut image)
        .expect("render");
    assert_eq!(image.writes, w * h, "every pixel is written exactly once");
    Rendered {
        image,
        stats,
        vertices,
    }
}

/// The light direction (view space) whose half vector with the viewer at
/// +z is `h` (view space): `L = 2 (H.V) H - V`.
pub fn light_for_half_vector(h: [f64; 3]) -> [f32; 3] {
    let n = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
    let h = h.map(|c| c / n);
    let hv = h[2];
    [2.0 * hv * h[0], 2.0 * hv * h[1], 2.0 * hv * h[2] - 1.0].map(|c| c as f32)
}

/// Checks the counters' identities for one frame with `lights` lights.
pub fn check_stats(stats: &Stats, lights: u32) {
    assert_eq!(
        stats.specular_evaluated + stats.specular_skipped,
        stats.pixels_shaded * lights,
        "{stats:?}"
    );
    assert_eq!(
        stats.triangles_blinn + stats.triangles_lambert,
        stats.triangles_rasterized,
        "{stats:?}"
    );
    assert_eq!(
        stats.triangles_culled + stats.triangles_rasterized,
        stats.triangles,
        "{stats:?}"
    );
    assert!(stats.triangles_clipped <= stats.triangles_rasterized);
    assert!(stats.specular_tested <= stats.pixels_shaded * lights);
}
