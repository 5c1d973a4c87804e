//! The coupled mode's link to OpenFOAM (`coupling/PROTOCOL.md`, version
//! [`protocol::PROTOCOL_VERSION`]): packice binds a ZeroMQ REP socket, the OpenFOAM function
//! object `packiceCoupling` asks once per CFD step with the hull's fluid force and the water
//! sampled where packice asked, and packice answers with the hull's motion for the next step.
//!
//! - [`protocol`]: the messages and their multipart encoding (JSON header, little-endian f64
//!   frames), with the checks of a hello;
//! - [`motion`]: the motion formula both sides evaluate (constant-velocity extrapolation from
//!   the reply's reference time) and the map between the CFD frame and packice's tank frame;
//! - [`link`]: the socket, with its timeout.

pub mod link;
pub mod motion;
pub mod protocol;
