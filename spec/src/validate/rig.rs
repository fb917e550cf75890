//! The rig's CAN map: inline frames or a DBC file with bindings.

use super::*;

impl Validator {
    pub(super) fn rig(
        &mut self,
        spec: &Spec,
        rig: &Rig,
        joints: &[Joint],
        sources: &mut Sources,
        files: &dyn FileReader,
    ) {
        let iface = &rig.interface;
        if iface.value.is_empty() || iface.value.len() > 15 || iface.value.contains(['/', ' ']) {
            self.err(
                "rig.interface",
                iface.loc,
                format!("`{}` is not a valid network interface name", iface.value),
                "Linux interface names have 1–15 characters without `/` or spaces, e.g. can0",
            );
        }
        let period = 1.0 / spec.control.rate.si.max(1e-9);
        if self.positive(
            &rig.sensor_timeout,
            "rig.sensor_timeout",
            "sensor timeout",
            false,
        ) && rig.sensor_timeout.si < period
        {
            self.err(
                "rig.sensor_timeout",
                rig.sensor_timeout.loc,
                format!(
                    "sensor timeout {:.2} ms is shorter than one control period {:.2} ms",
                    rig.sensor_timeout.si * 1e3,
                    period * 1e3
                ),
                "every period would see stale sensors; use 2–5 periods",
            );
        }
        let supply = resolve::supply_pressure(&spec.hydraulics);
        if self.positive(
            &rig.limits.max_pressure,
            "rig.limits.max_pressure",
            "pressure limit",
            false,
        ) && rig.limits.max_pressure.si < supply
        {
            self.warn(
                "rig.limits.max_pressure",
                rig.limits.max_pressure.loc,
                format!(
                    "pressure limit {:.1} MPa is below the supply {:.1} MPa",
                    rig.limits.max_pressure.si / 1e6,
                    supply / 1e6
                ),
                "a chamber can reach supply pressure in normal operation; the rig would trip",
            );
        }
        if let Some(m) = &rig.limits.joint_margin {
            self.positive(m, "rig.limits.joint_margin", "joint margin", true);
        }
        match (&rig.frames, &rig.dbc) {
            (Some(frames), None) => self.frames(frames, joints),
            (None, Some(dbc)) => self.dbc(dbc, joints, sources, files),
            (Some(_), Some(dbc)) => self.err(
                "rig.dbc",
                dbc.file.loc,
                "both `frames` and `dbc` are given",
                "describe the CAN map once: inline `frames` or a DBC file",
            ),
            (None, None) => self.err(
                "rig",
                iface.loc,
                "the rig has no CAN map",
                "add `frames:` or `dbc: { file: ..., bindings: ... }`",
            ),
        }
    }

    pub(super) fn binding(
        &mut self,
        b: &crate::Located<String>,
        path: &str,
        direction: Option<Direction>,
    ) -> Option<Binding> {
        let parsed = parse_binding(&b.value);
        let Some(binding) = parsed else {
            self.err(path, b.loc, format!("`{}` is not a rig quantity", b.value), "write `<joint>.position`, `<joint>.head_pressure`, `<joint>.rod_pressure`, `<joint>.head_valve`, `<joint>.rod_valve`, `operator.stop`, `rig.heartbeat` or `rig.sample_counter`");
            return None;
        };
        if let Some(joint) = &binding.joint {
            let name = crate::Located {
                value: joint.clone(),
                loc: b.loc,
            };
            self.joint_ref(&name, path)?;
        }
        if let Some(d) = direction
            && d != binding.direction()
        {
            let (want, got) = match binding.direction() {
                Direction::Rx => ("an `rx` (sensor) frame", "tx"),
                Direction::Tx => ("a `tx` (command) frame", "rx"),
            };
            self.err(
                path,
                b.loc,
                format!("`{}` belongs in {want}, but this frame is `{got}`", b.value),
                "sensors come from the rig (rx); valve commands go to it (tx)",
            );
        }
        Some(binding)
    }

