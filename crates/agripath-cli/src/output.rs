//! Files written whole or not at all, safely.
//!
//! Every file of a run is first written into a private staging folder created inside its
//! target folder (`.agripath-XXXXXX`, a random name made exclusively, mode 0700, so no other
//! user can plant a link there), and only when every file of the run is complete are they
//! renamed into place, one rename each. A failure, a refused export, SIGINT or SIGTERM
//! removes the staging folders and leaves the targets as they were. A target folder is
//! locked for the run (`.agripath.lock`, an advisory lock the system releases when the
//! process ends): a second run into the same folder is refused, not mixed.

use std::fmt::Write as _;
use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use agripath::compare::Comparison;
use agripath::Plan;
use anyhow::{bail, Context, Result};

/// Staging folders and lock files of this process, removed on SIGINT and SIGTERM.
static CLEANUP: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Removes every staging folder and lock file of this process and exits (130) on SIGINT
/// or SIGTERM, so an interrupted run leaves nothing behind.
pub fn clean_up_on_signals() {
    let _ = ctrlc::set_handler(|| {
        if let Ok(list) = CLEANUP.lock() {
            for p in list.iter() {
                if p.is_dir() {
                    let _ = fs::remove_dir_all(p);
                } else {
                    let _ = fs::remove_file(p);
                }
            }
        }
        eprintln!("interrupted: no output written");
        std::process::exit(130);
    });
}

fn register(p: &Path) {
    if let Ok(mut list) = CLEANUP.lock() {
        list.push(p.to_path_buf());
    }
}

fn unregister(p: &Path) {
    if let Ok(mut list) = CLEANUP.lock() {
        list.retain(|q| q != p);
    }
}

/// Writes `text` to standard output. A reader that has gone away (a pipe into `head`, say)
/// is no error and no panic: there is nobody left to tell, so the rest is dropped.
pub fn print(text: &str) -> Result<()> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.context("cannot write to standard output"),
    }
}

/// Creates the output folder (and parents) if needed.
pub fn prepare_dir(dir: &Path) -> Result<()> {
    fs::create_dir_all(dir).with_context(|| format!("{}: cannot create the folder", dir.display()))
}

/// One target folder of a run: its lock, its staging folder, the files staged for it.
struct Target {
    dir: PathBuf,
    lock_path: PathBuf,
    _lock: fs::File,
    staging: tempfile::TempDir,
    staged: Vec<(PathBuf, PathBuf)>,
}

impl Drop for Target {
    fn drop(&mut self) {
        unregister(self.staging.path());
        unregister(&self.lock_path);
        let _ = fs::remove_file(&self.lock_path);
    }
}

/// The files of one run, staged until [`Outputs::commit`].
#[derive(Default)]
pub struct Outputs {
    targets: Vec<Target>,
}

/// Opens (creating) `path` without following a link, refusing anything but a plain file.
fn open_lock(path: &Path) -> Result<fs::File> {
    use std::os::unix::fs::OpenOptionsExt;
    let f = fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .custom_flags(libc::O_NOFOLLOW)
        .open(path)
        .with_context(|| {
            format!(
                "{}: cannot open the lock file (a link or not a plain file?)",
                path.display()
            )
        })?;
    if !f.metadata().map(|m| m.is_file()).unwrap_or(false) {
        bail!("{}: the lock file is not a plain file", path.display());
    }
    Ok(f)
}

impl Outputs {
    /// No files yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Locks `dir` for this run now (before planning), refusing a folder in use.
    pub fn reserve(&mut self, dir: &Path) -> Result<()> {
        self.target(dir).map(|_| ())
    }

