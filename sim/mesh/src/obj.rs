//! The OBJ loader: a Wavefront OBJ file as an [`OwnedMesh`], through `tobj`.
//!
//! A file is read as follows:
//!
//! 1. only a regular file is read (a directory, device, FIFO or socket is
//!    refused before it is opened for reading, and opening cannot block), of
//!    at most [`MAX_OBJ_BYTES`] bytes, and it must be UTF-8 text (an error
//!    names the line and column of the first bad byte);
//! 2. material lines are read: each `mtllib` file (its path relative to
//!    the OBJ file's directory, read as in step 1) is parsed by
//!    `tobj::load_mtl_buf` and its materials mapped as [`material`] says. A
//!    missing, unreadable or malformed MTL file, and a `usemtl` naming no
//!    material read before it, are warnings, not errors: those faces take
//!    the default material. A `usemtl` or `mtllib` without a name is a
//!    warning and ignored;
//! 3. `tobj` parses the rest and triangulates its polygons (as fans; texture
//!    coordinates are ignored; every object and group goes into one mesh);
//!    a file where some faces give normals and others do not is refused.
//!    When some face has a material, the triangles are ordered by material,
//!    stably (the materials in the order the faces first use them, the
//!    faces without one as one more), into the contiguous
//!    [`MaterialRange`]s of [`Loaded::materials`]; otherwise they stay in
//!    the file's order and `materials` is empty;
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

use std::cell::RefCell;
use std::collections::hash_map::Entry;
use std::collections::{HashMap, HashSet};
use std::io::Read;
use std::path::Path;

use glisten::math::pow::MAX_SHININESS;
use glisten::math::{Normal, Vec3};
use glisten::mesh::{MAX_VERTICES, Triangle};
use glisten::setup::Material;
use glisten::setup::normals::{NormalWeighting, vertex_normals};

