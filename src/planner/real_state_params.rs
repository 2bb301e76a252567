//! The real-state search's parameters ([`super::real_state`]), apart so that the plan's
//! configuration holds them without importing the search.

/// The real-state search's parameters.
#[derive(Debug, Clone, serde::Serialize)]
pub struct RealStateParams {
    /// The contact phase's speed, as fractions of the scene's speed limit (the low and
    /// high end the sampler draws from). Default 0.35 .. 1.
    pub speed_fraction: [f64; 2],
    /// Shape the legs to p for the part's modes damped less than this (a heavier damped
    /// swing dies out during the crossing, and shaping costs half a period a leg).
    /// Default 0.2.
    pub shape_below_zeta: f64,
    /// The hardest a plan may press the part on the obstacles, in the part's weights
    /// ([`Scene::part_weight_n`]), or [`RealStateParams::gentle_floor_n`] if more: a
    /// part laid in place, not struck. Default 15 (the pendulum: 29 N; its rest-at-p
    /// plans pressed 11-29 N, the peers' strikes 80-460 N).
    pub gentle_weights: f64,
    /// The least of that bound, N: a light part bent into place (a paper strip of a few
    /// grams) presses with its stiffness, not its weight. Default 2 (the UR5 strip's
    /// rest-at-p plans: at most 1.2 N).
    pub gentle_floor_n: f64,
    /// Polish a landed plan's end to lay the tip closer (`RealState::polish`). Default
    /// true.
    pub polish: bool,
}

impl Default for RealStateParams {
    fn default() -> Self {
        RealStateParams {
            speed_fraction: [0.35, 1.0],
            shape_below_zeta: 0.2,
            gentle_weights: 15.0,
            gentle_floor_n: 2.0,
            polish: true,
        }
    }
}
