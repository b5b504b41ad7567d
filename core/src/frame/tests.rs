//! The frame's parts together, on small built-in meshes: every way of
//! drawing (plain, binned with any number of bins, band by band, binned band
//! by band, through the storage types) gives the same pixels and counters.

extern crate std;

use std::vec;
use std::vec::Vec;

use embedded_graphics::mock_display::MockDisplay;
use embedded_graphics::pixelcolor::{Rgb565, RgbColor};
use embedded_graphics::prelude::{DrawTarget, Point};

use super::memo::Memoized;
use super::*;
use crate::math::trig::Angle;
use crate::setup::shapes::tests::Buffers;
use crate::setup::{Budget, Material, demo, shapes};

const SIZE: u16 = 48;

/// A 48 x 48 view of a mesh, in the demo camera (`demo::clip_planes` of the
/// demo distance).
struct Fixture {
    buffers: Buffers,
    shading: Shading<Rgb565>,
    camera: Camera,
}

impl Fixture {
    fn icosphere() -> Self {
        let mut buffers = Buffers::new(shapes::icosphere_size(4));
        shapes::icosphere(&mut buffers.builder(), 4).unwrap();
        Self::with(buffers)
    }

    fn torus() -> Self {
        let mut buffers = Buffers::new(shapes::torus_size(24, 12));
        shapes::torus(&mut buffers.builder(), 24, 12, 0.4).unwrap();
        Self::with(buffers)
    }

    /// A torus of 4,096 triangles: in the 48-pixel frame most are below a
    /// pixel, and many cover no pixel centre.
    fn fine_torus() -> Self {
        let mut buffers = Buffers::new(shapes::torus_size(64, 32));
        shapes::torus(&mut buffers.builder(), 64, 32, 0.4).unwrap();
        Self::with(buffers)
    }

    fn with(buffers: Buffers) -> Self {
        let viewport = Viewport::new(SIZE, SIZE).unwrap();
        Self {
            buffers,
            shading: Shading::new(&Material::PLASTIC, &demo::lighting(), Budget::default())
                .unwrap(),
            camera: demo::camera(viewport, demo::DISTANCE).unwrap(),
        }
    }

    fn mesh(&self) -> Mesh<'_> {
        Mesh::new(
            &self.buffers.positions,
            &self.buffers.normals,
            &self.buffers.triangles,
        )
        .unwrap()
    }

    fn scene(&self) -> Scene<'_, Rgb565> {
        Scene {
            mesh: self.mesh(),
            shading: &self.shading,
            camera: &self.camera,
        }
    }

    fn pose(&self, frame: u32, distance: f32) -> Pose {
        demo::pose(&self.mesh(), Angle::ZERO, frame, 12, distance)
    }
}

fn display() -> MockDisplay<Rgb565> {
    MockDisplay::new()
}

/// The pixels of a display, row-major.
fn pixels(d: &MockDisplay<Rgb565>) -> Vec<Option<Rgb565>> {
    let s = i32::from(SIZE);
    (0..s * s)
        .map(|i| d.get_pixel(Point::new(i % s, i / s)))
        .collect()
}

/// Draws with `draw`, returning the pixels and the counters.
fn drawn(
    fx: &Fixture,
    pose: &Pose,
    options: RenderOptions<Rgb565>,
    rows: u16,
    draw: impl FnOnce(
        &mut Frame<'_, '_, Rgb565>,
        &mut BandBuffer<'_, Rgb565>,
        &mut MockDisplay<Rgb565>,
    ) -> Stats,
) -> (Vec<Option<Rgb565>>, Stats) {
    let scene = fx.scene();
    let mut vertices = vec![ProjectedVertex::default(); scene.mesh.vertex_count()];
    let pixels_n = usize::from(SIZE) * usize::from(rows);
    let (mut color, mut depth) = (vec![Rgb565::BLACK; pixels_n], vec![0; pixels_n]);
    let mut band = BandBuffer::new(&mut color, &mut depth, SIZE).unwrap();
    let mut frame = Frame::new(&scene, pose, options, &mut vertices).unwrap();
    let mut d = display();
    let stats = draw(&mut frame, &mut band, &mut d);
    (pixels(&d), stats)
}

