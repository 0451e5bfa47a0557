//! The ghost of the desired pose in the window (Xvfb in CI). A 2 kg payload the controller
//! does not know, with soft gains (ωn = 2 rad/s instead of 10): the arm sags tens of
//! centimetres below the desired pose q_d (and the scaling stops the time stamp), so the
//! ghost's links stand apart from the robot over the background: there the pixels must be the
//! ghost's cyan blended with the dark background, neither the background alone nor the
//! opaque ghost colour. No wall, so that nothing else translucent is in the way. One
//! window per process (winit), so one test.

mod common;

use gui::overlays3d::GHOST_COLOR;
use gui::Options;

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn window_draws_the_translucent_ghost_of_the_desired_pose() {
    common::require_display();
    let capture = gui::capture(&Options {
        sets: vec![
            "obstacle.enabled=false".into(),
            "controller.natural_frequency=2".into(),
            "plant.payload_mass=2".into(),
        ],
        after: 2.0,
        size: Some([1280.0, 800.0]),
        ..Options::default()
    })
    .expect("the window opens and captures a frame");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gui-ghost-test.png");
    gui::save_png(&out, &capture.image).expect("PNG written");
    eprintln!("frame saved to {}", out.display());

    let [w, h] = capture.image.size;
    let pixel = |p: [f32; 2]| -> Option<[i32; 3]> {
        let (x, y) = (p[0].round() as i64, p[1].round() as i64);
        let [vx0, vy0, vx1, vy1] = capture.view_rect;
        let inside = x >= vx0 as i64 && y >= vy0 as i64 && x < vx1 as i64 && y < vy1 as i64;
        (inside && x >= 0 && y >= 0 && (x as usize) < w && (y as usize) < h).then(|| {
            let c = capture.image.pixels[y as usize * w + x as usize].to_srgba_unmultiplied();
            [c[0] as i32, c[1] as i32, c[2] as i32]
        })
    };
    assert!(
        capture.ghost_pixels.len() >= 4,
        "the lagging links have a ghost ({} drawn)",
        capture.ghost_pixels.len()
    );
    let background = gui::scene::BACKGROUND.map(|c| (c * 255.0).round() as i32);
    let opaque = GHOST_COLOR.map(|c| (c * 255.0).round() as i32);
    let mut cyan = 0;
    for p in &capture.ghost_pixels {
        let Some([r, g, b]) = pixel(*p) else { continue };
        // Cyan over the dark grey: green and blue well above red...
        let tinted = g > r + 30 && b > r + 40;
        // ...and translucent: darker than the ghost colour itself in green and blue, and
        // different from the bare background.
        let translucent = g < opaque[1] - 40 && (g - background[1]).abs() > 20;
        if tinted && translucent {
            cyan += 1;
        }
    }
    assert!(
        cyan >= 2,
        "at least two ghost links show translucent cyan at their centres ({cyan} of {})",
        capture.ghost_pixels.len()
    );
}
