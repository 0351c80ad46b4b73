//! The scenes a command runs over: files, directories of them, and seeded random scenes —
//! one way for `phim bench` and `phim trial` to take them.

use crate::scene_cmd::ShapesArg;
use crate::Failure;
use planner::experiment;
use std::path::{Path, PathBuf};
use world::scene::{self, GeneratorOptions};
use world::{Config, Scene};

/// The options that add generated scenes to a command's scene files.
#[derive(clap::Args)]
pub struct RandomArgs {
    /// Also generate this many random scenes.
    #[arg(long, value_name = "N")]
    pub random: Option<usize>,
    /// Obstacles per random scene.
    #[arg(long, default_value_t = 7, value_name = "K")]
    pub obstacles: usize,
    /// Random scenes: put each target within 3 cm of a side wall (either, from the seed).
    #[arg(long)]
    pub near_wall: bool,
}

impl RandomArgs {
    /// The scenes of `sources` and these random ones, drawn from `seed`.
    pub fn with<'a>(&self, sources: &'a [PathBuf], seed: u64, shapes: ShapesArg) -> SceneSet<'a> {
        SceneSet { sources, random: self.random, obstacles: self.obstacles, near_wall: self.near_wall, seed, shapes }
    }
}

/// Writes the generated scenes among `scenes` (the last `generated` of them, as
/// [`SceneSet::collect`] orders them) to `dir/scenes/NAME.toml`, so that a run's scene can
/// be planned, viewed or run again by itself (`phim plan DIR/scenes/random7-009.toml`).
pub fn write_generated(scenes: &[Scene], generated: usize, dir: &Path) -> Result<(), Failure> {
    let generated = &scenes[scenes.len() - generated.min(scenes.len())..];
    if generated.is_empty() {
        return Ok(());
    }
    let folder = dir.join("scenes");
    std::fs::create_dir_all(&folder).map_err(|e| Failure(format!("{}: {e}", folder.display())))?;
    for s in generated {
        let path = folder.join(format!("{}.toml", s.name));
        let text = scene::to_toml(s).map_err(|e| Failure(format!("{}: {e}", path.display())))?;
        std::fs::write(&path, text).map_err(|e| Failure(format!("{}: {e}", path.display())))?;
    }
    eprintln!("wrote the {} generated scene(s) to {}", generated.len(), folder.display());
    Ok(())
}

/// Where scenes come from.
pub struct SceneSet<'a> {
    /// Scene files, or directories whose .txt and .toml files are all used.
    pub sources: &'a [PathBuf],
    /// Also generate this many random scenes, of `obstacles` obstacles, from `seed`.
    pub random: Option<usize>,
    pub obstacles: usize,
    /// Their targets by a side wall.
    pub near_wall: bool,
    pub seed: u64,
    /// Shapes of original-format scenes' obstacles.
    pub shapes: ShapesArg,
}

impl SceneSet<'_> {
    /// The scenes; the paper's (scenes/paper) when neither files nor random scenes are given.
    pub fn collect(&self, config: &Config) -> Result<Vec<Scene>, Failure> {
        let paper = [PathBuf::from("scenes/paper")];
        let sources: &[PathBuf] = if self.sources.is_empty() && self.random.is_none() { &paper } else { self.sources };
        let mut paths = Vec::new();
        for source in sources {
            paths.extend(files_of(source)?);
        }
        let mut scenes = Vec::new();
        for p in &paths {
            scenes.push(scene::load(p, config, self.shapes.load_options())?.scene);
        }
        if let Some(n) = self.random {
            for i in 0..n {
                let o = GeneratorOptions {
                    seed: experiment::mix(&[self.seed, 0x5ce9e, i as u64]),
                    obstacles: self.obstacles,
                    min_in_path: 2.min(self.obstacles),
                    near_wall: self.near_wall,
                    ..Default::default()
                };
                let mut s = scene::generate(&o, config)?;
                let wall = if self.near_wall { "-wall" } else { "" };
                s.name = format!("random{}{wall}-{i:03}", self.obstacles);
                scenes.push(s);
            }
        }
        if scenes.is_empty() {
            return Err(Failure("no scenes: give scene files or directories, or --random N".into()));
        }
        Ok(scenes)
    }
}

/// A file, or a directory's scene files in their natural order (S1..S5, M1..M10).
fn files_of(source: &Path) -> Result<Vec<PathBuf>, Failure> {
    if !source.is_dir() {
        return if source.exists() {
            Ok(vec![source.to_path_buf()])
        } else {
            Err(Failure(format!("{}: no such file or directory", source.display())))
        };
    }
    let mut found: Vec<PathBuf> = std::fs::read_dir(source)
        .map_err(|e| Failure(format!("{}: {e}", source.display())))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension().is_some_and(|x| x == "txt" || x == "toml")
                && !p.file_name().is_some_and(|n| n.to_string_lossy().starts_with("results"))
        })
        .collect();
    found.sort_by_key(|p| natural_key(&p.file_stem().unwrap_or_default().to_string_lossy()));
    Ok(found)
}

fn natural_key(name: &str) -> (String, u64, String) {
    let digits: String = name.chars().skip_while(|c| !c.is_ascii_digit()).take_while(|c| c.is_ascii_digit()).collect();
    let prefix: String = name.chars().take_while(|c| !c.is_ascii_digit()).collect();
    // S before M: the real scenes first, as in the paper.
    let rank = match prefix.as_str() {
        "S" => "0".to_string(),
        "M" => "1".to_string(),
        p => format!("2{p}"),
    };
    (rank, digits.parse().unwrap_or(0), name.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn near_wall_random_scenes_put_every_target_by_a_side_wall_and_say_so_in_their_names() {
        let config = Config::default();
        let set = |near_wall| SceneSet {
            sources: &[],
            random: Some(6),
            obstacles: 5,
            near_wall,
            seed: 3,
            shapes: ShapesArg::Cylinders,
        };
        let gap = |s: &Scene| {
            let (y, r) = (s.target.position[1], s.target.shape.grip_radius());
            (y - r - s.shelf.interior_y[0]).min(s.shelf.interior_y[1] - (y + r))
        };
        let by_walls = set(true).collect(&config).unwrap();
        assert!(by_walls.iter().all(|s| s.name.starts_with("random5-wall-") && gap(s) <= 0.03 + 1e-9));
        let anywhere = set(false).collect(&config).unwrap();
        assert!(anywhere.iter().all(|s| s.name.starts_with("random5-0")));
        assert!(anywhere.iter().all(|s| gap(s) > 0.05), "without --near-wall targets keep off the walls");
    }
}
