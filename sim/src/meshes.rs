//! The meshes the simulator renders: the built-in shapes of the core, and OBJ
//! files loaded with `tobj`.
//!
//! An OBJ file is read as follows:
//!
//! 1. only a regular file is read (a directory, device, FIFO or socket is
//!    refused before it is opened for reading, and opening cannot block), of
//!    at most [`MAX_OBJ_BYTES`] bytes, and it must be UTF-8 text (an error
//!    names the line and column of the first bad byte);
//! 2. material lines are dropped before parsing, since materials are
//!    ignored: `mtllib` never opens a file, and a `usemtl` without a name
//!    gives a warning, not an error;
//! 3. `tobj` parses the rest and triangulates its polygons (texture
//!    coordinates are ignored; every object and group goes into one mesh);
//!    a file where some faces give normals and others do not is refused;
//! 4. every position must be finite and within [`MAX_OBJ_COORDINATE`], and
//!    there must be at least one face;
//! 5. the positions are fitted to the unit sphere in `f64`: centred on the
//!    middle of their bounding box (as `Mesh::bounding_sphere` does) and
//!    scaled so the farthest is 1 away, then rounded to 16.16; the mesh
//!    must be at least [`MIN_OBJ_EXTENT`] across;
//! 6. a vertex is a distinct pair of rounded position and Q1.14 normal: with
//!    the file's normals, a position whose faces give it different normals
//!    is split into one vertex per normal; without normals, faces that share
//!    a position share the vertex (OBJ files often repeat the vertices along
//!    seams) and smooth normals are computed from the faces around it;
//! 7. the mesh must have at most [`MAX_VERTICES`] vertices after splitting
//!    (the core's indices are `u16`).

use std::collections::HashMap;
use std::collections::hash_map::Entry;
use std::io::Read;
use std::path::{Path, PathBuf};

use glisten::Mesh;
use glisten::math::{Normal, Vec3};
use glisten::mesh::{MAX_VERTICES, MeshBuilder, MeshError, Triangle};
use glisten::setup::normals::{NormalWeighting, vertex_normals};

use crate::Error;

/// The names `--mesh` accepts for the built-in meshes.
pub const BUILT_IN: [&str; 4] = ["teapot", "sphere", "icosphere", "torus"];

/// The built-in meshes' resolutions when none is given: the teapot at the
/// core's demo resolution, a 32x16 UV sphere, an icosphere of frequency 8
/// and a 48x24 torus.
pub const DEFAULT_RESOLUTIONS: [&str; 4] = ["6", "32x16", "8", "48x24"];

/// Tube radius of the built-in torus (the core's torus touches the unit
/// sphere).
pub const TORUS_MINOR_RADIUS: f32 = 0.3;

/// The largest OBJ file read, in bytes (256 MiB: several times a mesh of
/// 65,536 vertices with hundreds of thousands of triangles).
pub const MAX_OBJ_BYTES: u64 = 256 << 20;

/// The largest magnitude of an OBJ coordinate (larger ones are refused, so
/// that fitting in `f64` cannot overflow).
pub const MAX_OBJ_COORDINATE: f64 = 1e300;

/// The smallest extent of an OBJ mesh along its widest axis (smaller ones
/// are refused, so that fitting in `f64` keeps its precision).
pub const MIN_OBJ_EXTENT: f64 = 1e-300;

/// A loaded mesh and the loader's warnings (one line each).
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The mesh.
    pub mesh: OwnedMesh,
    /// Lines of the file that were ignored, and why.
    pub warnings: Vec<String>,
}

/// A mesh that owns its data, for meshes built or loaded at run time.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OwnedMesh {
    /// What the mesh is (a built-in name or the file name), for reports.
    pub name: String,
    /// Vertex positions, 16.16.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals, Q1.14.
    pub normals: Vec<Normal>,
    /// Counter-clockwise triangles.
    pub triangles: Vec<Triangle>,
}

