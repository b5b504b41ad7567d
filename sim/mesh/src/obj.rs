//! The OBJ loader: a Wavefront OBJ file as an [`OwnedMesh`], through `tobj`.
//!
//! A file is read as follows:
//!
//! 1. only a regular file is read (a directory, device, FIFO or socket is
//!    refused before it is opened for reading, and opening cannot block), of
//!    at most [`MAX_OBJ_BYTES`] bytes, and it must be UTF-8 text (an error
//!    names the line and column of the first bad byte);
//! 2. material lines are dropped before parsing, since materials are
//!    ignored: `mtllib` never opens a file, and a `usemtl` without a name
//!    gives a warning, not an error;
//! 3. `tobj` parses the rest and triangulates its polygons (as fans; texture
//!    coordinates are ignored; every object and group goes into one mesh);
//!    a file where some faces give normals and others do not is refused;
//! 4. every position must be finite and within [`MAX_OBJ_COORDINATE`], and
//!    there must be at least one face;
//! 5. the positions are fitted to the unit sphere in `f64`: centred on the
//!    middle of their bounding box (as `Mesh::bounding_sphere` does) and
//!    scaled so the farthest is 1 away, then rounded to 16.16; the mesh
//!    must be at least [`MIN_OBJ_EXTENT`] across;
//! 6. the vertices are made as [`Fit::vertices`] says. [`Vertices::Distinct`]
//!    (the simulator's): a vertex is a distinct pair of rounded position and
//!    Q1.14 normal; with the file's normals, a position whose faces give it
//!    different normals is split into one vertex per normal; without
//!    normals, faces that share a position share the vertex (OBJ files often
//!    repeat the vertices along seams). [`Vertices::FilePositions`]: one vertex
//!    per `v` line that a face uses, in the order the faces first use them,
//!    repeated positions not welded, and the file's normals ignored;
//! 7. without the file's normals, smooth normals are computed from the faces
//!    around each vertex (`glisten::setup::normals`), each face weighted as
//!    [`Fit::weighting`] says;
//! 8. the mesh must have at most [`MAX_VERTICES`] vertices (the core's
//!    indices are `u16`) and be a valid core mesh.
//!
//! [`Fit::SIMULATOR`] is what the simulator renders (`glisten-sim --mesh
//! FILE.obj`), what `glisten-sim convert` writes, and what the tests and
//! benchmarks measure; [`Fit::PEER`] is the definition of the firmware's
//! peer scene (issue 8).

use std::collections::HashMap;
use std::collections::hash_map::Entry;
use std::io::Read;
use std::path::Path;

use glisten::math::{Normal, Vec3};
use glisten::mesh::{MAX_VERTICES, Triangle};
use glisten::setup::normals::{NormalWeighting, vertex_normals};

use crate::{Loaded, OwnedMesh};

/// The largest OBJ file read, in bytes (256 MiB: several times a mesh of
/// 65,536 vertices with hundreds of thousands of triangles).
pub const MAX_OBJ_BYTES: u64 = 256 << 20;

/// The largest magnitude of an OBJ coordinate (larger ones are refused, so
/// that fitting in `f64` cannot overflow).
pub const MAX_OBJ_COORDINATE: f64 = 1e300;

/// The smallest extent of an OBJ mesh along its widest axis (smaller ones
/// are refused, so that fitting in `f64` keeps its precision).
pub const MIN_OBJ_EXTENT: f64 = 1e-300;

/// How the loader makes a file's vertices and normals (the positions are
/// fitted to the unit sphere alike; see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Fit {
    /// Which vertices the mesh has.
    pub vertices: Vertices,
    /// How computed normals weight the faces around a vertex (when the file
    /// gives no normals, or they are ignored).
    pub weighting: NormalWeighting,
}

/// Which vertices a loaded mesh has.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Vertices {
    /// One per distinct pair of rounded position and file normal, in the
    /// order the faces first use them: seams repeated in the file are
    /// welded, a position with several file normals is split.
    Distinct,
    /// One per `v` line that a face uses, in the order the faces first use
    /// them (positions repeated in the file are not welded); the file's
    /// normals are ignored.
    FilePositions,
}

impl Fit {
    /// The simulator's fit: distinct vertices, angle-weighted normals. What
    /// `--mesh FILE.obj` renders and `convert` writes, and what the tests
    /// and benchmarks measure.
    pub const SIMULATOR: Self = Self {
        vertices: Vertices::Distinct,
        weighting: NormalWeighting::Angle,
    };

    /// The firmware's peer scene (issue 8), by its definition: the file's
    /// positions as they are (for `teapot.obj`, 3,644 vertices with its
    /// seams not welded), area-weighted normals.
    pub const PEER: Self = Self {
        vertices: Vertices::FilePositions,
        weighting: NormalWeighting::Area,
    };
}

impl Default for Fit {
    /// [`Fit::SIMULATOR`].
    fn default() -> Self {
        Self::SIMULATOR
    }
}

/// Reads, parses, fits and quantises the OBJ file at `path` (see the module
/// documentation), its vertices and normals made as `fit` says. The mesh is
/// named by the file name. The error is one line and names the path.
pub fn load_obj(path: &Path, fit: Fit) -> Result<Loaded, String> {
    let bytes = read_input(path)?;
    let name = path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    parse_obj(&bytes, name, fit).map_err(|e| format!("{}: {e}", path.display()))
}