    pub(super) fn required_bindings(
        &mut self,
        bound: &[Binding],
        joints: &[Joint],
        loc: Loc,
        path: &str,
    ) {
        for j in joints.iter().filter(|j| j.actuated) {
            for q in [
                "position",
                "head_pressure",
                "rod_pressure",
                "head_valve",
                "rod_valve",
            ] {
                if !bound
                    .iter()
                    .any(|b| b.joint.as_deref() == Some(&j.name.value) && b.quantity == q)
                {
                    self.err(path, loc, format!("no signal carries `{}.{q}`", j.name.value), "the controller needs every joint's position and pressures and commands both valves");
                }
            }
        }
    }

    pub(super) fn frames(&mut self, frames: &[Frame], joints: &[Joint]) {
        let mut names: HashMap<&str, usize> = HashMap::new();
        let mut ids: HashMap<(u32, bool), usize> = HashMap::new();
        let mut bound: Vec<Binding> = Vec::new();
        let mut bound_at: HashMap<String, u32> = HashMap::new();
        for (fi, f) in frames.iter().enumerate() {
            let fp = format!("rig.frames[{fi}]");
            if let Some(first) = names.insert(&f.name.value, fi) {
                self.err(
                    format!("{fp}.name"),
                    f.name.loc,
                    format!("duplicate frame name `{}`", f.name.value),
                    format!("frame {first} already uses it"),
                );
            }
            let max_id = if f.extended { 0x1FFF_FFFF } else { 0x7FF };
            if f.id.value > max_id {
                self.err(
                    format!("{fp}.id"),
                    f.id.loc,
                    format!(
                        "id {:#X} does not fit {} bits",
                        f.id.value,
                        if f.extended { 29 } else { 11 }
                    ),
                    if f.extended {
                        "extended ids are at most 0x1FFFFFFF".to_string()
                    } else {
                        "standard ids are at most 0x7FF; set `extended: true` for 29-bit ids"
                            .to_string()
                    },
                );
            } else if let Some(first) = ids.insert((f.id.value, f.extended), fi) {
                self.err(
                    format!("{fp}.id"),
                    f.id.loc,
                    format!(
                        "id {:#X} is used by frame `{}` too",
                        f.id.value, frames[first].name.value
                    ),
                    "every frame needs its own identifier",
                );
            }
            let dlc = f.dlc.as_ref().map_or(8, |d| d.value);
            if dlc > 8 {
                if let Some(d) = &f.dlc {
                    self.err(
                        format!("{fp}.dlc"),
                        d.loc,
                        format!("DLC {dlc} exceeds 8 bytes"),
                        "classic CAN frames carry 0–8 bytes",
                    );
                }
                continue;
            }
            let mut used = [false; 64];
            for (si, s) in f.signals.iter().enumerate() {
                let sp = format!("{fp}.signals[{si}]");
                if let Some(b) = self.binding(&s.binds, &format!("{sp}.binds"), Some(f.direction)) {
                    // Each sensor frame carries its own sample counter.
                    let key = if b.quantity == "sample_counter" {
                        self.sample_counter(f, s, &sp);
                        format!("{b} of frame {}", f.name.value)
                    } else {
                        b.to_string()
                    };
                    if let Some(line) = bound_at.insert(key.clone(), s.binds.loc.line) {
                        self.err(
                            format!("{sp}.binds"),
                            s.binds.loc,
                            format!("`{key}` is already carried by a signal at line {line}"),
                            "bind each quantity to one signal",
                        );
                    }
                    bound.push(b);
                }
                if s.scale == Some(0.0) {
                    self.err(
                        format!("{sp}.scale"),
                        s.binds.loc,
                        "scale is zero",
                        "physical = raw·scale + offset; a zero scale loses the value",
                    );
                }
                let len = s.length.value;
                if len == 0 || len > 64 {
                    self.err(
                        format!("{sp}.length"),
                        s.length.loc,
                        format!("signal length {len} bits is outside 1..=64"),
                        "give the signal's width in bits",
                    );
                    continue;
                }
                let (scale, offset) = (s.scale.unwrap_or(1.0), s.offset.unwrap_or(0.0));
                if !integer_survives_f64(len, scale, offset) {
                    self.warn(
                        format!("{sp}.length"),
                        s.length.loc,
                        format!(
                            "a {len}-bit integer signal with scale {scale:?} and offset {offset:?} \
                             does not survive the f64 round trip exactly: raw counts above 2^50 \
                             can come back one count off"
                        ),
                        "use at most 50 bits, or scale 1 and offset 0 with at most 53 bits",
                    );
                }
                let order = s.byte_order.unwrap_or(ByteOrder::LittleEndian);
                match signal_bits(s.start_bit.value, len, order, dlc) {
                    Err(why) => self.err(format!("{sp}.start_bit"), s.start_bit.loc, format!("signal does not fit the {dlc}-byte frame: {why}"), "check start_bit, length and byte_order (DBC convention: big-endian start bit is the MSB)"),
                    Ok(bits) => {
                        if let Some(b) = bits.iter().find(|b| used[**b as usize]) {
                            self.err(format!("{sp}.start_bit"), s.start_bit.loc, format!("signal overlaps another signal at bit {b}"), "signals of one frame must not share bits");
                        }
                        for b in bits {
                            used[b as usize] = true;
                        }
                    }
                }
            }
        }
        let loc = frames.first().map(|f| f.name.loc).unwrap_or_default();
        self.required_bindings(&bound, joints, loc, "rig.frames");
    }

