//! A camera preset in the window (Xvfb in CI): started at the top view, the frame is drawn
//! looking straight down. The capture's projected points come from the camera the frame
//! was drawn with: they are where a top-view camera (default target and distance) puts
//! the robot's shapes at q0, world +x to the right and +y up on the screen, and far from
//! where the default side camera would put them. The image agrees: looking down, the
//! highest shape's centre is drawn in its own colour. One window per process, one test.

mod common;

use gui::camera::{OrbitCamera, Preset};
use gui::Options;
use nalgebra::Vector3;

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn top_preset_looks_down_on_the_robot() {
    common::require_display();
    let sets = vec!["obstacle.enabled=false".to_string()];
    let capture = gui::capture(&Options {
        sets: sets.clone(),
        after: 0.0,
        size: Some([1280.0, 800.0]),
        camera: Some(Preset::Top),
        ..Options::default()
    })
    .expect("the window opens and captures a frame");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gui-camera-top.png");
    gui::save_png(&out, &capture.image).expect("PNG written");
    eprintln!("frame saved to {}", out.display());

    // The same scenario's robot at q0 (t = 0: the plant has not moved).
    let scenario = sim::Scenario::load(None, &sets).unwrap();
    let simulation = sim::Simulation::new(&scenario).unwrap();
    let model = simulation.model();
    let mut data = dynamics::Data::new(model);
    dynamics::forward_kinematics(model, &mut data, &scenario.trajectory.q0);
    let robot = gui::scene::RobotScene::from_model(model);
    let centres: Vec<Vector3<f32>> = robot
        .visuals
        .iter()
        .map(|v| {
            (gui::scene::pose_matrix(&data.frame_pose[v.frame]) * v.origin)
                .fixed_view::<3, 1>(0, 3)
                .into_owned()
        })
        .collect();

    let [x0, y0, x1, y1] = capture.view_rect;
    let size = [x1 - x0, y1 - y0];
    let mut top = OrbitCamera::default();
    top.apply(Preset::Top);
    let side = OrbitCamera::default();
    let to_px = |p: [f32; 2]| [x0 + p[0], y0 + p[1]];
    let expected: Vec<[f32; 2]> = centres
        .iter()
        .filter_map(|c| top.project(*c, size).map(to_px))
        .collect();
    assert_eq!(
        expected.len(),
        capture.robot_pixels.len(),
        "every shape is in view"
    );
    let mut moved = 0.0f32;
    for ((got, want), c) in capture.robot_pixels.iter().zip(&expected).zip(&centres) {
        assert!(
            (got[0] - want[0]).abs() < 1.0 && (got[1] - want[1]).abs() < 1.0,
            "drawn with the top camera: {got:?} vs {want:?}"
        );
        let s = to_px(side.project(*c, size).unwrap());
        moved = moved.max((got[0] - s[0]).abs() + (got[1] - s[1]).abs());
    }
    assert!(
        moved > 50.0,
        "the preset moved the shapes on screen ({moved} px)"
    );
    // Top view: +x right, +y up on the screen, for shapes far apart in x or in y.
    for (a, b) in centres
        .iter()
        .zip(&expected)
        .flat_map(|p| centres.iter().zip(&expected).map(move |q| (p, q)))
    {
        let ((ca, pa), (cb, pb)) = (a, b);
        // At one height: perspective pushes higher points away from the centre.
        if (ca.z - cb.z).abs() > 0.05 {
            continue;
        }
        if ca.x - cb.x > 0.1 {
            assert!(pa[0] > pb[0], "world x to the right");
        }
        if ca.y - cb.y > 0.1 {
            assert!(pa[1] < pb[1], "world y up");
        }
    }
    // The highest shape is seen from above, so its centre pixel is its own colour.
    let (i, _) = centres
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.z.total_cmp(&b.1.z))
        .unwrap();
    let [w, _] = capture.image.size;
    let p = capture.robot_pixels[i];
    let c = capture.image.pixels[p[1] as usize * w + p[0] as usize].to_srgba_unmultiplied();
    let want = capture.robot_colors[i];
    let redness = |r: f32, b: f32| r - b;
    assert!(
        (redness(c[0] as f32 / 255.0, c[2] as f32 / 255.0) - redness(want[0], want[2])).abs()
            < 0.35,
        "the top shape's centre {c:?} is drawn in its colour {want:?}"
    );
}
