//! The Boxoban loader on small files the test writes: order, sampling, errors.

use mujoban_levels::{Collection, Error};
use std::collections::HashSet;
use std::path::PathBuf;

const A: &str = "##########\n#@ $   . #\n##########\n##########\n##########\n##########\n##########\n##########\n##########\n##########";

fn level_text(k: usize) -> String {
    // The same room with the box moved k cells: distinct, valid 10x10 levels.
    let mut rows: Vec<String> = A.lines().map(String::from).collect();
    let mut r1: Vec<char> = "#@      .#".chars().collect();
    r1[2 + k] = '$';
    rows[1] = r1.into_iter().collect();
    rows.join("\n")
}

fn write_split(name: &str, files: &[&[usize]]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mujoban-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for (f, ks) in files.iter().enumerate() {
        let text: String = ks
            .iter()
            .enumerate()
            .map(|(i, &k)| format!("; {i}\n{}\n\n", level_text(k)))
            .collect();
        std::fs::write(dir.join(format!("{f:03}.txt")), text).unwrap();
    }
    std::fs::write(dir.join("README"), "not a level file").unwrap();
    dir
}

#[test]
fn loads_files_in_name_order_and_indexes_every_level() {
    let dir = write_split("order", &[&[0, 1, 2], &[3, 4]]);
    let c = Collection::load(&dir).unwrap();
    assert_eq!(c.len(), 5);
    for k in 0..5 {
        assert_eq!(c.get(k).unwrap().to_string(), level_text(k));
    }
    let (file, pos) = c.locate(3).unwrap();
    assert_eq!((file.file_name().unwrap().to_str().unwrap(), pos), ("001.txt", 0));
    assert!(Collection::from_env_or(Some(&dir)).is_ok());
}

#[test]
fn sampling_by_seed_is_deterministic_and_reaches_every_level() {
    let dir = write_split("sample", &[&[0, 1, 2], &[3, 4]]);
    let c = Collection::load(&dir).unwrap();
    assert_eq!(c.sample(17).0, c.sample(17).0);
    let seen: HashSet<usize> = (0..200).map(|s| c.sample(s).0).collect();
    assert_eq!(
        seen.len(),
        5,
        "every index, the last one included, is drawn: {seen:?}"
    );
}

#[test]
fn errors_name_the_file_line_and_column() {
    let dir = write_split("bad", &[&[0, 1]]);
    let path = dir.join("000.txt");
    let text = std::fs::read_to_string(&path).unwrap().replacen("#@", "#x", 1);
    std::fs::write(&path, text).unwrap();
    let err = Collection::load(&dir).unwrap_err();
    match &err {
        Error::UnknownChar {
            source_name,
            line,
            column,
            ch,
        } => {
            assert!(source_name.ends_with("000.txt"));
            assert_eq!((*line, *column, *ch), (3, 2, 'x'));
        }
        other => panic!("unexpected error {other}"),
    }
    let missing = std::env::temp_dir().join("mujoban-test-no-such-dir");
    assert!(matches!(Collection::load(&missing), Err(Error::Io { .. })));
    let empty = write_split("empty", &[]);
    assert!(matches!(Collection::load(&empty), Err(Error::Empty(_))));
}
