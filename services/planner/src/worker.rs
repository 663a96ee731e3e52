//! The planning worker: one thread that plans the requests the loop hands it over a
//! `crossbeam` channel and hands the results back, so that the loop stays responsive
//! (answers busy / cancel requests, streams, shuts down at once) while a plan — up to
//! seconds — is computed. No IPC.

use std::thread::JoinHandle;
use std::time::Instant;

use crossbeam::channel::{Receiver, Sender, TryRecvError, TrySendError, bounded};
use edm_plan::Plan;

use crate::planning::{PlanFailure, Planner};
use crate::request::PlanSpec;

/// A finished plan.
#[derive(Debug)]
pub struct Done {
    pub spec: PlanSpec,
    pub outcome: Result<Plan, PlanFailure>,
    /// Time spent planning (ms).
    pub ms: f64,
}

/// Why the worker cannot take or return work.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum WorkerError {
    #[error("the planning worker thread could not be started")]
    Spawn,
    #[error("the planning worker is already planning")]
    Busy,
    #[error("the planning worker stopped (it panicked)")]
    Gone,
}

/// The loop's end of the worker.
#[derive(Debug)]
pub struct Worker {
    jobs: Sender<PlanSpec>,
    done: Receiver<Done>,
    /// Never joined: at shutdown a plan may still be running; the process ends without
    /// waiting for it (the worker holds no IPC resource).
    _thread: JoinHandle<()>,
}

impl Worker {
    /// Starts the worker thread planning with `planner`.
    pub fn start(planner: Planner) -> Result<Worker, WorkerError> {
        let (jobs, job_rx) = bounded::<PlanSpec>(1);
        let (done_tx, done) = bounded::<Done>(1);
        let thread = std::thread::Builder::new()
            .name("edm-planner-worker".into())
            .spawn(move || {
                // Ends when the loop drops its sender (or its receiver).
                while let Ok(spec) = job_rx.recv() {
                    let started = Instant::now();
                    let outcome = planner.plan(&spec);
                    let ms = started.elapsed().as_secs_f64() * 1e3;
                    if done_tx.send(Done { spec, outcome, ms }).is_err() {
                        break;
                    }
                }
            })
            .map_err(|_| WorkerError::Spawn)?;
        Ok(Worker {
            jobs,
            done,
            _thread: thread,
        })
    }

    /// Hands `spec` to the worker (the loop hands one at a time: wait for its [`Done`]).
    pub fn submit(&self, spec: PlanSpec) -> Result<(), WorkerError> {
        self.jobs.try_send(spec).map_err(|e| match e {
            TrySendError::Full(_) => WorkerError::Busy,
            TrySendError::Disconnected(_) => WorkerError::Gone,
        })
    }

    /// The finished plan, if there is one.
    pub fn try_done(&self) -> Result<Option<Done>, WorkerError> {
        match self.done.try_recv() {
            Ok(d) => Ok(Some(d)),
            Err(TryRecvError::Empty) => Ok(None),
            Err(TryRecvError::Disconnected) => Err(WorkerError::Gone),
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use edm_plan::{BaseMode, DurationSpec, Goal, Method, PlanProblem, Profile, TimingLaw};

    #[test]
    fn the_worker_plans_what_it_is_handed_and_hands_the_result_back() {
        let model = edm_testkit::shipped_model("table2_three_link");
        let planner = Planner::new(model);
        let worker = Worker::start(planner.clone()).unwrap();
        let spec = PlanSpec {
            request_id: 5,
            problem: PlanProblem {
                method: Method::Straight,
                from: vec![0.3, 1.0, 0.8],
                goal: Goal::Joints(vec![0.5, 0.5, 0.5]),
                ee_frame: None,
                base: BaseMode::Held,
                profile: Profile::HalfSine,
                timing: TimingLaw::Profile,
                duration: DurationSpec::Seconds(1.0),
                sample_period_s: 0.01,
            },
            rate_hz: 100.0,
            stream: false,
        };
        worker.submit(spec.clone()).unwrap();
        let done = loop {
            if let Some(d) = worker.try_done().unwrap() {
                break d;
            }
            std::thread::yield_now();
        };
        assert_eq!(done.spec, spec);
        // The same trajectory as planning on this thread.
        let here = planner.plan(&spec).unwrap();
        assert_eq!(done.outcome.unwrap(), here);
    }
}