    /// A `rig.sample_counter` signal: a raw count (unsigned, scale 1,
    /// offset 0) of 2–32 bits in a frame that carries sensors.
    fn sample_counter(&mut self, f: &Frame, s: &Signal, sp: &str) {
        let raw =
            !s.signed && s.scale.is_none_or(|v| v == 1.0) && s.offset.is_none_or(|v| v == 0.0);
        if !raw {
            self.err(
                format!("{sp}.binds"),
                s.binds.loc,
                "a sample counter is a raw count",
                "make it unsigned with scale 1 and offset 0 (omit `signed`, `scale` and `offset`)",
            );
        }
        let len = s.length.value;
        if !(2..=32).contains(&len) {
            self.err(
                format!("{sp}.length"),
                s.length.loc,
                format!("a {len}-bit sample counter"),
                "give the counter 2 to 32 bits (8 bits wrap after 256 periods, 0.85 s at 300 Hz)",
            );
        }
        let carries_sensors = f.signals.iter().any(|o| {
            parse_binding(&o.binds.value).is_some_and(|b| {
                matches!(b.quantity, "position" | "head_pressure" | "rod_pressure")
            })
        });
        if !carries_sensors {
            self.err(
                format!("{sp}.binds"),
                s.binds.loc,
                format!("frame `{}` carries no sensor value to count", f.name.value),
                "put the sample counter into the sensor frames it times",
            );
        }
    }

