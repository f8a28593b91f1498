//! [`StageNode`]: one pipeline stage as its own process.
//!
//! A node subscribes to the observation and to every upstream output it needs, waits on
//! their events with a WaitSet (no busy loop), and runs its stage with the same runners as
//! the in-process executor. In lockstep it computes tick *k* once every input it needs is at
//! tick *k*; in real time it computes whenever its immediate upstream input is new, with the
//! latest of the others. An upstream fault is forwarded instead of computing, exactly as the
//! executor skips the later stages. One generic `NodeStage` implementation serves every kind.

use std::time::Duration;

use iceoryx2::node::Node;
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;
use socnav_core::config::TransportMode;
use socnav_core::executor::{run_stage, StageTiming};
use socnav_core::kind::{self, Board, Kind, StageOf};
use socnav_core::{Forecast, LocalPlan, Observation, Perceived, PipelineConfig, Registry, StageKind};

use crate::endpoints::{pipeline_scope, Input, Output, Topic};
use crate::wire::{Envelope, FaultWire, WirePayload};
use crate::{ipc_err, Ipc, TransportError};

/// Why a node's loop ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StageNodeExit {
    /// SIGINT/SIGTERM (or the caller's stop request).
    Terminated,
}

/// A stage of one kind with the topic it writes; what the node runs, whatever the kind.
trait NodeStage<S: Service> {
    fn reset(&mut self);
    /// Computes tick `(episode, tick)` from `inputs` and publishes it (or forwards the first
    /// upstream fault instead of computing, exactly as the executor skips the later stages).
    fn step(
        &mut self,
        inputs: &Inputs<S>,
        timing: &mut StageTiming,
        stamp: (u64, u64),
    ) -> Result<(), TransportError>;
}

struct KindStage<S: Service, K: Kind>
where
    K::Output: WirePayload,
{
    stage: Box<dyn StageOf<K>>,
    out: Output<S, K::Output>,
}

impl<S: Service, K: Kind> NodeStage<S> for KindStage<S, K>
where
    K::Output: WirePayload,
{
    fn reset(&mut self) {
        self.stage.reset();
    }

    fn step(
        &mut self,
        inputs: &Inputs<S>,
        timing: &mut StageTiming,
        (episode, tick): (u64, u64),
    ) -> Result<(), TransportError> {
        let upstream = inputs.upstream_fault();
        let stage = &mut *self.stage;
        self.out.publish(|e| {
            e.episode = episode;
            e.tick = tick;
            if let Some(f) = upstream {
                e.fault = f;
                return;
            }
            // A stage process has no simulator to give privileged access to.
            let result = inputs.with_board(|board| run_stage(stage, timing, board, &mut e.payload));
            if let Some(Err(fault)) = result {
                e.fault = FaultWire::from_fault(&fault);
                K::clear(&mut e.payload);
            }
        })
    }
}

/// Builds the pipeline's stage of kind `K` and opens the topic it writes.
fn open_stage<K: Kind>(
    node: &Node<Ipc>,
    scope: &str,
    cfg: &PipelineConfig,
    registry: &Registry,
) -> Result<Box<dyn NodeStage<Ipc>>, TransportError>
where
    K::Output: WirePayload,
{
    let stage = registry.build::<K>(cfg.stage(K::KIND))?;
    let out = Output::open(node, scope, Topic::output_of(K::KIND))?;
    Ok(Box::new(KindStage { stage, out }))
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

    /// Calls `f` with the board of the newest inputs (`None` while a needed one is missing).
    fn with_board<R>(&self, f: impl FnOnce(&Board<'_>) -> R) -> Option<R> {
        fn newest<S: Service, T: WirePayload>(
            input: &Option<Input<S, T>>,
        ) -> Option<Option<std::cell::Ref<'_, Envelope<T>>>> {
            match input {
                Some(i) => Some(Some(i.latest()?)),
                None => Some(None),
            }
        }
        let obs = self.obs.latest()?;
        let (perceived, forecast, plan) =
            (newest(&self.perceived)?, newest(&self.forecast)?, newest(&self.plan)?);
        let board = Board {
            observation: &obs.payload,
            perceived: perceived.as_deref().map(|e| &e.payload),
            forecast: forecast.as_deref().map(|e| &e.payload),
            plan: plan.as_deref().map(|e| &e.payload),
            simulation: None,
        };
        Some(f(&board))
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
    stage: Box<dyn NodeStage<S>>,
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
            StageKind::Perception => open_stage::<kind::Perception>(&node, p, cfg, registry)?,
            StageKind::Forecaster => open_stage::<kind::Forecaster>(&node, p, cfg, registry)?,
            StageKind::Social => open_stage::<kind::Social>(&node, p, cfg, registry)?,
            StageKind::Kinematic => open_stage::<kind::Kinematic>(&node, p, cfg, registry)?,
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
                if *episode != Some(stamp.0) {
                    stage.reset();
                    *episode = Some(stamp.0);
                }
                stage.step(inputs, timing, stamp)?;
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
