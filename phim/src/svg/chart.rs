//! Grouped bar charts for the benchmark's figures.

use super::escape;

const COLOURS: [&str; 6] = ["#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"];

/// Bars of `values[group][series]` (None: no bar), groups along x, a legend of `series`.
/// `log` draws the value axis logarithmically (for times).
pub fn grouped_bars(
    title: &str,
    unit: &str,
    groups: &[String],
    series: &[String],
    values: &[Vec<Option<f64>>],
    log: bool,
) -> String {
    let (left, top, plot_h) = (70.0, 50.0, 300.0);
    let group_w = (series.len() as f64 * 12.0 + 14.0).max(34.0);
    let plot_w = groups.len() as f64 * group_w;
    let width = left + plot_w + 170.0;
    let height = top + plot_h + 90.0;
    let finite: Vec<f64> = values.iter().flatten().flatten().copied().filter(|v| v.is_finite()).collect();
    let max = finite.iter().copied().fold(0.0, f64::max).max(1e-9);
    let min_pos = finite.iter().copied().filter(|&v| v > 0.0).fold(f64::INFINITY, f64::min);
    let (lo, hi) = if log {
        ((min_pos.min(max)).log10().floor(), max.log10().ceil().max(min_pos.log10().floor() + 1.0))
    } else {
        (0.0, max * 1.1)
    };
    let scale = |v: f64| -> f64 {
        let t = if log { (v.max(10f64.powf(lo)).log10() - lo) / (hi - lo) } else { v / hi };
        top + plot_h - t.clamp(0.0, 1.0) * plot_h
    };
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width:.0}\" height=\"{height:.0}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    );
    out += &format!("<text x=\"{left}\" y=\"24\" font-size=\"15\">{}</text>\n", escape(title));
    // Value axis and grid.
    let ticks: Vec<f64> = if log {
        (lo as i32..=hi as i32).map(|e| 10f64.powi(e)).collect()
    } else {
        (0..=5).map(|k| hi * k as f64 / 5.0).collect()
    };
    out += &value_axis(&ticks, scale, unit, [left, top], [plot_w, plot_h]);
    for (g, name) in groups.iter().enumerate() {
        let x0 = left + g as f64 * group_w + 7.0;
        for (s, v) in values[g].iter().enumerate() {
            if let Some(v) = v.filter(|v| v.is_finite()) {
                let (y, base) = (scale(v), top + plot_h);
                out += &format!(
                    "<rect x=\"{:.1}\" y=\"{y:.1}\" width=\"11\" height=\"{:.1}\" fill=\"{}\"><title>{} {}: {}</title></rect>\n",
                    x0 + s as f64 * 12.0,
                    (base - y).max(0.5),
                    COLOURS[s % COLOURS.len()],
                    escape(name),
                    escape(&series[s]),
                    short(v)
                );
            }
        }
        let cx = x0 + series.len() as f64 * 6.0;
        out += &format!(
            "<text x=\"{cx:.1}\" y=\"{:.1}\" text-anchor=\"end\" transform=\"rotate(-45 {cx:.1} {:.1})\">{}</text>\n",
            top + plot_h + 14.0,
            top + plot_h + 14.0,
            escape(name)
        );
    }
    out += &format!(
        "<line x1=\"{left}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"black\"/>\n",
        top + plot_h,
        left + plot_w,
        top + plot_h
    );
    out += &legend(series, left + plot_w + 20.0, top);
    out += "</svg>\n";
    out
}

fn short(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 100.0 {
        format!("{v:.0}")
    } else if v.abs() >= 1.0 {
        format!("{v:.1}")
    } else if v.abs() >= 0.01 {
        format!("{v:.2}")
    } else {
        format!("{v:.0e}")
    }
}

/// The grid lines and labels at `ticks` (placed by `scale`), and the axis title `unit`.
fn value_axis(
    ticks: &[f64],
    scale: impl Fn(f64) -> f64,
    unit: &str,
    [left, top]: [f64; 2],
    [plot_w, plot_h]: [f64; 2],
) -> String {
    let mut out = String::new();
    for &t in ticks {
        let y = scale(t);
        out += &format!(
            "<line x1=\"{left}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"#e5e5e5\"/>\n",
            left + plot_w
        );
        out += &format!("<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>\n", left - 6.0, y + 4.0, short(t));
    }
    out += &format!(
        "<text x=\"16\" y=\"{:.1}\" transform=\"rotate(-90 16 {:.1})\" text-anchor=\"middle\">{}</text>\n",
        top + plot_h / 2.0,
        top + plot_h / 2.0,
        escape(unit)
    );
    out
}

/// One swatch and name per series, from (`x`, `top`) down.
fn legend(series: &[String], x: f64, top: f64) -> String {
    let mut out = String::new();
    for (s, name) in series.iter().enumerate() {
        let y = top + 10.0 + s as f64 * 20.0;
        out += &format!(
            "<rect x=\"{x:.1}\" y=\"{:.1}\" width=\"12\" height=\"12\" fill=\"{}\"/>\n",
            y - 10.0,
            COLOURS[s % COLOURS.len()]
        );
        out += &format!("<text x=\"{:.1}\" y=\"{y:.1}\">{}</text>\n", x + 18.0, escape(name));
    }
    out
}
