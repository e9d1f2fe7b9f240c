//! What code made an artifact: the crate version, the format versions and the build id,
//! which every fingerprint includes ([`code_id`]) so that a cache never serves an
//! artifact made by other code (an upgrade, a rebuild from another commit).
//!
//! The build id is fixed when the crate is compiled (`build.rs`): `MPS_BUILD_ID` from the
//! build's environment if set, else `git describe --always --dirty` of the source tree
//! (re-read when a commit, checkout or staging changes it), else `unknown` when there is
//! no git or no `.git` (a tarball). At run time a non-empty `MPS_BUILD_ID` in the
//! environment stands in for it: the tests use that to act as another build.

use crate::formats::{graph, library, plan};

/// The build id compiled in.
pub const BUILD_ID: &str = env!("MPS_BUILD_ID");

/// The build id in effect: `MPS_BUILD_ID` from the environment if set, else [`BUILD_ID`].
pub fn build_id() -> String {
    match std::env::var("MPS_BUILD_ID") {
        Ok(id) if !id.trim().is_empty() => id.trim().to_string(),
        _ => BUILD_ID.to_string(),
    }
}

/// The code's identity as fingerprints take it: `mps 0.1.0 lib v2 graph v3 plan v2 build
/// f3ae697-dirty`.
pub fn code_id() -> String {
    format!(
        "mps {} lib v{} graph v{} plan v{} build {}",
        env!("CARGO_PKG_VERSION"),
        library::VERSION,
        graph::VERSION,
        plan::VERSION,
        build_id()
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_code_id_names_version_formats_and_build() {
        let id = super::code_id();
        assert!(id.starts_with(concat!("mps ", env!("CARGO_PKG_VERSION"), " lib v")), "{id}");
        assert!(id.ends_with(&format!("build {}", super::build_id())), "{id}");
        assert!(!super::BUILD_ID.is_empty());
    }
}
