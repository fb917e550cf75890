//! Experiments: one trajectory per actuated joint of a spec experiment,
//! producing the controller's reference.

use super::*;

/// One joint of an [`Experiment`]: its name and trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct JointPlan {
    /// Joint name as in the spec.
    pub name: String,
    /// What the joint tracks.
    pub trajectory: JointTrajectory,
    /// True when the experiment does not name the joint, so it holds mid-range.
    pub held_mid_range: bool,
}

impl JointPlan {
    /// Whether the joint moves at all over `[0, duration]`: its reference
    /// velocity is non-zero at one of 2,001 evenly spaced instants (a held
    /// joint, or one whose segments all hold, does not move).
    pub fn moves(&self, duration: f64) -> bool {
        if matches!(self.trajectory, JointTrajectory::Hold(_)) {
            return false;
        }
        (0..=2000).any(|k| {
            let t = duration * f64::from(k) / 2000.0;
            self.trajectory.eval(t)[1].abs() > 1e-9
        })
    }
}

/// An experiment ready to run: the run length, the noise seed and one
/// trajectory per actuated joint, in the order of the spec's actuated joints
/// (topological order, as [`Checked::joints`]) — the order of the
/// controller's arrays.
#[derive(Debug, Clone, PartialEq)]
pub struct Experiment {
    /// Experiment name (`set1`, ...).
    pub name: String,
    /// Free text from the spec.
    pub description: Option<String>,
    /// Run length, s.
    pub duration: f64,
    /// Noise seed (default 1).
    pub seed: u64,
    /// One entry per actuated joint.
    pub joints: Vec<JointPlan>,
}

impl Experiment {
    /// The model slot of each entry of [`Experiment::joints`]: its joint's
    /// index in `checked.joints` (the controller's arrays).
    pub fn joint_slots(&self, checked: &Checked) -> Vec<usize> {
        self.joints
            .iter()
            .map(|p| {
                checked
                    .joints
                    .iter()
                    .position(|j| j.name.value == p.name)
                    .unwrap_or(0)
            })
            .collect()
    }

    /// The experiment `name` of a checked spec; CSV files are read relative to
    /// `spec_dir`.
    pub fn from_checked(
        checked: &Checked,
        name: &str,
        spec_dir: &Path,
    ) -> Result<Self, TrajectoryError> {
        Self::from_spec(&checked.spec, &checked.joints, name, &DirReader(spec_dir))
    }

    /// The experiment `name` of `spec` with its resolved `joints` (all of
    /// them; the passive ones are skipped). `files` reads CSV trajectories.
    pub fn from_spec(
        spec: &hydrac_spec::Spec,
        joints: &[schema::Joint],
        name: &str,
        files: &dyn FileReader,
    ) -> Result<Self, TrajectoryError> {
        let Some(e) = spec.experiments.get(name) else {
            return Err(TrajectoryError::UnknownExperiment {
                name: name.to_string(),
                available: spec
                    .experiments
                    .iter()
                    .map(|(k, _)| k.value.clone())
                    .collect(),
            });
        };
        Self::new(name, e, joints, files)
    }

    /// Builds a spec experiment over `joints` (passive ones are skipped).
    /// Joints the experiment does not name hold the middle of their limits.
    pub fn new(
        name: &str,
        e: &schema::Experiment,
        joints: &[schema::Joint],
        files: &dyn FileReader,
    ) -> Result<Self, TrajectoryError> {
        let actuated: Vec<&schema::Joint> = joints.iter().filter(|j| j.actuated).collect();
        if let Some((k, _)) = e
            .joints
            .iter()
            .find(|(k, _)| !actuated.iter().any(|j| j.name.value == k.value))
        {
            return Err(TrajectoryError::UnknownJoint {
                experiment: name.to_string(),
                joint: k.value.clone(),
            });
        }
        let duration = e.duration.si;
        if !(duration > 0.0 && duration.is_finite()) {
            return Err(invalid("duration", duration));
        }
        let mut plans = Vec::with_capacity(actuated.len());
        for j in actuated {
            let plan = match e.joints.get(&j.name.value) {
                Some(t) => JointPlan {
                    name: j.name.value.clone(),
                    trajectory: JointTrajectory::from_spec(t, files).map_err(|source| {
                        TrajectoryError::Joint {
                            joint: j.name.value.clone(),
                            source: Box::new(source),
                        }
                    })?,
                    held_mid_range: false,
                },
                None => {
                    let [lo, hi] = [j.limits.value[0].si, j.limits.value[1].si];
                    JointPlan {
                        name: j.name.value.clone(),
                        trajectory: JointTrajectory::Hold(0.5 * (lo + hi)),
                        held_mid_range: true,
                    }
                }
            };
            plans.push(plan);
        }
        Ok(Experiment {
            name: name.to_string(),
            description: e.description.clone(),
            duration,
            seed: e.seed.unwrap_or(1),
            joints: plans,
        })
    }

    /// Number of joints (the controller's `N`).
    pub fn joint_count(&self) -> usize {
        self.joints.len()
    }

    /// Joint names in order.
    pub fn joint_names(&self) -> Vec<&str> {
        self.joints.iter().map(|j| j.name.as_str()).collect()
    }

    /// `[q, q̇, q̈, q⃛]` of every joint at time `t`.
    pub fn eval(&self, t: f64) -> Vec<JointState> {
        self.joints.iter().map(|j| j.trajectory.eval(t)).collect()
    }

    /// Writes `[q, q̇, q̈, q⃛]` of every joint at time `t` into `out` (no
    /// allocation); `out` shorter or longer than the joint count is filled as
    /// far as both go.
    pub fn eval_into(&self, t: f64, out: &mut [JointState]) {
        for (o, j) in out.iter_mut().zip(&self.joints) {
            *o = j.trajectory.eval(t);
        }
    }

    /// The controller reference at time `t`, or `None` when `N` is not the
    /// experiment's joint count.
    pub fn reference<const N: usize>(&self, t: f64) -> Option<Reference<N>> {
        if N != self.joints.len() {
            return None;
        }
        let mut r = Reference::ZERO;
        for (k, j) in self.joints.iter().enumerate() {
            let [q, qd, qdd, qddd] = j.trajectory.eval(t);
            r.q[k] = q;
            r.qd[k] = qd;
            r.qdd[k] = qdd;
            r.qddd[k] = qddd;
        }
        Some(r)
    }
}
