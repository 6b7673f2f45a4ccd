//! Build script: records the commit the binary is built from, for `sph1d --version`
//! (`SPH1D_COMMIT`: `git rev-parse --short=12 HEAD`, with `-modified` when the tracked
//! files differ from it, or `unknown` outside a git checkout).

use std::path::Path;
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let output = Command::new("git").args(args).output().ok()?;
    output
        .status
        .success()
        .then(|| String::from_utf8_lossy(&output.stdout).trim().to_string())
}

fn main() {
    let commit = match git(&["rev-parse", "--short=12", "HEAD"]) {
        Some(commit) => {
            let clean = Command::new("git")
                .args([
                    "diff",
                    "--quiet",
                    "HEAD",
                    "--",
                    "src",
                    "Cargo.toml",
                    "Cargo.lock",
                ])
                .status()
                .is_ok_and(|status| status.success());
            if clean {
                commit
            } else {
                format!("{commit}-modified")
            }
        }
        None => "unknown".to_string(),
    };
    println!("cargo:rustc-env=SPH1D_COMMIT={commit}");
    // Built again when HEAD moves (a checkout, or a commit on the current branch).
    if let Some(git_dir) = git(&["rev-parse", "--git-dir"]) {
        let git_dir = Path::new(&git_dir);
        println!("cargo:rerun-if-changed={}", git_dir.join("HEAD").display());
        if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"]) {
            println!("cargo:rerun-if-changed={}", git_dir.join(branch).display());
        }
        println!(
            "cargo:rerun-if-changed={}",
            git_dir.join("packed-refs").display()
        );
    }
    println!("cargo:rerun-if-changed=src");
}
