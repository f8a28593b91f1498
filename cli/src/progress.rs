//! How far an evaluation has got, on stderr: indicatif's bar on a terminal; anywhere else (a
//! SLURM job's log, a pipe, `nohup`) a plain line at every tenth of the episodes, with the rate
//! and the time left, so that a batch job's log says how far it got.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Progress over `total` episodes.
#[derive(Debug)]
pub struct EpisodeProgress {
    bar: indicatif::ProgressBar,
    lines: Option<Lines>,
}

#[derive(Debug)]
struct Lines {
    label: String,
    total: usize,
    done: AtomicUsize,
    started: Instant,
}

impl EpisodeProgress {
    /// `show == false`: nothing at all. Otherwise a bar when stderr is a terminal, else lines.
    pub fn new(show: bool, total: usize, label: String) -> Self {
        let terminal = std::io::stderr().is_terminal();
        Self::with_terminal(show, terminal, total, label)
    }

    fn with_terminal(show: bool, terminal: bool, total: usize, label: String) -> Self {
        let bar = if show && terminal {
            indicatif::ProgressBar::new(total as u64)
        } else {
            indicatif::ProgressBar::hidden()
        };
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{msg} [{bar:40}] {pos}/{len} episodes, {per_sec}, eta {eta}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar.set_message(label.clone());
        let lines = (show && !terminal).then(|| Lines {
            label,
            total,
            done: AtomicUsize::new(0),
            started: Instant::now(),
        });
        Self { bar, lines }
    }

    /// One more episode done; a line when it completes another tenth (not on a terminal).
    pub fn inc(&self) {
        self.bar.inc(1);
        if let Some(line) = self.line_after_one_more() {
            eprintln!("{line}");
        }
    }

    /// The line to print for the episode just done, if it completes a tenth.
    fn line_after_one_more(&self) -> Option<String> {
        let l = self.lines.as_ref()?;
        let done = l.done.fetch_add(1, Ordering::Relaxed) + 1;
        let tenth = |n: usize| n * 10 / l.total.max(1);
        if tenth(done) == tenth(done - 1) {
            return None;
        }
        let elapsed_s = l.started.elapsed().as_secs_f64();
        let rate = done as f64 / elapsed_s.max(1e-9);
        let left_s = (l.total - done.min(l.total)) as f64 / rate.max(1e-9);
        Some(format!(
            "{}: {done}/{} episodes ({} %), {rate:.1} episodes/s, {left_s:.0} s left",
            l.label,
            l.total,
            done * 100 / l.total.max(1)
        ))
    }

    /// Clears the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn off_a_terminal_a_line_reports_every_tenth_and_the_end() {
        let p = EpisodeProgress::with_terminal(true, false, 25, "lidar_dwa on francis2023".into());
        let lines: Vec<String> = (0..25).filter_map(|_| p.line_after_one_more()).collect();
        assert_eq!(lines.len(), 10, "{lines:#?}");
        assert!(lines[0].starts_with("lidar_dwa on francis2023: 3/25 episodes (12 %)"), "{}", lines[0]);
        assert!(lines[9].starts_with("lidar_dwa on francis2023: 25/25 episodes (100 %)"), "{}", lines[9]);
        assert!(lines[9].ends_with(" 0 s left"), "{}", lines[9]);
    }

    #[test]
    fn asked_for_none_or_on_a_terminal_no_lines_are_printed() {
        for (show, terminal) in [(false, false), (false, true), (true, true)] {
            let p = EpisodeProgress::with_terminal(show, terminal, 5, "x".into());
            assert!((0..5).all(|_| p.line_after_one_more().is_none()));
        }
    }
}
