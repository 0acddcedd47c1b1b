//! A tiny embedded bitmap font, so that exported images carry text without system fonts and are
//! byte-for-byte reproducible.
//!
//! Every glyph is 5 pixels wide on a 9-row cell: rows 0..7 hold capitals, digits and the x-height letters
//! (the baseline is under row 6), rows 7..9 hold descenders. Glyphs are written as rows of `.` and `#`
//! separated by spaces; trailing blank rows are omitted.

/// Glyph width in font pixels.
pub(crate) const GLYPH_WIDTH: u32 = 5;
/// Glyph cell height in font pixels, including the descender rows.
pub(crate) const GLYPH_HEIGHT: u32 = 9;
/// Height of capitals and digits in font pixels (top of the cell to the baseline).
pub(crate) const CAP_HEIGHT: u32 = 7;
/// Horizontal distance between the starts of consecutive glyphs (one blank column).
const ADVANCE: u32 = GLYPH_WIDTH + 1;

/// Printable ASCII plus the few non-ASCII signs that labels use.
const GLYPHS: &[(char, &str)] = &[
    (' ', ""),
    ('!', "..#.. ..#.. ..#.. ..#.. ..#.. ..... ..#.."),
    ('"', ".#.#. .#.#."),
    ('#', ".#.#. .#.#. ##### .#.#. ##### .#.#. .#.#."),
    ('$', "..#.. .#### #.#.. .###. ..#.# ####. ..#.."),
    ('%', "##... ##..# ...#. ..#.. .#... #..## ...##"),
    ('&', ".##.. #..#. #.#.. .#... #.#.# #..#. .##.#"),
    ('\'', "..#.. ..#.. .#..."),
    ('(', "...#. ..#.. .#... .#... .#... ..#.. ...#."),
    (')', ".#... ..#.. ...#. ...#. ...#. ..#.. .#..."),
    ('*', "..... ..#.. #.#.# .###. #.#.# ..#.."),
    ('+', "..... ..#.. ..#.. ##### ..#.. ..#.."),
    (',', "..... ..... ..... ..... ..... .##.. ..#.. .#..."),
    ('-', "..... ..... ..... #####"),
    ('.', "..... ..... ..... ..... ..... .##.. .##.."),
    ('/', "..... ....# ...#. ..#.. .#... #...."),
    ('0', ".###. #...# #..## #.#.# ##..# #...# .###."),
    ('1', "..#.. .##.. ..#.. ..#.. ..#.. ..#.. .###."),
    ('2', ".###. #...# ....# ...#. ..#.. .#... #####"),
    ('3', "##### ...#. ..#.. ...#. ....# #...# .###."),
    ('4', "...#. ..##. .#.#. #..#. ##### ...#. ...#."),
    ('5', "##### #.... ####. ....# ....# #...# .###."),
    ('6', "..##. .#... #.... ####. #...# #...# .###."),
    ('7', "##### ....# ...#. ..#.. .#... .#... .#..."),
    ('8', ".###. #...# #...# .###. #...# #...# .###."),
    ('9', ".###. #...# #...# .#### ....# ...#. .##.."),
    (':', "..... .##.. .##.. ..... .##.. .##.."),
    (';', "..... .##.. .##.. ..... .##.. ..#.. .#..."),
    ('<', "...#. ..#.. .#... #.... .#... ..#.. ...#."),
    ('=', "..... ..... ##### ..... #####"),
    ('>', ".#... ..#.. ...#. ....# ...#. ..#.. .#..."),
    ('?', ".###. #...# ....# ...#. ..#.. ..... ..#.."),
    ('@', ".###. #...# ....# .##.# #.#.# #.#.# .###."),
    ('A', ".###. #...# #...# ##### #...# #...# #...#"),
    ('B', "####. #...# #...# ####. #...# #...# ####."),
    ('C', ".###. #...# #.... #.... #.... #...# .###."),
    ('D', "###.. #..#. #...# #...# #...# #..#. ###.."),
    ('E', "##### #.... #.... ####. #.... #.... #####"),
    ('F', "##### #.... #.... ####. #.... #.... #...."),
    ('G', ".###. #...# #.... #.### #...# #...# .####"),
    ('H', "#...# #...# #...# ##### #...# #...# #...#"),
    ('I', ".###. ..#.. ..#.. ..#.. ..#.. ..#.. .###."),
    ('J', "..### ...#. ...#. ...#. ...#. #..#. .##.."),
    ('K', "#...# #..#. #.#.. ##... #.#.. #..#. #...#"),
    ('L', "#.... #.... #.... #.... #.... #.... #####"),
    ('M', "#...# ##.## #.#.# #.#.# #...# #...# #...#"),
    ('N', "#...# #...# ##..# #.#.# #..## #...# #...#"),
    ('O', ".###. #...# #...# #...# #...# #...# .###."),
    ('P', "####. #...# #...# ####. #.... #.... #...."),
    ('Q', ".###. #...# #...# #...# #.#.# #..#. .##.#"),
    ('R', "####. #...# #...# ####. #.#.. #..#. #...#"),
    ('S', ".#### #.... #.... .###. ....# ....# ####."),
    ('T', "##### ..#.. ..#.. ..#.. ..#.. ..#.. ..#.."),
    ('U', "#...# #...# #...# #...# #...# #...# .###."),
    ('V', "#...# #...# #...# #...# #...# .#.#. ..#.."),
    ('W', "#...# #...# #...# #.#.# #.#.# #.#.# .#.#."),
    ('X', "#...# #...# .#.#. ..#.. .#.#. #...# #...#"),
    ('Y', "#...# #...# .#.#. ..#.. ..#.. ..#.. ..#.."),
    ('Z', "##### ....# ...#. ..#.. .#... #.... #####"),
    ('[', ".###. .#... .#... .#... .#... .#... .###."),
    ('\\', "..... #.... .#... ..#.. ...#. ....#"),
    (']', ".###. ...#. ...#. ...#. ...#. ...#. .###."),
    ('^', "..#.. .#.#. #...#"),
    ('_', "..... ..... ..... ..... ..... ..... #####"),
    ('`', ".#... ..#.. ...#."),
    ('a', "..... ..... .###. ....# .#### #...# .####"),
    ('b', "#.... #.... #.##. ##..# #...# #...# ####."),
    ('c', "..... ..... .###. #.... #.... #...# .###."),
    ('d', "....# ....# .##.# #..## #...# #...# .####"),
    ('e', "..... ..... .###. #...# ##### #.... .###."),
    ('f', "..##. .#..# .#... ###.. .#... .#... .#..."),
    ('g', "..... ..... .#### #...# #...# #...# .#### ....# .###."),
    ('h', "#.... #.... #.##. ##..# #...# #...# #...#"),
    ('i', "..#.. ..... .##.. ..#.. ..#.. ..#.. .###."),
    ('j', "...#. ..... ..##. ...#. ...#. ...#. ...#. #..#. .##.."),
    ('k', "#.... #.... #..#. #.#.. ##... #.#.. #..#."),
    ('l', ".##.. ..#.. ..#.. ..#.. ..#.. ..#.. .###."),
    ('m', "..... ..... ##.#. #.#.# #.#.# #...# #...#"),
    ('n', "..... ..... #.##. ##..# #...# #...# #...#"),
    ('o', "..... ..... .###. #...# #...# #...# .###."),
    ('p', "..... ..... ####. #...# #...# #...# ####. #.... #...."),
    ('q', "..... ..... .#### #...# #...# #...# .#### ....# ....#"),
    ('r', "..... ..... #.##. ##..# #.... #.... #...."),
    ('s', "..... ..... .#### #.... .###. ....# ####."),
    ('t', ".#... .#... ###.. .#... .#... .#..# ..##."),
    ('u', "..... ..... #...# #...# #...# #..## .##.#"),
    ('v', "..... ..... #...# #...# #...# .#.#. ..#.."),
    ('w', "..... ..... #...# #...# #.#.# #.#.# .#.#."),
    ('x', "..... ..... #...# .#.#. ..#.. .#.#. #...#"),
    ('y', "..... ..... #...# #...# #...# #...# .#### ....# .###."),
    ('z', "..... ..... ##### ...#. ..#.. .#... #####"),
    ('{', "...#. ..#.. ..#.. .#... ..#.. ..#.. ...#."),
    ('|', "..#.. ..#.. ..#.. ..#.. ..#.. ..#.. ..#.."),
    ('}', ".#... ..#.. ..#.. ...#. ..#.. ..#.. .#..."),
    ('~', "..... ..... .#... #.#.# ...#."),
    ('²', ".##.. ...#. ..#.. .#... .###."),
    ('³', ".##.. ...#. ..##. ...#. .##.."),
    ('°', ".##.. #..#. .##.."),
    ('µ', "..... ..... #...# #...# #...# ##..# #.##. #.... #...."),
    ('φ', "..#.. .###. #.#.# #.#.# #.#.# .###. ..#.."),
    ('−', "..... ..... ..... #####"),
    ('×', "..... #...# .#.#. ..#.. .#.#. #...#"),
];

