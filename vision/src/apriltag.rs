//! A safe wrapper of the AprilTag C library (3.4.5, bundled by `apriltag-sys`): a
//! [`Detector`] of one tag [`Family`], run on a [`GrayImage`], giving [`Detection`]s with
//! the library's decision margin and Hamming distance.
//!
//! Everything the C side allocates is freed here, in `Drop`; nothing it returns outlives
//! the call that returned it (detections are copied out, then destroyed).

use crate::gray::GrayImage;
use apriltag_sys as sys;

/// The tag families the library ships.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Family {
    Tag16h5,
    Tag25h9,
    Tag36h11,
    TagCircle21h7,
    TagCircle49h12,
    TagCustom48h12,
    TagStandard41h12,
    TagStandard52h13,
}

impl Family {
    pub const ALL: [Family; 8] = [
        Family::Tag16h5,
        Family::Tag25h9,
        Family::Tag36h11,
        Family::TagCircle21h7,
        Family::TagCircle49h12,
        Family::TagCustom48h12,
        Family::TagStandard41h12,
        Family::TagStandard52h13,
    ];

    /// The library's name of the family (`tag36h11`, …).
    pub fn name(self) -> &'static str {
        match self {
            Family::Tag16h5 => "tag16h5",
            Family::Tag25h9 => "tag25h9",
            Family::Tag36h11 => "tag36h11",
            Family::TagCircle21h7 => "tagCircle21h7",
            Family::TagCircle49h12 => "tagCircle49h12",
            Family::TagCustom48h12 => "tagCustom48h12",
            Family::TagStandard41h12 => "tagStandard41h12",
            Family::TagStandard52h13 => "tagStandard52h13",
        }
    }

    /// The family named `name`, or None.
    pub fn from_name(name: &str) -> Option<Family> {
        Family::ALL.into_iter().find(|f| f.name() == name)
    }

    fn create(self) -> *mut sys::apriltag_family_t {
        // SAFETY: the constructors take nothing and return a new family (or null on
        // allocation failure, checked by the caller).
        unsafe {
            match self {
                Family::Tag16h5 => sys::tag16h5_create(),
                Family::Tag25h9 => sys::tag25h9_create(),
                Family::Tag36h11 => sys::tag36h11_create(),
                Family::TagCircle21h7 => sys::tagCircle21h7_create(),
                Family::TagCircle49h12 => sys::tagCircle49h12_create(),
                Family::TagCustom48h12 => sys::tagCustom48h12_create(),
                Family::TagStandard41h12 => sys::tagStandard41h12_create(),
                Family::TagStandard52h13 => sys::tagStandard52h13_create(),
            }
        }
    }

    fn destroy(self, family: *mut sys::apriltag_family_t) {
        // SAFETY: `family` came from this family's `create` and is destroyed once.
        unsafe {
            match self {
                Family::Tag16h5 => sys::tag16h5_destroy(family),
                Family::Tag25h9 => sys::tag25h9_destroy(family),
                Family::Tag36h11 => sys::tag36h11_destroy(family),
                Family::TagCircle21h7 => sys::tagCircle21h7_destroy(family),
                Family::TagCircle49h12 => sys::tagCircle49h12_destroy(family),
                Family::TagCustom48h12 => sys::tagCustom48h12_destroy(family),
                Family::TagStandard41h12 => sys::tagStandard41h12_destroy(family),
                Family::TagStandard52h13 => sys::tagStandard52h13_destroy(family),
            }
        }
    }
}

/// A tag the detector found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Detection {
    pub id: u32,
    /// Bits corrected to decode it (0 is a perfect read).
    pub hamming: u32,
    /// The library's decision margin: the mean distance of the data bits' intensities
    /// from the threshold; small values are weak reads.
    pub margin: f64,
    /// The tag's centre in the image (px, a pixel's centre at its integer coordinates),
    /// through the homography (exact under perspective, unlike the corners' mean).
    pub center: [f64; 2],
    /// The black border's outer corners (px), in the tag's own frame's order: (−1, −1),
    /// (1, −1), (1, 1), (−1, 1) with x to the printed tag's right and y to its top — seen
    /// from the front, bottom left, bottom right, top right, top left.
    pub corners: [[f64; 2]; 4],
}