/// Writes band rows `first ..` (`rows` of them) of `band` into `d`.
fn put_band(d: &mut MockDisplay<Rgb565>, band: &BandBuffer<'_, Rgb565>, first: u16, rows: usize) {
    let area = Rectangle::new(
        Point::new(0, i32::from(first)),
        Size::new(u32::from(SIZE), rows as u32),
    );
    d.fill_contiguous(&area, band.colors(rows).iter().copied())
        .unwrap();
}

const MODES: [ShadingMode; 5] = [
    ShadingMode::Blinn,
    ShadingMode::Lambert,
    ShadingMode::Cutoff,
    ShadingMode::Adaptive,
    ShadingMode::Paper,
];

#[test]
fn every_way_of_drawing_agrees() {
    let mut memo_filled = 0;
    for fx in [
        Fixture::icosphere(),
        Fixture::torus(),
        Fixture::fine_torus(),
    ] {
        // 3.3: in view; 2.5: clipped by the near plane, 5 by the far one;
        // moved left, part of it beyond the viewport's left side, but
        // nothing clipped.
        for (frame, distance, dx) in [(0, 3.3, 0.0), (5, 2.5, 0.0), (7, 5.0, 0.0), (3, 3.3, -1.6)] {
            let pose = placed(fx.pose(frame, distance), 1.0, dx, 0.0);
            if dx != 0.0 {
                // Triangles that `reach` rejects in a frame that clips
                // nothing: the binned walks skip that test there.
                let scene = fx.scene();
                let mut vertices = vec![ProjectedVertex::default(); scene.mesh.vertex_count()];
                let options = RenderOptions::new(Rgb565::BLACK);
                let frame = Frame::new(&scene, &pose, options, &mut vertices).unwrap();
                assert!(frame.unclipped);
                let beyond = |t: &&crate::mesh::Triangle| {
                    let [a, b, c] = t.map(|i| frame.vertices()[usize::from(i)].outcode);
                    (a & b & c).intersects(Outcode::LEFT)
                };
                assert!(fx.mesh().triangles().iter().filter(beyond).count() > 0);
            }
            for mode in MODES {
                let options = RenderOptions::new(Rgb565::BLACK).with_mode(mode);
                let whole = drawn(&fx, &pose, options, SIZE, |f, b, d| f.draw(b, d).unwrap());
                assert!(whole.1.pixels_shaded > 0);
                assert_eq!(whole.1.triangles_clipped > 0, distance != 3.3);
                assert_eq!(
                    whole.1.triangles_rasterized + whole.1.triangles_culled,
                    whole.1.triangles
                );
                for rows in [1u16, 5, 8, 16, SIZE] {
                    let plain = drawn(&fx, &pose, options, rows, |f, b, d| f.draw(b, d).unwrap());
                    assert_eq!(plain, whole, "{mode:?}, {rows} rows, plain");
                    // 4096 bytes and the last two hold a drawable list.
                    let t = fx.mesh().triangle_count();
                    let listed = Bins::list_bytes(t) + Bins::memo_bytes(t);
                    for bytes in [2usize, 3, 10, 64, 4096, listed + 2, listed + 40] {
                        let binned = drawn(&fx, &pose, options, rows, |f, b, d| {
                            f.draw_binned(b, &mut vec![0; bytes], d).unwrap()
                        });
                        assert_eq!(binned, whole, "{mode:?}, {rows} rows, {bytes} B of bins");
                    }
                    let by_band = drawn(&fx, &pose, options, rows, |f, b, d| {
                        let mut row = 0;
                        while row < SIZE {
                            let n = f.render_band(b, row).unwrap();
                            put_band(d, b, row, n);
                            row += n as u16;
                        }
                        assert_eq!(f.render_band(b, SIZE).unwrap(), 0);
                        f.stats()
                    });
                    assert_eq!(by_band, whole, "{mode:?}, {rows} rows, render_band");
                    for list in [0, Bins::list_bytes(t)] {
                        let binned_by_band = drawn(&fx, &pose, options, rows, |f, b, d| {
                            // With a classification memo: the odd bands fill it,
                            // the even ones read it.
                            let memo = Bins::memo_bytes(fx.mesh().triangle_count());
                            let mut bins = vec![0u8; 40 + memo + list];
                            let bins = f.bin(&mut bins, b.rows()).unwrap();
                            assert!(bins.is_binned() && bins.memo.is_some());
                            assert_eq!(bins.is_listed(), list > 0);
                            // Odd bands first, then even ones, as on two cores.
                            for parity in [1, 0] {
                                let mut row = parity * rows;
                                while row < SIZE {
                                    let n = f.render_band_binned(b, row, &bins).unwrap();
                                    put_band(d, b, row, n);
                                    row += 2 * rows;
                                }
                            }
                            let memo = bins.memo.unwrap();
                            let tiers = (0..fx.mesh().triangle_count())
                                .map(|i| {
                                    memo.slot(fx.mesh().triangles(), &fx.mesh().triangles()[i])
                                })
                                .filter(|slot| slot.get() != Memoized::Unknown)
                                .count();
                            // Only adaptive frames classify through it, and
                            // all those with a Lambert triangle did.
                            let stats = f.stats();
                            if mode != ShadingMode::Adaptive {
                                assert_eq!(tiers, 0, "{mode:?}");
                            } else if stats.triangles_lambert > 0 {
                                assert!(tiers > 0);
                                memo_filled += 1;
                            }
                            stats
                        });
                        assert_eq!(
                            binned_by_band, whole,
                            "{mode:?}, {rows} rows, binned bands, {list} B of list"
                        );
                    }
                }
            }
        }
    }
    assert!(
        memo_filled > 0,
        "no frame classified a triangle through the memo"
    );
}

