//! Outside the safe set: what a follower does when its lead is closer than h allows (a cut-in, a
//! bad start, a lead that braked harder than its class), and how it tells a new lead from one
//! that moved. Both ACC models use it; the controller certifies the collision barrier h_c on
//! top of it (the barrier without its headway term).
//!
//! The proper response, after Responsibility-Sensitive Safety (brake at least what the safe
//! distance needs, at most the car's limit), is the largest acceleration `a` with
//! - **the closing stopped**: with the lead at its present speed, closing at `dv = v - v_l > 0`
//!   on a gap `z - d_0`, the constant deceleration that stops the closing at d_0 after a
//!   reaction time `t_r` is `dv^2 / (2 (z - d_0 - dv t_r))`; the response brakes
//!   [`CLOSING_MARGIN`] times that. Re-planned at every sample, the needed deceleration then
//!   falls along the way, so the peak is at the start. A lead measured braking at `b_l`
//!   (between the last two samples) is assumed to go on to a standstill: the follower then
//!   stops within the gap plus the lead's stopping distance, `v^2 / (2 (z - d_0 + v_l^2 / (2
//!   b_l) - v t_r))`, also with the margin;
//! - **h restored at a rate**: `h' >= rate` with the lead at its present speed,
//!   `h' = (v_l - v) + dh/dv a`, while that needs at most `a_comfort` (or the closing's
//!   deceleration, when larger): h comes back at `rate` where a gentle deceleration does it,
//!   more slowly where it would not. The follower then drives slower than the lead until h is
//!   certified again.
//!
//! The response is an interval of accelerations: from the largest above down to what the
//! follower may spend to take up a certificate it does not hold (right after a new lead):
//! `a_comfort`, or the closing's deceleration when larger.

/// How much harder than the constant deceleration that just stops the closing the response
/// brakes: the margin that makes the needed deceleration fall along the way.
pub const CLOSING_MARGIN: f64 = 1.25;

/// A gap jump (m) beyond what the speeds explain, or a lead-speed jump (m/s) beyond what the
/// lead's rate bound allows, that marks a new lead rather than a motion of the same one.
pub const NEW_LEAD_GAP: f64 = 0.5;
pub const NEW_LEAD_SPEED: f64 = 0.5;

/// The follower's response rates (rows `h_restore_rate`, `a_comfort`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Response {
    /// Rate h is restored at while h < 0 (m/s).
    pub rate: f64,
    /// Largest deceleration spent on restoring h beyond what the closing needs (m/s2).
    pub a_comfort: f64,
}

/// The follower as the response sees it at one sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Approach {
    pub v: f64,
    pub v_l: f64,
    /// Gap beyond the standstill gap, z - d_0.
    pub free_gap: f64,
    /// dh/dv at the sample (< 0 where h falls with the speed).
    pub dh_dv: f64,
    /// Time before a command changes the acceleration (a sample, a lag, a dead time).
    pub reaction: f64,
    /// The lead's deceleration measured over the last hold (0 when it did not brake, or is new).
    pub lead_braking: f64,
}

impl Response {
    /// The response's accelerations (module docs): the hardest the follower spends to take
    /// up a certificate, and the largest.
    pub fn accelerations(&self, a: &Approach) -> (f64, f64) {
        let closing = a.v - a.v_l;
        let closing_decel = if closing > 0.0 {
            let free = a.free_gap - closing * a.reaction;
            if free <= 0.0 {
                return (f64::NEG_INFINITY, f64::NEG_INFINITY);
            }
            CLOSING_MARGIN * closing * closing / (2.0 * free)
        } else {
            0.0
        };
        let stopping_decel = if a.lead_braking > 0.0 && a.v > 0.0 {
            let room = a.free_gap + a.v_l * a.v_l / (2.0 * a.lead_braking) - a.v * a.reaction;
            if room <= 0.0 {
                return (f64::NEG_INFINITY, f64::NEG_INFINITY);
            }
            CLOSING_MARGIN * a.v * a.v / (2.0 * room)
        } else {
            0.0
        };
        let closing_decel = closing_decel.max(stopping_decel);
        // h' = (v_l - v) + dh/dv a >= rate, dh/dv < 0: a <= (rate + closing) / dh_dv.
        let restoring_decel = if a.dh_dv < 0.0 {
            ((self.rate + closing) / -a.dh_dv).min(self.a_comfort.max(closing_decel))
        } else {
            f64::NEG_INFINITY
        };
        let decel = closing_decel.max(restoring_decel);
        (-decel.max(self.a_comfort), -decel)
    }

    /// The response as applied inputs: `force(a)` of each acceleration, within `[lo, hi]`.
    pub fn inputs(
        &self,
        a: &Approach,
        force: impl Fn(f64) -> f64,
        (lo, hi): (f64, f64),
    ) -> crate::interval::Interval {
        let (hardest, largest) = self.accelerations(a);
        let input = |acc: f64| {
            let f = force(acc);
            if f.is_nan() { lo } else { f.clamp(lo, hi) }
        };
        crate::interval::Interval::new(input(hardest), input(largest))
    }
}

/// The lead's deceleration between the last sample (`last`: its speed, the time since) and
/// now; 0 when it did not brake or there is no last sample of the same lead.
pub fn lead_braking(v_l: f64, last: Option<(&f64, f64)>) -> f64 {
    match last {
        Some((v_l0, dt)) if dt > 0.0 => ((v_l0 - v_l) / dt).max(0.0),
        _ => 0.0,
    }
}

