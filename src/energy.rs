//! The energy balance, the first health check of an explicit run.
//!
//! ETOTAL = ALLKE + ALLIE + ALLVD + ALLFD - ALLWK stays constant in a correct run, where
//! ALLIE = ALLSE + ALLPD + ALLAE (strain, plastic dissipation, hourglass).

/// An energy-balance error (|ETOTAL drift| over the largest energy in play) above this,
/// for ten consecutive states (`run.rs`), makes the results suspect: the run says so
/// loudly, on the terminal and in `<job>.msg`, when it happens and at the end. (ABAQUS's
/// guidance is a drift of a few per cent; a run that is slowly going unstable, such as a
/// damped oscillator run above its damped stability limit, crosses 10 % long before the
/// blow-up bound stops it.)
pub const ENERGY_ERROR_LIMIT: f64 = 0.10;

/// Energy terms, as ABAQUS names them.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Energy {
    /// Kinetic energy.
    pub allke: f64,
    /// Recoverable strain energy.
    pub allse: f64,
    /// Plastic dissipation.
    pub allpd: f64,
    /// Artificial (hourglass) strain energy.
    pub allae: f64,
    /// Viscous dissipation: bulk viscosity, dashpots, mass-proportional damping.
    pub allvd: f64,
    /// Frictional dissipation.
    pub allfd: f64,
    /// Work of external forces, including reactions at prescribed dofs.
    pub allwk: f64,
}

impl Energy {
    pub const NAMES: [&'static str; 9] = [
        "ALLKE", "ALLIE", "ALLSE", "ALLPD", "ALLAE", "ALLVD", "ALLFD", "ALLWK", "ETOTAL",
    ];

    pub fn allie(&self) -> f64 {
        self.allse + self.allpd + self.allae
    }

    pub fn etotal(&self) -> f64 {
        self.allke + self.allie() + self.allvd + self.allfd - self.allwk
    }

    /// Value of a term by its ABAQUS name.
    pub fn get(&self, name: &str) -> Option<f64> {
        Some(match name {
            "ALLKE" => self.allke,
            "ALLIE" => self.allie(),
            "ALLSE" => self.allse,
            "ALLPD" => self.allpd,
            "ALLAE" => self.allae,
            "ALLVD" => self.allvd,
            "ALLFD" => self.allfd,
            "ALLWK" => self.allwk,
            "ETOTAL" => self.etotal(),
            _ => return None,
        })
    }

    pub fn values(&self) -> [f64; 9] {
        Self::NAMES.map(|n| self.get(n).unwrap_or(0.0))
    }

    /// The largest energy in play now: the scale of the energy-balance error.
    pub fn scale(&self) -> f64 {
        self.allke
            .abs()
            .max(self.allie().abs())
            .max(self.allwk.abs())
            .max(self.allvd.abs() + self.allfd.abs())
    }

    /// Relative energy-balance error: |ETOTAL - ETOTAL_0| over `scale`, the largest energy
    /// in play so far in the run (so that the quiet start of a run, when every energy is
    /// still tiny, does not produce a meaningless ratio). Zero while nothing is in play.
    pub fn balance_error(&self, etotal0: f64, scale: f64) -> f64 {
        if scale <= f64::MIN_POSITIVE {
            0.0
        } else {
            (self.etotal() - etotal0).abs() / scale
        }
    }
}

/// Per-block energy increments of one increment, summed in a fixed order.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergyIncrement {
    pub strain: f64,
    pub plastic: f64,
    pub hourglass: f64,
    pub viscous: f64,
    /// Frictional dissipation (contact).
    pub friction: f64,
    /// Work put in by internal devices (bolt pretension), part of ALLWK.
    pub work: f64,
}

impl std::ops::AddAssign for EnergyIncrement {
    fn add_assign(&mut self, o: Self) {
        self.strain += o.strain;
        self.plastic += o.plastic;
        self.hourglass += o.hourglass;
        self.viscous += o.viscous;
        self.friction += o.friction;
        self.work += o.work;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn balance_of_a_conservative_exchange_is_zero() {
        let e0 = Energy {
            allke: 10.0,
            ..Default::default()
        };
        let e1 = Energy {
            allke: 4.0,
            allse: 6.0,
            ..Default::default()
        };
        assert_eq!(e1.balance_error(e0.etotal(), e1.scale()), 0.0);
        let e2 = Energy {
            allke: 4.0,
            allse: 7.0,
            ..Default::default()
        };
        assert!((e2.balance_error(e0.etotal(), e2.scale()) - 1.0 / 7.0).abs() < 1e-15);
    }
}
