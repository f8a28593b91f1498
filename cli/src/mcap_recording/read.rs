//! [`read_mcap`]: the recording back from an MCAP socnav wrote — the header, the lossless
//! frames (CBOR, or JSON in files written before), and each scan's ranges from `/scan`.

use std::path::Path;

use socnav_sim::recording::RecordingHeader;
use socnav_sim::Recording;

use super::foxglove::ns;
use super::{lossless, McapError, FRAME_TOPIC};

/// Reads the recording back from an MCAP socnav wrote (`/socnav/header`, `/socnav/frame`).
pub fn read_mcap(path: &Path) -> Result<Recording, McapError> {
    let err = |m: String| McapError { path: path.display().to_string(), message: m };
    let bytes = std::fs::read(path).map_err(|e| err(e.to_string()))?;
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(err("not an MCAP file (it does not start with MCAP's magic bytes)".into()));
    }
    let mut header: Option<RecordingHeader> = None;
    let mut frames: Vec<socnav_sim::recording::Frame> = Vec::new();
    for message in mcap::MessageStream::new(&bytes).map_err(|e| err(format!("not an MCAP file: {e}")))? {
        let message = message.map_err(|e| err(format!("damaged MCAP: {e}")))?;
        match message.channel.topic.as_str() {
            "/socnav/header" => {
                header = Some(
                    serde_json::from_slice(&message.data).map_err(|e| err(format!("/socnav/header: {e}")))?,
                )
            }
            FRAME_TOPIC => frames.push(
                match message.channel.message_encoding.as_str() {
                    "cbor" => ciborium::from_reader::<lossless::FrameWire, _>(message.data.as_ref())
                        .map_err(|e| e.to_string())
                        .and_then(lossless::FrameWire::into_frame),
                    _ => serde_json::from_slice(&message.data).map_err(|e| e.to_string()),
                }
                .map_err(|e| err(format!("{FRAME_TOPIC}: {e}")))?,
            ),
            // Written right after its frame: the ranges `/socnav/frame` leaves out.
            "/scan" => {
                let ranges: lossless::ScanRanges =
                    serde_json::from_slice(&message.data).map_err(|e| err(format!("/scan: {e}")))?;
                if let Some(frame) = frames.last_mut().filter(|f| ns(f.t_s) == message.log_time) {
                    ranges.fill(frame);
                }
            }
            _ => {}
        }
    }
    let header =
        header.ok_or_else(|| err("no /socnav/header channel: not a recording socnav wrote".into()))?;
    if frames.is_empty() {
        return Err(err("no /socnav/frame messages".into()));
    }
    Ok(Recording { header, frames })
}
