//! The serial decoder on what a real port delivers (issue 26, item 5): boot garbage before the hello, two
//! captures appended (a board reset), and random byte corruption. Every intact frame is recovered.
use footpath::recording::capture::decode_capture;
use footpath::recording::protocol::Decoder;

const CAPTURE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../tests/fixtures/synthetic-capture.bin"
);

/// Deterministic noise bytes (xorshift), zeros among them as boot garbage has.
fn noise(n: usize, seed: u64) -> Vec<u8> {
    let mut x = seed * 2 + 1;
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 24) as u8
        })
        .collect()
}

fn capture() -> Vec<u8> {
    std::fs::read(CAPTURE).unwrap()
}

#[test]
fn two_seconds_of_boot_garbage_cost_no_sample() {
    let clean = capture();
    let (reference, _, _) = decode_capture(&clean);
    assert_eq!(reference.len(), 799);
    // 2 s at 250,000 baud: 50 kB of garbage before the first hello.
    for seed in 1..=5 {
        let bytes = [noise(50_000, seed), clean.clone()].concat();
        let (rec, stats, skipped) = decode_capture(&bytes);
        eprintln!(
            "seed {seed}: {} of 799 samples, {} bad frames, {skipped} skipped",
            rec.len(),
            stats.bad_frames
        );
        assert_eq!(rec.len(), 799, "seed {seed}");
        assert_eq!(rec.time_s, reference.time_s);
        assert_eq!(stats.lost_imu_frames, 0);
    }
    // Frames that arrive before the hello (it was lost to the garbage, or the port opened late) are held and
    // read once a hello comes.
    let hello_end = clean.iter().position(|&b| b == 0).unwrap() + 1;
    let late = [clean[hello_end..].to_vec(), clean[..hello_end].to_vec()].concat();
    let (rec, _, skipped) = decode_capture(&late);
    assert_eq!((rec.len(), skipped), (799, 0));
}

#[test]
fn two_captures_appended_are_two_segments_and_nothing_lost() {
    let clean = capture();
    let (one, _, _) = decode_capture(&clean);
    let (rec, stats, skipped) = decode_capture(&[clean.clone(), clean].concat());
    assert_eq!(rec.len(), 2 * one.len());
    assert_eq!(
        (
            stats.lost_imu_frames,
            stats.lost_ultrasound_frames,
            stats.restarts,
            skipped
        ),
        (0, 0, 1, 0)
    );
    // The second segment follows the first, one sample period later, in order.
    assert!(rec.time_s.windows(2).all(|w| w[1] > w[0]));
    let n = one.len();
    assert!((rec.time_s[n] - rec.time_s[n - 1] - 0.005).abs() < 1e-9);
}

/// The frames of `bytes` (runs ended by a zero byte): (first byte, end) of each.
fn frames(bytes: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = 0;
    for (i, &b) in bytes.iter().enumerate() {
        if b == 0 {
            if i > start {
                out.push((start, i));
            }
            start = i + 1;
        }
    }
    out
}

#[test]
fn under_one_percent_byte_corruption_every_intact_frame_is_recovered() {
    let clean = capture();
    let spans = frames(&clean);
    for seed in 1..=5u64 {
        let mut bytes = clean.clone();
        let hits: Vec<usize> = noise(bytes.len() / 100 * 4, seed)
            .chunks(4)
            .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]) as usize % bytes.len())
            .collect();
        let r = noise(hits.len(), seed + 100);
        for (&i, &v) in hits.iter().zip(&r) {
            bytes[i] = if v == bytes[i] { v ^ 0x55 } else { v };
        }
        // Intact: none of its bytes nor its closing zero changed.
        let changed: std::collections::HashSet<usize> = hits.iter().copied().collect();
        let intact = spans
            .iter()
            .filter(|(a, b)| !(*a..=*b).any(|i| changed.contains(&i)))
            .count();
        let mut d = Decoder::new();
        let decoded = d.feed(&bytes).len();
        eprintln!(
            "seed {seed}: {} bytes corrupted, {intact} of {} frames intact, {decoded} decoded ({} bad, {} CRC errors)",
            changed.len(),
            spans.len(),
            d.stats.bad_frames,
            d.stats.crc_errors
        );
        assert!(
            decoded >= intact,
            "seed {seed}: {decoded} decoded of {intact} intact"
        );
    }
}
