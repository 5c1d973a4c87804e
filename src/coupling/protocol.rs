//! The messages of `coupling/PROTOCOL.md` and their multipart encoding: frame 0 a JSON header
//! (its `"type"` names the message, `"protocol"` the version, `"arrays"` the binary frames
//! that follow), frames 1..k little-endian f64 arrays.

use serde::{Deserialize, Serialize};

use crate::math::Real;

/// The protocol version both sides must speak.
pub const PROTOCOL_VERSION: u32 = 3;
/// The units of every number exchanged.
pub const UNITS: &str = "SI";
/// The frame convention, compared verbatim (see `coupling/PROTOCOL.md`, "Frame").
pub const FRAME: &str = "x-forward y-port z-up; origin AP, centreline, calm waterline";

/// A message that could not be decoded.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DecodeError {
    /// No frames at all.
    #[error("an empty message")]
    Empty,
    /// The header is not the JSON the protocol describes.
    #[error("a header that is not a protocol message ({0})")]
    Header(String),
    /// The array frames do not match the header's list.
    #[error("array frames that do not match the header: {0}")]
    Arrays(String),
}

/// Whether the CFD mesh is the whole tank or its half y >= 0 with a symmetry plane at y = 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Symmetry {
    /// The whole tank.
    None,
    /// The half y >= 0: forces are the half hull's, points with y < 0 are not asked for.
    Y0,
}

/// The heights at which the function object looks for the free surface on each point's
/// vertical line.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SurfaceProbe {
    /// Lowest probe, m.
    pub z_min: Real,
    /// Highest probe, m.
    pub z_max: Real,
    /// Probes, evenly spaced from `z_min` to `z_max`.
    pub n: u32,
}

/// The hull zone's motion from `time_ref` until the next reply (see [`super::motion`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HullMotion {
    /// Reference time, s (CFD time).
    pub time_ref: Real,
    /// The rotation centre (the ship's G) at rest, CFD frame, m.
    pub centre0: [Real; 3],
    /// The rotation centre at `time_ref`, m.
    pub centre: [Real; 3],
    /// Roll, pitch (bow down positive), yaw at `time_ref`, rad.
    pub angles: [Real; 3],
    /// Velocity of the centre, m/s.
    pub velocity: [Real; 3],
    /// Rates of the three angles, rad/s.
    pub angular_rates: [Real; 3],
}

/// The hello of the function object.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Hello {
    /// Units (must be [`UNITS`]).
    pub units: String,
    /// Frame convention (must be [`FRAME`]).
    pub frame: String,
    /// The solver's name.
    pub solver: String,
    /// The OpenFOAM version.
    pub openfoam: String,
    /// MPI ranks of the solver.
    pub ranks: u32,
    /// The hull's patches.
    pub patches: Vec<String>,
    /// Whole tank or half.
    pub symmetry: Symmetry,
    /// CFD start time, s.
    pub time: Real,
    /// The solver's time index at the start: 0 on a fresh start, K on a restart from the
    /// fields it wrote at step K (`coupling/PROTOCOL.md`, "Restarts").
    #[serde(default)]
    pub index: u64,
    /// The mesh's bounding box, m.
    #[serde(default)]
    pub domain_min: Option<[Real; 3]>,
    /// See `domain_min`.
    #[serde(default)]
    pub domain_max: Option<[Real; 3]>,
    /// The moving zone's bounding box at rest, m.
    #[serde(default)]
    pub zone_min: Option<[Real; 3]>,
    /// See `zone_min`.
    #[serde(default)]
    pub zone_max: Option<[Real; 3]>,
}

/// One CFD step's results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Step {
    /// Step number.
    pub index: u64,
    /// The time just solved, s.
    pub time: Real,
    /// The step that led to it, s.
    pub dt: Real,
    /// Whether the solver wrote its fields at `time` before sending this step (a restart
    /// can start there).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub written: bool,
    /// Pressure force on the patches (hydrostatic part included), N.
    pub force_pressure: [Real; 3],
    /// Viscous force, N.
    pub force_viscous: [Real; 3],
    /// Moment of the pressure force about the CFD origin, N m.
    pub moment_pressure: [Real; 3],
    /// Moment of the viscous force about the CFD origin, N m.
    pub moment_viscous: [Real; 3],
    /// Centroid of the hull patches' faces as the mesh has them, m (optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hull_centroid: Option<[Real; 3]>,
}

