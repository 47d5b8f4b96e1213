//! PNG map images (any colour type and depth the `png` crate reads) under
//! each map_server mode: decoded values are −1..=100, one per pixel.
#![no_main]

use libfuzzer_sys::fuzz_target;

const SIGNATURE: &[u8] = &[137, 80, 78, 71, 13, 10, 26, 10];

fuzz_target!(|data: &[u8]| {
    let [how, rest @ ..] = data else {
        return;
    };
    rrtformer_fuzz::decode_image(&[SIGNATURE, rest].concat(), *how);
});
