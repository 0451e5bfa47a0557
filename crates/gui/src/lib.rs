//! `safetrack gui`: the interactive simulator (being written; the window lands with the
//! scenario loop in `sim`).

pub mod camera;
pub mod mesh;
pub mod render3d;
pub mod scene;
pub mod scopes;
