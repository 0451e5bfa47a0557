//! `--record` in-process (Xvfb in CI): the seed run to 0.3 s at 10 frames per simulated
//! second gives the frames of t = 0, 0.1, 0.2, 0.3 s, each a PNG of the 3D view's size
//! (even width and height), written into a new folder because the asked one already holds
//! a file, which is left as it was. One window per process (winit), so one test.

mod common;

use gui::Options;

#[test]
#[ignore = "opens a window, needs a display: the full tier (scripts/test.sh) runs it under Xvfb"]
fn record_writes_one_png_per_frame_into_a_new_folder() {
    common::require_display();
    let root = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gui-record-test");
    let _ = std::fs::remove_dir_all(&root);
    let base = root.join("video");
    std::fs::create_dir_all(&base).unwrap();
    let keep = gui::record_video::frame_path(&base, 0);
    std::fs::write(&keep, b"not a frame").unwrap();

    let opts = Options {
        after: 0.3,
        fps: Some(10.0),
        size: Some([1024.0, 640.0]),
        record: Some(base.clone()),
        ..Options::default()
    };
    let outcome = gui::record(&opts, &base).expect("the window opens and records");
    assert_eq!(outcome.error, None);
    assert_eq!(
        outcome.dir,
        root.join("video-2"),
        "a new folder beside the existing one"
    );
    assert_eq!(outcome.frames, 4, "t = 0, 0.1, 0.2, 0.3 s");
    assert_eq!(
        std::fs::read(&keep).unwrap(),
        b"not a frame",
        "the old file is untouched"
    );
    let mut sizes = Vec::new();
    for k in 0..4 {
        let path = gui::record_video::frame_path(&outcome.dir, k);
        let decoder = png::Decoder::new(std::io::BufReader::new(
            std::fs::File::open(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())),
        ));
        let info = decoder.read_info().unwrap().info().clone();
        assert!(
            info.width.is_multiple_of(2) && info.height.is_multiple_of(2),
            "{path:?}"
        );
        // The 3D view, not the window: narrower than the 1024-point window.
        assert!(info.width > 300 && info.width < 1024, "{}", info.width);
        sizes.push((info.width, info.height));
    }
    assert!(sizes.windows(2).all(|w| w[0] == w[1]), "{sizes:?}");

    // No button row in the frames (issue 23, defect 7): the toolbar's "ghost q_d" toggle
    // is on by default, drawn in egui's selection colour, which nothing else in the view
    // uses; the top 70 rows of a frame hold none of it.
    let selected = eframe::egui::Visuals::dark().selection.bg_fill;
    let path = gui::record_video::frame_path(&outcome.dir, 0);
    let mut reader =
        png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()))
            .read_info()
            .unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let (w, channels) = (info.width as usize, info.color_type.samples());
    let button_pixels = (0..70.min(info.height as usize))
        .flat_map(|y| (0..w).map(move |x| (y * w + x) * channels))
        .filter(|&i| {
            (buf[i] as i32 - selected.r() as i32).abs() <= 6
                && (buf[i + 1] as i32 - selected.g() as i32).abs() <= 6
                && (buf[i + 2] as i32 - selected.b() as i32).abs() <= 6
        })
        .count();
    assert_eq!(button_pixels, 0, "the toolbar is drawn into the frames");
    assert!(!gui::record_video::frame_path(&outcome.dir, 4).exists());
}
