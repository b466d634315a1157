//! Every output of the project (CSV, SVG, HTML, emitted code, headers, FMU archives, golden
//! files, the distribution folder) is complete or absent: it is written to a temporary
//! sibling, synced to disk, and renamed over the target only when everything succeeded. A
//! run that fails half way, or a machine that loses power, leaves the previous output intact.
//!
//! # Example
//! ```
//! use std::io::Write;
//! let dir = tempfile::tempdir().unwrap();
//! let path = dir.path().join("forces.csv");
//! let mut f = rps3_atomic::AtomicFile::create(&path).unwrap();
//! f.write_all(b"t,F1\n").unwrap();
//! assert!(!path.exists()); // nothing is visible before the commit
//! f.commit().unwrap();
//! assert_eq!(std::fs::read_to_string(&path).unwrap(), "t,F1\n");
//! ```

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// The folder of `target` (`.` for a bare file name) and its file name.
fn split(target: &Path) -> io::Result<(PathBuf, String)> {
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = target
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, format!("{}: names no file", target.display())))?;
    Ok((dir, name.to_string_lossy().into_owned()))
}

/// A hidden sibling of `target` for this process: `.NAME.KIND.PID`.
fn sibling(target: &Path, kind: &str) -> io::Result<PathBuf> {
    let (dir, name) = split(target)?;
    Ok(dir.join(format!(".{name}.{kind}{}", std::process::id())))
}

/// Makes a rename in `dir` durable (POSIX: the directory entry is synced with the folder).
fn sync_dir(dir: &Path) -> io::Result<()> {
    #[cfg(unix)]
    {
        File::open(dir)?.sync_all()
    }
    #[cfg(not(unix))]
    {
        let _ = dir;
        Ok(())
    }
}

/// A file being written; visible at its path only after [`AtomicFile::commit`]. Dropped
/// without a commit, the partial file is removed.
pub struct AtomicFile {
    target: PathBuf,
    temp: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl AtomicFile {
    pub fn create(target: &Path) -> io::Result<AtomicFile> {
        let temp = sibling(target, "tmp")?;
        let file = File::create(&temp)?;
        Ok(AtomicFile { target: target.to_path_buf(), temp, writer: Some(BufWriter::with_capacity(1 << 16, file)) })
    }

    /// Flushes, syncs and renames the temporary file over the target.
    pub fn commit(mut self) -> io::Result<()> {
        let writer = self.writer.take().expect("commit is called once");
        let result = (|| {
            let file = writer.into_inner().map_err(|e| e.into_error())?;
            file.sync_all()?;
            std::fs::rename(&self.temp, &self.target)?;
            sync_dir(&split(&self.target)?.0)
        })();
        if result.is_err() {
            let _ = std::fs::remove_file(&self.temp);
        }
        result
    }

    fn writer(&mut self) -> io::Result<&mut BufWriter<File>> {
        self.writer.as_mut().ok_or_else(|| io::Error::other("the file was already committed"))
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer()?.write(buf)
    }
    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.writer()?.write_all(buf)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.writer()?.flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

/// Writes `contents` to `path` atomically.
pub fn write(path: &Path, contents: impl AsRef<[u8]>) -> io::Result<()> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(contents.as_ref())?;
    f.commit()
}

/// Why [`write_folder`] failed: the filling step's own error, or the file system's.
#[derive(Debug)]
pub enum FolderError<E> {
    Fill(E),
    Io(io::Error),
}

impl<E: std::fmt::Display> std::fmt::Display for FolderError<E> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FolderError::Fill(e) => write!(f, "{e}"),
            FolderError::Io(e) => write!(f, "{e}"),
        }
    }
}

/// Fills a temporary sibling folder with `fill` and swaps it in for `out` only when `fill`
/// succeeded. The previous `out` is kept until the new one is in place: if the second rename
/// fails, the previous folder is put back. A failed or interrupted build leaves the previous
/// `out` as it was and no temporary folder behind (a killed process may leave a hidden
/// `.NAME.tmpPID` sibling, which the next run of the same process id replaces).
pub fn write_folder<E>(out: &Path, fill: impl FnOnce(&Path) -> Result<(), E>) -> Result<(), FolderError<E>> {
    let (parent, _) = split(out).map_err(FolderError::Io)?;
    std::fs::create_dir_all(&parent).map_err(FolderError::Io)?;
    let staging = sibling(out, "tmp").map_err(FolderError::Io)?;
    let old = sibling(out, "old").map_err(FolderError::Io)?;
    let _ = std::fs::remove_dir_all(&staging);
    std::fs::create_dir_all(&staging).map_err(FolderError::Io)?;
    if let Err(e) = fill(&staging) {
        let _ = std::fs::remove_dir_all(&staging);
        return Err(FolderError::Fill(e));
    }
    let had_old = out.exists();
    if had_old {
        let _ = std::fs::remove_dir_all(&old);
        if let Err(e) = std::fs::rename(out, &old) {
            let _ = std::fs::remove_dir_all(&staging);
            return Err(FolderError::Io(e));
        }
    }
    if let Err(e) = std::fs::rename(&staging, out) {
        if had_old {
            let _ = std::fs::rename(&old, out);
        }
        let _ = std::fs::remove_dir_all(&staging);
        return Err(FolderError::Io(e));
    }
    let _ = std::fs::remove_dir_all(&old);
    sync_dir(&parent).map_err(FolderError::Io)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entries(d: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into()).collect();
        v.sort();
        v
    }

    #[test]
    fn an_uncommitted_file_leaves_the_old_one_and_nothing_else() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.csv");
        write(&path, "old").unwrap();
        {
            let mut f = AtomicFile::create(&path).unwrap();
            f.write_all(b"half of a new file").unwrap();
        }
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
        assert_eq!(entries(dir.path()), ["out.csv"]);
        write(&path, "new").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
        assert_eq!(entries(dir.path()), ["out.csv"]);
        let e = write(&dir.path().join("missing/out.csv"), "x").unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::NotFound);
    }

    #[test]
    fn a_failed_fill_keeps_the_previous_folder() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("dist");
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join("old.txt"), "the previous distribution").unwrap();
        let failed = write_folder(&out, |staging| {
            std::fs::write(staging.join("half.txt"), "half of a build").unwrap();
            Err("the build failed half way")
        });
        assert!(matches!(failed, Err(FolderError::Fill("the build failed half way"))));
        assert_eq!(std::fs::read_to_string(out.join("old.txt")).unwrap(), "the previous distribution");
        assert_eq!(entries(dir.path()), ["dist"]);
        write_folder(&out, |staging| std::fs::write(staging.join("new.txt"), "complete")).unwrap();
        assert_eq!(entries(&out), ["new.txt"]);
        assert_eq!(entries(dir.path()), ["dist"]);
    }

    /// The second rename fails (the staging folder vanished, as if another process took it):
    /// the previous folder is put back, not lost.
    #[test]
    fn a_failed_swap_puts_the_previous_folder_back() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("dist");
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join("old.txt"), "keep me").unwrap();
        let r = write_folder(&out, |staging| std::fs::remove_dir_all(staging));
        assert!(matches!(r, Err(FolderError::Io(_))), "{r:?}");
        assert_eq!(std::fs::read_to_string(out.join("old.txt")).unwrap(), "keep me");
        assert_eq!(entries(dir.path()), ["dist"]);
    }
}
