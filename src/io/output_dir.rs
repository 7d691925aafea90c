//! An output folder that appears only when complete, and survives a killed run.
//!
//! - Files are written into a sibling staging folder, `.<name>.partial-<pid>-<n>`, locked by its
//!   run for as long as the run lives (an advisory lock on its `.lock` file).
//! - Every change to the set of staging folders happens under the folder's commit lock,
//!   `.<name>.lock` in the parent: making one (with its lock taken), removing dead ones, and
//!   `commit`, which swaps one into place. So two runs into the same folder commit one after
//!   the other, each a whole result, and a run never sees another's staging folder half made.
//! - A run killed while computing leaves its staging folder; the next run into the same folder
//!   removes every staging folder whose lock no live run holds. A run killed between the two
//!   renames of a commit leaves the older result as `.<name>.old-<pid>`; the next commit
//!   restores it (if the target is missing) or removes it.

use std::fs::{File, TryLockError};
use std::path::{Path, PathBuf};

/// An output folder in the making.
pub struct OutputDir {
    target: PathBuf,
    staging: PathBuf,
    /// Held for the run's life: the staging folder's lock.
    _lock: File,
    committed: bool,
}

fn parts(target: &Path) -> (PathBuf, String) {
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let parent = target
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .to_path_buf();
    (parent, name)
}

/// An I/O error that names the path it concerns.
fn at(path: &Path) -> impl Fn(std::io::Error) -> std::io::Error + '_ {
    move |e| std::io::Error::new(e.kind(), format!("{}: {e}", path.display()))
}

/// Takes the commit lock of `name` in `parent` (held until the file is dropped).
fn commit_lock(parent: &Path, name: &str) -> std::io::Result<File> {
    let path = parent.join(format!(".{name}.lock"));
    let lock = File::create(&path).map_err(at(&path))?;
    lock.lock().map_err(at(&path))?;
    Ok(lock)
}

impl OutputDir {
    /// Prepares a locked staging folder beside `target`, after removing the staging folders of
    /// runs into `target` that died.
    pub fn create(target: &Path) -> std::io::Result<Self> {
        let (parent, name) = parts(target);
        std::fs::create_dir_all(&parent).map_err(at(&parent))?;
        // Under the commit lock, a staging folder whose lock is free (or that has no lock
        // file) is a dead run's: a live run made its folder and took its lock under this lock.
        let _guard = commit_lock(&parent, &name)?;
        remove_stale(&parent, &name)?;
        // Unique to this run (and to each folder this process makes: the Python bindings may
        // write from several threads).
        static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let staging = parent.join(format!(".{name}.partial-{}-{n}", std::process::id()));
        std::fs::create_dir(&staging).map_err(at(&staging))?;
        let lock_path = staging.join(".lock");
        let lock = File::create(&lock_path).map_err(at(&lock_path))?;
        lock.lock().map_err(at(&lock_path))?;
        Ok(OutputDir {
            target: target.to_path_buf(),
            staging,
            _lock: lock,
            committed: false,
        })
    }

    /// Writes one file into the staging folder.
    pub fn write(&self, file: &str, contents: &[u8]) -> std::io::Result<()> {
        let path = self.staging.join(file);
        std::fs::write(&path, contents).map_err(at(&path))
    }

    /// A file to write into the staging folder piece by piece (buffered).
    pub fn create_file(&self, file: &str) -> std::io::Result<std::io::BufWriter<File>> {
        let path = self.staging.join(file);
        Ok(std::io::BufWriter::new(
            File::create(&path).map_err(at(&path))?,
        ))
    }

