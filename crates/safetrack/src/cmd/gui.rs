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
    #[arg(long, value_name = "SECONDS", default_value_t = 2.0, requires = "screenshot")]
    pub after: f64,
    /// Window size in points, WIDTHxHEIGHT.
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    pub size: Option<[f32; 2]>,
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
        anyhow::bail!("--after must be zero or a positive number of seconds (got {})", args.after);
    }
    if let Some(path) = &args.screenshot {
        if path.extension().is_none_or(|e| !e.eq_ignore_ascii_case("png")) {
            anyhow::bail!("--screenshot {} must name a .png file", path.display());
        }
    }
    gui::run(gui::Options {
        scenario: args.scenario,
        sets: args.sets,
        screenshot: args.screenshot,
        after: args.after,
        size: args.size,
    })?;
    Ok(0)
}
