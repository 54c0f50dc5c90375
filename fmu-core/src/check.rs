//! What a model must satisfy before it is packaged or instantiated, checked when it is
//! registered: each failure is one line naming the model and the variable.

use crate::{Causality, FmuModel, Variable, units};

/// Most output points a default experiment may ask for: fmpy and other masters coarsen the
/// output grid (the communication step) of a longer one, which a sampled controller would then
/// refuse.
pub const MAX_DEFAULT_POINTS: f64 = 1000.0;

/// Every problem of model `M`'s table and default experiment; empty when it may be packaged.
pub fn problems<M: FmuModel>() -> Vec<String> {
    let info = M::info();
    let vars = M::variables();
    let name = info.model_name;
    let mut out = Vec::new();
    for (i, v) in vars.iter().enumerate() {
        if v.name == "time" {
            out.push(format!(
                "{name}: variable 'time' (value reference {i}) takes the name of the independent variable FMI 3.0 declares; rename it"
            ));
        }
        if let Some(first) = vars[..i].iter().position(|w| w.name == v.name) {
            out.push(format!(
                "{name}: variable '{}' is declared twice (value references {first} and {i}); names must be unique",
                v.name
            ));
        }
        out.extend(
            variable_problems(v)
                .into_iter()
                .map(|p| format!("{name}: {p}")),
        );
    }
    let (start, stop, step) = (info.default_start, info.default_stop, info.default_step);
    if !(stop > start && step > 0.0 && step.is_finite() && stop.is_finite()) {
        out.push(format!(
            "{name}: DefaultExperiment start {start} s, stop {stop} s, step {step} s is not a run"
        ));
    } else if let Some(max) = info.max_step {
        if step > max * (1.0 + 1e-12) {
            out.push(format!(
                "{name}: DefaultExperiment stepSize {step} s is longer than the {max} s step the model accepts"
            ));
        } else if (stop - start) / step > MAX_DEFAULT_POINTS * (1.0 + 1e-12) {
            out.push(format!(
                "{name}: DefaultExperiment of {} steps of {step} s: masters coarsen a grid of more than {MAX_DEFAULT_POINTS} points beyond the {max} s step the model accepts (shorten stopTime)",
                ((stop - start) / step).round()
            ));
        }
    }
    out
}

fn variable_problems<M>(v: &Variable<M>) -> Vec<String> {
    let mut out = Vec::new();
    let var = &v.name;
    if units::exponents(v.unit).is_none() {
        out.push(format!(
            "unit '{}' of {var} is not a unit symbol (factors of {} or N, J, W, Pa, Hz, V, g with integer powers, joined by '.', one '/', parentheses for a power of a product: 'N.m', 'm/s2', '1/(N.m)2', '1')",
            v.unit,
            units::BASE.join(", ")
        ));
    }
    if v.description.trim().is_empty() {
        out.push(format!("{var} has no description"));
    }
    if let (Some(lo), Some(hi)) = (v.min, v.max)
        && lo > hi
    {
        out.push(format!("{var}: min {lo} > max {hi}"));
    }
    if let Some(s) = v.start {
        if !s.is_finite() {
            out.push(format!("{var}: start {s} is not finite"));
        }
        if v.min.is_some_and(|lo| s < lo) || v.max.is_some_and(|hi| s > hi) {
            out.push(format!(
                "{var}: start {s} is outside its range [{}, {}]",
                v.min.map_or("-inf".into(), |x| x.to_string()),
                v.max.map_or("inf".into(), |x| x.to_string())
            ));
        }
        if let Some(check) = &v.check
            && let Err(e) = check(s)
        {
            out.push(format!("{var}: start refused: {e}"));
        }
    }
    if v.causality == Causality::Output && v.set.is_some() {
        out.push(format!("{var}: an output cannot be settable"));
    }
    out
}

/// [`problems`] as one result: the first problem, and how many more there are.
pub fn check<M: FmuModel>() -> Result<(), String> {
    let p = problems::<M>();
    match p.len() {
        0 => Ok(()),
        1 => Err(p[0].clone()),
        n => Err(format!("{} (and {} more problems)", p[0], n - 1)),
    }
}

/// One code per value reference: type (`R`eal, `I`nteger) then causality (`p`arameter,
/// `i`nput, `o`utput, `l`ocal), e.g. "RiRoIp" (for test drivers such as the fuzzer).
pub fn signature<M: FmuModel>() -> String {
    M::variables()
        .iter()
        .map(|v| {
            let t = if v.kind == crate::Kind::Real {
                'R'
            } else {
                'I'
            };
            let c = match v.causality {
                crate::Causality::Parameter => 'p',
                crate::Causality::Input => 'i',
                crate::Causality::Output => 'o',
                crate::Causality::Local => 'l',
            };
            format!("{t}{c}")
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Kind, Log, ModelInfo, Variability};

    #[derive(Clone)]
    struct Bad;

    fn var(name: &str, unit: &'static str, start: f64, (min, max): (f64, f64)) -> Variable<Bad> {
        Variable {
            meta: crate::VariableMeta {
                name: name.into(),
                kind: Kind::Real,
                causality: Causality::Parameter,
                variability: Variability::Fixed,
                unit,
                description: "a parameter".into(),
                min: Some(min),
                max: Some(max),
                start: Some(start),
                depends_on: Vec::new(),
            },
            get: Box::new(|_| 0.0),
            set: Some(Box::new(|_, _| {})),
            check: None,
        }
    }

    impl FmuModel for Bad {
        fn info() -> ModelInfo {
            ModelInfo {
                max_step: Some(0.01),
                ..ModelInfo::new("Bad", "a model with every mistake", "0", (100.0, 0.01))
            }
        }
        fn variables() -> Vec<Variable<Self>> {
            vec![
                var("h", "m", 1.0, (0.0, 2.0)),
                var("k", "m2.5/s", 1.0, (0.0, 2.0)),
                var("h", "m", 1.0, (0.0, 2.0)),
                var("x0", "m", 5.0, (0.0, 2.0)),
            ]
        }
        fn new() -> Self {
            Bad
        }
        fn do_step(&mut self, _: f64, _: f64, _: &dyn Log) -> Result<(), String> {
            Ok(())
        }
        fn save(&self, _: &mut Vec<f64>) {}
        fn load(&mut self, _: &[f64]) -> Result<(), String> {
            Ok(())
        }
    }

    #[test]
    fn every_mistake_is_one_line_naming_the_model_and_the_variable() {
        let p = problems::<Bad>();
        let has = |needle: &str| p.iter().any(|l| l.contains(needle) && !l.contains('\n'));
        assert!(has("Bad: variable 'h' is declared twice"), "{p:?}");
        assert!(has("Bad: unit 'm2.5/s' of k is not a unit symbol"), "{p:?}");
        assert!(has("Bad: x0: start 5 is outside its range [0, 2]"), "{p:?}");
        assert!(has("Bad: DefaultExperiment of 10000 steps"), "{p:?}");
        assert_eq!(p.len(), 4, "{p:?}");
        assert!(
            check::<Bad>()
                .unwrap_err()
                .contains("(and 3 more problems)")
        );
    }
}
