//! What the page checksums do not cover (`csea_parquet::footer`): a file this crate writes passes
//! its footer check; one bit flipped in a footer statistic fails the footer's digest, one in a
//! page header fails its chunk's header CRC, a file cut short is refused; and a footer statistic
//! that is not its rows' is named by the statistics check.

use std::path::Path;

use csea_parquet::{CheckError, Fault, Footer, FooterFault, check_file, check_footer};
use csea_results::checked::read_footer;
use csea_results::statistics::check_row_group;
use csea_results::table::TableWriter;
use polars::prelude::*;

/// Two row groups of a float column with a null, a text column and a count.
fn frames() -> Vec<DataFrame> {
    (0..2)
        .map(|g| {
            let x: Vec<Option<f64>> =
                (0..50).map(|i| (i != 7).then(|| g as f64 + i as f64 / 8.0)).collect();
            let status: Vec<&str> =
                (0..50).map(|i| if i % 3 == 0 { "no_lift_off" } else { "lift_off" }).collect();
            let steps: Vec<u64> = (0..50).map(|i| 100 + i).collect();
            DataFrame::new(
                50,
                vec![
                    Column::new("v_liftoff".into(), x),
                    Column::new("status".into(), status),
                    Column::new("steps".into(), steps),
                ],
            )
            .unwrap()
        })
        .collect()
}

fn write(path: &Path) -> Vec<u8> {
    let frames = frames();
    let mut bytes = Vec::new();
    let kv = vec![("k".to_string(), "v".to_string())];
    let mut w = TableWriter::new(&mut bytes, path, frames[0].schema(), kv).unwrap();
    for f in &frames {
        w.write(f).unwrap();
    }
    w.finish().unwrap();
    std::fs::write(path, &bytes).unwrap();
    bytes
}

fn footer_start(bytes: &[u8]) -> usize {
    let n = bytes.len();
    n - 8 - u32::from_le_bytes(bytes[n - 8..n - 4].try_into().unwrap()) as usize
}

#[test]
fn a_written_file_passes_and_its_statistics_are_its_rows() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.parquet");
    write(&path);
    let file = std::fs::File::open(&path).unwrap();
    assert_eq!(check_footer(&file).unwrap().footer, Footer::Checked);
    let meta = read_footer(&path).unwrap();
    let pages = check_file(&file, &meta, None).unwrap();
    assert!(pages.checked > 0 && pages.unchecked == 0 && pages.footers_unchecked == 0);
    for (g, df) in frames().iter().enumerate() {
        // v_liftoff, status and steps: three chunks with statistics, all equal.
        assert_eq!(check_row_group(&meta, g, df), Ok(3));
    }
    // The rows of another row group: its maximum is not this one's.
    let other = &frames()[1];
    let d = check_row_group(&meta, 0, other).unwrap_err();
    assert_eq!((d.row_group, d.column.as_str(), d.statistic), (0, "v_liftoff", "min"));
    assert_eq!((d.footer.as_str(), d.rows.as_str()), ("-0.0", "1.0"));
    // One value of the text column changed: its maximum is not the footer's.
    let mut df = frames()[0].clone();
    let status: Vec<&str> = (0..50).map(|i| if i == 1 { "zzz" } else { "lift_off" }).collect();
    df.replace("status", Column::new("status".into(), status)).unwrap();
    let d = check_row_group(&meta, 0, &df).unwrap_err();
    assert_eq!((d.column.as_str(), d.statistic, d.rows.as_str()), ("status", "max", "\"zzz\""));
}

#[test]
fn a_flipped_bit_in_a_footer_statistic_fails_the_footers_digest() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.parquet");
    let mut bytes = write(&path);
    // The maximum of v_liftoff in row group 1 (1 + 49/8), as the footer stores it.
    let max = (1.0f64 + 49.0 / 8.0).to_le_bytes();
    let start = footer_start(&bytes);
    let at = start + bytes[start..].windows(8).position(|w| w == max).unwrap();
    bytes[at + 6] ^= 0x01;
    std::fs::write(&path, &bytes).unwrap();
    let file = std::fs::File::open(&path).unwrap();
    assert!(matches!(check_footer(&file), Err(FooterFault::Digest { .. })));
    let meta = read_footer(&path).unwrap();
    assert!(matches!(check_file(&file, &meta, None), Err(CheckError::Footer(_))));
    let e = csea_results::table::read(&path).unwrap_err();
    assert!(e.is_corrupt() && e.to_string().contains("csea.footer_sha256"), "{e}");
}

#[test]
fn a_flipped_bit_in_a_page_header_fails_its_chunks_header_crc() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.parquet");
    let mut bytes = write(&path);
    let meta = read_footer(&path).unwrap();
    let chunk = &meta.row_groups[0].parquet_columns()[0];
    let first = chunk.dictionary_page_offset().unwrap_or(chunk.data_page_offset()) as usize;
    // The header's second byte: its uncompressed size, which the page's CRC does not cover.
    bytes[first + 2] ^= 0x04;
    std::fs::write(&path, &bytes).unwrap();
    let file = std::fs::File::open(&path).unwrap();
    match check_file(&file, &meta, None) {
        Err(CheckError::Corrupt(c)) => {
            assert_eq!((c.row_group, c.column.as_str()), (0, "v_liftoff"));
            assert!(matches!(c.fault, Fault::Headers { .. }), "{:?}", c.fault);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_file_cut_short_is_refused_as_corrupted() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.parquet");
    let bytes = write(&path);
    std::fs::write(&path, &bytes[..bytes.len() - 100]).unwrap();
    let file = std::fs::File::open(&path).unwrap();
    assert!(matches!(check_footer(&file), Err(FooterFault::Damaged(_))));
    let e = csea_results::table::read(&path).unwrap_err();
    assert!(e.is_corrupt() && e.is_input() && e.to_string().contains("PAR1"), "{e}");
}
