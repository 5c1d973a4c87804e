//! VTK XML files for ParaView: floes as closed boxes (8 points and 6 outward-oriented quads
//! each), a triangle mesh (the hull) in a pose, and the `.pvd` collection that strings frames
//! into a time series.
//!
//! The files are binary: every array is in one `<AppendedData encoding="raw">` block,
//! little-endian, each array zlib-compressed in blocks of 64 KiB as VTK's
//! `vtkZLibDataCompressor` writes them (`header_type="UInt64"`: the number of blocks, the
//! block size, the size of a partial last block (0: none), then each block's compressed size,
//! then the blocks). Points and per-floe vectors are Float32: a float's 24-bit mantissa
//! places a point within 4 µm at 60 m from the tank's origin (a floe is 20 mm thick), and
//! keeps a velocity or a force to 6e-8 of itself. The field data (the time and the hull's
//! total ice force: a few numbers) stay Float64, so that they equal the time series' bit for
//! bit. Connectivity and offsets are Int32 (a frame has far fewer than 2^31 points).
//!
//! Cell data of a floe file (each floe's value on its 6 faces): `floe_id`, `class` (0-based
//! index into the scene's `ice.classes`) and, in a run's frames, `velocity` (m/s, of the
//! centre of mass), `angular_velocity` (rad/s, world frame), `contact_force` (N: the sum of
//! the floe's contacts with other floes, the walls and the hull in the last step; see
//! [`FloeSim::contact_force`]) and `activity` ([`Activity`] as a UInt8: 0 asleep, 1 coasting,
//! 2 awake and stepped). Field data: `TimeValue` (s). A hull file has no cell data (the contact
//! loads are summed per floe sphere, not per triangle) and, in a run's frames, the field data
//! `TimeValue` (s), `ice_force` (N, the floes' total contact force on the hull in the last
//! step) and `ice_contacts` (the sphere-hull contacts it sums).

use std::io::Write;
use std::path::Path;

use flate2::Compression;
use flate2::write::ZlibEncoder;
use rayon::prelude::*;

use crate::dem::floes::FloeSim;
use crate::hull::HullMesh;
use crate::ice_field::IceField;
use crate::math::{Pose, Real, Rotation, Vector3};
use crate::output::Activity;
use crate::run::checkpoint::FrameEntry;
use crate::{Error, Result};

/// Uncompressed bytes per compressed block.
const BLOCK_BYTES: usize = 1 << 16;

/// The floe files' header comment.
const FLOE_COMMENT: &str = "packice floes: cell data floe_id, class (0-based, the scene's \
                            ice.classes); in a run's frames also velocity (m/s), angular_velocity (rad/s), \
                            contact_force (N), activity (0 asleep, 1 coasting, 2 awake); \
                            field data TimeValue (s)";

/// A box in the world: a floe's plate.
#[derive(Clone, Copy, Debug)]
pub struct PosedBox {
    /// Centre, m.
    pub centre: Vector3,
    /// Orientation (the box's local x along its length).
    pub rotation: Rotation,
    /// Length, width, thickness, m.
    pub size: Vector3,
    /// Floe id.
    pub id: u32,
    /// Size class.
    pub class: u32,
}

/// A floe's motion in a frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FloeMotion {
    /// Velocity of the centre of mass, m/s.
    pub velocity: Vector3,
    /// Angular velocity (world frame), rad/s.
    pub angular_velocity: Vector3,
    /// Sum of its contact forces in the last step, N.
    pub contact_force: Vector3,
    /// Asleep, coasting or awake.
    pub activity: Activity,
}

/// The floes of a simulation now as boxes, their ids and classes from `field` (the field the
/// simulation was built from, floe for floe).
pub fn floe_boxes(sim: &FloeSim, field: &IceField) -> Vec<PosedBox> {
    let b = &sim.bodies;
    (0..b.len())
        .map(|k| PosedBox {
            centre: b.x[k],
            rotation: b.q[k],
            size: sim.size[k],
            id: field.floes[k].id as u32,
            class: field.floes[k].class as u32,
        })
        .collect()
}

/// The floes' motion in a simulation now.
pub fn floe_motion(sim: &FloeSim) -> Vec<FloeMotion> {
    let b = &sim.bodies;
    (0..b.len())
        .map(|k| FloeMotion {
            velocity: b.v[k],
            angular_velocity: b.w[k],
            contact_force: sim.contact_force(k),
            activity: Activity::of(sim, k),
        })
        .collect()
}

/// Writes the floes of `sim` now (see [`floe_boxes`]), with their motion and the time.
pub fn write_floe_frame(sim: &FloeSim, field: &IceField, path: &Path) -> Result<()> {
    write_boxes(
        &floe_boxes(sim, field),
        Some((&floe_motion(sim), sim.time)),
        path,
    )
}

