//! The drive's energy books (paper eq. 26 restricted to the actuator,
//! Fig. 5, Fig. 13): DC energy in = link work out + bridge, copper, core,
//! stray, mechanical and gearbox losses + change of magnetic energy.
//!
//! Every power is evaluated at the midpoint of each electrical substep,
//! where the implicit midpoint rule makes the discrete magnetic-energy
//! change exact (see `pmsm::Pmsm::advance`), so the books close to rounding.

use crate::io::DriveEnergy;

/// The powers of one substep [W].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Powers {
    pub dc: f64,
    pub link: f64,
    pub bridge: f64,
    pub copper: f64,
    pub core: f64,
    pub stray: f64,
    pub mechanical: f64,
    pub gearbox: f64,
}

impl Powers {
    fn add(&mut self, p: &Powers) {
        self.dc += p.dc;
        self.link += p.link;
        self.bridge += p.bridge;
        self.copper += p.copper;
        self.core += p.core;
        self.stray += p.stray;
        self.mechanical += p.mechanical;
        self.gearbox += p.gearbox;
    }

    fn add_scaled(&mut self, p: &Powers, h: f64) {
        self.dc += p.dc * h;
        self.link += p.link * h;
        self.bridge += p.bridge * h;
        self.copper += p.copper * h;
        self.core += p.core * h;
        self.stray += p.stray * h;
        self.mechanical += p.mechanical * h;
        self.gearbox += p.gearbox * h;
    }
}

/// Energy since start [J], and the sum of the substeps' powers of the
/// period being stepped [W] (every substep of a period is as long, so the
/// period's energy is that sum times the substep).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Ledger {
    total: Powers,
    period: Powers,
    magnetic_start: f64,
    magnetic: f64,
}

impl Ledger {
    pub fn new(magnetic_j: f64) -> Ledger {
        Ledger { magnetic_start: magnetic_j, magnetic: magnetic_j, ..Ledger::default() }
    }

    pub fn begin_period(&mut self) {
        self.period = Powers::default();
    }

    /// Books the powers `p` held over one substep.
    pub fn add(&mut self, p: &Powers) {
        self.period.add(p);
    }

    /// Ends the period of substeps of length `h` with the magnetic energy
    /// `magnetic_j` at its end; returns the period's mean powers over its
    /// length `dt`.
    pub fn end_period(&mut self, magnetic_j: f64, h: f64, dt: f64) -> Powers {
        let mut e = Powers::default();
        e.add_scaled(&self.period, h);
        self.total.add(&e);
        self.magnetic = magnetic_j;
        let mut mean = Powers::default();
        mean.add_scaled(&e, 1.0 / dt);
        mean
    }

    pub fn energy(&self) -> DriveEnergy {
        let t = &self.total;
        let out = t.link + t.bridge + t.copper + t.core + t.stray + t.mechanical + t.gearbox;
        DriveEnergy {
            dc_in_j: t.dc,
            link_work_out_j: t.link,
            bridge_loss_j: t.bridge,
            copper_loss_j: t.copper,
            core_loss_j: t.core,
            stray_loss_j: t.stray,
            mechanical_loss_j: t.mechanical,
            gearbox_loss_j: t.gearbox,
            magnetic_j: self.magnetic,
            error_j: t.dc - out - (self.magnetic - self.magnetic_start),
        }
    }
}
