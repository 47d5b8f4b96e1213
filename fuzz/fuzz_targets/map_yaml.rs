//! map_server YAML metadata: what parses is valid.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rrtformer::map::image::MapServerMeta;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(meta) = MapServerMeta::from_yaml(text) {
            assert!(meta.validate().is_ok(), "{meta:?}");
        }
    }
});
