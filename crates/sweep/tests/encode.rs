//! The results table's own encoder (`csea_results::encode`) against polars' writer: the same columns,
//! types and values read back, with the encodings and statistics it promises, checked by an
//! independent reader (arrow-rs `parquet`).

use std::fs::File;

use csea_grid::Spec;
use csea_results::table::{self, TableWriter};
use csea_sweep::execute::compute_all;
use csea_sweep::{NoProgress, RunOptions};
use parquet::basic::{Compression, Encoding};
use parquet::file::reader::{FileReader, SerializedFileReader};
use polars::prelude::*;

/// 2 × 12 × 30 = 720 designs, with strokes that lift off and strokes that do not (km up to 20
/// N·s/m times out within 0.2 s), so the outcome columns hold nulls.
const SPEC: &str = r#"
name = "enc"
[base]
horizon = 0.2
dt = 5e-4
[axes]
transmission = { values = ["cvt", "sea"] }
m2 = { spacing = "geometric", from = 0.001, to = 0.1, points = 12 }
km = { spacing = "linear", from = 0.0, to = 20.0, points = 30 }
"#;

fn frame() -> (Spec, DataFrame) {
    let spec = Spec::parse("enc.toml", SPEC).unwrap();
    let outcomes = compute_all(&spec, Some(2)).unwrap();
    let df = csea_results::schema::frame(spec.grid(), 0, &outcomes).unwrap();
    (spec, df)
}

#[test]
fn tables_read_back_as_polars_own_writer_writes_them() {
    let (_, df) = frame();
    let nulls = df.column("v_max").unwrap().null_count();
    assert!(nulls > 0 && nulls < df.height(), "the grid needs both outcomes ({nulls} nulls)");
    let dir = tempfile::tempdir().unwrap();
    let ours = dir.path().join("ours.parquet");
    let theirs = dir.path().join("theirs.parquet");
    let kv = vec![("k".into(), "v".into())];
    let mut w = TableWriter::new(File::create(&ours).unwrap(), &ours, df.schema(), kv).unwrap();
    // Two row groups, as a sweep writes one per chunk.
    w.write(&df.slice(0, 500)).unwrap();
    w.write(&df.slice(500, df.height() - 500)).unwrap();
    w.finish().unwrap();
    ParquetWriter::new(File::create(&theirs).unwrap()).finish(&mut df.clone()).unwrap();

    let a = table::read(&ours).unwrap();
    let b = table::read(&theirs).unwrap();
    assert_eq!(a.schema(), b.schema());
    assert!(a.equals_missing(&b), "the same rows");
    assert!(a.equals_missing(&df), "the rows written");
    let (meta, rows) = table::read_metadata(&ours).unwrap();
    assert_eq!((meta.get("k").map(String::as_str), rows), (Some("v"), df.height() as u64));
}

#[test]
fn parameters_get_dictionaries_outcomes_plain_values_and_every_column_statistics() {
    let (_, df) = frame();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.parquet");
    let mut w = TableWriter::new(File::create(&path).unwrap(), &path, df.schema(), vec![]).unwrap();
    w.write(&df).unwrap();
    w.finish().unwrap();

    let reader = SerializedFileReader::new(File::open(&path).unwrap()).unwrap();
    let group = reader.metadata().row_group(0);
    let mut seen = 0;
    for c in group.columns() {
        let name = c.column_path().string();
        let dictionary = c.encodings().any(|e| e == Encoding::RLE_DICTIONARY);
        match name.as_str() {
            // An axis, a constant parameter, and the strings: dictionaries.
            "km" | "m2" | "body_mass" | "transmission" | "integrator" | "status" => {
                assert!(dictionary, "{name} should be dictionary-encoded");
                seen += 1;
            }
            // One value per design: plain.
            "v_max" | "t_liftoff" | "height" | "peak_output_force" => {
                assert!(!dictionary, "{name} should be plain");
                assert!(c.encodings().any(|e| e == Encoding::PLAIN), "{name} should be plain");
                seen += 1;
            }
            // The ids, one more on every row: their deltas, bit-packed (a few bytes per 256 rows).
            "design" => {
                assert!(!dictionary && c.encodings().any(|e| e == Encoding::DELTA_BINARY_PACKED));
                assert!(c.compressed_size() < 200, "{} bytes for 720 ids", c.compressed_size());
                seen += 1;
            }
            _ => {}
        }
        // Measured outcomes, whose mantissas Snappy cannot shrink, are stored uncompressed: every
        // outcome but t_liftoff (a multiple of dt).
        let incompressible = csea_dynamics::OUTCOMES
            .iter()
            .any(|o| o.name == name.as_str() && o.name != "t_liftoff");
        let codec = if incompressible { Compression::UNCOMPRESSED } else { Compression::SNAPPY };
        assert_eq!(c.compression(), codec, "{name}");
        let stats = c.statistics().unwrap_or_else(|| panic!("{name} has no statistics"));
        let all_null = stats.null_count_opt() == Some(group.num_rows() as u64);
        if name == "knots" || name.starts_with("gr_") {
            assert!(all_null, "{name}: a linear profile's knot parameters are null");
        } else {
            assert!(stats.min_bytes_opt().is_some() && stats.max_bytes_opt().is_some(), "{name}");
        }
        assert!(stats.null_count_opt().is_some(), "{name}");
    }
    assert_eq!(seen, 11, "every column the test names is in the table");
}

