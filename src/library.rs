//! The a-module: a library of signatures θ.
//!
//! A [`Signature`] is serialisable data that *is* an STA function (it implements
//! [`Affordance`]); a [`Library`] names them so that worlds and tasks refer to them by name.

use crate::affordance::{
    Affordance, AffordanceError, BearingSector, Context, DistanceBand, Evaluator, KeepAway, Learned,
    PersonalSpace, SemanticLabels, Temporal, Visibility,
};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// A designed signature θ, one variant per built-in STA function.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Signature {
    /// See [`DistanceBand`].
    DistanceBand(DistanceBand),
    /// See [`BearingSector`].
    BearingSector(BearingSector),
    /// See [`PersonalSpace`].
    PersonalSpace(PersonalSpace),
    /// See [`Visibility`].
    Visibility(Visibility),
    /// See [`KeepAway`].
    KeepAway(KeepAway),
    /// See [`SemanticLabels`].
    Semantic(SemanticLabels),
    /// A signature learned from demonstrations; see [`Learned`].
    Learned(Learned),
    /// A temporal signature over FreMEn models; see [`Temporal`].
    Temporal(Temporal),
    /// See [`Coverage`](crate::affordance::Coverage).
    Coverage(crate::affordance::Coverage),
    /// See [`Staleness`](crate::affordance::Staleness).
    Staleness(crate::affordance::Staleness),
    /// A signature kept in a library file (what `stam learn fit --out` writes), resolved when
    /// a world is loaded: `File((path: "follow.ron", signature: Some("learned")))`.
    File(SignatureFile),
}

/// Where a [`Signature::File`] is: a library file (relative to the world file) and, when it
/// holds several, which signature.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SignatureFile {
    /// The library file.
    pub path: String,
    /// The signature's name in it (default: its only one).
    #[serde(default)]
    pub signature: Option<String>,
}

impl SignatureFile {
    /// The signature it names, read from `dir.join(path)`.
    pub fn resolve(&self, dir: &Path) -> Result<Signature, LibraryError> {
        let file = dir.join(&self.path);
        let lib = Library::load(&file)?;
        let io = |message: String| LibraryError::Io { path: file.display().to_string(), message };
        let names: Vec<&str> = lib.signatures.keys().map(String::as_str).collect();
        let found = match &self.signature {
            Some(n) => {
                lib.get(n).ok_or_else(|| io(format!("has no signature '{n}' (it has: {})", names.join(", "))))
            }
            None if lib.signatures.len() == 1 => {
                lib.signatures.values().next().ok_or_else(|| io("is empty".into()))
            }
            None => Err(io(format!(
                "holds {} signatures ({}): name one with `signature`",
                names.len(),
                names.join(", ")
            ))),
        }?;
        if matches!(found, Signature::File(_)) {
            return Err(io("names another file: a signature file must hold the signature itself".into()));
        }
        Ok(found.clone())
    }
}

/// A [`Signature::File`] that was not resolved (loaded through a world, it always is).
struct Unresolved;

impl Affordance for Unresolved {
    fn prepare<'a>(&'a self, _ctx: &Context<'a>) -> Result<Box<dyn Evaluator + 'a>, AffordanceError> {
        Err(AffordanceError::Learned(
            "a File signature must be resolved first (load the world that names it)".into(),
        ))
    }
}

impl Signature {
    fn inner(&self) -> &dyn Affordance {
        match self {
            Signature::DistanceBand(s) => s,
            Signature::BearingSector(s) => s,
            Signature::PersonalSpace(s) => s,
            Signature::Visibility(s) => s,
            Signature::KeepAway(s) => s,
            Signature::Semantic(s) => s,
            Signature::Learned(s) => s,
            Signature::Temporal(s) => s,
            Signature::Coverage(s) => s,
            Signature::Staleness(s) => s,
            Signature::File(_) => &Unresolved,
        }
    }
    /// Checks the parameters.
    pub fn validate(&self) -> Result<(), AffordanceError> {
        match self {
            Signature::DistanceBand(s) => s.validate(),
            Signature::BearingSector(s) => s.validate(),
            Signature::PersonalSpace(s) => s.validate(),
            Signature::Visibility(s) => s.validate(),
            Signature::KeepAway(s) => s.validate(),
            Signature::Semantic(s) => s.validate(),
            // A mixture is checked when it is built or read.
            Signature::Learned(_) => Ok(()),
            Signature::Temporal(s) => s.validate(),
            Signature::Coverage(s) => s.validate(),
            Signature::Staleness(s) => s.validate(),
            Signature::File(_) => Ok(()),
        }
    }
}

impl Affordance for Signature {
    fn prepare<'a>(&'a self, ctx: &Context<'a>) -> Result<Box<dyn Evaluator + 'a>, AffordanceError> {
        self.inner().prepare(ctx)
    }
    fn distance_band(&self) -> Option<(f64, f64)> {
        self.inner().distance_band()
    }
}

