//! Any bytes, in any chunking, through the decoder and the capture-to-recording builder: no panic, and the
//! counters add up.
#![no_main]
use footpath::recording::protocol::{Decoder, RecordingBuilder};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // The first byte picks the chunk size, so chunk boundaries are fuzzed too.
    let Some((&k, bytes)) = data.split_first() else {
        return;
    };
    let chunk = usize::from(k).max(1);
    let mut d = Decoder::new();
    let mut b = RecordingBuilder::new();
    let mut n = 0u64;
    for c in bytes.chunks(chunk) {
        for m in d.feed(c) {
            b.push(&m);
            n += 1;
        }
    }
    assert_eq!(d.stats.frames, n);
    assert_eq!(d.stats.bytes, bytes.len() as u64);
    let rec = &b.recording;
    assert!(rec.time_s.windows(2).all(|w| w[0] < w[1]));
    assert!(rec.imus.iter().all(|s| s.accel_in_body_mps2.len() == rec.len()));
});
