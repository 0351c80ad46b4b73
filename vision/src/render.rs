//! Synthetic camera frames for tests and benchmarks: a pinhole camera (with its
//! distortion) over a table, can tops as discs, tags pasted flat at known poses in true
//! perspective, occluders, and what a real colour stream adds: uneven light, blur and
//! sensor noise. Each pixel is the mean of `supersample`² rays, so edges are anti-aliased
//! as a lens would.

use crate::apriltag::Pattern;
use crate::camera::Camera;
use crate::gray::GrayImage;
use nalgebra::{Isometry3, Point3};

/// A tag printed black on white, lying flat.
#[derive(Clone, Debug)]
pub struct PrintedTag {
    pub pattern: Pattern,
    /// Its centre (robot frame, m).
    pub centre: [f64; 3],
    /// The printed x axis's direction about z (rad).
    pub yaw: f64,
    /// The black border's edge (m).
    pub size: f64,
}

/// A flat disc (a can's top) or, with `half` set, a flat rectangle (an occluder: an arm,
/// a hand, a sheet) at a height.
#[derive(Clone, Copy, Debug)]
pub struct Patch {
    pub centre: [f64; 3],
    pub shape: PatchShape,
    pub level: u8,
}

#[derive(Clone, Copy, Debug)]
pub enum PatchShape {
    Disc {
        radius: f64,
    },
    /// Half extents along x and y after rotating by `yaw`.
    Rectangle {
        half: [f64; 2],
        yaw: f64,
    },
}

/// What the camera looks at. Drawn from the lowest surface up; a surface hides what is
/// below it.
#[derive(Clone, Debug, Default)]
pub struct Table {
    pub z: f64,
    pub level: u8,
    pub patches: Vec<Patch>,
    pub tags: Vec<PrintedTag>,
}

impl Table {
    /// A bare table at height `z`, of grey `level`.
    pub fn new(z: f64, level: u8) -> Table {
        Table { z, level, patches: Vec::new(), tags: Vec::new() }
    }

    /// A can standing at `xy`, its top at `top`: a light disc of `radius` with a tag of
    /// edge `size` centred on it, turned by `yaw`.
    pub fn add_can(&mut self, pattern: Pattern, xy: [f64; 2], yaw: f64, top: f64, radius: f64, size: f64) {
        let centre = [xy[0], xy[1], top];
        self.patches.push(Patch { centre, shape: PatchShape::Disc { radius }, level: 200 });
        self.tags.push(PrintedTag { pattern, centre, yaw, size });
    }

    /// A tag lying flat at `centre` (a calibration tag on the table).
    pub fn add_tag(&mut self, pattern: Pattern, centre: [f64; 3], yaw: f64, size: f64) {
        self.tags.push(PrintedTag { pattern, centre, yaw, size });
    }
}

/// How the frame is exposed and degraded.
#[derive(Clone, Copy, Debug)]
pub struct Exposure {
    /// Rays per pixel on a side.
    pub supersample: usize,
    /// Intensity = gain × reflectance + offset.
    pub gain: f64,
    pub offset: f64,
    /// Light falling off across the image: the right edge gets this fraction less.
    pub falloff: f64,
    /// Gaussian blur σ (px; 0 = sharp).
    pub blur: f64,
    /// Sensor noise σ (grey levels).
    pub noise: f64,
    pub seed: u64,
}

impl Default for Exposure {
    fn default() -> Self {
        Exposure { supersample: 2, gain: 1.0, offset: 0.0, falloff: 0.0, blur: 0.0, noise: 0.0, seed: 1 }
    }
}

/// The printed black and white, as reflectances.
const INK: f64 = 25.0;
const PAPER: f64 = 235.0;

