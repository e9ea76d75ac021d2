//! The server loop: a REP socket for ROSCO's requests and, optionally, PULL sockets for
//! wake-centre estimates and for raw lidar scans, around a [`Link`].
//!
//! ZeroMQ through the `zmq` crate (bindings to libzmq, built from source by its `zmq-sys`):
//! ROSCO's client *is* libzmq (`zmq_client.c`), so the server speaks the same implementation
//! of ZMTP, with a short-lived REQ peer per exchange, as the reference does.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use crate::link::{Exchange, Link, LinkError};

/// Where to listen and when to stop.
#[derive(Debug, Clone)]
pub struct ServeOptions {
    /// The REP endpoint ROSCO's `ZMQ_CommAddress` connects to, e.g. `tcp://*:5555`.
    pub zmq: String,
    /// The PULL endpoint for `ID,time_s,wake_centre_m` estimates, if any.
    pub estimates: Option<String>,
    /// The PULL endpoint for raw lidar scans ([`crate::scan`]), if any; the link must have
    /// scan estimators ([`Link::with_scans`]).
    pub scans: Option<String>,
    /// Stop after this long without any message (s).
    pub timeout_s: f64,
    /// Stop once this is set (checked at least every 100 ms), e.g. by a signal handler.
    pub stop: Option<Arc<AtomicBool>>,
}

/// The largest frame any socket takes (`ZMQ_MAXMSGSIZE`, bytes). ROSCO's request is 357, a
/// scan at most [`crate::scan::MAX_SCAN_BYTES`]; libzmq closes the connection of a peer that
/// sends a larger frame, without a reply (ROSCO's client would wait for ever, but its requests
/// never come near it).
pub const MAX_FRAME_BYTES: i64 = 64 * 1024;

/// Why the server stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// Every turbine sent its last call (iStatus −1).
    AllFinished,
    /// No message for `timeout_s`.
    Timeout,
    /// [`ServeOptions::stop`] was set.
    Stopped,
}

/// What the server saw: one exchange on the REP socket, or one message on a PULL socket.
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
    /// One scan message, estimated or refused.
    Scan(&'a Result<crate::scan::ScanOutcome, LinkError>),
}

