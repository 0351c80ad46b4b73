//! Scene files and config files with NaN, infinite, huge, negative or garbled numbers,
//! lines missing, doubled, swapped or cut, and stray characters: loading them never
//! panics, and a scene or config that loads is one the rest of phim can use (validated:
//! finite, positive sizes, objects on the table).

use fuzz_input::{cases, no_panic};
use std::path::PathBuf;
use world::scene::{self, OriginalShapes};
use world::Config;

fn read(relative: &str) -> String {
    std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..").join(relative)).unwrap()
}

/// A loaded scene is one a world can be built from without surprises.
fn usable(s: &scene::Scene, config: &Config) -> bool {
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    s.objects().all(|o| finite(&o.position) && o.yaw.is_finite() && o.shape.height() > 0.0 && o.mass > 0.0)
        && finite(&s.pusher.tip)
        && scene::validate(s, config, &s.name).is_ok()
}

/// Whether the scene was accepted; an accepted one must be usable, a refusal must name
/// the file.
fn accepted_usable(result: Result<scene::Scene, scene::SceneError>, file: &str, text: &str, config: &Config) -> bool {
    match result {
        Ok(s) => {
            assert!(usable(&s, config), "accepted an unusable scene:\n{text}");
            true
        }
        Err(e) => {
            assert!(e.to_string().contains(file), "the error names the file: {e}");
            false
        }
    }
}

#[test]
fn original_format_scenes_load_or_fail_with_an_error() {
    let config = Config::default();
    let texts: Vec<String> =
        ["S1", "S2", "S5", "M1", "M4", "M9"].iter().map(|n| read(&format!("scenes/paper/{n}.txt"))).collect();
    let accepted = no_panic(
        11,
        cases(30_000),
        |m| {
            let k = m.below(texts.len());
            (m.mutate(&texts[k]), m.below(2) == 0)
        },
        |(text, ycb)| {
            let shapes = if *ycb { OriginalShapes::Ycb } else { OriginalShapes::Cylinders };
            let loaded = scene::parse_original(text, "fuzz.txt", "fuzz", &config, shapes).map(|l| l.scene);
            accepted_usable(loaded, "fuzz.txt", text, &config)
        },
    );
    assert!(accepted > 1000, "{accepted} accepted: the mutations must leave many scenes valid");
}

#[test]
fn native_scenes_load_or_fail_with_an_error() {
    let config = Config::default();
    let text = read("scenes/example.toml");
    let accepted = no_panic(
        12,
        cases(20_000),
        |m| m.mutate(&text),
        |text| accepted_usable(scene::parse_toml(text, "fuzz.toml", "fuzz", &config), "fuzz.toml", text, &config),
    );
    assert!(accepted > 500, "{accepted}");
}

#[test]
fn config_files_load_or_fail_with_an_error_naming_the_file() {
    // Every key the config has, as `phim run` writes it for its processes.
    let text = Config::default().to_toml();
    let accepted = no_panic(
        13,
        cases(20_000),
        |m| m.mutate(&text),
        |text| match Config::from_toml(text, "fuzz.toml") {
            Ok(c) => {
                assert!(c.validate().is_ok(), "a loaded config is valid:\n{text}");
                true
            }
            Err(e) => {
                assert!(e.to_string().contains("fuzz.toml"), "{e}");
                false
            }
        },
    );
    assert!(accepted > 500, "{accepted}");
}
