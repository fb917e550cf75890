//! Experiments: trajectories, limits, CSV files, valve capacity.

use super::*;

impl Validator {
    pub(super) fn experiments(&mut self, spec: &Spec, joints: &[Joint], files: &dyn FileReader) {
        for (ename, e) in spec.experiments.iter() {
            let ep = format!("experiments.{}", ename.value);
            self.positive(&e.duration, &format!("{ep}.duration"), "duration", false);
            for (jname, t) in e.joints.iter() {
                let tp = format!("{ep}.joints.{}", jname.value);
                let Some((ji, kind)) = self.joint_ref(jname, &tp) else {
                    continue;
                };
                let j = &joints[ji];
                if self.bad_limits.contains(&j.name.value) {
                    continue;
                }
                let peak = self.trajectory(t, j, kind, &tp, files);
                if let Some((v, loc)) = peak {
                    self.valve_capacity(spec, j, v, loc, &tp, kind);
                }
            }
        }
    }

    pub(super) fn in_limits<K: QuantityKind>(
        &mut self,
        q: &Q<K>,
        j: &Joint,
        kind: JointKind,
        path: &str,
        what: &str,
    ) {
        self.joint_unit(q, kind, path);
        let [lo, hi] = [j.limits.value[0].si, j.limits.value[1].si];
        if q.si < lo - 1e-12 || q.si > hi + 1e-12 {
            let show = |x: f64| {
                if kind == JointKind::Revolute {
                    format!("{x:.4} rad ({:.1}°)", deg(x))
                } else {
                    format!("{:.1} mm", x * 1e3)
                }
            };
            self.err(
                path,
                q.loc,
                format!(
                    "{what} {} leaves the limits of `{}` [{} … {}]",
                    show(q.si),
                    j.name.value,
                    show(lo),
                    show(hi)
                ),
                format!(
                    "keep the trajectory inside the joint limits ({})",
                    self.at_line(j.limits.loc)
                ),
            );
        }
    }

    /// Checks one trajectory; returns its peak velocity and where it was set.
    pub(super) fn trajectory(
        &mut self,
        t: &Trajectory,
        j: &Joint,
        kind: JointKind,
        p: &str,
        files: &dyn FileReader,
    ) -> Option<(f64, Loc)> {
        match t {
            Trajectory::Hold(h) => {
                self.in_limits(
                    &h.position,
                    j,
                    kind,
                    &format!("{p}.hold.position"),
                    "hold position",
                );
                None
            }
            Trajectory::PointToPoint(pp) => {
                let b = format!("{p}.point_to_point");
                self.in_limits(&pp.from, j, kind, &format!("{b}.from"), "start");
                self.in_limits(&pp.to, j, kind, &format!("{b}.to"), "target");
                self.joint_unit(&pp.v_max, kind, &format!("{b}.v_max"));
                self.joint_unit(&pp.a_max, kind, &format!("{b}.a_max"));
                let v_ok = self.positive(&pp.v_max, &format!("{b}.v_max"), "v_max", false);
                self.positive(&pp.a_max, &format!("{b}.a_max"), "a_max", false);
                self.opt_positive(&pp.dwell, &format!("{b}.dwell"), "dwell", true);
                self.velocity_limit(&pp.v_max, j, &format!("{b}.v_max"));
                v_ok.then_some((pp.v_max.si, pp.v_max.loc))
            }
            Trajectory::Sine(s) => {
                let b = format!("{p}.sine");
                self.joint_unit(&s.center, kind, &format!("{b}.center"));
                self.joint_unit(&s.amplitude, kind, &format!("{b}.amplitude"));
                self.positive(&s.amplitude, &format!("{b}.amplitude"), "amplitude", true);
                let w_ok =
                    self.positive(&s.omega, &format!("{b}.omega"), "angular frequency", false);
                self.opt_positive(&s.ramp_in, &format!("{b}.ramp_in"), "ramp-in time", true);
                let a = s.amplitude.si.abs();
                let [lo, hi] = [j.limits.value[0].si, j.limits.value[1].si];
                if s.center.si - a < lo - 1e-12 || s.center.si + a > hi + 1e-12 {
                    let show = |x: f64| {
                        if kind == JointKind::Revolute {
                            format!("{:.1}°", deg(x))
                        } else {
                            format!("{:.1} mm", x * 1e3)
                        }
                    };
                    self.err(
                        format!("{b}.amplitude"),
                        s.amplitude.loc,
                        format!(
                            "the sine spans {} … {}, outside the limits of `{}` [{} … {}]",
                            show(s.center.si - a),
                            show(s.center.si + a),
                            j.name.value,
                            show(lo),
                            show(hi)
                        ),
                        "reduce the amplitude or move the centre",
                    );
                }
                let v = a * s.omega.si;
                if let Some(vl) = &j.velocity_limit
                    && v > vl.si
                {
                    self.err(format!("{b}.omega"), s.omega.loc, format!("peak velocity amplitude·ω = {v:.3} exceeds the velocity limit {:.3} of `{}`", vl.si, j.name.value), "lower the amplitude or the frequency");
                }
                w_ok.then_some((v, s.omega.loc))
            }
            Trajectory::Segments(seg) => {
                let b = format!("{p}.segments");
                self.in_limits(&seg.start, j, kind, &format!("{b}.start"), "start");
                let mut peak: Option<(f64, Loc)> = None;
                for (i, step) in seg.steps.iter().enumerate() {
                    let sp = format!("{b}.steps[{i}]");
                    match &step.value {
                        Segment::Move(m) => {
                            self.in_limits(&m.to, j, kind, &format!("{sp}.move.to"), "target");
                            self.joint_unit(&m.v_max, kind, &format!("{sp}.move.v_max"));
                            self.joint_unit(&m.a_max, kind, &format!("{sp}.move.a_max"));
                            if self.positive(&m.v_max, &format!("{sp}.move.v_max"), "v_max", false)
                                && peak.is_none_or(|(v, _)| m.v_max.si > v)
                            {
                                peak = Some((m.v_max.si, m.v_max.loc));
                            }
                            self.positive(&m.a_max, &format!("{sp}.move.a_max"), "a_max", false);
                            self.velocity_limit(&m.v_max, j, &format!("{sp}.move.v_max"));
                        }
                        Segment::Dwell(d) => {
                            self.positive(d, &format!("{sp}.dwell"), "dwell", true);
                        }
                    }
                }
                if seg.steps.is_empty() {
                    self.err(
                        &b,
                        seg.start.loc,
                        "no segments",
                        "add `steps:` with `move` and `dwell` entries",
                    );
                }
                peak
            }
            Trajectory::Csv(c) => self.csv_trajectory(c, j, kind, &format!("{p}.csv"), files),
        }
    }

