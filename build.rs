//! Records the crate's git revision (`git describe --always --dirty`) for `manifest.json`, when
//! the crate is built from a git checkout and git is installed; otherwise records nothing and
//! the build goes on. The script reruns only when HEAD, the branch it points to or the sources
//! change, not on every build. Not on a change of git's index either: `git status`, `git add` and
//! every commit rewrite the index, and a rerun rebuilds the crate and everything that links it
//! (minutes with this crate's release profile) for the same revision. What the index alone can
//! change (staging, unstaging) leaves `git describe --dirty` as it was; a commit moves the
//! branch, and an edit touches a source.

use std::path::{Path, PathBuf};
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    if !out.status.success() {
        return None;
    }
    let s = String::from_utf8(out.stdout).ok()?.trim().to_string();
    (!s.is_empty()).then_some(s)
}

fn watch(path: &Path) {
    // A path that does not exist would make cargo rerun the script on every build.
    if path.exists() {
        println!("cargo:rerun-if-changed={}", path.display());
    }
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    // Only this crate's own checkout: not a repository that happens to hold it somewhere.
    let here = std::env::var_os("CARGO_MANIFEST_DIR").map(PathBuf::from);
    let top = git(&["rev-parse", "--show-toplevel"]).map(PathBuf::from);
    let same = |a: &Path, b: &Path| a.canonicalize().ok() == b.canonicalize().ok();
    match (&here, &top) {
        (Some(h), Some(t)) if same(h, t) => {}
        _ => return,
    }
    let Some(git_dir) = git(&["rev-parse", "--absolute-git-dir"]).map(PathBuf::from) else {
        return;
    };
    let common = git(&["rev-parse", "--git-common-dir"])
        .map(PathBuf::from)
        .map(|p| {
            if p.is_absolute() {
                p
            } else {
                std::env::current_dir().unwrap_or_default().join(p)
            }
        })
        .unwrap_or_else(|| git_dir.clone());
    watch(&git_dir.join("HEAD"));
    watch(&common.join("packed-refs"));
    if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"]) {
        watch(&common.join(branch));
    }
    // Editing a source makes the tree dirty; cargo rebuilds the crate then anyway.
    for p in ["src", "Cargo.toml", "Cargo.lock"] {
        watch(Path::new(p));
    }
    if let Some(rev) = git(&["describe", "--always", "--dirty", "--abbrev=12"]) {
        println!("cargo:rustc-env=ETHICAL_LAYER_GIT_REVISION={rev}");
    }
}
