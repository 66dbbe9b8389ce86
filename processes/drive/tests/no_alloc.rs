//! The hot loop allocates nothing: `Drive::step` and `Drive::step_current`
//! under a counting global allocator (its own test binary).

use savgs_config::maneuver::ActuatorEnvelope;
use savgs_config::{Corner, Preset};
use savgs_drive::{Drive, DriveInput};
use std::path::Path;

#[path = "../../test-support/counting_alloc.rs"]
mod counting_alloc;

use counting_alloc::{allocations, counting};

#[test]
fn stepping_allocates_nothing() {
    counting(true);
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/presets/sports-car");
    let preset = Preset::load(&dir).unwrap();
    let mut drive = Drive::new(&preset, Corner::RearLeft, 0.3).unwrap();
    let mut input = DriveInput {
        link_angle_rad: 0.3,
        link_speed_rad_s: 1.5,
        link_accel_rad_s2: -40.0,
        reference_rad: Some(1.0),
        ax_mps2: -10.0,
        envelope: ActuatorEnvelope::AccelerationBlend,
    };
    let before = allocations();
    assert!(before > 0, "the counting allocator counts (loading the preset allocated)");
    let mut sum = 0.0;
    for k in 0..2000 {
        input.reference_rad = if k % 500 < 50 { None } else { Some(1.0) };
        sum += drive.step(&input).period.link_torque_nm;
        sum += drive.step_current(&input, 0.1, 2.0).period.link_torque_nm;
    }
    let after = allocations();
    counting(false);
    assert!(sum.is_finite());
    assert_eq!(after - before, 0, "Drive::step allocated");
}