impl OwnedMesh {
    /// The validated core mesh borrowing this data.
    pub fn mesh(&self) -> Result<Mesh<'_>, Error> {
        Mesh::new(&self.positions, &self.normals, &self.triangles)
            .map_err(|e| Error::input(format!("{}: {e}", self.name)))
    }
}

/// The mesh `--mesh` names: a built-in one ([`built_in`]), or else an OBJ
/// file.
pub fn load(name_or_path: &str) -> Result<OwnedMesh, Error> {
    load_with_warnings(name_or_path).map(|l| l.mesh)
}

/// Whether `--mesh` names a built-in mesh.
fn is_built_in(name_or_path: &str) -> bool {
    let base = name_or_path
        .split_once(':')
        .map_or(name_or_path, |(b, _)| b);
    BUILT_IN.contains(&base)
}

/// The file `--mesh` reads, if it names one.
pub fn input_path(name_or_path: &str) -> Option<PathBuf> {
    (!is_built_in(name_or_path)).then(|| PathBuf::from(name_or_path))
}

/// [`load`], with the loader's warnings.
pub fn load_with_warnings(name_or_path: &str) -> Result<Loaded, Error> {
    if is_built_in(name_or_path) {
        return built_in(name_or_path).map(|mesh| Loaded {
            mesh,
            warnings: Vec::new(),
        });
    }
    let path = Path::new(name_or_path);
    if !path.exists() && path.symlink_metadata().is_err() && path.extension().is_none() {
        return Err(Error::input(format!(
            "unknown mesh '{name_or_path}': expected {} or the path of an OBJ file",
            BUILT_IN.join(", ")
        )));
    }
    load_obj_with_warnings(path)
}

/// A built-in mesh of the core's `setup` module by name, with an optional
/// resolution after a colon: `teapot[:CELLS]` (cells per patch side, 2..=45),
/// `sphere[:SLICESxSTACKS]`, `icosphere[:FREQUENCY]`,
/// `torus[:MAJORxMINOR]` (segments); defaults in [`DEFAULT_RESOLUTIONS`].
pub fn built_in(spec: &str) -> Result<OwnedMesh, Error> {
    let (name, res) = spec.split_once(':').unwrap_or((spec, ""));
    let kind = BUILT_IN
        .iter()
        .position(|&n| n == name)
        .ok_or_else(|| Error::input(format!("unknown built-in mesh '{name}'")))?;
    let res = if res.is_empty() {
        DEFAULT_RESOLUTIONS[kind]
    } else {
        res
    };
    let bad = |expected: &str| {
        Error::input(format!(
            "bad resolution '{res}' for {name}: expected {expected}"
        ))
    };
    let one = |expected: &str| res.parse::<u16>().map_err(|_| bad(expected));
    let two = |expected: &str| -> Result<(u16, u16), Error> {
        let (a, b) = res.split_once('x').ok_or_else(|| bad(expected))?;
        match (a.parse(), b.parse()) {
            (Ok(a), Ok(b)) => Ok((a, b)),
            _ => Err(bad(expected)),
        }
    };
    use glisten::setup::{shapes, teapot};
    let mesh = match kind {
        0 => {
            let cells = one("CELLS, e.g. teapot:6")?;
            let size = teapot::teapot_size(cells);
            // The generator checks the size before it uses the scratch; do
            // not allocate for sizes beyond the vertex limit.
            let mut scratch = vec![[0.0f32; 3]; size.0.min(MAX_VERTICES + 1)];
            build(spec, size, |b| teapot::teapot(b, cells, &mut scratch))
        }
        1 => {
            let (slices, stacks) = two("SLICESxSTACKS, e.g. sphere:12x6")?;
            let size = shapes::uv_sphere_size(slices, stacks);
            build(spec, size, |b| shapes::uv_sphere(b, slices, stacks))
        }
        2 => {
            let frequency = one("FREQUENCY, e.g. icosphere:4")?;
            let size = shapes::icosphere_size(frequency);
            build(spec, size, |b| shapes::icosphere(b, frequency))
        }
        _ => {
            let (major, minor) = two("MAJORxMINOR, e.g. torus:48x24")?;
            let size = shapes::torus_size(major, minor);
            build(spec, size, |b| {
                shapes::torus(b, major, minor, TORUS_MINOR_RADIUS)
            })
        }
    };
    mesh.map_err(|e| Error::input(format!("{spec}: {e}")))
}

