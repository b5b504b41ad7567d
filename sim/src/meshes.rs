//! The meshes the simulator renders: the built-in shapes of the core, and OBJ
//! files loaded with `tobj`.
//!
//! An OBJ file is read as follows:
//!
//! 1. `tobj` parses it and triangulates its polygons (texture coordinates and
//!    materials are ignored; every object and group goes into one mesh);
//! 2. every position must be finite, and there must be at least one face;
//! 3. the positions are fitted to the unit sphere in `f64`: centred on the
//!    middle of their bounding box (as `Mesh::bounding_sphere` does) and
//!    scaled so the farthest is 1 away, then rounded to 16.16;
//! 4. a vertex is a distinct pair of rounded position and Q1.14 normal: with
//!    the file's normals, a position whose faces give it different normals
//!    is split into one vertex per normal; without normals, faces that share
//!    a position share the vertex (OBJ files often repeat the vertices along
//!    seams) and smooth normals are computed from the faces around it;
//! 5. the mesh must have at most [`MAX_VERTICES`] vertices after splitting
//!    (the core's indices are `u16`).

use std::collections::HashMap;
use std::collections::hash_map::Entry;
use std::path::Path;

use glisten::Mesh;
use glisten::math::{Normal, Vec3};
use glisten::mesh::{MAX_VERTICES, Triangle};

use crate::Error;

/// The names `--mesh` accepts for the built-in meshes.
pub const BUILT_IN: [&str; 4] = ["teapot", "sphere", "icosphere", "torus"];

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

/// The mesh `--mesh` names: a built-in one, or else an OBJ file.
pub fn load(name_or_path: &str) -> Result<OwnedMesh, Error> {
    if BUILT_IN.contains(&name_or_path) {
        return built_in(name_or_path);
    }
    let path = Path::new(name_or_path);
    if !path.exists() && path.extension().is_none() {
        return Err(Error::input(format!(
            "unknown mesh '{name_or_path}': expected {} or the path of an OBJ file",
            BUILT_IN.join(", ")
        )));
    }
    load_obj(path)
}

/// A built-in mesh by name (one of [`BUILT_IN`]).
pub fn built_in(name: &str) -> Result<OwnedMesh, Error> {
    Err(Error::input(format!(
        "built-in mesh '{name}' is not yet available in this build: pass an OBJ file"
    )))
}

/// Loads, fits and quantises an OBJ file (see the module documentation).
pub fn load_obj(path: &Path) -> Result<OwnedMesh, Error> {
    let shown = path.display();
    if let Err(e) = std::fs::metadata(path) {
        return Err(Error::input(format!("cannot read {shown}: {e}")));
    }
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    // Materials are ignored, so a missing or broken .mtl file is not an error.
    let (models, _materials) = tobj::load_obj(path, &options)
        .map_err(|e| Error::input(format!("{shown}: {}", describe(e))))?;
    let soup = Soup::from_models(&models);
    let name = path
        .file_name()
        .map_or_else(|| shown.to_string(), |n| n.to_string_lossy().into_owned());
    soup.into_mesh(name)
        .map_err(|e| Error::input(format!("{shown}: {e}")))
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
            normals = smooth_normals(&positions, &triangles);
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
/// sphere, rounded to 16.16 bits.
fn fit(positions: &[[f64; 3]]) -> Result<Vec<[i32; 3]>, String> {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in positions {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let centre: [f64; 3] = std::array::from_fn(|k| lo[k] + (hi[k] - lo[k]) / 2.0);
    let radius = positions
        .iter()
        .map(|p| {
            let d: [f64; 3] = std::array::from_fn(|k| p[k] - centre[k]);
            (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
        })
        .fold(0.0, f64::max);
    if !(radius.is_finite() && radius > 0.0) {
        return Err(if radius == 0.0 {
            "the mesh has zero size (all its vertices are at one point)".into()
        } else {
            "the mesh is too large to fit (coordinates overflow)".into()
        });
    }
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

/// Smooth, angle-weighted vertex normals.
fn smooth_normals(positions: &[Vec3], triangles: &[Triangle]) -> Vec<Normal> {
    let p: Vec<[f64; 3]> = positions
        .iter()
        .map(|v| v.to_bits().map(|c| f64::from(c) / 65536.0))
        .collect();
    let mut sum = vec![[0.0f64; 3]; positions.len()];
    for t in triangles {
        let [a, b, c] = t.map(usize::from);
        let sub = |i: usize, j: usize| -> [f64; 3] { std::array::from_fn(|k| p[j][k] - p[i][k]) };
        let cross = |u: [f64; 3], v: [f64; 3]| {
            [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ]
        };
        let dot = |u: [f64; 3], v: [f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
        let face = cross(sub(a, b), sub(a, c));
        let len = dot(face, face).sqrt();
        if len == 0.0 {
            continue;
        }
        for (i, j, k) in [(a, b, c), (b, c, a), (c, a, b)] {
            let (e1, e2) = (sub(i, j), sub(i, k));
            let angle = dot(cross(e1, e2), cross(e1, e2)).sqrt().atan2(dot(e1, e2));
            for q in 0..3 {
                sum[i][q] += face[q] / len * angle;
            }
        }
    }
    sum.into_iter()
        .map(|s| quantise_normal(s).unwrap_or(Normal::PLUS_Z))
        .collect()
}