    /// The target for folder `dir`, locked and with its staging folder, made on first use.
    fn target(&mut self, dir: &Path) -> Result<&mut Target> {
        prepare_dir(dir)?;
        let dir = fs::canonicalize(dir)
            .with_context(|| format!("{}: cannot resolve the folder", dir.display()))?;
        if let Some(i) = self.targets.iter().position(|t| t.dir == dir) {
            return Ok(&mut self.targets[i]);
        }
        let lock_path = dir.join(".agripath.lock");
        let lock = open_lock(&lock_path)?;
        match lock.try_lock() {
            Ok(()) => {}
            Err(fs::TryLockError::WouldBlock) => bail!(
                "{}: another agripath run is writing into this folder; wait for it or choose another folder",
                dir.display()
            ),
            Err(fs::TryLockError::Error(e)) => {
                return Err(e).with_context(|| format!("{}: cannot lock", lock_path.display()))
            }
        }
        register(&lock_path);
        // Holding the lock, any staging folder here is a killed run's: remove it.
        if let Ok(entries) = fs::read_dir(&dir) {
            for e in entries.flatten() {
                let stale = e.file_name().to_string_lossy().starts_with(".agripath-")
                    && e.file_type().map(|t| t.is_dir()).unwrap_or(false);
                if stale {
                    let _ = fs::remove_dir_all(e.path());
                }
            }
        }
        let staging = tempfile::Builder::new()
            .prefix(".agripath-")
            .tempdir_in(&dir)
            .with_context(|| format!("{}: cannot create a staging folder", dir.display()))?;
        register(staging.path());
        self.targets.push(Target {
            dir,
            lock_path,
            _lock: lock,
            staging,
            staged: Vec::new(),
        });
        let last = self.targets.len() - 1;
        Ok(&mut self.targets[last])
    }

    /// A path in the staging folder of `dir` where the file `name` of `dir` is to be made
    /// (by a writer that takes a path, such as a figure's); [`Outputs::commit`] moves it.
    pub fn stage(&mut self, dir: &Path, name: &str) -> Result<PathBuf> {
        if name.is_empty()
            || name.contains('/')
            || name == ".agripath.lock"
            || name.starts_with(".agripath-")
        {
            bail!("{name}: not a file name agripath writes (reserved or with a folder)");
        }
        let t = self.target(dir)?;
        let staged = t.staging.path().join(name);
        let target = t.dir.join(name);
        refuse_unplain(&target)?;
        if let Some(i) = t.staged.iter().position(|(_, f)| *f == target) {
            t.staged.remove(i);
        }
        t.staged.push((staged.clone(), target));
        Ok(staged)
    }

    /// Writes `contents` as the file `name` of `dir` (staged: created exclusively, never
    /// through a link, synced to disk).
    pub fn write(&mut self, dir: &Path, name: &str, contents: &[u8]) -> Result<()> {
        let staged = self.stage(dir, name)?;
        let _ = fs::remove_file(&staged);
        let mut f = fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&staged)
            .with_context(|| format!("{}: cannot create", dir.join(name).display()))?;
        f.write_all(contents)
            .and_then(|_| f.sync_all())
            .with_context(|| format!("{}: cannot write", dir.join(name).display()))
    }

    /// Writes the file at `path` (see [`Outputs::write`]).
    pub fn write_path(&mut self, path: &Path, contents: &[u8]) -> Result<()> {
        let (dir, name) = split(path)?;
        self.write(&dir, &name, contents)
    }

    /// Moves every staged file into place, after checking that each was made; then removes
    /// the staging folders and locks. Nothing is moved if a staged file is missing.
    pub fn commit(mut self) -> Result<()> {
        for t in &self.targets {
            for (staged, target) in &t.staged {
                if !staged.is_file() {
                    bail!("{}: was not written", target.display());
                }
            }
        }
        // A SIGINT or SIGTERM now waits for the renames to finish (its handler takes the
        // same lock), so an interrupted commit still leaves every file or none.
        let _hold = CLEANUP.lock();
        for t in &mut self.targets {
            for (staged, target) in &t.staged {
                fs::rename(staged, target)
                    .with_context(|| format!("{}: cannot move into place", target.display()))?;
            }
            t.staged.clear();
        }
        drop(_hold);
        Ok(())
    }
}

