//! Writing an output file so that a failure or a kill never leaves a half-written file in
//! its place: everything goes to a temporary sibling (`NAME.partial`) that is synced and
//! renamed over the target at the end; dropped uncommitted, the sibling is removed and any
//! earlier target stays as it was.

use crate::error::{Result, RunError};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A file being written; [`AtomicFile::commit`] makes it appear under its final name.
pub struct AtomicFile {
    target: PathBuf,
    temp: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Starts writing `target`; its folder is created when missing.
    pub fn create(target: &Path) -> Result<Self> {
        create_parent(target)?;
        let mut name = target
            .file_name()
            .ok_or_else(|| RunError::Folder {
                path: target.to_path_buf(),
                reason: "an output file needs a file name".into(),
            })?
            .to_os_string();
        name.push(".partial");
        let temp = target.with_file_name(name);
        let file = File::create(&temp).map_err(|e| RunError::io(&temp, e))?;
        Ok(AtomicFile {
            target: target.to_path_buf(),
            temp,
            writer: Some(BufWriter::new(file)),
        })
    }

    /// The buffered writer.
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        self.writer.as_mut().expect("writer present until commit")
    }

    /// Flushes, syncs and renames the file into place.
    pub fn commit(mut self) -> Result<()> {
        let writer = self.writer.take().expect("writer present until commit");
        let file = writer
            .into_inner()
            .map_err(|e| RunError::io(&self.temp, e.into_error()))?;
        file.sync_all().map_err(|e| RunError::io(&self.temp, e))?;
        std::fs::rename(&self.temp, &self.target).map_err(|e| RunError::io(&self.target, e))
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.is_some() {
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

/// Creates the folder `path` goes into when it is missing (an error names a parent that is
/// a file).
fn create_parent(path: &Path) -> Result<()> {
    match path.parent().filter(|p| !p.as_os_str().is_empty()) {
        Some(parent) if !parent.is_dir() => {
            std::fs::create_dir_all(parent).map_err(|e| RunError::io(parent, e))
        }
        _ => Ok(()),
    }
}

/// What every command does with an output file before any work: its folder is created when
/// missing, and the file is refused when it cannot be written there (a sibling is made and
/// removed), so that a long computation never ends in a refusal.
pub fn prepare_output(path: &Path) -> Result<()> {
    let file = AtomicFile::create(path)?;
    drop(file);
    Ok(())
}

/// Writes `text` to `path` atomically.
pub fn write_atomically(path: &Path, text: &[u8]) -> Result<()> {
    let mut file = AtomicFile::create(path)?;
    let temp = file.temp.clone();
    file.writer().write_all(text).map_err(|e| RunError::io(temp, e))?;
    file.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dropped_file_leaves_the_old_one_and_no_sibling() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.txt");
        write_atomically(&path, b"old").unwrap();
        {
            let mut file = AtomicFile::create(&path).unwrap();
            file.writer().write_all(b"new, unfinished").unwrap();
        }
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        assert!(!dir.path().join("out.txt.partial").exists());
        write_atomically(&path, b"new").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new");
    }

    #[test]
    fn an_output_s_missing_folder_is_made_and_a_file_in_the_way_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a/b/out.txt");
        prepare_output(&path).unwrap();
        assert!(
            dir.path().join("a/b").is_dir() && !path.exists(),
            "the folder, not the file"
        );
        write_atomically(&dir.path().join("c/d.txt"), b"x").unwrap();
        std::fs::write(dir.path().join("file"), "x").unwrap();
        let err = prepare_output(&dir.path().join("file/out.txt"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("file"), "{err}");
    }
}
