//! A panic hook that prints each panic location once.
//!
//! The executor contains a stage's panic and stops the robot for that tick; a stage that panics
//! every tick would otherwise print its message and backtrace every tick (thousands of lines
//! per episode). With this hook the first panic at each source location is printed as Rust
//! prints it, later ones only as a running count at powers of two. The `socnav` binary
//! installs it, and so does every plugin library built with `export_plugin!` (a library has
//! its own copy of the standard library and so its own hook).

use std::collections::HashMap;
use std::sync::{Mutex, Once};

/// Installs the hook once per process (or per plugin library); later calls do nothing.
pub fn install() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let print_in_full = std::panic::take_hook();
        let seen: Mutex<HashMap<String, u64>> = Mutex::new(HashMap::new());
        std::panic::set_hook(Box::new(move |info| {
            let location =
                info.location().map_or_else(|| "an unknown location".to_owned(), |l| l.to_string());
            let count = {
                let mut seen = seen.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
                let n = seen.entry(location.clone()).or_insert(0);
                *n += 1;
                *n
            };
            if count == 1 {
                print_in_full(info);
            } else if count.is_power_of_two() {
                eprintln!("{count} panics so far at {location} (repeats are not printed)");
            }
        }));
    });
}

/// The text of a panic payload (`&str` or `String`), or a generic description.
pub fn panic_message(payload: &Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "panic with a non-string payload".to_owned()
    }
}

#[cfg(test)]
mod tests {
    /// Run in a child process (the test binary re-executed), so the hook does not touch the
    /// other tests' output.
    #[test]
    fn a_panic_repeated_every_tick_is_printed_once_then_counted() {
        if std::env::var_os("SOCNAV_PANIC_LOG_CHILD").is_some() {
            super::install();
            for _ in 0..1000 {
                let _ = std::panic::catch_unwind(|| panic!("stage exploded"));
            }
            return;
        }
        let out = std::process::Command::new(std::env::current_exe().unwrap())
            .args(["--exact", "panic_log::tests::a_panic_repeated_every_tick_is_printed_once_then_counted"])
            .args(["--nocapture", "--test-threads=1"])
            .env("SOCNAV_PANIC_LOG_CHILD", "1")
            .env("RUST_BACKTRACE", "0")
            .output()
            .unwrap();
        assert!(out.status.success());
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(stderr.matches("stage exploded").count(), 1, "{stderr}");
        // One message, then counts at 2, 4, …, 512 for a thousand panics.
        assert_eq!(stderr.matches("panics so far at").count(), 9, "{stderr}");
        assert!(stderr.contains("512 panics so far at core/src/panic_log.rs"), "{stderr}");
    }
}
