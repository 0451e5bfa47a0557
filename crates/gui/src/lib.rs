//! `safetrack gui`: the interactive simulator.

pub mod camera;
pub mod mesh;
pub mod render3d;
pub mod scene;
pub mod scopes;
