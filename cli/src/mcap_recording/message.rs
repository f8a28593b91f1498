//! How the writer turns a message into its bytes: [`ErasedMessage`], behind a `dyn` so that one
//! closure writes every channel, in the channel's [`Encoding`] — straight from a type's
//! `Serialize`, or, for the Foxglove messages, by their own JSON writer ([`Fast`]).

use super::foxglove;

/// How a channel's messages are encoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Encoding {
    Json,
    Cbor,
}

impl Encoding {
    /// MCAP's name for it.
    pub(super) fn name(self) -> &'static str {
        match self {
            Encoding::Json => "json",
            Encoding::Cbor => "cbor",
        }
    }
}

/// Anything serialisable as one message, behind a `dyn` (so one closure writes them all).
pub(super) trait ErasedMessage {
    fn write(&self, encoding: Encoding, out: &mut Vec<u8>) -> Result<(), String>;
}

impl<T: serde::Serialize> ErasedMessage for T {
    fn write(&self, encoding: Encoding, out: &mut Vec<u8>) -> Result<(), String> {
        match encoding {
            Encoding::Json => serde_json::to_writer(out, self).map_err(|e| e.to_string()),
            Encoding::Cbor => ciborium::into_writer(self, out).map_err(|e| e.to_string()),
        }
    }
}

/// A Foxglove message, written by its own JSON writer ([`foxglove::WriteJson`]: the bytes
/// `serde_json` would write, in about half the instructions).
pub(super) struct Fast<T>(pub(super) T);

impl<T: foxglove::WriteJson> ErasedMessage for Fast<T> {
    fn write(&self, encoding: Encoding, out: &mut Vec<u8>) -> Result<(), String> {
        debug_assert_eq!(encoding, Encoding::Json, "the Foxglove channels are JSON");
        self.0.write_json(out);
        Ok(())
    }
}
