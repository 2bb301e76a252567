//! Job arrays: `--shard I/N` runs the trials (seeds) of index i with i mod N = I, and each
//! shard's JSON records which shard it is and the whole run's parameters, so that `merge`
//! can check that its shards belong together.
use crate::planner::Method;
use serde::{Deserialize, Serialize};

/// The most shards a run may be cut into.
pub const MAX_SHARDS: usize = 100_000;

/// One slice of a run: shard `index` (0-based) of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which shard, 0..count.
    pub index: usize,
    /// Shards in the run.
    pub count: usize,
}

impl Shard {
    /// Parses `I/N` (0 <= I < N <= [`MAX_SHARDS`]).
    pub fn parse(s: &str) -> Result<Shard, String> {
        let bad = || {
            format!(
                "expected I/N, shard I of N counted from 0 (0 <= I < N <= {MAX_SHARDS}, e.g. 0/3, 1/3, 2/3), got {s:?}"
            )
        };
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || count > MAX_SHARDS || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// The whole run as one shard.
    pub fn whole() -> Shard {
        Shard { index: 0, count: 1 }
    }

    /// The footer under a shard's table: which of the run's `runs` `what`s (`trial`,
    /// `seed`) `per` (per method and scene, per scene and mode) from `seed` it ran, on
    /// `threads`.
    pub fn footer(&self, runs: usize, what: &str, per: &str, seed: u64, threads: usize) -> String {
        let ran = self.seeds(runs, seed).len();
        format!(
            "shard {self} of a run of {} {per}, {}: the {ran} of index i (from 0) with i mod {} = {}, {}\n",
            crate::app::words::count(runs, what),
            seed_range(seed, runs),
            self.count,
            self.index,
            crate::app::words::count(threads, "thread")
        )
    }

    /// The seeds of this shard among the run's `runs` seeds from `seed`: seed + i for
    /// every i < runs with i mod count = index, in order. The run must fit in u64
    /// ([`last_seed`]); seeds past 2^64 - 1 are left out, never wrapped.
    pub fn seeds(&self, runs: usize, seed: u64) -> Vec<u64> {
        (0..runs as u64)
            .filter(|i| *i % self.count as u64 == self.index as u64)
            .map_while(|i| seed.checked_add(i))
            .collect()
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// The last seed of a run of `runs` (at least 1) seeds from `first`: `first + runs - 1`,
/// or None if that passes the largest seed, 2^64 - 1 ([`check_seeds`] says so in words).
pub fn last_seed(first: u64, runs: usize) -> Option<u64> {
    first.checked_add((runs as u64).saturating_sub(1))
}

/// The seeds of a run of `runs` from `first`: `seed 7` for one, `seeds 7..9` for more.
pub fn seed_range(first: u64, runs: usize) -> String {
    match last_seed(first, runs) {
        Some(last) if last == first => format!("seed {first}"),
        Some(last) => format!("seeds {first}..{last}"),
        None => format!("seeds {first}..{}", u64::MAX),
    }
}

/// Checks that a run of `runs` seeds from `first` fits below 2^64: seeds are never
/// wrapped round to 0. `seed_name` and `runs_name` name the two options as the caller
/// spells them (`--seed` and `--trials` on the command line, `seed` and `trials` in
/// Python). Returns the last seed.
pub fn check_seeds(
    first: u64,
    runs: usize,
    seed_name: &str,
    runs_name: &str,
) -> Result<u64, String> {
    last_seed(first, runs).ok_or_else(|| {
        format!(
            "{seed_name} {first} with {runs_name} {runs} runs past the largest seed, {} (2^64 - 1); give {seed_name} at most {}",
            u64::MAX,
            u64::MAX - (runs as u64 - 1)
        )
    })
}

/// What a sharded run is: the same for all its shards.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunInfo {
    /// `bench` or `robustness`.
    pub command: String,
    /// The scenes, as each report names them, in order.
    pub scenes: Vec<String>,
    /// The methods, in order (`robustness`: underactuated).
    pub methods: Vec<Method>,
    /// Trials per method and scene (`bench --trials`) or seeds per scene (`robustness
    /// --seeds`) of the whole run.
    pub runs: usize,
    /// The first seed (`--seed`).
    pub seed: u64,
    /// Every option that shapes the plans (not `--threads`: plans do not depend on it).
    pub options: serde_json::Value,
}

/// The record of a shard in its JSON: which shard, of which run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardInfo {
    /// Which shard.
    #[serde(flatten)]
    pub shard: Shard,
    /// This shard's rollout threads (shards may differ; plans do not depend on it).
    pub threads: usize,
    /// The whole run.
    pub run: RunInfo,
}

/// The first difference between two runs' parameters, named, or None if they are one run.
pub fn difference(a: &RunInfo, b: &RunInfo) -> Option<String> {
    if a.command != b.command {
        return Some(format!("command {} vs {}", b.command, a.command));
    }
    if a.scenes != b.scenes {
        return Some(format!(
            "scenes {} vs {}",
            b.scenes.join(", "),
            a.scenes.join(", ")
        ));
    }
    if a.methods != b.methods {
        return Some(format!("methods {:?} vs {:?}", b.methods, a.methods));
    }
    if a.runs != b.runs {
        let flag = if a.command == "robustness" {
            "--seeds"
        } else {
            "--trials"
        };
        return Some(format!("{flag} {} vs {}", b.runs, a.runs));
    }
    if a.seed != b.seed {
        return Some(format!("--seed {} vs {}", b.seed, a.seed));
    }
    let (Some(x), Some(y)) = (a.options.as_object(), b.options.as_object()) else {
        return (a.options != b.options).then(|| "options differ".to_string());
    };
    x.keys()
        .chain(y.keys())
        .find(|k| x.get(*k) != y.get(*k))
        .map(|k| {
            let show = |v: Option<&serde_json::Value>| v.map_or("none".into(), |v| v.to_string());
            format!(
                "--{} {} vs {}",
                k.replace('_', "-"),
                show(y.get(k)),
                show(x.get(k))
            )
        })
}

#[cfg(test)]
mod tests {
    use super::Shard;

    #[test]
    fn shards_parse_and_cover_the_run_once() {
        assert_eq!(Shard::parse("1/3"), Ok(Shard { index: 1, count: 3 }));
        for bad in ["3/3", "0/0", "-1/3", "1", "a/b", "1/3/4", ""] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        let mut all: Vec<u64> = (0..3)
            .flat_map(|i| Shard { index: i, count: 3 }.seeds(7, 10))
            .collect();
        all.sort();
        assert_eq!(all, (10..17).collect::<Vec<_>>());
    }
}