/// A message's type and contents (the header less `protocol` and `arrays`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Body {
    /// OpenFOAM's first message.
    Hello(Hello),
    /// packice accepts the hello: the first motion and points follow.
    Welcome {
        /// Units (as in the hello).
        units: String,
        /// Frame convention (as in the hello).
        frame: String,
        /// The scene's name.
        scene: String,
        /// Where to look for the free surface.
        surface: SurfaceProbe,
        /// The motion for the first step.
        motion: HullMotion,
    },
    /// packice refuses the hello.
    Refuse {
        /// Why, for the solver's log.
        reason: String,
    },
    /// One CFD step's results (arrays `velocity` [n, 3], `surface_z` [n]).
    Step(Step),
    /// The motion for the next step (array `points` [m, 3]).
    Motion {
        /// The step answered.
        index: u64,
        /// The motion.
        motion: HullMotion,
    },
    /// packice ends the run.
    Stop {
        /// Whether it ends because it is done (the solver then ends cleanly).
        ok: bool,
        /// Why, for the solver's log.
        reason: String,
    },
    /// The solver ends (and packice's answer).
    Goodbye {
        /// The solver's last time, s.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        time: Option<Real>,
        /// Why it ends.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        reason: Option<String>,
    },
}

/// A named array of a message, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedArray {
    /// Its name (`points`, `velocity`, `surface_z`).
    pub name: String,
    /// Rows, and columns if more than one.
    pub shape: Vec<usize>,
    /// The values, `rows * cols` of them.
    pub data: Vec<Real>,
}

impl NamedArray {
    /// An array of 3-vectors.
    pub fn vectors(name: &str, rows: &[[Real; 3]]) -> Self {
        NamedArray {
            name: name.to_owned(),
            shape: vec![rows.len(), 3],
            data: rows.iter().flatten().copied().collect(),
        }
    }

    /// A one-column array.
    pub fn scalars(name: &str, values: Vec<Real>) -> Self {
        NamedArray {
            name: name.to_owned(),
            shape: vec![values.len()],
            data: values,
        }
    }

    /// The rows as 3-vectors, if the array has three columns.
    pub fn as_vectors(&self) -> Option<Vec<[Real; 3]>> {
        (self.shape.len() == 2 && self.shape[1] == 3).then(|| {
            self.data
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect()
        })
    }

    /// Rows.
    pub fn rows(&self) -> usize {
        self.shape.first().copied().unwrap_or(0)
    }
}

#[derive(Serialize, Deserialize)]
struct ArraySpec {
    name: String,
    shape: Vec<usize>,
}

#[derive(Serialize, Deserialize)]
struct Header {
    protocol: u32,
    #[serde(flatten)]
    body: Body,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    arrays: Vec<ArraySpec>,
}

/// One message: its body, the protocol version it was written in and its arrays.
#[derive(Clone, Debug, PartialEq)]
pub struct Message {
    /// Version of the sender.
    pub protocol: u32,
    /// Type and contents.
    pub body: Body,
    /// Binary arrays, in frame order.
    pub arrays: Vec<NamedArray>,
}

impl Message {
    /// A message of this version with no arrays.
    pub fn new(body: Body) -> Self {
        Message {
            protocol: PROTOCOL_VERSION,
            body,
            arrays: Vec::new(),
        }
    }

    /// The same with `array` appended.
    pub fn with(mut self, array: NamedArray) -> Self {
        self.arrays.push(array);
        self
    }

    /// The array named `name`, if present.
    pub fn array(&self, name: &str) -> Option<&NamedArray> {
        self.arrays.iter().find(|a| a.name == name)
    }

