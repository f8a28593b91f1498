//! [`StageNode`]: one pipeline stage as its own process.
//!
//! A node subscribes to the observation and to every upstream output it needs, waits on
//! their events with a WaitSet (no busy loop), and runs its stage with the same runners as
//! the in-process executor. In lockstep it computes tick *k* once every input it needs is at
//! tick *k*; in real time it computes whenever its immediate upstream input is new, with the
//! latest of the others. An upstream fault is forwarded instead of computing, exactly as the
//! executor skips the later stages.

use std::time::Duration;

use iceoryx2::node::Node;
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;
use socnav_core::config::TransportMode;
use socnav_core::executor::{run_forecaster, run_kinematic, run_perception, run_social, StageTiming};
use socnav_core::{
    Forecast, Forecaster, KinematicInput, KinematicPlanner, LocalPlan, Observation, Perceived, Perception,
    PipelineConfig, Registry, SocialInput, SocialPlanner, StageKind, VelocityCmd,
};

use crate::endpoints::{pipeline_scope, Input, Output, Topic};
use crate::wire::{Envelope, FaultWire};
use crate::{ipc_err, Ipc, TransportError};

/// Why a node's loop ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StageNodeExit {
    /// SIGINT/SIGTERM (or the caller's stop request).
    Terminated,
}

enum Stage<S: Service = Ipc> {
    Perception(Box<dyn Perception>, Output<S, Perceived>),
    Forecaster(Box<dyn Forecaster>, Output<S, Forecast>),
    Social(Box<dyn SocialPlanner>, Output<S, LocalPlan>),
    Kinematic(Box<dyn KinematicPlanner>, Output<S, VelocityCmd>),
}

struct Inputs<S: Service> {
    obs: Input<S, Observation>,
    perceived: Option<Input<S, Perceived>>,
    forecast: Option<Input<S, Forecast>>,
    plan: Option<Input<S, LocalPlan>>,
}

impl<S: Service> Inputs<S> {
    fn drain(&self) -> Result<(), TransportError> {
        self.obs.drain()?;
        if let Some(i) = &self.perceived {
            i.drain()?;
        }
        if let Some(i) = &self.forecast {
            i.drain()?;
        }
        if let Some(i) = &self.plan {
            i.drain()?;
        }
        Ok(())
    }

    /// `(episode, tick)` of every needed input, in pipeline order, into `out`; how many, or
    /// `None` while some input has not arrived yet. No allocation: this runs every wake-up.
    fn stamps(&self, out: &mut [(u64, u64); 4]) -> Option<usize> {
        let mut n = 0;
        for stamp in [
            Some(self.obs.stamp()),
            self.perceived.as_ref().map(|i| i.stamp()),
            self.forecast.as_ref().map(|i| i.stamp()),
            self.plan.as_ref().map(|i| i.stamp()),
        ]
        .into_iter()
        .flatten()
        {
            out[n] = stamp?;
            n += 1;
        }
        Some(n)
    }

    /// The first upstream fault, in pipeline order.
    fn upstream_fault(&self) -> Option<FaultWire> {
        let pick = |f: FaultWire| f.is_fault().then_some(f);
        self.perceived
            .as_ref()
            .and_then(|i| i.with_latest(|e| e.fault).and_then(pick))
            .or_else(|| self.forecast.as_ref().and_then(|i| i.with_latest(|e| e.fault).and_then(pick)))
            .or_else(|| self.plan.as_ref().and_then(|i| i.with_latest(|e| e.fault).and_then(pick)))
    }
}

/// One stage of a pipeline, connected to the pipeline's services (inter-process).
pub struct StageNode<S: Service = Ipc> {
    _node: Node<S>,
    kind: StageKind,
    mode: TransportMode,
    max_lag: u64,
    stage: Stage<S>,
    inputs: Inputs<S>,
    timing: StageTiming,
    episode: Option<u64>,
    last: Option<(u64, u64)>,
}

