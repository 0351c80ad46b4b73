//! `robot_from_camera` from calibration tags of known robot-frame position: a
//! perspective-n-point problem on the tags' centres.
//!
//! The start is a homography from the best-fitting plane of the tags (they usually lie on
//! the table) to the image, decomposed into a pose; Gauss–Newton on the reprojection
//! error of every centre then refines it, off-plane tags included.

use crate::camera::Camera;
use nalgebra::{
    DMatrix, Isometry3, Matrix3, Point3, Rotation3, SMatrix, SVector, Translation3, UnitQuaternion, Vector3,
};

/// A calibration tag seen in the frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sighting {
    pub id: u32,
    /// Its centre in the image (px).
    pub pixel: [f64; 2],
    /// Its centre in the robot frame (m), from the tags file.
    pub position: [f64; 3],
}

/// How well the solved pose explains one tag.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Residual {
    pub id: u32,
    /// Reprojection error (px).
    pub pixels: f64,
    /// The distance, on the tag's own plane, between where the solved camera puts it and
    /// where the tags file says it is (m).
    pub metres: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Calibration {
    pub robot_from_camera: Isometry3<f64>,
    pub residuals: Vec<Residual>,
}

impl Calibration {
    pub fn rms_pixels(&self) -> f64 {
        (self.residuals.iter().map(|r| r.pixels * r.pixels).sum::<f64>() / self.residuals.len().max(1) as f64).sqrt()
    }
}

#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CalibrationError {
    #[error("{seen} calibration tag(s) seen{}, at least 4 are needed", ids_text(.ids))]
    TooFew { seen: usize, ids: Vec<u32> },
    #[error("the calibration tags{} lie (nearly) on one line: they span {width:.3} m across it, at least {needed:.3} m is needed", ids_text(.ids))]
    Collinear { ids: Vec<u32>, width: f64, needed: f64 },
    #[error("tags {0} and {1} are listed at the same position")]
    SamePosition(u32, u32),
    #[error("no camera pose explains the calibration tags (the solve did not converge): check their positions in the tags file")]
    NoPose,
}

fn ids_text(ids: &[u32]) -> String {
    if ids.is_empty() {
        String::new()
    } else {
        format!(" ({})", ids.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(", "))
    }
}

/// The calibration tags must span at least this much across their main direction (m).
pub const MIN_WIDTH: f64 = 0.05;

/// Solves `robot_from_camera` for `camera`'s intrinsics from ≥ 4 sightings.
pub fn calibrate(camera: &Camera, sightings: &[Sighting]) -> Result<Calibration, CalibrationError> {
    let ids: Vec<u32> = sightings.iter().map(|s| s.id).collect();
    if sightings.len() < 4 {
        return Err(CalibrationError::TooFew { seen: sightings.len(), ids });
    }
    for (i, a) in sightings.iter().enumerate() {
        for b in &sightings[i + 1..] {
            if (Vector3::from(a.position) - Vector3::from(b.position)).norm() < 1e-3 {
                return Err(CalibrationError::SamePosition(a.id, b.id));
            }
        }
    }
    let points: Vec<Point3<f64>> = sightings.iter().map(|s| Point3::from(s.position)).collect();
    let rays: Vec<[f64; 2]> = sightings.iter().map(|s| camera.normalized_of_pixel(s.pixel)).collect();
    let plane = Plane::fit(&points);
    if plane.widths[1] < MIN_WIDTH {
        return Err(CalibrationError::Collinear { ids, width: plane.widths[1], needed: MIN_WIDTH });
    }
    let start = homography_pose(&plane, &points, &rays).ok_or(CalibrationError::NoPose)?;
    let camera_from_robot = refine(start, &points, &rays).ok_or(CalibrationError::NoPose)?;
    let mut robot_from_camera = camera_from_robot.inverse();
    // q and −q are one rotation; the one with w ≥ 0 is the one people write.
    if robot_from_camera.rotation.w < 0.0 {
        let q = robot_from_camera.rotation.into_inner();
        robot_from_camera.rotation = UnitQuaternion::new_unchecked(-q);
    }
    let residuals = sightings
        .iter()
        .map(|s| {
            let p = Point3::from(s.position);
            let pixels = camera
                .project(&robot_from_camera, &p)
                .map_or(f64::INFINITY, |q| ((q[0] - s.pixel[0]).powi(2) + (q[1] - s.pixel[1]).powi(2)).sqrt());
            let metres =
                camera.on_plane(&robot_from_camera, s.pixel, s.position[2]).map_or(f64::INFINITY, |q| (q - p).norm());
            Residual { id: s.id, pixels, metres }
        })
        .collect();
    Ok(Calibration { robot_from_camera, residuals })
}

