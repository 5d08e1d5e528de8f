//! Property tests of the level text format: no input makes the parser panic (every failure
//! is a typed error naming where it happened), and every generated level survives a print ->
//! parse round trip unchanged.

use mujoban_levels::{Difficulty, Level, generate, parse_levels};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// Arbitrary bytes (read as text, invalid UTF-8 replaced) never panic the parser.
    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = parse_levels(&text, "fuzz");
    }

    /// Text from the Sokoban alphabet (the case that reaches the validator) never panics, and
    /// an error message always names the source.
    #[test]
    fn sokoban_alphabet_never_panics(text in "[#@+$*. \n;x0-9]{0,300}") {
        if let Err(e) = parse_levels(&text, "alpha") {
            prop_assert!(e.to_string().contains("alpha"), "error without its source: {e}");
        }
    }

    /// Printing a generated level and parsing it back gives the same level.
    #[test]
    fn generated_levels_round_trip(d in 0usize..5, seed in 0u64..1_000_000) {
        let level = generate(Difficulty::ALL[d], seed).expect("the generator succeeds");
        let text = level.to_string();
        let back: Level = text.parse().expect("a printed level parses");
        prop_assert_eq!(&back, &level, "round trip of\n{}", text);
    }
}