impl StageNode<Ipc> {
    /// Builds the stage `kind` of `cfg` with `registry` and opens its services.
    pub fn new(cfg: &PipelineConfig, registry: &Registry, kind: StageKind) -> Result<Self, TransportError> {
        let scope = pipeline_scope(cfg);
        let name = format!("socnav-{}-{}", scope.replace('/', "-"), kind.table_name());
        let node_name: NodeName = name.as_str().try_into().map_err(|e| ipc_err(&name, e))?;
        let node = NodeBuilder::new()
            .name(&node_name)
            .create::<Ipc>()
            .map_err(|e| ipc_err("creating the node", e))?;
        let p = scope.as_str();
        // Outputs first: once this node subscribes to the observation, its outputs exist.
        let stage = match kind {
            StageKind::Perception => Stage::Perception(
                registry.build_perception(&cfg.perception)?,
                Output::open(&node, p, Topic::Perceived)?,
            ),
            StageKind::Forecaster => Stage::Forecaster(
                registry.build_forecaster(&cfg.forecaster)?,
                Output::open(&node, p, Topic::Forecast)?,
            ),
            StageKind::Social => {
                Stage::Social(registry.build_social(&cfg.social)?, Output::open(&node, p, Topic::Plan)?)
            }
            StageKind::Kinematic => Stage::Kinematic(
                registry.build_kinematic(&cfg.kinematic)?,
                Output::open(&node, p, Topic::Cmd)?,
            ),
        };
        let needs = |k: StageKind| kind > k;
        let inputs = Inputs {
            perceived: needs(StageKind::Perception)
                .then(|| Input::open(&node, p, Topic::Perceived))
                .transpose()?,
            forecast: needs(StageKind::Forecaster)
                .then(|| Input::open(&node, p, Topic::Forecast))
                .transpose()?,
            plan: needs(StageKind::Social).then(|| Input::open(&node, p, Topic::Plan)).transpose()?,
            obs: Input::open(&node, p, Topic::Observation)?,
        };
        Ok(Self {
            _node: node,
            kind,
            mode: cfg.transport.mode,
            max_lag: cfg.transport.watchdog_ticks(cfg.pipeline.rate_hz),
            stage,
            inputs,
            timing: StageTiming::default(),
            episode: None,
            last: None,
        })
    }

    /// The stage kind.
    pub fn kind(&self) -> StageKind {
        self.kind
    }

    /// Timing of the stage calls so far.
    pub fn timing(&self) -> StageTiming {
        self.timing
    }

    /// Serves until SIGINT/SIGTERM or until `stop()` returns true (checked at least every
    /// 200 ms).
    pub fn run(&mut self, stop: impl Fn() -> bool) -> Result<StageNodeExit, TransportError> {
        let Self { _node: _, kind: _, mode, max_lag, stage, inputs, timing, episode, last } = self;
        let waitset = WaitSetBuilder::new().create::<Ipc>().map_err(|e| ipc_err("creating a waitset", e))?;
        let mut guards =
            vec![waitset.attach_notification(&inputs.obs.listener).map_err(|e| ipc_err("attaching", e))?];
        for l in [
            inputs.perceived.as_ref().map(|i| &i.listener),
            inputs.forecast.as_ref().map(|i| &i.listener),
            inputs.plan.as_ref().map(|i| &i.listener),
        ]
        .into_iter()
        .flatten()
        {
            guards.push(waitset.attach_notification(l).map_err(|e| ipc_err("attaching", e))?);
        }
        loop {
            let result = waitset
                .wait_and_process_once_with_timeout(
                    |_| CallbackProgression::Continue,
                    Duration::from_millis(200),
                )
                .map_err(|e| ipc_err("waiting", e))?;
            // `Interrupt` is any interrupted wait (SIGCONT after a stall, for one): keep serving;
            // SIGINT/SIGTERM come back as `TerminationRequest` on the next call.
            if matches!(result, WaitSetRunResult::TerminationRequest) || stop() {
                return Ok(StageNodeExit::Terminated);
            }
            inputs.drain()?;
            while let Some(stamp) = ready(*mode, *max_lag, inputs, *last) {
                step(stage, inputs, timing, episode, stamp)?;
                *last = Some(stamp);
                inputs.drain()?;
            }
        }
    }
}

