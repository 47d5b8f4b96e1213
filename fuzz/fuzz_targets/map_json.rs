//! A JSON map of any format (`grid` with `cells`, `occupancy_grid`,
//! `costmap`, `obstacles`, `image` with base64 bytes) → the planning grid,
//! with and without a robot radius.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rrtformer::api::map_spec::MapSpec;
use rrtformer::map::{MapOptions, WorkBudget};

fuzz_target!(|data: &[u8]| {
    let Ok(spec) = serde_json::from_slice::<MapSpec>(data) else {
        return;
    };
    let limits = rrtformer_fuzz::limits();
    for robot_radius in [0.0, 0.3] {
        let opts = MapOptions {
            robot_radius,
            ..MapOptions::default()
        };
        if let Ok(grid) = spec.to_grid_within(&opts, &limits, &WorkBudget::unlimited()) {
            let cells = match &grid {
                rrtformer::map::AnyGrid::D2(g) => g.cell_count() as u64,
                rrtformer::map::AnyGrid::D3(g) => g.cell_count() as u64,
            };
            assert!(cells <= limits.max_cells_2d.max(limits.max_cells_3d));
        }
    }
});
