//! Random bytes and random mutations of valid ESRI ASCII grids and SRTM tiles: each is read
//! or refused with an error naming the file, never a panic; what is read is consistent.

use agripath_dem::{parse_ascii_grid, read_srtm};
use proptest::prelude::*;

const ASC: &str = "ncols 4\nnrows 3\nxllcorner 1000\nyllcorner 2000\ncellsize 10\nNODATA_value -9999\n1 2 3 4\n5 6 -9999 8\n9 10 11 12\n";

/// Applies insert / delete / replace edits at byte positions (moved to char boundaries).
fn mutate(text: &str, edits: &[(usize, u8, String)]) -> String {
    let mut text = text.to_string();
    for (pos, kind, s) in edits {
        let boundary = |t: &str, mut at: usize| {
            at = at.min(t.len());
            while !t.is_char_boundary(at) {
                at -= 1;
            }
            at
        };
        let at = boundary(&text, pos % text.len().max(1));
        match kind {
            0 => text.insert_str(at, s),
            1 => {
                let end = boundary(&text, at + s.len() + 1);
                text.replace_range(at..end, "");
            }
            _ => {
                let end = boundary(&text, at + s.len());
                text.replace_range(at..end, s);
            }
        }
    }
    text
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn random_text_is_refused_or_read(text in "\\PC{0,300}") {
        match parse_ascii_grid(&text, "r.asc") {
            Ok(g) => prop_assert_eq!(g.heights.len(), g.cols * g.rows),
            Err(e) => prop_assert!(e.to_string().starts_with("r.asc"), "{}", e),
        }
    }

    #[test]
    fn mutated_ascii_grids_never_panic(
        edits in proptest::collection::vec((0usize..200, 0u8..3, "[-0-9a-zA-Z_. \\n]{0,8}"), 1..5)
    ) {
        let text = mutate(ASC, &edits);
        match parse_ascii_grid(&text, "m.asc") {
            Ok(g) => {
                prop_assert_eq!(g.heights.len(), g.cols * g.rows);
                prop_assert!(g.cell > 0.0 && g.cell.is_finite());
            }
            Err(e) => prop_assert!(e.to_string().starts_with("m.asc"), "{}", e),
        }
    }

    #[test]
    fn lying_ascii_headers_are_refused_before_allocating(
        cols in 0u64..u64::MAX, rows in 0u64..u64::MAX
    ) {
        let text = format!("ncols {cols}\nnrows {rows}\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n3 4\n");
        // Whatever the header claims, two rows of two values are all there is.
        let r = parse_ascii_grid(&text, "h.asc");
        if (cols, rows) != (2, 2) {
            prop_assert!(r.is_err());
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn srtm_names_sizes_and_bytes(
        name in "[NSEWnsewX0-9]{0,9}",
        size in prop_oneof![Just(1201usize * 1201 * 2), Just(1201 * 1201 * 2 - 1), 0usize..5000],
        seed in any::<u64>(),
    ) {
        let dir = tempfile::tempdir().expect("dir");
        let p = dir.path().join(format!("{name}.hgt"));
        let mut state = seed | 1;
        let bytes: Vec<u8> = (0..size)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                state as u8
            })
            .collect();
        std::fs::write(&p, &bytes).expect("write");
        match read_srtm(&p) {
            Ok(t) => {
                prop_assert_eq!(t.heights.len(), t.size * t.size);
                prop_assert!(t.heights.iter().all(|h| h.is_nan() || h.abs() <= 32767.0));
                // Any tile read can be asked for heights anywhere without panicking.
                for (lat, lon) in [(t.south + 0.5, t.west + 0.5), (t.south - 1.0, t.west), (f64::NAN, 0.0)] {
                    let _ = t.height(lat, lon);
                }
            }
            Err(e) => prop_assert!(e.to_string().contains(&name.to_ascii_uppercase()) || e.to_string().contains(&name), "{}", e),
        }
    }
}
