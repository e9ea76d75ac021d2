//! A client that behaves as ROSCO's `zmq_client.c` does, for tests and for driving a server
//! without OpenFAST: per exchange a new context and REQ socket, the request sent as the whole
//! 357-byte NUL-padded buffer, the reply received into a 357-byte buffer, the socket closed.

use crate::wire::{CLIENT_BUFFER_BYTES, Reply, Request, WireError};

/// Why an exchange failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ClientError {
    /// libzmq refused.
    #[error("ZeroMQ {what}: {error}")]
    Zmq {
        /// What was being done.
        what: &'static str,
        /// libzmq's error (in the message, so not a `source()`).
        error: zmq::Error,
    },
    /// The reply could not be read.
    #[error("reply: {0}")]
    Reply(WireError),
}

// The wire error is in the message above, so it is not also the `source()`.
impl From<WireError> for ClientError {
    fn from(e: WireError) -> Self {
        Self::Reply(e)
    }
}

/// One exchange with the server at `endpoint`, as ROSCO makes it; `timeout_ms` bounds the
/// wait for the reply (ROSCO's own client waits forever). Returns the reply and its raw bytes.
pub fn exchange(
    endpoint: &str,
    request: &Request,
    timeout_ms: i32,
) -> Result<(Reply, Vec<u8>), ClientError> {
    let zmq_err = |what| move |error| ClientError::Zmq { what, error };
    let context = zmq::Context::new();
    let req = context.socket(zmq::REQ).map_err(zmq_err("socket"))?;
    req.set_linger(0).map_err(zmq_err("linger"))?;
    req.set_rcvtimeo(timeout_ms).map_err(zmq_err("rcvtimeo"))?;
    req.connect(endpoint).map_err(zmq_err("connect"))?;
    req.send(request.to_client_bytes(), 0)
        .map_err(zmq_err("send"))?;
    let mut buf = [0u8; CLIENT_BUFFER_BYTES];
    let n = req.recv_into(&mut buf, 0).map_err(zmq_err("recv"))?;
    let raw = buf[..n.min(CLIENT_BUFFER_BYTES)].to_vec();
    Ok((Reply::parse(&raw)?, raw))
}
