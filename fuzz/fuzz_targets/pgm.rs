//! PGM map images (`P5` binary or `P2` ASCII, chosen by the first byte)
//! under each map_server mode: decoded values are −1..=100, one per pixel.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let [how, rest @ ..] = data else {
        return;
    };
    let magic: &[u8] = if how & 1 == 0 { b"P5" } else { b"P2" };
    rrtformer_fuzz::decode_image(&[magic, rest].concat(), *how >> 1);
});
