//! contact-rrt: sampling-based planning for underactuated and deformable systems that use
//! contact (Ma, Ratner, Lee, Tomlin), on MuJoCo 2.2.
//!
//! Data flows one way: CLI -> [`scene::Scene`] -> [`planner`] (-> [`rollout`] ->
//! [`mujoco`]) -> [`planner::Plan`] -> [`report`].
#![deny(unsafe_code)]

pub mod actuation;
pub mod args;
pub mod bench;
pub mod decisive;
pub mod geometry;
pub mod mujoco;
pub mod planner;
pub mod plot;
pub mod pool;
pub mod pseudo_goal;
pub mod publish;
pub mod region;
pub mod render;
pub mod report;
pub mod rest;
pub mod robust;
pub mod robustness;
pub mod rollout;
pub mod rrt;
pub mod scene;
pub mod schedule;
pub mod shape;
pub mod verify;
