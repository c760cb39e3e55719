//! The variable table of `HinfController`.

use fmi_cs::spec::{Causality, Initial, Kind, Variability};
use fmi_cs::{Capabilities, DefaultExperiment, Described, EnumType, ModelSpec, UnitDef, Variable};
use std::sync::OnceLock;
use suspension_designs::{Design, Weights, DESIGN_DELAY, MAX_DELAY};

/// What a value reference means to the controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Binding {
    /// Measured body acceleration a{i+1}.
    Input(usize),
    /// Commanded force F{i+1}.
    Output(usize),
    Design,
    SamplePeriod,
    ForceLimit,
    AntiWindup,
    LoopDelay,
}

/// Default sample period of the shipped controllers [s].
pub const DEFAULT_SAMPLE_PERIOD: f64 = 1e-3;

fn build() -> ModelSpec<Binding> {
    let mut v: Vec<Variable<Binding>> = Vec::new();
    for i in 0..4 {
        v.push(Variable::real_input(
            &format!("a{}", i + 1),
            "m/s2",
            0.0,
            &format!("Measured vertical body acceleration at wheel {} (connect to the plant's sensor.a{})", i + 1, i + 1),
            Binding::Input(i),
        ));
    }
    for i in 0..4 {
        v.push(Variable::real_output(
            &format!("F{}", i + 1),
            "N",
            &format!("Commanded actuator force at wheel {} (held until the next sample; no direct feedthrough)", i + 1),
            vec![],
            Binding::Output(i),
        ));
    }
    v.push(Variable {
        name: "design".into(),
        description: "Which H-infinity design runs: Passenger (head acceleration of passenger 1), SeatPosition (seat 1), VehicleCoG (body CoG), Occupants (the heads of both front passengers)".into(),
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        kind: Kind::Enumeration { type_name: "ControllerDesign".into(), start: Some(1) },
        dependencies: None,
        derivative_of: None,
        binding: Binding::Design,
    });
    v.push(Variable::real_parameter(
        "sample_period",
        "s",
        DEFAULT_SAMPLE_PERIOD,
        "Sample period of the discrete controller; communication steps must be whole multiples. Another value than the shipped 0.001 s makes the FMU synthesize its controller at initialization",
        Binding::SamplePeriod,
    ));
    v.push(Variable::real_parameter(
        "force_limit",
        "N",
        0.0,
        "Saturation of each commanded force to +-force_limit; 0 = no limit",
        Binding::ForceLimit,
    ));
    v.push(Variable {
        name: "anti_windup".into(),
        description: "With force_limit > 0 and an open-loop unstable controller (the Passenger design): model-recovery anti-windup, the controller reads its measurements minus the response of a plant model (the vehicle at its default parameters) to the clipping error F - v, v the unlimited command, and so runs the unconstrained loop; stable controllers are clipped as they are. false = plain clipping for every design (the saturated Passenger loop then falls into a limit cycle)".into(),
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        kind: Kind::Boolean { start: Some(true) },
        dependencies: None,
        derivative_of: None,
        binding: Binding::AntiWindup,
    });
    // appended after the older variables: value references stay those of earlier versions
    v.push(Variable {
        name: "loop_delay".into(),
        description: format!("Samples between the controller's reading of its inputs and the first sample period its new forces act on, in the loop the master closes: 1 for a Jacobi master (every output read, every input set, then each FMU stepped; the shipped robust controllers, which also tolerate 0 and 2), 0 for a sequential master (plant first with its new outputs handed to the controller, or controller first), 2 or more with a rig's latency. Another value than {DESIGN_DELAY} (up to {MAX_DELAY}) makes the FMU synthesize a controller for that loop at initialization"),
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        kind: Kind::Integer { start: Some(DESIGN_DELAY as i32), min: Some(0), max: Some(MAX_DELAY as i32) },
        dependencies: None,
        derivative_of: None,
        binding: Binding::LoopDelay,
    });
    ModelSpec::new(
        "HinfController",
        "HinfController",
        "Discrete-time H-infinity active-suspension controllers of Suzuki & Takahashi's three designs and an Occupants design (both front heads), synthesized for the sampled co-simulation loop",
        env!("CARGO_PKG_VERSION"),
        Capabilities {
            model_exchange: true,
            can_handle_variable_communication_step_size: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivative: true,
        },
        Some(DefaultExperiment { start_time: 0.0, stop_time: 10.0, step_size: DEFAULT_SAMPLE_PERIOD, tolerance: None }),
        vec![UnitDef::new("m/s2", [0, 1, -2, 0, 0, 0, 0, 0]), UnitDef::new("N", [1, 1, -2, 0, 0, 0, 0, 0]), UnitDef::new("s", [0, 0, 1, 0, 0, 0, 0, 0])],
        vec![EnumType {
            name: "ControllerDesign".into(),
            items: Design::ALL.iter().map(|d| (d.fmu_name().to_string(), format!("z1 = {}", d.z1_label(&Weights::default())))).collect(),
        }],
        v,
    )
}

/// The variable table with its generated XML (built once per process).
pub fn spec() -> &'static Described<Binding> {
    static SPEC: OnceLock<Described<Binding>> = OnceLock::new();
    SPEC.get_or_init(|| Described::new(build()))
}

/// The design of enumeration value `v` (1-based).
pub fn design_of(v: i32) -> Option<Design> {
    usize::try_from(v - 1)
        .ok()
        .and_then(|i| Design::ALL.get(i).copied())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Masters, SSP files and rigs keep value references: a new variable gets the next one,
    /// the existing ones never move.
    #[test]
    fn value_references_are_stable() {
        let names = [
            "a1",
            "a2",
            "a3",
            "a4",
            "F1",
            "F2",
            "F3",
            "F4",
            "design",
            "sample_period",
            "force_limit",
            "anti_windup",
            "loop_delay",
        ];
        for (vr, name) in names.iter().enumerate() {
            assert_eq!(spec().vr(name), Some(vr as u32), "{name}");
        }
    }
}
