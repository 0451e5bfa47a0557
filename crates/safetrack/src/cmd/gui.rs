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
    /// Run the scenario for --after simulated seconds, save the window as PNG, and exit.
    #[arg(long, value_name = "FILE.png")]
    pub screenshot: Option<PathBuf>,
    /// Simulated seconds to run before the screenshot.
    #[arg(
        long,
        value_name = "SECONDS",
        default_value_t = 2.0,
        requires = "screenshot"
    )]
    pub after: f64,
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
        screenshot: args.screenshot,
        after: args.after,
        size: args.size,
        speed: args.speed,
        collision_shapes: args.collision_shapes,
        scope_wheel: None,
    })?;
    Ok(0)
}
