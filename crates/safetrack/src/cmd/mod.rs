pub mod bench;
pub mod compare;
pub mod dynamics;
pub mod gui;
pub mod model_args;
pub mod run;
pub mod sweep;
