//! Files put into place atomically (`csea_results::atomic`).

use std::io::Write;

use csea_results::atomic::{AtomicFile, write};

#[test]
fn a_dropped_file_leaves_nothing_and_a_committed_one_replaces_the_target() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sub").join("a.txt");
    {
        let mut f = AtomicFile::create(&path).unwrap();
        f.write_all(b"half").unwrap();
    }
    assert!(!path.exists());
    assert_eq!(std::fs::read_dir(dir.path().join("sub")).unwrap().count(), 0);
    write(&path, b"one").unwrap();
    write(&path, b"two").unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"two");
    assert_eq!(std::fs::read_dir(dir.path().join("sub")).unwrap().count(), 1);
}

/// A sweep's results stream: settled, the file holds every byte so far; dropped uncommitted,
/// its temporary file is kept holding exactly the bytes written (what a resume reads back);
/// committed, it becomes the target.
#[test]
fn a_kept_stream_holds_exactly_its_bytes_dropped_or_committed() {
    let dir = tempfile::tempdir().unwrap();
    let (path, tmp) = (dir.path().join("out.parquet"), dir.path().join("results.tmp"));
    let bytes: Vec<u8> = (0..10_000u32).map(|i| (i % 251) as u8).collect();
    for commit in [false, true] {
        let mut f = AtomicFile::create_kept(&path, tmp.clone()).unwrap();
        f.write_all(&bytes[..5000]).unwrap();
        f.settle().unwrap();
        assert_eq!(&std::fs::read(&tmp).unwrap()[..5000], &bytes[..5000]);
        f.write_all(&bytes[5000..]).unwrap();
        assert_eq!(f.written(), bytes.len() as u64);
        match commit {
            false => drop(f),
            true => f.commit().unwrap(),
        }
        let kept = if commit { &path } else { &tmp };
        assert_eq!(std::fs::read(kept).unwrap(), bytes, "commit {commit}");
        assert_eq!(tmp.exists(), !commit);
    }
}
