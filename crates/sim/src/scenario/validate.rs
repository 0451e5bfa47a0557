//! Validation of a scenario: every rule a field must obey, named by its field. The rules
//! of the control parameters themselves live in `control::params`, shared with the live
//! setters.

use control::params::{self, ParamError};

use super::{ranges, Scenario, ScenarioError, MAX_TICKS};

impl Scenario {
    /// Checks everything that does not need the robot model: finite numbers, positive
    /// durations and periods, `tau_stop > tau_low`, a non-zero normal, consistent lengths.
    /// Model-dependent checks (vector lengths vs the robot's joints, frame names) happen in
    /// [`Scenario::validate_for_model`], which `Simulation::new` calls.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let e = |f: &str, m: String| Err(self.error_at(f, m));
        // A rule of `control::params`, its refusal located at `section.param`.
        let rule = |section: &str, r: Result<(), ParamError>| {
            r.map_err(|err| self.error_at(&format!("{section}.{}", err.param()), err.problem()))
        };
        let finite = |f: &str, v: &[f64]| -> Result<(), ScenarioError> {
            match v.iter().position(|x| !x.is_finite()) {
                Some(i) if v.len() > 1 => e(f, format!("entry {i} is {}, must be finite", v[i])),
                Some(i) => e(f, format!("is {}, must be a finite number", v[i])),
                None => Ok(()),
            }
        };
        let positive = |f: &str, v: f64, unit: &'static str| {
            params::positive("", v, unit).map_err(|err| self.error_at(f, err.problem()))
        };
        let non_negative = |f: &str, v: f64, unit: &'static str| {
            params::non_negative("", v, unit).map_err(|err| self.error_at(f, err.problem()))
        };
        // A physical range of `ranges` (lengths, positions, speeds), located at `f`.
        let range = |f: &str, r: Result<(), String>| r.map_err(|m| self.error_at(f, m));

        let r = &self.robot;
        if r.urdf.trim().is_empty() {
            return e(
                "robot.urdf",
                "is empty; give a URDF path or builtin:sawyer".into(),
            );
        }
        finite("robot.gravity", &r.gravity)?;
        self.validate_disturbances()?;

        let t = &self.trajectory;
        finite("trajectory.q0", &t.q0)?;
        finite("trajectory.q1", &t.q1)?;
        if t.q0.is_empty() {
            return e("trajectory.q0", "is empty; give one angle per joint".into());
        }
        if t.q1.len() != t.q0.len() {
            return e(
                "trajectory.q1",
                format!("has {} entries but q0 has {}", t.q1.len(), t.q0.len()),
            );
        }
        non_negative("trajectory.t_start", t.t_start, "s")?;
        positive("trajectory.duration", t.duration, "s")?;

        let c = &self.controller;
        rule(
            "controller",
            params::check_gains(c.natural_frequency, c.damping_ratio),
        )?;
        rule("controller", params::check_period(c.period))?;

        let s = &self.scaling;
        rule("scaling", params::check_thresholds(s.tau_low, s.tau_stop))?;
        rule("scaling", params::check_rate(s.rate))?;
        rule(
            "scaling",
            params::check_observer_gain(s.observer_gain, c.period),
        )?;
        rule(
            "scaling",
            control::reaction_law::check_dynamics(s.bandwidth, s.damping, c.period),
        )?;
        rule("reaction", self.reaction.params().check())?;

        let k = &self.contact;
        if k.frame.trim().is_empty() {
            return e(
                "contact.frame",
                "is empty; name a frame of the robot".into(),
            );
        }
        finite("contact.offset", &k.offset)?;
        range("contact.offset", ranges::position(&k.offset))?;
        positive("contact.radius", k.radius, "m")?;
        range("contact.radius", ranges::length(k.radius))?;
        non_negative("contact.stiffness", k.stiffness, "N/m")?;
        non_negative("contact.damping", k.damping, "N·s/m")?;
        positive("contact.ramp", k.ramp, "m")?;
        range("contact.ramp", ranges::length(k.ramp))?;
        non_negative("contact.friction", k.friction, "dimensionless")?;
        positive("contact.slip_velocity", k.slip_velocity, "m/s")?;
        range("contact.slip_velocity", ranges::speed(k.slip_velocity))?;

        let o = &self.obstacle;
        finite("obstacle.point", &o.point)?;
        range("obstacle.point", ranges::position(&o.point))?;
        finite("obstacle.normal", &o.normal)?;
        let n2: f64 = o.normal.iter().map(|v| v * v).sum();
        if n2.sqrt() < 1e-12 {
            return e(
                "obstacle.normal",
                "is zero; give a direction pointing towards the robot".into(),
            );
        }
        range("obstacle.normal", ranges::direction(&o.normal))?;
        let mut t_prev = f64::NEG_INFINITY;
        let mut p_prev = o.point;
        for (i, kf) in o.keyframes.iter().enumerate() {
            let f = format!("obstacle.keyframes[{i}]");
            non_negative(&format!("{f}.t"), kf.t, "s")?;
            finite(&format!("{f}.point"), &kf.point)?;
            range(&format!("{f}.point"), ranges::position(&kf.point))?;
            if kf.t <= t_prev {
                return e(
                    &format!("{f}.t"),
                    format!(
                        "keyframe times must increase strictly ({} after {t_prev})",
                        kf.t
                    ),
                );
            }
            // The plane moves from `point` at t = 0 to the first keyframe, then on.
            let dt = kf.t - t_prev.max(0.0);
            range(
                &format!("{f}.t"),
                ranges::segment_speed(&p_prev, &kf.point, dt),
            )?;
            t_prev = kf.t;
            p_prev = kf.point;
        }

        let m = &self.simulation;
        positive("simulation.duration", m.duration, "s")?;
        if m.substeps == 0 {
            return e("simulation.substeps", "must be at least 1".into());
        }
        positive("simulation.max_steps", m.max_steps, "steps")?;
        if m.log_every == 0 {
            return e("simulation.log_every", "must be at least 1".into());
        }
        if m.duration / c.period > MAX_TICKS {
            return e(
                "simulation.duration",
                format!(
                    "asks for {:.0} control ticks (duration / period), more than {MAX_TICKS:.0}",
                    m.duration / c.period
                ),
            );
        }

        let p = &self.plant;
        for (f, v) in [
            ("plant.viscous_friction", &p.viscous_friction),
            ("plant.coulomb_friction", &p.coulomb_friction),
        ] {
            finite(f, v)?;
            if let Some(x) = v.iter().find(|x| **x < 0.0) {
                return e(f, format!("must not be negative, got {x}"));
            }
        }
        positive("plant.coulomb_velocity", p.coulomb_velocity, "rad/s")?;
        non_negative("plant.payload_mass", p.payload_mass, "kg")?;
        finite("plant.payload_offset", &p.payload_offset)?;
        range("plant.payload_offset", ranges::position(&p.payload_offset))?;

        let n = &self.sensors;
        non_negative("sensors.position_noise", n.position_noise, "rad")?;
        non_negative("sensors.velocity_noise", n.velocity_noise, "rad/s")?;
        positive("live.max_offset_speed", self.live.max_offset_speed, "m/s")?;
        range(
            "live.max_offset_speed",
            ranges::speed(self.live.max_offset_speed),
        )?;
        let pfl = &self.pfl;
        non_negative("pfl.margin", pfl.margin, "m")?;
        range("pfl.margin", ranges::coordinate(pfl.margin))?;
        positive("pfl.deceleration", pfl.deceleration, "m/s²")?;
        non_negative("pfl.latency", pfl.latency, "s")?;
        positive("pfl.reach", pfl.reach, "m")?;
        range("pfl.reach", ranges::length(pfl.reach))?;
        let no_links = matches!(&self.collision.links, super::collision::LinkSelection::Keyword(k) if k == "none");
        if pfl.enabled && (self.obstacles.is_empty() || no_links) {
            return e(
                "pfl.enabled",
                "needs the robot's collision shapes: set collision.links (\"all\" or link \
                 names) and give the body regions as [[obstacles]]"
                    .into(),
            );
        }
        self.validate_collision()?;
        self.timed_events().map(|_| ())
    }

    /// Checks against the robot: one entry per joint in q0, q1 and the friction vectors,
    /// and a contact frame the robot has. `dof` and `frame_names` come from the model.
    pub fn validate_for_model(
        &self,
        dof: usize,
        frame_names: &[&str],
    ) -> Result<(), ScenarioError> {
        let len = |f: &str, v: &[f64], allow_empty: bool| {
            if v.len() == dof || (allow_empty && v.is_empty()) {
                Ok(())
            } else {
                Err(self.error_at(
                    f,
                    format!("has {} entries but the robot has {dof} joints", v.len()),
                ))
            }
        };
        len("trajectory.q0", &self.trajectory.q0, false)?;
        len("trajectory.q1", &self.trajectory.q1, false)?;
        len("plant.viscous_friction", &self.plant.viscous_friction, true)?;
        len("plant.coulomb_friction", &self.plant.coulomb_friction, true)?;
        let frame = self.contact.frame.as_str();
        if !frame_names.contains(&frame) {
            let near = dynamics::nearest_names(frame, frame_names.iter().copied());
            let hint = if near.is_empty() {
                String::new()
            } else {
                format!("; did you mean {}?", near.join(", "))
            };
            return Err(self.error_at(
                "contact.frame",
                format!("the robot has no frame \"{frame}\"{hint}"),
            ));
        }
        // Every link is a frame of the same name.
        self.validate_collision_for_model(frame_names)
    }
}