#[test]
fn bands_off_the_bins_grid_are_still_drawn_whole() {
    // Bins for 8-row bands, bands of 5 rows: each band walks the chunks of
    // the bins' bands it overlaps.
    let fx = Fixture::torus();
    let pose = fx.pose(3, 3.3);
    let options = RenderOptions::new(Rgb565::BLACK);
    let whole = drawn(&fx, &pose, options, SIZE, |f, b, d| f.draw(b, d).unwrap());
    let odd = drawn(&fx, &pose, options, 5, |f, b, d| {
        let mut bins = [0u8; 64];
        let bins = f.bin(&mut bins, 8).unwrap();
        let mut row = 0;
        while row < SIZE {
            let n = f.render_band_binned(b, row, &bins).unwrap();
            put_band(d, b, row, n);
            row += n as u16;
        }
        f.stats()
    });
    assert_eq!(odd, whole);
}

#[test]
fn binning_pass_spans() {
    let fx = Fixture::fine_torus();
    let scene = fx.scene();
    let pose = fx.pose(0, 3.3);
    let mut vertices = vec![ProjectedVertex::default(); scene.mesh.vertex_count()];
    let mut frame = Frame::new(
        &scene,
        &pose,
        RenderOptions::new(Rgb565::BLACK),
        &mut vertices,
    )
    .unwrap();
    let n = scene.mesh.triangle_count();
    // One chunk per triangle: each span is its footprint's bands, or empty.
    let mut bytes = vec![0u8; 2 * n + Bins::memo_bytes(n)];
    let bins = frame.bin(&mut bytes, 8).unwrap();
    assert_eq!((bins.chunk, bins.spans.len()), (1, 2 * n));
    assert!(bins.memo.is_some());
    let height = i32::from(SIZE);
    let index = BandIndex::new(8, height);
    // Without a list the pass leaves the scan of small boxes to the walk:
    // the spans and the count are those of the footprint's bounds.
    let mut culled = 0;
    let mut drawable = Vec::new();
    for (i, (tri, span)) in scene
        .mesh
        .triangles()
        .iter()
        .zip(bins.spans.chunks_exact(2))
        .enumerate()
    {
        let [a, b, c] = tri.map(|i| frame.vertices()[usize::from(i)]);
        let screen = [a, b, c].map(|v| (i32::from(v.x), i32::from(v.y)));
        match crate::raster::Footprint::bounds(screen, frame.viewport()) {
            Some(f) => assert_eq!(span, [index.of(f.y_min), index.of(f.y_max)]),
            None => {
                assert_eq!(span, [u8::MAX, 0]);
                culled += 1;
            }
        }
        if crate::raster::Footprint::new(screen, frame.viewport()).is_some() {
            drawable.push(i);
        }
    }
    assert!(culled > 0 && culled < n);
    assert_eq!(frame.stats().triangles_culled as usize, culled);
    assert!(
        drawable.len() < n - culled,
        "no small triangle misses its centres"
    );
    // With a drawable list as well: its entries are the triangles that pass
    // the whole cull test, scan included, in mesh order, and chunk k's span
    // is the union of its entries' bands.
    let spans: Vec<[u8; 2]> = bins.spans.chunks_exact(2).map(|s| [s[0], s[1]]).collect();
    let mut listed_bytes = vec![0u8; 2 * 3 + Bins::list_bytes(n) + Bins::memo_bytes(n)];
    let listed = frame.bin(&mut listed_bytes, 8).unwrap();
    assert!(listed.is_listed() && listed.memo.is_some());
    let entries: Vec<usize> = listed
        .list
        .unwrap()
        .chunks_exact(2)
        .map(|e| usize::from(u16::from_le_bytes([e[0], e[1]])))
        .collect();
    assert_eq!(entries, drawable);
    assert_eq!(listed.chunk, n.div_ceil(3));
    for (chunk, span) in entries
        .chunks(listed.chunk)
        .zip(listed.spans.chunks_exact(2))
    {
        let first = chunk.iter().map(|&i| spans[i][0]).min().unwrap();
        let last = chunk.iter().map(|&i| spans[i][1]).max().unwrap();
        assert_eq!(span, [first, last]);
    }
    assert_eq!(listed.spans.len() / 2, entries.len().div_ceil(listed.chunk));
    // Fewer bins: chunks of several triangles, spans their union.
    let bins = frame.bin(&mut bytes[..10], 8).unwrap();
    assert_eq!(bins.chunk, n.div_ceil(5));
    assert!(bins.memo.is_none(), "too few bytes for a memo and a chunk");
    for span in bins.spans.chunks_exact(2) {
        assert!(span[0] <= span[1] && span[1] < 6, "{span:?}");
    }
    // 1-row bands of a 48-row frame are binned; no triangles: nothing to do.
    assert!(frame.bin(&mut bytes, 1).unwrap().is_binned());
    assert_eq!(
        frame.bin(&mut [0], 8).unwrap_err(),
        RenderError::Buffer(BufferError::BinsTooSmall {
            needed: 2,
            available: 1
        })
    );
}

