//! Shell completions and manual pages, generated from the command line's clap definitions
//! (`clap_complete`, `clap_mangen`), so they never drift from `--help`. Not part of the paper:
//! this is how the tool is installed (`make install`).

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::output::{Inputs, write_whole};

/// The name the scripts complete and the pages document (the installed binary's name).
pub(crate) const BIN_NAME: &str = "ethical-layer";

/// What every page `clap_mangen` renders starts with (roff's apostrophe preamble, before
/// `.TH`): the kind the guarded writer checks before replacing an existing page.
pub(crate) const MAN_KIND: &[u8] = b".ie \\n(.g .ds Aq \\(aq";

/// The shells a completion script can be written for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Shell {
    /// Bash (load with `source`, or install in bash-completion's `completions/` folder).
    Bash,
    /// Zsh (install as `_ethical-layer` in a folder on `$fpath`).
    Zsh,
    /// Fish (install in `vendor_completions.d/` or `~/.config/fish/completions/`).
    Fish,
}

impl Shell {
    fn generator(self) -> clap_complete::Shell {
        match self {
            Shell::Bash => clap_complete::Shell::Bash,
            Shell::Zsh => clap_complete::Shell::Zsh,
            Shell::Fish => clap_complete::Shell::Fish,
        }
    }
}

/// The completion script for `shell` of the command `cmd` (the whole command line).
pub(crate) fn script(shell: Shell, mut cmd: clap::Command) -> Vec<u8> {
    let mut out = Vec::new();
    clap_complete::generate(shell.generator(), &mut cmd, BIN_NAME, &mut out);
    out
}

fn render(cmd: clap::Command) -> Vec<u8> {
    let mut out = Vec::new();
    clap_mangen::Man::new(cmd)
        .render(&mut out)
        .expect("writing to a Vec cannot fail");
    out
}

/// `cmd` as its pages describe it: under the binary's name, built (which sets each
/// subcommand's display name to `ethical-layer-<sub>`, naming its page), and without clap's
/// `help` subcommand, which has no page of its own.
fn prepared(cmd: clap::Command) -> clap::Command {
    let mut cmd = cmd.name(BIN_NAME).disable_help_subcommand(true);
    cmd.build();
    cmd
}

/// The manual page of `cmd` itself (section 1, roff): synopsis, options and the subcommands,
/// each referring to its own page.
pub(crate) fn man_page(cmd: clap::Command) -> Vec<u8> {
    render(prepared(cmd))
}

/// One page per command, as `man` finds them: `ethical-layer.1` and `ethical-layer-<sub>.1` for
/// every visible subcommand, each with its file name.
pub(crate) fn man_pages(cmd: clap::Command) -> Vec<(String, Vec<u8>)> {
    let cmd = prepared(cmd);
    let mut pages = vec![(format!("{BIN_NAME}.1"), render(cmd.clone()))];
    for sub in cmd.get_subcommands().filter(|s| !s.is_hide_set()) {
        let name = sub.get_display_name().unwrap_or(sub.get_name()).to_string();
        pages.push((format!("{name}.1"), render(sub.clone())));
    }
    pages
}

/// Writes [`man_pages`] into `dir` (created if missing), each page whole through the guarded
/// writer (an existing file that is not a manual page is refused); returns the paths written.
pub(crate) fn write_man_pages(cmd: clap::Command, dir: &Path) -> Result<Vec<PathBuf>> {
    if dir.exists() && !dir.is_dir() {
        return Err(Error::Refused {
            path: dir.to_path_buf(),
            why: "is not a folder; --out takes the folder to write the manual pages into".into(),
        });
    }
    std::fs::create_dir_all(dir).map_err(|source| Error::Write {
        path: dir.to_path_buf(),
        source,
    })?;
    let inputs = Inputs::new();
    man_pages(cmd)
        .into_iter()
        .map(|(name, bytes)| {
            let path = dir.join(name);
            write_whole(&path, &bytes, MAN_KIND, &inputs)?;
            Ok(path)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cmd() -> clap::Command {
        clap::Command::new("x")
            .version("1.0")
            .subcommand(clap::Command::new("run").about("Runs"))
            .subcommand(clap::Command::new("secret").hide(true))
    }

    #[test]
    fn pages_start_with_the_kind_and_name_visible_subcommands() {
        let pages = man_pages(cmd());
        let names: Vec<&str> = pages.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["ethical-layer.1", "ethical-layer-run.1"]);
        for (_, bytes) in &pages {
            assert!(bytes.starts_with(MAN_KIND));
        }
        let main = String::from_utf8(man_page(cmd())).unwrap();
        assert!(main.contains("\n.TH ethical-layer 1"), "{main}");
    }

    #[test]
    fn scripts_complete_the_binary_name() {
        for shell in [Shell::Bash, Shell::Zsh, Shell::Fish] {
            let s = String::from_utf8(script(shell, cmd())).unwrap();
            assert!(s.contains(BIN_NAME) && s.contains("run"), "{shell:?}: {s}");
        }
    }
}