/// The `(episode, tick)` to compute now, if any.
fn ready<S: Service>(
    mode: TransportMode,
    max_lag: u64,
    inputs: &Inputs<S>,
    last: Option<(u64, u64)>,
) -> Option<(u64, u64)> {
    let mut buffer = [(0, 0); 4];
    let n = inputs.stamps(&mut buffer)?;
    let stamps = &buffer[..n];
    let target = match mode {
        // Every input at the same tick.
        TransportMode::Lockstep => {
            let first = stamps[0];
            stamps.iter().all(|s| *s == first).then_some(first)?
        }
        // The immediate upstream input decides; inputs from another episode or more than
        // `max_lag` ticks behind it are stale, and nothing is computed from them (so a dead
        // upstream stage starves the command side, whose watchdog then stops the robot).
        TransportMode::Realtime => {
            let newest = *stamps.last()?;
            let fresh = stamps.iter().all(|s| s.0 == newest.0 && newest.1.saturating_sub(s.1) <= max_lag);
            if !fresh {
                return None;
            }
            newest
        }
    };
    (Some(target) != last && last.is_none_or(|l| target > l || target.0 != l.0)).then_some(target)
}

fn step<S: Service>(
    stage: &mut Stage<S>,
    inputs: &Inputs<S>,
    timing: &mut StageTiming,
    episode: &mut Option<u64>,
    (ep, tick): (u64, u64),
) -> Result<(), TransportError> {
    if *episode != Some(ep) {
        match stage {
            Stage::Perception(s, _) => s.reset(),
            Stage::Forecaster(s, _) => s.reset(),
            Stage::Social(s, _) => s.reset(),
            Stage::Kinematic(s, _) => s.reset(),
        }
        *episode = Some(ep);
    }
    let upstream = inputs.upstream_fault();
    fn stamp<T: crate::wire::WirePayload>(e: &mut Envelope<T>, ep: u64, tick: u64) {
        e.episode = ep;
        e.tick = tick;
    }
    let obs = &inputs.obs;
    match stage {
        Stage::Perception(s, out) => out.publish(|e| {
            stamp(e, ep, tick);
            obs.with_latest(|o| {
                if let Err(f) = run_perception(&mut **s, timing, &o.payload, &mut e.payload) {
                    e.fault = FaultWire::from_fault(&f);
                }
            });
        }),
        Stage::Forecaster(s, out) => out.publish(|e| {
            stamp(e, ep, tick);
            if let Some(f) = upstream {
                e.fault = f;
                return;
            }
            let per = inputs.perceived.as_ref().expect("forecaster reads perceived");
            obs.with_latest(|o| {
                per.with_latest(|p| {
                    if let Err(f) =
                        run_forecaster(&mut **s, timing, &o.payload.robot, &p.payload.tracks, &mut e.payload)
                    {
                        e.fault = FaultWire::from_fault(&f);
                    }
                })
            });
        }),
        Stage::Social(s, out) => out.publish(|e| {
            stamp(e, ep, tick);
            if let Some(f) = upstream {
                e.fault = f;
                return;
            }
            let (per, fc) = (
                inputs.perceived.as_ref().expect("reads perceived"),
                inputs.forecast.as_ref().expect("reads forecast"),
            );
            obs.with_latest(|o| {
                per.with_latest(|p| {
                    fc.with_latest(|f| {
                        // A stage process has no simulator to give privileged access to.
                        let input = SocialInput::new(
                            &o.payload.robot,
                            &p.payload.tracks,
                            &f.payload,
                            &p.payload.image,
                        );
                        if let Err(fault) = run_social(&mut **s, timing, &input, &mut e.payload) {
                            e.fault = FaultWire::from_fault(&fault);
                        }
                    })
                })
            });
        }),
        Stage::Kinematic(s, out) => out.publish(|e| {
            stamp(e, ep, tick);
            if let Some(f) = upstream {
                e.fault = f;
                e.payload = VelocityCmd::ZERO;
                return;
            }
            let per = inputs.perceived.as_ref().expect("reads perceived");
            let fc = inputs.forecast.as_ref().expect("reads forecast");
            let plan = inputs.plan.as_ref().expect("reads plan");
            obs.with_latest(|o| {
                per.with_latest(|p| {
                    fc.with_latest(|f| {
                        plan.with_latest(|l| {
                            let input = KinematicInput {
                                robot: &o.payload.robot,
                                plan: &l.payload,
                                tracks: &p.payload.tracks,
                                forecast: &f.payload,
                                image: &p.payload.image,
                                scan: &o.payload.scan,
                            };
                            if let Err(fault) = run_kinematic(&mut **s, timing, &input, &mut e.payload) {
                                e.fault = FaultWire::from_fault(&fault);
                                e.payload = VelocityCmd::ZERO;
                            }
                        })
                    })
                })
            });
        }),
    }
}
