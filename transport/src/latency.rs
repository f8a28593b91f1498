//! Hop latency of one message between two threads, measured by ping-pong: a thread
//! publishes, a second one answers on another topic, the first waits for the answer;
//! half the round trip is one hop (publish, wake-up, receive). Used by `socnav bench
//! --transport` to compare in-process hand-over with iceoryx2 `local` and `ipc` services.

use std::time::{Duration, Instant};

use iceoryx2::prelude::*;

use crate::endpoints::{Input, Output, Topic};
use crate::wire::WirePayload;
use crate::{ipc_err, TransportError};

/// Latency samples of one hop, ns.
pub type HopSamples = Vec<f64>;

/// Ping-pong `rounds` envelopes of `T` over services of kind `S` (pipeline name `pipeline`).
pub fn iceoryx2_hops<S: Service, T: WirePayload + Send>(
    pipeline: &str,
    rounds: usize,
) -> Result<HopSamples, TransportError> {
    let name = pipeline.to_owned();
    let ready = std::sync::Arc::new(std::sync::Barrier::new(2));
    let ready_b = ready.clone();
    let echo = std::thread::spawn(move || -> Result<(), TransportError> {
        let node = NodeBuilder::new().create::<S>().map_err(|e| ipc_err("node", e))?;
        let input = Input::<S, T>::open(&node, &name, Topic::Observation)?;
        let output = Output::<S, T>::open(&node, &name, Topic::Cmd)?;
        ready_b.wait();
        let mut answered = 0;
        while answered < rounds {
            input.listener.timed_wait(|_| {}, Duration::from_millis(500)).map_err(|e| ipc_err("wait", e))?;
            if input.drain()? {
                let tick = input.stamp().map_or(0, |s| s.1);
                output.publish(|e| e.tick = tick)?;
                answered += 1;
            }
        }
        Ok(())
    });
    let node = NodeBuilder::new().create::<S>().map_err(|e| ipc_err("node", e))?;
    let output = Output::<S, T>::open(&node, pipeline, Topic::Observation)?;
    let input = Input::<S, T>::open(&node, pipeline, Topic::Cmd)?;
    ready.wait();
    // Let both ends see each other.
    std::thread::sleep(Duration::from_millis(50));
    let mut samples = Vec::with_capacity(rounds);
    for tick in 0..rounds as u64 {
        let t = Instant::now();
        output.publish(|e| e.tick = tick)?;
        loop {
            input.drain()?;
            if input.stamp().is_some_and(|s| s.1 == tick) {
                break;
            }
            input.listener.timed_wait(|_| {}, Duration::from_millis(500)).map_err(|e| ipc_err("wait", e))?;
        }
        samples.push(t.elapsed().as_nanos() as f64 / 2.0);
    }
    echo.join().map_err(|_| TransportError::Ipc("echo thread panicked".into()))??;
    Ok(samples)
}
