//! Valves and the hydraulic supply.

use super::*;

impl Validator {
    pub(super) fn valve(&mut self, v: &Valve, p: &str) {
        self.positive(
            &v.rated_flow,
            &format!("{p}.rated_flow"),
            "rated flow",
            false,
        );
        self.positive(
            &v.rated_drop,
            &format!("{p}.rated_drop"),
            "rated pressure drop",
            false,
        );
        self.positive(
            &v.bandwidth,
            &format!("{p}.bandwidth"),
            "spool bandwidth",
            false,
        );
        if self.positive(&v.damping, &format!("{p}.damping"), "spool damping", false)
            && v.damping.si > 2.0
        {
            self.warn(
                format!("{p}.damping"),
                v.damping.loc,
                format!("spool damping {} is unusually high", v.damping.si),
                "proportional valve spools have ζ ≈ 0.5–1.0",
            );
        }
        if let Some(s) = &v.saturation
            && !(s.si > 0.0 && s.si <= 1.0)
        {
            self.err(
                format!("{p}.saturation"),
                s.loc,
                format!("saturation {} is outside (0, 1]", s.si),
                "saturation is the largest spool opening as a fraction of full stroke",
            );
        }
        if let Some(d) = &v.deadband
            && !(0.0..0.5).contains(&d.si)
        {
            self.err(
                format!("{p}.deadband"),
                d.loc,
                format!("deadband {} is outside [0, 0.5)", d.si),
                "deadband is the spool overlap as a fraction of full stroke",
            );
        }
        self.opt_positive(
            &v.laminar_drop,
            &format!("{p}.laminar_drop"),
            "laminar pressure drop",
            false,
        );
        if v.rated_drop.si > 0.0 && (v.rated_drop.si < 1e5 || v.rated_drop.si > 1e7) {
            self.warn(
                format!("{p}.rated_drop"),
                v.rated_drop.loc,
                format!("rated drop {:.1} bar is unusual", v.rated_drop.si / 1e5),
                "valves are rated at 5 bar per edge, 35 bar or 70 bar; check the unit",
            );
        }
    }

    pub(super) fn hydraulics(&mut self, spec: &Spec) {
        let h = &spec.hydraulics;
        let tank = &h.tank;
        self.positive(tank, "hydraulics.tank", "tank pressure", true);
        match &h.supply.value {
            Supply::ConstantPressure(p) => {
                if self.positive(
                    p,
                    "hydraulics.supply.constant_pressure",
                    "supply pressure",
                    false,
                ) && p.si <= tank.si
                {
                    self.err(
                        "hydraulics.supply.constant_pressure",
                        p.loc,
                        format!(
                            "supply {:.2} MPa is not above tank {:.2} MPa",
                            p.si / 1e6,
                            tank.si / 1e6
                        ),
                        "the supply must exceed the tank pressure for oil to flow",
                    );
                }
                if p.si > 45e6 {
                    self.warn(
                        "hydraulics.supply.constant_pressure",
                        p.loc,
                        format!(
                            "supply {:.0} bar exceeds common component ratings",
                            p.si / 1e5
                        ),
                        "check the unit (bar vs MPa)",
                    );
                }
            }
            Supply::LoadSensing(ls) => {
                self.positive(
                    &ls.margin,
                    "hydraulics.supply.load_sensing.margin",
                    "load-sensing margin",
                    false,
                );
                if self.positive(
                    &ls.max_pressure,
                    "hydraulics.supply.load_sensing.max_pressure",
                    "maximum pressure",
                    false,
                ) && ls.max_pressure.si <= tank.si + ls.margin.si
                {
                    self.err(
                        "hydraulics.supply.load_sensing.max_pressure",
                        ls.max_pressure.loc,
                        "maximum pressure is not above tank + margin",
                        "the relief setting must exceed tank pressure plus the margin",
                    );
                }
            }
        }
        if self.positive(
            &h.bulk_modulus,
            "hydraulics.bulk_modulus",
            "bulk modulus",
            false,
        ) && !(0.2e9..=2.2e9).contains(&h.bulk_modulus.si)
        {
            self.warn(
                "hydraulics.bulk_modulus",
                h.bulk_modulus.loc,
                format!(
                    "bulk modulus {:.2} GPa is outside 0.2–2.2 GPa",
                    h.bulk_modulus.si / 1e9
                ),
                "effective β of mineral oil with hoses is about 0.7–1.4 GPa; check the unit",
            );
        }
        self.valve(&h.valves, "hydraulics.valves");
    }
}
