//! Mesh bytes as an STL: read whole (`parse_mesh`, mesh-loader, the count check, the
//! welding) and streamed to its hull (`parse_binary_stl_hull`, what a binary STL over
//! 64 MiB reads as), each scaled by a scale taken from the first byte. Any refusal must
//! be one line; nothing may panic; a hull read must be finite and come from the file's
//! corners (within the bounds of what the whole read found).
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use sim::mesh_file::{parse_binary_stl_hull, parse_mesh};

fn one_line(e: &str) {
    assert!(!e.contains('\n'), "two lines: {e:?}");
}

fuzz_target!(|data: &[u8]| {
    let (scale, bytes) = match data.split_first() {
        Some((s, rest)) => {
            let scales = [[1.0; 3], [-1.0, 1.0, 1.0], [1e-3; 3], [2.0, 0.5, 1.0], [1e300; 3]];
            (scales[*s as usize % scales.len()], rest)
        }
        None => ([1.0; 3], data),
    };
    let whole = parse_mesh(bytes, Path::new("fuzz.stl"), scale);
    if let Err(e) = &whole {
        one_line(e);
    }
    match parse_binary_stl_hull(bytes, scale) {
        Err(e) => one_line(&e),
        Ok(hull) => {
            assert!(hull.positions.len() >= 4 && !hull.triangles.is_empty());
            assert!(hull.positions.iter().flatten().all(|x| x.is_finite()));
            for t in &hull.triangles {
                assert!(t.iter().all(|&v| (v as usize) < hull.positions.len()));
            }
            // Every hull corner is a corner of the file: inside the bounds of the whole
            // read's corners when that read succeeded.
            if let Ok(m) = &whole {
                for k in 0..3 {
                    let lo = m.positions.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
                    let hi = m.positions.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max);
                    for p in &hull.positions {
                        assert!(p[k] >= lo && p[k] <= hi, "hull corner {p:?} outside [{lo}, {hi}]");
                    }
                }
            }
        }
    }
});
