//! No code: see Cargo.toml (the union of the features shared dependencies are built with).