use crate::{Loaded, MaterialRange, OwnedMesh};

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
/// documentation), its vertices and normals made as `fit` says, with the
/// materials of its `mtllib` files (relative to the directory of `path`).
/// The mesh is named by the file name. The error is one line and names the
/// path.
pub fn load_obj(path: &Path, fit: Fit) -> Result<Loaded, String> {
    let bytes = read_input(path)?;
    let name = path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let dir = path.parent().unwrap_or(Path::new(""));
    parse_obj_in(&bytes, name, fit, Some(dir)).map_err(|e| format!("{}: {e}", path.display()))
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
/// and normals as `fit` says. No file is opened: an `mtllib` line is a
/// warning (use [`parse_obj_in`] to read the materials). The error is one
/// line, without the file name.
pub fn parse_obj(bytes: &[u8], name: String, fit: Fit) -> Result<Loaded, String> {
    parse_obj_in(bytes, name, fit, None)
}

/// [`parse_obj`], reading the `mtllib` files relative to `dir` (`None`: no
/// file is opened, and each `mtllib` line is a warning).
pub fn parse_obj_in(
    bytes: &[u8],
    name: String,
    fit: Fit,
    dir: Option<&Path>,
) -> Result<Loaded, String> {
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
    let Prepared {
        text,
        mut warnings,
        libraries,
    } = prepare(text, dir)?;
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    // tobj asks for each `mtllib` line's file in turn and appends its
    // materials, so its material ids index `materials` as pushed here. The
    // files were read by `prepare`; an unread one has no materials.
    let materials: RefCell<Vec<(String, Material)>> = RefCell::new(Vec::new());
    let (models, _) = tobj::load_obj_buf(
        &mut std::io::Cursor::new(text.as_bytes()),
        &options,
        |lib| {
            let key = lib.to_string_lossy();
            match libraries.get(key.as_ref()) {
                Some(library) => {
                    materials
                        .borrow_mut()
                        .extend(library.mapped.iter().cloned());
                    Ok(library.parsed.clone())
                }
                None => Ok((Vec::new(), HashMap::new())),
            }
        },
    )
    .map_err(describe)?;
    let materials = materials.into_inner();
    let mut soup = Soup::from_models(&models, fit.vertices == Vertices::Distinct);
    let ranges = soup.order_by_material(&materials);
    let mesh = soup.into_mesh(name, fit)?;
    warnings.shrink_to_fit();
    Ok(Loaded {
        mesh,
        materials: ranges,
        warnings,
    })
}

/// One MTL file as `prepare` read it: tobj's parse (handed to tobj again
/// when it meets the `mtllib` line) and its materials mapped to glisten's.
struct Library {
    parsed: (Vec<tobj::Material>, HashMap<String, usize>),
    mapped: Vec<(String, Material)>,
    warnings: Vec<String>,
}

/// The OBJ text as tobj is given it, the warnings so far, and the MTL
/// files read, by the name their `mtllib` line gives.
struct Prepared {
    text: String,
    warnings: Vec<String>,
    libraries: HashMap<String, Library>,
}

/// The glisten material of an MTL material, read as follows (a field the
/// material leaves out takes the demo material's, [`Material::PLASTIC`]):
///
/// - `Kd` is the colour, each channel clamped to `0..=1`, with `kd = 1`
///   (MTL's diffuse colour already holds the diffuse strength); without
///   `Kd`, the demo's colour and `kd`;
/// - `Ka` and `Ks` are RGB in MTL but scalars in glisten, whose ambient term
///   is `ka` times the colour and whose highlight is white (times the
///   light): `ka` is the mean of `Ka`'s three channels and `ks` the mean of
///   `Ks`'s, each clamped to `0..=16` (so a grey `Ka`/`Ks` maps exactly, a
///   tinted one by its average brightness);
/// - `Ns` is the shininess, rounded to a whole number and clamped to
///   `1..=2048` (the renderer's range) with a warning naming `file`, the
///   material and the value.
///
/// Any other clamp, and a non-finite value (which takes the demo's), is a
/// warning too.
pub fn material(mtl: &tobj::Material, file: &str, warnings: &mut Vec<String>) -> Material {
    let demo = Material::PLASTIC;
    let at = format!("{file}: material '{}'", mtl.name);
    let mut finite3 = |key: &str, v: Option<[f64; 3]>| match v {
        Some(v) if v.iter().all(|c| c.is_finite()) => Some(v),
        Some(_) => {
            warnings.push(format!(
                "{at}: {key} is not finite; the demo material's is used"
            ));
            None
        }
        None => None,
    };
    let diffuse = finite3("Kd", mtl.diffuse);
    let ambient = finite3("Ka", mtl.ambient);
    let specular = finite3("Ks", mtl.specular);
    let (color, kd) = match diffuse {
        Some(kd) => {
            if kd.iter().any(|c| !(0.0..=1.0).contains(c)) {
                warnings.push(format!(
                    "{at}: Kd {} {} {} clamped to 0..=1 per channel",
                    kd[0], kd[1], kd[2]
                ));
            }
            (kd.map(|c| c.clamp(0.0, 1.0) as f32), 1.0)
        }
        None => (demo.color, demo.kd),
    };
    let mut mean = |key: &str, v: Option<[f64; 3]>, default: f32| match v {
        Some(v) => {
            let m = (v[0] + v[1] + v[2]) / 3.0;
            if !(0.0..=16.0).contains(&m) {
                warnings.push(format!("{at}: {key} averages {m}, clamped to 0..=16"));
            }
            m.clamp(0.0, 16.0) as f32
        }
        None => default,
    };
    let ka = mean("Ka", ambient, demo.ka);
    let ks = mean("Ks", specular, demo.ks);
    let shininess = match mtl.shininess {
        Some(n) if n.is_finite() => {
            let max = f64::from(MAX_SHININESS);
            if !(1.0..=max).contains(&n) {
                warnings.push(format!("{at}: Ns {n} clamped to 1..={MAX_SHININESS}"));
            }
            n.round().clamp(1.0, max) as u16
        }
        Some(n) => {
            warnings.push(format!(
                "{at}: Ns {n} is not finite; the demo material's {} is used",
                demo.shininess
            ));
            demo.shininess
        }
        None => demo.shininess,
    };
    Material::new(color, ka, kd, ks, shininess)
}

/// Reads the MTL file `name` of an `mtllib` line relative to `dir`: its
/// materials, or why they are not used.
fn read_library(dir: &Path, name: &str) -> Result<Library, String> {
    let path = dir.join(name);
    let bytes = read_input(&path)?;
    let shown = path.display().to_string();
    let text = std::str::from_utf8(&bytes)
        .map_err(|_| format!("{shown}: not UTF-8 text, so not an MTL file"))?;
    // tobj 4.0 panics on a colour of fewer than three numbers.
    for (k, line) in text.split('\n').enumerate() {
        let mut words = line.split_whitespace();
        if let Some(key @ ("Ka" | "Kd" | "Ks" | "Ke")) = words.next()
            && words.count() < 3
        {
            return Err(format!(
                "{shown}: malformed MTL file (line {}: '{key}' needs three numbers, r g b)",
                k + 1
            ));
        }
    }
    let parsed = tobj::load_mtl_buf(&mut std::io::Cursor::new(text.as_bytes()))
        .map_err(|e| format!("{shown}: malformed MTL file ({e})"))?;
    let mut warnings = Vec::new();
    let file = Path::new(name)
        .file_name()
        .map_or_else(|| name.to_string(), |n| n.to_string_lossy().into_owned());
    let mapped = parsed
        .0
        .iter()
        .map(|m| (m.name.clone(), material(m, &file, &mut warnings)))
        .collect();
    Ok(Library {
        parsed,
        mapped,
        warnings,
    })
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

/// The text as tobj is given it: material lines in the one form tobj
/// parses (`mtllib NAME`, `usemtl NAME`: tobj splits at the first space, so
/// a tab or leading blanks would lose the name), the unusable ones dropped
/// with a warning; the MTL files of the `mtllib` lines read (relative to
/// `dir`; with `None`, none is), each failure a warning; a warning for each
/// `usemtl` naming no material read before it (once per name); and a check
/// that either every face gives normals or none does.
fn prepare(text: &str, dir: Option<&Path>) -> Result<Prepared, String> {
    let mut out = String::with_capacity(text.len());
    let mut warnings = Vec::new();
    let mut libraries: HashMap<String, Library> = HashMap::new();
    // The material names read so far, and the unknown names warned about.
    let mut known: HashSet<String> = HashSet::new();
    let mut unknown: HashSet<String> = HashSet::new();
    // The first face line with normals and the first without.
    let (mut with, mut without) = (None, None);
    // Positions, texture coordinates and normals so far.
    let mut counts = [0u64; 3];
    for (k, line) in text.split('\n').enumerate() {
        let mut tokens = line.split_whitespace();
        let first = tokens.next();
        if let Some(keyword @ ("mtllib" | "usemtl")) = first {
            // The rest of the line: a file name may hold spaces.
            let rest = line.trim_start().get(keyword.len()..).unwrap_or("").trim();
            let what = if keyword == "mtllib" {
                "an MTL file name"
            } else {
                "a material name"
            };
            if rest.is_empty() {
                warnings.push(format!(
                    "line {}: '{keyword}' without {what}, ignored",
                    k + 1
                ));
                continue;
            }
            if keyword == "mtllib" {
                match dir {
                    None => warnings.push(format!(
                        "line {}: 'mtllib {rest}' not read (no directory to read it from); \
                         its materials are not used",
                        k + 1
                    )),
                    Some(dir) => {
                        if !libraries.contains_key(rest) {
                            match read_library(dir, rest) {
                                Ok(library) => {
                                    warnings.extend(library.warnings.iter().cloned());
                                    known.extend(library.parsed.0.iter().map(|m| m.name.clone()));
                                    libraries.insert(rest.to_string(), library);
                                }
                                Err(e) => warnings.push(format!(
                                    "line {}: mtllib: {e}; its materials are not used",
                                    k + 1
                                )),
                            }
                        }
                    }
                }
            } else if !known.contains(rest) && unknown.insert(rest.to_string()) {
                warnings.push(format!(
                    "line {}: 'usemtl {rest}' names no material of the MTL files read \
                     before it; its faces take the default material",
                    k + 1
                ));
            }
            out.push_str(keyword);
            out.push(' ');
            out.push_str(rest);
            out.push('\n');
            continue;
        }
        match first {
            Some("v") => counts[0] += 1,
            Some("vt") => counts[1] += 1,
            Some("vn") => counts[2] += 1,
            _ => {}
        }
        if matches!(first, Some("f" | "l" | "p")) {
            for corner in tokens {
                check_corner(corner, &counts).map_err(|e| format!("line {}: {e}", k + 1))?;
                if first == Some("f") {
                    let has_normal = corner.split('/').nth(2).is_some_and(|n| !n.is_empty());
                    let slot = if has_normal { &mut with } else { &mut without };
                    slot.get_or_insert(k + 1);
                }
            }
        }
        out.push_str(line);
        out.push('\n');
    }
    if let (Some(a), Some(b)) = (with, without) {
        return Err(format!(
            "some faces give vertex normals (line {a}) and some do not (line {b}): \
             give every face normals ('f v//vn') or none, for smooth normals"
        ));
    }
    Ok(Prepared {
        text: out,
        warnings,
        libraries,
    })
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
    /// Per triangle: tobj's material id.
    materials: Vec<Option<usize>>,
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
            materials: Vec::new(),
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
            soup.materials
                .extend(std::iter::repeat_n(m.material_id, m.indices.len() / 3));
        }
        soup
    }

    /// Orders the triangles by material, stably: the materials in the order
    /// the triangles first use them, the triangles without one (or with an
    /// id beyond `materials`, tobj's list) as one more. Returns the ranges,
    /// or none (the order untouched) when no triangle has a material.
    fn order_by_material(&mut self, materials: &[(String, Material)]) -> Vec<MaterialRange> {
        let key = |id: Option<usize>| id.filter(|&i| i < materials.len());
        if self.materials.iter().all(|&id| key(id).is_none()) {
            return Vec::new();
        }
        let mut order: Vec<Option<usize>> = Vec::new();
        for &id in &self.materials {
            if !order.contains(&key(id)) {
                order.push(key(id));
            }
        }
        let rank = |id: Option<usize>| order.iter().position(|&k| k == key(id)).unwrap_or(0);
        let mut triangles: Vec<usize> = (0..self.materials.len()).collect();
        // Stable: a material's triangles keep the file's order.
        triangles.sort_by_key(|&t| rank(self.materials[t]));
        self.corners = triangles
            .iter()
            .flat_map(|&t| self.corners.get(3 * t..3 * t + 3).into_iter().flatten())
            .copied()
            .collect();
        self.materials = triangles.iter().map(|&t| self.materials[t]).collect();
        let mut ranges = Vec::with_capacity(order.len());
        let mut start = 0;
        for k in order {
            let count = self.materials.iter().filter(|&&id| key(id) == k).count();
            let (name, material) = match k {
                Some(i) => (materials[i].0.clone(), Some(materials[i].1)),
                None => (String::new(), None),
            };
            ranges.push(MaterialRange {
                name,
                material,
                triangles: start..start + count,
            });
            start += count;
        }
        ranges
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

    /// A fresh directory for one test, removed when dropped.
    struct Dir(std::path::PathBuf);

    impl Dir {
        fn new(test: &str) -> Self {
            let dir =
                std::env::temp_dir().join(format!("glisten-mesh-{test}-{}", std::process::id()));
            let _ = std::fs::remove_dir_all(&dir);
            std::fs::create_dir_all(&dir).unwrap();
            Self(dir)
        }

        /// Writes `text` to `name` in the directory and returns its path.
        fn write(&self, name: &str, text: &str) -> std::path::PathBuf {
            let path = self.0.join(name);
            std::fs::write(&path, text).unwrap();
            path
        }
    }

    impl Drop for Dir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    /// Four triangles, the first and third in `a`, the second and fourth in
    /// `b`.
    const SPLIT: &str = "mtllib two.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n\
                         usemtl a\nf 1 2 3\nusemtl b\nf 2 4 3\n\
                         usemtl a\nf 1 3 2\nusemtl b\nf 2 3 4\n";

    #[test]
    fn triangles_are_ordered_by_material_stably() {
        let dir = Dir::new("order");
        dir.write(
            "two.mtl",
            "newmtl a\nKd 1 0.5 0\nKa 0.1 0.2 0.3\nKs 0.2 0.4 0.6\nNs 10.4\n\
             newmtl b\nKd 0 0 1\n",
        );
        let path = dir.write("split.obj", SPLIT);
        let loaded = load_obj(&path, Fit::SIMULATOR).unwrap();
        assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
        let plain = parse_obj(SPLIT.as_bytes(), "split.obj".into(), Fit::SIMULATOR).unwrap();
        // Without the materials (no directory): the file's order.
        assert!(plain.materials.is_empty());
        let t = &plain.mesh.triangles;
        let p = |m: &OwnedMesh, k: usize| m.triangles[k].map(|i| m.positions[usize::from(i)]);
        // With them: a's triangles (1 and 3), then b's (2 and 4), each in order.
        let order: Vec<_> = (0..4).map(|k| p(&loaded.mesh, k)).collect();
        let expected: Vec<_> = [0, 2, 1, 3].map(|k| p(&plain.mesh, k)).to_vec();
        assert_eq!(order, expected);
        assert_eq!(t.len(), 4);
        let ranges: Vec<_> = loaded
            .materials
            .iter()
            .map(|m| (m.name.as_str(), m.triangles.clone()))
            .collect();
        assert_eq!(ranges, [("a", 0..2), ("b", 2..4)]);
        // Kd is the colour with kd 1; Ka and Ks by their means; Ns rounded.
        let a = loaded.materials[0].material.unwrap();
        assert_eq!(a, Material::new([1.0, 0.5, 0.0], 0.2, 1.0, 0.4, 10));
        // What b leaves out is the demo material's.
        let b = loaded.materials[1].material.unwrap();
        let demo = Material::PLASTIC;
        assert_eq!(
            b,
            Material::new([0.0, 0.0, 1.0], demo.ka, 1.0, demo.ks, demo.shininess)
        );
        for range in &loaded.materials {
            assert!(loaded.mesh.sub_mesh(range.triangles.clone()).is_ok());
        }
        assert!(loaded.mesh.sub_mesh(3..5).is_err());
    }

    #[test]
    fn shininess_is_clamped_with_a_warning_naming_the_file_and_value() {
        let dir = Dir::new("clamp");
        dir.write("two.mtl", "newmtl a\nNs 5000\nnewmtl b\nNs 0.25\n");
        let loaded = load_obj(&dir.write("split.obj", SPLIT), Fit::SIMULATOR).unwrap();
        let n: Vec<u16> = loaded
            .materials
            .iter()
            .map(|m| m.material.unwrap().shininess)
            .collect();
        assert_eq!(n, [2048, 1]);
        assert_eq!(
            loaded.warnings,
            [
                "two.mtl: material 'a': Ns 5000 clamped to 1..=2048",
                "two.mtl: material 'b': Ns 0.25 clamped to 1..=2048",
            ]
        );
    }

    #[test]
    fn a_missing_or_malformed_mtl_file_is_a_warning_and_the_file_order() {
        let dir = Dir::new("missing");
        let path = dir.write("split.obj", SPLIT);
        let plain = parse_obj(SPLIT.as_bytes(), "split.obj".into(), Fit::SIMULATOR).unwrap();
        let missing = load_obj(&path, Fit::SIMULATOR).unwrap();
        dir.write("two.mtl", "newmtl a\nKd 1 2\n");
        let malformed = load_obj(&path, Fit::SIMULATOR).unwrap();
        for (loaded, why) in [(missing, "cannot read"), (malformed, "malformed MTL file")] {
            // Exactly the mesh without materials.
            assert!(loaded.materials.is_empty());
            assert_eq!(loaded.mesh, plain.mesh);
            let w = &loaded.warnings;
            assert_eq!(w.len(), 3, "{w:?}");
            assert!(
                w[0].starts_with("line 1: mtllib: ") && w[0].contains(why),
                "{w:?}"
            );
            assert!(w[0].contains("two.mtl"), "{w:?}");
            assert!(w[0].ends_with("its materials are not used"), "{w:?}");
            assert!(
                w[1].starts_with("line 6: 'usemtl a' names no material"),
                "{w:?}"
            );
            assert!(
                w[2].starts_with("line 8: 'usemtl b' names no material"),
                "{w:?}"
            );
        }
    }

    #[test]
    fn a_usemtl_naming_an_unknown_material_takes_the_default() {
        let dir = Dir::new("unknown");
        dir.write("two.mtl", "newmtl b\nKd 0 0 1\n");
        let loaded = load_obj(&dir.write("split.obj", SPLIT), Fit::SIMULATOR).unwrap();
        assert_eq!(
            loaded.warnings,
            [
                "line 6: 'usemtl a' names no material of the MTL files read before it; \
              its faces take the default material"
            ]
        );
        let ranges: Vec<_> = loaded
            .materials
            .iter()
            .map(|m| (m.name.as_str(), m.material.is_some(), m.triangles.clone()))
            .collect();
        // The faces without a material are one range, where they first come.
        assert_eq!(ranges, [("", false, 0..2), ("b", true, 2..4)]);
    }
}
