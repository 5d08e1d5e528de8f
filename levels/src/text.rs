//! The standard Sokoban text format, and files of many levels (Boxoban files among them).
//!
//! Symbols: `#` wall, `@` player, `+` player on target, `$` box, `*` box on target, `.` target,
//! space floor. A file holds levels separated by blank lines; lines starting with `;` are
//! comments, and the last comment before a level is its name (Boxoban's `; 17` headers).
//! Ragged rows are padded with floor on the right; floor outside the walls stays floor.

use crate::bits::{Bits, MAX_CELLS};
use crate::error::{Error, InvalidLevel, Result};
use crate::grid::Grid;
use crate::level::Level;
use std::fmt;

/// A level with the name given by the comment line before it, if any.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NamedLevel {
    /// The text of the last `;` comment before the level, trimmed (e.g. `"17"`).
    pub name: Option<String>,
    /// 1-based line of the level's first row in its file.
    pub line: usize,
    /// The level.
    pub level: Level,
}

/// Parses every level in `text`. `source_name` (usually a file name) is used in errors.
pub fn parse_levels(text: &str, source_name: &str) -> Result<Vec<NamedLevel>> {
    let mut out = Vec::new();
    let mut rows: Vec<&str> = Vec::new();
    let mut first_line = 0;
    let mut name: Option<String> = None;
    let mut pending_name: Option<String> = None;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.strip_suffix('\r').unwrap_or(raw);
        let lineno = i + 1;
        let trimmed = line.trim_start();
        if trimmed.starts_with(';') || line.trim().is_empty() {
            if !rows.is_empty() {
                out.push(finish(&rows, first_line, name.take(), source_name)?);
                rows.clear();
            }
            if let Some(comment) = trimmed.strip_prefix(';') {
                pending_name = Some(comment.trim().to_string());
            }
            continue;
        }
        if let Some((col, ch)) = line.chars().enumerate().find(|(_, c)| !is_symbol(*c)) {
            return Err(Error::UnknownChar {
                source_name: source_name.to_string(),
                line: lineno,
                column: col + 1,
                ch,
            });
        }
        if rows.is_empty() {
            first_line = lineno;
            name = pending_name.take();
        }
        rows.push(line);
    }
    if !rows.is_empty() {
        out.push(finish(&rows, first_line, name, source_name)?);
    }
    Ok(out)
}

/// Parses text that holds exactly one level.
pub fn parse_level(text: &str, source_name: &str) -> Result<Level> {
    let mut levels = parse_levels(text, source_name)?;
    match levels.len() {
        1 => Ok(levels.pop().expect("one level").level),
        n => Err(Error::Malformed {
            source_name: source_name.to_string(),
            line: 1,
            reason: format!("expected exactly one level, found {n}"),
        }),
    }
}

fn is_symbol(c: char) -> bool {
    matches!(c, '#' | '@' | '+' | '$' | '*' | '.' | ' ')
}

fn finish(rows: &[&str], first_line: usize, name: Option<String>, source: &str) -> Result<NamedLevel> {
    let invalid = |error| Error::InvalidAt {
        source_name: source.to_string(),
        line: first_line,
        error,
    };
    let height = rows.len();
    let width = rows.iter().map(|r| r.chars().count()).max().unwrap_or(0);
    if width * height > MAX_CELLS || width < 3 || height < 3 {
        return Err(invalid(InvalidLevel::BadSize {
            width,
            height,
            max: MAX_CELLS,
        }));
    }
    let (mut walls, mut targets, mut boxes) = (Bits::EMPTY, Bits::EMPTY, Bits::EMPTY);
    let mut players = Vec::new();
    for (r, row) in rows.iter().enumerate() {
        for (c, ch) in row.chars().enumerate() {
            let cell = r * width + c;
            match ch {
                '#' => walls.insert(cell),
                '@' => players.push(cell),
                '+' => {
                    players.push(cell);
                    targets.insert(cell);
                }
                '$' => boxes.insert(cell),
                '*' => {
                    boxes.insert(cell);
                    targets.insert(cell);
                }
                '.' => targets.insert(cell),
                _ => {}
            }
        }
    }
    let grid = Grid::new(width, height, walls, targets).map_err(invalid)?;
    let level = Level::from_parts(grid, &players, boxes).map_err(invalid)?;
    Ok(NamedLevel {
        name,
        line: first_line,
        level,
    })
}

/// The symbol of one cell of a level in a given state.
pub fn symbol(grid: &Grid, player: usize, boxes: &Bits, cell: usize) -> char {
    cell_symbol(
        grid.is_wall(cell),
        grid.is_target(cell),
        cell == player,
        boxes.contains(cell),
    )
}

