//! Atomic replacement of an output directory.
//!
//! Output is written into a fresh sibling `DIR.tmp-<pid>` (same parent, so a rename is atomic);
//! [`Staging::commit`] then moves an existing DIR aside to `DIR.old-<pid>`, renames the
//! temporary directory to DIR and deletes the old one. Until then DIR is untouched, and a
//! [`Staging`] dropped without a commit deletes its temporary directory, so a failed run leaves
//! DIR exactly as it was and no sibling behind.
//!
//! An existing DIR is replaced only if it is ours: empty, or holding one of [`MARKERS`] (a
//! previous `run` or `paper` output). Anything else is refused as bad input rather than deleted.

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow};

use crate::error::{CliError, CliResult, ResultExt};

/// Files that mark a directory as spacearm output: `summary.json` (run), `index.json` (paper)
/// or `ensemble.json` (ensemble).
pub const MARKERS: [&str; 3] = [crate::output::SUMMARY, "index.json", "ensemble.json"];

/// A temporary output directory that becomes `out` on [`Staging::commit`].
#[derive(Debug)]
pub struct Staging {
    out: PathBuf,
    tmp: PathBuf,
    committed: bool,
    marker: &'static str,
}

impl Staging {
    /// Check that `out` may be replaced and create the empty temporary directory beside it.
    /// `marker` is the file that marks this command's output (one of [`MARKERS`]): only an empty
    /// directory or a previous output of the same command may be replaced.
    pub fn begin(out: &Path, marker: &'static str) -> CliResult<Staging> {
        check_replaceable(out, marker)?;
        let tmp = sibling(out, "tmp")?;
        // the parent may not exist yet
        if let Some(parent) = tmp.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent)
                .with_context(|| format!("cannot create `{}`", parent.display()))
                .failure()?;
        }
        // a leftover of a killed run with the same pid: the name is ours
        if tmp.exists() {
            std::fs::remove_dir_all(&tmp)
                .with_context(|| format!("cannot remove the stale `{}`", tmp.display()))
                .failure()?;
        }
        std::fs::create_dir(&tmp)
            .with_context(|| format!("cannot create `{}`", tmp.display()))
            .failure()?;
        Ok(Staging {
            out: out.to_path_buf(),
            tmp,
            committed: false,
            marker,
        })
    }

    /// The temporary directory to write into.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// Replace `out` by the temporary directory.
    pub fn commit(mut self) -> CliResult<()> {
        // DIR may have changed while we were simulating
        check_replaceable(&self.out, self.marker)?;
        let rename = |from: &Path, to: &Path| {
            std::fs::rename(from, to)
                .with_context(|| {
                    format!("cannot rename `{}` to `{}`", from.display(), to.display())
                })
                .failure()
        };
        if std::fs::symlink_metadata(&self.out).is_ok() {
            // out -> out.old, tmp -> out (put out back if that fails), delete out.old
            let old = sibling(&self.out, "old")?;
            if old.exists() {
                std::fs::remove_dir_all(&old)
                    .with_context(|| format!("cannot remove the stale `{}`", old.display()))
                    .failure()?;
            }
            rename(&self.out, &old)?;
            if let Err(e) = rename(&self.tmp, &self.out) {
                let _ = std::fs::rename(&old, &self.out);
                return Err(e);
            }
            self.committed = true;
            std::fs::remove_dir_all(&old)
                .with_context(|| {
                    format!(
                        "the new output is in `{}` but the old one could not be removed from `{}`",
                        self.out.display(),
                        old.display()
                    )
                })
                .failure()
        } else {
            rename(&self.tmp, &self.out)?;
            self.committed = true;
            Ok(())
        }
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.tmp);
        }
    }
}

/// `DIR.<tag>-<pid>` beside `out`.
fn sibling(out: &Path, tag: &str) -> CliResult<PathBuf> {
    let name = out.file_name().ok_or_else(|| {
        CliError::bad_input(anyhow!(
            "--out `{}` must end in a directory name",
            out.display()
        ))
    })?;
    let mut sibling = OsString::from(name);
    sibling.push(format!(".{tag}-{}", std::process::id()));
    Ok(out.with_file_name(sibling))
}

/// Ok if `out` does not exist, is an empty directory or holds one of [`MARKERS`].
pub fn check_replaceable(out: &Path, marker: &str) -> CliResult<()> {
    let meta = match std::fs::symlink_metadata(out) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => {
            return Err(
                CliError::bad_input(e).context(format!("cannot inspect `{}`", out.display()))
            );
        }
        Ok(_) => std::fs::metadata(out)
            .with_context(|| format!("cannot inspect `{}`", out.display()))
            .bad_input()?,
    };
    if !meta.is_dir() {
        return Err(CliError::bad_input(anyhow!(
            "`{}` exists and is not a directory; refusing to replace it",
            out.display()
        )));
    }
    let empty = std::fs::read_dir(out)
        .with_context(|| format!("cannot read `{}`", out.display()))
        .bad_input()?
        .next()
        .is_none();
    let other = MARKERS
        .iter()
        .find(|m| **m != marker && out.join(m).is_file());
    if let Some(other) = other {
        return Err(CliError::bad_input(anyhow!(
            "`{}` holds the output of another spacearm command (it has {other}); refusing to replace it with this command's output: choose another --out",
            out.display()
        )));
    }
    if empty || out.join(marker).is_file() {
        Ok(())
    } else {
        Err(CliError::bad_input(anyhow!(
            "`{}` exists and is not an output directory of this command (it is not empty and holds no {}); \
             refusing to replace it: remove it or choose another --out",
            out.display(),
            marker
        )))
    }
}
