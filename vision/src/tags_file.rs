//! `tags.toml`: the tag family and size, the plane the tags lie on, and which id is the
//! target, which are obstacles and which are calibration tags (with their robot-frame
//! positions).

use crate::apriltag::Family;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// What a tag id stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    Target,
    Obstacle,
    /// A calibration tag of known position (not an object).
    Calibration,
}

impl Role {
    pub fn name(self) -> &'static str {
        match self {
            Role::Target => "target",
            Role::Obstacle => "obstacle",
            Role::Calibration => "calibration",
        }
    }
}

/// A calibration tag: where its centre is, in the robot frame.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationTag {
    pub id: u32,
    pub position: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    #[serde(default = "default_family")]
    family: String,
    size: f64,
    plane_z: Option<f64>,
    target: u32,
    #[serde(default)]
    obstacles: Vec<u32>,
    #[serde(default)]
    calibration: Vec<CalibrationTag>,
}

fn default_family() -> String {
    Family::Tag36h11.name().into()
}

/// A checked tags file.
#[derive(Clone, Debug, PartialEq)]
pub struct Tags {
    pub family: Family,
    /// The black border's edge (m).
    pub size: f64,
    /// The height the object tags lie at (m); None: each object's top, from its height.
    pub plane_z: Option<f64>,
    pub target: u32,
    pub obstacles: Vec<u32>,
    pub calibration: Vec<CalibrationTag>,
}

#[derive(Debug, thiserror::Error)]
pub enum TagsError {
    #[error("{}: {source}", .path.display())]
    Read { path: PathBuf, source: std::io::Error },
    #[error("{}: {why}", .path.display())]
    Invalid { path: PathBuf, why: String },
}

impl Tags {
    pub fn load(path: &Path) -> Result<Tags, TagsError> {
        let text = std::fs::read_to_string(path).map_err(|source| TagsError::Read { path: path.into(), source })?;
        Tags::parse(&text).map_err(|why| TagsError::Invalid { path: path.into(), why })
    }

    pub fn parse(text: &str) -> Result<Tags, String> {
        let file: File = toml::from_str(text).map_err(|e| e.to_string())?;
        let family = Family::from_name(&file.family).ok_or_else(|| {
            let names: Vec<_> = Family::ALL.iter().map(|f| f.name()).collect();
            format!("family `{}` is not one of {}", file.family, names.join(", "))
        })?;
        if !(file.size.is_finite() && file.size > 0.0 && file.size < 2.0) {
            return Err(format!("size = {}: the tag's edge must be between 0 and 2 m", file.size));
        }
        if let Some(z) = file.plane_z.filter(|z| !z.is_finite()) {
            return Err(format!("plane_z = {z} is not finite"));
        }
        let mut seen: Vec<(u32, &str)> = Vec::new();
        let ids = std::iter::once((file.target, "target"))
            .chain(file.obstacles.iter().map(|&id| (id, "obstacles")))
            .chain(file.calibration.iter().map(|c| (c.id, "calibration")));
        for (id, role) in ids {
            if let Some((_, first)) = seen.iter().find(|(i, _)| *i == id) {
                return Err(format!("tag {id} is listed twice (in {first} and in {role})"));
            }
            seen.push((id, role));
        }
        for c in &file.calibration {
            if c.position.iter().any(|v| !v.is_finite()) {
                return Err(format!("calibration tag {}: position {:?} is not finite", c.id, c.position));
            }
        }
        Ok(Tags {
            family,
            size: file.size,
            plane_z: file.plane_z,
            target: file.target,
            obstacles: file.obstacles,
            calibration: file.calibration,
        })
    }

    /// What `id` stands for, or None for an id the file does not list.
    pub fn role_of(&self, id: u32) -> Option<Role> {
        if id == self.target {
            Some(Role::Target)
        } else if self.obstacles.contains(&id) {
            Some(Role::Obstacle)
        } else if self.calibration.iter().any(|c| c.id == id) {
            Some(Role::Calibration)
        } else {
            None
        }
    }

    pub fn calibration_tag(&self, id: u32) -> Option<&CalibrationTag> {
        self.calibration.iter().find(|c| c.id == id)
    }
}
