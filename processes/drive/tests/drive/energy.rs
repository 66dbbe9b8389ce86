//! The drive's energy books over a 10 s randomised reference profile.

use crate::common::{preset, Bench, Lcg};
use savgs_config::maneuver::ActuatorEnvelope;
use savgs_config::Corner;
use savgs_drive::Drive;

#[test]
fn energy_balance_closes_to_1e_6_over_a_random_10_s_profile() {
    let p = preset();
    let dt = 1.0 / p.sim.actuator_rate_hz;
    let mut drive = Drive::new(&p, Corner::FrontLeft, 0.0).unwrap();
    let mut bench = Bench::new(&p, 40.0);
    let mut rng = Lcg(0x5A76_5D21_7E57_0001);
    let (mut reference, mut ax, mut next_change) = (Some(0.0), 0.0, 0.0);
    let mut moved = 0.0;
    let mut last = None;
    let periods = (10.0 / dt).round() as usize;
    for k in 0..periods {
        let t = k as f64 * dt;
        if t >= next_change {
            next_change = t + 0.1 + 0.5 * rng.next_f64();
            // One hold in ten without a supervisor (the ramp to 0).
            let supervisor = rng.next_f64() > 0.1;
            reference = supervisor.then(|| 2.8 * rng.next_f64());
            ax = 12.0 * (rng.next_f64() - 0.5);
        }
        let out = drive.step(&bench.input(reference, ax, ActuatorEnvelope::AccelerationBlend));
        moved += out.period.dc_power_w.abs() * dt;
        for (n, w) in [
            out.period.bridge_loss_w,
            out.period.copper_loss_w,
            out.period.core_loss_w,
            out.period.stray_loss_w,
            out.period.mechanical_loss_w,
            out.period.gearbox_loss_w,
        ]
        .iter()
        .enumerate()
        {
            assert!(*w >= -1e-9, "negative loss #{n} {w} W at period {k}: {out:?}");
        }
        bench.advance(&out, dt);
        last = Some(out);
    }
    let e = last.unwrap().period.energy;
    let sum = e.link_work_out_j
        + e.bridge_loss_j
        + e.copper_loss_j
        + e.core_loss_j
        + e.stray_loss_j
        + e.mechanical_loss_j
        + e.gearbox_loss_j
        + e.magnetic_j;
    println!(
        "{e:#?}\nenergy moved {moved:.3} J, relative error {:.3e}; port work at the bench {:.4} J vs drive {:.4} J",
        e.error_j / moved,
        bench.port_work_j,
        e.link_work_out_j
    );
    // The ledger's own error term is what it says it is.
    assert!((e.dc_in_j - sum - e.error_j).abs() <= 1e-9 * moved);
    assert!(moved > 100.0, "profile too gentle: {moved} J");
    assert!(e.error_j.abs() <= 1e-6 * moved, "balance error {} J of {moved} J", e.error_j);
    // Every loss carries energy in this profile.
    for l in [e.bridge_loss_j, e.copper_loss_j, e.core_loss_j, e.stray_loss_j, e.mechanical_loss_j, e.gearbox_loss_j] {
        assert!(l > 0.0);
    }
    // The drive books T_lss x extrapolated speed; the bench receives the
    // held mean torque x its angle change. They agree to well under 1 %.
    let port = (bench.port_work_j - e.link_work_out_j).abs();
    assert!(port <= 0.01 * moved, "port mismatch {port} J");
}
