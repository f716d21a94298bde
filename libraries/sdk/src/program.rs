//! What a node program declares about itself, so that a pipeline file can be checked before
//! anything starts: its parameters (and what values they take) and its ports.

/// The values a parameter accepts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamKind {
    Any,
    Bool,
    String,
    /// Any finite number (an angle, a coordinate).
    Number,
    /// A number greater than zero (a rate, a duration).
    PositiveNumber,
    /// A whole number, zero or more (a count).
    Count,
    /// A number from the first to the second bound, both included (a joint angle within its
    /// limits, a fraction).
    Range(f64, f64),
    /// `[lower, upper]`: two finite numbers, the first below the second (an extent).
    Interval,
}

impl ParamKind {
    pub fn accepts(&self, value: &serde_json::Value) -> bool {
        match self {
            Self::Any => true,
            Self::Bool => value.is_boolean(),
            Self::String => value.is_string(),
            Self::Number => value.as_f64().is_some_and(f64::is_finite),
            Self::PositiveNumber => value.as_f64().is_some_and(|v| v > 0.0 && v.is_finite()),
            Self::Count => value.as_u64().is_some(),
            Self::Range(min, max) => value.as_f64().is_some_and(|v| (*min..=*max).contains(&v)),
            Self::Interval => interval(value).is_some(),
        }
    }

    pub fn describe(&self) -> String {
        match self {
            Self::Any => "any value".into(),
            Self::Bool => "true or false".into(),
            Self::String => "a string".into(),
            Self::Number => "a number".into(),
            Self::PositiveNumber => "a number greater than 0".into(),
            Self::Count => "a whole number, 0 or more".into(),
            Self::Range(min, max) => format!("a number from {min} to {max}"),
            Self::Interval => "[lower, upper]: two finite numbers, lower < upper".into(),
        }
    }
}

/// `[lower, upper]` as [`ParamKind::Interval`] accepts it.
fn interval(value: &serde_json::Value) -> Option<(f64, f64)> {
    match value.as_array()?.as_slice() {
        [lower, upper] => {
            let (lower, upper) = (lower.as_f64()?, upper.as_f64()?);
            (lower.is_finite() && upper.is_finite() && lower < upper).then_some((lower, upper))
        }
        _ => None,
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamInfo {
    pub name: &'static str,
    pub kind: ParamKind,
    pub doc: &'static str,
}

impl ParamInfo {
    /// For the `params` tables of `ProgramInfo` constants.
    pub const fn new(name: &'static str, kind: ParamKind, doc: &'static str) -> Self {
        Self { name, kind, doc }
    }
}

/// A port a program has, and the message type it carries (`None`: whatever the file says).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PortInfo {
    pub name: &'static str,
    pub msg_type: Option<&'static str>,
}

/// The ports of one side of a program.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ports {
    /// Exactly these.
    Fixed(&'static [PortInfo]),
    /// Any names, any types (relays, recorders).
    Any,
}

impl Ports {
    /// `None` when the program has no port of this name; `Some(None)` when it fixes no type.
    pub fn msg_type(&self, port: &str) -> Option<Option<&'static str>> {
        match self {
            Self::Any => Some(None),
            Self::Fixed(ports) => ports.iter().find(|p| p.name == port).map(|p| p.msg_type),
        }
    }

    pub fn names(&self) -> String {
        match self {
            Self::Any => "any".into(),
            Self::Fixed(ports) => ports.iter().map(|p| p.name).collect::<Vec<_>>().join(", "),
        }
    }
}

/// What makes a program publish. `graspflow replay` proposes to re-run, and check, only the
/// programs whose outputs follow from their inputs: those a lockstep replay reproduces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Trigger {
    /// Every output is caused by an input (a detector, a filter, a model).
    Inputs,
    /// It also publishes on its own clock (a simulator, a controller, a timer, an experiment).
    Clock,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProgramInfo {
    pub name: &'static str,
    pub summary: &'static str,
    pub params: &'static [ParamInfo],
    pub inputs: Ports,
    pub outputs: Ports,
    pub trigger: Trigger,
}

impl ProgramInfo {
    pub fn param(&self, name: &str) -> Option<&'static ParamInfo> {
        self.params.iter().find(|p| p.name == name)
    }

    pub fn param_names(&self) -> Vec<&'static str> {
        self.params.iter().map(|p| p.name).collect()
    }
}
