//! Dead-node cleanup: shared-memory resources of processes that crashed (kill -9) are removed
//! so that the next launch can create its services again.

use iceoryx2::prelude::*;

/// Removes the stale resources of every dead iceoryx2 node; returns how many were cleaned.
pub fn cleanup_dead_nodes() -> usize {
    let mut cleaned = 0;
    let _ = Node::<ipc::Service>::list(Config::global_config(), |state| {
        if let NodeState::<ipc::Service>::Dead(view) = state {
            if view.try_remove_stale_resources().is_ok() {
                cleaned += 1;
            }
        }
        CallbackProgression::Continue
    });
    cleaned
}
