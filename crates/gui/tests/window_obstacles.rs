//! Whole-arm contact in the window (Xvfb in CI): the forearm scenario with scaling off, so
//! that at t = 1.2 s the elbow presses into the person's forearm. The obstacle is drawn
//! with its shape where it stands, the links' collision shapes replace the visuals on the
//! toggle, the contact points are where the view draws its arrows, and the panel's live
//! verdict and contact link are the loop's. One window per process (winit), so one test.

mod common;

use gui::Options;

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn window_draws_obstacles_collision_shapes_and_contacts() {
    common::require_display();
    let scenario =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/forearm.toml");
    let capture = gui::capture(&Options {
        scenario: Some(scenario),
        sets: vec!["scaling.enabled=false".into()],
        after: 1.2,
        size: Some([1280.0, 800.0]),
        collision_shapes: true,
        ..Options::default()
    })
    .expect("the window opens and captures a frame");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gui-obstacles-test.png");
    gui::save_png(&out, &capture.image).expect("PNG written");
    eprintln!("frame saved to {}", out.display());

    let [w, h] = capture.image.size;
    let pixel = |p: [f32; 2]| -> Option<[u8; 4]> {
        let (x, y) = (p[0].round() as i64, p[1].round() as i64);
        let [vx0, vy0, vx1, vy1] = capture.view_rect;
        let inside = x >= vx0 as i64 && y >= vy0 as i64 && x < vx1 as i64 && y < vy1 as i64;
        (inside && x >= 0 && y >= 0 && (x as usize) < w && (y as usize) < h)
            .then(|| capture.image.pixels[y as usize * w + x as usize].to_srgba_unmultiplied())
    };

    // The forearm: translucent skin (red well above blue) at its centre.
    assert_eq!(capture.obstacle_pixels.len(), 1, "one solid obstacle");
    let skin = pixel(capture.obstacle_pixels[0]).expect("the forearm is in view");
    assert!(
        skin[0] as i32 > skin[2] as i32 + 20,
        "the forearm's centre is drawn in skin colour: {skin:?}"
    );

    // Collision shapes instead of visuals: their centres are orange (the built-in Sawyer's
    // visuals are red and black), most of them visible.
    let mut seen = 0;
    let mut orange = 0;
    for (p, colour) in capture.robot_pixels.iter().zip(&capture.robot_colors) {
        assert_eq!(*colour, gui::obstacles::COLLISION_COLOR);
        let Some(px) = pixel(*p) else { continue };
        seen += 1;
        let (r, g, b) = (px[0] as i32, px[1] as i32, px[2] as i32);
        if r > b + 50 && g > b + 15 {
            orange += 1;
        }
    }
    assert!(seen >= 6, "the collision shapes are in view ({seen})");
    assert!(
        orange * 2 >= seen,
        "the collision shapes are drawn orange: {orange} of {seen} centres"
    );

    // In contact: at least one point, in view, and the panel names the link; with scaling
    // off the forearm is pressed past its limits.
    assert!(
        !capture.contact_pixels.is_empty(),
        "the elbow touches the forearm at t = 1.2 s"
    );
    assert!(capture.contact_pixels.iter().any(|&p| pixel(p).is_some()));
    let link = capture.contact_link.as_deref().expect("a link in contact");
    assert!(link.starts_with("right_l"), "contact link {link}");
    assert_eq!(
        capture.contact_link_estimate.as_deref(),
        Some(link),
        "the estimator isolates the link in contact"
    );
    assert!(
        matches!(capture.iso_verdict, "pass" | "fail"),
        "a verdict is shown: {}",
        capture.iso_verdict
    );
}
