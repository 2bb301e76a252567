//! The peers' parameters, apart from the peers so that `PlanConfig` can hold them (the
//! values chosen, and the sweep that chose them: docs/benchmarks.md, "The peers").

/// The peers' parameters (the values chosen in docs/benchmarks.md, "The peers").
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct PeerParams {
    /// Receding-horizon MPC.
    pub mpc: MpcParams,
    /// The offline optimiser.
    pub offline: OfflineParams,
    /// Control-space RRT and SST.
    pub kinodynamic: KinoParams,
}

/// Receding-horizon MPC's parameters.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct MpcParams {
    /// Knots over the horizon.
    pub horizon: usize,
    /// Samples per step (the nominal among them).
    pub samples: usize,
    /// The noise on each knot, as a fraction of the workspace diagonal.
    pub sigma: f64,
    /// The longest leg, as a fraction of the workspace diagonal.
    pub leg: f64,
    /// CEM: rounds per step.
    pub cem_rounds: usize,
    /// CEM: elites per round.
    pub elites: usize,
    /// MPPI: the temperature, as a fraction of the spread of a step's costs.
    pub temperature: f64,
    /// Knots executed before the episode ends without the goal.
    pub max_knots: usize,
    /// Cost weights.
    pub weights: Weights,
}

/// The cost's weights (the tip's terminal distance weighs 1).
#[derive(Debug, Clone, Copy, serde::Serialize, serde::Deserialize)]
pub struct Weights {
    /// The tip's distance at each knot before the last, over the horizon.
    pub running: f64,
    /// X_a's distance from X_a(g) at the last knot.
    pub base: f64,
    /// The fastest joint speed at the last knot, m per rad/s.
    pub speed: f64,
}

impl Default for MpcParams {
    fn default() -> Self {
        MpcParams {
            horizon: 2,
            samples: 8,
            sigma: 0.08,
            leg: 0.15,
            cem_rounds: 2,
            elites: 4,
            temperature: 0.05,
            max_knots: 60,
            weights: Weights {
                running: 0.3,
                base: 0.5,
                speed: 0.02,
            },
        }
    }
}

/// The offline optimiser's parameters.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct OfflineParams {
    /// Free knots before X_a(g).
    pub knots: usize,
    /// Samples per round (the mean among them).
    pub population: usize,
    /// Elites per round.
    pub elites: usize,
    /// The first round's spread, as a fraction of the workspace diagonal.
    pub sigma: f64,
    /// The longest leg, as a fraction of the workspace diagonal.
    pub leg: f64,
    /// Rounds before it gives up.
    pub rounds: usize,
    /// Rounds without a better best sample before it starts again from the straight line
    /// (a collapsed spread samples one local minimum for ever).
    pub restart_after: usize,
}

impl Default for OfflineParams {
    fn default() -> Self {
        OfflineParams {
            knots: 3,
            population: 16,
            elites: 4,
            sigma: 0.2,
            leg: 0.5,
            rounds: 200,
            restart_after: 8,
        }
    }
}

/// The kinodynamic planners' parameters.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct KinoParams {
    /// Random target segments tried per extension.
    pub controls: usize,
    /// Probability of sampling the goal.
    pub goal_bias: f64,
    /// The longest segment, as a fraction of the workspace diagonal.
    pub leg: f64,
    /// The tip's weight in the state distance (X_a's is 1).
    pub tip_weight: f64,
    /// The joint speed's weight in the state distance, m per rad/s.
    pub speed_weight: f64,
    /// SST: the selection radius, a fraction of the workspace diagonal.
    pub select_radius: f64,
    /// SST: the witness radius, a fraction of the workspace diagonal.
    pub witness_radius: f64,
    /// Nodes before it gives up.
    pub max_nodes: usize,
}

impl Default for KinoParams {
    fn default() -> Self {
        KinoParams {
            controls: 4,
            goal_bias: 0.2,
            leg: 0.25,
            tip_weight: 1.0,
            speed_weight: 0.05,
            select_radius: 0.08,
            witness_radius: 0.04,
            max_nodes: 20_000,
        }
    }
}
