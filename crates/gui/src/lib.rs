//! `safetrack gui`: the interactive simulator. One native window (eframe/egui on OpenGL,
//! which Mesa's software renderer provides anywhere) drives the same scenario loop as
//! `safetrack run`: the robot in 3D with its obstacles and contact forces, live scopes,
//! the scaling switch, sliders that move the plane or an obstacle, the live ISO/TS 15066
//! verdict and the contact link,
//! gains and thresholds, play / pause / step / reset at a chosen speed.
//!
//! Layout: [`sim_thread`] is the only module that touches the loop; [`state`] holds the
//! application's logic without drawing; [`app`] lays out the window and [`panel`] draws
//! the controls; [`scene`], [`mesh`], [`stl`], [`camera`], [`render3d`], [`overlays3d`],
//! [`overlay`] and [`view_controls`] make the 3D view; [`timeline`] the record and its
//! replay; [`scopes`] the plots; [`shot`] and [`record_video`] the screenshot and video
//! modes.

pub mod app;
pub mod camera;
pub mod frame_times;
pub mod grab;
pub mod mesh;
pub mod obstacles;
pub mod overlay;
pub mod overlays3d;
pub mod panel;
pub mod record_video;
pub mod render3d;
pub mod scene;
pub mod scopes;
pub mod shot;
pub mod sim_thread;
pub mod state;
pub mod surface;
pub mod timeline;
pub mod view_controls;

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use anyhow::Context as _;
use eframe::egui;

pub use shot::Capture;

/// What `safetrack gui` was asked to do.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// Scenario file; the seed scenario when `None`.
    pub scenario: Option<PathBuf>,
    /// `FIELD=VALUE` overrides, applied in order.
    pub sets: Vec<String>,
    /// `--package-dir` folders, looked up before the scenario's `robot.package_dirs`.
    pub package_dirs: Vec<PathBuf>,
    /// Screenshot mode: run for `after` simulated seconds, save one PNG here, exit.
    pub screenshot: Option<PathBuf>,
    pub after: f64,
    /// Window size in points (default 1280 x 800).
    pub size: Option<[f32; 2]>,
    /// Pace of the loop: in the window, the initial speed (default 1× real time); in
    /// screenshot mode, the pace of the run up to `after` (default as fast as possible).
    pub speed: Option<sim_thread::Speed>,
    /// Start with the links' collision shapes drawn instead of their visuals.
    pub collision_shapes: bool,
    /// Screenshot mode: once at `after`, show the recorded run at this instant (s).
    pub replay_at: Option<f64>,
    /// Start with the camera at this standard view.
    pub camera: Option<camera::Preset>,
    /// The 3D view's toggles at the start (default: the ghost on, triads and axes off).
    pub overlays: Option<overlays3d::Overlays>,
    /// Multisample anti-aliasing samples asked of the window's GL (default
    /// [`DEFAULT_MSAA`]).
    pub msaa: Option<u16>,
    /// Record mode: run to `after`, saving the 3D view every 1/`fps` simulated seconds as
    /// PNG into this folder (a new name if it exists), then an MP4 if ffmpeg is on PATH.
    pub record: Option<PathBuf>,
    pub fps: Option<f64>,
    /// Screenshot mode, for the window tests: before the capture, one wheel turn of this
    /// many points over the first scope, with Shift held when the flag is set.
    pub scope_wheel: Option<(f32, bool)>,
    /// Screenshot mode, for the window tests: a scripted Ctrl+drag at `after`.
    pub push: Option<shot::ScriptedPush>,
    /// A run folder (its `log.csv`) drawn faintly beside the live run in the scopes.
    pub overlay: Option<PathBuf>,
    /// What the scope slots show at the start (default: the seed's three).
    pub scope_kinds: Option<Vec<scopes::ScopeKind>>,
    /// Screenshot mode, for the window tests: before the capture, a click on the first
    /// scope at each time (s): cursor A at the first, a Shift+click (cursor B) at the
    /// second.
    pub cursor_clicks: Vec<f64>,
}

