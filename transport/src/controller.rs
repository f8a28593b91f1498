//! [`RemoteController`]: the command side of a multi-process pipeline — the simulator, or a
//! real-robot adapter. It publishes each observation and returns the command the kinematic
//! stage answers with; when none comes within the watchdog time it returns zero velocity and
//! a watchdog fault, so a dead or stalled stage always stops the robot.

use std::time::{Duration, Instant};

use iceoryx2::node::Node;
use iceoryx2::prelude::*;
use socnav_core::config::{PipelineInfo, TransportMode, TransportSection};
use socnav_core::{FaultKind, Observation, PipelineConfig, StageFault, StageKind, TickReport, VelocityCmd};

use crate::endpoints::{pipeline_scope, Input, Output, Topic};
use crate::{ipc_err, TransportError};

/// The command side's connection to the stage processes.
pub struct RemoteController<S: Service> {
    _node: Node<S>,
    info: PipelineInfo,
    transport: TransportSection,
    obs: Output<S, Observation>,
    cmd: Input<S, VelocityCmd>,
    /// The intermediate outputs, read only to name the stage that stalled when the watchdog
    /// fires.
    perceived: Input<S, socnav_core::Perceived>,
    forecast: Input<S, socnav_core::Forecast>,
    plan: Input<S, socnav_core::LocalPlan>,
    episode: u64,
    tick: u64,
    next_deadline: Option<Instant>,
    /// `[transport] watchdog_ms` in ticks at the pipeline's rate.
    watchdog_ticks: u64,
}

impl<S: Service> RemoteController<S> {
    /// Opens the pipeline's services from the command side.
    pub fn new(cfg: &PipelineConfig) -> Result<Self, TransportError> {
        let scope = pipeline_scope(cfg);
        let name = format!("socnav-{}-command-side", scope.replace('/', "-"));
        let node_name: NodeName = name.as_str().try_into().map_err(|e| ipc_err(&name, e))?;
        let node =
            NodeBuilder::new().name(&node_name).create::<S>().map_err(|e| ipc_err("creating the node", e))?;
        let p = scope.as_str();
        let obs = Output::open(&node, p, Topic::Observation)?;
        if obs.publishers() > 1 {
            return Err(TransportError::Startup(format!(
                "another simulator is already driving pipeline `{}`{} (services socnav/{scope}/…); two command sides would drive each other's robot. Stop it, or give this run its own `[transport] namespace`",
                cfg.pipeline.name,
                if cfg.transport.namespace.is_empty() {
                    String::new()
                } else {
                    format!(" in namespace `{}`", cfg.transport.namespace)
                }
            )));
        }
        Ok(Self {
            obs,
            cmd: Input::open(&node, p, Topic::Cmd)?,
            perceived: Input::open(&node, p, Topic::Perceived)?,
            forecast: Input::open(&node, p, Topic::Forecast)?,
            plan: Input::open(&node, p, Topic::Plan)?,
            _node: node,
            info: cfg.info(),
            transport: cfg.transport.clone(),
            episode: 0,
            tick: 0,
            next_deadline: None,
            watchdog_ticks: cfg.transport.watchdog_ticks(cfg.pipeline.rate_hz),
        })
    }

    /// Waits until the four stages are connected (each subscribes to the observation and the
    /// kinematic stage publishes commands), up to `startup_timeout_s`.
    pub fn wait_for_stages(&self) -> Result<(), TransportError> {
        let deadline = Instant::now() + Duration::from_secs_f64(self.transport.startup_timeout_s);
        loop {
            let (subs, pubs) = (self.obs.subscribers(), self.cmd.publishers());
            if subs >= 4 && pubs >= 1 {
                return Ok(());
            }
            if Instant::now() > deadline {
                return Err(TransportError::Startup(format!(
                    "pipeline {}: only {subs} of 4 stages subscribed to the observation and {pubs} command publisher(s) after {} s; start every stage with `socnav node PIPELINE --stage NAME`",
                    self.info.name, self.transport.startup_timeout_s
                )));
            }
            let _ = self.cmd.listener.timed_wait(|_| {}, Duration::from_millis(20));
        }
    }

    fn watchdog(&self) -> TickReport {
        TickReport {
            cmd: VelocityCmd::ZERO,
            fault: Some(StageFault {
                stage: self.stalled_stage(),
                kind: FaultKind::Watchdog(self.transport.watchdog_ms),
            }),
        }
    }

    /// The first stage, in pipeline order, whose newest output lags behind its upstream's
    /// (the observation for perception): the one that stalled. In lockstep any lag counts; in
    /// real time, where stages normally trail by a tick, half the watchdog's ticks.
    fn stalled_stage(&self) -> StageKind {
        let threshold = match self.transport.mode {
            TransportMode::Lockstep => 1,
            TransportMode::Realtime => self.watchdog_ticks.div_ceil(2),
        };
        let _ = (self.perceived.drain(), self.forecast.drain(), self.plan.drain());
        let mut upstream = (self.episode, self.tick);
        for (kind, stamp) in [
            (StageKind::Perception, self.perceived.stamp()),
            (StageKind::Forecaster, self.forecast.stamp()),
            (StageKind::Social, self.plan.stamp()),
        ] {
            match stamp {
                Some((episode, tick))
                    if episode == upstream.0 && upstream.1.saturating_sub(tick) < threshold =>
                {
                    upstream = (episode, tick);
                }
                _ => return kind,
            }
        }
        StageKind::Kinematic
    }

    fn report_of_latest(&self) -> Option<TickReport> {
        self.cmd.with_latest(|e| TickReport { cmd: e.payload, fault: e.fault.to_fault() })
    }