    /// The frames: the JSON header, then each array as little-endian f64.
    pub fn encode(&self) -> Vec<Vec<u8>> {
        let header = Header {
            protocol: self.protocol,
            body: self.body.clone(),
            arrays: self
                .arrays
                .iter()
                .map(|a| ArraySpec {
                    name: a.name.clone(),
                    shape: a.shape.clone(),
                })
                .collect(),
        };
        let mut frames = Vec::with_capacity(1 + self.arrays.len());
        frames.push(serde_json::to_vec(&header).expect("a header always serialises"));
        for a in &self.arrays {
            let mut bytes = Vec::with_capacity(8 * a.data.len());
            for v in &a.data {
                bytes.extend_from_slice(&v.to_le_bytes());
            }
            frames.push(bytes);
        }
        frames
    }

    /// Decodes the frames of one message. A header of another protocol version is decoded
    /// as far as its version (see [`peek_version`]) by the caller; here it must parse.
    pub fn decode(frames: &[Vec<u8>]) -> Result<Self, DecodeError> {
        let (first, rest) = frames.split_first().ok_or(DecodeError::Empty)?;
        let header: Header =
            serde_json::from_slice(first).map_err(|e| DecodeError::Header(e.to_string()))?;
        if header.arrays.len() != rest.len() {
            return Err(DecodeError::Arrays(format!(
                "{} listed, {} frames",
                header.arrays.len(),
                rest.len()
            )));
        }
        let mut arrays = Vec::with_capacity(rest.len());
        for (spec, bytes) in header.arrays.into_iter().zip(rest) {
            let count: usize = spec.shape.iter().product();
            if bytes.len() != 8 * count {
                return Err(DecodeError::Arrays(format!(
                    "`{}` of shape {:?} needs {} bytes, its frame has {}",
                    spec.name,
                    spec.shape,
                    8 * count,
                    bytes.len()
                )));
            }
            let data = bytes
                .chunks_exact(8)
                .map(|c| Real::from_le_bytes(c.try_into().expect("8 bytes")))
                .collect();
            arrays.push(NamedArray {
                name: spec.name,
                shape: spec.shape,
                data,
            });
        }
        Ok(Message {
            protocol: header.protocol,
            body: header.body,
            arrays,
        })
    }
}

/// The protocol version a header states, if it states one (read before the rest, so that a
/// peer of another version gets a refusal that says so rather than a parse error).
pub fn peek_version(first_frame: &[u8]) -> Option<u64> {
    let v: serde_json::Value = serde_json::from_slice(first_frame).ok()?;
    v.get("protocol")?.as_u64()
}

