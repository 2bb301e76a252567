//! The planning problem: the scene an MJCF file describes, and the pure rules it is
//! built from (geometry, exact shapes, the contact region C, the actuated coordinates, the
//! motion time laws, the rest rule, the active damping hold, the model uncertainty).
pub mod actuation;
pub mod damping;
pub mod geometry;
pub mod region;
pub mod rest;
pub mod scene;
pub mod schedule;
pub mod shape;
pub mod shaping;
pub mod tip;
pub mod uncertainty;
