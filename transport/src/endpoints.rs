//! Service names and the publisher/subscriber (+ notifier/listener) pairs of each topic.

use iceoryx2::node::Node;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::sample::Sample;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory;
use iceoryx2::service::port_factory::PortFactory as _;

use crate::wire::{Envelope, WirePayload};
use crate::{ipc_err, TransportError};

/// The five topics of a pipeline.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Topic {
    /// Command side → perception (and everyone needing the robot state or scan).
    Observation,
    /// Perception → the rest.
    Perceived,
    /// Forecaster → planners.
    Forecast,
    /// Social planner → kinematic planner.
    Plan,
    /// Kinematic planner → command side.
    Cmd,
}

impl Topic {
    /// The topic a stage of `kind` writes.
    pub fn output_of(kind: socnav_core::StageKind) -> Self {
        match kind {
            socnav_core::StageKind::Perception => Topic::Perceived,
            socnav_core::StageKind::Forecaster => Topic::Forecast,
            socnav_core::StageKind::Social => Topic::Plan,
            socnav_core::StageKind::Kinematic => Topic::Cmd,
        }
    }

    /// The last part of the service name.
    pub fn name(self) -> &'static str {
        match self {
            Topic::Observation => "observation",
            Topic::Perceived => "perceived",
            Topic::Forecast => "forecast",
            Topic::Plan => "plan",
            Topic::Cmd => "cmd",
        }
    }
}

/// `socnav/<scope>/<topic>`: services of different scopes never meet.
pub fn service_name(scope: &str, topic: Topic) -> String {
    format!("socnav/{scope}/{}", topic.name())
}

/// The scope of a pipeline's services: `<name>`, or `<name>/<namespace>` when its
/// `[transport] namespace` is set (two copies of one pipeline running side by side).
pub fn pipeline_scope(cfg: &socnav_core::PipelineConfig) -> String {
    match cfg.transport.namespace.as_str() {
        "" => cfg.pipeline.name.clone(),
        ns => format!("{}/{ns}", cfg.pipeline.name),
    }
}

fn open_data<S: Service, T: WirePayload>(
    node: &Node<S>,
    pipeline: &str,
    topic: Topic,
) -> Result<PortFactory<S, Envelope<T>, ()>, TransportError> {
    let name = service_name(pipeline, topic);
    let service_name: ServiceName = name.as_str().try_into().map_err(|e| ipc_err(&name, e))?;
    node.service_builder(&service_name)
        .publish_subscribe::<Envelope<T>>()
        .max_publishers(2)
        .max_subscribers(8)
        .history_size(1)
        .subscriber_max_buffer_size(2)
        .subscriber_max_borrowed_samples(2)
        .enable_safe_overflow(true)
        .open_or_create()
        .map_err(|e| ipc_err(&format!("opening service {name}"), e))
}

fn open_event<S: Service>(
    node: &Node<S>,
    pipeline: &str,
    topic: Topic,
) -> Result<iceoryx2::service::port_factory::event::PortFactory<S>, TransportError> {
    let name = format!("{}/event", service_name(pipeline, topic));
    let service_name: ServiceName = name.as_str().try_into().map_err(|e| ipc_err(&name, e))?;
    node.service_builder(&service_name)
        .event()
        .max_notifiers(4)
        .max_listeners(8)
        .open_or_create()
        .map_err(|e| ipc_err(&format!("opening event service {name}"), e))
}

/// The writing end of a topic.
pub struct Output<S: Service, T: WirePayload> {
    publisher: Publisher<S, Envelope<T>, ()>,
    notifier: Notifier<S>,
    data: PortFactory<S, Envelope<T>, ()>,
}

