//! Ray Tree Lab's core: the recursive (Whitted-style) ray tracer of the lecture, with a recorder
//! that turns any pixel's computation into its ray tree. Pure Rust: no wasm-bindgen, no I/O
//! beyond what callers pass in. `wasm/` and `src/bin/raytree/` are thin layers over it.

pub mod accel;
pub mod bench;
pub mod camera;
#[cfg(test)]
mod core_types;
pub mod diagnostics;
pub mod geometry;
pub mod json_locate;
pub mod json_reader;
pub mod meshgen;
pub mod offset;
pub mod optics;
pub mod options;
pub mod phong;
pub mod pixel_stats;
pub mod real;
pub mod recorder;
pub mod render;
pub mod scene;
pub mod self_hit;
pub mod session;
pub mod stats;
#[cfg(test)]
mod test_rng;
pub mod tracer;
pub mod tree;

pub use session::{validate, Session};