/// Multisampling is off unless asked for (`--msaa 4`): under Xvfb with Mesa's llvmpipe at
/// 1280 x 800 it took the seed's frame from 31 ms to 97 ms (2 cores), far over the 20 ms
/// budget; the crossing cylinders that striped are fixed in the geometry instead.
pub const DEFAULT_MSAA: u16 = 0;

/// The scenario the options describe, loaded and validated as the CLI does.
fn scenario_of(opts: &Options) -> anyhow::Result<sim::Scenario> {
    // Scenario errors name the file or the --set, the line and the field themselves.
    let mut sc = sim::Scenario::load(opts.scenario.as_deref(), &opts.sets)?;
    sc.add_package_dirs(&opts.package_dirs);
    Ok(sc)
}

/// The `--overlay` run, read and checked; its error names the file and the problem.
fn overlay_of(opts: &Options) -> anyhow::Result<Option<Arc<scopes::OverlayRun>>> {
    let Some(path) = &opts.overlay else {
        return Ok(None);
    };
    let run = scopes::OverlayRun::load(path).map_err(|e| anyhow::anyhow!("--overlay: {e}"))?;
    Ok(Some(Arc::new(run)))
}

/// Opens the window (or, with `opts.screenshot`, renders one frame to a PNG and returns).
pub fn run(opts: Options) -> anyhow::Result<()> {
    if let Some(base) = &opts.record {
        let outcome = record(&opts, base)?;
        let fps = outcome.fps;
        eprintln!(
            "{}; {}",
            record_video::assemble(&outcome.dir, outcome.frames, fps),
            frame_times_text(outcome.frame_ms_median, outcome.frame_ms_p95)
        );
        if let Some(e) = outcome.error {
            anyhow::bail!("the recording stopped: {e}");
        }
        return Ok(());
    }
    match &opts.screenshot {
        Some(path) => {
            let capture = capture(&opts)?;
            save_png(path, &capture.image)?;
            eprintln!(
                "screenshot of t = {:.3} s saved to {} (frame {:.1} ms, cpu {:.1} ms per frame, \
                 real-time factor {:.2} over the run; frame median {} ms, 95th percentile {} \
                 ms while running)",
                capture.sim_time,
                path.display(),
                capture.frame_ms,
                capture.cpu_ms,
                capture.real_time_factor,
                capture
                    .frame_ms_median
                    .map_or("-".into(), |v| format!("{v:.1}")),
                capture
                    .frame_ms_p95
                    .map_or("-".into(), |v| format!("{v:.1}")),
            );
            Ok(())
        }
        None => open_window(opts, None, None),
    }
}

/// The frame times a run reports: median and 95th percentile (ms), or that too few
/// frames were drawn to measure them (it printed "frame median - ms").
pub fn frame_times_text(median: Option<f32>, p95: Option<f32>) -> String {
    match (median, p95) {
        (Some(m), Some(p)) => format!("frame median {m:.1} ms, 95th percentile {p:.1} ms"),
        _ => "frame times not measured (too few frames drawn)".to_owned(),
    }
}

/// Screenshot mode in-process: runs the scenario for `opts.after` simulated seconds as fast
/// as possible, draws the window, and returns the captured frame. Needs a display (X11 or
/// Wayland; Xvfb will do). A process can open a window only once.
pub fn capture(opts: &Options) -> anyhow::Result<Capture> {
    let result = Arc::new(Mutex::new(None));
    let mut job = shot::ShotJob::new(
        opts.after.max(0.0),
        opts.speed.unwrap_or(sim_thread::Speed::Max),
        result.clone(),
    )
    .with_scope_wheel(opts.scope_wheel);
    job.cursor_clicks = opts.cursor_clicks.clone();
    job.replay_at = opts.replay_at;
    job.push = opts.push.clone();
    open_window(opts.clone(), Some(job), None)?;
    let capture = result
        .lock()
        .map_err(|_| anyhow::anyhow!("screenshot state poisoned"))?
        .take();
    capture.ok_or_else(|| anyhow::anyhow!("the window closed before the screenshot was taken"))
}