/// An output path that exists and is not a plain file (or a link, which a rename replaces,
/// not follows) is refused by name: a folder, a device, a pipe or a socket would be replaced
/// by a file (or, for a folder, files written beside it).
pub fn refuse_unplain(path: &Path) -> Result<()> {
    let Ok(m) = fs::symlink_metadata(path) else {
        return Ok(());
    };
    let t = m.file_type();
    if t.is_file() || t.is_symlink() {
        return Ok(());
    }
    use std::os::unix::fs::FileTypeExt;
    let what = if t.is_dir() {
        "a folder"
    } else if t.is_fifo() {
        "a pipe (FIFO)"
    } else if t.is_socket() {
        "a socket"
    } else if t.is_block_device() || t.is_char_device() {
        "a device"
    } else {
        "not a plain file"
    };
    bail!(
        "{}: is {what}; agripath writes only a plain file or a new path (give a file name)",
        path.display()
    )
}

/// A file path's folder (`.` when none) and file name (refused where the path exists and
/// is not a plain file, [`refuse_unplain`]).
pub fn split(path: &Path) -> Result<(PathBuf, String)> {
    refuse_unplain(path)?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .with_context(|| format!("{}: not a file name", path.display()))?
        .to_string();
    Ok((dir, name))
}

/// Writes every `(name, contents)` into `dir`; on any failure none of them is left.
pub fn write_all_bytes(dir: &Path, files: &[(&str, &[u8])]) -> Result<()> {
    let mut out = Outputs::new();
    for (name, contents) in files {
        out.write(dir, name, contents)?;
    }
    out.commit()
}

/// The sampled path as CSV: index, distance along, x, y, z.
pub fn path_csv(plan: &Plan) -> String {
    let mut s = String::from("index,along_m,x_m,y_m,z_m\n");
    let mut along = 0.0;
    let mut prev = plan.measured.path.first().copied();
    for (i, p) in plan.measured.path.iter().enumerate() {
        if let Some(q) = prev {
            along += ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
        }
        prev = Some(*p);
        let _ = writeln!(s, "{i},{along:.3},{:.3},{:.3},{:.3}", p[0], p[1], p[2]);
    }
    s
}

/// Best cost after each iteration as CSV.
pub fn history_csv(plan: &Plan) -> String {
    let mut s = String::from("iteration,best_cost\n");
    for (i, c) in plan.run.history.iter().enumerate() {
        let _ = writeln!(s, "{},{c}", i + 1);
    }
    s
}

/// One line per run: the run's figures.
pub fn runs_csv(c: &Comparison) -> String {
    let mut s = String::from(
        "algorithm,run,seed,best_cost,length_m,feasible,converged_iteration,converge_evaluations,converge_time_s,time_s,evaluations,iterations\n",
    );
    for r in &c.records {
        let _ = writeln!(
            s,
            "{},{},{},{},{:.3},{},{},{},{:.6},{:.6},{},{}",
            r.algorithm,
            r.run,
            r.seed,
            r.best_cost,
            r.length_m,
            r.feasible,
            r.converged_iteration,
            r.converge_evaluations,
            r.converge_time_s,
            r.time_s,
            r.evaluations,
            r.iterations
        );
    }
    s
}

/// One line per iteration of every run: the convergence histories.
pub fn histories_csv(c: &Comparison) -> String {
    let mut s = String::from("algorithm,run,seed,iteration,evaluations,best_cost\n");
    for r in &c.records {
        for (i, (cost, evals)) in r.history.iter().zip(&r.evaluations_at).enumerate() {
            let _ = writeln!(
                s,
                "{},{},{},{},{evals},{cost}",
                r.algorithm,
                r.run,
                r.seed,
                i + 1
            );
        }
    }
    s
}
