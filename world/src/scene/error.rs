//! What can be wrong with a scene file, and where.

use std::fmt;

/// Where in a file a problem is: the line (1-based) when known, and the key or item.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Location {
    pub line: Option<usize>,
    /// The key (`obstacles[2].position`) or item (`obstacle 3`) at fault.
    pub key: String,
}

/// A scene that cannot be used: the file, where in it, and what is wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub struct SceneError {
    pub file: String,
    pub location: Option<Location>,
    pub kind: SceneErrorKind,
}

/// The problem itself, with its facts.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SceneErrorKind {
    #[error("cannot read the file: {0}")]
    Io(String),
    #[error("the file is empty")]
    Empty,
    #[error("{0}")]
    Syntax(String),
    #[error("unknown key `{0}`")]
    UnknownKey(String),
    #[error("value {value} is not a finite number")]
    NotFinite { value: f64 },
    #[error("value {value} must be {must}")]
    OutOfRange { value: f64, must: &'static str },
    #[error("no target: the scene needs exactly one target object")]
    NoTarget,
    #[error("id {id} is already used by {first}")]
    DuplicateId { id: u32, first: String },
    #[error("overlaps {other} by {depth_mm:.1} mm")]
    Overlap { other: String, depth_mm: f64 },
    #[error("lies outside the shelf interior (x {x_range:?}, y {y_range:?}) by {by_mm:.1} mm")]
    OutsideShelf { by_mm: f64, x_range: [f64; 2], y_range: [f64; 2] },
    #[error("its recorded position would have to move {shift_mm:.1} mm to clear the others and the walls, more than the importer corrects")]
    CannotReconcile { shift_mm: f64 },
    #[error("{count} obstacles, more than the {max} a scene may hold")]
    TooManyObstacles { count: usize, max: usize },
}

impl SceneError {
    pub fn new(file: &str, location: Option<Location>, kind: SceneErrorKind) -> SceneError {
        SceneError { file: file.to_string(), location, kind }
    }

    pub fn at(file: &str, line: Option<usize>, key: impl Into<String>, kind: SceneErrorKind) -> SceneError {
        SceneError::new(file, Some(Location { line, key: key.into() }), kind)
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(loc) = &self.location {
            if let Some(line) = loc.line {
                write!(f, ":{line}")?;
            }
            if !loc.key.is_empty() {
                write!(f, ": {}", loc.key)?;
            }
        }
        write!(f, ": {}", self.kind)
    }
}
