//! The survey's profile files, written with the work they record:
//! - `DIR/paths.csv` — `a,b,image,s,energy_r,attempt`: every image of every
//!   band, tagged with the 0-based index of its row in `attempts.csv`;
//! - `DIR/probes.csv` — `name,from,to,step,s,energy_r,force`: every state
//!   of every probe, tagged with the seed's name in `seeds_done.txt`.
//!
//! Each file is rewritten atomically *before* the attempt or seed it belongs
//! to is recorded. A kill between the two leaves rows whose attempt or seed
//! is not on disk; they are dropped on the next open, and the work is done
//! again. So after any kill the files hold exactly the profiles of the work
//! the database says is done. (Files written before the `attempt` column
//! existed are read with every row kept.)

use std::path::{Path, PathBuf};

use super::seeds::Seeds;
use crate::error::Result;
use crate::landscape::table::Table;

/// One stored or attempted path.
#[derive(Clone, Debug, PartialEq)]
pub struct PathRecord {
    /// Minima at the ends of the band (database ids).
    pub a: usize,
    /// See `a`.
    pub b: usize,
    /// Eq. 3.4 coordinate `s` of every image, from the unbuckled state.
    pub s: Vec<f64>,
    /// `E_r` of every image.
    pub energy_r: Vec<f64>,
    /// String barrier `E_r(ts) − E_r(a)` on the band.
    pub string_barrier: f64,
    /// NEB barrier on the band, when run.
    pub neb_barrier: Option<f64>,
    /// Stored transition state (database id), if the refinement gave one.
    pub ts: Option<usize>,
    /// The engine's outcome word (`connected-1`, `ts-stored-2`, `ts-known-5`,
    /// `no-interior-maximum`, …; counts or ids as
    /// [`crate::landscape::connect::Outcome`] writes them).
    pub outcome: String,
    /// Wall-clock seconds (band relaxation, refinement, descent).
    pub seconds: f64,
}

/// A probe curve (for the energy-vs-s plot).
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeRecord {
    /// Seed name.
    pub name: String,
    /// Probed minimum and released minimum (database ids).
    pub from: usize,
    /// See `from`.
    pub to: usize,
    /// Eq. 3.4 coordinate `s` (from the unbuckled state) of every probing state.
    pub s: Vec<f64>,
    /// `E_r` of every probing state (elastic energy only).
    pub energy_r: Vec<f64>,
    /// Indenter force (inward) of every probing state.
    pub force: Vec<f64>,
}

/// A band's profile as `paths.csv` holds it.
#[derive(Clone, Debug, PartialEq)]
pub struct PathProfile {
    /// The attempt (row of `attempts.csv`) it belongs to; `None` in files
    /// written before that column.
    pub attempt: Option<usize>,
    /// Minima at the band's ends.
    pub a: usize,
    /// See `a`.
    pub b: usize,
    /// `s` of every image.
    pub s: Vec<f64>,
    /// `E_r` of every image.
    pub energy_r: Vec<f64>,
}

/// Header of `paths.csv`.
pub const PATHS_HEADER: [&str; 6] = ["a", "b", "image", "s", "energy_r", "attempt"];
/// Header of `probes.csv`.
pub const PROBES_HEADER: [&str; 7] = ["name", "from", "to", "step", "s", "energy_r", "force"];

/// The two profile files of a survey directory, in memory.
#[derive(Debug)]
pub struct SurveyLog {
    dir: PathBuf,
    /// Lines of `paths.csv` without the header, in file order.
    path_lines: Vec<String>,
    /// Lines of `probes.csv` without the header, in file order.
    probe_lines: Vec<String>,
}

impl SurveyLog {
    /// Reads the files of `dir`, dropping the rows of attempts beyond
    /// `attempts` and of seeds not in `seeds` (work a kill interrupted).
    pub(crate) fn open(dir: &Path, attempts: usize, seeds: &Seeds) -> Result<Self> {
        let mut path_lines = Vec::new();
        for (_, row, has_attempt) in read_rows(&dir.join("paths.csv"), &PATHS_HEADER[..5])? {
            let keep = !has_attempt || row[5].trim().parse::<usize>().is_ok_and(|k| k < attempts);
            if keep {
                path_lines.push(row_line(&row, has_attempt));
            }
        }
        let mut probe_lines = Vec::new();
        for (_, row, _) in read_rows(&dir.join("probes.csv"), &PROBES_HEADER)? {
            if seeds.contains(&row[0]) {
                probe_lines.push(row.join(","));
            }
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            path_lines,
            probe_lines,
        })
    }

    /// Adds the band of `rec`, belonging to attempt `attempt`, and rewrites `paths.csv`.
    pub(crate) fn add_path(&mut self, rec: &PathRecord, attempt: usize) -> Result<()> {
        for (k, (s, e)) in rec.s.iter().zip(&rec.energy_r).enumerate() {
            self.path_lines
                .push(format!("{},{},{k},{s:.6},{e:.8},{attempt}", rec.a, rec.b));
        }
        write(&self.dir.join("paths.csv"), &PATHS_HEADER, &self.path_lines)
    }

    /// Adds the probe `rec` and rewrites `probes.csv`.
    pub(crate) fn add_probe(&mut self, rec: &ProbeRecord) -> Result<()> {
        for k in 0..rec.s.len() {
            self.probe_lines.push(format!(
                "{},{},{},{k},{:.6},{:.8},{:.6e}",
                rec.name, rec.from, rec.to, rec.s[k], rec.energy_r[k], rec.force[k]
            ));
        }
        write(
            &self.dir.join("probes.csv"),
            &PROBES_HEADER,
            &self.probe_lines,
        )
    }
}

