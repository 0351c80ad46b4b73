//! `phim h0`: the H0 persistence of a point file, timed (for benchmarks against ripser).

use crate::Failure;
use clap::Args;
use planner::persistence::Persistence;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
#[command(after_help = "The file holds one point per line, `x y` or `x,y`; `#` starts a comment.\n\
    bench/h0_vs_ripser.py runs this beside ripser on the same points.")]
pub struct H0Args {
    /// The points file.
    pub file: PathBuf,
    /// Print JSON: points, seconds (the computation alone), and the deaths.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &H0Args) -> Result<(), Failure> {
    let name = args.file.display().to_string();
    let text = std::fs::read_to_string(&args.file).map_err(|e| Failure(format!("{name}: {e}")))?;
    let mut points = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let numbers: Vec<f64> = line
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|w| !w.is_empty())
            .map(|w| w.parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| Failure(format!("{name}:{}: {e}", n + 1)))?;
        match numbers[..] {
            [x, y] if x.is_finite() && y.is_finite() => points.push([x, y]),
            _ => return Err(Failure(format!("{name}:{}: expected two finite numbers `x y`", n + 1))),
        }
    }
    let started = Instant::now();
    let p = Persistence::of(&points);
    let seconds = started.elapsed().as_secs_f64();
    let deaths = p.deaths();
    if args.json {
        println!("{}", serde_json::json!({ "points": points.len(), "seconds": seconds, "deaths": deaths }));
    } else {
        println!(
            "{} points: {} finite deaths, largest {:.6}, in {:.3} ms",
            points.len(),
            deaths.len(),
            deaths.last().copied().unwrap_or(0.0),
            seconds * 1e3
        );
    }
    Ok(())
}