/// Runs a shape generator into buffers of `(vertices, triangles)` entries.
fn build(
    name: &str,
    (vertices, triangles): (usize, usize),
    generate: impl FnOnce(&mut MeshBuilder<'_>) -> Result<(), MeshError>,
) -> Result<OwnedMesh, MeshError> {
    // Sizes beyond the vertex limit are rejected by the generator before it
    // writes anything; do not allocate for them.
    let vertices = vertices.min(MAX_VERTICES + 1);
    let triangles = triangles.min(8 * MAX_VERTICES);
    let mut positions = vec![Vec3::ZERO; vertices];
    let mut normals = vec![Normal::PLUS_Z; vertices];
    let mut tris = vec![[0u16; 3]; triangles];
    let mut builder = MeshBuilder::new(&mut positions, &mut normals, &mut tris);
    generate(&mut builder)?;
    let (v, t) = (builder.vertex_count(), builder.triangle_count());
    positions.truncate(v);
    normals.truncate(v);
    tris.truncate(t);
    Ok(OwnedMesh {
        name: name.to_string(),
        positions,
        normals,
        triangles: tris,
    })
}

/// Loads, fits and quantises an OBJ file (see the module documentation).
pub fn load_obj(path: &Path) -> Result<OwnedMesh, Error> {
    load_obj_with_warnings(path).map(|l| l.mesh)
}

/// [`load_obj`], with the loader's warnings.
pub fn load_obj_with_warnings(path: &Path) -> Result<Loaded, Error> {
    let bytes = read_input(path)?;
    let name = path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    parse_obj(&bytes, name).map_err(|e| Error::input(format!("{}: {e}", path.display())))
}

/// The bytes of an input file: a regular file of at most
/// [`MAX_OBJ_BYTES`], opened so that it cannot block.
pub fn read_input(path: &Path) -> Result<Vec<u8>, Error> {
    let shown = path.display();
    let refuse = |why: String| Error::input(format!("cannot read {shown}: {why}"));
    let meta = std::fs::metadata(path).map_err(|e| refuse(e.to_string()))?;
    check_input_kind(&meta).map_err(refuse)?;
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        // A FIFO swapped in after the check above must not block the open.
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options.open(path).map_err(|e| refuse(e.to_string()))?;
    let meta = file.metadata().map_err(|e| refuse(e.to_string()))?;
    check_input_kind(&meta).map_err(refuse)?;
    let mut bytes = Vec::new();
    file.take(MAX_OBJ_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| refuse(e.to_string()))?;
    if bytes.len() as u64 > MAX_OBJ_BYTES {
        return Err(refuse(too_big()));
    }
    Ok(bytes)
}

fn too_big() -> String {
    format!(
        "it is larger than {} MiB, the largest OBJ file read",
        MAX_OBJ_BYTES >> 20
    )
}

/// Only a regular file of at most [`MAX_OBJ_BYTES`] is read.
fn check_input_kind(meta: &std::fs::Metadata) -> Result<(), String> {
    let t = meta.file_type();
    if t.is_dir() {
        return Err("it is a directory, not an OBJ file".into());
    }
    if !t.is_file() {
        return Err("it is not a regular file (a device, FIFO or socket)".into());
    }
    if meta.len() > MAX_OBJ_BYTES {
        return Err(too_big());
    }
    Ok(())
}

/// Parses, fits and quantises the text of an OBJ file named `name` (see the
/// module documentation, from step 1's UTF-8 check). The error is one line,
/// without the file name.
pub fn parse_obj(bytes: &[u8], name: String) -> Result<Loaded, String> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let at = e.valid_up_to();
        let line = bytes[..at].iter().filter(|&&b| b == b'\n').count() + 1;
        let start = bytes[..at]
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |p| p + 1);
        format!(
            "line {line}, column {}: invalid UTF-8 (byte 0x{:02X}); an OBJ file is text",
            at - start + 1,
            bytes[at]
        )
    })?;
    let (text, warnings) = without_materials(text)?;
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    // Material lines are gone, so the loader is never asked for a file.
    let (models, _materials) =
        tobj::load_obj_buf(&mut std::io::Cursor::new(text.as_bytes()), &options, |_| {
            Err(tobj::LoadError::OpenFileFailed)
        })
        .map_err(describe)?;
    let soup = Soup::from_models(&models);
    let mesh = soup.into_mesh(name)?;
    Ok(Loaded { mesh, warnings })
}