/// Why a hello is refused, if it is: another version, other units or another frame
/// convention, or a missing hull patch.
pub fn check_hello(protocol: u32, hello: &Hello, hull_patch: &str) -> Result<(), String> {
    if protocol != PROTOCOL_VERSION {
        return Err(format!(
            "protocol version {protocol} asked, packice speaks {PROTOCOL_VERSION}"
        ));
    }
    if hello.units != UNITS {
        return Err(format!(
            "units `{}` asked, packice works in `{UNITS}`",
            hello.units
        ));
    }
    if hello.frame != FRAME {
        return Err(format!(
            "frame convention `{}` asked, packice uses `{FRAME}`",
            hello.frame
        ));
    }
    if !hello.patches.iter().any(|p| p == hull_patch) {
        return Err(format!(
            "the hull patch `{hull_patch}` of the scene is not among the solver's patches {:?}",
            hello.patches
        ));
    }
    if hello.ranks == 0 {
        return Err("a solver of 0 ranks".into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step() -> Message {
        Message::new(Body::Step(Step {
            index: 3,
            time: 0.1 + 0.2,
            dt: 1.0 / 3.0,
            written: true,
            force_pressure: [-12.5, 1e-300, 4012.000000000001],
            force_viscous: [-3.0, 0.0, 0.1],
            moment_pressure: [0.0, -7.25, 0.0],
            moment_viscous: [0.0, 1.0e-17, 0.0],
            hull_centroid: Some([2.5, 0.1, -0.1]),
        }))
        .with(NamedArray::vectors(
            "velocity",
            &[[1.0, -2.0, f64::NAN], [0.1, 0.2, 0.3]],
        ))
        .with(NamedArray::scalars("surface_z", vec![0.001, -0.0]))
    }

    #[test]
    fn a_message_round_trips_bit_for_bit_through_its_frames() {
        let m = step();
        let back = Message::decode(&m.encode()).unwrap();
        assert_eq!(back.body, m.body);
        assert_eq!(back.arrays.len(), 2);
        for (a, b) in back.arrays.iter().zip(&m.arrays) {
            assert_eq!(a.name, b.name);
            assert_eq!(a.shape, b.shape);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a.data), bits(&b.data));
        }
    }

    #[test]
    fn the_header_is_the_json_of_the_protocol_document() {
        let frames = step().encode();
        let v: serde_json::Value = serde_json::from_slice(&frames[0]).unwrap();
        assert_eq!(v["type"], "step");
        assert_eq!(v["protocol"], PROTOCOL_VERSION);
        assert_eq!(v["arrays"][0]["name"], "velocity");
        assert_eq!(v["arrays"][0]["shape"], serde_json::json!([2, 3]));
        assert_eq!(v["arrays"][1]["shape"], serde_json::json!([2]));
        assert_eq!(frames[1].len(), 48);
        assert_eq!(&frames[2][..8], &0.001f64.to_le_bytes());
    }

    #[test]
    fn frames_that_disagree_with_the_header_are_refused() {
        let mut frames = step().encode();
        frames[2].pop();
        assert!(matches!(
            Message::decode(&frames),
            Err(DecodeError::Arrays(m)) if m.contains("`surface_z`")
        ));
        frames.pop();
        assert!(matches!(
            Message::decode(&frames),
            Err(DecodeError::Arrays(_))
        ));
        assert_eq!(Message::decode(&[]), Err(DecodeError::Empty));
        assert!(matches!(
            Message::decode(&[b"{\"type\": \"jump\"}".to_vec()]),
            Err(DecodeError::Header(_))
        ));
    }

    fn hello() -> Hello {
        Hello {
            units: UNITS.into(),
            frame: FRAME.into(),
            solver: "overInterDyMFoam".into(),
            openfoam: "1912".into(),
            ranks: 2,
            patches: vec!["hull".into()],
            symmetry: Symmetry::Y0,
            time: 0.0,
            index: 0,
            domain_min: None,
            domain_max: None,
            zone_min: None,
            zone_max: None,
        }
    }

    #[test]
    fn a_hello_of_another_version_units_frame_or_patch_is_refused_saying_why() {
        let v = PROTOCOL_VERSION;
        assert_eq!(check_hello(v, &hello(), "hull"), Ok(()));
        let e = check_hello(v - 1, &hello(), "hull").unwrap_err();
        assert!(
            e.contains(&format!("version {}", v - 1)) && e.contains(&format!("speaks {v}")),
            "{e}"
        );
        let e = check_hello(
            PROTOCOL_VERSION,
            &Hello {
                units: "mm".into(),
                ..hello()
            },
            "hull",
        )
        .unwrap_err();
        assert!(e.contains("`mm`"), "{e}");
        let e = check_hello(
            PROTOCOL_VERSION,
            &Hello {
                frame: "x-aft".into(),
                ..hello()
            },
            "hull",
        )
        .unwrap_err();
        assert!(e.contains("`x-aft`"), "{e}");
        let e = check_hello(PROTOCOL_VERSION, &hello(), "ship").unwrap_err();
        assert!(e.contains("`ship`"), "{e}");
    }

    #[test]
    fn the_version_is_read_before_the_rest_of_a_header() {
        assert_eq!(
            peek_version(br#"{"type": "hello", "protocol": 7, "novel": [1]}"#),
            Some(7)
        );
        assert_eq!(peek_version(b"not json"), None);
    }
}