/// The parsed profile file `path` (`None` when absent; a regular file
/// inside its directory, with a header starting with `fixed`).
fn read_table(path: &Path, fixed: &[&str]) -> Result<Option<Table>> {
    if !crate::io::exists(path) {
        return Ok(None);
    }
    crate::io::check_regular_file(path, path.parent())?;
    let text = crate::io::read_text(path)?;
    Table::parse(path, &text, fixed).map(Some)
}

/// Whether a parsed `paths.csv` has the `attempt` column.
fn has_attempt(t: &Table) -> bool {
    t.header.get(5).is_some_and(|h| h == "attempt")
}

/// Rows of a profile file (none when it is absent): `(line, fields, has
/// the 6th 'attempt' column)`; the header must start with `fixed`.
fn read_rows(path: &Path, fixed: &[&str]) -> Result<Vec<(usize, Vec<String>, bool)>> {
    let Some(t) = read_table(path, fixed)? else {
        return Ok(Vec::new());
    };
    let with = has_attempt(&t);
    Ok(t.rows
        .into_iter()
        .map(|(line, row)| (line, row, with))
        .collect())
}

/// A `paths.csv` row in today's layout (old rows get an empty attempt).
fn row_line(row: &[String], has_attempt: bool) -> String {
    if has_attempt {
        row[..6].join(",")
    } else {
        format!("{},", row[..5].join(","))
    }
}

fn write(path: &Path, header: &[&str], lines: &[String]) -> Result<()> {
    let mut text = header.join(",");
    text.push('\n');
    for l in lines {
        text.push_str(l);
        text.push('\n');
    }
    crate::io::write_atomic(path, text.as_bytes())
}

/// The band profiles of a survey directory's `paths.csv` (empty when
/// absent), one per band in file order; a read-only view for plots.
pub fn read_path_profiles(dir: &Path) -> Result<Vec<PathProfile>> {
    let mut out: Vec<PathProfile> = Vec::new();
    let Some(t) = read_table(&dir.join("paths.csv"), &PATHS_HEADER[..5])? else {
        return Ok(out);
    };
    let has_attempt = has_attempt(&t);
    for (line, row) in &t.rows {
        let (a, b, image) = (
            t.usize(*line, row, 0)?,
            t.usize(*line, row, 1)?,
            t.usize(*line, row, 2)?,
        );
        let attempt = if has_attempt && !row[5].trim().is_empty() {
            Some(t.usize(*line, row, 5)?)
        } else {
            None
        };
        let (s, e) = (t.f64(*line, row, 3)?, t.f64(*line, row, 4)?);
        let same = out
            .last()
            .is_some_and(|p| image > 0 && (p.a, p.b, p.attempt) == (a, b, attempt));
        if !same {
            out.push(PathProfile {
                attempt,
                a,
                b,
                s: Vec::new(),
                energy_r: Vec::new(),
            });
        }
        let p = out.last_mut().expect("pushed");
        p.s.push(s);
        p.energy_r.push(e);
    }
    Ok(out)
}

/// A probe's profile as `probes.csv` holds it.
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeProfile {
    /// The probe seed's name.
    pub name: String,
    /// `s` of every probing state.
    pub s: Vec<f64>,
    /// `E_r` of every probing state.
    pub energy_r: Vec<f64>,
}

/// The probe profiles of a survey directory's `probes.csv` (empty when
/// absent), one per probe in file order.
pub fn read_probe_profiles(dir: &Path) -> Result<Vec<ProbeProfile>> {
    let mut out: Vec<ProbeProfile> = Vec::new();
    let Some(t) = read_table(&dir.join("probes.csv"), &PROBES_HEADER)? else {
        return Ok(out);
    };
    for (line, row) in &t.rows {
        let step = t.usize(*line, row, 3)?;
        let (s, e) = (t.f64(*line, row, 4)?, t.f64(*line, row, 5)?);
        if step == 0 || out.last().is_none_or(|p| p.name != row[0]) {
            out.push(ProbeProfile {
                name: row[0].clone(),
                s: Vec::new(),
                energy_r: Vec::new(),
            });
        }
        let p = out.last_mut().expect("pushed");
        p.s.push(s);
        p.energy_r.push(e);
    }
    Ok(out)
}