/// Record mode in-process (`opts.record` names the folder): the frames are written, the
/// MP4 is not assembled (see [`record_video::assemble`]). Needs a display.
pub fn record(opts: &Options, base: &Path) -> anyhow::Result<record_video::RecordOutcome> {
    let fps = opts.fps.unwrap_or(record_video::DEFAULT_FPS);
    if !(fps.is_finite() && (0.1..=1000.0).contains(&fps)) {
        anyhow::bail!("--fps must be between 0.1 and 1000 frames per simulated second (got {fps})");
    }
    // Checked before the window opens: the scenario's errors come first, no empty folder.
    scenario_of(opts)?;
    let dir = record_video::fresh_folder(base)?;
    let result = Arc::new(Mutex::new(None));
    let job = record_video::RecordJob::new(dir, fps, opts.after.max(0.0), result.clone());
    let mut opts = opts.clone();
    opts.speed = Some(opts.speed.unwrap_or(sim_thread::Speed::Max));
    open_window(opts, None, Some(job))?;
    let outcome = result
        .lock()
        .map_err(|_| anyhow::anyhow!("recording state poisoned"))?
        .take();
    outcome.ok_or_else(|| anyhow::anyhow!("the window closed before the recording ended"))
}

fn open_window(
    opts: Options,
    shot: Option<shot::ShotJob>,
    record: Option<record_video::RecordJob>,
) -> anyhow::Result<()> {
    // Read before anything else: a bad folder is one line, with or without a display.
    let overlay = overlay_of(&opts)?;
    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        anyhow::bail!(
            "no display: neither DISPLAY nor WAYLAND_DISPLAY is set. Run on a desktop, or \
             under Xvfb: xvfb-run -a safetrack gui ... (Debian: apt-get install xvfb \
             libgl1-mesa-dri libegl1 libxkbcommon-x11-0)"
        );
    }
    let scenario = scenario_of(&opts)?;
    let scope_kinds = opts.scope_kinds.clone();
    let size = opts.size.unwrap_or([1280.0, 800.0]);
    let title = match &opts.scenario {
        Some(p) => format!("safetrack · {}", p.display()),
        None => "safetrack · seed scenario".to_owned(),
    };
    let native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title(title.clone())
            .with_inner_size(size)
            .with_min_inner_size([640.0, 480.0]),
        renderer: eframe::Renderer::Glow,
        depth_buffer: 24,
        multisampling: opts.msaa.unwrap_or(DEFAULT_MSAA),
        // Tests run this from a harness thread.
        event_loop_builder: Some(Box::new(|builder| {
            winit::platform::x11::EventLoopBuilderExtX11::with_any_thread(builder, true);
            winit::platform::wayland::EventLoopBuilderExtWayland::with_any_thread(builder, true);
        })),
        ..Default::default()
    };
    let speed = opts.speed.unwrap_or(sim_thread::Speed::RealTime(1.0));
    let collision_shapes = opts.collision_shapes;
    // Without --size, a window opens to suit the screen it is on.
    let fit_to_screen = opts.size.is_none() && shot.is_none() && record.is_none();
    let (preset, overlays) = (opts.camera, opts.overlays.unwrap_or_default());
    let mut record = record;
    let (mut overlay, mut scope_kinds) = (overlay, scope_kinds);
    let setup_error: Arc<Mutex<Option<anyhow::Error>>> = Arc::new(Mutex::new(None));
    let setup_slot = setup_error.clone();
    let result = eframe::run_native(
        &title,
        native,
        Box::new(move |cc| {
            let ctx = cc.egui_ctx.clone();
            let waker: sim_thread::Waker = Box::new(move || {
                ctx.request_repaint_after(std::time::Duration::from_millis(15));
            });
            match state::AppState::new(scenario, Some(waker)) {
                Ok(mut state) => {
                    state.collision_shapes = collision_shapes;
                    state.overlay = overlay.take();
                    let mut app = app::GuiApp::new(cc, state, shot, speed);
                    app.fit_to_screen = fit_to_screen;
                    app.view.initial_preset = preset;
                    app.view.overlays = overlays;
                    app.record = record.take();
                    if let Some(kinds) = scope_kinds.take() {
                        app.set_scope_kinds(kinds);
                    }
                    Ok(Box::new(app))
                }
                Err(e) => {
                    let message = format!("{e:#}");
                    if let Ok(mut slot) = setup_slot.lock() {
                        *slot = Some(e);
                    }
                    Err(message.into())
                }
            }
        }),
    );
    if let Some(e) = setup_error.lock().ok().and_then(|mut s| s.take()) {
        return Err(e);
    }
    result.map_err(|e| anyhow::anyhow!("the window failed: {e}"))
}

