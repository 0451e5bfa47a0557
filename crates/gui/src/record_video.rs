//! Video of a run: the 3D view saved as a PNG sequence (`frame_00000.png`, ...) in a new
//! folder, one frame each 1/fps of simulated time, then an MP4 through `ffmpeg` when it is
//! on PATH. Two drivers: [`Recorder`] in the live window (frames taken as the loop runs,
//! from the same screen readback as screenshots), and [`RecordJob`] for
//! `safetrack gui --record DIR --after T`, which pauses the loop at each frame's time so
//! that no frame is skipped however slow the drawing.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use anyhow::Context as _;
use eframe::egui;

use crate::sim_thread::Status;
use crate::state::AppState;

/// Frames per second of simulated time, unless chosen.
pub const DEFAULT_FPS: f64 = 30.0;

/// `base` if it does not exist yet, else `base-2`, `base-3`, ...: a recording never writes
/// into an existing folder.
pub fn fresh_folder(base: &Path) -> anyhow::Result<PathBuf> {
    let name = base
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "video".into());
    for i in 1..10_000 {
        let candidate = if i == 1 {
            base.to_path_buf()
        } else {
            base.with_file_name(format!("{name}-{i}"))
        };
        if !candidate.exists() {
            std::fs::create_dir_all(&candidate)
                .with_context(|| format!("cannot create folder {}", candidate.display()))?;
            return Ok(candidate);
        }
    }
    anyhow::bail!("no free folder name next to {}", base.display())
}

/// The 3D view's pixels of a window capture, cropped to even width and height (yuv420p
/// needs both even).
pub fn crop_view(image: &egui::ColorImage, view_rect_px: [f32; 4]) -> egui::ColorImage {
    let [w, h] = image.size;
    let x0 = (view_rect_px[0].max(0.0) as usize).min(w);
    let y0 = (view_rect_px[1].max(0.0) as usize).min(h);
    let x1 = (view_rect_px[2].max(0.0) as usize).clamp(x0, w);
    let y1 = (view_rect_px[3].max(0.0) as usize).clamp(y0, h);
    let (cw, ch) = ((x1 - x0) & !1, (y1 - y0) & !1);
    let mut pixels = Vec::with_capacity(cw * ch);
    for y in y0..y0 + ch {
        pixels.extend_from_slice(&image.pixels[y * w + x0..y * w + x0 + cw]);
    }
    egui::ColorImage::new([cw, ch], pixels)
}

/// `image` cut to `size` from its top left, or padded there with black.
pub fn fit_to(image: &egui::ColorImage, size: [usize; 2]) -> egui::ColorImage {
    if image.size == size {
        return image.clone();
    }
    let [w, h] = image.size;
    let mut pixels = vec![egui::Color32::BLACK; size[0] * size[1]];
    for y in 0..h.min(size[1]) {
        let n = w.min(size[0]);
        pixels[y * size[0]..y * size[0] + n].copy_from_slice(&image.pixels[y * w..y * w + n]);
    }
    egui::ColorImage::new(size, pixels)
}

pub fn frame_path(dir: &Path, index: usize) -> PathBuf {
    dir.join(format!("frame_{index:05}.png"))
}

/// Assembles `dir/out.mp4` from the PNG sequence when `ffmpeg` runs; says what the result
/// is either way (one line).
pub fn assemble(dir: &Path, frames: usize, fps: f64) -> String {
    if frames == 0 {
        return format!("no frames were recorded in {}", dir.display());
    }
    let out = dir.join("out.mp4");
    let result = std::process::Command::new("ffmpeg")
        .args(["-hide_banner", "-loglevel", "error", "-n", "-framerate"])
        .arg(format!("{fps}"))
        .arg("-i")
        .arg(dir.join("frame_%05d.png"))
        .args(["-pix_fmt", "yuv420p"])
        .arg(&out)
        .stdin(std::process::Stdio::null())
        .output();
    match result {
        Ok(o) if o.status.success() => format!(
            "{frames} frames at {fps} fps: {} (the PNG frames are beside it)",
            out.display()
        ),
        Ok(o) => format!(
            "{frames} PNG frames in {} (ffmpeg failed: {})",
            dir.display(),
            String::from_utf8_lossy(&o.stderr).trim()
        ),
        Err(_) => format!(
            "{frames} PNG frames in {} (no ffmpeg on PATH: the frames are the result)",
            dir.display()
        ),
    }
}

