//! AccVehicle: the ACC plant as an FMU. Input u; outputs the state, the true disturbance, h and
//! h_min, the minimum of h over the last communication step from the RK4 sub-step points.

use dobscc::model::acc::{P, V, Z};
use dobscc::params::{AccVehicleParams, VEHICLE_PARAMS};
use dobscc::sim::AccVehicle as Plant;

use super::{input, output, parameter};
use crate::fmi2::{Ctx, FmuModel, Kind, ModelInfo, Variable};

/// Largest |u| accepted (N): far beyond any vehicle, small enough to stay in the numeric range.
const U_LIMIT: f64 = 1e8;

static INFO: ModelInfo = ModelInfo {
    model_name: "AccVehicle",
    identifier: "AccVehicle",
    description: "Follower vehicle of adaptive cruise control with a lead vehicle and a road/aerodynamic disturbance, integrated with RK4 sub-steps",
    version: env!("CARGO_PKG_VERSION"),
    default_start: 0.0,
    default_stop: 20.0,
    default_step: 0.01,
};

#[derive(Clone)]
pub struct AccVehicle {
    pub params: AccVehicleParams,
    pub u: f64,
    plant: Plant,
    initialized: bool,
    time: f64,
    h_min: f64,
}

impl AccVehicle {
    fn plant_at_start(&mut self) {
        self.plant = Plant::new(self.params);
    }
}

impl FmuModel for AccVehicle {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn variables() -> Vec<Variable<Self>> {
        let d = AccVehicleParams::default();
        let mut vars = vec![
            {
                let mut u = input(
                    "u",
                    "N",
                    "Wheel force applied to the follower",
                    0.0,
                    |m: &Self| m.u,
                    |m, x| m.u = x,
                );
                (u.min, u.max) = (Some(-U_LIMIT), Some(U_LIMIT));
                u
            },
            output(
                "p",
                Kind::Real,
                "m",
                "Follower position",
                &[],
                |m: &Self| m.plant.x[P],
            ),
            output("v", Kind::Real, "m/s", "Follower speed", &[], |m: &Self| {
                m.plant.x[V]
            }),
            output(
                "z",
                Kind::Real,
                "m",
                "Gap to the lead vehicle",
                &[],
                |m: &Self| m.plant.x[Z],
            ),
            output(
                "v_l",
                Kind::Real,
                "m/s",
                "Lead vehicle speed",
                &[],
                |m: &Self| m.plant.lead_speed(m.time),
            ),
            output(
                "dtheta",
                Kind::Real,
                "kg",
                "True disturbance dtheta (force g dtheta on the follower)",
                &[],
                |m: &Self| m.plant.disturbance(m.time),
            ),
            output(
                "h",
                Kind::Real,
                "m",
                "Safety function h (formula chosen by barrier)",
                &[],
                |m: &Self| m.plant.h(m.time),
            ),
            output(
                "h_min",
                Kind::Real,
                "m",
                "Minimum of h over the last communication step (RK4 sub-step points)",
                &[],
                |m: &Self| m.h_min,
            ),
        ];
        for spec in VEHICLE_PARAMS {
            vars.push(parameter(
                spec,
                &d,
                |m: &Self| &m.params,
                |m| &mut m.params,
                |_| {},
            ));
        }
        vars
    }

    fn new() -> Self {
        let params = AccVehicleParams::default();
        let plant = Plant::new(params);
        let h_min = plant.h(0.0);
        Self {
            params,
            u: 0.0,
            plant,
            initialized: false,
            time: 0.0,
            h_min,
        }
    }

    fn validate(&self) -> Result<(), String> {
        self.params.validate()
    }

    fn tunables_changed(&mut self, _ctx: &mut Ctx) -> Result<(), String> {
        Ok(())
    }

    fn update(&mut self, time: f64, _ctx: &mut Ctx) -> Result<(), String> {
        if !self.initialized {
            self.plant_at_start();
            self.time = time;
            self.h_min = self.plant.h(time);
        }
        Ok(())
    }

    fn exit_initialization(&mut self, time: f64, _ctx: &mut Ctx) -> Result<(), String> {
        self.plant_at_start();
        self.time = time;
        self.h_min = self.plant.h(time);
        self.initialized = true;
        Ok(())
    }

    fn do_step(&mut self, time: f64, step: f64, ctx: &mut Ctx) -> Result<(), String> {
        let report = self.plant.advance(time, step, self.u)?;
        let (h_min, t_min) = (report.h_min, report.t_h_min);
        self.h_min = h_min;
        self.time = time + step;
        if h_min < 0.0 {
            ctx.debug(&format!(
                "h = {h_min:.6} m < 0 at t = {t_min}: outside the safe set"
            ));
        }
        Ok(())
    }

    fn save(&self, out: &mut Vec<f64>) {
        out.extend(VEHICLE_PARAMS.iter().map(|p| (p.get)(&self.params)));
        let x = self.plant.x;
        out.extend([
            self.u,
            self.initialized as u8 as f64,
            self.time,
            self.h_min,
            x[P],
            x[V],
            x[Z],
        ]);
    }

    fn load(&mut self, data: &[f64]) -> Result<(), String> {
        let n = VEHICLE_PARAMS.len();
        if data.len() != n + 7 {
            return Err("serialized AccVehicle state has the wrong length".into());
        }
        let mut params = AccVehicleParams::default();
        for (spec, v) in VEHICLE_PARAMS.iter().zip(&data[..n]) {
            spec.check(*v)?;
            (spec.set)(&mut params, *v);
        }
        params.validate()?;
        let r = &data[n..];
        if r.iter().any(|v| !v.is_finite()) {
            return Err("serialized AccVehicle state holds non-finite numbers".into());
        }
        if !(r[0].abs() <= U_LIMIT) || !(r[1] == 0.0 || r[1] == 1.0) {
            return Err("serialized AccVehicle state: input or flag out of range".into());
        }
        if !(0.0..=dobscc::sim::MAX_SPEED).contains(&r[5]) || r[4].abs() > 1e12 || r[6].abs() > 1e12
        {
            return Err("serialized AccVehicle state: vehicle state out of range".into());
        }
        let mut plant = Plant::new(params);
        plant.x = dobscc::nalgebra::Vector3::new(r[4], r[5], r[6]);
        *self = Self {
            params,
            u: r[0],
            plant,
            initialized: r[1] != 0.0,
            time: r[2],
            h_min: r[3],
        };
        Ok(())
    }
}
