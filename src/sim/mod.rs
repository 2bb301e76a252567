//! Simulating actuated motions in MuJoCo: the driver ([`Sim`]), how a run ends
//! ([`Outcome`]), one candidate's rollout, batches of them over a worker pool, the
//! settle's decisive rule.
pub mod batch;
pub mod deadline;
pub mod decisive;
pub mod driver;
pub mod effort;
pub mod outcome;
pub mod pool;
pub mod rollout;
pub mod starvation;
pub mod tape;

pub use deadline::Deadline;
pub use driver::{Row, Sim, Suspended};
pub use outcome::{Outcome, RolloutPhases, Status, Stop};
pub use rollout::{Candidate, RolloutParams};
pub use tape::Tape;
