//! The server loop: a REP socket for ROSCO's requests and, optionally, a PULL socket for
//! wake-centre estimates, around a [`Link`].
//!
//! ZeroMQ through the `zmq` crate (bindings to libzmq, built from source by its `zmq-sys`):
//! ROSCO's client *is* libzmq (`zmq_client.c`), so the server speaks the same implementation
//! of ZMTP, with a short-lived REQ peer per exchange, as the reference does.

use std::time::{Duration, Instant};

use crate::link::{Exchange, Link, LinkError};

/// Where to listen and when to stop.
#[derive(Debug, Clone)]
pub struct ServeOptions {
    /// The REP endpoint ROSCO's `ZMQ_CommAddress` connects to, e.g. `tcp://*:5555`.
    pub zmq: String,
    /// The PULL endpoint for `ID,time_s,wake_centre_m` estimates, if any.
    pub estimates: Option<String>,
    /// Stop after this long without any message (s).
    pub timeout_s: f64,
}

/// Why the server stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// Every turbine sent its last call (iStatus −1).
    AllFinished,
    /// No message for `timeout_s`.
    Timeout,
}

/// What the server saw: one exchange on the REP socket, or one message on the PULL socket.
#[derive(Debug, Clone)]
pub enum Event<'a> {
    /// One request and its reply; `handling` is from the request's arrival to the reply's send.
    Exchange {
        /// What the link did.
        exchange: &'a Exchange,
        /// Time from receiving the request to having sent the reply.
        handling: Duration,
    },
    /// One estimate message, taken or refused.
    Estimate(&'a Result<crate::estimate::Estimate, LinkError>),
}

/// A ZeroMQ failure (binding, polling, sending).
#[derive(Debug, thiserror::Error)]
#[error("ZeroMQ {what} {endpoint}: {error}")]
pub struct ServeError {
    /// What was being done.
    pub what: &'static str,
    /// The endpoint.
    pub endpoint: String,
    /// libzmq's error (in the message, so not a `source()`).
    pub error: zmq::Error,
}

/// A bound server: sockets open, not yet serving (so a caller can start its clients).
pub struct Server {
    _context: zmq::Context,
    rep: zmq::Socket,
    pull: Option<zmq::Socket>,
    options: ServeOptions,
}

impl std::fmt::Debug for Server {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Server")
            .field("options", &self.options)
            .finish()
    }
}

impl Server {
    /// Binds the sockets.
    pub fn bind(options: ServeOptions) -> Result<Self, ServeError> {
        let context = zmq::Context::new();
        let err = |what, endpoint: &str| {
            let endpoint = endpoint.to_string();
            move |error| ServeError {
                what,
                endpoint,
                error,
            }
        };
        let rep = context
            .socket(zmq::REP)
            .map_err(err("socket", &options.zmq))?;
        rep.set_linger(0).map_err(err("linger", &options.zmq))?;
        rep.bind(&options.zmq).map_err(err("bind", &options.zmq))?;
        let pull = match &options.estimates {
            Some(endpoint) => {
                let s = context.socket(zmq::PULL).map_err(err("socket", endpoint))?;
                s.set_linger(0).map_err(err("linger", endpoint))?;
                s.bind(endpoint).map_err(err("bind", endpoint))?;
                Some(s)
            }
            None => None,
        };
        Ok(Self {
            _context: context,
            rep,
            pull,
            options,
        })
    }

    /// The REP socket's bound endpoint (resolves `tcp://*:0` to the port chosen).
    pub fn endpoint(&self) -> Option<String> {
        self.rep.get_last_endpoint().ok().and_then(|r| r.ok())
    }

    /// The PULL socket's bound endpoint.
    pub fn estimates_endpoint(&self) -> Option<String> {
        self.pull
            .as_ref()
            .and_then(|s| s.get_last_endpoint().ok().and_then(|r| r.ok()))
    }

    /// Serves until every turbine has sent iStatus −1 or nothing arrived for `timeout_s`;
    /// `on_event` sees every exchange (after its reply is sent) and every estimate.
    pub fn serve(
        &self,
        link: &mut Link,
        mut on_event: impl FnMut(Event<'_>),
    ) -> Result<StopReason, ServeError> {
        let timeout = Duration::from_secs_f64(self.options.timeout_s.clamp(0.0, 1e9));
        let mut last_message = Instant::now();
        let mut buf = vec![0u8; 4096];
        loop {
            if link.all_finished() {
                return Ok(StopReason::AllFinished);
            }
            let left = timeout.saturating_sub(last_message.elapsed());
            if left.is_zero() {
                return Ok(StopReason::Timeout);
            }
            // Poll in slices of at most 100 ms so the timeout is kept whatever happens.
            let wait_ms = left.as_millis().clamp(1, 100) as i64;
            let (rep_ready, pull_ready) = {
                let mut items = vec![self.rep.as_poll_item(zmq::POLLIN)];
                if let Some(p) = &self.pull {
                    items.push(p.as_poll_item(zmq::POLLIN));
                }
                zmq::poll(&mut items, wait_ms).map_err(|error| ServeError {
                    what: "poll",
                    endpoint: self.options.zmq.clone(),
                    error,
                })?;
                (
                    items[0].is_readable(),
                    items.get(1).is_some_and(|i| i.is_readable()),
                )
            };
            if rep_ready {
                let n = self
                    .rep
                    .recv_into(&mut buf, 0)
                    .map_err(|error| ServeError {
                        what: "recv",
                        endpoint: self.options.zmq.clone(),
                        error,
                    })?;
                let arrived = Instant::now();
                // A longer message than the buffer is truncated by libzmq: still answered.
                let exchange = link.on_request(&buf[..n.min(buf.len())]);
                self.rep
                    .send(exchange.reply_bytes.as_bytes(), 0)
                    .map_err(|error| ServeError {
                        what: "send",
                        endpoint: self.options.zmq.clone(),
                        error,
                    })?;
                let handling = arrived.elapsed();
                last_message = Instant::now();
                on_event(Event::Exchange {
                    exchange: &exchange,
                    handling,
                });
            }
            if pull_ready && let Some(pull) = &self.pull {
                while let Ok(n) = pull.recv_into(&mut buf, zmq::DONTWAIT) {
                    let taken = link.on_estimate(&buf[..n.min(buf.len())]);
                    last_message = Instant::now();
                    on_event(Event::Estimate(&taken));
                }
            }
        }
    }
}