/// Checks the indices of one face corner (`v`, `v/vt`, `v//vn`,
/// `v/vt/vn`) that tobj would otherwise compute with an overflow: zero, or
/// a relative (negative) index before the first element of its kind. Other
/// malformed corners are left to tobj's messages.
fn check_corner(corner: &str, counts: &[u64; 3]) -> Result<(), String> {
    const KINDS: [&str; 3] = ["vertex", "texture coordinate", "normal"];
    for (kind, part) in corner.split('/').enumerate().take(3) {
        if part.is_empty() {
            continue;
        }
        let Ok(index) = part.parse::<i64>() else {
            continue;
        };
        let so_far = counts[kind];
        if index == 0 {
            return Err(format!(
                "a face has the {} index 0 (OBJ indices start at 1)",
                KINDS[kind]
            ));
        }
        if index < 0 && index.unsigned_abs() > so_far {
            return Err(format!(
                "a face refers to {} {index}, but only {so_far} come before it",
                KINDS[kind]
            ));
        }
    }
    Ok(())
}

/// The text without its material lines (`mtllib`, `usemtl`: materials are
/// ignored), warnings for the unusable ones, and a check that either every
/// face gives normals or none does.
fn without_materials(text: &str) -> Result<(String, Vec<String>), String> {
    let mut out = String::with_capacity(text.len());
    let mut warnings = Vec::new();
    // The first face line with normals and the first without.
    let (mut with, mut without) = (None, None);
    // Positions, texture coordinates and normals so far.
    let mut counts = [0u64; 3];
    for (k, line) in text.split('\n').enumerate() {
        let mut tokens = line.split_whitespace();
        match tokens.next() {
            Some("mtllib") => {}
            Some("usemtl") => {
                if tokens.next().is_none() {
                    warnings.push(format!(
                        "line {}: 'usemtl' without a material name, ignored",
                        k + 1
                    ));
                }
            }
            first => {
                match first {
                    Some("v") => counts[0] += 1,
                    Some("vt") => counts[1] += 1,
                    Some("vn") => counts[2] += 1,
                    _ => {}
                }
                if matches!(first, Some("f" | "l" | "p")) {
                    for corner in tokens {
                        check_corner(corner, &counts)
                            .map_err(|e| format!("line {}: {e}", k + 1))?;
                        if first == Some("f") {
                            let has_normal =
                                corner.split('/').nth(2).is_some_and(|n| !n.is_empty());
                            let slot = if has_normal { &mut with } else { &mut without };
                            slot.get_or_insert(k + 1);
                        }
                    }
                }
                out.push_str(line);
                out.push('\n');
            }
        }
    }
    if let (Some(a), Some(b)) = (with, without) {
        return Err(format!(
            "some faces give vertex normals (line {a}) and some do not (line {b}): \
             give every face normals ('f v//vn') or none, for smooth normals"
        ));
    }
    Ok((out, warnings))
}