/// Writes the floes of `field` as boxes at their floating equilibrium (ids and classes only).
pub fn write_floes(field: &IceField, path: &Path) -> Result<()> {
    let h = field.spec.thickness_m;
    let zc = field.spec.floating_centre_z_m();
    let boxes: Vec<PosedBox> = field
        .floes
        .iter()
        .map(|f| PosedBox {
            centre: Vector3::new(f.rect.centre.x, f.rect.centre.y, zc),
            rotation: Rotation::from_axis_angle(&Vector3::z_axis(), f.rect.yaw),
            size: Vector3::new(2.0 * f.rect.half_extents.x, 2.0 * f.rect.half_extents.y, h),
            id: f.id as u32,
            class: f.class as u32,
        })
        .collect();
    write_boxes(&boxes, None, path)
}

/// Writes `boxes` as PolyData, with each box's motion (as many as boxes) and the time, s, if
/// given.
pub fn write_boxes(
    boxes: &[PosedBox],
    motion: Option<(&[FloeMotion], Real)>,
    path: &Path,
) -> Result<()> {
    // Bottom corners counter-clockwise seen from above, then the top ones; faces with outward
    // normals (right-hand rule): bottom, top, then the four sides.
    const FACES: [[usize; 4]; 6] = [
        [0, 3, 2, 1],
        [4, 5, 6, 7],
        [0, 1, 5, 4],
        [1, 2, 6, 5],
        [2, 3, 7, 6],
        [3, 0, 4, 7],
    ];
    let mut points = Vec::with_capacity(8 * boxes.len());
    for b in boxes {
        let half = 0.5 * b.size;
        for z in [-half.z, half.z] {
            for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                points.push(b.centre + b.rotation * Vector3::new(sx * half.x, sy * half.y, z));
            }
        }
    }
    let connectivity = (0..boxes.len())
        .flat_map(|k| {
            FACES
                .iter()
                .flat_map(move |f| f.iter().map(move |&c| 8 * k + c))
        })
        .collect();
    let per_face = |value: fn(&PosedBox) -> u32| -> Values {
        Values::I32(boxes.iter().flat_map(|b| [value(b) as i32; 6]).collect())
    };
    let mut cell_data = vec![
        Array::new("floe_id", 1, per_face(|b| b.id)),
        Array::new("class", 1, per_face(|b| b.class)),
    ];
    let mut field_data = Vec::new();
    if let Some((motion, time_s)) = motion {
        assert_eq!(motion.len(), boxes.len(), "one motion per box");
        let vector = |value: fn(&FloeMotion) -> Vector3| -> Values {
            Values::F32(
                motion
                    .iter()
                    .flat_map(|m| {
                        let v = value(m);
                        [[v.x as f32, v.y as f32, v.z as f32]; 6]
                    })
                    .flatten()
                    .collect(),
            )
        };
        cell_data.extend([
            Array::new("velocity", 3, vector(|m| m.velocity)),
            Array::new("angular_velocity", 3, vector(|m| m.angular_velocity)),
            Array::new("contact_force", 3, vector(|m| m.contact_force)),
            Array::new(
                "activity",
                1,
                Values::U8(motion.iter().flat_map(|m| [m.activity as u8; 6]).collect()),
            ),
        ]);
        field_data.push(Array::new("TimeValue", 1, Values::F64(vec![time_s])));
    }
    write_polydata(
        &PolyData {
            points,
            connectivity,
            corners: 4,
            cell_data,
            field_data,
            comment: FLOE_COMMENT,
        },
        path,
    )
}

/// What a hull frame says of the ice on it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HullLoad {
    /// Simulated time, s.
    pub time_s: Real,
    /// The floes' total contact force on the hull in the last step, N.
    pub ice_force_n: Vector3,
    /// The sphere-hull contacts it sums.
    pub contacts: usize,
}

/// Writes `mesh` moved by `pose` as PolyData triangles, with the ice load on it if given.
pub fn write_mesh(
    mesh: &HullMesh,
    pose: &Pose,
    load: Option<&HullLoad>,
    path: &Path,
) -> Result<()> {
    let field_data = load.map_or(Vec::new(), |l| {
        vec![
            Array::new("TimeValue", 1, Values::F64(vec![l.time_s])),
            Array::new(
                "ice_force",
                3,
                Values::F64(vec![l.ice_force_n.x, l.ice_force_n.y, l.ice_force_n.z]),
            ),
            Array::new("ice_contacts", 1, Values::I32(vec![l.contacts as i32])),
        ]
    });
    write_polydata(
        &PolyData {
            points: mesh
                .vertices
                .iter()
                .map(|v| (pose * v).coords)
                .collect::<Vec<Vector3>>(),
            connectivity: mesh
                .triangles
                .iter()
                .flat_map(|t| t.iter().map(|&i| i as usize))
                .collect(),
            corners: 3,
            cell_data: Vec::new(),
            field_data,
            comment: "packice hull: field data TimeValue (s), ice_force (N), ice_contacts",
        },
        path,
    )
}

