//! Force labels at a face contact (issue 23, defect 3): the forearm scenario with its
//! scaling off presses the link on the box with several contact points; their labels
//! ("N newtons") overlapped ("7 N" over "2 N") and sat on the arrows and the points. Now no
//! two labels overlap and none covers a drawn contact point. One window per process.

mod common;

use gui::Options;

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn force_labels_do_not_overlap_or_hide_the_contact_points() {
    common::require_display();
    let scenario =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/box_on_table.toml");
    let capture = gui::capture(&Options {
        scenario: Some(scenario),
        after: 2.224,
        size: Some([1280.0, 800.0]),
        ..Options::default()
    })
    .expect("the window opens and captures a frame");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gui-force-labels.png");
    gui::save_png(&out, &capture.image).expect("PNG written");
    eprintln!("frame saved to {}", out.display());
    let rects = &capture.force_label_rects;
    eprintln!(
        "{} labels {rects:?}, contact points {:?}",
        rects.len(),
        capture.contact_pixels
    );
    assert!(rects.len() >= 2, "a face contact with several labels");
    for (i, a) in rects.iter().enumerate() {
        for b in &rects[i + 1..] {
            let apart = a[2] <= b[0] || b[2] <= a[0] || a[3] <= b[1] || b[3] <= a[1];
            assert!(apart, "labels overlap: {a:?} and {b:?}");
        }
        for p in &capture.contact_pixels {
            let inside =
                p[0] > a[0] - 3.0 && p[0] < a[2] + 3.0 && p[1] > a[1] - 3.0 && p[1] < a[3] + 3.0;
            assert!(!inside, "label {a:?} covers the contact point {p:?}");
        }
    }
}
