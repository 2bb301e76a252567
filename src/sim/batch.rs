//! Batches of rollouts over the worker pool, one `Data` per worker over the shared `Model`,
//! results stored by candidate index (the same at any thread count); a batch can stop at
//! its first accepted candidate and run other work beside candidate 0.
use super::deadline::Deadline;
use super::outcome::Outcome;
use super::pool;
use super::rollout::{rollout_cancellable, Candidate, Hooks, RolloutParams};
use crate::mujoco::{self, Data};
use crate::world::scene::Scene;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

/// A candidate whose tip arrives more than this many tolerances from the goal is unlikely to
/// pass, so work beside it that is of use only if it passes stops. It decides nothing:
/// the candidate's outcome is still its whole rollout's. Over the first batches of 20
/// seeds, 9 of 78 accepted pendulum rollouts and 2 of 31 UR5 ones arrived farther than
/// this; 82 of 82 and 126 of 129 rejected ones did.
pub const HOPELESS_ARRIVAL: f64 = 2.0;

/// Rolls out every candidate over `threads` workers, each with its own `Data` (stopping
/// each at `deadline`, if given). The result has one outcome per candidate, in candidate
/// order.
pub fn rollout_batch<const D: usize>(
    scene: &Scene<D>,
    candidates: &[Candidate<D>],
    params: &RolloutParams,
    threads: usize,
    deadline: Deadline,
) -> mujoco::Result<Vec<Outcome<D>>> {
    let out = rollout_batch_until(scene, candidates, params, threads, deadline, &|_| false)?;
    Ok(out
        .into_iter()
        .map(|o| o.expect("nothing is accepted, so nothing is cut"))
        .collect())
}

/// Like [`rollout_batch`], but stops the batch at its first accepted candidate: once
/// candidate i is accepted and every lower index has finished, higher indices are not
/// started, and any that ran are dropped. The result is `Some` for exactly the indices up
/// to that first accepted one (all of them if none is accepted), whatever the thread count:
/// workers take candidates in index order and the cut is decided on the finished prefix.
pub fn rollout_batch_until<const D: usize>(
    scene: &Scene<D>,
    candidates: &[Candidate<D>],
    params: &RolloutParams,
    threads: usize,
    deadline: Deadline,
    accept: &(dyn Fn(&Outcome<D>) -> bool + Sync),
) -> mujoco::Result<Vec<Option<Outcome<D>>>> {
    let none: Option<&Beside<'_, ()>> = None;
    let (out, _) =
        rollout_batch_beside(scene, candidates, params, threads, deadline, accept, none)?;
    Ok(out)
}

/// What work beside a batch's first rollout can poll: whether it is no longer worth doing
/// (candidate 0 rejected, or looking hopeless), and whether it is of no use at all
/// (candidate 0 rejected).
pub struct Signals<'a> {
    /// Candidate 0 was rejected or looks hopeless ([`HOPELESS_ARRIVAL`]).
    pub cancelled: &'a (dyn Fn() -> bool + Sync),
    /// Candidate 0 was rejected.
    pub rejected: &'a (dyn Fn() -> bool + Sync),
}

/// Work run beside a batch's first rollout, given the [`Signals`] to poll.
pub type Beside<'a, B> = dyn Fn(&Signals<'_>) -> B + Sync + 'a;

