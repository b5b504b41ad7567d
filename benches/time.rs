//! Wall-clock time (criterion): the teapot's 36-frame turntable at n = 64
//! in each mode, and the same frames rendered by a peer, the `euc` software
//! renderer, with the per-pixel Phong fragment shader below.
//!
//! One iteration renders the whole turntable, so every mode renders the same
//! frames. glisten renders in bands of 16 rows (the embedded set-up) and,
//! for the comparison with euc, which keeps a whole-frame colour and depth
//! buffer, also in one band of 240 rows. Both write Rgb565 into a 240x240
//! frame buffer. Run with `cargo bench --bench time`; `benches/run.sh` turns
//! criterion's estimates into the time table of `BENCHMARKS.md`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use embedded_graphics::pixelcolor::{Rgb565, RgbColor};
use euc::buffer::Buffer2d;
use euc::rasterizer::Triangles;
use euc::{Pipeline, Target};
use glisten::setup::demo;
use glisten::{Pose, ShadingMode};

mod scenes;

use scenes::{BAND_ROWS, Case, FRAMES, Fixture, SIZE, TIME_GROUP};

/// euc's pipeline: the demo camera, pose, material and light in `f32`,
/// per-pixel Phong with the Blinn half-vector term, as glisten computes it
/// (`I = Ia ka C + Il (kd C max(0, N.L) + ks (N.H)^n)`, the specular only
/// where `N.L > 0`, saturated and rounded to Rgb565 codes).
struct EucPhong<'a> {
    positions: &'a [[f32; 3]],
    normals: &'a [[f32; 3]],
    /// View-from-model rotation, row-major.
    rotation: [[f32; 3]; 3],
    /// `position + scale * rotation * (p - pivot)`, folded: view = `scale R p + offset`.
    scale: f32,
    offset: [f32; 3],
    /// Projection: `x_clip = fx x`, `y_clip = fy y`, `z_clip = a z + b`, `w = -z`.
    fx: f32,
    fy: f32,
    a: f32,
    b: f32,
    light: [f32; 3],
    half: [f32; 3],
    ambient: [f32; 3],
    diffuse: [f32; 3],
    specular: [f32; 3],
    shininess: i32,
}

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn normalized(a: [f32; 3]) -> [f32; 3] {
    let inv = 1.0 / dot(a, a).sqrt();
    a.map(|c| c * inv)
}

impl<'a> EucPhong<'a> {
    /// The pipeline for one frame of `r`'s scene at `pose`, over the mesh in
    /// `f32` (`positions`, `normals`).
    fn new(r: &Fixture, pose: &Pose, positions: &'a [[f32; 3]], normals: &'a [[f32; 3]]) -> Self {
        let rotation = pose
            .rotation
            .0
            .map(|row| row.map(|x| x as f32 / (1u32 << 30) as f32));
        let scale = pose.scale.to_num::<f32>();
        let pivot = pose.pivot.to_bits().map(|b| b as f32 / 65536.0);
        let position = pose.position.to_bits().map(|b| b as f32 / 65536.0);
        let offset = core::array::from_fn(|k| position[k] - scale * dot(rotation[k], pivot));
        let stage = &r.stage;
        let f = 1.0 / (stage.fov_y_degrees.to_radians() / 2.0).tan();
        let (near, far) = demo::clip_planes(stage.distance);
        let light = normalized(demo::LIGHT.direction);
        let half = normalized([light[0], light[1], light[2] + 1.0]);
        let m = &stage.material;
        let il = demo::LIGHT.intensity;
        let ia = stage.lighting.ambient;
        Self {
            positions,
            normals,
            rotation,
            scale,
            offset,
            fx: f,
            fy: f,
            a: -(far + near) / (far - near),
            b: -2.0 * far * near / (far - near),
            light,
            half,
            ambient: core::array::from_fn(|c| ia[c] * m.ka * m.color[c]),
            diffuse: core::array::from_fn(|c| il[c] * m.kd * m.color[c]),
            specular: core::array::from_fn(|c| il[c] * m.ks),
            shininess: i32::from(m.shininess),
        }
    }

    fn rotate(&self, v: [f32; 3]) -> [f32; 3] {
        self.rotation.map(|row| dot(row, v))
    }
}

impl Pipeline for EucPhong<'_> {
    type Vertex = u32;
    type VsOut = (f32, f32, f32);
    type Pixel = u16;

    #[inline(always)]
    fn vert(&self, index: &u32) -> ([f32; 4], Self::VsOut) {
        let i = *index as usize;
        let r = self.rotate(self.positions[i]);
        let v: [f32; 3] = core::array::from_fn(|k| self.scale * r[k] + self.offset[k]);
        let n = self.rotate(self.normals[i]);
        (
            [
                self.fx * v[0],
                self.fy * v[1],
                self.a * v[2] + self.b,
                -v[2],
            ],
            (n[0], n[1], n[2]),
        )
    }

    #[inline(always)]
    fn frag(&self, &(x, y, z): &Self::VsOut) -> u16 {
        let n = normalized([x, y, z]);
        let mut c = self.ambient;
        let nl = dot(n, self.light);
        if nl > 0.0 {
            let s = dot(n, self.half).max(0.0).powi(self.shininess);
            for ((ck, d), sp) in c.iter_mut().zip(self.diffuse).zip(self.specular) {
                *ck += d * nl + sp * s;
            }
        }
        let code = |k: usize, max: f32| (c[k].min(1.0) * max + 0.5) as u16;
        (code(0, 31.0) << 11) | (code(1, 63.0) << 5) | code(2, 31.0)
    }
}

