//! The closed loop (issue 35): a plan made on the model, run against a world that is not
//! the model. The world sits behind [`Plant`], which yields only observations; the
//! [`Executor`] turns observations into commands, and when what it observes leaves what
//! its plan predicts, it corrects its model from what it saw ([`estimate`]) and replans
//! from the observed state, its latency charged (the old commands keep playing meanwhile).
pub mod estimate;
mod executor;
mod plant;
mod run;
mod settings;
mod timeline;

pub use executor::Executor;
pub use plant::{Observation, Plant, WorldResult};
pub use run::{execute, execute_plan, open_loop, Execution, RunError};
pub use settings::{ExecConfig, ExecError, Replan};
