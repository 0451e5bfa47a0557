//! `safetrack gui`: the interactive simulator (crate `gui`), or with `--screenshot` one
//! rendered frame of a run saved as PNG.

use std::path::PathBuf;

use anyhow::Result;

#[derive(clap::Args, Debug)]
#[command(about = "Open the interactive simulator: the robot in 3D, live scopes, live controls")]
pub struct Args {
    /// Scenario file (TOML); the seed scenario when absent.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Override one scenario field, e.g. --set scaling.enabled=false (repeatable).
    #[arg(long = "set", value_name = "FIELD=VALUE")]
    pub sets: Vec<String>,
    /// A folder `package://PKG/...` mesh names are looked up in (repeatable): the folder of
    /// package PKG, or one holding PKG/. Searched first, then the scenario's
    /// `robot.package_dirs`, `ROS_PACKAGE_PATH`, and the folders above the URDF.
    #[arg(long = "package-dir", value_name = "DIR")]
    pub package_dir: Vec<PathBuf>,
    /// Run the scenario for --after simulated seconds, save the window as PNG, and exit.
    #[arg(long, value_name = "FILE.png", group = "headless")]
    pub screenshot: Option<PathBuf>,
    /// Run the scenario to --after, saving the 3D view every 1/--fps simulated seconds as
    /// DIR/frame_00000.png ... (a new DIR-2, DIR-3 ... if DIR exists), then DIR/out.mp4 if
    /// ffmpeg is on PATH, and exit.
    #[arg(long, value_name = "DIR", group = "headless")]
    pub record: Option<PathBuf>,
    /// Frames per simulated second for --record.
    #[arg(long, value_name = "FPS", requires = "record")]
    pub fps: Option<f64>,
    /// Simulated seconds to run before the screenshot, or to record.
    #[arg(
        long,
        value_name = "SECONDS",
        default_value_t = 2.0,
        requires = "headless"
    )]
    pub after: f64,
    /// Start with the camera at a standard view: front, side, top or iso.
    #[arg(long, value_name = "VIEW", value_parser = parse_camera)]
    pub camera: Option<gui::camera::Preset>,
    /// Start with each link frame's triad (x red, y green, z blue) drawn.
    #[arg(long)]
    pub triads: bool,
    /// Start with each joint's axis drawn.
    #[arg(long)]
    pub joint_axes: bool,
    /// Start without the ghost of the desired pose qd(s).
    #[arg(long)]
    pub no_ghost: bool,
    /// Draw the meshes as the files have them (by default each is simplified for drawing:
    /// meshoptimizer's error bound 0.5 mm, the drawn surface within 1 mm of the file's).
    #[arg(long)]
    pub full_meshes: bool,
    /// Multisample anti-aliasing samples (0, 2, 4, 8) asked of the GL; default 0 (costly
    /// on a software GL). The window fails to open if the GL offers no such format.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(0..=16))]
    pub msaa: Option<u16>,
    /// Window size in points, WIDTHxHEIGHT.
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    pub size: Option<[f32; 2]>,
    /// Pace: a multiple of real time (0.1 to 10) or "max". Default: 1 in the window,
    /// max for --screenshot.
    #[arg(long, value_name = "FACTOR|max", value_parser = parse_speed)]
    pub speed: Option<gui::sim_thread::Speed>,
    /// Start with the links' collision shapes drawn instead of their visuals (a toggle in
    /// the window).
    #[arg(long)]
    pub collision_shapes: bool,
    /// With --screenshot: once at --after, show the recorded run at this earlier instant
    /// (seconds), as the timeline's cursor does.
    #[arg(long, value_name = "SECONDS", requires = "screenshot")]
    pub replay_at: Option<f64>,
    /// A run folder (with the log.csv `safetrack run` or the window's Export wrote, e.g.
    /// safetrack-out/scaling_off) drawn faintly beside the live run in the scopes, its
    /// columns matched by name; the panel loads another or keeps the live run.
    #[arg(long, value_name = "RUN_DIR")]
    pub overlay: Option<PathBuf>,
}

fn parse_speed(text: &str) -> Result<gui::sim_thread::Speed, String> {
    if text.eq_ignore_ascii_case("max") {
        return Ok(gui::sim_thread::Speed::Max);
    }
    let factor: f64 = text
        .trim_end_matches(['x', '×'])
        .parse()
        .map_err(|_| format!("\"{text}\" is not a speed: a factor like 0.5, 1, 10, or max"))?;
    if !(0.1..=10.0).contains(&factor) {
        return Err(format!("speed {factor} is outside 0.1 to 10 (or max)"));
    }
    Ok(gui::sim_thread::Speed::RealTime(factor))
}

fn parse_camera(text: &str) -> Result<gui::camera::Preset, String> {
    gui::camera::Preset::ALL
        .into_iter()
        .find(|p| p.label().eq_ignore_ascii_case(text))
        .ok_or_else(|| format!("\"{text}\" is not a view: front, side, top or iso"))
}

fn parse_size(text: &str) -> Result<[f32; 2], String> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("\"{text}\" is not WIDTHxHEIGHT, e.g. 1280x800"))?;
    let parse = |s: &str| {
        s.trim()
            .parse::<f32>()
            .ok()
            .filter(|v| v.is_finite() && *v >= 100.0 && *v <= 10_000.0)
            .ok_or_else(|| format!("\"{s}\" is not a size between 100 and 10000"))
    };
    Ok([parse(w)?, parse(h)?])
}

pub fn run(args: Args) -> Result<i32> {
    if !args.after.is_finite() || args.after < 0.0 {
        anyhow::bail!(
            "--after must be zero or a positive number of seconds (got {})",
            args.after
        );
    }
    if let Some(t) = args.replay_at {
        if !t.is_finite() || t < 0.0 || t > args.after {
            anyhow::bail!(
                "--replay-at must be between 0 and --after ({} s), got {t}",
                args.after
            );
        }
    }
    if let Some(path) = &args.screenshot {
        if path
            .extension()
            .is_none_or(|e| !e.eq_ignore_ascii_case("png"))
        {
            anyhow::bail!("--screenshot {} must name a .png file", path.display());
        }
    }
    gui::run(gui::Options {
        scenario: args.scenario,
        sets: args.sets,
        package_dirs: args.package_dir,
        screenshot: args.screenshot,
        after: args.after,
        size: args.size,
        speed: args.speed,
        collision_shapes: args.collision_shapes,
        replay_at: args.replay_at,
        camera: args.camera,
        overlays: Some(gui::overlays3d::Overlays {
            ghost: !args.no_ghost,
            triads: args.triads,
            joint_axes: args.joint_axes,
            full_meshes: args.full_meshes,
        }),
        msaa: args.msaa,
        record: args.record,
        fps: args.fps,
        scope_wheel: None,
        // The scripted Ctrl+drag is the window tests' (the mouse pushes in a window).
        push: None,
        overlay: args.overlay,
        scope_kinds: None,
        cursor_clicks: Vec::new(),
    })?;
    Ok(0)
}
