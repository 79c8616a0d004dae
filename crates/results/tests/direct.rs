//! The results stream's file written past the page cache (`csea_results::direct`).

use csea_results::direct::{BLOCK, Direct};

/// Bytes that differ from one position to the next (so a misplaced block shows).
fn bytes(n: usize, seed: u64) -> Vec<u8> {
    let mut x = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x as u8
        })
        .collect()
}

/// Appends pieces smaller than a block, across blocks and across the buffer's 2 MiB, settling
/// after every other one, then through the page cache from half-way on if `switch`.
fn stream(switch: bool) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("stream");
    let mut d = Direct::create(&path).unwrap();
    let mut all = Vec::new();
    let capacity = 2 << 20;
    let sizes = [1, 100, BLOCK - 1, BLOCK, 3 * BLOCK + 7, capacity + 5, 2 * capacity - 1, 9];
    for (i, n) in sizes.into_iter().enumerate() {
        if switch && i == 4 {
            d.to_page_cache().unwrap();
            assert!(!d.is_direct());
        }
        let piece = bytes(n, i as u64);
        d.append(&piece).unwrap();
        all.extend_from_slice(&piece);
        if i % 2 == 1 {
            d.settle().unwrap();
            let on_disk = std::fs::read(&path).unwrap();
            assert_eq!(&on_disk[..all.len()], &all[..], "after piece {i}");
            assert!(on_disk[all.len()..].iter().all(|&b| b == 0), "zero padding");
            assert_eq!(on_disk.len() % BLOCK, 0);
        }
    }
    drop(d.finish(all.len() as u64).unwrap());
    assert_eq!(std::fs::read(&path).unwrap(), all);
}

#[test]
fn after_each_settle_the_file_holds_every_byte_so_far_and_the_finished_file_is_them_all() {
    stream(false);
}

#[test]
fn the_same_bytes_when_the_writes_move_to_the_page_cache_half_way() {
    stream(true);
}

/// What the fallback is for: a write `O_DIRECT` refuses (here, an unaligned one) goes through once
/// the file is moved to the page cache.
#[cfg(target_os = "linux")]
#[test]
fn a_write_direct_refuses_goes_through_on_the_page_cache() {
    use std::os::unix::fs::FileExt;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("stream");
    let mut d = Direct::create(&path).unwrap();
    if d.is_direct() {
        let e = d.file().write_all_at(b"odd", 1).unwrap_err();
        assert_eq!(e.raw_os_error(), Some(libc::EINVAL));
    }
    d.to_page_cache().unwrap();
    d.file().write_all_at(b"odd", 1).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"\0odd");
}
