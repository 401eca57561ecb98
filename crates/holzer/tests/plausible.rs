//! Plausibility warnings: valid but implausible values (a bare number, always SI, meant in another unit)
//! are reported with the field, the value as read and the unit that fits; the bundled examples have none.

use holzer::Study;

fn engine(fields: &str) -> String {
    format!(
        r#"
[[inertia]]
name = "t1"
inertia = 0.1
[[inertia]]
name = "fly"
inertia = 1.0
[[shaft]]
between = ["t1", "fly"]
stiffness = 1e6
[engine]
strokes = 4
connecting_rod = "200 mm"
stroke = "120 mm"
cylinders = ["t1"]
firing_order = [1]
compression_ratio = 17.8
{fields}
"#
    )
}

fn warnings(text: &str) -> Vec<String> {
    let study = Study::from_toml(text, "w.toml").unwrap_or_else(|e| panic!("{e}"));
    study.model().warning_report().map(|r| r.diagnostics.iter().map(|d| r.render_line(d)).collect()).unwrap_or_default()
}

#[test]
fn imep_meant_in_bar() {
    let w =
        warnings(&engine("bore = \"105 mm\"\nimep = 11\nreciprocating_mass = \"1.9 kg\"\nrotating_mass = \"1.6 kg\""));
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains("field 'imep'") && w[0].contains("did you mean \"11 bar\""), "{}", w[0]);
    assert!(w[0].starts_with("w.toml:"), "located: {}", w[0]);
}

#[test]
fn bore_meant_in_mm() {
    let w =
        warnings(&engine("bore = 82\nimep = \"14 bar\"\nreciprocating_mass = \"1.9 kg\"\nrotating_mass = \"1.6 kg\""));
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains("field 'bore'") && w[0].contains("did you mean \"82 mm\""), "{}", w[0]);
}

#[test]
fn mass_meant_in_grams() {
    let w = warnings(&engine(
        "bore = \"105 mm\"\nimep = \"14 bar\"\nreciprocating_mass = 1900\nrotating_mass = \"1.6 kg\"",
    ));
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains("reciprocating_mass") && w[0].contains("did you mean \"1900 g\""), "{}", w[0]);
}

#[test]
fn an_inertia_orders_of_magnitude_off_the_others() {
    let text = r#"
[[inertia]]
name = "a"
inertia = 0.5
[[inertia]]
name = "b"
inertia = 0.8
[[inertia]]
name = "c"
inertia = 120000
[[shaft]]
between = ["a", "b"]
stiffness = 1e5
[[shaft]]
between = ["b", "c"]
stiffness = 2e5
"#;
    let w = warnings(text);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains("inertia 'c'") && w[0].contains("is its unit right?"), "{}", w[0]);
}

#[test]
fn the_examples_are_plausible() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let study = Study::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!(study.model().warnings.is_empty(), "{}: {:?}", path.display(), study.model().warnings);
            n += 1;
        }
    }
    assert!(n >= 8);
}
