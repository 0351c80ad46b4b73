//! An 8-bit grey image, the detector's input, and its loading from PNG or JPEG files.

use std::path::{Path, PathBuf};

/// Width × height bytes, row-major, no padding.
#[derive(Clone, Debug, PartialEq)]
pub struct GrayImage {
    width: usize,
    height: usize,
    pixels: Vec<u8>,
}

/// Why an image file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    #[error("{}: {source}", .path.display())]
    Read { path: PathBuf, source: std::io::Error },
    #[error("{}: not a readable PNG or JPEG image ({why})", .path.display())]
    Decode { path: PathBuf, why: String },
    #[error("{}: the image is empty (0 px wide or high)", .path.display())]
    Empty { path: PathBuf },
}

impl GrayImage {
    /// An image of `pixels` (width × height bytes).
    pub fn new(width: usize, height: usize, pixels: Vec<u8>) -> Option<GrayImage> {
        (pixels.len() == width * height).then_some(GrayImage { width, height, pixels })
    }

    /// A uniform image.
    pub fn filled(width: usize, height: usize, level: u8) -> GrayImage {
        GrayImage { width, height, pixels: vec![level; width * height] }
    }

    pub fn width(&self) -> usize {
        self.width
    }

    pub fn height(&self) -> usize {
        self.height
    }

    pub fn pixels(&self) -> &[u8] {
        &self.pixels
    }

    pub fn pixels_mut(&mut self) -> &mut [u8] {
        &mut self.pixels
    }

    /// Reads a PNG or JPEG file (by its content, not its name), colour turned to luma.
    pub fn load(path: &Path) -> Result<GrayImage, ImageError> {
        let bytes = std::fs::read(path).map_err(|source| ImageError::Read { path: path.to_path_buf(), source })?;
        GrayImage::decode(&bytes, path)
    }

    /// Decodes PNG or JPEG bytes; `path` names them in errors.
    pub fn decode(bytes: &[u8], path: &Path) -> Result<GrayImage, ImageError> {
        let decode = |why: String| ImageError::Decode { path: path.to_path_buf(), why };
        let format = image::guess_format(bytes).map_err(|e| decode(e.to_string()))?;
        if !matches!(format, image::ImageFormat::Png | image::ImageFormat::Jpeg) {
            return Err(decode(format!("{format:?} is not supported")));
        }
        let decoded = image::load_from_memory_with_format(bytes, format).map_err(|e| decode(e.to_string()))?;
        let luma = decoded.into_luma8();
        let (width, height) = (luma.width() as usize, luma.height() as usize);
        if width == 0 || height == 0 {
            return Err(ImageError::Empty { path: path.to_path_buf() });
        }
        Ok(GrayImage { width, height, pixels: luma.into_raw() })
    }

    /// The image as 8-bit grey PNG bytes.
    pub fn to_png(&self) -> Vec<u8> {
        let mut bytes = Vec::new();
        let encoder = image::codecs::png::PngEncoder::new(&mut bytes);
        image::ImageEncoder::write_image(
            encoder,
            &self.pixels,
            self.width as u32,
            self.height as u32,
            image::ExtendedColorType::L8,
        )
        .expect("an in-memory PNG of a consistent image");
        bytes
    }

    /// Writes the image as an 8-bit grey PNG.
    pub fn save_png(&self, path: &Path) -> Result<(), ImageError> {
        let image = image::GrayImage::from_raw(self.width as u32, self.height as u32, self.pixels.clone())
            .ok_or_else(|| ImageError::Empty { path: path.to_path_buf() })?;
        image.save_with_format(path, image::ImageFormat::Png).map_err(|e| match e {
            image::ImageError::IoError(source) => ImageError::Read { path: path.to_path_buf(), source },
            other => ImageError::Decode { path: path.to_path_buf(), why: other.to_string() },
        })
    }
}
