//! Where a URDF's mesh file is on disk: one rule for the viewer and the collision shapes.
//!
//! `package://PKG/REST` is looked up, in this order, in
//! 1. the package folders named by the user (`--package-dir`, then the scenario's
//!    `robot.package_dirs`),
//! 2. the folders of `ROS_PACKAGE_PATH` (separated by `:`),
//! 3. the URDF's folder and every folder above it (today's search: a copied description
//!    whose meshes sit beside it still loads).
//!
//! In each folder D of 1 and 2, D itself is package PKG when it is named PKG, else D/PKG is
//! (no package.xml is read). `file://` and absolute names are taken as they are; relative
//! names are relative to the URDF's folder.

use std::path::{Path, PathBuf};

/// The folders `package://` names are looked up in before the upward search.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PackageSearch {
    /// Named by the user, in order.
    pub dirs: Vec<PathBuf>,
    /// `ROS_PACKAGE_PATH`'s folders, in order.
    pub ros_package_path: Vec<PathBuf>,
}

impl PackageSearch {
    /// The user's folders, then those of the environment's `ROS_PACKAGE_PATH`.
    pub fn from_env(dirs: &[PathBuf]) -> Self {
        let ros_package_path = std::env::var_os("ROS_PACKAGE_PATH")
            .map(|v| {
                std::env::split_paths(&v)
                    .filter(|p| !p.as_os_str().is_empty())
                    .collect()
            })
            .unwrap_or_default();
        PackageSearch {
            dirs: dirs.to_vec(),
            ros_package_path,
        }
    }
}

