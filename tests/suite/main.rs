//! The integration tests, as one test binary: each file of tests/ used to be a binary of
//! its own, every one linking the library and compiling again the library's generic code
//! it used (the planner, for each dimension), so building them took most of
//! `cargo test --release`; and libtest can share the two cores between the files' tests
//! only within one binary. A module per file, named as the file was: run one file's tests
//! with `cargo test --release --test suite -- golden::`.
//!
//! A test that must have a process of its own runs in a child, this binary re-run on it
//! alone (`soak`, which measures the resident memory of its process); `loader_threads.rs`
//! stays a binary of its own in tests/ (it re-runs its binary by test name, to watch it
//! abort, and loads models on several threads while others step).
#[path = "../common/mod.rs"]
mod common;

mod architecture;
mod careless_user;
mod cli_errors;
mod closed_loop;
mod collision_rules;
mod corridor;
mod decisive;
mod executable;
mod flown;
mod force_feasible;
mod fuzz_inputs;
mod gate;
mod golden;
mod ik_chain;
mod mujoco_layer;
mod no_harm_bounds;
mod no_harm_messages;
mod no_harm_outputs;
mod no_harm_plan_sets;
mod outputs;
mod peers;
mod planner;
mod real_state;
mod regression;
mod render;
mod robust;
mod scene_suite;
mod shards;
mod soak;
mod spatial;
mod start_state;
mod swinging_part;
mod tip_kinds;
mod trace;
mod ur5_bounds;
mod ur5_paper;