/// A clear message for each of tobj's errors.
fn describe(e: tobj::LoadError) -> String {
    use tobj::LoadError as E;
    match e {
        E::OpenFileFailed | E::ReadError => "cannot read the file".into(),
        E::PositionParseError => "malformed vertex position ('v' line)".into(),
        E::ScalingByZeroError => "vertex with a zero w coordinate".into(),
        E::ColorParseError => "malformed vertex colour ('v' line)".into(),
        E::NormalParseError => "malformed vertex normal ('vn' line)".into(),
        E::TexcoordParseError => "malformed texture coordinate ('vt' line)".into(),
        E::FaceParseError => "malformed face ('f' line)".into(),
        E::InvalidPolygon => "a face has fewer than 3 vertices".into(),
        E::FaceVertexOutOfBounds => "a face refers to a vertex that does not exist".into(),
        E::FaceNormalOutOfBounds => "a face refers to a normal that does not exist".into(),
        E::FaceTexCoordOutOfBounds => {
            "a face refers to a texture coordinate that does not exist".into()
        }
        E::FaceColorOutOfBounds => "a face refers to a vertex colour that does not exist".into(),
        other => format!("not a valid OBJ file ({other})"),
    }
}

/// The triangles of all the models of a file, with global indices.
struct Soup {
    /// Positions, three per vertex.
    positions: Vec<[f64; 3]>,
    /// Normals, when every model has them.
    normals: Option<Vec<[f64; 3]>>,
    /// Per triangle corner: position index and normal index.
    corners: Vec<(usize, usize)>,
}

impl Soup {
    fn from_models(models: &[tobj::Model]) -> Self {
        let with_normals = !models.is_empty()
            && models
                .iter()
                .all(|m| m.mesh.indices.is_empty() || !m.mesh.normal_indices.is_empty());
        let mut soup = Soup {
            positions: Vec::new(),
            normals: with_normals.then(Vec::new),
            corners: Vec::new(),
        };
        for model in models {
            let m = &model.mesh;
            let base = soup.positions.len();
            soup.positions
                .extend(m.positions.chunks_exact(3).map(|p| [p[0], p[1], p[2]]));
            let normal_base = match soup.normals.as_mut() {
                Some(normals) => {
                    let b = normals.len();
                    normals.extend(m.normals.chunks_exact(3).map(|n| [n[0], n[1], n[2]]));
                    b
                }
                None => 0,
            };
            for (k, &i) in m.indices.iter().enumerate() {
                let n = if with_normals {
                    normal_base + m.normal_indices.get(k).map_or(0, |&n| n as usize)
                } else {
                    0
                };
                soup.corners.push((base + i as usize, n));
            }
        }
        soup
    }

