//! Control-affine systems (1): `x' = f(x) + g1(x) u + g2(x) d`, with a barrier `h` (2) and a CLF `V`.
//!
//! A model is declared once; the Lie derivatives used by every controller follow from it, and
//! the model bounds h' over one hold for the sampled-data certificate (21). The plants
//! themselves live in [`crate::plants`].

pub mod check;
pub mod derived;

use nalgebra::{SMatrix, SVector};

use crate::interval::{Interval, add_down, mul_down};

/// Lie derivatives of `h` and `V` at one state (Section III).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LieDerivatives {
    pub h: f64,
    pub lf_h: f64,
    pub lg1_h: f64,
    pub lg2_h: f64,
    pub v: f64,
    pub lf_v: f64,
    pub lg1_v: f64,
}

/// A control-affine system (1) with scalar input and scalar disturbance, a safe set (2) and a CLF.
///
/// `Exo` carries measured exogenous signals the model needs besides the state (for the ACC, the lead
/// vehicle's speed).
pub trait ControlAffine<const N: usize> {
    type Exo: Copy + core::fmt::Debug;

    fn f(&self, x: &SVector<f64, N>, w: &Self::Exo) -> SVector<f64, N>;
    fn g1(&self, x: &SVector<f64, N>) -> SVector<f64, N>;
    fn g2(&self, x: &SVector<f64, N>) -> SVector<f64, N>;
    /// Barrier function h (2).
    fn h(&self, x: &SVector<f64, N>, w: &Self::Exo) -> f64;
    /// A lower bound on the exact h(x) (h evaluated with outward rounding): where the
    /// certificate starts. A model whose h is evaluated in plain floating point by [`Self::h`]
    /// overrides this, e.g. with its equations over [`Interval`].
    fn h_lower(&self, x: &SVector<f64, N>, w: &Self::Exo) -> f64;
    fn grad_h(&self, x: &SVector<f64, N>, w: &Self::Exo) -> SVector<f64, N>;
    /// Control Lyapunov function V (16).
    fn clf(&self, x: &SVector<f64, N>, w: &Self::Exo) -> f64;
    fn grad_clf(&self, x: &SVector<f64, N>, w: &Self::Exo) -> SVector<f64, N>;
    /// Reference input u_ref of the QP (17).
    fn u_ref(&self, x: &SVector<f64, N>, w: &Self::Exo) -> f64;
    /// Applied-input set Omega_0 = [u_min, u_max].
    fn input_bounds(&self) -> (f64, f64);
    /// Compensation gain of (10), with g1 k_d = -g2.
    fn k_d(&self, x: &SVector<f64, N>) -> f64;
    /// The applied input of the fallback, when no input is certified at a sample: the model's
    /// safest input, the one that maximises the worst-case h' over the hold (full braking for
    /// the ACC). `None`: the input with the largest certificate psi that the search found.
    fn safest_input(&self, _x: &SVector<f64, N>, _w: &Self::Exo) -> Option<f64> {
        None
    }
    /// Componentwise bound on |w'|, the rate of every exogenous signal (for the ACC, the lead's
    /// strongest acceleration or braking). It enters the hold bounds below.
    fn exo_rate_bound(&self) -> Self::Exo;

    /// The set reachable over a hold, as the model chooses to represent it (a box of the
    /// coordinates h depends on), starting from one sample.
    type Region: Copy + core::fmt::Debug;
    fn region_at(&self, x: &SVector<f64, N>, w: &Self::Exo) -> Self::Region;

    /// One segment of a hold (Theorem 2, (19)-(21)): from anywhere in `start`, for `duration`
    /// seconds, with the applied input in `u`, the disturbance in `d` and the exogenous signals
    /// moving at most at [`ControlAffine::exo_rate_bound`]. Returns a lower bound on h' over the
    /// segment and a region containing every state reached.
    /// It must stay sound where the plant leaves (1) in a way the model declares (standstill).
    fn hold_segment(
        &self,
        start: &Self::Region,
        duration: f64,
        u: Interval,
        d: Interval,
    ) -> HoldSegment<Self::Region>;

