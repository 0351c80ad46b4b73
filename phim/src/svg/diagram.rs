//! The H0 persistence diagram, with the persistent radii marked, beside its barcode.

use super::escape;

const W: f64 = 360.0;
const PAD: f64 = 64.0;

/// `deaths` (finite, ascending), R_ν and R_ν,h; `title` above.
pub fn render(deaths: &[f64], radii_nu: &[f64], radii: &[f64], title: &str) -> String {
    let top = deaths.iter().copied().chain(radii.iter().copied()).fold(0.01, f64::max) * 1.15;
    let y = |d: f64| PAD + W - d / top * W;
    let x = |d: f64| PAD + d / top * W;
    let bar_x0 = PAD * 2.0 + W;
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0}\" height=\"{:.0}\" font-family=\"sans-serif\" font-size=\"13\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
        bar_x0 + W + PAD,
        W + 2.5 * PAD + 40.0
    );
    out += &format!("<text x=\"{PAD}\" y=\"24\" font-size=\"15\">{}</text>\n", escape(title));
    // Diagram: birth on x, death on y, the diagonal, the points at birth 0.
    out += &format!("<rect x=\"{PAD}\" y=\"{PAD}\" width=\"{W}\" height=\"{W}\" fill=\"none\" stroke=\"#999\"/>\n");
    out += &format!("<line x1=\"{PAD}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{PAD}\" stroke=\"#bbb\"/>\n", PAD + W, PAD + W);
    for k in 0..=4 {
        let d = top * k as f64 / 4.0;
        out += &format!("<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{d:.3}</text>\n", PAD - 6.0, y(d) + 4.0);
        out += &format!("<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{d:.3}</text>\n", x(d), PAD + W + 18.0);
    }
    out += &format!(
        "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">birth (m)</text>\n",
        PAD + W / 2.0,
        PAD + W + 36.0
    );
    out += &format!(
        "<text x=\"14\" y=\"{:.1}\" transform=\"rotate(-90 14 {:.1})\" text-anchor=\"middle\">death (m)</text>\n",
        PAD + W / 2.0,
        PAD + W / 2.0
    );
    for &r in radii_nu {
        let chosen = radii.contains(&r);
        let (colour, dash) = if chosen { ("#d62728", "") } else { ("#ff7f0e", " stroke-dasharray=\"5 4\"") };
        for (x0, x1) in [(PAD, PAD + W), (bar_x0, bar_x0 + W)] {
            out += &format!(
                "<line x1=\"{x0}\" y1=\"{:.1}\" x2=\"{x1}\" y2=\"{:.1}\" stroke=\"{colour}\"{dash}/>\n",
                y(r),
                y(r)
            );
        }
        out +=
            &format!("<text x=\"{:.1}\" y=\"{:.1}\" fill=\"{colour}\">r = {r:.4}</text>\n", PAD + W - 70.0, y(r) - 4.0);
    }
    for &d in deaths {
        out += &format!("<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"4\" fill=\"#1f77b4\"/>\n", x(0.0), y(d));
    }
    out += &format!("<text x=\"{:.1}\" y=\"{:.1}\" fill=\"#1f77b4\">∞</text>\n", x(0.0) + 6.0, PAD + 12.0);
    // Barcode: one vertical bar per component, from birth 0 up to its death.
    out += &format!("<rect x=\"{bar_x0}\" y=\"{PAD}\" width=\"{W}\" height=\"{W}\" fill=\"none\" stroke=\"#999\"/>\n");
    let n = deaths.len() + 1;
    for k in 0..n {
        let bx = bar_x0 + (k as f64 + 0.5) * W / n as f64;
        let end = deaths.get(k).map_or(PAD, |&d| y(d));
        out += &format!("<line x1=\"{bx:.1}\" y1=\"{:.1}\" x2=\"{bx:.1}\" y2=\"{end:.1}\" stroke=\"#1f77b4\" stroke-width=\"4\"/>\n", PAD + W);
    }
    out += &format!(
        "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">barcode: one bar per component, ending at its death</text>\n",
        bar_x0 + W / 2.0,
        PAD + W + 36.0
    );
    out += &format!(
        "<text x=\"{PAD}\" y=\"{:.1}\">red: R_ν,h (the radii acted on); orange dashed: persistent but under h; ν and h from the config</text>\n",
        PAD + W + 62.0
    );
    out += "</svg>\n";
    out
}
