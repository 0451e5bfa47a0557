//! The last step of `--record`: the PNG sequence becomes `out.mp4` through ffmpeg when it
//! is on PATH (scripts/test.sh installs Debian's), and the frames stay the result when it
//! is not. No window: the frames are drawn here.

use eframe::egui::{Color32, ColorImage};

/// Frame `k` of `n`: a white square moving right over a dark background, 64 x 48 pixels.
fn frame(k: usize) -> ColorImage {
    let (w, h) = (64, 48);
    let mut image = ColorImage::filled([w, h], Color32::from_rgb(30, 34, 40));
    for y in 16..32 {
        for x in (8 * k)..(8 * k + 16) {
            image.pixels[y * w + x] = Color32::WHITE;
        }
    }
    image
}

fn on_path(program: &str) -> bool {
    std::process::Command::new(program)
        .arg("-version")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

#[test]
fn frames_become_an_mp4_when_ffmpeg_is_there() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("gui-record-mp4");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let frames = 5;
    for k in 0..frames {
        gui::save_png(&gui::record_video::frame_path(&dir, k), &frame(k)).unwrap();
    }
    let message = gui::record_video::assemble(&dir, frames, 10.0);
    let out = dir.join("out.mp4");
    if !on_path("ffmpeg") {
        assert!(message.contains("no ffmpeg on PATH"), "{message}");
        assert!(!out.exists());
        eprintln!("ffmpeg is not on PATH: checked the PNG-only outcome ({message})");
        return;
    }
    assert!(message.contains("out.mp4"), "{message}");
    assert!(out.metadata().is_ok_and(|m| m.len() > 0), "{message}");
    // ffprobe (installed with ffmpeg) counts the video's frames and reads its size.
    let probe = std::process::Command::new("ffprobe")
        .args([
            "-v",
            "error",
            "-count_frames",
            "-select_streams",
            "v:0",
            "-show_entries",
            "stream=nb_read_frames,width,height,codec_name",
            "-of",
            "default=noprint_wrappers=1",
        ])
        .arg(&out)
        .output()
        .expect("ffprobe runs where ffmpeg does");
    let text = String::from_utf8_lossy(&probe.stdout);
    assert!(probe.status.success(), "{text}");
    for expected in ["width=64", "height=48", &format!("nb_read_frames={frames}")] {
        assert!(text.contains(expected), "{expected} not in:\n{text}");
    }
    // A second assembly never overwrites the user's video (ffmpeg -n).
    let before = std::fs::read(&out).unwrap();
    let again = gui::record_video::assemble(&dir, frames, 10.0);
    assert!(again.contains("ffmpeg failed"), "{again}");
    assert_eq!(std::fs::read(&out).unwrap(), before);
}