impl<S: Service, T: WirePayload> Output<S, T> {
    /// Opens (or creates) the topic for writing.
    pub fn open(node: &Node<S>, pipeline: &str, topic: Topic) -> Result<Self, TransportError> {
        let data = open_data::<S, T>(node, pipeline, topic)?;
        let publisher = data.publisher_builder().create().map_err(|e| ipc_err("creating a publisher", e))?;
        let notifier = open_event(node, pipeline, topic)?
            .notifier_builder()
            .create()
            .map_err(|e| ipc_err("creating a notifier", e))?;
        Ok(Self { publisher, notifier, data })
    }

    /// Subscribers currently connected to this topic.
    pub fn subscribers(&self) -> usize {
        self.data.dynamic_config().number_of_subscribers()
    }

    /// Publishers currently connected to this topic (this one included).
    pub fn publishers(&self) -> usize {
        self.data.dynamic_config().number_of_publishers()
    }

    /// Loans a sample in shared memory, lets `fill` write the envelope in place, sends it and
    /// wakes the readers.
    pub fn publish(&self, fill: impl FnOnce(&mut Envelope<T>)) -> Result<(), TransportError> {
        let sample = self.publisher.loan_uninit().map_err(|e| ipc_err("loaning a sample", e))?;
        let mut sample = sample.write_payload(Envelope::default());
        fill(sample.payload_mut());
        sample.send().map_err(|e| ipc_err("sending", e))?;
        self.notifier.notify().map_err(|e| ipc_err("notifying", e))?;
        Ok(())
    }
}

/// The reading end of a topic, keeping the newest sample (in shared memory, not copied).
pub struct Input<S: Service, T: WirePayload> {
    subscriber: Subscriber<S, Envelope<T>, ()>,
    /// The event listener readers wait on.
    pub listener: Listener<S>,
    latest: std::cell::RefCell<Option<Sample<S, Envelope<T>, ()>>>,
    data: PortFactory<S, Envelope<T>, ()>,
}

impl<S: Service, T: WirePayload> Input<S, T> {
    /// Opens (or creates) the topic for reading.
    pub fn open(node: &Node<S>, pipeline: &str, topic: Topic) -> Result<Self, TransportError> {
        let data = open_data::<S, T>(node, pipeline, topic)?;
        let subscriber =
            data.subscriber_builder().create().map_err(|e| ipc_err("creating a subscriber", e))?;
        let listener = open_event(node, pipeline, topic)?
            .listener_builder()
            .create()
            .map_err(|e| ipc_err("creating a listener", e))?;
        Ok(Self { subscriber, listener, latest: std::cell::RefCell::new(None), data })
    }

    /// Takes everything that arrived, keeping the newest; clears pending wake-ups.
    pub fn drain(&self) -> Result<bool, TransportError> {
        let _ = self.listener.try_wait(|_| {});
        let mut got = false;
        while let Some(sample) = self.subscriber.receive().map_err(|e| ipc_err("receiving", e))? {
            *self.latest.borrow_mut() = Some(sample);
            got = true;
        }
        Ok(got)
    }

    /// Calls `f` with the newest envelope received, if any.
    pub fn with_latest<R>(&self, f: impl FnOnce(&Envelope<T>) -> R) -> Option<R> {
        self.latest.borrow().as_ref().map(|s| f(s.payload()))
    }

    /// The newest envelope received, borrowed (several inputs' can be held at once).
    pub fn latest(&self) -> Option<std::cell::Ref<'_, Envelope<T>>> {
        std::cell::Ref::filter_map(self.latest.borrow(), |s| s.as_ref().map(|s| s.payload())).ok()
    }

    /// `(episode, tick)` of the newest envelope.
    pub fn stamp(&self) -> Option<(u64, u64)> {
        self.with_latest(|e| (e.episode, e.tick))
    }

    /// Forgets the newest envelope.
    pub fn clear(&self) {
        *self.latest.borrow_mut() = None;
    }

    /// Publishers currently connected to this topic.
    pub fn publishers(&self) -> usize {
        self.data.dynamic_config().number_of_publishers()
    }
}
