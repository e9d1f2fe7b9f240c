//! The build id that fingerprints and artifact headers carry (see `src/build.rs`):
//! `MPS_BUILD_ID` from the environment if set (a packager's reproducible id), else
//! `git describe --always --dirty` of the source tree, else `unknown` (a tarball without
//! git, or git missing).

use std::path::Path;
use std::process::Command;

fn git(dir: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).current_dir(dir).output().ok()?;
    let text = String::from_utf8(out.stdout).ok()?;
    (out.status.success() && !text.trim().is_empty()).then(|| text.trim().to_string())
}

fn main() {
    let dir = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into());
    let dir = Path::new(&dir);
    println!("cargo:rerun-if-env-changed=MPS_BUILD_ID");
    println!("cargo:rerun-if-changed=build.rs");
    let id = match std::env::var("MPS_BUILD_ID") {
        Ok(id) if !id.trim().is_empty() => id.trim().to_string(),
        _ => {
            // Rerun when a commit, a checkout or staging changes what describe says.
            if let Some(git_dir) = git(dir, &["rev-parse", "--absolute-git-dir"]) {
                for f in ["HEAD", "index", "logs/HEAD"] {
                    println!("cargo:rerun-if-changed={git_dir}/{f}");
                }
            }
            git(dir, &["describe", "--always", "--dirty"]).unwrap_or_else(|| "unknown".into())
        }
    };
    let version = std::env::var("CARGO_PKG_VERSION").unwrap_or_default();
    // The artifact header holds 32 bytes of producer.
    let mut producer = format!("mps {version} {id}");
    while producer.len() > 32 {
        producer.pop();
    }
    println!("cargo:rustc-env=MPS_BUILD_ID={id}");
    println!("cargo:rustc-env=MPS_PRODUCER={producer}");
}
