//! The robot-selection flags shared by `dynamics` and `bench`.

use anyhow::{bail, Context, Result};
use dynamics::Model;
use nalgebra::Vector3;

#[derive(clap::Args, Debug, Clone)]
pub struct ModelArgs {
    /// URDF file, or `builtin:sawyer` for the embedded Sawyer.
    #[arg(long, default_value = "builtin:sawyer")]
    pub urdf: String,
    /// Remove a body and its subtree (repeatable), like MATLAB's removeBody.
    #[arg(long = "remove-body", value_name = "NAME")]
    pub remove_body: Vec<String>,
    /// A folder `package://PKG/...` mesh names are looked up in (repeatable): the folder of
    /// package PKG, or one holding PKG/. Searched first, then `ROS_PACKAGE_PATH`, then the
    /// folders above the URDF.
    #[arg(long = "package-dir", value_name = "DIR")]
    pub package_dir: Vec<std::path::PathBuf>,
    /// Gravity in the world frame, m/s², as X,Y,Z.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub gravity: Option<String>,
}

impl ModelArgs {
    /// Loads and edits the model; load warnings go to stderr.
    pub fn load(&self) -> Result<Model> {
        // A ModelError's Display is the whole line (the I/O reason included); anyhow's
        // "{:#}" would print its `source` a second time, so pass the text only.
        let one_line = |e: dynamics::ModelError| anyhow::Error::msg(e.to_string());
        let mut model = Model::load(&self.urdf).map_err(one_line)?;
        model.package_dirs = self.package_dir.clone();
        for name in &self.remove_body {
            model.remove_body(name).map_err(one_line)?;
        }
        if let Some(g) = &self.gravity {
            model.set_gravity(parse_vec3(g).with_context(|| format!("--gravity {g}"))?);
        }
        for w in &model.warnings {
            eprintln!("warning: {w}");
        }
        Ok(model)
    }
}

pub fn parse_vec3(text: &str) -> Result<Vector3<f64>> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        bail!(
            "expected three comma-separated numbers, got {}",
            parts.len()
        );
    }
    let mut v = Vector3::zeros();
    for (i, p) in parts.iter().enumerate() {
        v[i] = p
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .with_context(|| format!("\"{p}\" is not a finite number"))?;
    }
    Ok(v)
}
