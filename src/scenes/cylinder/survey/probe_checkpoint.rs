//! A probe in progress, so a survey killed mid-probe resumes it at its last
//! accepted step: `DIR/probes_in_progress/<seed name>/` holds
//! - `state_<step>.f64` — the relaxed state under the indenter at that step
//!   (free DOFs, the database's coordinate format);
//! - `profile.txt` — `from <id>`, `step <k>`, `pushed <0|1>`, then one
//!   `s energy_r force` line per sample from travel 0 to step `k`.
//!
//! After each step the state file is written first, then the profile
//! (atomically, naming that step), then the previous state file removed; so
//! the profile always names a state file that is complete. The directory is
//! removed once the probe's minimum is recorded in `seeds_done.txt`.

use std::path::{Path, PathBuf};

use crate::error::{DsmError, Result};
use crate::landscape::states;
use crate::scenes::cylinder::states::ProbeStep;

/// The folder of probes in progress inside a database directory.
pub const IN_PROGRESS_DIR: &str = "probes_in_progress";

/// The checkpoint of one probe: where it stands and its profile so far.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ProbeCheckpoint {
    /// The probed minimum (database id).
    pub from: usize,
    /// The last accepted step.
    pub at: ProbeStep,
    /// Eq. 3.4 `s` of samples 0 to `at.step`.
    pub s: Vec<f64>,
    /// `E_r` of the same samples.
    pub energy_r: Vec<f64>,
    /// Indenter force of the same samples.
    pub force: Vec<f64>,
}

/// The checkpoint folder of seed `name` in database directory `db_dir`.
pub(crate) fn dir_of(db_dir: &Path, name: &str) -> PathBuf {
    db_dir.join(IN_PROGRESS_DIR).join(name)
}

fn state_path(dir: &Path, step: usize) -> PathBuf {
    dir.join(format!("state_{step}.f64"))
}

/// Writes `ck` into `dir` (created if absent), in the order the module docs give.
pub(crate) fn write(dir: &Path, ck: &ProbeCheckpoint) -> Result<()> {
    let n = ck.at.step + 1;
    if ck.s.len() != n || ck.energy_r.len() != n || ck.force.len() != n {
        return Err(DsmError::shape(format!(
            "a probe checkpoint at step {} holds {n} samples (got s {}, energy {}, force {})",
            ck.at.step,
            ck.s.len(),
            ck.energy_r.len(),
            ck.force.len()
        )));
    }
    std::fs::create_dir_all(dir).map_err(|e| DsmError::io("create", dir, e))?;
    let previous = read_profile(dir).ok().map(|p| p.step);
    states::write(&state_path(dir, ck.at.step), &ck.at.y)?;
    let mut t = format!(
        "# dsm probe in progress: then s energy_r force per sample from travel 0\nfrom {}\nstep {}\npushed {}\n",
        ck.from,
        ck.at.step,
        u8::from(ck.at.pushed)
    );
    for k in 0..n {
        t.push_str(&format!(
            "{:.17e} {:.17e} {:.17e}\n",
            ck.s[k], ck.energy_r[k], ck.force[k]
        ));
    }
    crate::io::write_atomic(&dir.join("profile.txt"), t.as_bytes())?;
    if let Some(p) = previous.filter(|&p| p != ck.at.step) {
        // a leftover file is harmless (the profile names the state to read)
        let _ = std::fs::remove_file(state_path(dir, p));
    }
    Ok(())
}

/// The parsed `profile.txt`.
struct Profile {
    from: usize,
    step: usize,
    pushed: bool,
    rows: Vec<[f64; 3]>,
}

fn read_profile(dir: &Path) -> Result<Profile> {
    let path = dir.join("profile.txt");
    let text = crate::io::read_text(&path)?;
    let bad = |why: String| DsmError::invalid(format!("{}: {why}", path.display()));
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let mut key = |name: &str| -> Result<usize> {
        let line = lines.next().unwrap_or("");
        line.strip_prefix(name)
            .and_then(|v| v.trim().parse().ok())
            .ok_or_else(|| {
                bad(format!(
                    "expected '{name} <integer>', got '{}'",
                    crate::limits::echo(line)
                ))
            })
    };
    let from = key("from")?;
    let step = key("step")?;
    let pushed = match key("pushed")? {
        0 => false,
        1 => true,
        v => return Err(bad(format!("pushed must be 0 or 1 (got {v})"))),
    };
    let mut rows = Vec::new();
    for line in lines {
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|w| w.parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| bad(format!("not a number in '{}'", crate::limits::echo(line))))?;
        match v.as_slice() {
            [s, e, f] if v.iter().all(|x| x.is_finite()) => rows.push([*s, *e, *f]),
            _ => {
                return Err(bad(format!(
                    "expected three finite numbers 's energy_r force', got '{}'",
                    crate::limits::echo(line)
                )))
            }
        }
    }
    if rows.len() != step + 1 {
        return Err(bad(format!(
            "step {step} needs {} samples, the file has {}",
            step + 1,
            rows.len()
        )));
    }
    Ok(Profile {
        from,
        step,
        pushed,
        rows,
    })
}