    pub(super) fn dbc(
        &mut self,
        dbc: &DbcMap,
        joints: &[Joint],
        sources: &mut Sources,
        files: &dyn FileReader,
    ) {
        let text = match files.read(&dbc.file.value) {
            Ok(t) => t,
            Err(e) => {
                self.err(
                    "rig.dbc.file",
                    dbc.file.loc,
                    format!("cannot read the DBC file `{}`: {e}", dbc.file.value),
                    format!(
                        "name a readable DBC file of at most {}; the path is relative to the spec file",
                        crate::files::human_bytes(crate::files::MAX_FILE_BYTES)
                    ),
                );
                return;
            }
        };
        let source = sources.add(dbc.file.value.clone(), text.clone());
        let parsed = match can_dbc::Dbc::try_from(text.as_str()) {
            Ok(d) => d,
            Err(e) => {
                let loc = match &e {
                    can_dbc::DbcError::Pest(p) => {
                        let (line, col) = match p.line_col {
                            pest_position::Pos(pos) | pest_position::Span(pos, _) => pos,
                        };
                        Loc::at_line_col(&text, line, col, source)
                    }
                    _ => Loc {
                        source,
                        ..dbc.file.loc
                    },
                };
                let first = match &e {
                    can_dbc::DbcError::Pest(p) => p.variant.message().to_string(),
                    other => other.to_string(),
                };
                self.err("rig.dbc.file", loc, format!("`{}` is not a valid DBC file: {first}", dbc.file.value), "fix the DBC syntax (BO_ <id> <name>: <size> <node>, SG_ <name> : <start>|<len>@<order><sign> (<factor>,<offset>) ...)");
                return;
            }
        };
        let mut ids: HashMap<u32, &str> = HashMap::new();
        for m in &parsed.messages {
            if let Some(first) = ids.insert(m.id.raw(), &m.name) {
                self.err(
                    "rig.dbc.file",
                    Loc {
                        source,
                        ..dbc.file.loc
                    },
                    format!(
                        "messages `{first}` and `{}` share id {:#X}",
                        m.name,
                        m.id.raw() & 0x1FFF_FFFF
                    ),
                    "every frame needs its own identifier",
                );
            }
        }
        let mut bound = Vec::new();
        for (q, target) in dbc.bindings.iter() {
            let p = format!("rig.dbc.bindings.{}", q.value);
            if let Some(b) = self.binding(q, &p, None) {
                if b.quantity == "sample_counter" {
                    // One binding per quantity cannot give every sensor
                    // message its own counter.
                    self.err(
                        &p,
                        q.loc,
                        "a DBC map cannot bind sample counters yet",
                        "bind `rig.sample_counter` in inline `rig.frames` (one per sensor frame), or leave it out",
                    );
                }
                bound.push(b);
            }
            let found = target.value.split_once('.').and_then(|(m, s)| {
                let msg = parsed.messages.iter().find(|x| x.name == m)?;
                Some((msg, msg.signals.iter().find(|x| x.name == s)?))
            });
            match found {
                Some((msg, sig)) => {
                    let order = match sig.byte_order {
                        can_dbc::ByteOrder::LittleEndian => ByteOrder::LittleEndian,
                        can_dbc::ByteOrder::BigEndian => ByteOrder::BigEndian,
                    };
                    let fits = u16::try_from(sig.start_bit)
                        .ok()
                        .zip(u16::try_from(sig.size).ok())
                        .zip(u8::try_from(msg.size).ok().filter(|s| *s <= 8));
                    let result = match fits {
                        Some(((start, len), dlc)) if (1..=64).contains(&len) => {
                            signal_bits(start, len, order, dlc).map(|_| ())
                        }
                        _ => Err(format!(
                            "start {} length {} in a {}-byte message",
                            sig.start_bit, sig.size, msg.size
                        )),
                    };
                    if let Err(why) = result {
                        self.err(
                            &p,
                            target.loc,
                            format!(
                                "DBC signal `{}` does not fit message `{}`: {why}",
                                sig.name, msg.name
                            ),
                            "fix the signal layout in the DBC file",
                        );
                    }
                }
                None => {
                    let all: Vec<String> = parsed
                        .messages
                        .iter()
                        .flat_map(|m| {
                            m.signals
                                .iter()
                                .map(move |s| format!("{}.{}", m.name, s.name))
                        })
                        .collect();
                    let hint = match did_you_mean(&target.value, all.iter().map(String::as_str)) {
                        Some(s) => format!("did you mean `{s}`?"),
                        None => format!("write `Message.Signal` as named in `{}`", dbc.file.value),
                    };
                    self.err(
                        &p,
                        target.loc,
                        format!("`{}` is not a signal of `{}`", target.value, dbc.file.value),
                        hint,
                    );
                }
            }
        }
        self.required_bindings(&bound, joints, dbc.file.loc, "rig.dbc.bindings");
    }
}
