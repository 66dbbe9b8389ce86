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
    /// eta V_DC / sqrt 3, its reciprocal, 2 eta P_max / 3 and 1 / eta:
    /// the substep multiplies where it would divide.
    v_svm: f64,
    inv_v_svm: f64,
    v_pow_num: f64,
    inv_efficiency: f64,
}

/// The voltage the bridge can apply in one substep (eq. 25).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VoltageLimit {
    /// V_max [V].
    pub v_max: f64,
    /// 1 / V_max [1/V]: the modulation index per volt.
    pub inv_v_max: f64,
    /// Whether the power term of (25) is the smaller one.
    pub power_limited: bool,
}

impl Bridge {
    pub fn from_actuator(a: &Actuator) -> Bridge {
        Bridge::new(a.bridge_efficiency, a.dc_bus_voltage_v, a.power_limit_w)
    }

    pub fn new(efficiency: f64, v_dc: f64, p_max: f64) -> Bridge {
        let v_svm = efficiency * (v_dc / 3f64.sqrt());
        Bridge {
            efficiency,
            v_dc,
            p_max,
            v_svm,
            inv_v_svm: 1.0 / v_svm,
            v_pow_num: efficiency * (2.0 * p_max / 3.0),
            inv_efficiency: 1.0 / efficiency,
        }
    }

    /// V_max = eta_bridge min(V_DC / sqrt 3, 2 P_max / (3 |i_q|)) (eq. 25) [V],
    /// its reciprocal, and whether the power term is the smaller one.
    ///
    /// The power term applies only while the bridge draws power
    /// (`drawing`). Regenerating, the back-EMF drives the current; cutting
    /// V_max there would raise the braking current, which cuts V_max further:
    /// a runaway that leaves the current loops without voltage exactly when
    /// the back-EMF is high. (25) is meant to cap the drawn power.
    pub fn v_max(&self, i_q: f64, drawing: bool) -> VoltageLimit {
        // eta 2 P_max / (3 |i_q|) < eta V_DC / sqrt 3, without dividing.
        let i = i_q.abs();
        if drawing && self.v_pow_num < self.v_svm * i {
            VoltageLimit { v_max: self.v_pow_num / i, inv_v_max: i / self.v_pow_num, power_limited: true }
        } else {
            VoltageLimit { v_max: self.v_svm, inv_v_max: self.inv_v_svm, power_limited: false }
        }
    }

    /// Power from the DC bus for a bridge output power `p_bridge` (eq. 4c):
    /// the bridge loses (1 - eta) of what passes through it either way.
    pub fn dc_power(&self, p_bridge: f64) -> f64 {
        if p_bridge >= 0.0 {
            p_bridge * self.inv_efficiency
        } else {
            p_bridge * self.efficiency
        }
    }
}

/// Sat C1/C2: scales (m_d, m_q) onto the circle m <= 1 (eq. 24), keeping
/// the direction. Returns the limited pair, m^2 of the limited pair (the
/// square root is taken only where the index is reported), and whether it
/// was limited.
pub fn modulation_circle(m_d: f64, m_q: f64) -> (f64, f64, f64, bool) {
    let m2 = m_d * m_d + m_q * m_q;
    if m2 > 1.0 {
        let inv = 1.0 / m2.sqrt();
        (m_d * inv, m_q * inv, 1.0, true)
    } else {
        (m_d, m_q, m2, false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq_25_and_24() {
        let b = Bridge::new(0.97, 160.0, 500.0);
        let l = b.v_max(0.0, true);
        assert!((l.v_max - 0.97 * 160.0 / 3f64.sqrt()).abs() < 1e-12 && !l.power_limited);
        assert!((l.v_max * l.inv_v_max - 1.0).abs() < 1e-15);
        let l = b.v_max(-10.0, true);
        assert!((l.v_max - 0.97 * 1000.0 / 30.0).abs() < 1e-12 && l.power_limited);
        assert!((l.v_max * l.inv_v_max - 1.0).abs() < 1e-15);
        let l = b.v_max(-10.0, false);
        assert!((l.v_max - 0.97 * 160.0 / 3f64.sqrt()).abs() < 1e-12 && !l.power_limited);
        assert!(b.dc_power(100.0) > 100.0 && b.dc_power(-100.0) > -100.0);
        assert!((b.dc_power(97.0) - 100.0).abs() < 1e-12);
        let (d, q, m2, s) = modulation_circle(3.0, 4.0);
        assert!(s && (d - 0.6).abs() < 1e-15 && (q - 0.8).abs() < 1e-15 && m2 == 1.0);
        let (d, q, m2, s) = modulation_circle(0.3, -0.4);
        assert!(!s && (d, q) == (0.3, -0.4) && (m2 - 0.25).abs() < 1e-15);
    }
}