/// One screen readback in flight, and the frames written so far.
struct Frames {
    dir: PathBuf,
    fps: f64,
    written: usize,
    slot: Arc<Mutex<Option<Arc<egui::ColorImage>>>>,
    waiting: bool,
    error: Option<String>,
    /// The first frame's size: every later frame is cut or padded to it (a video has one
    /// size; the view's rectangle can change, e.g. when the user resizes the window).
    size: Option<[usize; 2]>,
}

impl Frames {
    fn new(dir: PathBuf, fps: f64) -> Self {
        Self {
            dir,
            fps,
            written: 0,
            slot: Arc::new(Mutex::new(None)),
            waiting: false,
            error: None,
            size: None,
        }
    }

    fn request(&mut self, ctx: &egui::Context) {
        let slot = self.slot.clone();
        ctx.request_screenshot(move |image| {
            if let Ok(mut s) = slot.lock() {
                *s = Some(image);
            }
        });
        self.waiting = true;
    }

    /// Writes the readback if it arrived; true when it did.
    fn collect(&mut self, view_rect_px: [f32; 4]) -> bool {
        let Some(image) = self.slot.lock().ok().and_then(|mut s| s.take()) else {
            return false;
        };
        self.waiting = false;
        let path = frame_path(&self.dir, self.written);
        let frame = crop_view(&image, view_rect_px);
        let size = *self.size.get_or_insert(frame.size);
        match crate::save_png(&path, &fit_to(&frame, size)) {
            Ok(()) => self.written += 1,
            Err(e) => self.error = Some(format!("{e:#}")),
        }
        true
    }
}

/// Recording in the live window, started and stopped by the view's "rec" button.
pub struct Recorder {
    frames: Frames,
    /// Simulated time of the first frame (s).
    start_t: f64,
}

impl Recorder {
    pub fn start(base: &Path, fps: f64, t: f64) -> anyhow::Result<Self> {
        Ok(Self {
            frames: Frames::new(fresh_folder(base)?, fps),
            start_t: t,
        })
    }

    pub fn dir(&self) -> &Path {
        &self.frames.dir
    }

    pub fn written(&self) -> usize {
        self.frames.written
    }

    pub fn error(&self) -> Option<&str> {
        self.frames.error.as_deref()
    }

    /// Call every frame with the simulated time shown: takes a frame when the next one is
    /// due (a reset to an earlier time restarts the clock of the sequence).
    pub fn frame(&mut self, ctx: &egui::Context, t: f64, view_rect_px: [f32; 4]) {
        if self.frames.error.is_some() {
            return;
        }
        if self.frames.waiting {
            self.frames.collect(view_rect_px);
            ctx.request_repaint();
            return;
        }
        if t < self.start_t {
            self.start_t = t - self.frames.written as f64 / self.frames.fps;
        }
        let due = self.start_t + self.frames.written as f64 / self.frames.fps;
        if t + 1e-9 >= due {
            self.frames.request(ctx);
        }
    }

    /// Stops; the MP4 is assembled on a thread, its one-line outcome put in `message`.
    pub fn stop(self, message: Arc<Mutex<String>>) {
        let Frames {
            dir, fps, written, ..
        } = self.frames;
        if let Ok(mut m) = message.lock() {
            *m = format!("assembling {written} frames in {} ...", dir.display());
        }
        std::thread::spawn(move || {
            let outcome = assemble(&dir, written, fps);
            if let Ok(mut m) = message.lock() {
                *m = outcome;
            }
        });
    }
}

/// `--record DIR --after T`: frame k at t = k / fps for t up to T, the loop paused at each.
pub struct RecordJob {
    frames: Frames,
    after: f64,
    /// The frame index whose time the loop was last asked to run to.
    asked: Option<usize>,
    settle: u32,
    /// Filled when done.
    pub result: Arc<Mutex<Option<RecordOutcome>>>,
}