    pub(super) fn velocity_limit(&mut self, v: &Q<JointVelocity>, j: &Joint, path: &str) {
        if let Some(vl) = &j.velocity_limit
            && v.si > vl.si
        {
            self.err(
                path,
                v.loc,
                format!(
                    "v_max {} exceeds the velocity limit {} of `{}`",
                    speed(v.si, j.kind.value),
                    speed(vl.si, j.kind.value),
                    j.name.value
                ),
                "lower v_max or raise the joint's velocity_limit",
            );
        }
    }

    pub(super) fn csv_trajectory(
        &mut self,
        c: &CsvTrajectory,
        j: &Joint,
        kind: JointKind,
        p: &str,
        files: &dyn FileReader,
    ) -> Option<(f64, Loc)> {
        let text = match files.read(&c.file.value) {
            Ok(t) => t,
            Err(e) => {
                self.err(
                    format!("{p}.file"),
                    c.file.loc,
                    format!("cannot read the CSV trajectory `{}`: {e}", c.file.value),
                    format!(
                        "name a readable CSV file of at most {}; the path is relative to the spec file",
                        crate::files::human_bytes(crate::files::MAX_FILE_BYTES)
                    ),
                );
                return None;
            }
        };
        let mut lines = text
            .lines()
            .filter(|l| !l.trim().is_empty() && !l.starts_with('#'));
        let header: Vec<&str> = lines
            .next()
            .unwrap_or("")
            .split(',')
            .map(str::trim)
            .collect();
        let tcol_name = c.time_column.as_deref().unwrap_or("t");
        let find = |name: &str| header.iter().position(|h| *h == name);
        let (Some(tcol), Some(qcol)) = (find(tcol_name), find(&c.column.value)) else {
            let missing = if find(tcol_name).is_none() {
                tcol_name
            } else {
                c.column.value.as_str()
            };
            self.err(
                format!("{p}.column"),
                c.column.loc,
                format!("column `{missing}` is not in `{}`", c.file.value),
                format!("the header has: {}", header.join(", ")),
            );
            return None;
        };
        let [lo, hi] = [j.limits.value[0].si, j.limits.value[1].si];
        let mut prev: Option<(f64, f64)> = None;
        let mut peak = 0.0f64;
        for (n, line) in lines.enumerate() {
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            let parse = |i: usize| {
                cells
                    .get(i)
                    .and_then(|s| s.parse::<f64>().ok())
                    .filter(|v| v.is_finite())
            };
            let (Some(t), Some(q)) = (parse(tcol), parse(qcol)) else {
                self.err(
                    format!("{p}.file"),
                    c.file.loc,
                    format!(
                        "row {} of `{}` has no numeric `{tcol_name}` and `{}`",
                        n + 2,
                        c.file.value,
                        c.column.value
                    ),
                    "every data row needs numbers in both columns",
                );
                return None;
            };
            if q < lo || q > hi {
                self.err(
                    format!("{p}.file"),
                    c.file.loc,
                    format!(
                        "row {} of `{}` has {} = {q}, outside the limits of `{}` [{lo}, {hi}]",
                        n + 2,
                        c.file.value,
                        c.column.value,
                        j.name.value
                    ),
                    "keep the trajectory inside the joint limits",
                );
                return None;
            }
            if let Some((t0, q0)) = prev {
                if t <= t0 {
                    self.err(
                        format!("{p}.file"),
                        c.file.loc,
                        format!(
                            "time does not increase at row {} of `{}`",
                            n + 2,
                            c.file.value
                        ),
                        "sort the samples by time; duplicate times are not allowed",
                    );
                    return None;
                }
                peak = peak.max(((q - q0) / (t - t0)).abs());
            }
            prev = Some((t, q));
        }
        let _ = kind;
        (peak > 0.0).then_some((peak, c.file.loc))
    }