    fn tick_lockstep(&mut self) -> Result<TickReport, TransportError> {
        let want = (self.episode, self.tick);
        let deadline = Instant::now() + Duration::from_millis(self.transport.watchdog_ms);
        loop {
            self.cmd.drain()?;
            if self.cmd.stamp() == Some(want) {
                return Ok(self.report_of_latest().expect("stamp implies a sample"));
            }
            let now = Instant::now();
            if now >= deadline {
                return Ok(self.watchdog());
            }
            // An interrupted wait (a signal) is a spurious wake-up: the loop re-checks.
            let _ = self.cmd.listener.timed_wait(|_| {}, deadline - now);
        }
    }

    fn tick_realtime(&mut self) -> Result<TickReport, TransportError> {
        let period = Duration::from_secs_f64(self.info.period_s());
        let deadline = *self.next_deadline.get_or_insert_with(|| Instant::now() + period);
        loop {
            self.cmd.drain()?;
            let now = Instant::now();
            if now >= deadline {
                break;
            }
            // An interrupted wait (a signal) is a spurious wake-up: the loop re-checks.
            let _ = self.cmd.listener.timed_wait(|_| {}, deadline - now);
        }
        self.next_deadline = Some(deadline + period);
        // A command is applied only if it was computed from a recent observation: its stamp,
        // not its arrival, must be within the watchdog's time of this tick (a stage that
        // stalled and then caught up must not send what it decided seconds ago).
        let fresh = self.cmd.stamp().is_some_and(|(episode, tick)| {
            episode == self.episode && self.tick.saturating_sub(tick) <= self.watchdog_ticks
        });
        Ok(if fresh { self.report_of_latest().unwrap_or_else(|| self.watchdog()) } else { self.watchdog() })
    }

    /// Publishes `obs` and returns the command for it (or the watchdog's zero).
    pub fn try_tick(&mut self, obs: &Observation) -> Result<TickReport, TransportError> {
        let (episode, tick) = (self.episode, self.tick);
        self.obs.publish(|e| {
            e.episode = episode;
            e.tick = tick;
            e.payload = *obs;
        })?;
        let report = match self.transport.mode {
            TransportMode::Lockstep => self.tick_lockstep(),
            TransportMode::Realtime => self.tick_realtime(),
        };
        self.tick += 1;
        report
    }
}

impl<S: Service> socnav_core::executor::Controller for RemoteController<S> {
    fn info(&self) -> &PipelineInfo {
        &self.info
    }

    fn reset(&mut self) {
        self.episode += 1;
        self.tick = 0;
        self.next_deadline = None;
        self.cmd.clear();
        self.perceived.clear();
        self.forecast.clear();
        self.plan.clear();
    }

    /// The episode's newest forecast and plan, read off their topics (in lockstep, those of
    /// the tick just answered: the stages publish them before the command).
    fn read_outputs(&self, read: &mut dyn FnMut(&socnav_core::Forecast, &socnav_core::LocalPlan)) -> bool {
        let _ = (self.forecast.drain(), self.plan.drain());
        let (Some(forecast), Some(plan)) = (self.forecast.latest(), self.plan.latest()) else {
            return false;
        };
        if forecast.episode != self.episode || plan.episode != self.episode {
            return false;
        }
        read(&forecast.payload, &plan.payload);
        true
    }

    fn tick(&mut self, obs: &Observation) -> TickReport {
        self.try_tick(obs).unwrap_or_else(|e| TickReport {
            cmd: VelocityCmd::ZERO,
            fault: Some(StageFault {
                stage: StageKind::Kinematic,
                kind: FaultKind::Error(socnav_core::StageError::Failed(format!("transport: {e}"))),
            }),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Local;
    use socnav_core::executor::Controller;

    #[test]
    fn a_command_computed_from_an_old_observation_is_not_applied_in_real_time() {
        let text = "[pipeline]\nname = \"t_stale_cmd\"\nrate_hz = 100.0\n\
                    [perception]\nplugin = \"groundtruth\"\n[forecaster]\nplugin = \"static\"\n\
                    [social]\nplugin = \"goal\"\n[kinematic]\nplugin = \"dwa\"\n\
                    [transport]\nmode = \"realtime\"\nwatchdog_ms = 50\n";
        let cfg = PipelineConfig::parse(std::path::Path::new("t.toml"), text).unwrap();
        let mut controller = RemoteController::<Local>::new(&cfg).unwrap();
        let node = NodeBuilder::new().create::<Local>().unwrap();
        let kinematic = Output::<Local, VelocityCmd>::open(&node, "t_stale_cmd", Topic::Cmd).unwrap();
        controller.reset();
        let obs = Observation::default();
        let send = |tick: u64| {
            kinematic
                .publish(|e| {
                    e.episode = 1;
                    e.tick = tick;
                    e.payload = VelocityCmd::unicycle(0.5, 0.0);
                })
                .unwrap()
        };
        // A command for the current tick is applied.
        send(0);
        assert_eq!(controller.tick(&obs).cmd, VelocityCmd::unicycle(0.5, 0.0));
        // Twenty ticks (200 ms) without an answer: the tick-0 command counts for the watchdog's
        // 5 ticks, then zero velocity. Then the stage sends what it computed for tick 1.
        for k in 1..=20 {
            let r = controller.tick(&obs);
            assert_eq!(r.fault.is_some(), k > 5, "tick {k}: {r:?}");
        }
        send(1);
        let late = controller.tick(&obs);
        assert_eq!(late.cmd, VelocityCmd::ZERO, "a command for an observation 200 ms old was applied");
        assert!(matches!(late.fault.unwrap().kind, FaultKind::Watchdog(50)));
        // A fresh one is applied again.
        send(22);
        assert_eq!(controller.tick(&obs).cmd, VelocityCmd::unicycle(0.5, 0.0));
    }
}