#[test]
fn storage_renders_as_frame_does() {
    let fx = Fixture::icosphere();
    let (vertices, triangles) = shapes::icosphere_size(4);
    assert!(triangles > 0);
    let pose = fx.pose(2, 3.3);
    for mode in MODES {
        let options = RenderOptions::new(Rgb565::BLACK).with_mode(mode);
        let whole = drawn(&fx, &pose, options, SIZE, |f, b, d| f.draw(b, d).unwrap());
        // 162 vertices, 6 rows of 48 pixels, 32 bytes of bins.
        assert_eq!(vertices, 162);
        let mut storage = RenderStorage::<Rgb565, 162, { 48 * 6 }, 32>::new(Rgb565::BLACK);
        let mut d = display();
        let stats = storage.render(&fx.scene(), &pose, options, &mut d).unwrap();
        assert_eq!((pixels(&d), stats), whole, "{mode:?}");
        // No bins: unbinned, the same.
        let mut storage = RenderStorage::<Rgb565, 162, { 48 * 6 }, 0>::new(Rgb565::BLACK);
        let mut d = display();
        let mut called = false;
        let stats = storage
            .render_with(&fx.scene(), &pose, options, &mut d, || called = true)
            .unwrap();
        assert!(called);
        assert_eq!((pixels(&d), stats), whole, "{mode:?}, unbinned");
    }
}

