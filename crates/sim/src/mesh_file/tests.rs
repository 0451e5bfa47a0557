use super::samples::*;
use super::*;

const SIZE: [f64; 3] = [0.2, 0.1, 0.05];

/// Smallest and largest corner of the positions the triangles use (m).
fn bounds(m: &TriMesh) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for t in &m.triangles {
        for &v in t {
            for k in 0..3 {
                lo[k] = lo[k].min(m.positions[v as usize][k]);
                hi[k] = hi[k].max(m.positions[v as usize][k]);
            }
        }
    }
    (lo, hi)
}

/// The enclosed volume (m³), positive when the triangles face outwards.
fn signed_volume(m: &TriMesh) -> f64 {
    m.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| m.positions[v as usize]);
            (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                + a[2] * (b[0] * c[1] - b[1] * c[0]))
                / 6.0
        })
        .sum()
}

fn check_box(what: &str, m: &TriMesh, size: [f64; 3]) {
    assert_eq!(m.triangles.len(), 12, "{what}: triangles");
    assert_eq!(m.positions.len(), 8, "{what}: corners welded");
    let (lo, hi) = bounds(m);
    for k in 0..3 {
        assert!(
            (hi[k] - lo[k] - size[k].abs()).abs() < 1e-7,
            "{what}: extent {k}"
        );
        assert!((hi[k] + lo[k]).abs() < 1e-7, "{what}: centred {k}");
    }
    let v = size[0] * size[1] * size[2];
    assert!(
        (signed_volume(m) - v.abs()).abs() < 1e-9,
        "{what}: volume {} (faces outwards: {})",
        signed_volume(m),
        v.abs()
    );
}

#[test]
fn every_format_reads_the_same_box() {
    let p = |name: &str| Path::new(name).to_path_buf();
    let stl = parse_mesh(box_stl_ascii(SIZE).as_bytes(), &p("b.stl"), [1.0; 3]).unwrap();
    check_box("ascii stl", &stl, SIZE);
    let bin = parse_mesh(&box_stl_binary(SIZE), &p("b.STL"), [1.0; 3]).unwrap();
    check_box("binary stl", &bin, SIZE);
    let obj = parse_mesh(box_obj(SIZE).as_bytes(), &p("b.obj"), [1.0; 3]).unwrap();
    check_box("obj quads", &obj, SIZE);
    let dae = parse_mesh(box_collada(SIZE, 1.0).as_bytes(), &p("b.dae"), [1.0; 3]).unwrap();
    check_box("collada", &dae, SIZE);
    // Written in millimetres with <unit meter="0.001">: read in metres.
    let mm = parse_mesh(box_collada(SIZE, 0.001).as_bytes(), &p("b.DAE"), [1.0; 3]).unwrap();
    check_box("collada in mm", &mm, SIZE);
    // The format from the content when the extension does not tell.
    let sniffed = parse_mesh(box_collada(SIZE, 1.0).as_bytes(), &p("mesh"), [1.0; 3]).unwrap();
    check_box("collada without extension", &sniffed, SIZE);
}

#[test]
fn scale_applies_per_axis_and_a_mirror_still_faces_outwards() {
    let m = parse_mesh(
        box_obj(SIZE).as_bytes(),
        Path::new("b.obj"),
        [2.0, -1.0, 3.0],
    )
    .unwrap();
    check_box("mirrored", &m, [0.4, -0.1, 0.15]);
}

#[test]
fn bad_files_are_one_line_errors() {
    let err = |bytes: &[u8], name: &str| parse_mesh(bytes, Path::new(name), [1.0; 3]).unwrap_err();
    // A binary STL cut short (not a whole number of 50-byte triangles).
    let cut = box_stl_binary(SIZE);
    let e = err(&cut[..cut.len() - 7], "b.stl");
    assert!(
        e.starts_with("is a binary STL declaring 12 triangles"),
        "{e}"
    );
    let e = err(b"<COLLADA", "b.dae");
    assert!(e.starts_with("is not a readable COLLADA file"), "{e}");
    // A triangle index past the positions: mesh-loader indexes with it (and panics); the
    // panic is caught and becomes the message.
    let bad = box_collada(SIZE, 1.0).replace("<p>0 2 1 ", "<p>0 2 99 ");
    let e = err(bad.as_bytes(), "b.dae");
    assert!(e.starts_with("is not a readable COLLADA file"), "{e}");
    let e = err(b"\x00\x01binary", "b.ply");
    assert!(e.contains("STL, OBJ and COLLADA"), "{e}");
    let e = err(b"# nothing\nv 0 0 0\n", "b.obj");
    assert!(e.starts_with("holds no triangles"), "{e}");
    assert!(!e.contains('\n'));
    let e = parse_mesh(box_obj(SIZE).as_bytes(), Path::new("b.obj"), [1e308; 3]).unwrap_err();
    assert!(e.contains("over the 1000 m a mesh may reach"), "{e}");
}

