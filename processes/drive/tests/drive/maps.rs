//! Fig. 9's key points against hand calculations from Table II.

use crate::common::preset;
use savgs_drive::actuator_maps;

#[test]
fn rated_point_and_no_load_speeds_match_hand_calculations() {
    let p = preset();
    let maps = actuator_maps(&p);
    // Table II by hand.
    let (n_pp, l_s, r_s, r_i, lam_af, k_s) = (4.0, 2.05e-3, 0.91, 250.0, 61.8e-3, 4.6e-3);
    let (t_f, c_w, g, eta_g, eta_b) = (0.026, 3.82e-5, 40.0, 0.90, 0.97);
    let gamma = 1.0 + r_s / r_i;
    let k_t = lam_af - k_s;

    // Rated point at 160 V: 0.70 kW at 2500 rpm.
    let w_r = 2500.0 * std::f64::consts::PI / 30.0; // 261.80 rad/s
    let t_shaft = 700.0 / w_r; // 2.674 N m
    let r = maps.rated;
    assert!((r.rotor_speed_rad_s - 261.799).abs() < 1e-3);
    assert!((r.link_speed_rad_s - w_r / g).abs() < 1e-9); // 6.545 rad/s
    assert!((r.shaft_torque_nm - 2.6738).abs() < 1e-3);
    assert!((r.link_torque_nm - eta_g * g * t_shaft).abs() < 1e-9); // 96.26 N m
    assert!((r.link_torque_nm - 96.26).abs() < 0.01);

    // The rated point lies on the continuous PMSM envelope (I_cont chosen
    // so): envelope torque at the rated speed within 0..2 % above it.
    let env = &maps.pmsm_continuous;
    let k = env.iter().position(|q| q.link_speed_rad_s >= r.link_speed_rad_s).unwrap();
    let (a, b) = (env[k - 1], env[k]);
    let t_env = a.link_torque_nm
        + (b.link_torque_nm - a.link_torque_nm) * (r.link_speed_rad_s - a.link_speed_rad_s) / (b.link_speed_rad_s - a.link_speed_rad_s);
    println!("continuous envelope at the rated speed: {t_env:.2} N m, rated {:.2} N m", r.link_torque_nm);
    assert!(t_env >= r.link_torque_nm && t_env <= 1.02 * r.link_torque_nm, "{t_env}");

    // No-load speed: v_q = R_s i0 + Gamma w_e lam_af, v_d = -Gamma w_e L_s i0
    // with i0 = (T_f + c_w w_r) / (1.5 n_pp K_t); |v| = eta_b V_DC / sqrt 3.
    for (v_dc, nl) in [70.0, 160.0, 320.0].iter().zip(&maps.no_load) {
        let v = eta_b * v_dc / 3f64.sqrt();
        let mut w = v / (gamma * n_pp * lam_af);
        for _ in 0..5 {
            let i0 = (t_f + c_w * w) / (1.5 * n_pp * k_t);
            let vd = gamma * n_pp * w * l_s * i0;
            let vq = (v * v - vd * vd).sqrt();
            w = (vq - r_s * i0) / (gamma * n_pp * lam_af);
        }
        println!("{v_dc} V: no-load link speed {:.4} rad/s, hand {:.4} rad/s", nl.link_speed_rad_s, w / g);
        assert_eq!(nl.dc_bus_voltage_v, *v_dc);
        assert!((nl.rotor_speed_rad_s - w).abs() < 1e-3 * w, "{v_dc} V: {} vs {w}", nl.rotor_speed_rad_s);
    }
    // Leading order, V / (Gamma n_pp lam_af G): 3.950, 9.029, 18.057 rad/s;
    // the R_s i0 drop puts the exact speeds just below.
    for nl in &maps.no_load {
        let lead = eta_b * nl.dc_bus_voltage_v / 3f64.sqrt() / (gamma * n_pp * lam_af * g);
        assert!(nl.link_speed_rad_s < lead && nl.link_speed_rad_s > 0.995 * lead, "{} vs {lead}", nl.link_speed_rad_s);
    }
    assert!((maps.no_load[1].link_speed_rad_s - 9.018).abs() < 1e-3);
    // The envelopes end at the 160 V no-load speed.
    assert!((env.last().unwrap().link_speed_rad_s - maps.no_load[1].link_speed_rad_s).abs() < 1e-9);
}

#[test]
fn envelopes_and_efficiency_are_consistent() {
    let p = preset();
    let m = actuator_maps(&p);
    // Peak above continuous; the gearbox peak (205 N m) is below the
    // PMSM's peak at standstill: 24 A x 0.3432 N m/A x 40 (M = 0 at rest).
    assert!((m.pmsm_peak[0].link_torque_nm - (24.0 * 1.5 * 4.0 * 0.0572 - 0.0) * 40.0).abs() < 0.5);
    assert!(m.pmsm_peak[0].link_torque_nm > m.gearbox_peak[0].link_torque_nm);
    for (c, pk) in m.pmsm_continuous.iter().zip(&m.pmsm_peak) {
        assert!(pk.link_torque_nm >= c.link_torque_nm - 1e-9);
    }
    assert_eq!(m.gearbox_continuous[0].link_torque_nm, p.actuator.link_torque_continuous_nm);
    assert_eq!(m.gearbox_peak[1].link_torque_nm, 205.0);
    let e = &m.efficiency;
    assert_eq!(e.efficiency.len(), e.link_speeds_rad_s.len() * e.link_torques_nm.len());
    let mut best: f64 = 0.0;
    for v in e.efficiency.iter().filter(|v| v.is_finite()) {
        assert!((0.0..1.0).contains(v));
        best = best.max(*v);
    }
    // Fig. 9's contours reach 70 %; with the bridge counted we are near it.
    println!("best overall efficiency {best:.3}");
    assert!(best > 0.65 && best < 0.9 * 0.97, "{best}");
    // Beyond the 160 V no-load speed nothing is reachable.
    let j = e.link_speeds_rad_s.iter().position(|&w| w > m.no_load[1].link_speed_rad_s + 0.5).unwrap();
    assert!(e.at(10, j).is_nan());
}
