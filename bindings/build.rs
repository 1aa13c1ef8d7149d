//! Records which code the module is built from, for every run's run.json (`_native.BUILD_COMMIT`, `BUILD_DIRTY`): the
//! commit git's HEAD names and whether the code it is built from had uncommitted changes at build time. Built from a
//! tree without git (an sdist), both are "unknown".

use std::path::Path;
use std::process::Command;

/// What the module is built from: the crates' sources, the Python package and the manifests (the Makefile's
/// WHEEL_SOURCES, which rebuild the wheel when they change; tests, docs and data are not in it).
const CODE: [&str; 11] = [
    "../env/src",
    "../agents/src",
    "../bindings/src",
    "../bindings/python",
    "../bindings/build.rs",
    "../Cargo.toml",
    "../Cargo.lock",
    "../env/Cargo.toml",
    "../agents/Cargo.toml",
    "../bindings/Cargo.toml",
    "../bindings/pyproject.toml",
];

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status.success().then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    // built again when the code changes (cargo scans a directory for any change) or git's HEAD, refs or index do
    for path in CODE {
        println!("cargo:rerun-if-changed={path}");
    }
    if let Some(git_dir) = git(&["rev-parse", "--absolute-git-dir"]) {
        for file in ["HEAD", "index", "packed-refs", "refs/heads"] {
            let path = Path::new(&git_dir).join(file);
            if path.exists() {
                println!("cargo:rerun-if-changed={}", path.display());
            }
        }
    }
    let commit = git(&["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".into());
    let mut status = vec!["status", "--porcelain", "--untracked-files=no", "--"];
    status.extend(CODE.map(|p| p.trim_start_matches("../")));
    // paths relative to the workspace root, where the status command runs
    let dirty = match Command::new("git").args(&status).current_dir("..").output() {
        Ok(out) if out.status.success() => if out.stdout.is_empty() { "false" } else { "true" }.to_string(),
        _ => "unknown".into(),
    };
    println!("cargo:rustc-env=RAPIERWORLD_BUILD_COMMIT={commit}");
    println!("cargo:rustc-env=RAPIERWORLD_BUILD_DIRTY={dirty}");
}
