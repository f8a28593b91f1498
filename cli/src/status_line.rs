//! Status lines of the launcher and its processes, each handed to stderr whole.
//!
//! `socnav launch`, its stage nodes and the simulator node share one stderr pipe, and tools
//! (the launch tests, a user's log parser, SLURM's output file) read it line by line.
//! `eprintln!` writes a line piece by piece — one `write` per formatted piece, stderr being
//! unbuffered — so two processes' lines could interleave mid-line: CI once saw
//! `node node mp_stale/social: ready (pid …)` followed by `mp_stale/kinematic: ready (pid …)`,
//! and the kinematic node's ready line was never found. [`say!`](crate::say) formats the line
//! first and writes it with one `write`, which a pipe keeps whole up to `PIPE_BUF` (4 096
//! bytes on Linux).

use std::io::Write;

/// Writes `args` and a newline to `out` as one buffer (one `write` call for a short line).
pub fn write_line(out: &mut impl Write, args: std::fmt::Arguments<'_>) -> std::io::Result<()> {
    let mut line = args.to_string();
    line.push('\n');
    out.write_all(line.as_bytes())
}

/// `eprintln!`, with the line written to stderr in one piece (see [`crate::status_line`]). A
/// status line that cannot be written (stderr closed) is dropped, as `eprintln!` would not.
#[macro_export]
macro_rules! say {
    ($($arg:tt)*) => {{
        let _ = $crate::status_line::write_line(&mut ::std::io::stderr().lock(), format_args!($($arg)*));
    }};
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Counts the `write` calls it receives.
    #[derive(Default)]
    struct Writes {
        calls: usize,
        bytes: Vec<u8>,
    }

    impl Write for Writes {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            self.calls += 1;
            self.bytes.extend_from_slice(buf);
            Ok(buf.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_status_line_reaches_the_pipe_in_one_write_where_formatting_it_there_takes_several() {
        let (pipeline, stage, pid) = ("mp_stale", "kinematic", 21271);
        let mut whole = Writes::default();
        write_line(&mut whole, format_args!("node {pipeline}/{stage}: ready (pid {pid})")).unwrap();
        assert_eq!(whole.calls, 1);
        assert_eq!(whole.bytes, b"node mp_stale/kinematic: ready (pid 21271)\n");
        // What eprintln! does: the formatter writes each piece as it goes.
        let mut pieces = Writes::default();
        writeln!(pieces, "node {pipeline}/{stage}: ready (pid {pid})").unwrap();
        assert!(pieces.calls > 1, "{} writes", pieces.calls);
        assert_eq!(pieces.bytes, whole.bytes);
    }
}
