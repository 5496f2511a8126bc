//! Atomic, durable writes: every output of `granlift` appears complete under its final name or
//! not at all, even when the process is killed or the machine loses power.
//!
//! A file is written to a temporary sibling (`tempfile`, same directory so the rename cannot
//! cross filesystems), flushed to disk (`fsync`), renamed over the final name, and the
//! directory holding it is flushed too, so that the rename itself is durable (`tempfile`'s
//! `persist` does neither fsync). A directory of files is built the same way: filled and
//! flushed under a hidden temporary name, then renamed.

use anyhow::{bail, Context};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The directory that holds `path` (`.` for a bare name).
pub fn parent_of(path: &Path) -> &Path {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// Flushes a directory's entries to disk.
pub fn sync_dir(dir: &Path) -> anyhow::Result<()> {
    File::open(dir)
        .and_then(|d| d.sync_all())
        .with_context(|| format!("cannot flush directory {}", dir.display()))
}

/// Writes `contents` to `path` atomically and durably, replacing an existing file.
pub fn write_atomic(path: &Path, contents: &[u8]) -> anyhow::Result<()> {
    let dir = parent_of(path);
    let name = path
        .file_name()
        .with_context(|| format!("output path {} has no file name", path.display()))?;
    // Created 0666 less the umask, as any file the user makes (tempfile's default is 0600).
    let mut tmp = tempfile::Builder::new()
        .prefix(&format!(".{}.", name.to_string_lossy()))
        .suffix(".tmp")
        .permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666))
        .tempfile_in(dir)
        .with_context(|| format!("cannot create a temporary file in {}", dir.display()))?;
    tmp.write_all(contents)
        .and_then(|()| tmp.as_file().sync_all())
        .with_context(|| format!("cannot write {}", path.display()))?;
    // On failure the temporary file is removed when `tmp` drops.
    tmp.persist(path)
        .map_err(|e| e.error)
        .with_context(|| format!("cannot move output to {}", path.display()))?;
    sync_dir(dir)
}

/// Removes what [`write_atomic`] leaves behind when the process is killed outright (SIGKILL,
/// power loss) mid-write: its temporary files `.NAME.XXXXXX.tmp` in `dir` and in the
/// directories below it. For directories this program owns (a run's partial directory).
pub fn remove_stale_temps(dir: &Path) -> anyhow::Result<()> {
    let entries =
        std::fs::read_dir(dir).with_context(|| format!("cannot read {}", dir.display()))?;
    for e in entries {
        let e = e.with_context(|| format!("cannot read {}", dir.display()))?;
        let name = e.file_name().to_string_lossy().into_owned();
        let path = e.path();
        if e.file_type().is_ok_and(|t| t.is_dir()) {
            remove_stale_temps(&path)?;
        } else if name.starts_with('.') && name.ends_with(".tmp") {
            std::fs::remove_file(&path)
                .with_context(|| format!("cannot remove the stale {}", path.display()))?;
        }
    }
    Ok(())
}

/// Writes one file inside a directory being built, flushed to disk.
pub fn write_file_durable(path: &Path, contents: &[u8]) -> anyhow::Result<()> {
    let mut f = File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
    f.write_all(contents)
        .and_then(|()| f.sync_all())
        .with_context(|| format!("cannot write {}", path.display()))
}

/// Whether `dir` exists and holds something (or cannot be read).
pub fn non_empty_dir(dir: &Path) -> bool {
    dir.exists()
        && std::fs::read_dir(dir)
            .map(|mut d| d.next().is_some())
            .unwrap_or(true)
}

/// Moves the finished directory `tmp` to `dir` (which must not exist, or be empty) and flushes
/// both so that the move is durable.
pub fn publish_dir(tmp: &Path, dir: &Path) -> anyhow::Result<()> {
    sync_dir(tmp)?;
    // POSIX rename replaces an empty directory, so a directory reserved empty keeps its name
    // to the end; where that fails, the empty directory is removed first.
    if std::fs::rename(tmp, dir).is_err() {
        if dir.exists() {
            std::fs::remove_dir(dir)
                .with_context(|| format!("cannot replace {} (not empty?)", dir.display()))?;
        }
        std::fs::rename(tmp, dir)
            .with_context(|| format!("cannot move output to {}", dir.display()))?;
    }
    sync_dir(parent_of(dir))
}