/// [`rollout_batch_until`], with `beside` run next to candidate 0's rollout (on another
/// worker, if there is one): work that is of use only if candidate 0 is accepted, such as
/// its whole-plan simulation. `beside` gets [`Signals`] to poll; its result is returned if
/// it ran. Once candidate 0 is accepted no later candidate starts: the batch ends with
/// `beside`, and their outcomes would be dropped. The outcomes are the same as
/// [`rollout_batch_until`]'s at any thread count.
pub fn rollout_batch_beside<const D: usize, B: Send>(
    scene: &Scene<D>,
    candidates: &[Candidate<D>],
    params: &RolloutParams,
    threads: usize,
    deadline: Deadline,
    accept: &(dyn Fn(&Outcome<D>) -> bool + Sync),
    beside: Option<&Beside<'_, B>>,
) -> mujoco::Result<(Vec<Option<Outcome<D>>>, Option<B>)> {
    let n = candidates.len();
    // Jobs: candidate 0, then `beside` (if any), then candidates 1.. .
    let extra = usize::from(beside.is_some() && n > 0);
    let candidate = |job: usize| if job == 0 { 0 } else { job - extra };
    let give_up_beside = AtomicBool::new(false);
    let (zero_rejected, zero_accepted) = (AtomicBool::new(false), AtomicBool::new(false));
    let made = Mutex::new(None);
    // Candidate 0's verdict, for the work beside it and the candidates after it.
    let decided = |accepted: bool| {
        let flag = if accepted {
            &zero_accepted
        } else {
            &zero_rejected
        };
        flag.store(true, Ordering::SeqCst);
        if !accepted {
            give_up_beside.store(true, Ordering::SeqCst);
        }
    };
    let out = pool::map_until_with(
        n + extra,
        threads,
        // Each worker makes its Data on its first rollout and reuses it.
        || None,
        |data: &mut Option<Data>, job, cut| {
            if job == 1 && extra == 1 {
                let beside = beside.expect("a job for it");
                let cancelled = || give_up_beside.load(Ordering::SeqCst) || cut.passed();
                let rejected = || zero_rejected.load(Ordering::SeqCst) || cut.passed();
                let _span = tracing::info_span!("beside").entered();
                return Job::Beside(beside(&Signals {
                    cancelled: &cancelled,
                    rejected: &rejected,
                }));
            }
            if extra == 1 && job > 1 && zero_accepted.load(Ordering::SeqCst) {
                return Job::Skipped;
            }
            if data.is_none() {
                match Data::new(&scene.model) {
                    Ok(d) => *data = Some(d),
                    Err(e) => {
                        *made.lock().unwrap_or_else(|e| e.into_inner()) = Some(e);
                        return Job::Rollout(None);
                    }
                }
            }
            let data = data.as_mut().expect("made above");
            let passed = || cut.passed();
            let give_up = |arrival: f64| {
                if arrival > HOPELESS_ARRIVAL * scene.tolerance_m {
                    give_up_beside.store(true, Ordering::SeqCst);
                }
            };
            let hooks = Hooks {
                cancel: Some(&passed),
                on_arrival: (job == 0 && extra == 1).then_some(&give_up),
            };
            let c = &candidates[candidate(job)];
            let _span = tracing::info_span!("rollout", candidate = candidate(job)).entered();
            let o = rollout_cancellable(scene, data, c, params, deadline, hooks);
            if job == 0 {
                decided(accept(&o));
            }
            Job::Rollout(Some(o))
        },
        |prefix: &[Job<D, B>]| match prefix.last() {
            // Candidate 0 accepted stops the batch once `beside` is done too.
            Some(Job::Rollout(Some(o))) => accept(o) && (prefix.len() > 1 || extra == 0),
            Some(Job::Beside(_)) => matches!(&prefix[0], Job::Rollout(Some(o)) if accept(o)),
            // A worker without a Data stops the batch; the error is returned below.
            Some(Job::Rollout(None)) | None => true,
            // Never in a finished prefix: the batch stops with `beside`, before it.
            Some(Job::Skipped) => true,
        },
    );
    if let Some(e) = made.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(e);
    }
    Ok(split(out, n))
}

/// A batch's jobs: a candidate's rollout (None: no Data for it), the work beside candidate
/// 0, or a candidate not rolled out because candidate 0 was accepted.
enum Job<const D: usize, B> {
    Rollout(Option<Outcome<D>>),
    Beside(B),
    Skipped,
}

/// The `n` candidates' outcomes in order, and the work beside's result.
fn split<const D: usize, B>(
    jobs: Vec<Option<Job<D, B>>>,
    n: usize,
) -> (Vec<Option<Outcome<D>>>, Option<B>) {
    let (mut outcomes, mut side) = (Vec::with_capacity(n), None);
    for job in jobs {
        match job {
            Some(Job::Rollout(o)) => outcomes.push(o),
            Some(Job::Beside(b)) => side = Some(b),
            Some(Job::Skipped) | None => outcomes.push(None),
        }
    }
    // A cut beside job leaves one slot too many.
    outcomes.truncate(n);
    (outcomes, side)
}
