//! The ZeroMQ sockets of the coupling: [`CfdLink`], packice's REP end, which binds the scene's
//! endpoint and waits at most its timeout for each request; and [`CfdRequester`], the REQ end
//! that the OpenFOAM function object is, used here by tests and by the exchange benchmark.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use super::protocol::{DecodeError, Message};

/// How often a wait looks at its stop flag.
pub const STOP_POLL: Duration = Duration::from_millis(200);

/// Why a message did not arrive or could not be sent.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    /// Nothing came within the timeout.
    #[error("no message from {peer} at {endpoint} within {seconds} s")]
    Timeout {
        /// Who was expected ("OpenFOAM", "packice").
        peer: &'static str,
        /// The endpoint.
        endpoint: String,
        /// The timeout, s.
        seconds: f64,
    },
    /// A message that is not a protocol message.
    #[error("a message from {peer} that cannot be read: {source}")]
    Decode {
        /// Who sent it.
        peer: &'static str,
        /// What is wrong with it.
        source: DecodeError,
    },
    /// The wait was given up on request (Ctrl-C).
    #[error("interrupted while waiting for {peer} at {endpoint}")]
    Interrupted {
        /// Who was expected.
        peer: &'static str,
        /// The endpoint.
        endpoint: String,
    },
    /// The socket itself failed.
    #[error("ZeroMQ at {endpoint}: {source}")]
    Socket {
        /// The endpoint.
        endpoint: String,
        /// ZeroMQ's error.
        source: zmq::Error,
    },
}

/// One end of the link: a socket with its endpoint and timeout.
struct End {
    // NOTE: the context outlives the socket (field order: the socket drops first).
    socket: zmq::Socket,
    _context: zmq::Context,
    endpoint: String,
    timeout: Duration,
    peer: &'static str,
}

impl End {
    fn new(
        kind: zmq::SocketType,
        endpoint: &str,
        timeout: Duration,
        peer: &'static str,
        bind: bool,
    ) -> Result<Self, LinkError> {
        let fail = |source| LinkError::Socket {
            endpoint: endpoint.to_owned(),
            source,
        };
        let context = zmq::Context::new();
        let socket = context.socket(kind).map_err(fail)?;
        let ms = i32::try_from(timeout.as_millis()).unwrap_or(i32::MAX);
        socket.set_rcvtimeo(ms).map_err(fail)?;
        socket.set_sndtimeo(ms).map_err(fail)?;
        // A dead peer must never block the exit.
        socket.set_linger(0).map_err(fail)?;
        if bind {
            socket.bind(endpoint).map_err(fail)?;
        } else {
            socket.connect(endpoint).map_err(fail)?;
        }
        Ok(End {
            socket,
            _context: context,
            endpoint: endpoint.to_owned(),
            timeout,
            peer,
        })
    }

    fn socket_error(&self, source: zmq::Error) -> LinkError {
        if source == zmq::Error::EAGAIN {
            LinkError::Timeout {
                peer: self.peer,
                endpoint: self.endpoint.clone(),
                seconds: self.timeout.as_secs_f64(),
            }
        } else {
            LinkError::Socket {
                endpoint: self.endpoint.clone(),
                source,
            }
        }
    }

    fn send(&self, message: &Message) -> Result<(), LinkError> {
        self.socket
            .send_multipart(message.encode(), 0)
            .map_err(|e| self.socket_error(e))
    }

    fn receive_frames(&self) -> Result<Vec<Vec<u8>>, LinkError> {
        self.socket
            .recv_multipart(0)
            .map_err(|e| self.socket_error(e))
    }

    fn decode(&self, frames: &[Vec<u8>]) -> Result<Message, LinkError> {
        Message::decode(frames).map_err(|source| LinkError::Decode {
            peer: self.peer,
            source,
        })
    }
}

/// packice's end: binds the endpoint, receives a request, sends its reply.
pub struct CfdLink(End);

/// A request as it came, with its message if it could be decoded.
pub struct Request {
    /// The raw frames (a hello of another version is answered from its first frame).
    pub frames: Vec<Vec<u8>>,
    /// The decoded message.
    pub message: Result<Message, LinkError>,
}

impl CfdLink {
    /// Binds `endpoint` (e.g. `tcp://127.0.0.1:5555`); each receive waits at most `timeout`.
    pub fn bind(endpoint: &str, timeout: Duration) -> Result<Self, LinkError> {
        End::new(zmq::REP, endpoint, timeout, "OpenFOAM", true).map(CfdLink)
    }

    /// The next request (a timeout or a socket failure is an error; an undecodable message
    /// comes back as such, so that it can still be answered).
    pub fn receive(&self) -> Result<Request, LinkError> {
        self.receive_unless(&AtomicBool::new(false))
    }

    /// [`Self::receive`], given up soon after `stop` is raised (looked at every
    /// [`STOP_POLL`]).
    pub fn receive_unless(&self, stop: &AtomicBool) -> Result<Request, LinkError> {
        let started = Instant::now();
        loop {
            if stop.load(Ordering::Relaxed) {
                return Err(LinkError::Interrupted {
                    peer: self.0.peer,
                    endpoint: self.0.endpoint.clone(),
                });
            }
            let left = self.0.timeout.saturating_sub(started.elapsed());
            if left.is_zero() {
                return Err(self.0.socket_error(zmq::Error::EAGAIN));
            }
            let slice = i64::try_from(left.min(STOP_POLL).as_millis()).unwrap_or(i64::MAX);
            let ready = match self.0.socket.poll(zmq::POLLIN, slice) {
                Ok(n) => n,
                // A signal (Ctrl-C) woke the poll: the stop flag decides.
                Err(zmq::Error::EINTR) => 0,
                Err(e) => return Err(self.0.socket_error(e)),
            };
            if ready > 0 {
                let frames = self.0.receive_frames()?;
                let message = self.0.decode(&frames);
                return Ok(Request { frames, message });
            }
        }
    }

    /// Answers the last request.
    pub fn reply(&self, message: &Message) -> Result<(), LinkError> {
        self.0.send(message)
    }

    /// The endpoint.
    pub fn endpoint(&self) -> &str {
        &self.0.endpoint
    }
}

/// The function object's end, for tests and benchmarks: connects, asks, waits for the answer.
pub struct CfdRequester(End);

impl CfdRequester {
    /// Connects to `endpoint`; each answer is awaited at most `timeout`.
    pub fn connect(endpoint: &str, timeout: Duration) -> Result<Self, LinkError> {
        End::new(zmq::REQ, endpoint, timeout, "packice", false).map(CfdRequester)
    }

    /// Sends `message` and returns the answer.
    pub fn ask(&self, message: &Message) -> Result<Message, LinkError> {
        self.0.send(message)?;
        let frames = self.0.receive_frames()?;
        self.0.decode(&frames)
    }

    /// Sends raw frames and returns the answer (to test what packice does with them).
    pub fn ask_frames(&self, frames: Vec<Vec<u8>>) -> Result<Message, LinkError> {
        self.0
            .socket
            .send_multipart(frames, 0)
            .map_err(|e| self.0.socket_error(e))?;
        let frames = self.0.receive_frames()?;
        self.0.decode(&frames)
    }
}
