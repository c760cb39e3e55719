//! The `causality` attribute of FMI 3.0 and the standard's tables over causality and
//! variability (FMI 3.0.1 section 2.4.7.4: which combinations are allowed, the default
//! `variability` and the allowed and default values of `initial`). The variable types use the
//! defaults, the validation the whole tables.

use serde::{Deserialize, Serialize};

use crate::{Initial, Variability};

/// `causality` attribute (default `local`): FMI 2.0's values plus `structuralParameter`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Causality {
    StructuralParameter,
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    #[default]
    Local,
    Independent,
}

impl Causality {
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::StructuralParameter => "structuralParameter",
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        }
    }

    /// `parameter`, `calculatedParameter` or `structuralParameter`.
    pub fn is_parameter_like(self) -> bool {
        matches!(
            self,
            Causality::Parameter | Causality::CalculatedParameter | Causality::StructuralParameter
        )
    }
}

impl From<crate::Causality> for Causality {
    /// The FMI 2.0 causality of the same name.
    fn from(c: crate::Causality) -> Self {
        match c {
            crate::Causality::Parameter => Causality::Parameter,
            crate::Causality::CalculatedParameter => Causality::CalculatedParameter,
            crate::Causality::Input => Causality::Input,
            crate::Causality::Output => Causality::Output,
            crate::Causality::Local => Causality::Local,
            crate::Causality::Independent => Causality::Independent,
        }
    }
}

/// The standard's default `variability` (FMI 3.0.1, the `variability` attribute): `fixed` for
/// (calculated, structural) parameters, `continuous` for the other Float32/Float64 variables,
/// `discrete` for the other variables.
pub fn default_variability(is_float: bool, c: Causality) -> Variability {
    if c.is_parameter_like() {
        Variability::Fixed
    } else if is_float {
        Variability::Continuous
    } else {
        Variability::Discrete
    }
}

/// Whether the standard allows the causality/variability combination (FMI 3.0.1, table
/// "Allowed combinations of variability/causality").
pub fn combination_allowed(c: Causality, v: Variability) -> bool {
    use Causality as C;
    use Variability as V;
    matches!(
        (c, v),
        (
            C::StructuralParameter | C::Parameter | C::CalculatedParameter,
            V::Fixed | V::Tunable
        ) | (C::Input, V::Discrete | V::Continuous)
            | (C::Output, V::Constant | V::Discrete | V::Continuous)
            | (C::Local, _)
            | (C::Independent, V::Continuous)
    )
}

/// The `initial` values allowed for a causality/variability combination, the default first
/// (FMI 3.0.1, table "Definition of initial"); empty where `initial` must not be given (the
/// independent variable) or the combination is not allowed.
pub fn allowed_initials(c: Causality, v: Variability) -> &'static [Initial] {
    use Causality as C;
    use Initial as I;
    use Variability as V;
    match (c, v) {
        (C::StructuralParameter | C::Parameter, V::Fixed | V::Tunable) => &[I::Exact],
        (C::CalculatedParameter | C::Local, V::Fixed | V::Tunable) => &[I::Calculated, I::Approx],
        (C::Input, V::Discrete | V::Continuous) => &[I::Exact],
        (C::Output | C::Local, V::Constant) => &[I::Exact],
        (C::Output | C::Local, V::Discrete | V::Continuous) => {
            &[I::Calculated, I::Exact, I::Approx]
        }
        _ => &[],
    }
}

/// The standard's default `initial` for a causality/variability combination (`None` for the
/// independent variable and combinations that are not allowed).
pub fn default_initial(c: Causality, v: Variability) -> Option<Initial> {
    allowed_initials(c, v).first().copied()
}
