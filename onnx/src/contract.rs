//! [`Contract`]: the input and output names, element type (`f32`) and shapes a plugin needs.

/// One dimension of a [`Port`]'s shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dim {
    /// A dynamic dimension (the batch): the model must leave it dynamic.
    Dynamic(&'static str),
    /// Exactly this size (a dynamic dimension in the model is accepted too).
    Fixed(i64),
    /// Any fixed size, read from the model (for example the number of observed steps).
    Model(&'static str),
}

/// A named `f32` tensor and its shape.
#[derive(Clone, Copy, Debug)]
pub struct Port {
    /// The tensor's name in the graph.
    pub name: &'static str,
    /// Its dimensions.
    pub dims: &'static [Dim],
}

/// What a plugin expects of a model: its inputs and outputs.
#[derive(Clone, Copy, Debug)]
pub struct Contract {
    /// The contract's name and version, for messages (`socnav-forecast/1`).
    pub name: &'static str,
    /// Inputs the model must take.
    pub inputs: &'static [Port],
    /// Inputs the model may take (checked when present); it takes no others.
    pub optional_inputs: &'static [Port],
    /// Outputs the model must produce (it may produce more).
    pub outputs: &'static [Port],
}

impl Dim {
    /// Whether a model dimension (`-1` when dynamic) satisfies this one.
    pub(crate) fn accepts(self, model: i64) -> bool {
        match self {
            Dim::Dynamic(_) => model < 0,
            Dim::Fixed(n) => model < 0 || model == n,
            Dim::Model(_) => model > 0,
        }
    }
}

/// Writes a shape the way the contract documents it: `[agents, 8, 2]`.
pub(crate) fn describe(dims: &[Dim]) -> String {
    let parts: Vec<String> = dims
        .iter()
        .map(|d| match d {
            Dim::Dynamic(label) | Dim::Model(label) => (*label).to_owned(),
            Dim::Fixed(n) => n.to_string(),
        })
        .collect();
    format!("[{}]", parts.join(", "))
}

/// Writes a model's shape, `-1` as `?`.
pub(crate) fn describe_model(dims: &[i64]) -> String {
    let parts: Vec<String> =
        dims.iter().map(|&d| if d < 0 { "?".to_owned() } else { d.to_string() }).collect();
    format!("[{}]", parts.join(", "))
}