/// The bytes of an input file: a regular file of at most
/// [`MAX_OBJ_BYTES`], opened so that it cannot block.
pub fn read_input(path: &Path) -> Result<Vec<u8>, String> {
    let shown = path.display();
    let refuse = |why: String| format!("cannot read {shown}: {why}");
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
/// module documentation, from step 1's UTF-8 check), making its vertices
/// and normals as `fit` says. The error is one line, without the file name.
pub fn parse_obj(bytes: &[u8], name: String, fit: Fit) -> Result<Loaded, String> {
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
    let soup = Soup::from_models(&models, fit.vertices == Vertices::Distinct);
    let mesh = soup.into_mesh(name, fit)?;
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
    /// The soup of `models`, with the file's normals if `file_normals` and
    /// every model has them.
    fn from_models(models: &[tobj::Model], file_normals: bool) -> Self {
        let with_normals = file_normals
            && !models.is_empty()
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

    /// The mesh of the soup, its vertices and normals made as `fit` says.
    fn into_mesh(self, name: String, fit: Fit) -> Result<OwnedMesh, String> {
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
        let fitted = fit_positions(&self.positions)?;
        let (positions, mut normals, corners) = match fit.vertices {
            Vertices::Distinct => self.distinct(&fitted)?,
            Vertices::FilePositions => {
                let positions: Vec<Vec3> = fitted
                    .iter()
                    .map(|p| Vec3::from_bits(p[0], p[1], p[2]))
                    .collect();
                let corners = self.corners.iter().map(|&(p, _)| p).collect();
                (positions, Vec::new(), corners)
            }
        };
        if positions.len() > MAX_VERTICES {
            let how = match (fit.vertices, self.normals.is_some()) {
                (Vertices::FilePositions, _) => "positions of the file",
                (Vertices::Distinct, true) => "after splitting at normal seams",
                (Vertices::Distinct, false) => "distinct positions",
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
            normals = smooth_normals(&positions, &triangles, fit.weighting)?;
        }
        let mesh = OwnedMesh {
            name,
            positions,
            normals,
            triangles,
        };
        mesh.mesh().map_err(|e| e.to_string())?;
        Ok(mesh)
    }

    /// One vertex per distinct pair of fitted position and quantised file
    /// normal ([`Vertices::Distinct`]), in the order the corners first use
    /// them: the positions, the normals (+Z placeholders when the file has
    /// none) and the vertex of each corner.
    #[allow(
        clippy::type_complexity,
        reason = "a private triple, named where it is used"
    )]
    fn distinct(
        &self,
        fitted: &[[i32; 3]],
    ) -> Result<(Vec<Vec3>, Vec<Normal>, Vec<usize>), String> {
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
        Ok((positions, normals, corners))
    }
}

/// The positions centred on their bounding box and scaled to the unit
/// sphere, rounded to 16.16 bits. The radius is computed on positions
/// scaled by a power of two (exactly), so that neither a huge nor a tiny mesh
/// overflows or underflows.
fn fit_positions(positions: &[[f64; 3]]) -> Result<Vec<[i32; 3]>, String> {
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
/// weighted as `weighting` says.
fn smooth_normals(
    positions: &[Vec3],
    triangles: &[Triangle],
    weighting: NormalWeighting,
) -> Result<Vec<Normal>, String> {
    let mut accumulator = vec![[0.0f32; 3]; positions.len()];
    let mut normals = vec![Normal::PLUS_Z; positions.len()];
    vertex_normals(
        positions,
        triangles,
        weighting,
        &mut accumulator,
        &mut normals,
    )
    .map_err(|e| e.to_string())?;
    Ok(normals)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A square of two triangles whose shared edge is given twice, as OBJ
    /// files give seams: positions 2 and 4, 3 and 5 are equal.
    const SEAM: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 1 0 0\nv 1 1 0\n\
                        f 1 2 3\nf 1 5 6\nf 1 6 4\n";

    #[test]
    fn the_simulator_fit_welds_seams_and_the_peer_fit_keeps_them() {
        let load = |fit| parse_obj(SEAM.as_bytes(), "seam.obj".into(), fit).unwrap();
        let welded = load(Fit::SIMULATOR).mesh;
        let kept = load(Fit::PEER).mesh;
        assert_eq!(welded.positions.len(), 4);
        assert_eq!(kept.positions.len(), 6);
        assert_eq!(welded.triangles.len(), 3);
        assert_eq!(kept.triangles.len(), 3);
        // Both are fitted alike: centred on the box, farthest vertex at 1.
        let farthest = |m: &OwnedMesh| {
            m.positions
                .iter()
                .map(|p| p.to_bits().map(|c| f64::from(c) / 65536.0))
                .map(|[x, y, z]| (x * x + y * y + z * z).sqrt())
                .fold(0.0, f64::max)
        };
        assert!((farthest(&welded) - 1.0).abs() < 1e-4);
        assert!((farthest(&kept) - 1.0).abs() < 1e-4);
        assert_eq!(welded.name, "seam.obj");
    }

    #[test]
    fn positions_follow_the_order_the_faces_first_use_them() {
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 5 5\nf 3 1 2\n";
        let mesh = parse_obj(text.as_bytes(), "t.obj".into(), Fit::PEER)
            .unwrap()
            .mesh;
        // The unused vertex 4 is dropped; the face's first corner is vertex 0.
        assert_eq!(mesh.positions.len(), 3);
        assert_eq!(mesh.triangles, vec![[0, 1, 2]]);
    }
}