/// The best-fitting plane of points: centroid, axes by spread, and the spread's widths
/// (twice the RMS distance along each axis).
struct Plane {
    centroid: Point3<f64>,
    axes: [Vector3<f64>; 3],
    widths: [f64; 3],
}

impl Plane {
    fn fit(points: &[Point3<f64>]) -> Plane {
        let n = points.len() as f64;
        let centroid = Point3::from(points.iter().map(|p| p.coords).sum::<Vector3<f64>>() / n);
        let mut scatter = Matrix3::zeros();
        for p in points {
            let d = p - centroid;
            scatter += d * d.transpose();
        }
        let eigen = (scatter / n).symmetric_eigen();
        let mut order = [0usize, 1, 2];
        order.sort_by(|&a, &b| eigen.eigenvalues[b].total_cmp(&eigen.eigenvalues[a]));
        let axes = order.map(|k| eigen.eigenvectors.column(k).into_owned());
        let widths = order.map(|k| 2.0 * eigen.eigenvalues[k].max(0.0).sqrt());
        // A right-handed frame.
        let axes = [axes[0], axes[1], axes[0].cross(&axes[1])];
        Plane { centroid, axes, widths }
    }

    fn coordinates(&self, p: &Point3<f64>) -> [f64; 2] {
        let d = p - self.centroid;
        [d.dot(&self.axes[0]), d.dot(&self.axes[1])]
    }
}

/// A pose from the homography between the plane's coordinates and the normalised image
/// coordinates (Zhang's decomposition).
fn homography_pose(plane: &Plane, points: &[Point3<f64>], rays: &[[f64; 2]]) -> Option<Isometry3<f64>> {
    let mut a = DMatrix::<f64>::zeros(2 * points.len(), 9);
    for (k, (p, m)) in points.iter().zip(rays).enumerate() {
        let [x, y] = plane.coordinates(p);
        let [u, v] = *m;
        let rows = [[x, y, 1.0, 0.0, 0.0, 0.0, -u * x, -u * y, -u], [0.0, 0.0, 0.0, x, y, 1.0, -v * x, -v * y, -v]];
        for (r, row) in rows.iter().enumerate() {
            for (c, value) in row.iter().enumerate() {
                a[(2 * k + r, c)] = *value;
            }
        }
    }
    // The null vector of A: the eigenvector of AᵀA of the smallest eigenvalue.
    let ata = a.transpose() * &a;
    let eigen = ata.symmetric_eigen();
    let smallest = (0..9).min_by(|&i, &j| eigen.eigenvalues[i].total_cmp(&eigen.eigenvalues[j]))?;
    let h = eigen.eigenvectors.column(smallest);
    let hm = Matrix3::new(h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], h[8]);
    let (h1, h2, h3) = (hm.column(0).into_owned(), hm.column(1).into_owned(), hm.column(2).into_owned());
    let mut scale = 2.0 / (h1.norm() + h2.norm());
    // The plane is in front of the camera: positive depth of its origin.
    if h3.z * scale < 0.0 {
        scale = -scale;
    }
    let (r1, r2, t) = (h1 * scale, h2 * scale, h3 * scale);
    let r = Matrix3::from_columns(&[r1, r2, r1.cross(&r2)]);
    // The nearest rotation.
    let svd = r.svd(true, true);
    let (u, vt) = (svd.u?, svd.v_t?);
    let mut rotation = u * vt;
    if rotation.determinant() < 0.0 {
        rotation = u * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0)) * vt;
    }
    let camera_from_plane = Isometry3::from_parts(
        Translation3::from(t),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(rotation)),
    );
    let plane_rotation = Rotation3::from_basis_unchecked(&plane.axes);
    let robot_from_plane = Isometry3::from_parts(
        Translation3::from(plane.centroid.coords),
        UnitQuaternion::from_rotation_matrix(&plane_rotation),
    );
    Some(camera_from_plane * robot_from_plane.inverse())
}

