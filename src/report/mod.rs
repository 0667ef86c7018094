//! Output: CSV, JSON, Markdown/HTML with SVG plots, VTK. Every file is written atomically
//! (a temporary file in the same folder, then a rename), so a failed run never leaves a
//! half-written output.

pub mod history;
pub mod mobility;
pub mod mobility_svg;
pub mod optimisation;
pub mod page;
pub mod plot;
pub mod sizing;
pub mod soil;

use std::io::Write;
use std::path::Path;

use crate::error::Error;

/// Write `bytes` to `path` atomically: a sibling temporary file, flushed, then renamed. A
/// failed write (a full disk) removes the temporary file and leaves any previous file at
/// `path` as it was.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    write_atomic_through(path, bytes, |f, b| f.write_all(b))
}

/// [`write_atomic`], with `write` putting the bytes into the temporary file: the seam a test
/// uses to make the disk fill up part-way.
fn write_atomic_through(
    path: &Path,
    bytes: &[u8],
    write: impl FnOnce(&mut std::fs::File, &[u8]) -> std::io::Result<()>,
) -> Result<(), Error> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        write(&mut f, bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(|e| Error::Output {
        path: path.to_path_buf(),
        message: if e.kind() == std::io::ErrorKind::StorageFull {
            format!("the disk is full ({e}): the partial file was removed, a previous one is kept")
        } else {
            e.to_string()
        },
    })
}

/// Free space an output folder must have before any work starts (bytes), 16 MiB: the
/// reports, figures, designs, histories and checkpoints a command writes take a few MB. A
/// run's time series comes on top ([`require_free_space`]).
pub const MIN_FREE_BYTES: u64 = 16 << 20;

/// Check before the work starts that `dir` exists (or can be created), is writable, and
/// has [`MIN_FREE_BYTES`] free.
pub fn prepare_output_dir(dir: &Path) -> Result<(), Error> {
    let err = |m: String| Error::Output {
        path: dir.to_path_buf(),
        message: m,
    };
    std::fs::create_dir_all(dir).map_err(|e| err(format!("cannot create the folder: {e}")))?;
    let probe = dir.join(format!(".regolith-write-probe.{}", std::process::id()));
    std::fs::write(&probe, b"probe")
        .map_err(|e| err(format!("the folder is not writable: {e}")))?;
    let _ = std::fs::remove_file(&probe);
    require_free_space(dir, MIN_FREE_BYTES)
}

/// Check that the filesystem holding `dir` has `needed` bytes free for an unprivileged
/// user. Where the free space cannot be read (not a Unix system) the check passes: the
/// atomic writes still keep a full disk from leaving half a file.
pub fn require_free_space(dir: &Path, needed: u64) -> Result<(), Error> {
    match free_bytes(dir) {
        Some(free) => check_free_space(dir, free, needed),
        None => Ok(()),
    }
}

/// The free-space verdict for `free` bytes against `needed`.
fn check_free_space(dir: &Path, free: u64, needed: u64) -> Result<(), Error> {
    if free >= needed {
        return Ok(());
    }
    Err(Error::Output {
        path: dir.to_path_buf(),
        message: format!(
            "the disk is too full: {free} bytes ({}) free on the folder's filesystem, {needed} \
             bytes ({}) needed before the work starts",
            mebibytes(free),
            mebibytes(needed)
        ),
    })
}

fn mebibytes(bytes: u64) -> String {
    format!("{:.1} MiB", bytes as f64 / f64::from(1 << 20))
}

/// Bytes free to an unprivileged user on the filesystem holding `dir` (statvfs `f_bavail ·
/// f_frsize`). `REGOLITH_FAKE_FREE_BYTES=N` stands in for the figure: the seam the CLI tests
/// use to simulate a full disk without filling one.
fn free_bytes(dir: &Path) -> Option<u64> {
    if let Some(n) = std::env::var("REGOLITH_FAKE_FREE_BYTES")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        return Some(n);
    }
    statvfs_free_bytes(dir)
}