/// Whether two successive samples show a new lead: the gap moved by more than
/// [`NEW_LEAD_GAP`] beyond what the two cars' speeds explain (their accelerations bounded by
/// `accel_bound` together), or the lead's speed by more than [`NEW_LEAD_SPEED`] beyond its
/// rate bound.
pub fn new_lead(
    (v0, z0, v_l0): (f64, f64, f64),
    (v1, z1, v_l1): (f64, f64, f64),
    dt: f64,
    (a_lead_max, accel_bound): (f64, f64),
) -> bool {
    // z' = v_l - v: the trapezoid of the sampled speeds is within (a_l + a) dt^2 / 4 of it.
    let explained = dt * ((v_l0 + v_l1) - (v0 + v1)) / 2.0;
    let gap_jump = (z1 - z0 - explained).abs() - (a_lead_max + accel_bound) * dt * dt / 4.0;
    let speed_jump = (v_l1 - v_l0).abs() - a_lead_max * dt;
    gap_jump > NEW_LEAD_GAP * (1.0 + 1e-9 * z1.abs()) || speed_jump > NEW_LEAD_SPEED
}

#[cfg(test)]
mod tests {
    use super::*;

    impl Response {
        /// The largest acceleration of the response; `-inf` when the gap is already gone.
        fn acceleration(&self, a: &Approach) -> f64 {
            self.accelerations(a).1
        }
    }

    const RESPONSE: Response = Response {
        rate: 1.0,
        a_comfort: 2.0,
    };

    fn approach(v: f64, v_l: f64, free_gap: f64) -> Approach {
        Approach {
            v,
            v_l,
            free_gap,
            dh_dv: -(1.8 + v / 8.0),
            reaction: 0.01,
            lead_braking: 0.0,
        }
    }

    #[test]
    fn the_closing_deceleration_is_the_margin_times_what_stops_it_at_the_standstill_gap() {
        // 10 m/s closing on 38 m: 100 / 76 m/s2 to stop it, with the reaction distance.
        let a = approach(33.0, 23.0, 38.0);
        let need = 100.0 / (2.0 * (38.0 - 10.0 * 0.01));
        let decel = -RESPONSE.acceleration(&a);
        assert!(
            decel >= CLOSING_MARGIN * need * (1.0 - 1e-12),
            "{decel} {need}"
        );
        // Restoring h at 1 m/s would need (1 + 10) / (1.8 + 33/8) = 1.86 m/s2 <= a_comfort.
        assert!((decel - 11.0 / (1.8 + 33.0 / 8.0)).abs() < 1e-9, "{decel}");
    }

    #[test]
    fn restoring_h_spends_at_most_the_comfortable_deceleration() {
        // A stopped car 40 m ahead of a follower at 10 m/s: h' >= 1 would need
        // 11 / (1.8 + 1.25) = 3.6 m/s2; the closing needs 1.25 * 100 / 76 = 1.64.
        let a = approach(10.0, 0.0, 38.0);
        let decel = -RESPONSE.acceleration(&a);
        assert!((decel - 2.0).abs() < 1e-12, "{decel}");
        // Same speed: no closing, h restored at 1 m/s by a gentle deceleration.
        let same = approach(33.0, 33.0, 8.0);
        let decel = -RESPONSE.acceleration(&same);
        assert!((decel - 1.0 / (1.8 + 33.0 / 8.0)).abs() < 1e-12, "{decel}");
        // A gap already eaten by the reaction: full braking.
        assert_eq!(
            RESPONSE.acceleration(&approach(30.0, 0.0, 0.2)),
            f64::NEG_INFINITY
        );
    }

    #[test]
    fn a_braking_lead_is_assumed_to_stop() {
        // 30 m/s behind a lead at 20 m/s braking at 12 m/s2, 30 m: it stops in 16.7 m, the
        // follower needs 900 / (2 (28 + 16.7 - 0.3)) = 10.1 m/s2 (the margin on top).
        let mut a = approach(30.0, 20.0, 28.0);
        a.lead_braking = 12.0;
        let decel = -RESPONSE.acceleration(&a);
        let need = 900.0 / (2.0 * (28.0 + 400.0 / 24.0 - 0.3));
        assert!(
            (decel - CLOSING_MARGIN * need).abs() < 1e-9,
            "{decel} {need}"
        );
    }

    #[test]
    fn a_new_lead_is_a_jump_no_motion_explains() {
        let bounds = (9.0, 20.0);
        // The same lead at 0.01 s: the gap follows the speeds.
        assert!(!new_lead(
            (20.0, 50.0, 14.0),
            (20.0, 49.94, 14.0),
            0.01,
            bounds
        ));
        // A car cutting in 20 m ahead at the same speed.
        assert!(new_lead(
            (20.0, 50.0, 14.0),
            (20.0, 30.0, 14.0),
            0.01,
            bounds
        ));
        // A lead that leaves: the next one 80 m further.
        assert!(new_lead(
            (20.0, 50.0, 14.0),
            (20.0, 130.0, 25.0),
            0.01,
            bounds
        ));
        // A lead braking at 12 m/s2 (harder than its class) is the same lead.
        assert!(!new_lead(
            (20.0, 50.0, 14.0),
            (20.0, 49.94, 13.88),
            0.01,
            bounds
        ));
    }
}