/// Checks, before any work, that the existing empty directory `dir` can be replaced by a
/// directory built beside it, and returns the path to build for: a symbolic link is followed
/// (the results go into the directory it names); the current directory and its ancestors,
/// and a directory that cannot be renamed over (a mount point, a parent that cannot be
/// written), are refused with what to give instead. The test is the real thing: an empty
/// directory made beside `dir` is renamed over it, so `dir` is then that directory, still
/// empty.
/// `inner` is the name the refusal suggests for a new directory inside `dir`.
pub fn replaceable_dir(dir: &Path, inner: &str) -> anyhow::Result<PathBuf> {
    let real = std::fs::canonicalize(dir)
        .with_context(|| format!("cannot resolve output directory {}", dir.display()))?;
    let here = std::env::current_dir().context("cannot find the current directory")?;
    let here = std::fs::canonicalize(&here).unwrap_or(here);
    if here.starts_with(&real) {
        bail!(
            "output directory {} is the current directory or holds it: give a new directory inside it, e.g. --out {}",
            dir.display(),
            dir.join(inner).display()
        );
    }
    let name = real
        .file_name()
        .with_context(|| format!("output directory {} has no name", dir.display()))?;
    let probe = parent_of(&real).join(format!(
        ".{}.probe-{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let _ = std::fs::remove_dir(&probe);
    let refused = |e: std::io::Error| {
        anyhow::anyhow!(
            "output directory {} cannot be replaced by a directory built beside it ({e}; a mount point, or a parent that cannot be written?): give a new directory inside it, e.g. --out {}",
            dir.display(),
            dir.join(inner).display()
        )
    };
    std::fs::create_dir(&probe).map_err(refused)?;
    if let Err(e) = std::fs::rename(&probe, &real) {
        let _ = std::fs::remove_dir(&probe);
        return Err(refused(e));
    }
    Ok(real)
}

/// Whether `dir` is a mount point: it lies on another device than its parent, so nothing can
/// be renamed onto it or away from it (EBUSY), however empty it is.
pub fn mount_point(dir: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    let Ok(real) = std::fs::canonicalize(dir) else {
        return false;
    };
    match (
        std::fs::metadata(&real),
        std::fs::metadata(parent_of(&real)),
    ) {
        (Ok(d), Ok(p)) => d.dev() != p.dev(),
        _ => false,
    }
}

/// Whether process `pid` of this host is alive and a granlift: a process id reused since by
/// another program (its executable not this one, and `granlift` nowhere in its command line)
/// does not hold a run. Where that cannot be read, a process that exists counts as alive.
pub fn granlift_alive(pid: u32) -> bool {
    let proc = PathBuf::from(format!("/proc/{pid}"));
    if !proc.exists() {
        return false;
    }
    let (Ok(exe), Ok(cmd)) = (
        std::fs::read_link(proc.join("exe")),
        std::fs::read(proc.join("cmdline")),
    ) else {
        return true;
    };
    std::env::current_exe().is_ok_and(|me| me == exe) || cmd.windows(8).any(|w| w == b"granlift")
}

/// The hidden temporary sibling in which `dir` is built: `.NAME.partial-PID`.
pub fn partial_sibling(dir: &Path) -> anyhow::Result<PathBuf> {
    let name = dir
        .file_name()
        .with_context(|| format!("output directory {} has no name", dir.display()))?
        .to_string_lossy()
        .into_owned();
    Ok(parent_of(dir).join(format!(".{name}.partial-{}", std::process::id())))
}

/// Creates `dir` atomically from the files given; `dir` must not exist or be empty.
pub fn write_dir(dir: &Path, files: &[(String, String)]) -> anyhow::Result<()> {
    if non_empty_dir(dir) {
        bail!("output directory {} exists and is not empty", dir.display());
    }
    let parent = parent_of(dir);
    std::fs::create_dir_all(parent)
        .with_context(|| format!("cannot create {}", parent.display()))?;
    let tmp = partial_sibling(dir)?;
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
    let result = (|| {
        // Files may sit in subdirectories (`points/NAME/fields.csv`).
        let mut subdirs: Vec<PathBuf> = Vec::new();
        for (file, _) in files {
            let parent = Path::new(file).parent().unwrap_or(Path::new(""));
            for p in parent.ancestors().filter(|p| !p.as_os_str().is_empty()) {
                if !subdirs.iter().any(|s| s == p) {
                    std::fs::create_dir_all(tmp.join(p))
                        .with_context(|| format!("cannot create {}", tmp.join(p).display()))?;
                    subdirs.push(p.to_path_buf());
                }
            }
        }
        for (file, contents) in files {
            write_file_durable(&tmp.join(file), contents.as_bytes())?;
        }
        for s in &subdirs {
            sync_dir(&tmp.join(s))?;
        }
        publish_dir(&tmp, dir)
    })();
    if result.is_err() {
        let _ = std::fs::remove_dir_all(&tmp);
    }
    result
}

/// Replaces directory `dir` (which may exist) by one holding `files`, atomically: the new
/// directory is built aside, the old one moved away, the new one moved in, the old removed.
pub fn replace_dir(dir: &Path, files: &[(String, String)]) -> anyhow::Result<()> {
    if !dir.exists() {
        return write_dir(dir, files);
    }
    let fresh = parent_of(dir).join(format!(
        ".{}.new-{}",
        dir.file_name().unwrap_or_default().to_string_lossy(),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&fresh);
    write_dir(&fresh, files)?;
    let swapped = swap_in(dir, &fresh);
    if swapped.is_err() {
        let _ = std::fs::remove_dir_all(&fresh);
    }
    swapped
}

/// Moves `dir` aside, `fresh` into its place, and removes the old one.
fn swap_in(dir: &Path, fresh: &Path) -> anyhow::Result<()> {
    let old = parent_of(dir).join(format!(
        ".{}.old-{}",
        dir.file_name().unwrap_or_default().to_string_lossy(),
        std::process::id()
    ));
    std::fs::rename(dir, &old).with_context(|| format!("cannot move {} aside", dir.display()))?;
    if let Err(e) = std::fs::rename(fresh, dir) {
        let _ = std::fs::rename(&old, dir);
        return Err(e).with_context(|| format!("cannot move output to {}", dir.display()));
    }
    sync_dir(parent_of(dir))?;
    std::fs::remove_dir_all(&old)
        .with_context(|| format!("cannot remove the old {}", old.display()))
}