/// Writes an RGBA image as PNG.
pub fn save_png(path: &Path, image: &egui::ColorImage) -> anyhow::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create folder {}", dir.display()))?;
    }
    let file =
        std::fs::File::create(path).with_context(|| format!("cannot write {}", path.display()))?;
    let [w, h] = image.size;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), w as u32, h as u32);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header()?;
    let mut bytes = Vec::with_capacity(w * h * 4);
    for c in &image.pixels {
        bytes.extend_from_slice(&c.to_srgba_unmultiplied());
    }
    writer.write_image_data(&bytes)?;
    writer.finish()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_round_trip() {
        let pixels = vec![
            egui::Color32::from_rgb(255, 0, 0),
            egui::Color32::from_rgb(0, 255, 0),
            egui::Color32::from_rgb(0, 0, 255),
            egui::Color32::from_rgb(10, 20, 30),
        ];
        let image = egui::ColorImage::new([2, 2], pixels);
        let path = std::env::temp_dir()
            .join(format!("safetrack-gui-{}", std::process::id()))
            .join("shot.png");
        save_png(&path, &image).unwrap();
        let decoder =
            png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (2, 2));
        assert_eq!(&buf[..8], &[255, 0, 0, 255, 0, 255, 0, 255]);
        assert_eq!(&buf[12..16], &[10, 20, 30, 255]);
        std::fs::remove_dir_all(path.parent().unwrap()).unwrap();
    }

    #[test]
    fn frame_times_say_when_they_were_not_measured() {
        assert_eq!(
            frame_times_text(Some(12.34), Some(20.0)),
            "frame median 12.3 ms, 95th percentile 20.0 ms"
        );
        let none = frame_times_text(None, None);
        assert!(
            !none.contains('-') && none.contains("not measured"),
            "{none}"
        );
    }

    #[test]
    fn a_bad_overlay_folder_is_one_line_naming_the_file() {
        let dir = std::env::temp_dir().join(format!("safetrack-gui-ov-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let opts = Options {
            overlay: Some(dir.clone()),
            ..Options::default()
        };
        // No log.csv in the folder: refused before a window (or a display) is needed.
        let e = format!("{:#}", capture(&opts).err().unwrap());
        let csv = dir.join("log.csv");
        assert!(
            e.starts_with(&format!("--overlay: cannot read {}", csv.display())),
            "{e}"
        );
        assert!(!e.contains('\n'), "one line: {e}");
        std::fs::write(&csv, "t,normal_force\n0,1\n0.001,x\n").unwrap();
        let e = format!("{:#}", capture(&opts).err().unwrap());
        assert_eq!(
            e,
            format!(
                "--overlay: {}: line 3, column normal_force: \"x\" is not a number",
                csv.display()
            )
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn options_build_the_scenario() {
        let opts = Options {
            sets: vec!["scaling.enabled=false".into()],
            ..Options::default()
        };
        assert!(!scenario_of(&opts).unwrap().scaling.enabled);
        let bad = Options {
            sets: vec!["scaling.nonsense=1".into()],
            ..Options::default()
        };
        assert!(scenario_of(&bad).is_err());
    }
}
