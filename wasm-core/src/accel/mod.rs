//! The acceleration structure over the scene's bounded primitives (planes are unbounded and stay
//! outside it): `bvh.rs` builds a binary SAH tree, `bvh4.rs` collapses it into the 4-wide tree
//! the tracer traverses (`bvh4_trace.rs`), whose node test is one 4-lane slab test (`slab4.rs`:
//! SSE natively, v128 in the simd128 wasm build, scalar lanes elsewhere).

pub mod bvh;
pub mod bvh4;
mod bvh4_packet;
mod bvh4_trace;
#[cfg(test)]
mod packet_tests;
pub mod slab4;
#[cfg(test)]
mod tests;

pub use bvh::{is_bounded, Bvh};
pub use bvh4::Bvh4;
pub use bvh4_packet::LaneHit;