    /// [`ControlAffine::hold_segment`] over one window for many inputs (the certificate's
    /// search): what does not depend on the input is computed once, here. The default computes
    /// everything per input.
    fn hold_segments<'a>(
        &'a self,
        start: &'a Self::Region,
        duration: f64,
        d: Interval,
    ) -> impl Fn(Interval) -> HoldSegment<Self::Region> + 'a {
        move |u| self.hold_segment(start, duration, u, d)
    }

    /// [`ControlAffine::hold_segment`] given what the observer forecasts of the disturbance's
    /// rate over the segment, `d'` in `d_rate` (the exosystem's prediction with its certified
    /// error where the disturbance follows it, the whole line where it does not): a model whose
    /// bound pays for d' (a lagging actuator behind a command that compensates d) may use it
    /// where its own parameters are exact (the observer's lumped disturbance is then d itself).
    /// The default ignores it.
    fn hold_segment_given(
        &self,
        start: &Self::Region,
        duration: f64,
        u: Interval,
        d: Interval,
        _d_rate: Interval,
    ) -> HoldSegment<Self::Region> {
        self.hold_segment(start, duration, u, d)
    }

    /// Whether [`ControlAffine::hold_segment_given`] uses the forecast of d' (the controller
    /// forms it only then). The default: no.
    fn uses_rate_forecast(&self) -> bool {
        false
    }

    /// [`ControlAffine::hold_segments`] given the forecast of [`ControlAffine::hold_segment_given`].
    fn hold_segments_given<'a>(
        &'a self,
        start: &'a Self::Region,
        duration: f64,
        d: Interval,
        _d_rate: Interval,
    ) -> impl Fn(Interval) -> HoldSegment<Self::Region> + 'a {
        self.hold_segments(start, duration, d)
    }

    /// How closely the certificate's search finds the boundary of the certified inputs, as a
    /// fraction of the input range; `None`: 2.5e-11 (0.45 mN over the ACC's 18 kN, where psi
    /// is smooth and the secant converges in a few steps). A model whose psi jumps with the
    /// input (a gate in its bound) pays about one evaluation per halving of the bracket there.
    fn boundary_tolerance(&self) -> Option<f64> {
        None
    }

    /// An upper bound on h' at the start of a hold from the sample's state `x` (its
    /// disturbance estimated at `d_hat`) under the applied input `u`, above every hold bound
    /// from the sample's box with d' anywhere in the class: h' of one state of the class there
    /// (d = d_hat, d' = 0). The certificate's search then
    /// skips evaluating an input this shows uncertified (`psi <= it + beta_c h_start < 0`);
    /// every input it returns as certified is evaluated. `None` (the default): no such bound.
    fn hold_rate_above(
        &self,
        _x: &SVector<f64, N>,
        _w: &Self::Exo,
        _d_hat: f64,
        _u: f64,
    ) -> Option<f64> {
        None
    }

    /// The holds between a sample and its window, under inputs already decided (the latency's
    /// and the dead time's commands in flight, `holds` in their order): from anywhere in
    /// `start` with h at least `h_start`, a region containing the state where the window
    /// starts, and a lower bound on h there (rounded down). The default bounds each hold with
    /// [`ControlAffine::hold_segment_given`] and starts the next from its region, one segment
    /// per hold; a model may bound them together at a cost that does not grow with their
    /// number (an actuator lag whose state follows the known commands).
    fn decided_holds(
        &self,
        start: &Self::Region,
        h_start: f64,
        holds: &[DecidedHold],
        d: Interval,
    ) -> (Self::Region, f64) {
        hold_by_hold(self, start, h_start, holds, d)
    }

    /// False when the measured states contradict the model's response to the input the plant
    /// applied over the hold from sample 0 to sample 1 (`applied`; `None` when the controller
    /// does not know it, e.g. the commands in flight before its first sample): for an actuator
    /// with a declared lag, a force that moved faster or slower than the lag allows. The run is
    /// then outside the declared class.
    fn input_response_consistent(
        &self,
        _sample0: (&SVector<f64, N>, &Self::Exo),
        _sample1: (&SVector<f64, N>, &Self::Exo),
        _applied: Option<f64>,
        _dt: f64,
    ) -> bool {
        true
    }

    /// A measured state the model cannot describe (e.g. a force beyond the actuator's
    /// saturation), as a message naming the measurement; the sample is refused.
    fn check_state(&self, _x: &SVector<f64, N>, _w: &Self::Exo) -> Result<(), String> {
        Ok(())
    }

    /// The region at the sample given what the observer knows of the disturbance now, `d` in
    /// `d_now` (the estimate and its certified error bound): a model whose reachable set
    /// depends on the disturbance's present value (e.g. an acceleration through a lagging
    /// actuator) uses it. The default ignores it.
    fn region_given(&self, x: &SVector<f64, N>, w: &Self::Exo, _d_now: Interval) -> Self::Region {
        self.region_at(x, w)
    }

    /// A lower bound on the barrier the certificate keeps, at the sample, given `d` in `d_now`
    /// (see [`ControlAffine::region_given`]). The default is [`ControlAffine::h_lower`].
    fn h_lower_given(&self, x: &SVector<f64, N>, w: &Self::Exo, _d_now: Interval) -> f64 {
        self.h_lower(x, w)
    }

    /// The input the plant's actuator holds before the first sample, for a plant with a dead
    /// time (the commands in flight when the controller starts). `None`: anything in the
    /// input bounds.
    fn resting_input(&self, _x: &SVector<f64, N>) -> Option<f64> {
        None
    }

    /// A bound on how far the disturbance the observer sees moved over the hold from sample 0
    /// to sample 1 beyond the declared class, from the measurements: the part a model lumps
    /// into d when its parameters are only known to an interval (e.g. a mass error times a
    /// measured force change). 0 for a model with exact parameters.
    fn lumped_change_bound(
        &self,
        _sample0: (&SVector<f64, N>, &Self::Exo),
        _sample1: (&SVector<f64, N>, &Self::Exo),
        _dt: f64,
    ) -> f64 {
        0.0
    }

    /// False when two successive measurements of the exogenous signals contradict their declared
    /// rate bound (the signals left the class the certificate assumes).
    fn exo_consistent(&self, _w0: &Self::Exo, _w1: &Self::Exo, _dt: f64) -> bool {
        true
    }

    /// False when the plant may have left the model (1) at any instant of the hold of `dt` from
    /// sample 0 to sample 1 with the input `u` held (for the ACC: held at standstill by its
    /// brakes); the observer then only predicts.
    fn follows_model(
        &self,
        _sample0: (&SVector<f64, N>, &Self::Exo),
        _sample1: (&SVector<f64, N>, &Self::Exo),
        _u: f64,
        _dt: f64,
    ) -> bool {
        true
    }

    /// Componentwise bound on |d^2/dt^2 (f(x(t)) + g1(x(t)) u)| along a hold from `x` with the
    /// input `u` held (what reaches the plant over the hold, after any dead time; `None`: any
    /// input in the bounds), |d| <= d_max, |d'| <= dd_max: the curvature that limits the
    /// observer's quadrature.
    fn drift_curvature_bound(
        &self,
        x: &SVector<f64, N>,
        w: &Self::Exo,
        u: Option<f64>,
        period: f64,
        d_max: f64,
        dd_max: f64,
    ) -> SVector<f64, N>;

    /// When the controller is built (mode 2): whether every hold of `period` from the states
    /// the model declares it operates in (without a declaration, from `start`, the
    /// measurements' start values), under any input and any disturbance within `class`
    /// (`d_max`, `dd_max`), has finite bounds. `Err`: the longest period that has (0 when none
    /// does). The default (hand-written bounds) checks nothing.
    fn hold_bounds_close(
        &self,
        _period: f64,
        _class: (f64, f64),
        _start: (&SVector<f64, N>, &Self::Exo),
    ) -> Result<(), f64> {
        Ok(())
    }

    /// The collision barrier h_c of this model: the same model with `h_c` in place of `h`,
    /// `h <= h_c` everywhere (for the ACC: the braking-distance barrier without its headway
    /// term). When h < 0 (a cut-in, a bad start) the controller certifies h_c >= 0 over the
    /// hold instead of h and restores h through [`ControlAffine::proper_response`]. `None`:
    /// the model has one barrier and falls back to its safest input.
    fn collision_barrier(&self) -> Option<Self>
    where
        Self: Sized,
    {
        None
    }

    /// Outside the safe set (h < 0), the applied inputs of the model's proper response from
    /// the sample `(x, w)` with the disturbance estimate `d_hat`: its upper end the least
    /// intervention that stops the approach to the collision set (with the exogenous signal
    /// held at its value) and restores h at the model's rate; its lower end the most the
    /// controller spends to take up a certificate it does not hold. The controller chooses
    /// inside it (nearest its tracking input) and certifies h or h_c where it can. `None`: any
    /// input.
    /// `last` is the previous sample's exogenous signal and the time since (None at the first
    /// sample and right after a new source): for the ACC, the lead's braking measured.
    fn proper_response(
        &self,
        _x: &SVector<f64, N>,
        _w: &Self::Exo,
        _last: Option<(&Self::Exo, f64)>,
        _d_hat: f64,
        _period: f64,
    ) -> Option<Interval> {
        None
    }

    /// The measurements show a new exogenous source between two samples (for the ACC, a new
    /// lead: the gap or the lead's speed jumped by more than any motion of one lead allows).
    /// The controller then restarts its checks of the exogenous signal instead of counting
    /// the jump against the class.
    fn exo_changed(
        &self,
        _sample0: (&SVector<f64, N>, &Self::Exo),
        _sample1: (&SVector<f64, N>, &Self::Exo),
        _dt: f64,
    ) -> bool {
        false
    }

    /// The measured state is one no barrier value makes safe (for the ACC: a gap <= 0, a
    /// collision or a bad measurement, where h's lead term can still be positive): nothing is
    /// certified there.
    fn collided(&self, _x: &SVector<f64, N>, _w: &Self::Exo) -> bool {
        false
    }

    /// What [`ControlAffine::exo_consistent`] checks, named for a log message.
    fn exo_class_text(&self) -> &'static str {
        "the measured exogenous input moved faster than its declared rate bound"
    }

    /// What the innovation check of the observer checks, named for a log message.
    fn disturbance_class_text(&self) -> &'static str {
        "the measured disturbance integral is inconsistent with the declared disturbance class (its exosystem, d_max, dd_max)"
    }

    /// What [`ControlAffine::input_response_consistent`] checks, named for a log message.
    fn input_response_text(&self) -> &'static str {
        "the plant's response to the applied input is outside its declared class"
    }

    /// A domain error the model's equations raised since the last call (a function's argument
    /// outside its domain), naming the function and the equation. Models without such
    /// functions never raise one.
    fn take_model_error(&self) -> Option<String> {
        None
    }

    /// Lie derivatives of h and V along f, g1, g2.
    fn lie(&self, x: &SVector<f64, N>, w: &Self::Exo) -> LieDerivatives {
        let dh = self.grad_h(x, w);
        let dv = self.grad_clf(x, w);
        let (f, g1, g2) = (self.f(x, w), self.g1(x), self.g2(x));
        LieDerivatives {
            h: self.h(x, w),
            lf_h: dh.dot(&f),
            lg1_h: dh.dot(&g1),
            lg2_h: dh.dot(&g2),
            v: self.clf(x, w),
            lf_v: dv.dot(&f),
            lg1_v: dv.dot(&g1),
        }
    }
}