/// The values of a data array, as written.
enum Values {
    F32(Vec<f32>),
    F64(Vec<f64>),
    I32(Vec<i32>),
    U8(Vec<u8>),
}

impl Values {
    fn vtk_type(&self) -> &'static str {
        match self {
            Values::F32(_) => "Float32",
            Values::F64(_) => "Float64",
            Values::I32(_) => "Int32",
            Values::U8(_) => "UInt8",
        }
    }

    fn len(&self) -> usize {
        match self {
            Values::F32(v) => v.len(),
            Values::F64(v) => v.len(),
            Values::I32(v) => v.len(),
            Values::U8(v) => v.len(),
        }
    }

    /// The values' little-endian bytes.
    fn bytes(&self) -> Vec<u8> {
        match self {
            Values::F32(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::F64(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::I32(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::U8(v) => v.clone(),
        }
    }
}

/// A named data array of `components` values per tuple.
struct Array {
    name: &'static str,
    components: usize,
    values: Values,
}

impl Array {
    fn new(name: &'static str, components: usize, values: Values) -> Self {
        debug_assert_eq!(values.len() % components, 0);
        Array {
            name,
            components,
            values,
        }
    }
}

/// `bytes` as one zlib-compressed appended array (see the module's description).
fn compressed(bytes: &[u8]) -> std::io::Result<Vec<u8>> {
    let blocks: Vec<Vec<u8>> = bytes
        .par_chunks(BLOCK_BYTES)
        .map(|block| {
            // The fastest level: on a paper-c60 frame as small as the default level 6 (0.72
            // MB from 4.3 MB raw) in a quarter of the time.
            let mut z = ZlibEncoder::new(Vec::new(), Compression::fast());
            z.write_all(block)?;
            z.finish()
        })
        .collect::<std::io::Result<_>>()?;
    let header = [
        blocks.len() as u64,
        BLOCK_BYTES as u64,
        (bytes.len() % BLOCK_BYTES) as u64,
    ]
    .into_iter()
    .chain(blocks.iter().map(|b| b.len() as u64));
    let mut out: Vec<u8> = header.flat_map(u64::to_le_bytes).collect();
    for b in blocks {
        out.extend(b);
    }
    Ok(out)
}

/// The appended block: the arrays' encoded bytes one after the other.
#[derive(Default)]
struct Appended(Vec<u8>);

impl Appended {
    /// Appends `array` and returns its `<DataArray>` element.
    fn add(&mut self, array: &Array) -> std::io::Result<String> {
        let offset = self.0.len();
        self.0.extend(compressed(&array.values.bytes())?);
        let name = if array.name.is_empty() {
            String::new()
        } else {
            format!(" Name=\"{}\"", array.name)
        };
        Ok(format!(
            "<DataArray type=\"{}\"{name} NumberOfComponents=\"{}\" NumberOfTuples=\"{}\" \
             format=\"appended\" offset=\"{offset}\"/>\n",
            array.values.vtk_type(),
            array.components,
            array.values.len() / array.components
        ))
    }
}

/// Polygons of `corners` points each, with cell and field data.
struct PolyData {
    points: Vec<Vector3>,
    connectivity: Vec<usize>,
    corners: usize,
    cell_data: Vec<Array>,
    field_data: Vec<Array>,
    /// An XML comment for a person reading the header ("" for none).
    comment: &'static str,
}

fn write_polydata(data: &PolyData, path: &Path) -> Result<()> {
    let io = |e| Error::io("writing", path, e);
    let polys = data.connectivity.len() / data.corners;
    let mut appended = Appended::default();
    let mut xml = String::from("<?xml version=\"1.0\"?>\n");
    if !data.comment.is_empty() {
        xml += &format!("<!-- {} -->\n", data.comment);
    }
    xml += "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" \
         header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\">\n<PolyData>\n";
    if !data.field_data.is_empty() {
        xml += "<FieldData>\n";
        for a in &data.field_data {
            xml += &appended.add(a).map_err(io)?;
        }
        xml += "</FieldData>\n";
    }
    xml += &format!(
        "<Piece NumberOfPoints=\"{}\" NumberOfPolys=\"{polys}\">\n<Points>\n",
        data.points.len()
    );
    let points = Values::F32(
        data.points
            .iter()
            .flat_map(|p| [p.x as f32, p.y as f32, p.z as f32])
            .collect(),
    );
    xml += &appended.add(&Array::new("", 3, points)).map_err(io)?;
    xml += "</Points>\n<Polys>\n";
    let connectivity = Values::I32(data.connectivity.iter().map(|&i| i as i32).collect());
    xml += &appended
        .add(&Array::new("connectivity", 1, connectivity))
        .map_err(io)?;
    let offsets = Values::I32((1..=polys).map(|k| (data.corners * k) as i32).collect());
    xml += &appended
        .add(&Array::new("offsets", 1, offsets))
        .map_err(io)?;
    xml += "</Polys>\n";
    if !data.cell_data.is_empty() {
        // The class is the active scalar, the velocity (in a run's frames) the active vector.
        let vectors = if data.cell_data.iter().any(|a| a.name == "velocity") {
            " Vectors=\"velocity\""
        } else {
            ""
        };
        xml += &format!("<CellData Scalars=\"class\"{vectors}>\n");
        for a in &data.cell_data {
            xml += &appended.add(a).map_err(io)?;
        }
        xml += "</CellData>\n";
    }
    xml += "</Piece>\n</PolyData>\n<AppendedData encoding=\"raw\">\n_";
    let file = std::fs::File::create(path).map_err(io)?;
    let mut out = std::io::BufWriter::new(file);
    out.write_all(xml.as_bytes()).map_err(io)?;
    out.write_all(&appended.0).map_err(io)?;
    out.write_all(b"\n</AppendedData>\n</VTKFile>\n")
        .map_err(io)?;
    out.flush().map_err(io)
}

/// Writes a ParaView collection of `entries`, atomically: to a temporary file beside `path`,
/// then renamed over it, so that a reader (ParaView watching a run) never sees half of one.
pub fn write_pvd(entries: &[FrameEntry], path: &Path) -> Result<()> {
    let mut text = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\">\n<Collection>\n",
    );
    for e in entries {
        text += &format!(
            "<DataSet timestep=\"{}\" part=\"{}\" file=\"{}\"/>\n",
            e.time_s, e.part, e.file
        );
    }
    text += "</Collection>\n</VTKFile>\n";
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = std::path::PathBuf::from(tmp);
    std::fs::write(&tmp, text).map_err(|e| Error::io("writing", &tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| Error::io("writing", path, e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read;

    /// Reads back an array written by [`compressed`].
    fn decompressed(bytes: &[u8]) -> (Vec<u64>, Vec<u8>) {
        let word = |k: usize| u64::from_le_bytes(bytes[8 * k..8 * k + 8].try_into().unwrap());
        let n = word(0) as usize;
        let header: Vec<u64> = (0..3 + n).map(word).collect();
        let mut at = 8 * (3 + n);
        let mut out = Vec::new();
        for &size in &header[3..] {
            let mut z = flate2::read::ZlibDecoder::new(&bytes[at..at + size as usize]);
            z.read_to_end(&mut out).unwrap();
            at += size as usize;
        }
        assert_eq!(at, bytes.len());
        (header, out)
    }

    #[test]
    fn arrays_are_compressed_in_blocks_as_vtk_reads_them() {
        for len in [0, 1, BLOCK_BYTES - 1, BLOCK_BYTES, 2 * BLOCK_BYTES + 5] {
            let raw: Vec<u8> = (0..len).map(|i| (i * 7 % 251) as u8).collect();
            let (header, back) = decompressed(&compressed(&raw).unwrap());
            assert_eq!(back, raw, "{len} bytes");
            let blocks = len.div_ceil(BLOCK_BYTES) as u64;
            assert_eq!(header[0], blocks, "{len} bytes");
            assert_eq!(header[1], BLOCK_BYTES as u64);
            // The partial last block's size; 0 when the last block is full (or there is none).
            assert_eq!(header[2], (len % BLOCK_BYTES) as u64, "{len} bytes");
        }
    }

    #[test]
    fn a_collection_is_replaced_whole_and_leaves_no_temporary_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("frames_U0.500.pvd");
        let entry = |k: usize| FrameEntry {
            time_s: 0.5 * k as Real,
            part: 0,
            file: format!("frames/U0.500/floes_{k:04}.vtp"),
        };
        write_pvd(&[entry(0)], &path).unwrap();
        write_pvd(&[entry(0), entry(1)], &path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("floes_0001.vtp") && text.ends_with("</VTKFile>\n"));
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1, "{names:?}");
    }
}
