//! A `grid` map's `cells_base64`: the first two bytes choose the size
//! (1–16 cells per axis), the rest is the base64 text as sent.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rrtformer::api::map_spec::MapSpec;
use rrtformer::map::{MapOptions, WorkBudget};

fuzz_target!(|data: &[u8]| {
    let [w, h, text @ ..] = data else {
        return;
    };
    let body = serde_json::json!({
        "format": "grid",
        "size": [u64::from(w % 16) + 1, u64::from(h % 16) + 1],
        "cells_base64": String::from_utf8_lossy(text),
    });
    let spec: MapSpec = serde_json::from_value(body).expect("a well-formed grid");
    let opts = MapOptions::default();
    let _ = spec.to_grid_within(&opts, &rrtformer_fuzz::limits(), &WorkBudget::unlimited());
});