    fn into_mesh(self, name: String) -> Result<OwnedMesh, String> {
        if let Some(v) = self
            .positions
            .iter()
            .position(|p| !p.iter().all(|c| c.is_finite()))
        {
            return Err(format!(
                "vertex {} has a non-finite coordinate (NaN or infinity)",
                v + 1
            ));
        }
        if self.corners.len() < 3 {
            return Err("no faces: the mesh is empty".into());
        }
        let fitted = fit(&self.positions)?;
        // One vertex per distinct (position, normal) pair.
        let mut index: HashMap<([i32; 3], Option<Normal>), usize> = HashMap::new();
        let mut positions = Vec::new();
        let mut normals = Vec::new();
        let mut corners = Vec::with_capacity(self.corners.len());
        for &(p, n) in &self.corners {
            let position = fitted[p];
            let normal = match &self.normals {
                Some(file) => {
                    let v = file.get(n).copied().unwrap_or([0.0; 3]);
                    Some(
                        quantise_normal(v)
                            .ok_or_else(|| format!("normal {} is zero or not finite", n + 1))?,
                    )
                }
                None => None,
            };
            let i = match index.entry((position, normal)) {
                Entry::Occupied(e) => *e.get(),
                Entry::Vacant(e) => {
                    positions.push(Vec3::from_bits(position[0], position[1], position[2]));
                    normals.push(normal.unwrap_or(Normal::PLUS_Z));
                    *e.insert(positions.len() - 1)
                }
            };
            corners.push(i);
        }
        if positions.len() > MAX_VERTICES {
            let how = if self.normals.is_some() {
                "after splitting at normal seams"
            } else {
                "distinct positions"
            };
            return Err(format!(
                "mesh has {} vertices ({how}); at most {MAX_VERTICES} are supported (u16 indices)",
                positions.len()
            ));
        }
        // At most MAX_VERTICES vertices: every index fits a u16.
        let triangles: Vec<Triangle> = corners
            .chunks_exact(3)
            .map(|c| [c[0] as u16, c[1] as u16, c[2] as u16])
            .collect();
        if self.normals.is_none() {
            normals = smooth_normals(&positions, &triangles)?;
        }
        let mesh = OwnedMesh {
            name,
            positions,
            normals,
            triangles,
        };
        Mesh::new(&mesh.positions, &mesh.normals, &mesh.triangles).map_err(|e| e.to_string())?;
        Ok(mesh)
    }
}

/// The positions centred on their bounding box and scaled to the unit
/// sphere, rounded to 16.16 bits. The radius is computed on positions
/// scaled by a power of two (exactly), so that neither a huge nor a tiny mesh
/// overflows or underflows.
fn fit(positions: &[[f64; 3]]) -> Result<Vec<[i32; 3]>, String> {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for (v, p) in positions.iter().enumerate() {
        if let Some(c) = p.iter().find(|c| c.abs() > MAX_OBJ_COORDINATE) {
            return Err(format!(
                "vertex {} has the coordinate {c:e}, beyond the limit of +-{MAX_OBJ_COORDINATE:e}",
                v + 1
            ));
        }
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let centre: [f64; 3] = std::array::from_fn(|k| lo[k] + (hi[k] - lo[k]) / 2.0);
    let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    if extent == 0.0 {
        return Err("the mesh has zero size (all its vertices are at one point)".into());
    }
    if extent < MIN_OBJ_EXTENT {
        return Err(format!(
            "the mesh is only {extent:e} across, below the smallest size that is fitted \
             ({MIN_OBJ_EXTENT:e})"
        ));
    }
    // A power of two near the extent (a normal number: its exponent alone).
    let unit = f64::from_bits(extent.to_bits() & 0x7FF0_0000_0000_0000);
    let radius = unit
        * positions
            .iter()
            .map(|p| {
                let d: [f64; 3] = std::array::from_fn(|k| (p[k] - centre[k]) / unit);
                (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
            })
            .fold(0.0, f64::max);
    Ok(positions
        .iter()
        .map(|p| std::array::from_fn(|k| ((p[k] - centre[k]) / radius * 65536.0).round() as i32))
        .collect())
}

/// A file normal as a Q1.14 unit normal; `None` if zero or not finite.
fn quantise_normal(n: [f64; 3]) -> Option<Normal> {
    let max = n.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    if !(max.is_finite() && max > 0.0) {
        return None;
    }
    Normal::from_direction(n.map(|c| (c / max * (1u64 << 40) as f64).round() as i64))
}

/// Smooth vertex normals by the core (`glisten::setup::normals`), each face
/// weighted by its angle at the vertex.
fn smooth_normals(positions: &[Vec3], triangles: &[Triangle]) -> Result<Vec<Normal>, String> {
    let mut accumulator = vec![[0.0f32; 3]; positions.len()];
    let mut normals = vec![Normal::PLUS_Z; positions.len()];
    vertex_normals(
        positions,
        triangles,
        NormalWeighting::Angle,
        &mut accumulator,
        &mut normals,
    )
    .map_err(|e| e.to_string())?;
    Ok(normals)
}
