//! Two `[[obstacles]]` in the window (Xvfb in CI): a scenario written to the test's
//! temporary folder with a table and a crate half a metre apart, both rigid objects (opaque wood). Both
//! are drawn where they stand: their centres project onto wood-coloured pixels (red well
//! above blue, unlike the grey background, the grid and the red-and-black arm). One window
//! per process (winit), so one test.

mod common;

use gui::Options;

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn window_draws_both_obstacles() {
    common::require_display();
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gui-two-obstacles");
    std::fs::create_dir_all(&dir).unwrap();
    let scenario = dir.join("two.toml");
    // Away from the arm's path (y = -0.6 m, beside the robot), so no contact moves them.
    std::fs::write(
        &scenario,
        r#"
[obstacle]
enabled = false

[[obstacles]]
name = "table"
shape = "box"
size = [0.3, 0.3, 0.1]
position = [0.1, -0.6, -0.3]
region = "object"

[[obstacles]]
name = "crate"
shape = "box"
size = [0.15, 0.15, 0.2]
position = [0.6, -0.6, -0.2]
region = "object"
"#,
    )
    .unwrap();
    let capture = gui::capture(&Options {
        scenario: Some(scenario),
        after: 0.2,
        size: Some([1280.0, 800.0]),
        ..Options::default()
    })
    .expect("the window opens and captures a frame");
    let out = dir.join("frame.png");
    gui::save_png(&out, &capture.image).expect("PNG written");
    eprintln!("frame saved to {}", out.display());

    assert_eq!(capture.obstacle_pixels.len(), 2, "two solid obstacles");
    let [w, h] = capture.image.size;
    for (i, p) in capture.obstacle_pixels.iter().enumerate() {
        let (x, y) = (p[0].round() as usize, p[1].round() as usize);
        assert!(x < w && y < h, "obstacle {i} is in the frame: {p:?}");
        let c = capture.image.pixels[y * w + x].to_srgba_unmultiplied();
        assert!(
            c[0] as i32 > c[2] as i32 + 40,
            "obstacle {i}'s centre is drawn in wood colour: {c:?}"
        );
    }
    // Two places, apart by about the half metre between them (not one drawn twice).
    let [a, b] = [capture.obstacle_pixels[0], capture.obstacle_pixels[1]];
    assert!(
        (a[0] - b[0]).abs() + (a[1] - b[1]).abs() > 40.0,
        "{a:?} vs {b:?}"
    );
}