#[test]
fn storage_capacity_errors() {
    let fx = Fixture::icosphere();
    let pose = fx.pose(0, 3.3);
    let options = RenderOptions::new(Rgb565::BLACK);
    let scene = fx.scene();
    let mut d = display();
    let mut few_vertices = RenderStorage::<Rgb565, 100, { 48 * 6 }, 32>::new(Rgb565::BLACK);
    assert_eq!(
        few_vertices.render(&scene, &pose, options, &mut d),
        Err(RenderError::Buffer(BufferError::VertexBufferTooSmall {
            needed: 162,
            available: 100
        }))
    );
    let mut narrow = RenderStorage::<Rgb565, 162, 40, 32>::new(Rgb565::BLACK);
    assert_eq!(
        narrow.render(&scene, &pose, options, &mut d),
        Err(RenderError::Buffer(BufferError::BandTooSmall {
            width: 48,
            available: 40
        }))
    );
    let mut one_bin_byte = RenderStorage::<Rgb565, 162, 48, 1>::new(Rgb565::BLACK);
    assert_eq!(
        one_bin_byte.render(&scene, &pose, options, &mut d),
        Err(RenderError::Buffer(BufferError::BinsTooSmall {
            needed: 2,
            available: 1
        }))
    );
    // Nothing was drawn.
    assert!(pixels(&d).iter().all(Option::is_none));
    // A storage in a static, all zero bytes.
    static EMPTY: RenderStorage<Rgb565, 4, 16, 8> = RenderStorage::new(Rgb565::BLACK);
    assert!(EMPTY.bins.iter().all(|&b| b == 0) && EMPTY.depth.iter().all(|&z| z == 0));
}

#[test]
fn bands_past_the_bottom_render_nothing() {
    let fx = Fixture::icosphere();
    let pose = fx.pose(0, 3.3);
    let (_, stats) = drawn(
        &fx,
        &pose,
        RenderOptions::new(Rgb565::BLACK),
        8,
        |f, b, _| {
            assert_eq!(f.render_band(b, SIZE).unwrap(), 0);
            assert_eq!(f.render_band(b, u16::MAX).unwrap(), 0);
            assert_eq!(f.render_band(b, 44).unwrap(), 4);
            f.stats()
        },
    );
    assert!(stats.pixels_shaded < 48 * 4);
}

