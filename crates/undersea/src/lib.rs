//! The `undersea` command-line front end. `main.rs` only forwards to
//! [`cli::run`], so that tests drive the very same code path with their own
//! argument vectors and output buffers.

pub mod aov;
pub mod batch_cmd;
pub mod bench_cmd;
pub mod cli;
pub mod coco;
pub mod compare_cmd;
pub mod evaluate_cmd;
pub mod evaluate_grid;
pub mod exr_io;
pub mod gpu;
pub mod npy;
pub mod ocean_cmd;
pub mod optics_cmd;
pub mod output;
pub mod plot;
pub mod reference_cmd;
pub mod render_cmd;
pub mod video_cmd;
pub mod view;
pub mod wavelengths;
