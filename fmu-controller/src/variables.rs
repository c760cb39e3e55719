//! The variable table of `HinfController`.

use fmi_cs::declare::Variables as _;
use fmi_cs::{
    Capabilities, DefaultExperiment, Described, EnumType, FmiVariables, ModelSpec, UnitDef,
};
use std::sync::OnceLock;
use suspension_designs::{Design, Weights, DESIGN_DELAY, MAX_DELAY};

/// Default sample period of the shipped controllers [s].
pub const DEFAULT_SAMPLE_PERIOD: f64 = 1e-3;

/// The variables of `HinfController`, in value-reference order: the one declaration from
/// which its FMI 2.0 and 3.0 model descriptions and its value-reference dispatch come.
/// Appended, never reordered: value references stay those of earlier versions.
#[derive(Debug, Clone, FmiVariables)]
#[fmi(binding = Binding)]
pub struct Variables {
    /// Measured vertical body acceleration at wheel {n} (connect to the plant's sensor.a{n})
    #[variable(name = "a{n}", causality = input, unit = "m/s2", start = 0.0)]
    pub accel: [f64; 4],
    /// Commanded actuator force at wheel {n} (held until the next sample; no direct
    /// feedthrough)
    #[variable(name = "F{n}", causality = output, unit = "N", depends_on = [])]
    pub force: [f64; 4],
    /// Which H-infinity design runs: Passenger (head acceleration of passenger 1),
    /// SeatPosition (seat 1), VehicleCoG (body CoG), Occupants (the heads of both front
    /// passengers)
    #[variable(causality = parameter, enumeration = "ControllerDesign", start = 1)]
    pub design: i32,
    /// Sample period of the discrete controller: it samples its inputs at t0 + k*sample_period
    /// (t0 the start time) on any communication grid, holding its forces between the instants.
    /// Another value than the shipped 0.001 s makes the FMU synthesize its controller at
    /// initialization
    #[variable(causality = parameter, unit = "s", start = DEFAULT_SAMPLE_PERIOD, check = positive)]
    pub sample_period: f64,
    /// Saturation of each commanded force to +-force_limit; 0 = no limit
    #[variable(causality = parameter, unit = "N", start = 0.0, check = limit_or_off)]
    pub force_limit: f64,
    /// With force_limit > 0 and an open-loop unstable controller (the Passenger design):
    /// model-recovery anti-windup, the controller reads its measurements minus the response
    /// of a plant model (the vehicle at its default parameters) to the clipping error F - v,
    /// v the unlimited command, and so runs the unconstrained loop; stable controllers are
    /// clipped as they are. false = plain clipping for every design (the saturated Passenger
    /// loop then falls into a limit cycle)
    #[variable(causality = parameter, start = true)]
    pub anti_windup: bool,
    #[variable(
        causality = parameter,
        start = DESIGN_DELAY as i32,
        min = 0,
        max = MAX_DELAY as i32,
        check = delay_in_range,
        description = format!("Samples between the controller's reading of its inputs and the first sample period its new forces act on, in the loop the master closes: 1 for a Jacobi master (every output read, every input set, then each FMU stepped; the shipped robust controllers, which also tolerate 0 and 2), 0 for a sequential master (plant first with its new outputs handed to the controller, or controller first), 2 or more with a rig's latency. Another value than {DESIGN_DELAY} (up to {MAX_DELAY}) makes the FMU synthesize a controller for that loop at initialization")
    )]
    pub loop_delay: i32,
}

fn positive(v: f64) -> Result<(), String> {
    if v > 0.0 {
        Ok(())
    } else {
        Err("must be > 0".into())
    }
}

fn limit_or_off(v: f64) -> Result<(), String> {
    if v >= 0.0 {
        Ok(())
    } else {
        Err("must be >= 0 (0 = off)".into())
    }
}

fn delay_in_range(v: i32) -> Result<(), String> {
    if (0..=MAX_DELAY as i32).contains(&v) {
        Ok(())
    } else {
        Err(format!("must be a number of samples from 0 to {MAX_DELAY}"))
    }
}

fn build() -> ModelSpec<Binding> {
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
        Variables::declare(),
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
