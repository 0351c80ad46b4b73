//! A camera frame with what was seen on it: each detected tag outlined (green: located,
//! orange: not in the tags file, red: not located, with why), its id and, for a located
//! tag, its robot-frame position and yaw. The frame is embedded (PNG, base64), so the
//! picture stands alone.

use super::escape;
use crate::view::sha1::base64;
use std::fmt::Write as _;
use vision::locator::FrameTags;
use vision::GrayImage;

/// The page: the frame embedded, a line of caption below it.
fn page(image: &GrayImage) -> String {
    let (w, h) = (image.width(), image.height());
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{}" viewBox="0 0 {w} {}" font-family="sans-serif">"#,
        h + 28,
        h + 28
    );
    let png = base64(&image.to_png());
    let _ = writeln!(svg, r#"<image x="0" y="0" width="{w}" height="{h}" href="data:image/png;base64,{png}"/>"#);
    svg
}

/// Text centred at (x, y), outlined in black so it reads on any background.
fn label(svg: &mut String, x: f64, y: f64, colour: &str, text: &str) {
    let style = r#"font-size="11" text-anchor="middle" stroke="black" stroke-width="3" paint-order="stroke""#;
    let _ = writeln!(svg, r#"<text x="{x:.1}" y="{y:.1}" fill="{colour}" {style}>{}</text>"#, escape(text));
}

/// The caption below the frame, and the page's end.
fn caption(svg: &mut String, image: &GrayImage, text: &str) {
    let y = image.height() + 19;
    let _ = writeln!(svg, r#"<text x="6" y="{y}" font-size="14" fill="black">{}</text>"#, escape(text));
    svg.push_str("</svg>\n");
}

/// The picture of `image` (named `name`) and its tags.
pub fn tags_picture(name: &str, image: &GrayImage, seen: &FrameTags) -> String {
    let mut svg = page(image);
    for d in &seen.detections {
        let located = seen.tags.iter().find(|t| t.id == d.id);
        let rejected = seen.rejected.iter().find(|e| e.id() == d.id);
        // Above the tag what it is; below it, where.
        let (colour, what, below) = match (located, rejected) {
            (Some(t), _) => (
                "#2ca02c",
                format!("{} {}", t.id, t.role.name()),
                format!("{:.3}, {:.3} m, {:.0}°", t.position[0], t.position[1], t.yaw.to_degrees().round() + 0.0),
            ),
            (None, Some(_)) => ("#d62728", format!("{} not located", d.id), String::new()),
            (None, None) => ("#ff7f0e", format!("{} unknown", d.id), String::new()),
        };
        let points: Vec<String> = d.corners.iter().map(|c| format!("{:.1},{:.1}", c[0], c[1])).collect();
        let outline = points.join(" ");
        let _ = writeln!(svg, r#"<polygon points="{outline}" fill="none" stroke="{colour}" stroke-width="2"/>"#);
        // The printed x axis: from the centre to the right edge's midpoint.
        let right = [(d.corners[1][0] + d.corners[2][0]) / 2.0, (d.corners[1][1] + d.corners[2][1]) / 2.0];
        let [cx, cy] = d.center;
        let _ = writeln!(
            svg,
            r#"<line x1="{cx:.1}" y1="{cy:.1}" x2="{:.1}" y2="{:.1}" stroke="{colour}" stroke-width="2"/>"#,
            right[0], right[1]
        );
        let top = d.corners.iter().map(|c| c[1]).fold(f64::INFINITY, f64::min);
        let bottom = d.corners.iter().map(|c| c[1]).fold(f64::NEG_INFINITY, f64::max);
        label(&mut svg, cx, top - 5.0, colour, &what);
        label(&mut svg, cx, bottom + 14.0, colour, &below);
    }
    let summary = format!(
        "{name}: {} located, {} unknown, {} not located{}",
        seen.tags.len(),
        seen.unknown.len(),
        seen.rejected.len(),
        seen.rejected.first().map_or(String::new(), |e| format!(" ({e})"))
    );
    caption(&mut svg, image, &summary);
    svg
}

/// A calibration frame: each calibration tag's centre as detected (green cross), where
/// the solved camera puts its listed position (red circle), the residual between them
/// drawn ten times longer, and its size.
pub fn calibration_picture(
    name: &str,
    image: &GrayImage,
    camera: &vision::Camera,
    sightings: &[vision::calibrate::Sighting],
    solved: &vision::calibrate::Calibration,
) -> String {
    let mut svg = page(image);
    for (s, r) in sightings.iter().zip(&solved.residuals) {
        let [u, v] = s.pixel;
        let (left, right, up, down) = (u - 8.0, u + 8.0, v - 8.0, v + 8.0);
        let cross = format!("M{left:.1},{v:.1}H{right:.1}M{u:.1},{up:.1}V{down:.1}");
        let _ = writeln!(svg, r##"<path d="{cross}" stroke="#2ca02c" stroke-width="2"/>"##);
        if let Some([pu, pv]) = camera.project(&solved.robot_from_camera, &nalgebra::Point3::from(s.position)) {
            let (eu, ev) = (u + 10.0 * (pu - u), v + 10.0 * (pv - v));
            let _ = writeln!(
                svg,
                r##"<circle cx="{pu:.1}" cy="{pv:.1}" r="5" fill="none" stroke="#d62728" stroke-width="2"/>"##
            );
            let _ = writeln!(
                svg,
                r##"<line x1="{u:.1}" y1="{v:.1}" x2="{eu:.1}" y2="{ev:.1}" stroke="#d62728" stroke-width="2"/>"##
            );
        }
        let residual = format!("{}: {:.2} px, {:.1} mm", s.id, r.pixels, r.metres * 1000.0);
        label(&mut svg, u, v - 14.0, "#2ca02c", &residual);
    }
    let summary = format!(
        "{name}: {} calibration tags, rms {:.2} px (residuals drawn ×10)",
        sightings.len(),
        solved.rms_pixels()
    );
    caption(&mut svg, image, &summary);
    svg
}