/// Issue 22: a binary STL whose count disagrees with its size was read without a word.
#[test]
fn a_binary_stl_whose_count_disagrees_with_its_size_is_refused() {
    let err = |bytes: &[u8], name: &str| parse_mesh(bytes, Path::new(name), [1.0; 3]).unwrap_err();
    let good = box_stl_binary(SIZE);
    assert!(parse_mesh(&good, Path::new("b.stl"), [1.0; 3]).is_ok());
    let with_count = |n: u32| {
        let mut b = good.clone();
        b[80..84].copy_from_slice(&n.to_le_bytes());
        b
    };
    let e = err(&with_count(5), "b.stl");
    assert!(
        e.starts_with("is a binary STL declaring 5 triangles, but its 684 bytes hold 12 "),
        "{e}"
    );
    let e = err(&with_count(13), "b.stl");
    assert!(
        e.contains("declaring 13 triangles") && e.contains("hold 12"),
        "{e}"
    );
    let mut cut = good.clone();
    cut.truncate(good.len() - 20);
    let e = err(&cut, "b.stl");
    assert!(e.contains("hold 11 and 30 bytes"), "{e}");
    assert!(!e.contains('\n'));
    // A line break after the triangles, as some exporters write, is allowed.
    let mut nl = good.clone();
    nl.push(b'\n');
    assert!(parse_mesh(&nl, Path::new("b.stl"), [1.0; 3]).is_ok());
    // An ASCII STL is not measured.
    assert!(parse_mesh(box_stl_ascii(SIZE).as_bytes(), Path::new("a.stl"), [1.0; 3]).is_ok());
}

#[test]
fn only_regular_files_of_bounded_size_are_read() {
    let dir = tempfile::tempdir().unwrap();
    let e = read_mesh(dir.path(), [1.0; 3]).unwrap_err();
    assert!(e.contains("not a regular file"), "{e}");
    #[cfg(unix)]
    {
        let e = read_mesh(Path::new("/dev/zero"), [1.0; 3]).unwrap_err();
        assert!(e.contains("not a regular file"), "{e}");
        let fifo = dir.path().join("pipe.stl");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            // Refused by its type before it is opened: this returns, it does not block.
            let e = read_mesh(&fifo, [1.0; 3]).unwrap_err();
            assert!(e.contains("not a regular file"), "{e}");
        }
    }
    // A sparse file one byte over the bound: refused by its size, nothing read.
    let big = dir.path().join("big.stl");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(MAX_MESH_BYTES + 1)
        .unwrap();
    let e = read_mesh(&big, [1.0; 3]).unwrap_err();
    assert!(e.contains("over the 64 MiB"), "{e}");
    let e = read_mesh(&dir.path().join("missing.dae"), [1.0; 3]).unwrap_err();
    assert!(e.starts_with("cannot be read"), "{e}");
}