/// The symbol of a cell with these contents. Any combination has one, so that a state that
/// is not a valid position (an estimate's box on a wall, say) still prints: a wall hides
/// the rest, then the player, then a box.
pub fn cell_symbol(wall: bool, target: bool, player: bool, boxed: bool) -> char {
    if wall {
        '#'
    } else if player {
        if target { '+' } else { '@' }
    } else if boxed {
        if target { '*' } else { '$' }
    } else if target {
        '.'
    } else {
        ' '
    }
}

impl fmt::Display for Level {
    /// The level in the standard text format: one line per row, no trailing newline.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let grid = self.grid();
        let state = self.state();
        for r in 0..grid.height() {
            if r > 0 {
                writeln!(f)?;
            }
            for c in 0..grid.width() {
                let ch = symbol(grid, state.player, &state.boxes, grid.index(r, c));
                write!(f, "{ch}")?;
            }
        }
        Ok(())
    }
}

impl std::str::FromStr for Level {
    type Err = Error;

    fn from_str(s: &str) -> Result<Level> {
        parse_level(s, "<string>")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL_SYMBOLS: &str = "#######\n#.@ $ #\n#*  + #\n# $   #\n#######";

    #[test]
    fn round_trip_every_symbol() {
        // '+' and '@' cannot both appear: check each player form in its own level.
        let a = "#####\n#@$.#\n#*  #\n#####";
        let b = "#####\n#+$ #\n#*  #\n#####";
        for text in [a, b] {
            let level: Level = text.parse().unwrap();
            assert_eq!(level.to_string(), text);
        }
        assert!(matches!(
            ALL_SYMBOLS.parse::<Level>(),
            Err(Error::InvalidAt {
                error: InvalidLevel::ManyPlayers(2),
                ..
            })
        ));
    }

    #[test]
    fn unknown_character_names_line_and_column() {
        let err = parse_levels("; 0\n#####\n#@$x#\n#####\n", "f.txt").unwrap_err();
        match err {
            Error::UnknownChar {
                line,
                column,
                ch,
                ref source_name,
            } => {
                assert_eq!((line, column, ch, source_name.as_str()), (3, 4, 'x', "f.txt"));
            }
            other => panic!("unexpected {other}"),
        }
        assert_eq!(
            parse_levels("#####\n#@$x#", "f.txt").unwrap_err().to_string(),
            "f.txt: unknown character 'x' at line 2, column 4"
        );
    }

    #[test]
    fn rejects_count_mismatch_no_player_and_open_levels() {
        let cases = [
            (
                "#####\n#@$$#\n#.  #\n#####",
                InvalidLevel::CountMismatch { boxes: 2, targets: 1 },
            ),
            ("#####\n# $.#\n#####", InvalidLevel::NoPlayer),
            ("#####\n#@  #\n#####", InvalidLevel::NoBoxes),
            (
                "#####\n#@$. \n#####",
                InvalidLevel::NotEnclosed { row: 1, col: 1 },
            ),
        ];
        for (text, want) in cases {
            match parse_levels(text, "t") {
                Err(Error::InvalidAt { error, line: 1, .. }) => assert_eq!(error, want, "{text}"),
                other => panic!("{text}: unexpected {other:?}"),
            }
        }
    }

    #[test]
    fn files_of_many_levels_with_names_and_ragged_rows() {
        let text = "; 0\n#####\n#@$.#\n#####\n\n; 1\n  ####\n###@.#\n#  $ #\n######\n";
        let levels = parse_levels(text, "t").unwrap();
        assert_eq!(levels.len(), 2);
        assert_eq!(levels[0].name.as_deref(), Some("0"));
        assert_eq!(levels[1].name.as_deref(), Some("1"));
        assert_eq!(levels[1].line, 7);
        assert_eq!(levels[1].level.width(), 6);
        assert_eq!(levels[1].level.to_string().lines().next(), Some("  ####"));
    }

    #[test]
    fn padding_centres_and_walls_the_level() {
        let level: Level = "#####\n#@$.#\n#####".parse().unwrap();
        let padded = level.padded(10, 10).unwrap();
        assert_eq!(padded.player(), (4, 3));
        assert_eq!(padded.boxes(), vec![(4, 4)]);
        assert_eq!(padded.targets(), vec![(4, 5)]);
        assert_eq!(padded.walls().len(), 100 - 3);
        assert!(level.padded(4, 10).is_err());
    }
}
