//! Plans that survive model error. A plan is an open-loop control sequence found in one
//! nominal model; the real world differs from it. This module holds the uncertainty model
//! ([`Uncertainty`], drawn into [`Perturbation`]s), the perturbed model copies they make
//! ([`Ensemble`]), and what the planner reports about them.
mod ensemble;

pub use crate::world::uncertainty::{Perturbation, Uncertainty, NAMES};
pub use ensemble::{perturbed_model, perturbed_scene, replay_on, Ensemble, Member, Screen};

/// Robust planning settings.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct RobustConfig {
    /// Ensemble size K; 0 plans on the nominal model alone (bit for bit as before).
    pub members: usize,
    /// The ranges members are drawn from.
    pub uncertainty: Uncertainty,
    /// The fraction of members (rollouts, then whole plans) that must land within
    /// tolerance, rounded up: a quantile of the ensemble. Default 0.75: all but one of 4,
    /// every member of 3 or fewer. (Every range end is some member's, and a few corner
    /// worlds, friction x0.5 with damping x2 say, no contact phase of the UR5's serves:
    /// with all 4 required, 4 of 20 UR5 seeds found no plan; with 3 of 4, all 20 did, and
    /// none failed a held-out cell.)
    pub pass_fraction: f64,
    /// A rollout's tip must be within this of the goal tip when the commanded motion ends
    /// (the part may not reach the goal by a late creep or snap), m. `None`: the
    /// tolerance.
    pub arrival_tolerance_m: Option<f64>,
}

impl Default for RobustConfig {
    fn default() -> Self {
        RobustConfig {
            members: 0,
            uncertainty: Uncertainty::default(),
            pass_fraction: 0.75,
            arrival_tolerance_m: None,
        }
    }
}

impl RobustConfig {
    /// Members that must pass out of `k`.
    pub fn needed(&self, k: usize) -> usize {
        ((self.pass_fraction * k as f64) - 1e-9).ceil().max(0.0) as usize
    }
}

/// One member's result on the whole plan.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct MemberResult {
    /// Its index in the ensemble.
    pub member: usize,
    /// The member's parameters.
    pub perturbation: Perturbation,
    /// Its final tip error, m (infinite if it stopped early).
    pub tip_error_m: f64,
    /// Its final base error, m.
    pub base_error_m: f64,
    /// Landed: settled within tolerance, and within the arrival tolerance when the
    /// commanded motion ended.
    pub within: bool,
    /// Its tip error when the commanded motion ended, m.
    pub arrival_tip_error_m: f64,
    /// How its replay ended.
    pub status: crate::sim::Status,
}

/// What the robust planner did, for `plan.json`.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct RobustReport {
    /// The ensemble settings.
    pub config: Option<RobustConfig>,
    /// The last verified plan replayed open loop on the members (empty if no plan got that
    /// far).
    pub members: Vec<MemberResult>,
    /// Fraction of those members within tolerance.
    pub fraction_within: f64,
    /// The worst member's final tip error, m.
    pub worst_tip_error_m: f64,
    /// Candidates the ensemble rollouts rejected.
    pub rejected_by_rollouts: usize,
    /// Verified plans the ensemble rejected.
    pub rejected_whole_plans: usize,
    /// Candidates the arrival (funnel) rule rejected although their final tip was within
    /// tolerance.
    pub rejected_by_arrival: usize,
    /// How long the last verified plan's nominal part took to come to rest at p, s.
    pub nominal_dwell_s: f64,
    /// How long that plan waits at p: the longest any member needed to come to rest there
    /// (replaying the plan's controls up to p), s.
    pub dwell_s: f64,
    /// Member rollouts simulated.
    pub member_rollouts: usize,
    /// Per member (in draw order): its parameters, and of the candidates rolled out on
    /// the ensemble, how many landed within tolerance on it. A member that never lands
    /// names a world the uncertainty model allows but no contact phase found serves.
    pub member_rollout_passes: Vec<(Perturbation, usize)>,
    /// Member whole-plan replays simulated.
    pub member_replays: usize,
    /// MuJoCo steps over all member simulations.
    pub member_steps: usize,
}

impl RobustReport {
    /// Keeps the members' results of a whole-plan replay.
    pub fn record<const D: usize>(
        &mut self,
        ensemble: &Ensemble,
        replays: &[crate::sim::Outcome<D>],
        lands: &dyn Fn(&crate::sim::Outcome<D>) -> bool,
    ) {
        self.members = ensemble
            .members
            .iter()
            .zip(replays)
            .enumerate()
            .map(|(i, (m, o))| MemberResult {
                member: i,
                perturbation: m.perturbation,
                tip_error_m: o.tip_error_m,
                base_error_m: o.base_error_m,
                within: lands(o),
                arrival_tip_error_m: o.arrival_tip_error_m,
                status: o.status.clone(),
            })
            .collect();
        self.member_replays += self.members.len();
        self.member_steps += replays.iter().map(|o| o.steps).sum::<usize>();
        let n = self.members.len().max(1) as f64;
        self.fraction_within = self.members.iter().filter(|m| m.within).count() as f64 / n;
        self.worst_tip_error_m = self
            .members
            .iter()
            .map(|m| m.tip_error_m)
            .fold(0.0, f64::max);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with_fraction(pass_fraction: f64) -> RobustConfig {
        RobustConfig {
            pass_fraction,
            ..RobustConfig::default()
        }
    }

    #[test]
    fn the_default_needs_all_but_one_of_four_and_all_of_three_or_fewer() {
        let c = RobustConfig::default();
        assert_eq!(c.pass_fraction, 0.75);
        let needed: Vec<usize> = (0..=8).map(|k| c.needed(k)).collect();
        assert_eq!(needed, vec![0, 1, 2, 3, 3, 4, 5, 6, 6]);
        assert_eq!(c.needed(20), 15);
        assert_eq!(c.needed(64), 48);
    }

    #[test]
    fn a_fraction_of_one_needs_every_member_and_of_zero_none() {
        for k in 0..=64 {
            assert_eq!(with_fraction(1.0).needed(k), k);
            assert_eq!(with_fraction(0.0).needed(k), 0);
        }
    }

    #[test]
    fn fractions_round_up_but_not_past_an_exact_product() {
        let half = with_fraction(0.5);
        assert_eq!(
            (0..=5).map(|k| half.needed(k)).collect::<Vec<_>>(),
            vec![0, 1, 1, 2, 2, 3]
        );
        // 0.07 x 100 is 7.000000000000001 in floating point: still 7, not 8.
        let c = with_fraction(0.07);
        assert!(c.pass_fraction * 100.0 > 7.0);
        assert_eq!(c.needed(100), 7);
        assert_eq!(with_fraction(0.7).needed(10), 7);
        assert_eq!(with_fraction(0.7).needed(11), 8);
        // 0.1 x 3 is 0.30000000000000004: 1 of 3.
        assert_eq!(with_fraction(0.1).needed(3), 1);
        assert_eq!(with_fraction(0.1).needed(30), 3);
        // A tiny fraction still needs one member of any ensemble.
        assert_eq!(with_fraction(0.01).needed(4), 1);
    }
}
