//! `hydrac inspect`: the model's quantities at a pose.

use std::process::ExitCode;

use hydrac_spec::inspection;

use crate::load::{emit, load_model};

/// `hydrac inspect`: exit 0, 1 for an invalid spec, 2 for I/O or argument errors.
pub(crate) fn inspect(
    path: &std::path::Path,
    lists: [Option<String>; 3],
    as_json: bool,
) -> ExitCode {
    use hydrac_spec::model::{JointQuantity, parse_joint_values};
    let (checked, model) = match load_model(path) {
        Ok(loaded) => loaded,
        Err(code) => return code,
    };
    let checked = &checked;
    let kinds: Vec<_> = checked.joints.iter().map(|j| j.kind.value).collect();
    let mut values: Vec<Vec<f64>> = Vec::new();
    let what = [
        ("--q", JointQuantity::Position),
        ("--qd", JointQuantity::Velocity),
        ("--qdd", JointQuantity::Acceleration),
    ];
    for (list, (flag, quantity)) in lists.iter().zip(what) {
        let v = match list {
            Some(text) => match parse_joint_values(text, &kinds, quantity) {
                Ok(v) => v,
                Err(e) => {
                    eprintln!("error: {flag}: {e}");
                    return ExitCode::from(2);
                }
            },
            None if quantity == JointQuantity::Position => {
                model.mid_range()[..model.dof()].to_vec()
            }
            None => vec![0.0; model.dof()],
        };
        values.push(v);
    }
    let r = inspection::inspect(checked, &model, &values[0], &values[1], &values[2]);
    let name = &checked.spec.name.value;
    if as_json {
        let out = inspection::inspection_json(name, &r);
        emit(&format!(
            "{}\n",
            serde_json::to_string_pretty(&out).unwrap_or_default()
        ));
    } else {
        emit(&inspection::render_inspection(name, &r));
    }
    ExitCode::SUCCESS
}
