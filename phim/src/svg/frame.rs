//! A camera frame with what was seen on it: each detected tag outlined (green: located,
//! orange: not in the tags file, red: not located, with why), its id and, for a located
//! tag, its robot-frame position and yaw. The frame is embedded (PNG, base64), so the
//! picture stands alone.

use super::escape;
use std::fmt::Write as _;
use vision::locator::FrameTags;
use vision::GrayImage;

/// Standard base64 (RFC 4648, with padding).
fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The picture of `image` (named `name`) and its tags.
pub fn tags_picture(name: &str, image: &GrayImage, seen: &FrameTags) -> String {
    let (w, h) = (image.width(), image.height());
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{}" viewBox="0 0 {w} {}" font-family="sans-serif">"#,
        h + 28,
        h + 28
    );
    let _ = writeln!(
        svg,
        r#"<image x="0" y="0" width="{w}" height="{h}" href="data:image/png;base64,{}"/>"#,
        base64(&image.to_png())
    );
    for d in &seen.detections {
        let located = seen.tags.iter().find(|t| t.id == d.id);
        let rejected = seen.rejected.iter().find(|e| e.id() == d.id);
        // Above the tag what it is; below it, where.
        let (colour, label, below) = match (located, rejected) {
            (Some(t), _) => (
                "#2ca02c",
                format!("{} {}", t.id, t.role.name()),
                format!("{:.3}, {:.3} m, {:.0}°", t.position[0], t.position[1], t.yaw.to_degrees().round() + 0.0),
            ),
            (None, Some(_)) => ("#d62728", format!("{} not located", d.id), String::new()),
            (None, None) => ("#ff7f0e", format!("{} unknown", d.id), String::new()),
        };
        let points: Vec<String> = d.corners.iter().map(|c| format!("{:.1},{:.1}", c[0], c[1])).collect();
        let _ =
            writeln!(svg, r#"<polygon points="{}" fill="none" stroke="{colour}" stroke-width="2"/>"#, points.join(" "));
        // The printed x axis: from the centre to the right edge's midpoint.
        let right = [(d.corners[1][0] + d.corners[2][0]) / 2.0, (d.corners[1][1] + d.corners[2][1]) / 2.0];
        let _ = writeln!(
            svg,
            r#"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{colour}" stroke-width="2"/>"#,
            d.center[0], d.center[1], right[0], right[1]
        );
        let top = d.corners.iter().map(|c| c[1]).fold(f64::INFINITY, f64::min);
        let bottom = d.corners.iter().map(|c| c[1]).fold(f64::NEG_INFINITY, f64::max);
        for (y, text) in [(top - 5.0, &label), (bottom + 14.0, &below)] {
            let _ = writeln!(
                svg,
                r#"<text x="{:.1}" y="{y:.1}" font-size="11" fill="{colour}" text-anchor="middle" stroke="black" stroke-width="3" paint-order="stroke">{}</text>"#,
                d.center[0],
                escape(text)
            );
        }
    }
    let summary = format!(
        "{name}: {} located, {} unknown, {} not located{}",
        seen.tags.len(),
        seen.unknown.len(),
        seen.rejected.len(),
        seen.rejected.first().map_or(String::new(), |e| format!(" ({e})"))
    );
    let _ = writeln!(svg, r#"<text x="6" y="{}" font-size="14" fill="black">{}</text>"#, h + 19, escape(&summary));
    svg.push_str("</svg>\n");
    svg
}

#[cfg(test)]
mod tests {
    #[test]
    fn base64_is_rfc_4648() {
        for (plain, coded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(super::base64(plain.as_bytes()), coded);
        }
    }
}