/// How the detector works. The defaults are measured (docs/BENCHMARKS.md, "AprilTag
/// detection"): on noisy 1280×960 frames of 40 px tags, decimation 2 with a 0.8 px blur
/// finds every tag as precisely as full resolution, 10× faster.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DetectorOptions {
    /// Quads are found on the image decimated by this factor: 1 (full resolution), 1.5 or
    /// a whole number, the only factors the library does right. The
    /// edges are then refined at full resolution, so the poses lose nothing. Sensor noise
    /// makes segments of every speck: the less decimation, the more.
    pub quad_decimate: f32,
    /// Gaussian blur σ before quad finding (px; 0 = none; negative: sharpening).
    pub quad_sigma: f32,
    /// Worker threads.
    pub threads: usize,
    /// Reads correcting more bits than this are discarded (≤ 2 for the library).
    pub max_hamming: u32,
}

impl Default for DetectorOptions {
    fn default() -> Self {
        DetectorOptions { quad_decimate: 2.0, quad_sigma: 0.8, threads: 1, max_hamming: 1 }
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DetectorError {
    #[error("the AprilTag library could not allocate its detector or the {0} family")]
    Allocation(&'static str),
    #[error("an image of {width}×{height} px cannot be searched (at most 32767 on a side, at least 1)")]
    ImageSize { width: usize, height: usize },
    #[error("quad_decimate {0}: the library decimates by 1.5 or a whole factor ≥ 1 (another is done as its whole part, and every quad then scaled wrong)")]
    Decimation(f32),
    #[error("max_hamming {0}: the library corrects at most 2 bits")]
    Hamming(u32),
    #[error("tag {id} is not in {family} (which has {count} codes)")]
    NoSuchTag { id: u32, family: &'static str, count: u32 },
}

/// A detector of one family. Not `Sync` (the library's detector is not); `Send`, so a
/// perception thread can own it.
pub struct Detector {
    family: Family,
    max_hamming: u32,
    raw_family: *mut sys::apriltag_family_t,
    detector: *mut sys::apriltag_detector_t,
}

// SAFETY: the detector and family are owned exclusively by this value, the library keeps
// no thread-local state, and `detect` takes `&mut self`.
unsafe impl Send for Detector {}

impl Detector {
    pub fn new(family: Family, options: DetectorOptions) -> Result<Detector, DetectorError> {
        if options.max_hamming > 2 {
            return Err(DetectorError::Hamming(options.max_hamming));
        }
        let d = options.quad_decimate;
        if !(d == 1.5 || ((1.0..=64.0).contains(&d) && d.fract() == 0.0)) {
            return Err(DetectorError::Decimation(d));
        }
        let raw_family = family.create();
        if raw_family.is_null() {
            return Err(DetectorError::Allocation(family.name()));
        }
        // SAFETY: creation takes nothing; a null result is checked.
        let detector = unsafe { sys::apriltag_detector_create() };
        if detector.is_null() {
            family.destroy(raw_family);
            return Err(DetectorError::Allocation(family.name()));
        }
        // SAFETY: both pointers are valid; the detector keeps a reference to the family,
        // which outlives it (dropped after it, in Drop).
        unsafe {
            sys::apriltag_detector_add_family_bits(detector, raw_family, options.max_hamming as i32);
            (*detector).quad_decimate = options.quad_decimate;
            (*detector).quad_sigma = options.quad_sigma;
            (*detector).nthreads = options.threads.clamp(1, 64) as i32;
            (*detector).refine_edges = true;
        }
        Ok(Detector { family, max_hamming: options.max_hamming, raw_family, detector })
    }

    pub fn family(&self) -> Family {
        self.family
    }

    /// The options as the library holds them.
    pub fn options(&self) -> DetectorOptions {
        // SAFETY: the detector is valid for self's life.
        let d = unsafe { &*self.detector };
        DetectorOptions {
            quad_decimate: d.quad_decimate,
            quad_sigma: d.quad_sigma,
            threads: d.nthreads as usize,
            max_hamming: self.max_hamming,
        }
    }

    /// (decimation, blur σ) as the library holds them.
    fn filtering(&self) -> (f32, f32) {
        // SAFETY: the detector is valid for self's life.
        unsafe { ((*self.detector).quad_decimate, (*self.detector).quad_sigma) }
    }

    /// The tags in `image`, in the library's order.
    pub fn detect(&mut self, image: &GrayImage) -> Result<Vec<Detection>, DetectorError> {
        let (width, height) = (image.width(), image.height());
        if width == 0 || height == 0 || width > 32767 || height > 32767 {
            return Err(DetectorError::ImageSize { width, height });
        }
        // Undecimated with a blur (or sharpening) σ, the library filters the caller's
        // buffer in place (apriltag.c: `quad_im = im_orig`, then the blur): it gets a
        // copy. Otherwise it only reads, and the image is borrowed.
        let (decimate, sigma) = self.filtering();
        let writes = decimate <= 1.0 && sigma != 0.0;
        let mut copy = writes.then(|| image.pixels().to_vec());
        let buf = match copy.as_mut() {
            Some(c) => c.as_mut_ptr(),
            None => image.pixels().as_ptr() as *mut u8,
        };
        let mut raw = sys::image_u8_t { width: width as i32, height: height as i32, stride: width as i32, buf };
        // SAFETY: the detector is valid; `raw` describes a buffer of width × height bytes
        // that lives through the call; the library writes only to a `copy` (above).
        let found = unsafe { sys::apriltag_detector_detect(self.detector, &mut raw) };
        if found.is_null() {
            return Ok(Vec::new());
        }
        // SAFETY: `found` is a zarray of `apriltag_detection_t *`, read within its size,
        // then destroyed once with the detections it holds.
        let detections = unsafe {
            let array = &*found;
            let items = array.data as *const *const sys::apriltag_detection_t;
            let detections = (0..array.size.max(0) as usize)
                .map(|k| {
                    let d = &**items.add(k);
                    // The library puts a pixel's centre at +0.5; camera calibrations
                    // (OpenCV's, the RealSense's) at its integer coordinates.
                    let shift = |[x, y]: [f64; 2]| [x - 0.5, y - 0.5];
                    Detection {
                        id: d.id as u32,
                        hamming: d.hamming as u32,
                        margin: d.decision_margin as f64,
                        center: shift(d.c),
                        corners: d.p.map(shift),
                    }
                })
                .collect();
            sys::apriltag_detections_destroy(found);
            detections
        };
        Ok(detections)
    }

    /// Tag `id`'s pattern as the library draws it: `total_width` × `total_width` cells,
    /// row-major from the printed tag's top left, 0 black, 255 white (the outer ring is
    /// the white quiet zone). For rendering test images.
    pub fn pattern(&self, id: u32) -> Result<Pattern, DetectorError> {
        // SAFETY: the family is valid; `apriltag_to_image` asserts `idx < ncodes`, which
        // is checked first, so it cannot abort.
        unsafe {
            let family = &*self.raw_family;
            if id >= family.ncodes {
                return Err(DetectorError::NoSuchTag { id, family: self.family.name(), count: family.ncodes });
            }
            let image = sys::apriltag_to_image(self.raw_family, id);
            if image.is_null() {
                return Err(DetectorError::Allocation(self.family.name()));
            }
            let im = &*image;
            let n = im.width as usize;
            let mut cells = Vec::with_capacity(n * n);
            for row in 0..im.height as usize {
                cells.extend_from_slice(std::slice::from_raw_parts(im.buf.add(row * im.stride as usize), n));
            }
            sys::image_u8_destroy(image);
            Ok(Pattern { total_width: n, width_at_border: family.width_at_border as usize, cells })
        }
    }
}

impl Drop for Detector {
    fn drop(&mut self) {
        // SAFETY: both were created in `new` and are destroyed once, the detector first
        // (it refers to the family).
        unsafe { sys::apriltag_detector_destroy(self.detector) };
        self.family.destroy(self.raw_family);
    }
}

/// A tag's printed pattern, in cells.
#[derive(Clone, Debug, PartialEq)]
pub struct Pattern {
    /// Cells on a side, quiet zone included.
    pub total_width: usize,
    /// Cells on a side of the black border's outer edge: the tag's size spans these.
    pub width_at_border: usize,
    /// Row-major, from the printed top left; 0 black, 255 white.
    pub cells: Vec<u8>,
}

impl Pattern {
    /// The cell at tag coordinates (u, v) ∈ [−1, 1]² of the black border's outer edge (u
    /// to the printed tag's right, v to its top), or None outside the pattern.
    pub fn at(&self, u: f64, v: f64) -> Option<u8> {
        let per_unit = self.width_at_border as f64 / 2.0;
        let half = self.total_width as f64 / 2.0;
        let col = (u * per_unit + half).floor();
        let row = (half - v * per_unit).floor();
        let n = self.total_width as f64;
        if !(0.0..n).contains(&col) || !(0.0..n).contains(&row) {
            return None;
        }
        Some(self.cells[row as usize * self.total_width + col as usize])
    }
}
