//! A corpus of hand-written hostile scenes, each with the field and the words of the message
//! it must be refused with (exit status 2 in `lbdem run`). Edits are applied to the text of the
//! Couette example (`scenes/couette.json`) so that only the hostile part differs.

use solver::scene::{Limits, Scene, SceneError, MAX_SCENE_BYTES};

const COUETTE: &str = include_str!("../../../scenes/couette.json");

/// The Couette text with `from` replaced by `to` (which must occur).
fn edit(from: &str, to: &str) -> String {
    assert!(COUETTE.contains(from), "{from}");
    COUETTE.replacen(from, to, 1)
}

fn refusal(text: &str) -> SceneError {
    match Scene::from_json(text) {
        Err(e) => e,
        Ok(s) => s.check(&Limits::default()).expect_err("a hostile scene must be refused"),
    }
}

#[test]
fn each_hostile_scene_is_refused_with_its_field_and_message() {
    let dx = r#""dx": 1.0e-4"#;
    let nodes = r#""nodes": [4, 32]"#;
    let corpus: Vec<(&str, String, &str, &[&str])> = vec![
        ("NaN literal", edit(dx, r#""dx": NaN"#), "", &["not valid JSON", "line 3"]),
        ("NaN as a string", edit(dx, r#""dx": "NaN""#), "lattice", &["invalid type: string"]),
        ("1e999", edit(dx, r#""dx": 1e999"#), "", &["not valid JSON", "out of range"]),
        ("1e308 spacing", edit(dx, r#""dx": 1e308"#), "lattice.dx", &["must be finite", "inf"]),
        ("1e308 duration", edit(r#""duration": 20.0"#, r#""duration": 1e308"#), "duration", &["fluid steps", "1e9"]),
        ("1e308 wall speed", edit("[0.002, 0.0]", "[1e308, 0.0]"), "boundaries.north", &["Mach number", "≤ 0.3"]),
        ("negative size", edit(nodes, r#""nodes": [-4, 32]"#), "lattice", &["invalid value: integer `-4`"]),
        ("negative spacing", edit(dx, r#""dx": -1.0e-4"#), "lattice.dx", &["> 0"]),
        ("negative density", edit(r#""density": 1000.0"#, r#""density": -1000.0"#), "fluid.density", &["> 0"]),
        ("10⁹ nodes along x", edit(nodes, r#""nodes": [1000000000, 32]"#), "lattice.nodes[0]", &["[1, 1000000]"]),
        ("10¹² nodes", edit(nodes, r#""nodes": [1000000, 1000000]"#), "lattice.nodes", &["GiB", "more than"]),
        ("zero nodes", edit(nodes, r#""nodes": [0, 32]"#), "lattice.nodes[0]", &["[1, 1000000]"]),
        ("empty nodes array", edit(nodes, r#""nodes": []"#), "lattice", &["invalid length 0"]),
        ("empty velocity array", edit("[0.002, 0.0]", "[]"), "boundaries", &["invalid length 0"]),
        ("empty probe", edit("[2.0e-4, 1.6e-3]", "[]"), "output", &["invalid length 0"]),
        (
            "duplicate top-level key",
            edit(r#""duration": 20.0,"#, r#""duration": 20.0, "duration": 2e5,"#),
            "duration",
            &["given twice", "line 4"],
        ),
        ("duplicate nested key", edit(dx, r#""dx": 1.0e-4, "dx": 1.0"#), "lattice.dx", &["given twice", "line 3"]),
        (
            "unknown key",
            edit(r#""duration": 20.0,"#, r#""duration": 20.0, "durration": 1,"#),
            "durration",
            &["unknown field"],
        ),
        // 10⁴ steps with a snapshot each: 10001 files.
        (
            "a snapshot every step",
            edit(r#""output": {"#, r#""output": { "vtk_every": 2.0e-3,"#),
            "output.vtk_every",
            &["10001 ParaView snapshots", "at most 10000"],
        ),
        ("empty file", String::new(), "", &["not valid JSON"]),
        ("an array", "[]".into(), "", &["must be a JSON object"]),
        ("null", "null".into(), "", &["must be a JSON object"]),
        ("an empty object", "{}".into(), "lattice", &["missing field `lattice`"]),
    ];
    for (what, text, field, words) in &corpus {
        let e = refusal(text);
        assert_eq!(&e.field, field, "{what}: {e}");
        for w in *words {
            assert!(e.message.contains(w), "{what}: `{w}` not in: {e}");
        }
    }
}

#[test]
fn a_100_mb_scene_is_refused_unread_with_its_size() {
    // A valid scene padded to 100 MB with whitespace after the closing brace.
    let mut text = String::from(COUETTE);
    text.push_str(&" ".repeat(100_000_000 - text.len()));
    let start = std::time::Instant::now();
    let e = Scene::from_json(&text).unwrap_err();
    assert_eq!(e.field, "");
    assert!(e.message.contains("100000000 bytes") && e.message.contains("more than the 64 MiB"), "{e}");
    // Refused by its length, before any parsing.
    assert!(start.elapsed().as_secs_f64() < 0.1, "{:?}", start.elapsed());
    assert!(MAX_SCENE_BYTES < text.len());
}
