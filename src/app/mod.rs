//! What front ends build on plans: argument checks, the benchmark (Table I), held-out
//! robustness, reports and figures, atomic publishing of output sets, rendering, and the
//! command line's commands.
pub mod args;
pub mod bench;
pub mod cli;
pub mod execution;
pub mod gate;
pub mod heldout;
pub mod merge;
pub mod plot;
pub mod publish;
pub mod render;
pub mod report;
pub mod shard;
pub mod start;
pub mod trace;
pub mod words;
