//! A `POST /v1/sessions/{id}/updates` body (one update or an array),
//! applied to one of the fuzz sessions (chosen by the first byte).
#![no_main]

use libfuzzer_sys::fuzz_target;
use rrtformer::api::session::UpdateBatch;

fuzz_target!(|data: &[u8]| {
    let [which, body @ ..] = data else {
        return;
    };
    let Ok(batch) = serde_json::from_slice::<UpdateBatch>(body) else {
        return;
    };
    let updates = match batch {
        UpdateBatch::One(u) => vec![u],
        UpdateBatch::Many(v) => v,
    };
    rrtformer_fuzz::apply_to_session(*which, &updates);
});
