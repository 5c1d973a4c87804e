//! The coupling's exchange on loopback: what one CFD step's request (forces and `points`
//! samples) and reply (the motion and `points` new points) cost, encoding and decoding
//! included, with packice's REP end on one thread and a REQ end playing the function object
//! on another.

use std::time::{Duration, Instant};

use serde::Serialize;

use crate::coupling::link::{CfdLink, CfdRequester, LinkError};
use crate::coupling::protocol::{Body, HullMotion, Message, NamedArray, Step};
use crate::math::Real;

/// What [`run`] measured.
#[derive(Clone, Debug, Serialize)]
pub struct ExchangeReport {
    /// Points per message.
    pub points: usize,
    /// Round trips timed.
    pub rounds: usize,
    /// Bytes of one request and of one reply.
    pub bytes: (usize, usize),
    /// Median and largest round trip, ms.
    pub median_ms: Real,
    /// See `median_ms`.
    pub max_ms: Real,
}

fn request(points: usize) -> Message {
    Message::new(Body::Step(Step {
        index: 1,
        time: 0.1,
        dt: 0.01,
        written: false,
        force_pressure: [-10.0, 0.0, 4000.0],
        force_viscous: [-2.0, 0.0, 0.0],
        moment_pressure: [0.0, 10.0, 0.0],
        moment_viscous: [0.0; 3],
        hull_centroid: None,
    }))
    .with(NamedArray::vectors(
        "velocity",
        &vec![[0.1, 0.2, 0.3]; points],
    ))
    .with(NamedArray::scalars("surface_z", vec![0.001; points]))
    .with(NamedArray::scalars("alpha", vec![1.0; points]))
}

fn reply(points: usize) -> Message {
    Message::new(Body::Motion {
        index: 1,
        motion: HullMotion {
            time_ref: 0.1,
            centre0: [2.4, 0.0, -0.1],
            centre: [2.5, 0.0, -0.1],
            angles: [0.0; 3],
            velocity: [1.3, 0.0, 0.0],
            angular_rates: [0.0; 3],
        },
    })
    .with(NamedArray::vectors(
        "points",
        &vec![[1.0, 0.5, -0.01]; points],
    ))
}

/// Times `rounds` round trips of `points` points on `endpoint` (after 10 untimed ones).
pub fn run(endpoint: &str, points: usize, rounds: usize) -> Result<ExchangeReport, LinkError> {
    let timeout = Duration::from_secs(10);
    let link = CfdLink::bind(endpoint, timeout)?;
    let warm = 10;
    let server = std::thread::scope(|scope| {
        let server = scope.spawn(move || -> Result<(), LinkError> {
            let answer = reply(points);
            for _ in 0..warm + rounds {
                let request = link.receive()?;
                let message = request.message?;
                std::hint::black_box(&message);
                link.reply(&answer)?;
            }
            Ok(())
        });
        let client = (|| -> Result<Vec<Real>, LinkError> {
            let peer = CfdRequester::connect(endpoint, timeout)?;
            let ask = request(points);
            let mut ms = Vec::with_capacity(rounds);
            for k in 0..warm + rounds {
                let started = Instant::now();
                let answer = peer.ask(&ask)?;
                std::hint::black_box(&answer);
                if k >= warm {
                    ms.push(started.elapsed().as_secs_f64() * 1e3);
                }
            }
            Ok(ms)
        })();
        (
            server.join().expect("the server thread does not panic"),
            client,
        )
    });
    server.0?;
    let mut ms = server.1?;
    ms.sort_by(Real::total_cmp);
    Ok(ExchangeReport {
        points,
        rounds,
        bytes: (
            request(points).encode().iter().map(Vec::len).sum(),
            reply(points).encode().iter().map(Vec::len).sum(),
        ),
        median_ms: ms[ms.len() / 2],
        max_ms: *ms.last().unwrap_or(&0.0),
    })
}