/// The observer gain function r(x) of (8) and its Jacobian s(x) = dr/dx.
pub trait ObserverGain<const N: usize, const Q: usize> {
    fn r(&self, x: &SVector<f64, N>) -> SVector<f64, Q>;
    fn s(&self, x: &SVector<f64, N>) -> SMatrix<f64, Q, N>;
}

/// One hold before the window under an input already decided ([`ControlAffine::decided_holds`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DecidedHold {
    /// How long it lasts at most (s).
    pub duration: f64,
    /// How long it lasts at least (s): a sample period within the step tolerance where the
    /// controller refuses other steps (a dead time), 0 where a step may be any length.
    pub shortest: f64,
    /// What the plant applies over it.
    pub u: Interval,
    /// Where d' lies over it ([`ControlAffine::hold_segment_given`]).
    pub d_rate: Interval,
}

/// [`ControlAffine::decided_holds`] one [`ControlAffine::hold_segment_given`] per hold, each
/// from the region the one before reached.
pub fn hold_by_hold<const N: usize, M: ControlAffine<N> + ?Sized>(
    model: &M,
    start: &M::Region,
    h_start: f64,
    holds: &[DecidedHold],
    d: Interval,
) -> (M::Region, f64) {
    holds.iter().fold((*start, h_start), |(region, h), hold| {
        let seg = model.hold_segment_given(&region, hold.duration, hold.u, d, hold.d_rate);
        (seg.reached, h_after(h, hold.duration, seg.hdot_min))
    })
}

/// A lower bound on h after `duration` from `h0` with `h' >= hdot_min`: `h0 + duration
/// min(hdot_min, 0)`, rounded down.
pub fn h_after(h0: f64, duration: f64, hdot_min: f64) -> f64 {
    add_down(h0, mul_down(duration, hdot_min.min(0.0)))
}

/// What [`ControlAffine::hold_segment`] returns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HoldSegment<R> {
    /// Lower bound on h' over the segment.
    pub hdot_min: f64,
    /// Every state reached during the segment.
    pub reached: R,
}
