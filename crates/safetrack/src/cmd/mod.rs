pub mod bench;
pub mod dynamics;