/// Renders `objects` through buffers of `rows`-row bands and `bins` bytes
/// of bins, returning the pixels and the counters.
fn objects_drawn(
    camera: &Camera,
    objects: &[Object<'_, Rgb565>],
    options: RenderOptions<Rgb565>,
    rows: u16,
    bins: usize,
) -> (Vec<Option<Rgb565>>, Stats) {
    let vertex_count = objects.iter().map(|o| o.mesh.vertex_count()).sum();
    let mut vertices = vec![ProjectedVertex::default(); vertex_count];
    let pixels_n = usize::from(SIZE) * usize::from(rows);
    let (mut color, mut depth) = (vec![Rgb565::BLACK; pixels_n], vec![0; pixels_n]);
    let mut bins = vec![0u8; bins];
    let mut buffers = RenderBuffers::new(&mut vertices, &mut color, &mut depth, &mut bins);
    let mut d = display();
    let stats = buffers
        .render_objects(camera, objects, options, &mut d)
        .unwrap();
    (pixels(&d), stats)
}

/// `pose` shrunk to `scale` of its size and moved by `dx` units sideways
/// and `dz` units away from the camera.
fn placed(mut pose: Pose, scale: f32, dx: f32, dz: f32) -> Pose {
    use crate::math::I16F16;
    pose.scale *= I16F16::from_num(scale);
    pose.position.x += I16F16::from_num(dx);
    pose.position.z -= I16F16::from_num(dz);
    pose
}

#[test]
fn one_object_renders_what_render_renders() {
    let fx = Fixture::torus();
    let pose = fx.pose(4, 3.3);
    for mode in MODES {
        let options = RenderOptions::new(Rgb565::BLACK).with_mode(mode);
        for (rows, bins) in [(SIZE, 0), (8, 64), (1, 4096)] {
            let whole = drawn(&fx, &pose, options, rows, |f, b, d| {
                f.draw_binned(b, &mut vec![0; bins.max(2)], d).unwrap()
            });
            let object = Object {
                mesh: fx.mesh(),
                shading: &fx.shading,
                pose,
            };
            let one = objects_drawn(&fx.camera, &[object], options, rows, bins);
            assert_eq!(one, whole, "{mode:?}, {rows} rows, {bins} B of bins");
        }
    }
}

#[test]
fn objects_side_by_side_are_each_drawn_as_alone() {
    // A shiny sphere on the left, a matte torus on the right, far enough
    // apart that no pixel is both's: together they draw what each draws
    // alone, and count the sums, with each material's own cut-offs.
    let sphere = Fixture::icosphere();
    let torus = Fixture::torus();
    let matte = Shading::new(
        &Material::new([0.2, 0.5, 0.9], 0.1, 0.8, 0.3, 8),
        &demo::lighting(),
        Budget::default(),
    )
    .unwrap();
    let objects = [
        Object {
            mesh: sphere.mesh(),
            shading: &sphere.shading,
            pose: placed(sphere.pose(0, 3.3), 0.45, -0.6, 0.0),
        },
        Object {
            mesh: torus.mesh(),
            shading: &matte,
            pose: placed(torus.pose(3, 3.3), 0.45, 0.6, 0.0),
        },
    ];
    let camera = &sphere.camera;
    let mut blinn = None;
    for mode in MODES {
        let options = RenderOptions::new(Rgb565::BLACK).with_mode(mode);
        let both = objects_drawn(camera, &objects, options, 8, 64);
        let left = objects_drawn(camera, &objects[..1], options, 8, 64);
        let right = objects_drawn(camera, &objects[1..], options, 8, 64);
        let (mut sum, mut union) = (left.1, left.0.clone());
        sum += right.1;
        for (i, (l, r)) in left.0.iter().zip(&right.0).enumerate() {
            let background = Some(Rgb565::BLACK);
            assert!(*l == background || *r == background, "pixel {i} is both's");
            if *l == background {
                union[i] = *r;
            }
        }
        assert!(left.1.pixels_shaded > 100 && right.1.pixels_shaded > 100);
        assert_eq!(both, (union, sum), "{mode:?}");
        match mode {
            // MODES has blinn first.
            ShadingMode::Blinn => blinn = Some(both),
            ShadingMode::Adaptive => {
                let (pixels, stats) = blinn.clone().unwrap();
                // The floor, and within 1 LSB of blinn per channel.
                assert!(stats.specular_significant.unwrap() > 0);
                assert_eq!(Some(both.1.specular_evaluated), stats.specular_significant);
                for (a, b) in both.0.iter().zip(&pixels) {
                    let (a, b) = (a.unwrap(), b.unwrap());
                    assert!(a.r().abs_diff(b.r()) <= 1, "{a:?} vs {b:?}");
                    assert!(a.g().abs_diff(b.g()) <= 1, "{a:?} vs {b:?}");
                    assert!(a.b().abs_diff(b.b()) <= 1, "{a:?} vs {b:?}");
                }
            }
            _ => {}
        }
    }
}

#[test]
fn the_nearer_object_hides_the_farther() {
    // The same sphere twice, one half a unit behind the other and a little
    // to the side: in either order, the front one is whole and the back one
    // shows only beside it.
    let fx = Fixture::icosphere();
    let front = placed(fx.pose(0, 3.3), 0.5, 0.0, 0.0);
    let back = placed(fx.pose(0, 3.3), 0.5, 0.4, 0.5);
    let object = |pose| Object {
        mesh: fx.mesh(),
        shading: &fx.shading,
        pose,
    };
    let options = RenderOptions::new(Rgb565::BLACK);
    let alone = objects_drawn(&fx.camera, &[object(front)], options, 8, 64);
    let behind = objects_drawn(&fx.camera, &[object(back)], options, 8, 64);
    let one_way = objects_drawn(&fx.camera, &[object(front), object(back)], options, 8, 64);
    let other_way = objects_drawn(&fx.camera, &[object(back), object(front)], options, 8, 64);
    assert_eq!(one_way.0, other_way.0);
    let background = Some(Rgb565::BLACK);
    let mut hidden = 0;
    for (i, (both, (front, back))) in one_way
        .0
        .iter()
        .zip(alone.0.iter().zip(&behind.0))
        .enumerate()
    {
        if *front != background {
            assert_eq!(both, front, "pixel {i}");
            hidden += usize::from(*back != background);
        } else {
            assert_eq!(both, back, "pixel {i}");
        }
    }
    assert!(hidden > 100, "{hidden}");
}

#[test]
fn objects_capacity_errors() {
    let fx = Fixture::icosphere();
    let object = || Object {
        mesh: fx.mesh(),
        shading: &fx.shading,
        pose: fx.pose(0, 3.3),
    };
    let options = RenderOptions::new(Rgb565::BLACK);
    let mut d = display();
    // Two icospheres need 324 vertices.
    let mut storage = RenderStorage::<Rgb565, 300, { 48 * 6 }, 32>::new(Rgb565::BLACK);
    assert_eq!(
        storage.render_objects(&fx.camera, &[object(), object()], options, &mut d),
        Err(RenderError::Buffer(BufferError::VertexBufferTooSmall {
            needed: 324,
            available: 300
        }))
    );
    let many: [Object<'_, Rgb565>; MAX_OBJECTS + 1] = core::array::from_fn(|_| object());
    assert_eq!(
        storage.render_objects(&fx.camera, &many, options, &mut d),
        Err(RenderError::TooManyObjects {
            objects: MAX_OBJECTS + 1,
            max: MAX_OBJECTS
        })
    );
    assert!(pixels(&d).iter().all(Option::is_none));
    // No objects: the background.
    let stats = storage
        .render_objects(&fx.camera, &[], options, &mut d)
        .unwrap();
    assert_eq!(stats, Stats::default());
    assert!(pixels(&d).iter().all(|p| *p == Some(Rgb565::BLACK)));
}

/// The tier overlay: off, the pixels are those of plain options; on, each
/// pixel is its plain colour blended 50/50 with its tier's tint, every tier
/// in its own colour, and adaptive mode shows all three tiers.
#[test]
fn the_overlay_tints_each_tier_in_its_own_colour() {
    // Near enough for triangles large enough to classify, some of them
    // Gouraud (and some clipped by the near plane: Phong-Blinn).
    let mut buffers = Buffers::new(shapes::icosphere_size(6));
    shapes::icosphere(&mut buffers.builder(), 6).unwrap();
    let fx = Fixture::with(buffers);
    let pose = fx.pose(1, 2.6);
    let tints = TierTint::<Rgb565>::CMY;
    // The tier whose tint blends `plain` into `tinted` (the Gouraud tier
    // blends its vertex codes, so within 1 of the per-pixel blend).
    let tier = |plain: Rgb565, tinted: Rgb565| -> Option<usize> {
        let (p, q) = (plain.to_codes(), tinted.to_codes());
        let fits = |t: Rgb565, slack: u32| {
            let t = t.to_codes();
            (0..3).all(|ch| q[ch].abs_diff((p[ch] + t[ch]) / 2) <= slack)
        };
        let found: Vec<usize> = [(tints.blinn, 0), (tints.lambert, 0), (tints.gouraud, 1)]
            .into_iter()
            .enumerate()
            .filter(|&(_, (t, slack))| fits(t, slack))
            .map(|(k, _)| k)
            .collect();
        assert!(found.len() <= 1, "the tints are told apart: {found:?}");
        found.first().copied()
    };
    for mode in MODES {
        let options = RenderOptions::new(Rgb565::BLACK).with_mode(mode);
        assert_eq!(options.tier_tint, None, "off by default");
        let whole = |o| drawn(&fx, &pose, o, SIZE, |f, b, d| f.draw(b, d).unwrap());
        let (plain, stats) = whole(options);
        let (tinted, tinted_stats) = whole(RenderOptions {
            tier_tint: Some(tints),
            ..options
        });
        assert_eq!(tinted_stats, stats, "the overlay changes no counter");
        let mut seen = [0u32; 3];
        for (p, q) in plain.iter().zip(&tinted) {
            match (p, q) {
                (Some(p), Some(q)) if *p == Rgb565::BLACK => assert_eq!(q, p, "background"),
                (Some(p), Some(q)) => {
                    let k = tier(*p, *q).unwrap_or_else(|| panic!("{p:?} -> {q:?}"));
                    seen[k] += 1;
                }
                _ => panic!("every pixel is drawn"),
            }
        }
        let expected = match mode {
            ShadingMode::Blinn | ShadingMode::Cutoff => [true, false, false],
            ShadingMode::Lambert => [false, true, false],
            ShadingMode::Adaptive => [true, true, true],
            ShadingMode::Paper => [true, true, false],
        };
        assert_eq!(seen.map(|n| n > 0), expected, "{}: {seen:?}", mode.name());
        if mode == ShadingMode::Adaptive {
            assert!(stats.triangles_gouraud > 0 && stats.pixels_gouraud > 0);
        }
    }
}
