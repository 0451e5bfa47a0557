//! Renders the application in a real window (Xvfb in CI: `xvfb-run -a cargo
//! test -p safetrack-gui -- --include-ignored`) and checks the frame: the robot and the plane are drawn where the camera
//! looks, and the scopes hold the run's ticks. One window per process (winit), so one test.

mod common;

use gui::Options;

/// Channel-wise distance of two colours (0..255 per channel).
fn far_from(pixel: [u8; 4], colour: [u8; 3], by: i32) -> bool {
    (0..3).any(|k| (pixel[k] as i32 - colour[k] as i32).abs() > by)
}

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn window_draws_robot_plane_and_scopes() {
    common::require_display();
    let after = 1.8;
    let capture = gui::capture(&Options {
        after,
        size: Some([1280.0, 800.0]),
        ..Options::default()
    })
    .expect("the window opens and captures a frame");

    // Keep the frame for a human to look at.
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gui-window-test.png");
    gui::save_png(&out, &capture.image).expect("PNG written");
    eprintln!("frame saved to {}", out.display());

    assert!(
        (capture.sim_time - after).abs() < 0.01,
        "ran to t = {}",
        capture.sim_time
    );
    assert!(
        capture.scope_ticks >= 1700,
        "the scopes hold the run's ticks (got {})",
        capture.scope_ticks
    );

    let [w, h] = capture.image.size;
    let pixel = |p: [f32; 2]| -> Option<[u8; 4]> {
        let (x, y) = (p[0].round() as i64, p[1].round() as i64);
        let [vx0, vy0, vx1, vy1] = capture.view_rect;
        if x < vx0 as i64 || y < vy0 as i64 || x >= vx1 as i64 || y >= vy1 as i64 {
            return None;
        }
        if x < 0 || y < 0 || x as usize >= w || y as usize >= h {
            return None;
        }
        Some(capture.image.pixels[y as usize * w + x as usize].to_srgba_unmultiplied())
    };
    let bg = gui::scene::BACKGROUND.map(|c| (c * 255.0).round() as u8);
    let bg = [bg[0], bg[1], bg[2]];

    // The plane: a translucent blue over whatever is behind it.
    let blue: Vec<[u8; 4]> = capture
        .plane_pixels
        .iter()
        .filter_map(|&p| pixel(p))
        .collect();
    let blueish = blue
        .iter()
        .filter(|p| p[2] as i32 > p[0] as i32 + 25 && p[2] as i32 > p[1] as i32 + 10)
        .count();
    assert!(
        blue.len() >= 4 && blueish >= 3,
        "the plane is drawn where it projects: {blue:?} at {:?}",
        capture.plane_pixels
    );

    // The robot: at the centres of its red shapes the pixel is the robot's, not the
    // background's (some may be hidden behind other links or the plane).
    let mut red_probes = 0;
    let mut red_hits = 0;
    let mut drawn = 0;
    let mut seen = 0;
    for (p, colour) in capture.robot_pixels.iter().zip(&capture.robot_colors) {
        let Some(px) = pixel(*p) else { continue };
        seen += 1;
        if far_from(px, bg, 12) {
            drawn += 1;
        }
        if colour[0] > 0.5 && colour[1] < 0.3 {
            red_probes += 1;
            if px[0] as i32 > px[1] as i32 + 40 {
                red_hits += 1;
            }
        }
    }
    assert!(
        seen >= 8,
        "the robot is in view ({seen} shape centres inside the view)"
    );
    assert!(
        drawn * 10 >= seen * 7,
        "the robot is drawn: {drawn} of {seen} shape centres differ from the background"
    );
    assert!(
        red_probes >= 3 && red_hits * 2 >= red_probes,
        "the arm's red links show red: {red_hits} of {red_probes}"
    );
}