/// The glyph drawn for characters the table lacks.
const FALLBACK: char = '?';

/// The rows of `c`'s glyph (top first), or of [`FALLBACK`] when the table has no such character.
fn glyph(c: char) -> &'static str {
    let find = |c| GLYPHS.iter().find(|(g, _)| *g == c).map(|(_, rows)| *rows);
    find(c).or_else(|| find(FALLBACK)).unwrap_or("")
}

/// Width in image pixels of `text` drawn at `scale` image pixels per font pixel.
pub(crate) fn text_width(text: &str, scale: u32) -> u32 {
    let n = text.chars().count() as u32;
    (n * ADVANCE).saturating_sub(1) * scale
}

/// Height in image pixels of one line of text (glyph cell, descenders included) at `scale`.
pub(crate) fn line_height(scale: u32) -> u32 {
    GLYPH_HEIGHT * scale
}

/// Calls `plot(x, y)` for the top-left corner of every lit font pixel of `text`, with the text's top-left
/// corner at (0, 0) and `scale` image pixels per font pixel; the caller fills `scale × scale` squares.
pub(crate) fn for_each_lit_pixel(text: &str, scale: u32, mut plot: impl FnMut(u32, u32)) {
    for (i, c) in text.chars().enumerate() {
        let x0 = i as u32 * ADVANCE;
        for (row, bits) in glyph(c).split(' ').enumerate() {
            for (col, bit) in bits.bytes().enumerate() {
                if bit == b'#' {
                    plot((x0 + col as u32) * scale, row as u32 * scale);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_glyph_fits_its_cell() {
        for (c, rows) in GLYPHS {
            if rows.is_empty() {
                continue;
            }
            let rows: Vec<&str> = rows.split(' ').collect();
            assert!(
                rows.len() as u32 <= GLYPH_HEIGHT,
                "{c:?} has {} rows",
                rows.len()
            );
            for row in rows {
                assert_eq!(row.len() as u32, GLYPH_WIDTH, "{c:?}: row {row:?}");
                assert!(
                    row.bytes().all(|b| b == b'.' || b == b'#'),
                    "{c:?}: row {row:?}"
                );
            }
        }
    }

    #[test]
    fn covers_printable_ascii_once() {
        for c in ' '..='~' {
            let n = GLYPHS.iter().filter(|(g, _)| *g == c).count();
            assert_eq!(n, 1, "{c:?}");
        }
    }

    #[test]
    fn only_descenders_use_the_bottom_rows() {
        for (c, rows) in GLYPHS {
            let n = rows.split(' ').count() as u32;
            let descends = "gjpqyµ,".contains(*c);
            assert_eq!(n > CAP_HEIGHT, descends, "{c:?}");
        }
    }

    #[test]
    fn width_counts_gaps_between_glyphs_only() {
        assert_eq!(text_width("", 2), 0);
        assert_eq!(text_width("A", 1), 5);
        assert_eq!(text_width("AB", 2), 22);
        assert_eq!(text_width("m²", 1), 11);
    }

    #[test]
    fn unknown_characters_draw_the_fallback() {
        let collect = |s| {
            let mut v = Vec::new();
            for_each_lit_pixel(s, 1, |x, y| v.push((x, y)));
            v
        };
        assert_eq!(collect("☃"), collect("?"));
        assert!(collect(" ").is_empty());
        assert_eq!(collect("-"), (0..5).map(|x| (x, 3)).collect::<Vec<_>>());
    }
}
