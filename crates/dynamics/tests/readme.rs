//! The README's parameter table is the one the declarations in `params.rs` make: a parameter
//! added, renamed or given another default or range there must be documented the same way.

#[test]
fn readme_parameter_table_is_the_declared_one() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md"))
        .expect("README.md at the repository root");
    let table = csea_dynamics::markdown_table();
    assert!(
        readme.contains(&table),
        "README.md's parameter table differs from the declarations; it should read:\n{table}"
    );
}

/// The README's outputs table is the one `OUTCOMES` and `COUNTS` make.
#[test]
fn readme_outputs_table_is_the_declared_one() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md"))
        .expect("README.md at the repository root");
    let table = csea_dynamics::outcomes_markdown_table();
    assert!(
        readme.contains(&table),
        "README.md's outputs table differs from the declarations; it should read:\n{table}"
    );
}
