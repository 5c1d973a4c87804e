//! LAMMPS/LIGGGHTS `read_data` files of atom style granular (sphere): a header with the atom
//! count and the box (`xlo xhi`, `ylo yhi`, `zlo zhi`), an `Atoms` section of
//! `id type diameter density x y z` and an optional `Velocities` section of
//! `id vx vy vz wx wy wz`. Atoms are returned in id order.

use std::path::Path;

use crate::math::{Real, Vector3};

/// One sphere of the file.
#[derive(Clone, Debug, PartialEq)]
pub struct Atom {
    /// Atom id.
    pub id: u64,
    /// Diameter, m.
    pub diameter: Real,
    /// Density, kg/m^3.
    pub density: Real,
    /// Position, m.
    pub x: Vector3,
    /// Velocity, m/s.
    pub v: Vector3,
    /// Angular velocity, rad/s.
    pub w: Vector3,
}

/// A whole data file.
#[derive(Clone, Debug, PartialEq)]
pub struct DataFile {
    /// Box lower corner, m.
    pub lo: Vector3,
    /// Box upper corner, m.
    pub hi: Vector3,
    /// The spheres, by id.
    pub atoms: Vec<Atom>,
}

/// A data file that cannot be read.
#[derive(Debug, thiserror::Error)]
#[error("data file `{path}`, line {line}: {message}")]
pub struct DataError {
    /// The file.
    pub path: String,
    /// 1-based line (0: the file as a whole).
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

/// Reads a data file.
pub fn read(path: &Path) -> Result<DataFile, DataError> {
    let text = std::fs::read_to_string(path).map_err(|e| DataError {
        path: path.display().to_string(),
        line: 0,
        message: e.to_string(),
    })?;
    parse(&text).map_err(|(line, message)| DataError {
        path: path.display().to_string(),
        line,
        message,
    })
}

/// Parses the text of a data file; errors carry the line number.
pub fn parse(text: &str) -> Result<DataFile, (usize, String)> {
    #[derive(PartialEq)]
    enum Section {
        Header,
        Atoms,
        Velocities,
        Other,
    }
    let mut section = Section::Header;
    let mut count: Option<usize> = None;
    let (mut lo, mut hi) = (Vector3::zeros(), Vector3::zeros());
    let mut seen_box = [false; 3];
    let mut atoms: Vec<Atom> = Vec::new();
    let mut velocities: Vec<(u64, Vector3, Vector3)> = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line_no = k + 1;
        if k == 0 {
            continue; // the title line
        }
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let words: Vec<&str> = line.split_whitespace().collect();
        let num = |s: &str| -> Result<Real, (usize, String)> {
            s.parse::<Real>()
                .map_err(|_| (line_no, format!("`{s}` is not a number")))
        };
        match words[0] {
            "Atoms" => {
                section = Section::Atoms;
                continue;
            }
            "Velocities" => {
                section = Section::Velocities;
                continue;
            }
            w if w.chars().next().is_some_and(|c| c.is_ascii_alphabetic()) => {
                section = Section::Other;
                continue;
            }
            _ => {}
        }
        match section {
            Section::Header => {
                if words.len() == 2 && words[1] == "atoms" {
                    count =
                        Some(words[0].parse().map_err(|_| {
                            (line_no, format!("`{}` is not an atom count", words[0]))
                        })?);
                } else if words.len() == 4 {
                    let axis = match (words[2], words[3]) {
                        ("xlo", "xhi") => 0,
                        ("ylo", "yhi") => 1,
                        ("zlo", "zhi") => 2,
                        _ => continue,
                    };
                    lo[axis] = num(words[0])?;
                    hi[axis] = num(words[1])?;
                    seen_box[axis] = true;
                }
            }
            Section::Atoms => {
                if words.len() < 7 {
                    return Err((
                        line_no,
                        "an atom line needs `id type diameter density x y z`".into(),
                    ));
                }
                let id = words[0]
                    .parse()
                    .map_err(|_| (line_no, format!("`{}` is not an atom id", words[0])))?;
                let (diameter, density) = (num(words[2])?, num(words[3])?);
                if !(diameter > 0.0 && density > 0.0) {
                    return Err((line_no, "diameter and density must be > 0".into()));
                }
                atoms.push(Atom {
                    id,
                    diameter,
                    density,
                    x: Vector3::new(num(words[4])?, num(words[5])?, num(words[6])?),
                    v: Vector3::zeros(),
                    w: Vector3::zeros(),
                });
            }
            Section::Velocities => {
                if words.len() < 7 {
                    return Err((
                        line_no,
                        "a velocity line needs `id vx vy vz wx wy wz`".into(),
                    ));
                }
                let id = words[0]
                    .parse()
                    .map_err(|_| (line_no, format!("`{}` is not an atom id", words[0])))?;
                velocities.push((
                    id,
                    Vector3::new(num(words[1])?, num(words[2])?, num(words[3])?),
                    Vector3::new(num(words[4])?, num(words[5])?, num(words[6])?),
                ));
            }
            Section::Other => {}
        }
    }
    if !seen_box.iter().all(|&b| b) {
        return Err((
            0,
            "the header lacks one of the xlo xhi / ylo yhi / zlo zhi lines".into(),
        ));
    }
    if let Some(c) = count
        && c != atoms.len()
    {
        return Err((
            0,
            format!(
                "the header says {c} atoms, the Atoms section has {}",
                atoms.len()
            ),
        ));
    }
    atoms.sort_by_key(|a| a.id);
    for (id, v, w) in velocities {
        match atoms.binary_search_by_key(&id, |a| a.id) {
            Ok(k) => {
                atoms[k].v = v;
                atoms[k].w = w;
            }
            Err(_) => return Err((0, format!("velocity for unknown atom {id}"))),
        }
    }
    Ok(DataFile { lo, hi, atoms })
}
