//! Tag logs with numbers made NaN, huge, negative or garbage, lines lost, doubled,
//! swapped or cut: reading one never panics; what it accepts are valid frames in order,
//! and an error names the file and the line.

use fuzz_input::{cases, no_panic};
use perception_bridge::{log, tags_of};
use std::path::PathBuf;
use world::scene::{self, LoadOptions};
use world::Config;

#[test]
fn a_damaged_tag_log_replays_valid_frames_or_fails_naming_the_line() {
    let config = Config::default();
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes/paper/M4.txt");
    let scene = scene::load(&path, &config, LoadOptions::default()).unwrap().scene;
    let mut text = format!("{}\n", log::HEADER);
    for seq in 1..=4 {
        text += &log::format_frame(&tags_of(&scene, seq, seq * 33_000_000));
    }
    text += "5 165000000 -\n";
    let lines = text.lines().count();
    let accepted = no_panic(
        31,
        cases(20_000),
        |m| m.mutate(&text),
        |text| match log::parse(text, "fuzz.log") {
            Ok(frames) => {
                assert!(frames.windows(2).all(|w| w[0].seq < w[1].seq), "frames in order");
                assert!(frames.iter().all(|f| f.validate().is_ok()), "every frame valid");
                true
            }
            Err(e) => {
                assert!(e.file == "fuzz.log" && e.line >= 1 && e.line <= lines + 3, "{e}");
                false
            }
        },
    );
    assert!(accepted > 500, "{accepted}");
}
