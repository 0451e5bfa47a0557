//! Mesh files as robot descriptions ship them: STL (binary or ASCII), Wavefront OBJ and
//! COLLADA, read by `mesh-loader` into one triangle surface. The one home of mesh reading:
//! the collision hulls ([`crate::collision::Geom::mesh_hull`]) and the GUI's drawing both
//! read through [`read_mesh`], so what is drawn and what collides come from the same
//! positions.
//!
//! Safety as for the URDF itself (`dynamics::Model::from_urdf_file`): only regular files
//! are opened (a FIFO or `/dev/zero` neither blocks nor streams forever), at most
//! [`MAX_MESH_BYTES`] of them; an OBJ's material library is never opened (the colour
//! comes from the URDF); a panic inside the parser on malformed input becomes an error.
//!
//! COLLADA: `<unit meter="...">` is applied (a file in millimetres comes out in metres)
//! and so are the node transforms of the visual scene; `<up_axis>` is ignored, as RViz
//! ignores it, so a Y_UP file is taken as drawn in the URDF's frame.

use std::cell::Cell;
use std::collections::HashMap;
use std::path::Path;

/// The formats read, as messages name them.
pub const MESH_FORMATS: &str = "STL, OBJ and COLLADA (.stl, .obj, .dae)";

/// Largest mesh file read (bytes): 64 MiB, as for a URDF. The reference Sawyer's largest
/// mesh is 1.6 MB; a COLLADA file's XML tree takes several times its size in memory.
/// A binary STL may be larger ([`MAX_STREAMED_STL_BYTES`]): it is streamed to its hull.
pub const MAX_MESH_BYTES: u64 = 64 << 20;

pub use stl_stream::{parse_binary_stl_hull, MAX_STREAMED_STL_BYTES};

/// A triangle surface read from a file: positions (m, the mesh's frame, scaled) and
/// counter-clockwise triangles seen from outside (turned when a negative scale mirrors
/// the mesh). Corners are shared where the file repeats a position exactly; only corners
/// of triangles are kept; triangles of zero area are left out.
#[derive(Clone, Debug, PartialEq)]
pub struct TriMesh {
    pub positions: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
}

/// A mesh format, from the file name's extension (any case), else from the first bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    Stl,
    Obj,
    Collada,
}

impl MeshFormat {
    fn name(self) -> &'static str {
        match self {
            MeshFormat::Stl => "STL",
            MeshFormat::Obj => "OBJ",
            MeshFormat::Collada => "COLLADA",
        }
    }

    /// The format of `bytes` named `path`: by extension, else by content (ASCII STL's
    /// `solid`, COLLADA's `<COLLADA`). `None` when neither tells.
    pub fn detect(path: &Path, bytes: &[u8]) -> Option<MeshFormat> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("stl") => return Some(MeshFormat::Stl),
            Some("obj") => return Some(MeshFormat::Obj),
            Some("dae") => return Some(MeshFormat::Collada),
            _ => {}
        }
        let head = &bytes[..bytes.len().min(1024)];
        let text = String::from_utf8_lossy(head);
        if text.trim_start().starts_with("solid") {
            Some(MeshFormat::Stl)
        } else if text.contains("<COLLADA") {
            Some(MeshFormat::Collada)
        } else {
            None
        }
    }
}

