//! The plant FMU of any [`PlantSetup`]: the input u in, the plant's outputs after each step.

use dobscc::setup::PlantSetup;

use super::{input, model_info, output, parameter};
use fmu_core::{FmuModel, Kind, Log, ModelInfo, Variable};

/// The plant FMU of `P`.
#[derive(Clone)]
pub struct PlantFmu<P: PlantSetup> {
    pub params: P::Params,
    pub u: f64,
    plant: P,
    initialized: bool,
}

impl<P: PlantSetup> FmuModel for PlantFmu<P> {
    fn info() -> ModelInfo {
        model_info(P::INFO, ModelInfo::LOG_CATEGORIES, None)
    }

    fn variables() -> Vec<Variable<Self>> {
        let defaults = P::Params::default();
        let spec = P::INPUT;
        let mut u = input(
            spec.name,
            spec.unit,
            spec.description,
            spec.start,
            |m: &Self| m.u,
            |m: &mut Self, x| m.u = x,
        );
        (u.min, u.max) = (Some(spec.min), Some(spec.max));
        let mut vars = vec![u];
        let (late, early): (Vec<_>, Vec<_>) =
            P::outputs().into_iter().partition(|o| o.after_parameters);
        let out_var = |o: dobscc::setup::PlantOutput<P>| {
            output(
                o.name,
                Kind::Real,
                o.unit,
                o.description,
                Vec::new(),
                move |m: &Self| (o.get)(&m.plant),
            )
        };
        vars.extend(early.into_iter().map(out_var));
        let param = |spec| {
            parameter(
                spec,
                &defaults,
                |m: &Self| &m.params,
                |m| &mut m.params,
                |_| {},
            )
        };
        vars.extend(P::params().iter().filter(|p| !p.after_inputs).map(param));
        vars.extend(late.into_iter().map(out_var));
        vars.extend(P::params().iter().filter(|p| p.after_inputs).map(param));
        vars
    }

    fn new() -> Self {
        let params = P::Params::default();
        Self {
            params,
            u: P::INPUT.start,
            plant: P::start(&params, 0.0),
            initialized: false,
        }
    }

    fn validate(&self) -> Result<(), String> {
        Ok(P::validate(&self.params)?)
    }

    fn update(&mut self, time: f64, _log: &dyn Log) -> Result<(), String> {
        if !self.initialized {
            self.plant = P::start(&self.params, time);
        }
        Ok(())
    }

    fn exit_initialization(&mut self, time: f64, _log: &dyn Log) -> Result<(), String> {
        self.plant = P::start(&self.params, time);
        self.initialized = true;
        Ok(())
    }

    fn do_step(&mut self, time: f64, step: f64, log: &dyn Log) -> Result<(), String> {
        self.plant.advance(time, step, self.u)?;
        if let Some(note) = self.plant.after_step() {
            log.debug(&note);
        }
        Ok(())
    }

    fn save(&self, out: &mut Vec<f64>) {
        out.extend(P::params().iter().map(|p| (p.get)(&self.params)));
        out.extend([self.u, self.initialized as u8 as f64]);
        self.plant.save(out);
    }

    fn load(&mut self, data: &[f64]) -> Result<(), String> {
        let name = P::INFO.name;
        let n = P::params().len();
        if data.len() < n + 2 {
            return Err(format!("serialized {name} state too short"));
        }
        let mut params = P::Params::default();
        for (spec, v) in P::params().iter().zip(&data[..n]) {
            spec.check(*v)?;
            (spec.set)(&mut params, *v);
        }
        P::validate(&params)?;
        let (u, flag) = (data[n], data[n + 1]);
        let spec = P::INPUT;
        if !(spec.min <= u && u <= spec.max) || !(flag == 0.0 || flag == 1.0) {
            return Err(format!(
                "serialized {name} state: input or flag out of range"
            ));
        }
        let mut plant = P::start(&params, 0.0);
        plant.load(&data[n + 2..])?;
        *self = Self {
            params,
            u,
            plant,
            initialized: flag != 0.0,
        };
        Ok(())
    }
}