    /// The flow a trajectory's peak velocity needs against what the valve can
    /// deliver at full opening.
    pub(super) fn valve_capacity(
        &mut self,
        spec: &Spec,
        j: &Joint,
        v_peak: f64,
        loc: Loc,
        p: &str,
        kind: JointKind,
    ) {
        let Some(c) = spec
            .cylinders
            .value
            .iter()
            .find(|c| c.joint.value == j.name.value)
        else {
            return;
        };
        let geometry = resolve::geometry(c);
        let valve = resolve::valve(c, &spec.hydraulics);
        let [lo, hi] = [j.limits.value[0].si, j.limits.value[1].si];
        if lo >= hi || valve.rated_drop.si <= 0.0 || geometry.bore <= 0.0 {
            return;
        }
        let mounting = resolve::mounting(&c.mounting.value);
        let s = sweep(&mounting, lo, hi, RANGE_SAMPLES);
        let j_max = s.jacobian_min.abs().max(s.jacobian_max.abs());
        let assembles = (0..RANGE_SAMPLES).all(|k| {
            mounting.four_bar_assembles(lo + (hi - lo) * k as f64 / (RANGE_SAMPLES - 1) as f64)
        });
        // A mounting that is already reported broken gives no meaningful flow.
        if !assembles || !j_max.is_finite() {
            return;
        }
        let needed = geometry.head_area() * j_max * v_peak;
        let supply = resolve::supply_pressure(&spec.hydraulics);
        let drop = (supply - spec.hydraulics.tank.si).max(0.0);
        let k =
            hydrac_core::hydraulics::orifice_coefficient(valve.rated_flow.si, valve.rated_drop.si);
        let saturation = valve.saturation.map_or(1.0, |s| s.si);
        let best = saturation * k * drop.sqrt();
        let typical = saturation * k * (drop / 2.0).sqrt();
        let lpm = |q: f64| q * 60_000.0;
        let unit = if kind == JointKind::Revolute {
            "rad/s"
        } else {
            "m/s"
        };
        if needed > best {
            self.err(p, loc, format!("`{}` needs {:.1} L/min at {v_peak:.3} {unit}, but its valve delivers at most {:.1} L/min with the whole supply drop across one edge", j.name.value, lpm(needed), lpm(best)), format!("lower the trajectory's peak velocity below {:.3} {unit}, or choose a larger valve (rated {:.1} L/min at {:.0} bar now)", v_peak * best / needed, lpm(valve.rated_flow.si), valve.rated_drop.si / 1e5));
        } else if needed > typical {
            self.warn(p, loc, format!("`{}` needs {:.1} L/min at {v_peak:.3} {unit}; with half the supply drop across the metering edge the valve delivers {:.1} L/min", j.name.value, lpm(needed), lpm(typical)), "the valve will saturate under load; tracking errors grow at peak velocity");
        }
    }
}
