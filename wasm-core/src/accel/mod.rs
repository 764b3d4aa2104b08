//! The acceleration structure over the scene's bounded primitives (planes are unbounded and stay
//! outside it): `bvh.rs` builds a binary SAH tree, `bvh4.rs` collapses it into the 4-wide tree
//! the tracer traverses (`bvh4_trace.rs`), whose node test is one 4-lane slab test (`slab4.rs`:
//! SSE natively, v128 in the simd128 wasm build, scalar lanes elsewhere). `bvh4_packet.rs` traces
//! four coherent rays through the same tree at once (`slab_rays4.rs`: four rays against one box),
//! each lane reporting exactly the single path's hit.

pub mod bvh;
pub mod bvh4;
mod bvh4_packet;
mod bvh4_trace;
#[cfg(test)]
mod packet_tests;
pub mod slab4;
pub mod slab_rays4;
#[cfg(test)]
mod tests;

pub use bvh::{is_bounded, Bvh};
pub use bvh4::Bvh4;
pub use bvh4_packet::LaneHit;
