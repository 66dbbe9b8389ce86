//! `Plant::step` allocates nothing on the heap: a counting global allocator
//! sees zero allocations across many steps (links in every drive mode).

mod common;

use common::*;
use savgs_plant::{LinkDrive, Plant, PlantInput};

#[path = "../../test-support/counting_alloc.rs"]
mod counting_alloc;

use counting_alloc::{allocations, counting};

#[test]
fn step_does_not_allocate() {
    counting(true);
    let p = preset();
    let m = maneuver("m2");
    let mut plant = Plant::new(&p, &m).unwrap();
    let input = PlantInput { links: [LinkDrive::Locked, LinkDrive::Torque(10.0), LinkDrive::Unpowered, LinkDrive::Torque(-5.0)] };
    plant.step(&input);
    let before = allocations();
    assert!(before > 0, "the counting allocator counts (loading the preset allocated)");
    let mut sum = 0.0;
    for _ in 0..500 {
        sum += plant.step(&input).chassis.pitch_rad;
        sum += plant.output().chassis.speed_mps;
    }
    let after = allocations();
    counting(false);
    assert!(sum.is_finite());
    assert_eq!(after - before, 0, "step allocated {} times", after - before);
}
