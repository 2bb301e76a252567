//! contact-rrt: sampling-based planning for underactuated and deformable systems that use
//! contact (Ma, Ratner, Lee, Tomlin), on MuJoCo 2.2.
//!
//! Data flows one way: CLI -> [`scene::Scene`] -> planner (-> rollouts -> [`mujoco`]) ->
//! plan -> report.
#![deny(unsafe_code)]

pub mod mujoco;
