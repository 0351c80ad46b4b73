//! Position, velocity and acceleration over time, one panel each, for `phim otg --svg`.

const COLOURS: [&str; 8] = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"];

/// The plot's geometry (px) and time span.
struct Frame {
    left: f64,
    width: f64,
    panel_h: f64,
    gap: f64,
    t_max: f64,
}

/// `series[dof] = [positions, velocities, accelerations]` at `times`; the velocity and
/// acceleration limits dashed.
/// `waypoints` are the times waypoints are passed, drawn as numbered dotted lines.
pub fn kinematics(
    times: &[f64],
    series: &[[Vec<f64>; 3]],
    limits: &[otg::Limits],
    duration: f64,
    waypoints: &[f64],
) -> String {
    let f = Frame { left: 70.0, width: 640.0, panel_h: 170.0, gap: 40.0, t_max: duration.max(1e-9) };
    let (left, width) = (f.left, f.width);
    let total_h = 40.0 + 3.0 * (f.panel_h + f.gap) + 30.0;
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0}\" height=\"{total_h:.0}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
        left + width + 120.0
    );
    out += &format!("<text x=\"{left}\" y=\"24\" font-size=\"15\">Jerk-limited trajectory, {duration:.4} s</text>\n");
    for (panel, name) in ["position", "velocity", "acceleration"].iter().enumerate() {
        out += &draw_panel(&f, panel, name, times, series, limits);
    }
    let bottom = 40.0 + 3.0 * (f.panel_h + f.gap) - f.gap + 16.0;
    for (i, &t) in waypoints.iter().enumerate() {
        let x = left + t / f.t_max * width;
        out += &format!(
            "<line x1=\"{x:.1}\" y1=\"40\" x2=\"{x:.1}\" y2=\"{:.1}\" stroke=\"#555\" stroke-dasharray=\"1 3\"/>\n\
             <text x=\"{x:.1}\" y=\"37\" text-anchor=\"middle\" font-size=\"10\" fill=\"#555\">{}</text>\n",
            bottom - 16.0,
            i + 1
        );
    }
    for i in 0..=4 {
        let t = f.t_max * i as f64 / 4.0;
        out += &format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{t:.3}</text>\n",
            left + t / f.t_max * width,
            bottom
        );
    }
    let bottom = bottom + 16.0;
    out += &format!("<text x=\"{}\" y=\"{bottom}\" text-anchor=\"middle\">time (s)</text>\n", left + width / 2.0);
    for (k, _) in series.iter().enumerate() {
        out += &format!(
            "<text x=\"{}\" y=\"{}\" fill=\"{}\">dof {k}</text>\n",
            left + width + 12.0,
            60.0 + k as f64 * 16.0,
            COLOURS[k % COLOURS.len()]
        );
    }
    out + "</svg>\n"
}

/// Panel `panel` (0 position, 1 velocity, 2 acceleration): its box, axis labels, the
/// limits dashed and one line per degree of freedom.
fn draw_panel(
    f: &Frame,
    panel: usize,
    name: &str,
    times: &[f64],
    series: &[[Vec<f64>; 3]],
    limits: &[otg::Limits],
) -> String {
    let (left, width, panel_h) = (f.left, f.width, f.panel_h);
    let top = 40.0 + panel as f64 * (panel_h + f.gap);
    let limit = |l: &otg::Limits| match panel {
        1 => Some((l.v_min, l.v_max)),
        2 => Some((l.a_min, l.a_max)),
        _ => None,
    };
    let values = series.iter().flat_map(|s| s[panel].iter().copied());
    let bounds = limits.iter().filter_map(limit).flat_map(|(a, b)| [a, b]);
    let (mut lo, mut hi) =
        values.chain(bounds).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if hi - lo < 1e-12 {
        hi = lo + 1.0;
    }
    let pad = 0.05 * (hi - lo);
    (lo, hi) = (lo - pad, hi + pad);
    let x = |t: f64| left + t / f.t_max * width;
    let y = |v: f64| top + panel_h - (v - lo) / (hi - lo) * panel_h;
    let mut out = format!(
        "<rect x=\"{left}\" y=\"{top}\" width=\"{width}\" height=\"{panel_h}\" fill=\"none\" stroke=\"#999\"/>\n"
    );
    out += &format!("<text x=\"{}\" y=\"{}\">{name}</text>\n", left + 4.0, top + 14.0);
    for v in [lo + pad, 0.5 * (lo + hi), hi - pad] {
        out += &format!("<text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{v:.3}</text>\n", left - 6.0, y(v) + 4.0);
    }
    if lo < 0.0 && hi > 0.0 {
        out += &format!(
            "<line x1=\"{left}\" x2=\"{}\" y1=\"{:.1}\" y2=\"{:.1}\" stroke=\"#ddd\"/>\n",
            left + width,
            y(0.0),
            y(0.0)
        );
    }
    for (k, s) in series.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        if let Some((a, b)) = limit(&limits[k]) {
            for v in [a, b] {
                out += &format!(
                    "<line x1=\"{left}\" x2=\"{}\" y1=\"{:.1}\" y2=\"{:.1}\" stroke=\"{colour}\" stroke-dasharray=\"4 4\" opacity=\"0.5\"/>\n",
                    left + width,
                    y(v),
                    y(v)
                );
            }
        }
        // At most ~2,000 points a line: enough for the eye, small files.
        let step = (times.len() / 2000).max(1);
        let points: Vec<String> =
            times.iter().zip(&s[panel]).step_by(step).map(|(&t, &v)| format!("{:.1},{:.1}", x(t), y(v))).collect();
        out += &format!(
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"1.5\"/>\n",
            points.join(" ")
        );
    }
    out
}
