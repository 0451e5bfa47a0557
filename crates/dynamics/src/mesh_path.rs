//! Where a URDF's mesh file is on disk: one rule for the viewer and the collision shapes.

use std::path::{Path, PathBuf};

/// Resolves a URDF mesh file name: `package://pkg/rest` is looked up by searching upward
/// from the URDF's folder for a folder named `pkg` (the URDF's own folder counts);
/// `file://` and absolute paths are taken as they are; relative paths are relative to the
/// URDF's folder. Returns `None` when no existing file matches.
pub fn resolve_mesh_path(filename: &str, urdf_dir: Option<&Path>) -> Option<PathBuf> {
    if let Some(rest) = filename.strip_prefix("package://") {
        let (package, inner) = rest.split_once('/')?;
        let mut dir = urdf_dir?.to_path_buf();
        if let Ok(abs) = dir.canonicalize() {
            dir = abs;
        }
        let mut cursor: Option<&Path> = Some(&dir);
        while let Some(d) = cursor {
            if d.file_name().is_some_and(|n| n == package) {
                let candidate = d.join(inner);
                if candidate.is_file() {
                    return Some(candidate);
                }
            }
            let candidate = d.join(package).join(inner);
            if candidate.is_file() {
                return Some(candidate);
            }
            cursor = d.parent();
        }
        return None;
    }
    let plain = filename.strip_prefix("file://").unwrap_or(filename);
    let path = Path::new(plain);
    let candidate = if path.is_absolute() {
        path.to_path_buf()
    } else {
        urdf_dir?.join(path)
    };
    candidate.is_file().then_some(candidate)
}