/// Reads a mesh file, scaled per axis (the URDF's `scale`). The error is one line saying
/// what is wrong with the file (the caller names the file and who asked for it).
///
/// A file of at most [`MAX_MESH_BYTES`] is read whole. A binary STL above that, up to
/// [`MAX_STREAMED_STL_BYTES`], is streamed and only its convex hull kept (see
/// `stl_stream.rs`): the mesh returned is that hull. Anything larger is refused with the
/// fix (decimate the mesh, or give the link a primitive shape).
pub fn read_mesh(path: &Path, scale: [f64; 3]) -> Result<TriMesh, String> {
    use std::io::Read;
    let (file, len) = dynamics::open_regular_file(path).map_err(|e| e.to_string())?;
    let io = |e: std::io::Error| dynamics::FileError::Io(e).to_string();
    if len <= MAX_MESH_BYTES {
        let mut bytes = Vec::with_capacity(len as usize);
        // `take`: a file that grows meanwhile, or lies about its size, is still bounded.
        (&file)
            .take(MAX_MESH_BYTES + 1)
            .read_to_end(&mut bytes)
            .map_err(io)?;
        if bytes.len() as u64 > MAX_MESH_BYTES {
            let e = dynamics::FileError::TooLarge {
                len: bytes.len() as u64,
                limit: MAX_MESH_BYTES,
                what: "mesh file",
            };
            return Err(e.to_string());
        }
        return parse_mesh(&bytes, path, scale);
    }
    let mut head = Vec::with_capacity(84);
    (&file).take(84).read_to_end(&mut head).map_err(io)?;
    let format = MeshFormat::detect(path, &head);
    let binary_stl = stl_stream::is_binary_by_size(&head, len);
    if format == Some(MeshFormat::Stl) && binary_stl && len <= MAX_STREAMED_STL_BYTES {
        return stl_stream::binary_stl_hull(file, len, scale);
    }
    let size = dynamics::file_size;
    let why = match (format, binary_stl) {
        (Some(MeshFormat::Stl), true) => format!(
            "is a binary STL of {}, over the {} one may be",
            size(len),
            size(MAX_STREAMED_STL_BYTES)
        ),
        (Some(MeshFormat::Stl), false) => format!(
            "is {}, over the {} a mesh file may be (a binary STL, whose convex hull is read \
             streaming, may be up to {}; this one is ASCII or its size does not match its \
             triangle count)",
            size(len),
            size(MAX_MESH_BYTES),
            size(MAX_STREAMED_STL_BYTES)
        ),
        _ => format!(
            "is {}, over the {} a mesh file may be (a binary STL may be up to {})",
            size(len),
            size(MAX_MESH_BYTES),
            size(MAX_STREAMED_STL_BYTES)
        ),
    };
    Err(format!("{why}: {TOO_LARGE_FIX}"))
}

/// What to do about a mesh file too large to read.
pub const TOO_LARGE_FIX: &str = "decimate it to fewer triangles (MeshLab's Simplification: \
    Quadric Edge Collapse Decimation, or `meshlabserver`; Blender's Decimate modifier) and \
    save it as binary STL, or use a primitive shape (box, cylinder, sphere) instead";

/// One warning per mesh file of `model` (visual or collision) that cannot be found or
/// read, each one line naming the model, the links that use it, the mesh and why. For the
/// commands that need no mesh (the dynamics, `Model.load` in Python): they work on and
/// warn. Each file is read once, however many shapes use it.
pub fn model_mesh_warnings(model: &dynamics::Model) -> Vec<String> {
    // (file name, scale bits) -> (problem if any, users as `link "NAME" visual`), in the
    // order first met.
    type Key = (String, [u64; 3]);
    let mut files: Vec<(Key, Option<String>, Vec<String>)> = Vec::new();
    let shapes = model
        .visuals()
        .iter()
        .map(|g| ("visual", g))
        .chain(model.collisions().iter().map(|g| ("collision", g)));
    for (kind, g) in shapes {
        let dynamics::Shape::Mesh { filename, scale } = &g.shape else {
            continue;
        };
        let scale = [scale.x, scale.y, scale.z];
        let key = (filename.clone(), scale.map(f64::to_bits));
        let user = format!("link \"{}\" {kind}", model.frames()[g.frame].name);
        if let Some((_, _, users)) = files.iter_mut().find(|(k, _, _)| *k == key) {
            users.push(user);
            continue;
        }
        let problem = match model.resolve_mesh(filename) {
            Err(e) => Some(e),
            Ok(path) => read_mesh(&path, scale)
                .err()
                .map(|e| format!("mesh {}: {e}", path.display())),
        };
        files.push((key, problem, vec![user]));
    }
    files
        .into_iter()
        .filter_map(|(_, problem, users)| {
            Some(format!(
                "{}: {}: {} (the formats read are {MESH_FORMATS}; the dynamics do not need it)",
                model.source_name,
                users.join(", "),
                problem?
            ))
        })
        .collect()
}