/// A binary STL of `triangles` triangles: the 12 of a box of `size`, then `triangles - 12`
/// small ones inside it (deterministic corners), written to `path` as it goes.
fn write_box_with_inside(path: &Path, size: [f64; 3], triangles: u32) {
    use std::io::Write;
    let boxed = box_stl_binary(size);
    let mut w = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    w.write_all(&boxed[..80]).unwrap();
    w.write_all(&triangles.to_le_bytes()).unwrap();
    w.write_all(&boxed[84..]).unwrap();
    let mut x = 1u64;
    let mut inside = |k: usize| {
        // xorshift64: any spread of corners does.
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        ((x >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.9 * size[k]
    };
    for _ in 12..triangles {
        w.write_all(&[0u8; 12]).unwrap();
        for _ in 0..3 {
            for k in 0..3 {
                w.write_all(&(inside(k) as f32).to_le_bytes()).unwrap();
            }
        }
        w.write_all(&[0u8; 2]).unwrap();
    }
    w.flush().unwrap();
}

/// Issue 22: an STL over the 64 MiB read whole was refused (and one of 1e7 triangles ran
/// for 15 min before). A binary STL is now streamed to its hull, up to 1 GiB: a box with
/// 1.35 million triangles inside it reads as the box alone.
#[test]
fn a_binary_stl_over_64_mib_is_streamed_to_its_hull() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("big.stl");
    let triangles = (MAX_MESH_BYTES / 50 + 1000) as u32;
    write_box_with_inside(&path, SIZE, triangles);
    assert!(std::fs::metadata(&path).unwrap().len() > MAX_MESH_BYTES);
    let hull = read_mesh(&path, [1.0; 3]).unwrap();
    check_box("streamed box", &hull, SIZE);
    // Scaled and mirrored: still the box, facing outwards.
    let hull = read_mesh(&path, [-2.0, 1.0, 1.0]).unwrap();
    check_box(
        "streamed box, mirrored",
        &hull,
        [2.0 * SIZE[0], SIZE[1], SIZE[2]],
    );
    // Every vertex is checked as in a file read whole.
    let e = read_mesh(&path, [1e306; 3]).unwrap_err();
    assert!(e.contains("over the 1000 m a mesh may reach"), "{e}");
    // A count that disagrees with the size: the file is not taken for a binary STL.
    {
        use std::io::{Seek, Write};
        let mut f = std::fs::OpenOptions::new().write(true).open(&path).unwrap();
        f.seek(std::io::SeekFrom::Start(80)).unwrap();
        f.write_all(&(triangles - 1).to_le_bytes()).unwrap();
    }
    let e = read_mesh(&path, [1.0; 3]).unwrap_err();
    assert!(
        e.contains("over the 64 MiB a mesh file may be")
            && e.contains("does not match its triangle count")
            && e.contains("decimate it"),
        "{e}"
    );
    assert!(!e.contains('\n'));
}

/// Above 1 GiB a binary STL is refused by its size, unread, with the fix.
#[test]
fn a_binary_stl_over_the_streaming_limit_is_refused_with_the_fix() {
    use std::io::Write;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("huge.stl");
    let triangles = (MAX_STREAMED_STL_BYTES / 50 * 3 / 2) as u32;
    let mut f = std::fs::File::create(&path).unwrap();
    f.write_all(&[b' '; 80]).unwrap();
    f.write_all(&triangles.to_le_bytes()).unwrap();
    // Sparse: nothing is written past the header.
    f.set_len(84 + 50 * u64::from(triangles)).unwrap();
    let e = read_mesh(&path, [1.0; 3]).unwrap_err();
    assert!(
        e.starts_with("is a binary STL of 1.5 GiB, over the 1 GiB one may be: decimate it")
            && e.contains("MeshLab")
            && e.contains("primitive shape"),
        "{e}"
    );
    // An OBJ of the same size: over the 64 MiB, and the fix.
    let obj = dir.path().join("huge.obj");
    std::fs::rename(&path, &obj).unwrap();
    let e = read_mesh(&obj, [1.0; 3]).unwrap_err();
    assert!(
        e.starts_with("is 1.5 GiB, over the 64 MiB a mesh file may be (a binary STL may be up to 1 GiB): decimate"),
        "{e}"
    );
}

/// Found by the stl fuzz target: four corners in one plane made parry's hull a flat one
/// (three vertices, two-sided), read as a hull. A streamed STL that spans no volume is
/// refused, as the whole read's collision shape is.
#[test]
fn a_flat_streamed_stl_is_refused() {
    let mut b = box_stl_binary(SIZE);
    // Every corner on z = 0.
    for t in 0..12 {
        for c in 0..3 {
            let at = 84 + 50 * t + 12 + 12 * c + 8;
            b[at..at + 4].copy_from_slice(&0f32.to_le_bytes());
        }
    }
    let e = parse_binary_stl_hull(&b, [1.0; 3]).unwrap_err();
    assert!(e.contains("span no volume (flat)"), "{e}");
    // The box itself is its hull.
    let hull = parse_binary_stl_hull(&box_stl_binary(SIZE), [1.0; 3]).unwrap();
    check_box("hull of the box", &hull, SIZE);
}
