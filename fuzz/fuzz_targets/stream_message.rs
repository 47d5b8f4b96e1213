//! A WebSocket stream message (`{"seq", "update" | "updates"}`), applied
//! to one of the fuzz sessions (chosen by the first byte).
#![no_main]

use libfuzzer_sys::fuzz_target;
use rrtformer::api::session::StreamRequest;

fuzz_target!(|data: &[u8]| {
    let [which, body @ ..] = data else {
        return;
    };
    let Ok(msg) = serde_json::from_slice::<StreamRequest>(body) else {
        return;
    };
    let updates: Vec<_> = msg
        .update
        .into_iter()
        .chain(msg.updates.into_iter().flatten())
        .collect();
    rrtformer_fuzz::apply_to_session(*which, &updates);
});
