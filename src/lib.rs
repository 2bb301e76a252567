//! contact-rrt: sampling-based planning for underactuated and deformable systems that use
//! contact (Ma, Ratner, Lee, Tomlin), on MuJoCo 2.2.
//!
//! The modules are layers, each using only those below it
//! (`tests/suite/architecture.rs` holds the code to that):
//! - [`mujoco`]: the safe layer over MuJoCo 2.2, the only `unsafe` code;
//! - [`world`]: the planning problem: a scene loaded from MJCF, its shapes, the contact
//!   region C, the actuation, the motion laws and the rest rule;
//! - [`sim`]: simulating motions: the driver, rollouts and batches over a worker pool;
//! - [`robust`]: perturbed model ensembles;
//! - [`planner`]: the search for a plan (pseudo goals, RRT, verification) and its result;
//! - [`closed`]: the closed loop: a plan run on a world that is not the model, observed,
//!   the model corrected, replanned from the observed state;
//! - [`app`]: what the command line (and any other front end) builds on plans: the
//!   benchmark, held-out robustness, reports, figures, publishing and rendering.
//!
//! Data flows one way: a [`Scene`] goes into [`plan`], which returns a [`Plan`].
#![deny(unsafe_code)]

pub mod app;
pub mod closed;
pub mod mujoco;
pub mod planner;
pub mod robust;
pub mod sim;
pub mod world;

pub use planner::{plan, Method, Plan, PlanConfig, PlanError};
pub use world::scene::{AnyScene, Overrides, Scene};
