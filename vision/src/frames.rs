//! Where frames come from: a [`FrameSource`] of image files (a directory or a list, so
//! replay and tests need no camera) or a V4L2 camera ([`v4l2::Camera`]).

pub mod v4l2;

use crate::gray::{GrayImage, ImageError};
use std::path::{Path, PathBuf};

/// One frame and where it came from.
#[derive(Clone, Debug)]
pub struct Frame {
    pub image: GrayImage,
    /// A file's path, or the device and the frame's sequence number.
    pub name: String,
    /// When it was captured: a device's kernel timestamp, a file's read's start.
    pub captured: std::time::Instant,
}

#[derive(Debug, thiserror::Error)]
pub enum FrameError {
    #[error(transparent)]
    Image(#[from] ImageError),
    #[error("{}: {source}", .path.display())]
    Directory { path: PathBuf, source: std::io::Error },
    #[error("{}: no .png, .jpg or .jpeg files", .0.display())]
    NoImages(PathBuf),
    #[error(transparent)]
    Device(#[from] v4l2::DeviceError),
}

/// A stream of frames; `None` at its end.
pub trait FrameSource {
    fn next_frame(&mut self) -> Option<Result<Frame, FrameError>>;
}

/// Image files, read in order, each once.
pub struct Files {
    paths: Vec<PathBuf>,
    next: usize,
}

impl Files {
    /// These files, in this order.
    pub fn list(paths: Vec<PathBuf>) -> Files {
        Files { paths, next: 0 }
    }

    /// The `.png`, `.jpg` and `.jpeg` files of `dir`, by name.
    pub fn directory(dir: &Path) -> Result<Files, FrameError> {
        let entries = std::fs::read_dir(dir).map_err(|source| FrameError::Directory { path: dir.into(), source })?;
        let mut paths = Vec::new();
        for entry in entries {
            let path = entry.map_err(|source| FrameError::Directory { path: dir.into(), source })?.path();
            let ext = path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
            if matches!(ext.as_deref(), Some("png" | "jpg" | "jpeg")) && path.is_file() {
                paths.push(path);
            }
        }
        if paths.is_empty() {
            return Err(FrameError::NoImages(dir.into()));
        }
        paths.sort();
        Ok(Files::list(paths))
    }

    pub fn paths(&self) -> &[PathBuf] {
        &self.paths
    }
}

impl FrameSource for Files {
    fn next_frame(&mut self) -> Option<Result<Frame, FrameError>> {
        let path = self.paths.get(self.next)?;
        self.next += 1;
        let captured = std::time::Instant::now();
        Some(
            GrayImage::load(path)
                .map(|image| Frame { image, name: path.display().to_string(), captured })
                .map_err(FrameError::from),
        )
    }
}