/// Renders `table` through `camera` placed at `robot_from_camera`.
pub fn render(camera: &Camera, robot_from_camera: &Isometry3<f64>, table: &Table, exposure: &Exposure) -> GrayImage {
    let (w, h) = (camera.width, camera.height);
    let n = exposure.supersample.max(1);
    let mut acc = vec![0.0f64; w * h];
    let origin = robot_from_camera.translation.vector;

    // Surfaces from the lowest up, each with its pixel box.
    enum Surface<'a> {
        Patch(&'a Patch),
        Tag(&'a PrintedTag),
    }
    let mut surfaces: Vec<(f64, Surface)> = table
        .patches
        .iter()
        .map(|p| (p.centre[2], Surface::Patch(p)))
        .chain(table.tags.iter().map(|t| (t.centre[2], Surface::Tag(t))))
        .collect();
    surfaces.sort_by(|a, b| a.0.total_cmp(&b.0));

    let ray = |px: f64, py: f64| {
        let [x, y] = camera.normalized_of_pixel([px, py]);
        robot_from_camera.rotation * nalgebra::Vector3::new(x, y, 1.0)
    };
    let hit = |d: &nalgebra::Vector3<f64>, z: f64| {
        let s = (z - origin.z) / d.z;
        (s > 0.0 && s.is_finite()).then(|| [origin.x + d.x * s, origin.y + d.y * s])
    };

    // Each surface's box in the image: the projected corners of the square around it, a
    // few pixels wider for the lens's curvature. Pixels in no box see the bare table and
    // need no rays.
    let boxes: Vec<[f64; 4]> = surfaces
        .iter()
        .map(|(z, surface)| {
            let (c, r) = match surface {
                Surface::Patch(p) => (
                    p.centre,
                    match p.shape {
                        PatchShape::Disc { radius } => radius,
                        PatchShape::Rectangle { half, .. } => half[0].hypot(half[1]),
                    },
                ),
                Surface::Tag(t) => {
                    let quiet = t.pattern.total_width as f64 / t.pattern.width_at_border as f64;
                    (t.centre, t.size / 2.0 * quiet * std::f64::consts::SQRT_2)
                }
            };
            let corners = [[-r, -r], [r, -r], [r, r], [-r, r]]
                .map(|[dx, dy]| camera.project(robot_from_camera, &Point3::new(c[0] + dx, c[1] + dy, *z)));
            if corners.iter().any(Option::is_none) {
                return [f64::NEG_INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::INFINITY];
            }
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for [u, v] in corners.into_iter().flatten() {
                lo = [lo[0].min(u), lo[1].min(v)];
                hi = [hi[0].max(u), hi[1].max(v)];
            }
            [lo[0] - 3.0, lo[1] - 3.0, hi[0] + 3.0, hi[1] + 3.0]
        })
        .collect();
    let mut near: Vec<usize> = Vec::with_capacity(surfaces.len());
    let mut on_row: Vec<usize> = Vec::with_capacity(surfaces.len());

    for (row, line) in acc.chunks_mut(w).enumerate() {
        let v = row as f64;
        on_row.clear();
        on_row.extend((0..surfaces.len()).filter(|&k| v >= boxes[k][1] && v <= boxes[k][3]));
        for (col, out) in line.iter_mut().enumerate() {
            let u = col as f64;
            near.clear();
            near.extend(on_row.iter().copied().filter(|&k| u >= boxes[k][0] && u <= boxes[k][2]));
            let mut sum = 0.0;
            for sy in 0..n {
                for sx in 0..n {
                    let mut level = table.level as f64;
                    if near.is_empty() {
                        sum += level;
                        continue;
                    }
                    let px = col as f64 + (sx as f64 + 0.5) / n as f64 - 0.5;
                    let py = row as f64 + (sy as f64 + 0.5) / n as f64 - 0.5;
                    let d = ray(px, py);
                    for (z, surface) in near.iter().map(|&k| &surfaces[k]) {
                        let Some([x, y]) = hit(&d, *z) else { continue };
                        match surface {
                            Surface::Patch(p) => {
                                let (dx, dy) = (x - p.centre[0], y - p.centre[1]);
                                let inside = match p.shape {
                                    PatchShape::Disc { radius } => dx * dx + dy * dy <= radius * radius,
                                    PatchShape::Rectangle { half, yaw } => {
                                        let (s, c) = yaw.sin_cos();
                                        (c * dx + s * dy).abs() <= half[0] && (-s * dx + c * dy).abs() <= half[1]
                                    }
                                };
                                if inside {
                                    level = p.level as f64;
                                }
                            }
                            Surface::Tag(t) => {
                                let (dx, dy) = (x - t.centre[0], y - t.centre[1]);
                                let (s, c) = t.yaw.sin_cos();
                                let half = t.size / 2.0;
                                let (u, v) = ((c * dx + s * dy) / half, (-s * dx + c * dy) / half);
                                if let Some(cell) = t.pattern.at(u, v) {
                                    level = if cell == 0 { INK } else { PAPER };
                                }
                            }
                        }
                    }
                    sum += level;
                }
            }
            let light = 1.0 - exposure.falloff * col as f64 / w.max(1) as f64;
            *out = exposure.gain * light * sum / (n * n) as f64 + exposure.offset;
        }
    }
    if exposure.blur > 0.0 {
        blur(&mut acc, w, h, exposure.blur);
    }
    // Noise from a table of normal draws, picked by a seeded hash of the pixel: a draw a
    // pixel costs a few cycles instead of a logarithm and a cosine.
    let mut rng = exposure.seed.max(1);
    let table: Vec<f64> =
        if exposure.noise > 0.0 { (0..NOISE_TABLE).map(|_| gaussian(&mut rng)).collect() } else { Vec::new() };
    let mut state = exposure.seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    let pixels = acc
        .iter()
        .map(|v| {
            let noisy = if exposure.noise > 0.0 {
                // xorshift64
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                v + exposure.noise * table[(state % NOISE_TABLE as u64) as usize]
            } else {
                *v
            };
            noisy.round().clamp(0.0, 255.0) as u8
        })
        .collect();
    GrayImage::new(w, h, pixels).expect("w × h pixels")
}

/// Normal draws the noise picks from.
const NOISE_TABLE: usize = 1 << 16;

/// Separable Gaussian blur, edges clamped.
fn blur(image: &mut [f64], w: usize, h: usize, sigma: f64) {
    let radius = (3.0 * sigma).ceil() as isize;
    let kernel: Vec<f64> = (-radius..=radius).map(|k| (-(k * k) as f64 / (2.0 * sigma * sigma)).exp()).collect();
    let total: f64 = kernel.iter().sum();
    let mut tmp = vec![0.0; image.len()];
    let at = |i: isize, n: usize| i.clamp(0, n as isize - 1) as usize;
    for y in 0..h {
        for x in 0..w {
            tmp[y * w + x] = kernel
                .iter()
                .enumerate()
                .map(|(k, g)| g * image[y * w + at(x as isize + k as isize - radius, w)])
                .sum::<f64>()
                / total;
        }
    }
    for y in 0..h {
        for x in 0..w {
            image[y * w + x] = kernel
                .iter()
                .enumerate()
                .map(|(k, g)| g * tmp[at(y as isize + k as isize - radius, h) * w + x])
                .sum::<f64>()
                / total;
        }
    }
}

/// A standard normal draw (Box–Muller on splitmix64).
fn gaussian(state: &mut u64) -> f64 {
    let mut next = || {
        *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let u = 1.0 - next();
    let v = next();
    (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
}

/// A camera looking down at `target` from `eye`, the image's top toward `up_hint`
/// (robot frame): for placing test cameras.
pub fn look_at(eye: [f64; 3], target: [f64; 3], up_hint: [f64; 3]) -> Isometry3<f64> {
    let eye = Point3::from(eye);
    let forward = (Point3::from(target) - eye).normalize();
    // Camera y points down the image: away from `up_hint`.
    let right = forward.cross(&nalgebra::Vector3::from(up_hint)).normalize();
    let down = forward.cross(&right);
    let rotation = nalgebra::Rotation3::from_basis_unchecked(&[right, down, forward]);
    Isometry3::from_parts(eye.coords.into(), nalgebra::UnitQuaternion::from_rotation_matrix(&rotation))
}
