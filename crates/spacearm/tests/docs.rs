//! The documentation says what the code does: the column table of docs/scenario.md is the one
//! the output is written from.

#[test]
fn the_column_table_of_the_scenario_page_is_the_output_table() {
    let page = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/scenario.md"
    ))
    .expect("docs/scenario.md");
    let table = spacearm::columns::markdown_table();
    assert!(
        page.contains(&table),
        "docs/scenario.md's column table differs from spacearm::columns::COLUMNS; it should read:\n{table}"
    );
}

#[test]
fn every_output_column_has_a_unit_and_a_meaning() {
    for c in spacearm::columns::COLUMNS {
        assert!(!c.unit.is_empty() && !c.meaning.is_empty(), "{}", c.name);
    }
    // every column is the table's, expanded per joint
    let names = spacearm::columns::Selection::all(3).names();
    assert_eq!(
        names.len(),
        spacearm::columns::COLUMNS
            .iter()
            .map(|c| if c.per_joint() { 3 } else { 1 })
            .sum::<usize>()
    );
    assert!(
        names
            .iter()
            .all(|n| spacearm::columns::unit_of(n).is_some()),
        "{names:?}"
    );
    assert_eq!(spacearm::columns::unit_of("tau_base3"), Some("N·m"));
    assert_eq!(spacearm::columns::unit_of("theta0"), None);
}