#[cfg(test)]
mod tests {
    use crate::scenario::*;

    fn invalid(text: &str) -> ScenarioError {
        Scenario::from_toml_str(text, "bad.toml")
            .unwrap()
            .validate()
            .unwrap_err()
    }

    #[test]
    fn semantic_errors_name_field_and_line() {
        let e = invalid("[scaling]\ntau_low = 5.0\ntau_stop = 4.0\n");
        assert_eq!(
            (e.line, e.field.as_str()),
            (Some(3), "scaling.tau_stop"),
            "{e}"
        );
        let e = invalid("[simulation]\n\nduration = -1.0\n");
        assert_eq!((e.line, e.field.as_str()), (Some(3), "simulation.duration"));
        assert!(e.to_string().contains("positive"));
        let e = invalid("[controller]\nperiod = -0.001\n");
        assert_eq!(e.field, "controller.period");
        let e = invalid("[obstacle]\nnormal = [0, 0, 0]\n");
        assert_eq!((e.line, e.field.as_str()), (Some(2), "obstacle.normal"));
        let e = invalid("[trajectory]\nq0 = [0, nan, 0, 0, 0, 0, 0]\n");
        assert_eq!(e.field, "trajectory.q0");
        assert!(e.message.contains("finite"), "{e}");
        let e = invalid("[contact]\nradius = inf\n");
        assert_eq!(e.field, "contact.radius");
        let e = invalid("[trajectory]\nq1 = [0, 0]\n");
        assert_eq!(e.field, "trajectory.q1");
        let e = invalid("[obstacle]\nkeyframes = [\n  { t = 2.0, point = [0.7, 0, 0] },\n  { t = 1.0, point = [0.7, 0, 0] },\n]\n");
        assert_eq!(
            (e.line, e.field.as_str()),
            (Some(4), "obstacle.keyframes[1].t"),
            "{e}"
        );
    }

