//! The controller tuning every plant shares: the sampling rows, the QP and observer rates and the
//! declared disturbance class ([`DobsccTuning`]), their cross-checks (stated once, for every
//! plant) and the [`ControllerConfig`] they make. The rows themselves are the groups of
//! [`crate::params!`].

use nalgebra::SVector;

use crate::controller::{ControllerConfig, Mode, Rates};
use crate::observer::MAX_BLOCKS;
use crate::params::Refusal;
use crate::setup::OutputUnits;

/// The shared rows of a controller's parameters (see [`crate::params!`]'s groups).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DobsccTuning {
    pub mode: f64,
    pub t_s: f64,
    pub latency_steps: f64,
    pub rates: Rates,
    pub omega: f64,
    pub xi_hat0_1: f64,
    pub xi_hat0_2: f64,
    pub xi_err0_max: f64,
    pub d_max: f64,
    pub dd_max: f64,
}

/// A parameter struct that carries the shared rows (written by [`crate::params!`]); its units
/// are the table's ([`crate::params::HasUnits`]).
pub trait HasTuning: crate::params::HasUnits {
    fn tuning(&self) -> DobsccTuning;
}

/// The exosystem (7) the observer uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DisturbanceModel {
    /// A harmonic of frequency omega with amplitude at most d_max (31).
    Harmonic,
    /// A constant bias with |bias| <= `bias_max` plus that harmonic.
    BiasHarmonic { bias_max: f64 },
    /// Any waveform with |d| <= d_max and |d'| <= dd_max (class 2): the observer models d as
    /// constant over a hold and its envelope grows by what d may move,
    /// `e(t) <= e(0) exp(-l t) + dd_max / l (1 - exp(-l t))` in continuous time.
    BoundedRate,
}

impl DisturbanceModel {
    /// The bound on the bias part (0 for the harmonic model).
    pub fn bias_max(self) -> f64 {
        match self {
            Self::Harmonic | Self::BoundedRate => 0.0,
            Self::BiasHarmonic { bias_max } => bias_max,
        }
    }

    /// Whether the disturbance follows a harmonic of known frequency (classes 0 and 1).
    pub fn is_harmonic(self) -> bool {
        !matches!(self, Self::BoundedRate)
    }
}

impl DobsccTuning {
    pub fn mode(&self) -> Mode {
        Mode::from_index(self.mode as i64).unwrap_or(Mode::DobsccSampled)
    }

    /// The conditions that tie the shared rows together (their ranges are checked by the table).
    pub fn check(&self, units: &OutputUnits, model: DisturbanceModel) -> Result<(), Refusal> {
        self.rates.check()?;
        if self.mode() == Mode::DobsccSampled
            && model.is_harmonic()
            && self.dd_max < self.omega * self.d_max * (1.0 - 1e-12)
        {
            return Err(Refusal::new(
                &crate::params::shared::DD_MAX,
                format!(
                    "dd_max = {} {} is below omega d_max = {:.6} {}, the largest rate of a harmonic within the declared amplitude",
                    self.dd_max,
                    units.disturbance_rate,
                    self.omega * self.d_max,
                    units.disturbance_rate
                ),
            ));
        }
        Ok(())
    }

    /// Legal tunings whose margin will be large, as messages for the log.
    pub fn warnings(&self, units: &OutputUnits) -> Vec<String> {
        let mut out = Vec::new();
        let per_period = 2.0 * std::f64::consts::PI / (self.omega * self.t_s);
        if per_period < 8.0 {
            out.push(format!(
                "T_s = {} s gives {per_period:.1} samples per disturbance period: the held compensation leaves dd_max T_s = {:.1} {} of disturbance uncompensated per hold, a large margin",
                self.t_s,
                self.dd_max * self.t_s,
                units.disturbance
            ));
        }
        if self.mode() == Mode::DobsccSampled && self.xi_err0_max > 2.0 * self.d_max {
            out.push(format!(
                "xi_err0_max = {} {} exceeds twice d_max: the initial error bound makes the first samples conservative",
                self.xi_err0_max, units.disturbance
            ));
        }
        out
    }

    /// The controller configuration for a disturbance model with `Q` exosystem states (2 for
    /// the harmonic, 3 for bias plus harmonic, the bias first, 1 for a bounded rate).
    pub fn config<const Q: usize>(&self, model: DisturbanceModel) -> ControllerConfig<Q> {
        let bias_max = model.bias_max();
        let mut xi_err0 = [0.0; MAX_BLOCKS];
        let mut class_radii = [0.0; MAX_BLOCKS];
        let mut xi_hat0 = SVector::<f64, Q>::zeros();
        if Q == 3 {
            xi_err0[..2].copy_from_slice(&[bias_max, self.xi_err0_max]);
            class_radii[..2].copy_from_slice(&[bias_max, self.d_max]);
            (xi_hat0[1], xi_hat0[2]) = (self.xi_hat0_1, self.xi_hat0_2);
        } else {
            xi_err0[0] = self.xi_err0_max;
            class_radii[0] = self.d_max;
            xi_hat0[0] = self.xi_hat0_1;
            if Q == 2 {
                xi_hat0[1] = self.xi_hat0_2;
            }
        }
        ControllerConfig {
            mode: self.mode(),
            period: self.t_s,
            latency_steps: self.latency_steps as usize,
            delay_steps: 0,
            bounded_rate: !model.is_harmonic(),
            rates: self.rates,
            d_max: self.d_max + bias_max,
            dd_max: self.dd_max,
            xi_err0,
            class_radii,
            xi_hat0,
        }
    }

    /// Applies the tunable shared rows (sigma, mu, H) to a running configuration.
    pub fn tune<const Q: usize>(&self, config: &mut ControllerConfig<Q>) {
        config.rates.sigma = self.rates.sigma;
        config.rates.mu = self.rates.mu;
        config.rates.h_weight = self.rates.h_weight;
    }
}