/// Named signatures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Library {
    /// Signature by name.
    pub signatures: BTreeMap<String, Signature>,
}

/// Version of the library file format written by [`Library::save`].
pub const LIBRARY_VERSION: u32 = 1;

/// The library file: a version and the signatures.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct LibraryFile {
    version: u32,
    signatures: BTreeMap<String, Signature>,
}

/// Errors reading or writing a library file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LibraryError {
    /// The file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What failed.
        message: String,
    },
    /// The file is not a valid library (RON syntax, a misspelt field, a bad mixture).
    #[error("{path}:{line}:{column}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What was expected.
        message: String,
    },
    /// A file written by a newer version.
    #[error("{path}: library version {found} is not supported (this build reads version {supported})")]
    Version {
        /// The file.
        path: String,
        /// The version in the file.
        found: u32,
        /// The version this build reads.
        supported: u32,
    },
}

impl Library {
    /// The signature of this name.
    pub fn get(&self, name: &str) -> Option<&Signature> {
        self.signatures.get(name)
    }
    /// Adds or replaces a signature.
    pub fn insert(&mut self, name: impl Into<String>, s: Signature) {
        self.signatures.insert(name.into(), s);
    }

    /// Reads a library file (RON, with a `version`).
    pub fn load(path: &Path) -> Result<Self, LibraryError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| LibraryError::Io { path: path.display().to_string(), message: e.to_string() })?;
        let mut lib = Self::parse(&text, &path.display().to_string())?;
        let dir = path.parent().unwrap_or(Path::new("."));
        for s in lib.signatures.values_mut() {
            if let Signature::Temporal(t) = s {
                t.load(dir).map_err(|e| LibraryError::Io { path: e.file.clone(), message: e.to_string() })?;
            }
        }
        Ok(lib)
    }

    /// Parses library RON text; `path` names it in errors.
    pub fn parse(text: &str, path: &str) -> Result<Self, LibraryError> {
        let f: LibraryFile = ron::from_str(text).map_err(|e| LibraryError::Parse {
            path: path.into(),
            line: e.position.line,
            column: e.position.col,
            message: e.code.to_string(),
        })?;
        if f.version > LIBRARY_VERSION {
            return Err(LibraryError::Version {
                path: path.into(),
                found: f.version,
                supported: LIBRARY_VERSION,
            });
        }
        Ok(Self { signatures: f.signatures })
    }

    /// The library as RON text.
    pub fn to_ron(&self) -> Result<String, LibraryError> {
        let f = LibraryFile { version: LIBRARY_VERSION, signatures: self.signatures.clone() };
        ron::ser::to_string_pretty(&f, ron::ser::PrettyConfig::default())
            .map_err(|e| LibraryError::Io { path: String::new(), message: e.to_string() })
    }

    /// Writes the library to `path` atomically.
    pub fn save(&self, path: &Path) -> Result<(), LibraryError> {
        crate::formats::write_atomically(path, self.to_ron()?.as_bytes())
            .map_err(|e| LibraryError::Io { path: path.display().to_string(), message: e.to_string() })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::{Frame, Gmm};

    fn lib() -> Library {
        let mut l = crate::tasks::following_library();
        let model = Gmm::new(
            vec![1.0],
            vec![vec![-1.5, 0.0, 1.0, 0.0]],
            vec![vec![0.1, 0.0, 0.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0, 0.0, 0.1]],
        )
        .unwrap();
        let columns = ["x", "y", "cos", "sin"].iter().map(|s| s.to_string()).collect();
        l.insert(
            "learned-follow",
            Signature::Learned(Learned { frame: Some(Frame::Target), columns, model, context: Vec::new() }),
        );
        l
    }

    #[test]
    fn round_trips_through_ron_atomically() {
        let dir = std::env::temp_dir().join(format!("stam-lib-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("lib.ron");
        let l = lib();
        l.save(&path).unwrap();
        assert_eq!(Library::load(&path).unwrap(), l);
        let leftovers: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            .collect();
        assert!(leftovers.is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn bad_files_name_the_place() {
        let text = lib().to_ron().unwrap();
        let e = Library::parse(&text.replacen("version: 1", "version: 9", 1), "l.ron").unwrap_err();
        assert!(matches!(e, LibraryError::Version { found: 9, .. }));
        let e = Library::parse(&text.replacen("max_range", "max_rnage", 1), "l.ron").unwrap_err();
        let LibraryError::Parse { line, .. } = &e else { panic!("{e}") };
        assert!(*line > 1, "{e}");
        assert!(e.to_string().starts_with("l.ron:"), "{e}");
        // A covariance that is not positive definite is caught on reading.
        let e = Library::parse(&text.replacen("0.1,", "-0.1,", 1), "l.ron").unwrap_err();
        assert!(e.to_string().contains("positive definite"), "{e}");
    }
}