    /// Sizes, positions and speeds beyond the physical range (`ranges`) are errors of
    /// their field: 1e200 m made the collision library panic.
    #[test]
    fn lengths_positions_and_speeds_out_of_range_are_located() {
        for (text, line, field, needle) in [
            (
                "[contact]\nradius = 1e200\n",
                2,
                "contact.radius",
                "is 1e200 m, must be from 1e-6 to 1e3 m",
            ),
            (
                "[contact]\noffset = [0, 0, 1e4]\n",
                2,
                "contact.offset",
                "entry 2 is 10000.0 m",
            ),
            ("[contact]\nramp = 1e-9\n", 2, "contact.ramp", "is 1e-9 m"),
            (
                "[obstacle]\npoint = [1e300, 0, 0]\n",
                2,
                "obstacle.point",
                "within ±1e3 m",
            ),
            (
                "[obstacle]\nnormal = [1e200, 0, 0]\n",
                2,
                "obstacle.normal",
                "finite non-zero",
            ),
            (
                "[obstacle]\nkeyframes = [{ t = 0.001, point = [10, 0, 0] }]\n",
                2,
                "obstacle.keyframes[0].t",
                "m/s; at most 1e3 m/s",
            ),
            (
                "[plant]\npayload_offset = [0, -1e5, 0]\n",
                2,
                "plant.payload_offset",
                "entry 1",
            ),
            (
                "[live]\nmax_offset_speed = 1e4\n",
                2,
                "live.max_offset_speed",
                "at most 1e3 m/s",
            ),
        ] {
            let e = invalid(text);
            assert_eq!((e.line, e.field.as_str()), (Some(line), field), "{e}");
            assert!(e.message.contains(needle), "{e}");
        }
    }

    #[test]
    fn model_checks_name_the_field() {
        let sc =
            Scenario::from_toml_str("[trajectory]\nq0 = [0, 0]\nq1 = [0, 0]\n", "f.toml").unwrap();
        let e = sc.validate_for_model(7, &["right_hand"]).unwrap_err();
        assert_eq!((e.line, e.field.as_str()), (Some(2), "trajectory.q0"));
        assert!(e.message.contains("7 joints"));
        let sc = Scenario::from_toml_str("[contact]\nframe = \"right_hnd\"\n", "f.toml").unwrap();
        let e = sc
            .validate_for_model(7, &["right_hand", "base"])
            .unwrap_err();
        assert_eq!((e.line, e.field.as_str()), (Some(2), "contact.frame"));
        assert!(e.message.contains("right_hnd"));
        assert!(e.message.contains("did you mean \"right_hand\""), "{e}");
    }
}
