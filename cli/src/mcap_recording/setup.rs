//! What every MCAP file is written with, made once per process: the writer's options and the
//! schemas' text; and the file itself, created so that closing it does not wait on ext4.

use std::collections::BTreeMap;
use std::path::Path;

use super::foxglove::schema;
use super::{CHANNELS, ZSTD_LEVEL};

/// Each schema written, by name, as the bytes that go into a file: printed once per process
/// (an evaluation writing an MCAP per episode would otherwise build and print every schema
/// for each file).
pub(super) fn schema_texts() -> &'static BTreeMap<&'static str, Vec<u8>> {
    static TEXTS: std::sync::OnceLock<BTreeMap<&'static str, Vec<u8>>> = std::sync::OnceLock::new();
    TEXTS.get_or_init(|| {
        let names = CHANNELS.iter().map(|(_, name)| *name).chain(["foxglove.PosesInFrame"]);
        names.map(|name| (name, serde_json::to_vec(&schema(name)).expect("a JSON value prints"))).collect()
    })
}

/// The writer's options but the compression, made once per process: `WriteOptions::new` reads
/// the machine's physical cores (for zstd's threads, which are not used here) from the system
/// each time.
pub(super) fn write_options() -> mcap::WriteOptions {
    static OPTIONS: std::sync::OnceLock<mcap::WriteOptions> = std::sync::OnceLock::new();
    OPTIONS
        .get_or_init(|| {
            mcap::WriteOptions::new()
                .compression_level(ZSTD_LEVEL)
                // In the calling thread: `socnav eval` already keeps every core busy with
                // episodes, and zstd's worker threads (one per core by default) would only
                // compete with them.
                .compression_threads(0)
                .profile("")
        })
        .clone()
}

/// `path` created empty: an existing file is removed first rather than truncated. On ext4 (with
/// its default `auto_da_alloc`) closing a file that was truncated to nothing and written again
/// starts writing its data out at once, in the closing thread — what `socnav eval --record-dir`
/// into the folder of an earlier run would pay for every episode. A file that cannot be
/// removed (a folder that is not writable) is truncated as before.
pub(super) fn create_replacing(path: &Path) -> std::io::Result<std::fs::File> {
    let _ = std::fs::remove_file(path);
    std::fs::File::create(path)
}