/// The checkpoint in `dir`, if one exists for a probe of minimum `from` in a
/// scene of `dim` free DOFs; `None` when there is none. A checkpoint of
/// another minimum or size, or one that does not parse, is an error naming
/// the file (delete the folder to start that probe again).
pub(crate) fn read(dir: &Path, from: usize, dim: usize) -> Result<Option<ProbeCheckpoint>> {
    if !crate::io::exists(&dir.join("profile.txt")) {
        return Ok(None);
    }
    let p = read_profile(dir)?;
    let stale = |why: String| {
        DsmError::invalid(format!(
            "{}: {why}; remove the folder to start this probe again",
            dir.display()
        ))
    };
    if p.from != from {
        return Err(stale(format!(
            "a probe of minimum {} in progress, but this seed probes minimum {from}",
            p.from
        )));
    }
    if p.step == 0 {
        return Err(stale("a checkpoint at step 0".into()));
    }
    let y = states::read(&state_path(dir, p.step))?;
    if y.len() != dim {
        return Err(stale(format!(
            "the state has {} coordinates, the scene {dim}",
            y.len()
        )));
    }
    Ok(Some(ProbeCheckpoint {
        from,
        at: ProbeStep {
            step: p.step,
            pushed: p.pushed,
            y,
        },
        s: p.rows.iter().map(|r| r[0]).collect(),
        energy_r: p.rows.iter().map(|r| r[1]).collect(),
        force: p.rows.iter().map(|r| r[2]).collect(),
    }))
}

/// Removes the checkpoint folder `dir` (absent: nothing to do).
pub(crate) fn remove(dir: &Path) -> Result<()> {
    match std::fs::remove_dir_all(dir) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(DsmError::io("remove", dir, e)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ck(step: usize) -> ProbeCheckpoint {
        ProbeCheckpoint {
            from: 3,
            at: ProbeStep {
                step,
                pushed: step > 1,
                y: vec![0.1 * step as f64, -2.5e-17, 1.0 / 3.0],
            },
            s: (0..=step).map(|k| k as f64 * 0.7).collect(),
            energy_r: (0..=step).map(|k| 5.0 + 1e-9 * k as f64).collect(),
            force: (0..=step).map(|k| -1e-3 * k as f64).collect(),
        }
    }

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("dsm-probe-ck-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn a_checkpoint_reads_back_bit_exact_and_keeps_one_state_file() {
        let d = tmp("roundtrip");
        assert_eq!(read(&d, 3, 3).unwrap(), None);
        write(&d, &ck(1)).unwrap();
        write(&d, &ck(2)).unwrap();
        assert_eq!(read(&d, 3, 3).unwrap(), Some(ck(2)));
        assert!(!state_path(&d, 1).exists());
        assert!(state_path(&d, 2).exists());
        remove(&d).unwrap();
        assert!(!d.exists());
        remove(&d).unwrap();
    }

    #[test]
    fn a_checkpoint_of_another_probe_or_scene_is_refused_with_its_path() {
        let d = tmp("stale");
        write(&d, &ck(2)).unwrap();
        let e = read(&d, 4, 3).unwrap_err().to_string();
        assert!(
            e.contains("minimum 3") && e.contains("remove the folder"),
            "{e}"
        );
        let e = read(&d, 3, 7).unwrap_err().to_string();
        assert!(e.contains("3 coordinates, the scene 7"), "{e}");
        std::fs::write(d.join("profile.txt"), "from 3\nstep 2\npushed 1\n0 1 2\n").unwrap();
        let e = read(&d, 3, 3).unwrap_err().to_string();
        assert!(e.contains("step 2 needs 3 samples"), "{e}");
        std::fs::write(d.join("profile.txt"), "from 3\nstep x\n").unwrap();
        let e = read(&d, 3, 3).unwrap_err().to_string();
        assert!(
            e.contains("profile.txt") && e.contains("step <integer>"),
            "{e}"
        );
        let mut short = ck(2);
        short.s.pop();
        assert!(write(&d, &short).is_err());
        remove(&d).unwrap();
    }
}