#[cfg(unix)]
fn statvfs_free_bytes(dir: &Path) -> Option<u64> {
    use std::os::unix::ffi::OsStrExt;
    let c_path = std::ffi::CString::new(dir.as_os_str().as_bytes()).ok()?;
    let mut st = std::mem::MaybeUninit::<libc::statvfs>::uninit();
    // SAFETY: c_path is a NUL-terminated path and st a buffer statvfs fills on success
    let rc = unsafe { libc::statvfs(c_path.as_ptr(), st.as_mut_ptr()) };
    if rc != 0 {
        return None;
    }
    // SAFETY: statvfs returned 0, so it filled st
    let st = unsafe { st.assume_init() };
    #[allow(clippy::unnecessary_cast)] // the field types differ between platforms
    Some((st.f_bavail as u64).saturating_mul(st.f_frsize as u64))
}

#[cfg(not(unix))]
fn statvfs_free_bytes(_dir: &Path) -> Option<u64> {
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh temporary folder for one test.
    fn temp_dir(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("regolith-unit-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// A disk that fills up after `room` bytes: the rest fails with ENOSPC, as write(2) says.
    fn full_after(room: usize) -> impl FnOnce(&mut std::fs::File, &[u8]) -> std::io::Result<()> {
        move |f, b| {
            f.write_all(&b[..room.min(b.len())])?;
            Err(std::io::Error::from_raw_os_error(libc::ENOSPC))
        }
    }

    #[test]
    fn a_disk_that_fills_up_mid_write_keeps_the_previous_file_and_no_temporary_one() {
        let dir = temp_dir("disk-full-write");
        let path = dir.join("series.csv");
        std::fs::write(&path, "the previous run's series\n").unwrap();
        let bytes = vec![b'x'; 100_000];
        let err = write_atomic_through(&path, &bytes, full_after(4096))
            .expect_err("a full disk fails the write");
        let message = err.to_string();
        eprintln!("{message}");
        assert!(
            message.starts_with(&format!(
                "cannot write {}: the disk is full",
                path.display()
            )),
            "the error names the file and the cause: {message}"
        );
        assert!(message.contains("os error 28"), "{message}");
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "the previous run's series\n",
            "the previous file is intact"
        );
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(left, ["series.csv"], "no temporary file is left");

        // and where nothing was there before, nothing is there after
        let fresh = dir.join("summary.json");
        write_atomic_through(&fresh, &bytes, full_after(0)).unwrap_err();
        assert!(!fresh.exists(), "no half-written file");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        // the same path through the real disk works
        write_atomic(&fresh, &bytes).unwrap();
        assert_eq!(std::fs::read(&fresh).unwrap(), bytes);
    }

    #[test]
    fn a_full_disk_is_an_error_naming_folder_free_and_needed_bytes() {
        let dir = Path::new("/data/out");
        let err = check_free_space(dir, 0, MIN_FREE_BYTES).unwrap_err();
        let message = err.to_string();
        eprintln!("{message}");
        assert_eq!(
            message,
            "cannot write /data/out: the disk is too full: 0 bytes (0.0 MiB) free on the \
             folder's filesystem, 16777216 bytes (16.0 MiB) needed before the work starts"
        );
        assert!(check_free_space(dir, MIN_FREE_BYTES, MIN_FREE_BYTES).is_ok());
        assert!(check_free_space(dir, MIN_FREE_BYTES - 1, MIN_FREE_BYTES).is_err());
    }

    #[test]
    fn the_free_space_of_a_real_folder_is_read_and_checked() {
        let dir = temp_dir("free-space");
        let free = statvfs_free_bytes(&dir);
        eprintln!("free on {}: {free:?} bytes", dir.display());
        assert!(free.is_some(), "statvfs reads the free space on Unix");
        assert!(require_free_space(&dir, 0).is_ok());
        // no filesystem has 16 EiB free
        let err = require_free_space(&dir, u64::MAX).unwrap_err();
        assert!(err.to_string().contains("the disk is too full"), "{err}");
    }
}