    /// Swaps the staging folder into place, replacing an older result, under the folder's
    /// commit lock.
    pub fn commit(mut self) -> std::io::Result<PathBuf> {
        let (parent, name) = parts(&self.target);
        let _guard = commit_lock(&parent, &name)?;
        recover_interrupted_commit(&parent, &name, &self.target)?;
        let lock_path = self.staging.join(".lock");
        std::fs::remove_file(&lock_path).map_err(at(&lock_path))?;
        let old = parent.join(format!(".{name}.old-{}", std::process::id()));
        if self.target.exists() {
            std::fs::rename(&self.target, &old).map_err(at(&self.target))?;
        }
        if let Err(e) = std::fs::rename(&self.staging, &self.target) {
            if old.exists() {
                let _ = std::fs::rename(&old, &self.target);
            }
            return Err(at(&self.staging)(e));
        }
        if old.exists() {
            std::fs::remove_dir_all(&old).map_err(at(&old))?;
        }
        self.committed = true;
        Ok(self.target.clone())
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

/// Removes the staging folders of `name` whose lock no live run holds. Called under the
/// commit lock, so a folder without a lock file is a run's that died while making it, or while
/// committing it (whose older result `recover_interrupted_commit` restores).
fn remove_stale(parent: &Path, name: &str) -> std::io::Result<()> {
    let prefix = format!(".{name}.partial-");
    for entry in std::fs::read_dir(parent).map_err(at(parent))?.flatten() {
        let file_name = entry.file_name().to_string_lossy().into_owned();
        if !file_name.starts_with(&prefix) {
            continue;
        }
        let path = entry.path();
        let lock_path = path.join(".lock");
        let stale = match File::open(&lock_path) {
            Ok(f) => match f.try_lock() {
                Ok(()) => true,
                Err(TryLockError::WouldBlock) => false,
                Err(TryLockError::Error(e)) => return Err(at(&lock_path)(e)),
            },
            Err(_) => true,
        };
        if stale {
            let _ = std::fs::remove_dir_all(&path);
        }
    }
    Ok(())
}

/// Under the commit lock, an `.old-*` folder belongs to a commit that was interrupted: it is
/// the older result, restored if the target is missing, removed otherwise.
fn recover_interrupted_commit(parent: &Path, name: &str, target: &Path) -> std::io::Result<()> {
    let prefix = format!(".{name}.old-");
    for entry in std::fs::read_dir(parent).map_err(at(parent))?.flatten() {
        if !entry.file_name().to_string_lossy().starts_with(&prefix) {
            continue;
        }
        let path = entry.path();
        if target.exists() {
            std::fs::remove_dir_all(&path).map_err(at(&path))?;
        } else {
            std::fs::rename(&path, target).map_err(at(&path))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("maglev-outdir-{}-{tag}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_dead_runs_staging_folder_is_removed_and_a_live_ones_is_kept() {
        let dir = scratch("stale");
        let target = dir.join("report");
        // A dead run's folder: its lock file exists and nobody holds it.
        let dead = dir.join(".report.partial-999999");
        std::fs::create_dir_all(&dead).unwrap();
        std::fs::write(dead.join(".lock"), b"").unwrap();
        std::fs::write(dead.join("summary.json"), b"{ cut sh").unwrap();
        // A live run's: held by this OutputDir.
        let live = OutputDir::create(&target).unwrap();
        assert!(!dead.exists(), "the dead run's staging folder is removed");
        let other = OutputDir::create(&dir.join("report")).unwrap();
        assert!(live.staging.exists(), "a live run's folder is kept");
        drop(other);
        live.write("a.txt", b"1").unwrap();
        let written = live.commit().unwrap();
        assert_eq!(std::fs::read(written.join("a.txt")).unwrap(), b"1");
        assert!(!written.join(".lock").exists());
    }

    #[test]
    fn an_interrupted_commit_restores_the_older_result() {
        let dir = scratch("interrupted");
        let target = dir.join("report");
        // Killed between the renames: the target moved aside, the new one not yet in place.
        let old = dir.join(".report.old-424242");
        std::fs::create_dir_all(&old).unwrap();
        std::fs::write(old.join("summary.json"), b"older").unwrap();
        let out = OutputDir::create(&target).unwrap();
        out.write("summary.json", b"newer").unwrap();
        out.commit().unwrap();
        assert_eq!(
            std::fs::read(target.join("summary.json")).unwrap(),
            b"newer"
        );
        assert!(!old.exists());
        // Killed before the commit: the next commit restores the older result first.
        let old = dir.join(".report.old-434343");
        std::fs::rename(&target, &old).unwrap();
        recover_interrupted_commit(&dir, "report", &target).unwrap();
        assert_eq!(
            std::fs::read(target.join("summary.json")).unwrap(),
            b"newer"
        );
    }

    #[test]
    fn runs_into_one_folder_at_once_each_commit_a_whole_result() {
        // Before making a staging folder and taking its lock happened under the commit lock,
        // one run could find another's lock file made and not yet locked, take it for a dead
        // run's and remove the folder: 8 to 12 of these 2400 runs failed so, in three tries.
        let dir = scratch("concurrent");
        let target = dir.join("report");
        let runs: Vec<_> = (0..8)
            .map(|i| {
                let target = target.clone();
                std::thread::spawn(move || {
                    (0..300)
                        .filter(|k| {
                            let run = || -> std::io::Result<PathBuf> {
                                let out = OutputDir::create(&target)?;
                                let text = format!("{i}-{k}");
                                out.write("a.txt", text.as_bytes())?;
                                out.write("b.txt", text.as_bytes())?;
                                out.commit()
                            };
                            run().is_err()
                        })
                        .count()
                })
            })
            .collect();
        let failed: usize = runs.into_iter().map(|r| r.join().unwrap()).sum();
        assert_eq!(failed, 0, "every run commits");
        let a = std::fs::read(target.join("a.txt")).unwrap();
        assert_eq!(
            a,
            std::fs::read(target.join("b.txt")).unwrap(),
            "one run's whole result"
        );
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains(".partial-") || n.contains(".old-"))
            .collect();
        assert!(left.is_empty(), "nothing left beside it: {left:?}");
    }

    #[test]
    fn a_staging_folder_without_its_lock_file_is_a_dead_runs() {
        // Under the commit lock no live run's folder lacks its lock file, so such a folder is
        // removed at once (it used to wait 60 s, guarding a window that the lock now closes).
        let dir = scratch("lockless");
        let dead = dir.join(".report.partial-999998");
        std::fs::create_dir_all(&dead).unwrap();
        let _out = OutputDir::create(&dir.join("report")).unwrap();
        assert!(!dead.exists());
    }
}