/// A ZeroMQ failure: binding, or libzmq's own failure to poll, receive or send.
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
    scans: Option<zmq::Socket>,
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
        rep.set_maxmsgsize(MAX_FRAME_BYTES)
            .map_err(err("maxmsgsize", &options.zmq))?;
        rep.bind(&options.zmq).map_err(err("bind", &options.zmq))?;
        let bind_pull = |endpoint: &Option<String>| match endpoint {
            Some(endpoint) => {
                let s = context.socket(zmq::PULL).map_err(err("socket", endpoint))?;
                s.set_linger(0).map_err(err("linger", endpoint))?;
                s.set_maxmsgsize(MAX_FRAME_BYTES)
                    .map_err(err("maxmsgsize", endpoint))?;
                s.bind(endpoint).map_err(err("bind", endpoint))?;
                Ok(Some(s))
            }
            None => Ok(None),
        };
        let pull = bind_pull(&options.estimates)?;
        let scans = bind_pull(&options.scans)?;
        Ok(Self {
            _context: context,
            rep,
            pull,
            scans,
            options,
        })
    }

    /// The REP socket's bound endpoint (resolves `tcp://*:0` to the port chosen).
    pub fn endpoint(&self) -> Option<String> {
        self.rep.get_last_endpoint().ok().and_then(|r| r.ok())
    }

    /// The estimates socket's bound endpoint.
    pub fn estimates_endpoint(&self) -> Option<String> {
        bound(self.pull.as_ref())
    }

    /// The scans socket's bound endpoint.
    pub fn scans_endpoint(&self) -> Option<String> {
        bound(self.scans.as_ref())
    }

    /// Serves until every turbine has sent iStatus −1, nothing arrived for `timeout_s`, or
    /// [`ServeOptions::stop`] is set; `on_event` sees every exchange (after its reply is sent),
    /// every estimate and every scan. No message ends it: every request gets a reply (the default if the
    /// link refuses it), a frame over [`MAX_FRAME_BYTES`] drops its peer unanswered (libzmq),
    /// and a reply whose client has gone is dropped by libzmq. The errors are libzmq's own
    /// failures (a poll, receive or send that no peer can cause).
    pub fn serve(
        &self,
        link: &mut Link,
        mut on_event: impl FnMut(Event<'_>),
    ) -> Result<StopReason, ServeError> {
        self.serve_with(link, |event, _| on_event(event))
    }

    /// [`Server::serve`] with the link handed to `on_event` beside each event, so that a
    /// caller may act on it between messages (`wakesteer serve --mode ffa` re-optimises the
    /// feedforward after a controller step, [`Link::set_fixed_feedforward`]).
    pub fn serve_with(
        &self,
        link: &mut Link,
        mut on_event: impl FnMut(Event<'_>, &mut Link),
    ) -> Result<StopReason, ServeError> {
        let timeout = Duration::from_secs_f64(self.options.timeout_s.clamp(0.0, 1e9));
        let mut last_message = Instant::now();
        // Every frame of the message being handled (reused; shrunk after a long message).
        let mut frames: Vec<zmq::Message> = Vec::new();
        loop {
            if link.all_finished() {
                return Ok(StopReason::AllFinished);
            }
            if self
                .options
                .stop
                .as_ref()
                .is_some_and(|s| s.load(Ordering::Relaxed))
            {
                return Ok(StopReason::Stopped);
            }
            let left = timeout.saturating_sub(last_message.elapsed());
            if left.is_zero() {
                return Ok(StopReason::Timeout);
            }
            // Poll in slices of at most 100 ms so the timeout and the stop flag are kept
            // whatever happens.
            let wait_ms = left.as_millis().clamp(1, 100) as i64;
            let (rep_ready, pull_ready, scans_ready) = {
                let mut items = vec![self.rep.as_poll_item(zmq::POLLIN)];
                let pulls = [&self.pull, &self.scans];
                let pull_at: Vec<Option<usize>> = pulls
                    .iter()
                    .map(|p| {
                        p.as_ref().map(|s| {
                            items.push(s.as_poll_item(zmq::POLLIN));
                            items.len() - 1
                        })
                    })
                    .collect();
                match zmq::poll(&mut items, wait_ms) {
                    Ok(_) => {}
                    // A signal: look at the stop flag.
                    Err(zmq::Error::EINTR) => continue,
                    Err(error) => return Err(self.error("poll", &self.options.zmq, error)),
                }
                let readable = |at: Option<usize>| at.is_some_and(|i| items[i].is_readable());
                (
                    items[0].is_readable(),
                    readable(pull_at[0]),
                    readable(pull_at[1]),
                )
            };
            if rep_ready {
                match recv_frames(&self.rep, &mut frames) {
                    Ok(true) => {
                        let arrived = Instant::now();
                        let exchange = link.on_message(&frames);
                        release(&mut frames);
                        // The whole request is read, so REP may send; a reply whose client
                        // has gone is dropped by libzmq, and the socket takes the next request.
                        self.rep
                            .send(exchange.reply_bytes.as_bytes(), 0)
                            .map_err(|error| self.error("send", &self.options.zmq, error))?;
                        let handling = arrived.elapsed();
                        last_message = Instant::now();
                        on_event(
                            Event::Exchange {
                                exchange: &exchange,
                                handling,
                            },
                            link,
                        );
                    }
                    Ok(false) => {}
                    Err(error) => return Err(self.error("recv", &self.options.zmq, error)),
                }
            }
            if pull_ready && let Some(pull) = &self.pull {
                // A bounded batch, so a flood of estimates cannot starve the requests.
                for _ in 0..ESTIMATES_PER_POLL {
                    match recv_frames(pull, &mut frames) {
                        Ok(true) => {
                            let taken = link.on_estimate_message(&frames);
                            release(&mut frames);
                            last_message = Instant::now();
                            on_event(Event::Estimate(&taken), link);
                        }
                        Ok(false) => break,
                        Err(error) => {
                            let endpoint = self.options.estimates.as_deref().unwrap_or_default();
                            return Err(self.error("recv", endpoint, error));
                        }
                    }
                }
            }
            if scans_ready && let Some(scans) = &self.scans {
                // Bounded as the estimates: a flood of scans cannot starve the requests.
                for _ in 0..ESTIMATES_PER_POLL {
                    match recv_frames(scans, &mut frames) {
                        Ok(true) => {
                            let taken = link.on_scan_message(&frames);
                            release(&mut frames);
                            last_message = Instant::now();
                            on_event(Event::Scan(&taken), link);
                        }
                        Ok(false) => break,
                        Err(error) => {
                            let endpoint = self.options.scans.as_deref().unwrap_or_default();
                            return Err(self.error("recv", endpoint, error));
                        }
                    }
                }
            }
        }
    }

    fn error(&self, what: &'static str, endpoint: &str, error: zmq::Error) -> ServeError {
        ServeError {
            what,
            endpoint: endpoint.to_string(),
            error,
        }
    }
}

/// A PULL socket's bound endpoint.
fn bound(socket: Option<&zmq::Socket>) -> Option<String> {
    socket.and_then(|s| s.get_last_endpoint().ok().and_then(|r| r.ok()))
}

/// Estimates (or scans) taken per poll at most (then a waiting request is served).
const ESTIMATES_PER_POLL: usize = 64;

/// Reads every frame of the next message into `frames` without waiting: `Ok(false)` if none
/// was there. libzmq delivers a message's frames together, so once the first frame is read the
/// rest are there too.
fn recv_frames(socket: &zmq::Socket, frames: &mut Vec<zmq::Message>) -> zmq::Result<bool> {
    frames.clear();
    loop {
        let mut frame = zmq::Message::new();
        match socket.recv(&mut frame, zmq::DONTWAIT) {
            Ok(()) => frames.push(frame),
            Err(zmq::Error::EAGAIN | zmq::Error::EINTR) if frames.is_empty() => return Ok(false),
            Err(error) => return Err(error),
        }
        if !socket.get_rcvmore()? {
            return Ok(true);
        }
    }
}

/// Frees a handled message's frames (and the room a long multi-frame message took).
fn release(frames: &mut Vec<zmq::Message>) {
    frames.clear();
    frames.shrink_to(4);
}
