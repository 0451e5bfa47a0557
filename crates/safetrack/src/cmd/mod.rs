pub mod bench;
pub mod compare;
pub mod dynamics;
pub mod run;