/// The teapot in euc's form: positions and normals in `f32`, and the index
/// list (euc takes three indices per triangle).
struct EucMesh {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    indices: Vec<u32>,
}

impl EucMesh {
    fn new(r: &Fixture) -> Self {
        Self {
            positions: r
                .mesh
                .positions
                .iter()
                .map(|p| p.to_bits().map(|b| b as f32 / 65536.0))
                .collect(),
            normals: r
                .mesh
                .normals
                .iter()
                .map(|n| n.to_i32().map(|c| c as f32 / 16384.0))
                .collect(),
            indices: r
                .mesh
                .triangles
                .iter()
                .flat_map(|t| t.map(u32::from))
                .collect(),
        }
    }
}

/// euc's frame: colour and depth buffers, cleared each frame.
struct EucFrame {
    color: Buffer2d<u16>,
    depth: Buffer2d<f32>,
}

impl EucFrame {
    fn new() -> Self {
        let size = [usize::from(SIZE); 2];
        Self {
            color: Buffer2d::new(size, 0),
            depth: Buffer2d::new(size, 1.0),
        }
    }

    /// Renders turntable frame `index` of `r`'s scene.
    fn render(&mut self, r: &Fixture, mesh: &EucMesh, index: usize) {
        self.color.clear(0);
        self.depth.clear(1.0);
        let pipeline = EucPhong::new(r, r.pose(index), &mesh.positions, &mesh.normals);
        pipeline.draw::<Triangles<_>, _>(&mesh.indices, &mut self.color, Some(&mut self.depth));
    }
}

/// How closely euc's last frame matches glisten's: pixels covered by
/// either, by both, the mean and largest per-channel code difference over
/// the pixels both cover, and how many differ by more than 1 code, of which
/// how many have a neighbour (of the 8) that either image leaves uncovered.
/// Printed and saved for the report.
fn compare(glisten: &[Rgb565], euc: &[u16]) -> String {
    let codes = |k: usize| {
        let g = glisten[k];
        let e = euc[k];
        (
            [u16::from(g.r()), u16::from(g.g()), u16::from(g.b())],
            [e >> 11, (e >> 5) & 63, e & 31],
        )
    };
    let covered = |k: usize| {
        let (g, e) = codes(k);
        (g != [0; 3], e != [0; 3])
    };
    let size = i32::from(SIZE);
    let (mut either, mut both, mut sum, mut worst, mut over, mut silhouette) =
        (0u32, 0u32, 0u64, 0u16, 0u32, 0u32);
    for k in 0..glisten.len().min(euc.len()) {
        let (gc, ec) = covered(k);
        either += u32::from(gc || ec);
        if !(gc && ec) {
            continue;
        }
        both += 1;
        let (g, e) = codes(k);
        let d = (0..3).map(|c| g[c].abs_diff(e[c])).max().unwrap_or(0);
        sum += u64::from(d);
        worst = worst.max(d);
        if d > 1 {
            over += 1;
            let (x, y) = (
                (k % usize::from(SIZE)) as i32,
                (k / usize::from(SIZE)) as i32,
            );
            let edge = (-1..=1).any(|dy| {
                (-1..=1).any(|dx| {
                    let (nx, ny) = (x + dx, y + dy);
                    let inside = (0..size).contains(&nx) && (0..size).contains(&ny);
                    !inside || covered((ny * size + nx) as usize) != (true, true)
                })
            });
            silhouette += u32::from(edge);
        }
    }
    format!(
        "covered_either={either}\ncovered_both={both}\n\
         mean_max_channel_difference={:.3}\nlargest_channel_difference={worst}\n\
         differing_by_more_than_1={over}\nof_which_at_the_silhouette={silhouette}\n",
        sum as f64 / f64::from(both.max(1))
    )
}

fn teapot(c: &mut Criterion) {
    let mut banded = Fixture::new(Case::HEADLINE, BAND_ROWS).expect("the built-in teapot");
    let mut whole = Fixture::new(Case::HEADLINE, usize::from(SIZE)).expect("the built-in teapot");
    let mesh = EucMesh::new(&banded);
    let mut euc = EucFrame::new();

    // The last frame of the turntable, side by side.
    let last = FRAMES as usize - 1;
    banded.frame(last, ShadingMode::Blinn, false);
    euc.render(&banded, &mesh, last);
    let agreement = compare(&banded.sink.pixels, euc.color.as_ref());
    eprint!("glisten blinn vs euc, frame {last}:\n{agreement}");
    let dir = scenes::target_dir().join("criterion").join(TIME_GROUP);
    if let Err(e) = std::fs::create_dir_all(&dir)
        .and_then(|()| std::fs::write(dir.join("euc-agreement.txt"), &agreement))
    {
        eprintln!("cannot save the agreement: {e}");
    }

    let mut group = c.benchmark_group(TIME_GROUP);
    group
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5));
    for mode in ShadingMode::ALL {
        group.bench_function(mode.name(), |b| {
            b.iter(|| black_box(banded.turntable(black_box(mode))))
        });
    }
    for mode in [ShadingMode::Blinn, ShadingMode::Adaptive] {
        group.bench_function(format!("{}-whole-frame", mode.name()), |b| {
            b.iter(|| black_box(whole.turntable(black_box(mode))))
        });
    }
    group.bench_function("euc", |b| {
        b.iter(|| {
            for f in 0..FRAMES as usize {
                euc.render(&banded, &mesh, black_box(f));
            }
            black_box(euc.color.as_ref()[0])
        })
    });
    group.finish();
}

criterion_group!(benches, teapot);
criterion_main!(benches);
