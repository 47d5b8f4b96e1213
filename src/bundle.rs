//! Finds the files that ship beside the binary — the learned models, the
//! real Nav2 maps, the ONNX Runtime library and the script that fetches it —
//! from any working directory.
//!
//! Their defaults are paths relative to the repository root
//! ([`Bundled::rel`]). A default is looked up under these roots, first hit
//! wins ([`roots`]):
//! 1. the working directory (`cargo run` from the repository);
//! 2. the executable's folder and its parents up to three levels (the
//!    repository around `target/release/rrtformer` or a test binary in
//!    `target/release/deps/`), and `<exe>/../share/rrtformer` (an installed
//!    layout);
//! 3. the source tree the binary was built from (`CARGO_MANIFEST_DIR` at
//!    build time: what keeps `cargo install --path .` working while the
//!    clone exists).
//!
//! A path that someone configured is taken as given: only defaults are
//! searched for. When nothing is found, [`NotBundled`] lists every place
//! searched and says how to fix it.

use std::path::{Path, PathBuf};

/// A file or folder the repository ships (or, for the ONNX Runtime library,
/// fetches into `vendor/`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bundled {
    /// The learned models' `manifest.json`.
    Models,
    /// The folder of real Nav2 maps (PGM + YAML).
    Nav2Maps,
    /// The ONNX Runtime library `scripts/fetch_onnxruntime.sh` fetches.
    OnnxRuntime,
    /// `scripts/fetch_onnxruntime.sh` itself.
    FetchOnnxRuntime,
}

impl Bundled {
    /// The path relative to the repository root.
    pub fn rel(self) -> &'static str {
        match self {
            Self::Models => "models/manifest.json",
            Self::Nav2Maps => "assets/maps/nav2",
            Self::OnnxRuntime => "vendor/onnxruntime/libonnxruntime.so.1.31.1",
            Self::FetchOnnxRuntime => "scripts/fetch_onnxruntime.sh",
        }
    }

    /// What it is, for messages.
    fn what(self) -> &'static str {
        match self {
            Self::Models => "the learned models' manifest",
            Self::Nav2Maps => "the Nav2 maps folder",
            Self::OnnxRuntime => "the ONNX Runtime library",
            Self::FetchOnnxRuntime => "the ONNX Runtime fetch script",
        }
    }

    /// How a user fixes its absence.
    fn fix(self) -> &'static str {
        match self {
            Self::Models => {
                "pass --models PATH or set RRTFORMER_MODELS to a manifest.json \
                 (\"\" runs without learned models)"
            }
            Self::Nav2Maps => "pass --maps-dir DIR with the PGM + YAML maps",
            Self::OnnxRuntime => {
                "run `bash scripts/fetch_onnxruntime.sh` in the repository, or set \
                 ORT_DYLIB_PATH (or RRTFORMER_ONNXRUNTIME / --onnxruntime) to a \
                 libonnxruntime.so.1.31.1"
            }
            Self::FetchOnnxRuntime => "run from a clone of the repository",
        }
    }

    /// Whether `path` is the kind of entry this is (a folder for the maps,
    /// a file otherwise).
    fn present(self, path: &Path) -> bool {
        match self {
            Self::Nav2Maps => path.is_dir(),
            _ => path.is_file(),
        }
    }

    /// Every place this is looked for, in order.
    pub fn candidates(self) -> Vec<PathBuf> {
        roots().into_iter().map(|r| r.join(self.rel())).collect()
    }

    /// The first candidate that exists.
    ///
    /// # Errors
    /// [`NotBundled`] with every candidate, when none exists.
    pub fn locate(self) -> Result<PathBuf, NotBundled> {
        let searched = self.candidates();
        searched
            .iter()
            .find(|p| self.present(p))
            .cloned()
            .ok_or(NotBundled {
                item: self,
                searched,
            })
    }

    /// `configured` as the user gave it, or — when it is this entry's
    /// default ([`Bundled::rel`]) — the located bundled file.
    ///
    /// # Errors
    /// [`NotBundled`] when the default is not found anywhere.
    pub fn resolve(self, configured: &Path) -> Result<PathBuf, NotBundled> {
        if configured == Path::new(self.rel()) {
            self.locate()
        } else {
            Ok(configured.to_path_buf())
        }
    }
}

/// A bundled file that is nowhere to be found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NotBundled {
    /// What was looked for.
    pub item: Bundled,
    /// Where, in order.
    pub searched: Vec<PathBuf>,
}

impl std::fmt::Display for NotBundled {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let searched: Vec<String> = self
            .searched
            .iter()
            .map(|p| p.display().to_string())
            .collect();
        write!(
            f,
            "{} (`{}`) was not found; searched {}; to fix: {}",
            self.item.what(),
            self.item.rel(),
            searched.join(", "),
            self.item.fix()
        )
    }
}

impl std::error::Error for NotBundled {}

/// The folders searched for bundled files, in order, without duplicates
/// (see the module docs).
pub fn roots() -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = Vec::new();
    let mut push = |p: PathBuf| {
        if !out.contains(&p) {
            out.push(p);
        }
    };
    if let Ok(cwd) = std::env::current_dir() {
        push(cwd);
    }
    if let Some(dir) = std::env::current_exe()
        .ok()
        .and_then(|e| e.canonicalize().ok())
        .and_then(|e| e.parent().map(Path::to_path_buf))
    {
        for up in dir.ancestors().take(4) {
            push(up.to_path_buf());
        }
        if let Some(prefix) = dir.parent() {
            push(prefix.join("share/rrtformer"));
        }
    }
    push(PathBuf::from(env!("CARGO_MANIFEST_DIR")));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_bundled_entry_is_found_from_the_build_tree() {
        // The library fetches the ONNX Runtime only on demand; the others
        // are committed.
        for item in [
            Bundled::Models,
            Bundled::Nav2Maps,
            Bundled::FetchOnnxRuntime,
        ] {
            let path = item.locate().unwrap_or_else(|e| panic!("{e}"));
            assert!(path.ends_with(item.rel()), "{}", path.display());
        }
    }

    #[test]
    fn the_working_directory_comes_first_and_the_source_tree_is_searched() {
        let roots = roots();
        assert_eq!(roots.first(), std::env::current_dir().ok().as_ref());
        assert!(roots
            .iter()
            .any(|r| r == Path::new(env!("CARGO_MANIFEST_DIR"))));
    }

    #[test]
    fn a_configured_path_is_taken_as_given() {
        let p = Path::new("/nowhere/manifest.json");
        assert_eq!(Bundled::Models.resolve(p).unwrap(), p);
    }

    #[test]
    fn a_missing_entry_names_every_place_and_the_fix() {
        let e = NotBundled {
            item: Bundled::OnnxRuntime,
            searched: vec![PathBuf::from("/a/vendor"), PathBuf::from("/b/vendor")],
        };
        let text = e.to_string();
        assert!(text.contains("/a/vendor, /b/vendor"), "{text}");
        assert!(text.contains("bash scripts/fetch_onnxruntime.sh"), "{text}");
    }
}
