//! Support shared by the workspace's mutation test suites (`crates/sim/tests/log_mutations.rs`,
//! `urdf_mutations.rs`, `crates/tactile/tests/png_mutations.rs`): a global allocator that counts
//! live bytes and their peak, so that a suite can bound what one case allocates, the
//! case-numbered random stream that makes every case reproducible from its number, the case
//! count from `REGRASP_MUTATIONS` and a caught panic's message.
//!
//! A test binary installs the allocator once:
//!
//! ```
//! use regrasp_testkit::{peak_growth, reset_peak, serial, CountingAllocator};
//!
//! #[global_allocator]
//! static ALLOCATOR: CountingAllocator = CountingAllocator;
//!
//! let _one_at_a_time = serial();
//! let before = reset_peak();
//! let v = vec![0u8; 1 << 20];
//! assert!(peak_growth(before) >= v.len());
//! ```
//!
//! A dev-dependency only; nothing here is part of the tool.

mod alloc;
mod cases;
mod rng;

pub use alloc::{live_bytes, peak_bytes, peak_growth, reset_peak, serial, CountingAllocator};
pub use cases::{cases_from_env, panic_text};
pub use rng::{case_stream, SplitMix};
