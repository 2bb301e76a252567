//! The random streams of a plan: one a purpose, each derived from the seed, so that no use
//! of randomness shifts another's draws.
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// An RNG stream of its own for each use, derived from the seed.
pub(super) fn stream(seed: u64, id: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(id);
    r
}

/// The pseudo-goal sampler's stream.
pub(super) const SAMPLER_STREAM: u64 = 1;
/// The RRT's stream.
pub(super) const RRT_STREAM: u64 = 2;
/// The ensemble draw's stream.
pub(super) const ENSEMBLE_STREAM: u64 = 3;
/// The peers' stream (sampling MPC, CEM, kinodynamic RRT / SST).
pub(super) const PEER_STREAM: u64 = 4;
