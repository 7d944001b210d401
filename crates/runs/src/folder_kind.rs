//! What an output folder holds, told from its files: nothing yet, a run, a league, an exploit,
//! or something else. A run, a league or an exploit is created only in a folder that holds
//! nothing yet, and resumed only in a folder of its own kind, so that no command adds its files
//! beside another's. Leftovers of a start that a kill cut short (`*.partial` files, a lone
//! `config.toml`) count as nothing yet: such a folder can always be started again.

use crate::error::{Result, RunError};
use std::path::Path;

/// The kinds of folder the commands write.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FolderKind {
    /// No folder, an empty one, or only the leftovers of a start killed before it wrote anything
    /// that says what it is.
    Unstarted,
    /// A training run (`pursuit train`): `run.json`, the logs or a checkpoint.
    Run,
    /// A league (`pursuit league`): `league-request.json` or `league.json`.
    League,
    /// An exploit (`pursuit exploit`): `exploit-request.json` beside its run's files.
    Exploit,
    /// A folder with files none of the commands wrote.
    Other,
}

impl FolderKind {
    /// The kind's name in messages.
    pub fn name(self) -> &'static str {
        match self {
            FolderKind::Unstarted => "an empty folder",
            FolderKind::Run => "a run folder",
            FolderKind::League => "a league folder",
            FolderKind::Exploit => "an exploit folder",
            FolderKind::Other => "a folder of other files",
        }
    }

    /// The command that made (and resumes) a folder of this kind.
    fn command(self) -> &'static str {
        match self {
            FolderKind::Run => "pursuit train --resume",
            FolderKind::League => "pursuit league",
            FolderKind::Exploit => "pursuit exploit",
            FolderKind::Unstarted | FolderKind::Other => "",
        }
    }
}

/// Files whose presence alone says nothing about the folder's kind: a `config.toml` (the first
/// file every command writes) and the temporary siblings of atomic writes.
fn says_nothing(name: &str) -> bool {
    name == "config.toml" || name.ends_with(".partial")
}

/// What `dir` holds.
pub fn folder_kind(dir: &Path) -> Result<FolderKind> {
    if !dir.exists() {
        return Ok(FolderKind::Unstarted);
    }
    if !dir.is_dir() {
        return Ok(FolderKind::Other);
    }
    let has = |name: &str| dir.join(name).exists();
    if has("league-request.json") || has("league.json") {
        return Ok(FolderKind::League);
    }
    if has("exploit-request.json") {
        return Ok(FolderKind::Exploit);
    }
    if has("run.json") || has("episodes.jsonl") || has("checkpoint") {
        return Ok(FolderKind::Run);
    }
    for entry in std::fs::read_dir(dir).map_err(|e| RunError::io(dir, e))? {
        let entry = entry.map_err(|e| RunError::io(dir, e))?;
        if !says_nothing(&entry.file_name().to_string_lossy()) {
            return Ok(FolderKind::Other);
        }
    }
    Ok(FolderKind::Unstarted)
}

/// Refuses to write a folder of kind `want` into `dir` unless `dir` holds nothing yet or is
/// already of that kind (a resume, or a restart of a start cut short).
pub fn claim(dir: &Path, want: FolderKind) -> Result<()> {
    let found = folder_kind(dir)?;
    if found == FolderKind::Unstarted || found == want {
        return Ok(());
    }
    let advice = match found {
        FolderKind::Other => "give a new or empty folder".to_string(),
        _ => format!(
            "continue it with `{}`, or give a new or empty folder",
            found.command()
        ),
    };
    Err(RunError::Folder {
        path: dir.to_path_buf(),
        reason: format!(
            "is {}, not {}: {} is created only in a new or empty folder; {advice}",
            found.name(),
            want.name(),
            match want {
                FolderKind::Run => "a run",
                FolderKind::League => "a league",
                FolderKind::Exploit => "an exploit",
                _ => "it",
            }
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn touch(dir: &Path, name: &str) {
        std::fs::write(dir.join(name), "x").unwrap();
    }

    #[test]
    fn each_kind_is_told_from_its_files() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("out");
        assert_eq!(folder_kind(&dir).unwrap(), FolderKind::Unstarted);
        std::fs::create_dir(&dir).unwrap();
        assert_eq!(folder_kind(&dir).unwrap(), FolderKind::Unstarted);
        touch(&dir, "config.toml");
        touch(&dir, "run.json.partial");
        assert_eq!(folder_kind(&dir).unwrap(), FolderKind::Unstarted);
        touch(&dir, "run.json");
        assert_eq!(folder_kind(&dir).unwrap(), FolderKind::Run);
        touch(&dir, "exploit-request.json");
        assert_eq!(folder_kind(&dir).unwrap(), FolderKind::Exploit);
        touch(&dir, "league-request.json");
        assert_eq!(folder_kind(&dir).unwrap(), FolderKind::League);
        let other = root.path().join("other");
        std::fs::create_dir(&other).unwrap();
        touch(&other, "notes.txt");
        assert_eq!(folder_kind(&other).unwrap(), FolderKind::Other);
    }

    #[test]
    fn a_folder_is_claimed_only_when_unstarted_or_of_its_own_kind() {
        let root = tempfile::tempdir().unwrap();
        let run = root.path().join("run");
        std::fs::create_dir(&run).unwrap();
        touch(&run, "episodes.jsonl");
        claim(&run, FolderKind::Run).unwrap();
        let err = claim(&run, FolderKind::League).unwrap_err().to_string();
        assert!(err.contains("is a run folder, not a league folder"), "{err}");
        assert!(err.contains("pursuit train --resume"), "{err}");
        claim(&root.path().join("new"), FolderKind::Exploit).unwrap();
        let other = root.path().join("other");
        std::fs::create_dir(&other).unwrap();
        touch(&other, "notes.txt");
        let err = claim(&other, FolderKind::Run).unwrap_err().to_string();
        assert!(err.contains("a folder of other files"), "{err}");
    }
}