/// Resolves a URDF mesh file name (see the module's doc for the order). The error is one
/// line: the name, every file it looked for, and how to name a package folder.
pub fn resolve_mesh_path(
    filename: &str,
    urdf_dir: Option<&Path>,
    search: &PackageSearch,
) -> Result<PathBuf, String> {
    let Some(rest) = filename.strip_prefix("package://") else {
        let plain = filename.strip_prefix("file://").unwrap_or(filename);
        let path = Path::new(plain);
        let candidate = if path.is_absolute() {
            path.to_path_buf()
        } else {
            match urdf_dir {
                Some(d) => d.join(path),
                None => {
                    return Err(format!(
                        "mesh \"{filename}\" not found: a relative name needs the URDF's \
                         folder, and this model has none"
                    ))
                }
            }
        };
        return if candidate.is_file() {
            Ok(candidate)
        } else {
            Err(format!(
                "mesh \"{filename}\" not found: no file {}",
                candidate.display()
            ))
        };
    };
    let Some((package, inner)) = rest.split_once('/') else {
        return Err(format!(
            "mesh \"{filename}\": not package://PACKAGE/PATH (no path after the package)"
        ));
    };
    let mut looked: Vec<String> = Vec::new();
    let named = search.dirs.iter().chain(&search.ros_package_path);
    for dir in named {
        let candidate = if dir.file_name().is_some_and(|n| n == package) {
            dir.join(inner)
        } else {
            dir.join(package).join(inner)
        };
        if candidate.is_file() {
            return Ok(candidate);
        }
        looked.push(candidate.display().to_string());
    }
    if let Some(start) = urdf_dir {
        let mut dir = start.to_path_buf();
        if let Ok(abs) = dir.canonicalize() {
            dir = abs;
        }
        let mut cursor: Option<&Path> = Some(&dir);
        while let Some(d) = cursor {
            if d.file_name().is_some_and(|n| n == package) {
                let candidate = d.join(inner);
                if candidate.is_file() {
                    return Ok(candidate);
                }
            }
            let candidate = d.join(package).join(inner);
            if candidate.is_file() {
                return Ok(candidate);
            }
            cursor = d.parent();
        }
        looked.push(format!(
            "a folder {package} at or above {} (and {package}/ in each)",
            dir.display()
        ));
    }
    let env = if search.ros_package_path.is_empty() {
        " (ROS_PACKAGE_PATH is unset or empty)"
    } else {
        ""
    };
    Err(format!(
        "mesh \"{filename}\" not found; looked for {}{env}; name the folder of package \
         \"{package}\" (or the folder holding it) with --package-dir DIR or robot.package_dirs",
        if looked.is_empty() {
            "nothing: no package folder is named and the model has no folder".to_string()
        } else {
            looked.join(", ")
        }
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn touch(path: &Path) {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, b"solid x\nendsolid x\n").unwrap();
    }

    #[test]
    fn package_folders_are_searched_in_order() {
        let root = tempfile_dir();
        let named = root.join("named/my_pkg/meshes/a.dae");
        let ros = root.join("ros/my_pkg/meshes/a.dae");
        let beside = root.join("robot/my_pkg/meshes/a.dae");
        let urdf_dir = root.join("robot/urdf");
        std::fs::create_dir_all(&urdf_dir).unwrap();
        for p in [&named, &ros, &beside] {
            touch(p);
        }
        let name = "package://my_pkg/meshes/a.dae";
        let mut search = PackageSearch {
            dirs: vec![root.join("empty"), root.join("named")],
            ros_package_path: vec![root.join("ros")],
        };
        // 1: a named folder that holds the package.
        assert_eq!(
            resolve_mesh_path(name, Some(&urdf_dir), &search),
            Ok(named.clone())
        );
        // A named folder that is the package itself.
        search.dirs = vec![root.join("ros/my_pkg")];
        assert_eq!(
            resolve_mesh_path(name, Some(&urdf_dir), &search),
            Ok(ros.clone())
        );
        // 2: ROS_PACKAGE_PATH before the upward search.
        search.dirs.clear();
        assert_eq!(
            resolve_mesh_path(name, Some(&urdf_dir), &search),
            Ok(ros.clone())
        );
        // 3: the upward search from the URDF's folder.
        search.ros_package_path.clear();
        let found = resolve_mesh_path(name, Some(&urdf_dir), &search).unwrap();
        assert_eq!(found, beside.canonicalize().unwrap());
        // A folder above the URDF's that is the package itself (a URDF in PKG/urdf/).
        let inside = root.join("my_pkg/urdf");
        touch(&root.join("my_pkg/meshes/a.dae"));
        std::fs::create_dir_all(&inside).unwrap();
        let found = resolve_mesh_path(name, Some(&inside), &search).unwrap();
        assert_eq!(
            found,
            root.join("my_pkg/meshes/a.dae").canonicalize().unwrap()
        );
        // Relative names are relative to the URDF's folder.
        let rel = resolve_mesh_path("../my_pkg/meshes/a.dae", Some(&urdf_dir), &search);
        assert_eq!(rel, Ok(urdf_dir.join("../my_pkg/meshes/a.dae")));
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn not_found_lists_where_it_looked() {
        let root = tempfile_dir();
        let urdf_dir = root.join("robot");
        std::fs::create_dir_all(&urdf_dir).unwrap();
        let search = PackageSearch {
            dirs: vec![root.join("a")],
            ros_package_path: vec![root.join("b/other_pkg")],
        };
        let e = resolve_mesh_path("package://pkg/m/x.dae", Some(&urdf_dir), &search).unwrap_err();
        let a = root.join("a/pkg/m/x.dae").display().to_string();
        let b = root.join("b/other_pkg/pkg/m/x.dae").display().to_string();
        assert!(e.contains(&a) && e.contains(&b), "{e}");
        assert!(e.contains("a folder pkg at or above"), "{e}");
        assert!(e.contains("--package-dir DIR or robot.package_dirs"), "{e}");
        assert!(e.find(&a) < e.find(&b), "in the order searched: {e}");
        assert!(!e.contains('\n'));
        let none = PackageSearch::default();
        let e = resolve_mesh_path("package://pkg/m/x.dae", Some(&urdf_dir), &none).unwrap_err();
        assert!(e.contains("ROS_PACKAGE_PATH is unset or empty"), "{e}");
        let e = resolve_mesh_path("meshes/x.stl", Some(&urdf_dir), &none).unwrap_err();
        assert!(
            e.contains(&urdf_dir.join("meshes/x.stl").display().to_string()),
            "{e}"
        );
        std::fs::remove_dir_all(&root).unwrap();
    }

    /// A fresh folder under the system's temporary one (no dev-dependency for it).
    fn tempfile_dir() -> PathBuf {
        use std::sync::atomic::{AtomicUsize, Ordering};
        static N: AtomicUsize = AtomicUsize::new(0);
        let dir = std::env::temp_dir().join(format!(
            "safetrack-mesh-path-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }
}