/// A binary STL is an 80-byte header, a u32 triangle count and 50 bytes a triangle. A
/// count that disagrees with the size means a cut or padded file: the parser would read
/// one of the two numbers and drop (or invent) triangles without a word. Text that starts
/// with `solid` and is all ASCII is an ASCII STL, whose size says nothing.
fn check_binary_stl_count(bytes: &[u8]) -> Result<(), String> {
    const HEADER: usize = 84;
    let ascii = bytes.trim_ascii_start().starts_with(b"solid") && bytes.is_ascii();
    if ascii || bytes.len() < HEADER {
        return Ok(());
    }
    let declared = u32::from_le_bytes(bytes[80..HEADER].try_into().expect("4 bytes"));
    match binary_stl_count_problem(
        declared,
        bytes.len(),
        bytes.ends_with(b"\n"),
        bytes.ends_with(b"\r\n"),
    ) {
        Some(problem) => Err(problem),
        None => Ok(()),
    }
}

/// The refusal of a binary STL of `len` bytes that declares `declared` triangles, if its
/// size does not hold them (a line break after them, `\n` or `\r\n`, allowed).
fn binary_stl_count_problem(
    declared: u32,
    len: usize,
    ends_nl: bool,
    ends_crlf: bool,
) -> Option<String> {
    const HEADER: usize = 84;
    const TRIANGLE: usize = 50;
    let body = len - HEADER;
    // Some exporters end the file with a line break; the parser allows it, so do we.
    let body = match body % TRIANGLE {
        1 if ends_nl => body - 1,
        2 if ends_crlf => body - 2,
        _ => body,
    };
    if body.is_multiple_of(TRIANGLE) && body / TRIANGLE == declared as usize {
        return None;
    }
    Some(format!(
        "is a binary STL declaring {declared} triangles, but its {len} bytes hold {}{} \
         (84 bytes of header and count, 50 a triangle): the file is cut or padded",
        body / TRIANGLE,
        if body.is_multiple_of(TRIANGLE) {
            String::new()
        } else {
            format!(" and {} bytes", body % TRIANGLE)
        }
    ))
}

/// Parses mesh bytes whose format `path`'s extension (or the bytes) tells; see
/// [`read_mesh`].
pub fn parse_mesh(bytes: &[u8], path: &Path, scale: [f64; 3]) -> Result<TriMesh, String> {
    let format = MeshFormat::detect(path, bytes).ok_or_else(|| {
        format!(
            "is of no format read: the ones read are {MESH_FORMATS}, told by the extension \
             (or an ASCII STL's \"solid\", a COLLADA file's \"<COLLADA\")"
        )
    })?;
    if format == MeshFormat::Stl {
        check_binary_stl_count(bytes)?;
    }
    // Messages of the parser name the file by its name only: the caller shows the path.
    let short = Path::new(path.file_name().unwrap_or(path.as_os_str()));
    let loader = mesh_loader::Loader::default();
    let scene = quietly(|| match format {
        MeshFormat::Stl => loader.load_stl_from_slice(bytes, short),
        MeshFormat::Collada => loader.load_collada_from_slice(bytes, short),
        // The material library is not read (the URDF gives the colour): a reader that
        // refuses every file, which mesh-loader takes as "no materials".
        MeshFormat::Obj => loader.load_obj_from_slice_with_reader(bytes, short, |_: &Path| {
            Err(std::io::Error::other("material libraries are not read"))
        }),
    })
    .and_then(|r| r.map_err(|e| one_line(&e.to_string())))
    .map_err(|m| format!("is not a readable {} file: {m}", format.name()))?;
    let mesh = surface(&scene.meshes, scale)?;
    if mesh.triangles.is_empty() {
        return Err(format!(
            "holds no triangles (read as {}, {} mesh(es))",
            format.name(),
            scene.meshes.len()
        ));
    }
    Ok(mesh)
}

