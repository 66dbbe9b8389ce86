//! The three-phase bridge: available voltage and modulation limits
//! (paper eqs. 24-25) and the bridge's loss.

use savgs_config::actuator::Actuator;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bridge {
    /// eta_bridge.
    pub efficiency: f64,
    /// V_DC [V].
    pub v_dc: f64,
    /// P_max [W].
    pub p_max: f64,
}

impl Bridge {
    pub fn from_actuator(a: &Actuator) -> Bridge {
        Bridge { efficiency: a.bridge_efficiency, v_dc: a.dc_bus_voltage_v, p_max: a.power_limit_w }
    }

    /// V_max = eta_bridge min(V_DC / sqrt 3, 2 P_max / (3 |i_q|)) (eq. 25) [V],
    /// and whether the power term is the smaller one.
    ///
    /// The power term applies only while the bridge draws power
    /// (`drawing`). Regenerating, the back-EMF drives the current; cutting
    /// V_max there would raise the braking current, which cuts V_max further:
    /// a runaway that leaves the current loops without voltage exactly when
    /// the back-EMF is high. (25) is meant to cap the drawn power.
    pub fn v_max(&self, i_q: f64, drawing: bool) -> (f64, bool) {
        let v_svm = self.v_dc / 3f64.sqrt();
        let v_pow = 2.0 * self.p_max / (3.0 * i_q.abs());
        if drawing && v_pow < v_svm {
            (self.efficiency * v_pow, true)
        } else {
            (self.efficiency * v_svm, false)
        }
    }

    /// Power from the DC bus for a bridge output power `p_bridge` (eq. 4c):
    /// the bridge loses (1 - eta) of what passes through it either way.
    pub fn dc_power(&self, p_bridge: f64) -> f64 {
        if p_bridge >= 0.0 {
            p_bridge / self.efficiency
        } else {
            p_bridge * self.efficiency
        }
    }
}

/// Sat C1/C2: scales (m_d, m_q) onto the circle m <= 1 (eq. 24), keeping
/// the direction. Returns the limited pair and whether it was limited.
pub fn modulation_circle(m_d: f64, m_q: f64) -> (f64, f64, bool) {
    let m = (m_d * m_d + m_q * m_q).sqrt();
    if m > 1.0 {
        (m_d / m, m_q / m, true)
    } else {
        (m_d, m_q, false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq_25_and_24() {
        let b = Bridge { efficiency: 0.97, v_dc: 160.0, p_max: 500.0 };
        let (v, p) = b.v_max(0.0, true);
        assert!((v - 0.97 * 160.0 / 3f64.sqrt()).abs() < 1e-12 && !p);
        let (v, p) = b.v_max(-10.0, true);
        assert!((v - 0.97 * 1000.0 / 30.0).abs() < 1e-12 && p);
        let (v, p) = b.v_max(-10.0, false);
        assert!((v - 0.97 * 160.0 / 3f64.sqrt()).abs() < 1e-12 && !p);
        assert!(b.dc_power(100.0) > 100.0 && b.dc_power(-100.0) > -100.0);
        let (d, q, s) = modulation_circle(3.0, 4.0);
        assert!(s && (d - 0.6).abs() < 1e-15 && (q - 0.8).abs() < 1e-15);
        assert_eq!(modulation_circle(0.3, -0.4), (0.3, -0.4, false));
    }
}