#[derive(Clone, Debug)]
pub struct RecordOutcome {
    pub dir: PathBuf,
    pub frames: usize,
    pub fps: f64,
    pub error: Option<String>,
    /// Median and 95th percentile of the frame times of the run (ms).
    pub frame_ms_median: Option<f32>,
    pub frame_ms_p95: Option<f32>,
}

impl RecordJob {
    pub fn new(
        dir: PathBuf,
        fps: f64,
        after: f64,
        result: Arc<Mutex<Option<RecordOutcome>>>,
    ) -> Self {
        Self {
            frames: Frames::new(dir, fps),
            after,
            asked: None,
            settle: 0,
            result,
        }
    }

    /// Drives the loop frame by frame; closes the window when the last frame is written.
    pub fn drive(
        &mut self,
        ctx: &egui::Context,
        state: &AppState,
        view_rect_px: [f32; 4],
        times: &crate::frame_times::FrameTimes,
    ) {
        ctx.request_repaint();
        let k = self.frames.written;
        let t_k = k as f64 / self.frames.fps;
        let snap = &state.snapshot;
        let done = self.frames.error.is_some()
            || t_k > self.after.min(snap.duration) + 1e-9
            || matches!(snap.status, Status::Failed(_));
        if done {
            if let Ok(mut r) = self.result.lock() {
                if r.is_none() {
                    *r = Some(RecordOutcome {
                        dir: self.frames.dir.clone(),
                        frames: self.frames.written,
                        fps: self.frames.fps,
                        error: self.frames.error.clone(),
                        frame_ms_median: times.quantile_ms(0.5),
                        frame_ms_p95: times.quantile_ms(0.95),
                    });
                }
            }
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            return;
        }
        if self.frames.waiting {
            if self.frames.collect(view_rect_px) {
                self.settle = 0;
            }
            return;
        }
        if self.asked != Some(k) {
            state.run_until(t_k);
            self.asked = Some(k);
            self.settle = 0;
            return;
        }
        let period = snap.period.max(1e-6);
        let arrived = snap.t + 0.5 * period >= t_k && snap.status != Status::Running;
        if !arrived {
            return;
        }
        // One drawn frame at the paused state before the readback; before the first, a few
        // more, while the panels take their sizes (the scopes' legends, the timeline appear
        // with the first data), so that every frame of the video has one size.
        if self.settle < if k == 0 { 6 } else { 1 } {
            self.settle += 1;
            return;
        }
        self.frames.request(ctx);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folders_are_never_reused() {
        let root = std::env::temp_dir().join(format!("safetrack-rec-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let base = root.join("video");
        assert_eq!(fresh_folder(&base).unwrap(), base);
        assert_eq!(fresh_folder(&base).unwrap(), root.join("video-2"));
        assert_eq!(fresh_folder(&base).unwrap(), root.join("video-3"));
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn frames_are_cut_or_padded_to_the_first_size() {
        let image = egui::ColorImage::new([3, 2], vec![egui::Color32::WHITE; 6]);
        let cut = fit_to(&image, [2, 1]);
        assert_eq!((cut.size, cut.pixels.len()), ([2, 1], 2));
        let padded = fit_to(&image, [4, 3]);
        assert_eq!(padded.size, [4, 3]);
        assert_eq!(padded.pixels[2], egui::Color32::WHITE);
        assert_eq!(padded.pixels[3], egui::Color32::BLACK);
        assert_eq!(padded.pixels[4 * 2], egui::Color32::BLACK);
    }

    #[test]
    fn crop_keeps_the_view_at_even_size() {
        let w = 6;
        let pixels = (0..w * 4)
            .map(|i| egui::Color32::from_gray(i as u8))
            .collect();
        let image = egui::ColorImage::new([w, 4], pixels);
        // x 1..6 (5 wide, cut to 4), y 1..4 (3 tall, cut to 2).
        let c = crop_view(&image, [1.0, 1.0, 6.0, 4.0]);
        assert_eq!(c.size, [4, 2]);
        assert_eq!(c.pixels[0], egui::Color32::from_gray(7));
        assert_eq!(c.pixels[4], egui::Color32::from_gray(13));
    }
}
