//! Times reading a large binary STL into a collision shape (issue 22: a 1e7-triangle,
//! 500 MB file ran past 15 min). Writes the file into a temporary folder, then reads it as
//! a link's collision mesh is read (`Geom::mesh_hull`, then the shape built from it).
//!
//! ```sh
//! cargo build --release -p safetrack-sim --example big_stl
//! /usr/bin/time -v target/release/examples/big_stl 10000000 bumpy   # or: sphere
//! ```
//!
//! `bumpy`: a sphere whose radius ripples (most corners are inside the hull, as on a
//! scanned part); `sphere`: every corner on the hull (the hull is as large as the mesh:
//! the worst case). Peak memory is `/usr/bin/time -v`'s "Maximum resident set size".

use std::io::{BufWriter, Write};
use std::time::Instant;

use sim::collision::{Geom, ShapeDesc};

fn main() {
    let mut args = std::env::args().skip(1);
    let triangles: u64 = args
        .next()
        .map(|a| a.parse().expect("TRIANGLES: a count"))
        .unwrap_or(10_000_000);
    let shape = args.next().unwrap_or_else(|| "bumpy".into());
    let dir = tempfile_dir();
    let path = dir.join("big.stl");
    let t = Instant::now();
    write_sphere(&path, triangles, shape == "bumpy").expect("write the STL");
    let len = std::fs::metadata(&path).expect("written").len();
    println!(
        "wrote {} triangles ({shape}), {:.1} MB, in {:.2} s",
        triangles,
        len as f64 / 1e6,
        t.elapsed().as_secs_f64()
    );
    let t = Instant::now();
    let desc = Geom::mesh_hull(&path, [1.0; 3]);
    let read_s = t.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&dir);
    let desc = match desc {
        Ok(d) => d,
        Err(e) => {
            println!("refused after {read_s:.2} s: {e}");
            return;
        }
    };
    let n = match &desc {
        ShapeDesc::Hull(p) => p.len(),
        _ => 0,
    };
    println!("read to its hull ({n} vertices) in {read_s:.2} s");
    let t = Instant::now();
    let geom = Geom::new(desc).map(|_| ());
    println!(
        "collision shape built in {:.2} s: {geom:?}",
        t.elapsed().as_secs_f64()
    );
}

fn tempfile_dir() -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("safetrack-big-stl-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    dir
}

/// A UV sphere of radius 0.1 m with about `triangles` triangles, rippled when `bumpy`.
fn write_sphere(path: &std::path::Path, triangles: u64, bumpy: bool) -> std::io::Result<()> {
    let nu = ((triangles as f64 / 2.0).sqrt().ceil() as u64).max(3);
    let nv = (triangles / (2 * nu)).max(2);
    let count = 2 * nu * nv;
    let mut w = BufWriter::with_capacity(1 << 20, std::fs::File::create(path)?);
    w.write_all(&[b' '; 80])?;
    w.write_all(&(count as u32).to_le_bytes())?;
    let point = |i: u64, j: u64| -> [f32; 3] {
        let u = std::f64::consts::TAU * i as f64 / nu as f64;
        let v = std::f64::consts::PI * j as f64 / nv as f64;
        let r = if bumpy {
            0.1 * (1.0 + 0.02 * (13.0 * u).sin() * (11.0 * v).sin())
        } else {
            0.1
        };
        [
            (r * v.sin() * u.cos()) as f32,
            (r * v.sin() * u.sin()) as f32,
            (r * v.cos()) as f32,
        ]
    };
    for i in 0..nu {
        for j in 0..nv {
            let (a, b, c, d) = (
                point(i, j),
                point(i + 1, j),
                point(i + 1, j + 1),
                point(i, j + 1),
            );
            for tri in [[a, b, c], [a, c, d]] {
                w.write_all(&[0u8; 12])?;
                for p in tri {
                    for x in p {
                        w.write_all(&x.to_le_bytes())?;
                    }
                }
                w.write_all(&[0u8; 2])?;
            }
        }
    }
    w.flush()
}
