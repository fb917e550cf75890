//! Specs for the dynamics alone (`hydrac generate --only model`): a file
//! with only `name`, `description`, `gravity` and `joints` or `urdf` (a
//! [`DynamicsSpec`]) is accepted, checked by every joint and link rule of a
//! full spec, and gives a model without actuators. A full spec is accepted
//! too (checked in full); its model keeps its cylinders.

use std::path::Path;

use hydrac_core::hydraulics::Supply;
use hydrac_core::model::HydraulicSupply;
use hydrac_core::{MAX_DOF, Model};

use crate::controller_params::{GeneratorInput, generator_input};
use crate::diag::Sources;
use crate::model::{FromSpecError, dynamics_joint};
use crate::node::{self, NodeKind};
use crate::schema::{DynamicsSpec, Joint, dynamics_json_schema};
use crate::{FileReader, Outcome, check, load_with, parse_tree_as, validate};

/// Top-level keys only a full spec has: with any of them the file is checked
/// as a full spec.
pub const FULL_SPEC_KEYS: [&str; 10] = [
    "control",
    "cylinders",
    "hydraulics",
    "friction",
    "sensors",
    "uncertainty",
    "controller",
    "experiments",
    "rig",
    "joint_gains",
];

/// A checked spec's dynamics: what the model functions are generated from.
#[derive(Debug, Clone)]
pub struct CheckedDynamics {
    /// The spec's name.
    pub name: String,
    /// Its description.
    pub description: Option<String>,
    /// Joint names in model (topological) order.
    pub joints: Vec<String>,
    /// The model (without actuators for a dynamics-only spec).
    pub model: Model,
    /// Warnings of the check.
    pub warnings: crate::Diagnostics,
    /// Whether the file was a full spec.
    pub full: bool,
}

impl CheckedDynamics {
    /// The generator's input: the model functions only, no controllers.
    pub fn generator_input(&self) -> GeneratorInput {
        GeneratorInput {
            name: self.name.clone(),
            description: self.description.clone(),
            joints: self.joints.clone(),
            model: self.model.clone(),
            controllers: Vec::new(),
            plant: None,
        }
    }
}

/// The supply a model without actuators carries (no valve reads it).
const NO_HYDRAULICS: HydraulicSupply = HydraulicSupply {
    supply: Supply::ConstantPressure(0.0),
    tank: 0.0,
    bulk_modulus: 0.0,
};

/// The model of a dynamics-only spec: gravity and the joints in order, no
/// actuators, no friction.
pub fn dynamics_model(
    spec: &DynamicsSpec,
    joints: &[Joint],
) -> Result<Model<MAX_DOF>, FromSpecError> {
    let gravity = spec
        .gravity
        .as_ref()
        .map_or(crate::model::DEFAULT_GRAVITY, |g| g.value.map(|a| a.si));
    let mut model = Model::<MAX_DOF>::new(gravity, NO_HYDRAULICS);
    for (i, j) in joints.iter().enumerate() {
        let parent = crate::model::parent_index(joints, i)?;
        model
            .push(dynamics_joint(j, parent))
            .map_err(FromSpecError::Model)?;
    }
    Ok(model)
}

fn to_outcome(
    sources: Sources,
    result: Result<CheckedDynamics, crate::Diagnostics>,
) -> Outcome<CheckedDynamics> {
    Outcome { sources, result }
}

/// Checks `text` as a dynamics spec: a full spec (any of
/// [`FULL_SPEC_KEYS`] at the top) by [`check`], else as a [`DynamicsSpec`].
pub fn check_dynamics(file: &str, text: &str, files: &dyn FileReader) -> Outcome<CheckedDynamics> {
    let mut sources = Sources::new(file, text);
    let tree = match node::parse_tree(text, file) {
        Ok(tree) => tree,
        Err(d) => {
            return to_outcome(sources, Err(crate::Diagnostics { items: vec![d] }));
        }
    };
    let full = match &tree.kind {
        NodeKind::Map(entries) => entries
            .iter()
            .any(|(k, _)| FULL_SPEC_KEYS.contains(&k.name.as_str())),
        _ => false,
    };
    if full {
        let outcome = check(file, text, files);
        let result = outcome.result.and_then(|c| {
            let g = generator_input(&c).map_err(|e| model_error(&c.spec.name, e))?;
            Ok(CheckedDynamics {
                name: g.name,
                description: g.description,
                joints: g.joints,
                model: g.model,
                warnings: c.warnings,
                full: true,
            })
        });
        return to_outcome(outcome.sources, result);
    }
    let result =
        parse_tree_as::<DynamicsSpec>(&tree, file, text, dynamics_json_schema()).and_then(|spec| {
            let (joints, warnings) = validate::validate_dynamics(&spec, &mut sources, files)?;
            let model = dynamics_model(&spec, &joints).map_err(|e| model_error(&spec.name, e))?;
            Ok(CheckedDynamics {
                name: spec.name.value.clone(),
                description: spec.description.clone(),
                joints: joints.iter().map(|j| j.name.value.clone()).collect(),
                model,
                warnings,
                full: false,
            })
        });
    to_outcome(sources, result)
}

/// A model that cannot be built from a checked spec (a bug of the checks,
/// reported at the spec's name rather than panicking).
fn model_error(name: &crate::Located<String>, e: FromSpecError) -> crate::Diagnostics {
    crate::Diagnostics {
        items: vec![crate::Diagnostic::error(
            "name",
            name.loc,
            format!("the model cannot be built: {e}"),
        )],
    }
}

/// Reads a file and checks it as a dynamics spec (see [`check_dynamics`]);
/// `Err` only when the file cannot be read.
pub fn load_dynamics(path: &Path) -> Result<Outcome<CheckedDynamics>, String> {
    load_with(path, check_dynamics, |_, _| {})
}