/// Gauss–Newton (damped) on the reprojection error in normalised coordinates.
fn refine(start: Isometry3<f64>, points: &[Point3<f64>], rays: &[[f64; 2]]) -> Option<Isometry3<f64>> {
    let residuals = |pose: &Isometry3<f64>| -> Option<Vec<f64>> {
        let mut r = Vec::with_capacity(2 * points.len());
        for (p, m) in points.iter().zip(rays) {
            let q = pose.transform_point(p);
            if q.z <= 1e-6 {
                return None;
            }
            r.push(q.x / q.z - m[0]);
            r.push(q.y / q.z - m[1]);
        }
        Some(r)
    };
    let cost = |r: &[f64]| r.iter().map(|v| v * v).sum::<f64>();
    let perturb = |pose: &Isometry3<f64>, delta: &SVector<f64, 6>| {
        let rotation = UnitQuaternion::from_scaled_axis(Vector3::new(delta[0], delta[1], delta[2]));
        let translation = Translation3::new(delta[3], delta[4], delta[5]);
        Isometry3::from_parts(translation, rotation) * pose
    };
    let mut pose = start;
    let mut r = residuals(&pose)?;
    let mut lambda = 1e-6;
    for _ in 0..100 {
        let mut jacobian = DMatrix::<f64>::zeros(r.len(), 6);
        for k in 0..6 {
            let mut delta = SVector::<f64, 6>::zeros();
            delta[k] = 1e-7;
            let moved = residuals(&perturb(&pose, &delta))?;
            for (i, (a, b)) in moved.iter().zip(&r).enumerate() {
                jacobian[(i, k)] = (a - b) / 1e-7;
            }
        }
        let jt = jacobian.transpose();
        let jtj: SMatrix<f64, 6, 6> = (&jt * &jacobian).fixed_view::<6, 6>(0, 0).into_owned();
        let jtr: SVector<f64, 6> =
            (&jt * DMatrix::from_column_slice(r.len(), 1, &r)).fixed_view::<6, 1>(0, 0).into_owned();
        let damped = jtj + SMatrix::<f64, 6, 6>::identity() * lambda * jtj.diagonal().max();
        let step = damped.cholesky()?.solve(&(-jtr));
        let candidate = perturb(&pose, &step);
        match residuals(&candidate) {
            Some(next) if cost(&next) <= cost(&r) => {
                let done = step.norm() < 1e-12;
                pose = candidate;
                r = next;
                lambda = (lambda / 10.0).max(1e-12);
                if done {
                    break;
                }
            }
            _ => lambda *= 10.0,
        }
        if lambda > 1e6 {
            break;
        }
    }
    Some(pose)
}

/// The calibration tags among `detections`, with their positions from `tags` (sorted by
/// id; an id read twice is dropped, as no position can tell which read is right).
pub fn sightings(detections: &[crate::apriltag::Detection], tags: &crate::tags_file::Tags) -> Vec<Sighting> {
    let mut out: Vec<Sighting> = detections
        .iter()
        .filter(|d| detections.iter().filter(|e| e.id == d.id).count() == 1)
        .filter_map(|d| {
            tags.calibration_tag(d.id).map(|c| Sighting { id: d.id, pixel: d.center, position: c.position })
        })
        .collect();
    out.sort_by_key(|s| s.id);
    out
}