#[test]
fn a_sweep_file_holds_the_rows_computed_in_memory() {
    let (spec, df) = frame();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("enc.parquet");
    let engine = csea_results::Engine { version: "test".into(), git_commit: None };
    csea_sweep::run(&spec, &out, &RunOptions::default(), &engine, &NoProgress).unwrap();
    assert!(table::read(&out).unwrap().equals_missing(&df));
}

/// A sweep's workers encode a chunk's rows straight from the outcomes (a constant parameter's
/// column from the bytes kept for it); that row group is the one the frame of the same rows
/// encodes to, byte for byte, with a warm encoder and a fresh one.
#[test]
fn a_chunk_encoded_from_its_outcomes_is_its_frame_encoded() {
    chunks_encode_as_their_frames(SPEC, &[(0, 360), (360, 720), (100, 101), (0, 720)]);
    // An axis with more distinct values in a chunk than a dictionary is worth (written plain).
    let many = "name = \"many\"\n[base]\nhorizon = 0.05\ndt = 1e-3\n[axes]\n\
                transmission = { values = [\"cvt\", \"sea\"] }\n\
                km = { spacing = \"linear\", from = 0.5, to = 5.0, points = 600 }\n";
    chunks_encode_as_their_frames(many, &[(0, 600), (300, 900), (0, 1200)]);
}

fn chunks_encode_as_their_frames(text: &str, ranges: &[(usize, usize)]) {
    let spec = Spec::parse("enc.toml", text).unwrap();
    let outcomes = compute_all(&spec, Some(2)).unwrap();
    let schema = csea_results::schema::schema(spec.grid());
    let writer =
        || TableWriter::new(Vec::new(), std::path::Path::new("x"), &schema, vec![]).unwrap();
    let (warm, fresh) = (writer(), writer());
    for &(start, end) in ranges {
        let rows = &outcomes[start..end];
        let df = csea_results::schema::frame(spec.grid(), start as u64, rows).unwrap();
        let bytes = |w: &TableWriter<Vec<u8>>, direct: bool| {
            let e = w.encoder();
            let group = if direct {
                e.encode_chunk(spec.grid(), start as u64, rows).unwrap()
            } else {
                e.encode(&df).unwrap()
            };
            e.layout().column_chunks(&group).unwrap()
        };
        // Serialised as a sweep's workers serialise it (a constant column's chunk as kept), the
        // chunk's bytes back to back, their lengths and their column metadata.
        let serialized = |w: &TableWriter<Vec<u8>>| {
            let s = w.encoder().serialize_chunk(spec.grid(), start as u64, rows).unwrap();
            let lengths: Vec<u64> = s.chunks.iter().map(|c| c.len()).collect();
            let bytes: Vec<u8> = s.chunks.iter().flat_map(|c| c.to_vec()).collect();
            let metas: Vec<String> = s.chunks.iter().map(|c| format!("{:?}", c.meta)).collect();
            (s.rows, lengths, bytes, metas)
        };
        let expected = bytes(&writer(), false);
        assert_eq!(bytes(&warm, true), expected, "rows {start}..{end}, warm encoder");
        assert_eq!(bytes(&warm, false), expected, "rows {start}..{end}, warm, from the frame");
        assert_eq!(bytes(&fresh, true), expected, "rows {start}..{end}, fresh encoder");
        let metas: Vec<String> = {
            let e = writer();
            let group = e.encoder().encode(&df).unwrap();
            let s = e.encoder().layout().serialize(&group).unwrap();
            s.chunks.iter().map(|c| format!("{:?}", c.meta)).collect()
        };
        for (w, which) in [(&warm, "warm"), (&fresh, "fresh"), (&writer(), "new")] {
            let want =
                (expected.rows, expected.lengths.clone(), expected.bytes.clone(), metas.clone());
            assert_eq!(serialized(w), want, "rows {start}..{end}, {which}");
        }
    }
}