/// The meshes of a file as one surface: corners welded where their positions are equal
/// (bit for bit, -0 as 0), scaled; see [`TriMesh`].
fn surface(meshes: &[mesh_loader::Mesh], scale: [f64; 3]) -> Result<TriMesh, String> {
    let mirrored = scale[0] * scale[1] * scale[2] < 0.0;
    let mut welded: HashMap<[u32; 3], u32> = HashMap::new();
    let mut positions: Vec<[f64; 3]> = Vec::new();
    let mut triangles = Vec::new();
    for m in meshes {
        for face in &m.faces {
            let mut corners = [0u32; 3];
            for (k, &v) in face.iter().enumerate() {
                let p = m.vertices.get(v as usize).ok_or_else(|| {
                    format!(
                        "a triangle refers to vertex {v} of a mesh with {}",
                        m.vertices.len()
                    )
                })?;
                // + 0.0 turns -0 into 0, so the two weld.
                let key = p.map(|c| (c + 0.0).to_bits());
                let next = positions.len() as u32;
                corners[k] = *welded.entry(key).or_insert_with(|| {
                    positions.push([0, 1, 2].map(|i| f64::from(p[i]) * scale[i]));
                    next
                });
            }
            if mirrored {
                corners.swap(1, 2);
            }
            let [a, b, c] = corners.map(|v| positions[v as usize]);
            if area2(a, b, c) > 0.0 {
                triangles.push(corners);
            }
        }
    }
    // Non-finite first, then too far, as a streamed STL says it of its first such vertex.
    let coords = || positions.iter().flatten().copied();
    let bad = coords()
        .find(|x| !x.is_finite())
        .or_else(|| coords().find_map(|x| vertex_problem(x).map(|_| x)));
    if let Some(problem) = bad.and_then(vertex_problem) {
        return Err(problem);
    }
    Ok(TriMesh {
        positions,
        triangles,
    })
}

/// What is wrong with a vertex coordinate `x` (m, after scaling), if anything: not finite,
/// or farther than any position a scenario may name (a wrong unit or scale, which would
/// overflow the geometry's distance queries).
fn vertex_problem(x: f64) -> Option<String> {
    let far = crate::scenario::ranges::MAX_POSITION_M;
    if !x.is_finite() {
        Some("holds a non-finite vertex (after scaling)".into())
    } else if x.abs() > far {
        Some(format!(
            "holds a vertex {x:.3e} m from its origin (after scaling), over the {far} m a \
             mesh may reach: check the file's unit and the URDF's scale"
        ))
    } else {
        None
    }
}

/// Twice the area of triangle a b c.
fn area2(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let (u, v) = (
        [0, 1, 2].map(|i| b[i] - a[i]),
        [0, 1, 2].map(|i| c[i] - a[i]),
    );
    let n = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt()
}

fn one_line(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

thread_local! {
    /// Set while this thread parses a mesh: its panics are caught and become errors, so
    /// the panic hook stays quiet for them.
    static QUIET: Cell<bool> = const { Cell::new(false) };
}

/// Runs the parser, a panic (mesh-loader indexes its arrays with the file's indices)
/// becoming the error "the parser failed: ...". The process's panic hook is wrapped once
/// so that such a caught panic prints nothing; every other panic prints as before.
fn quietly<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !QUIET.with(Cell::get) {
                previous(info);
            }
        }));
    });
    QUIET.with(|q| q.set(true));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    QUIET.with(|q| q.set(false));
    result.map_err(|payload| {
        let what = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "no message".into());
        format!("the parser failed on it ({})", one_line(&what))
    })
}

pub mod samples;
mod stl_stream;
#[cfg(test)]
mod tests;
