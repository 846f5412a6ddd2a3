//! The seeds a survey has run: `DIR/seeds_done.txt`, one `name child_id|-`
//! per line (`-`: the seed gave no minimum), rewritten atomically after
//! each seed, so a resumed survey skips exactly the seeds already done.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::error::{DsmError, Result};

/// The file's name inside the database directory.
pub const SEEDS_FILE: &str = "seeds_done.txt";

/// The seeds already run and the minimum each gave.
#[derive(Debug)]
pub(crate) struct Seeds {
    path: PathBuf,
    done: BTreeMap<String, Option<usize>>,
}

impl Seeds {
    /// Reads `DIR/seeds_done.txt` (absent: no seed done). Every line must
    /// be `name child` with `child` a minimum id below `minima` or `-`;
    /// anything else is an error naming the file and the 1-based line.
    pub(crate) fn open(dir: &Path, minima: usize) -> Result<Self> {
        let path = dir.join(SEEDS_FILE);
        let mut done = BTreeMap::new();
        if crate::io::exists(&path) {
            crate::io::check_regular_file(&path, Some(dir))?;
            let text = crate::io::read_text(&path)?;
            for (k, line) in text.lines().enumerate() {
                let bad = |what: String| {
                    DsmError::invalid(format!("{} line {}: {what}", path.display(), k + 1))
                };
                let f: Vec<&str> = line.split_whitespace().collect();
                match f.as_slice() {
                    [] => continue,
                    [name, "-"] => {
                        done.insert(name.to_string(), None);
                    }
                    [name, child] => {
                        let id: usize = child.parse().map_err(|_| {
                            bad(format!(
                                "'{}' is not a minimum id or '-'",
                                crate::limits::echo(child)
                            ))
                        })?;
                        if id >= minima {
                            return Err(bad(format!(
                                "seed {} names minimum {id}, but the database has {minima} \
                                 (minima.csv and seeds_done.txt do not belong together)",
                                crate::limits::echo(name)
                            )));
                        }
                        done.insert(name.to_string(), Some(id));
                    }
                    _ => {
                        return Err(bad(format!(
                            "expected 'name child_id' or 'name -', got '{}'",
                            crate::limits::echo(line)
                        )))
                    }
                }
            }
        }
        Ok(Self { path, done })
    }

    /// Whether seed `name` was run.
    pub(crate) fn contains(&self, name: &str) -> bool {
        self.done.contains_key(name)
    }

    /// The minimum seed `name` gave, if it was run and gave one.
    pub(crate) fn child(&self, name: &str) -> Option<usize> {
        self.done.get(name).copied().flatten()
    }

    /// Records seed `name` (and its minimum) and rewrites the file atomically.
    pub(crate) fn add(&mut self, name: &str, child: Option<usize>) -> Result<()> {
        self.done.insert(name.to_string(), child);
        let text: String = self
            .done
            .iter()
            .map(|(n, c)| match c {
                Some(c) => format!("{n} {c}\n"),
                None => format!("{n} -\n"),
            })
            .collect();
        crate::io::write_atomic(&self.path, text.as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::Seeds;

    fn dir(tag: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("dsm_seeds_{tag}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// Issue 23 item 4: a child id at or beyond the minima count is refused
    /// with the file and line (it used to panic on indexing); so is a
    /// malformed line. A good file round-trips.
    #[test]
    fn child_ids_are_checked() {
        let d = dir("ids");
        std::fs::write(
            d.join("seeds_done.txt"),
            "probe-z0.5 0\nmode0+ -\nrandom1 7\n",
        )
        .unwrap();
        let e = Seeds::open(&d, 5).unwrap_err();
        assert_eq!(
            e.message,
            format!(
                "{} line 3: seed random1 names minimum 7, but the database has 5 \
                 (minima.csv and seeds_done.txt do not belong together)",
                d.join("seeds_done.txt").display()
            )
        );
        std::fs::write(d.join("seeds_done.txt"), "probe0 1 2\n").unwrap();
        let e = Seeds::open(&d, 5).unwrap_err();
        assert!(e
            .message
            .ends_with("line 1: expected 'name child_id' or 'name -', got 'probe0 1 2'"));
        std::fs::write(d.join("seeds_done.txt"), "probe0 x\n").unwrap();
        assert!(Seeds::open(&d, 5)
            .unwrap_err()
            .message
            .ends_with("'x' is not a minimum id or '-'"));
        std::fs::write(d.join("seeds_done.txt"), "a 4\nb -\n").unwrap();
        let mut s = Seeds::open(&d, 5).unwrap();
        assert_eq!(
            (s.child("a"), s.contains("b"), s.child("b")),
            (Some(4), true, None)
        );
        s.add("c", Some(2)).unwrap();
        assert_eq!(
            std::fs::read_to_string(d.join("seeds_done.txt")).unwrap(),
            "a 4\nb -\nc 2\n"
        );
    }
}
