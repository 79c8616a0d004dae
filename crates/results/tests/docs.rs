//! docs/formats.md's tables of the results file's columns are the declarations': the outcome
//! columns, in order, and which of them are stored compressed.

use csea_dynamics::OUTCOMES;

fn formats() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/formats.md")).unwrap()
}

/// The names in backticks in `text`.
fn names(text: &str) -> Vec<&str> {
    text.split('`').skip(1).step_by(2).collect()
}

#[test]
fn the_outcome_row_lists_every_outcome_in_order() {
    let doc = formats();
    let row = doc.lines().find(|l| l.starts_with("| `v_max`,")).expect("the outcome row");
    let cell = row.split('|').nth(1).unwrap();
    let declared: Vec<&str> = OUTCOMES.iter().map(|c| c.name).collect();
    assert_eq!(names(cell), declared);
}

#[test]
fn the_compressed_outcomes_are_the_declared_ones() {
    let doc = formats().replace('\n', " ");
    let from = doc.find("except the outcome columns but ").expect("the codec sentence");
    let rest = &doc[from + "except the outcome columns but ".len()..];
    let list = &rest[..rest.find(", stored uncompressed").expect("its end")];
    let compressed: Vec<&str> = OUTCOMES.iter().filter(|c| c.compressed).map(|c| c.name).collect();
    assert_eq!(names(list), compressed);
}
