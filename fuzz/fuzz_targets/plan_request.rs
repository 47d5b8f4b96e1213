//! A `POST /v1/plan` body, end to end: JSON → request → map → plan →
//! independent validation (a rejected path answers `INTERNAL`).
#![no_main]

use libfuzzer_sys::fuzz_target;
use rrtformer::api::request::PlanRequest;

fuzz_target!(|data: &[u8]| {
    if let Ok(req) = serde_json::from_slice::<PlanRequest>(data) {
        rrtformer_fuzz::check(rrtformer::engine::execute(&req, &rrtformer_fuzz::context()));
    }
});
