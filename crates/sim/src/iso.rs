//! ISO/TS 15066 Annex A: the body regions an obstacle can stand for, their force limits,
//! and the verdict of a run against them.
//!
//! Quasi-static limits are Table A.2's (N); transient limits are twice those (A.3.2); the
//! face and the skull/forehead allow no transient contact at all (A.3.2), so any contact
//! with them fails. The pressure limits (Table A.2, N/cm²) need the contact area, which a
//! rigid-body contact point does not give: they are not judged.

use serde::{Deserialize, Serialize};

/// A body region of ISO/TS 15066 Table A.2, or a rigid object with no limit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Region {
    #[default]
    Object,
    SkullForehead,
    Face,
    Neck,
    BackShoulders,
    Chest,
    Abdomen,
    Pelvis,
    UpperArm,
    LowerArm,
    HandsFingers,
    ThighsKnees,
    LowerLegs,
}

impl Region {
    /// Every region, in Table A.2's order (the object first).
    pub const ALL: [Region; 13] = [
        Region::Object,
        Region::SkullForehead,
        Region::Face,
        Region::Neck,
        Region::BackShoulders,
        Region::Chest,
        Region::Abdomen,
        Region::Pelvis,
        Region::UpperArm,
        Region::LowerArm,
        Region::HandsFingers,
        Region::ThighsKnees,
        Region::LowerLegs,
    ];

    /// The word a scenario file uses.
    pub fn word(self) -> &'static str {
        match self {
            Region::Object => "object",
            Region::SkullForehead => "skull_forehead",
            Region::Face => "face",
            Region::Neck => "neck",
            Region::BackShoulders => "back_shoulders",
            Region::Chest => "chest",
            Region::Abdomen => "abdomen",
            Region::Pelvis => "pelvis",
            Region::UpperArm => "upper_arm",
            Region::LowerArm => "lower_arm",
            Region::HandsFingers => "hands_fingers",
            Region::ThighsKnees => "thighs_knees",
            Region::LowerLegs => "lower_legs",
        }
    }

    /// Maximum permissible quasi-static force (N), Table A.2; `None` for an object.
    pub fn quasi_static_limit(self) -> Option<f64> {
        Some(match self {
            Region::Object => return None,
            Region::SkullForehead => 130.0,
            Region::Face => 65.0,
            Region::Neck => 150.0,
            Region::BackShoulders => 210.0,
            Region::Chest => 140.0,
            Region::Abdomen => 110.0,
            Region::Pelvis => 180.0,
            Region::UpperArm => 150.0,
            Region::LowerArm => 160.0,
            Region::HandsFingers => 140.0,
            Region::ThighsKnees => 220.0,
            Region::LowerLegs => 130.0,
        })
    }

    /// The region's body model of Annex A (Table A.3): its effective spring constant K
    /// (N/m; the table gives N/mm) and effective mass m_H (kg). `None` for an object.
    /// The two-body model of a free (transient) impact takes them with the robot's
    /// reflected mass m_R: reduced mass μ = (1/m_R + 1/m_H)⁻¹, peak force F = v √(μ K).
    pub fn body_model(self) -> Option<BodyModel> {
        let (k_n_per_mm, mass) = match self {
            Region::Object => return None,
            Region::SkullForehead => (150.0, 4.4),
            Region::Face => (75.0, 4.4),
            Region::Neck => (50.0, 1.2),
            Region::BackShoulders => (35.0, 40.0),
            Region::Chest => (25.0, 40.0),
            Region::Abdomen => (10.0, 40.0),
            Region::Pelvis => (25.0, 40.0),
            Region::UpperArm => (30.0, 3.0),
            Region::LowerArm => (40.0, 2.0),
            Region::HandsFingers => (75.0, 0.6),
            Region::ThighsKnees => (50.0, 75.0),
            Region::LowerLegs => (60.0, 75.0),
        };
        Some(BodyModel {
            stiffness: k_n_per_mm * 1e3,
            mass,
        })
    }

    /// Maximum permissible transient force (N): twice the quasi-static one (A.3.2), zero
    /// where transient contact is not permissible (face, skull and forehead).
    pub fn transient_limit(self) -> Option<f64> {
        match self {
            Region::Face | Region::SkullForehead => Some(0.0),
            r => r.quasi_static_limit().map(|f| 2.0 * f),
        }
    }
}

/// A body region's model for a free impact (ISO/TS 15066 Annex A).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyModel {
    /// Effective spring constant K (N/m).
    pub stiffness: f64,
    /// Effective mass m_H (kg).
    pub mass: f64,
}

impl BodyModel {
    /// Reduced mass μ = (1/m_R + 1/m_H)⁻¹ (kg) with a robot of reflected mass `m_r` (kg).
    pub fn reduced_mass(&self, m_r: f64) -> f64 {
        1.0 / (1.0 / m_r + 1.0 / self.mass)
    }

    /// The peak force of a free impact at relative speed `v` (m/s): F = v √(μ K) (N).
    pub fn impact_force(&self, m_r: f64, v: f64) -> f64 {
        v * (self.reduced_mass(m_r) * self.stiffness).sqrt()
    }

    /// The speed (m/s) at which a free impact reaches `force` (N): v = F / √(μ K).
    pub fn permissible_speed(&self, m_r: f64, force: f64) -> f64 {
        force / (self.reduced_mass(m_r) * self.stiffness).sqrt()
    }
}

/// One obstacle judged over a run. Every force here is the obstacle's contact force, the
/// one figure of a run (see [`ObstacleForces::observe`]): the largest patch force, the
/// normal force one link presses the obstacle with at one place, sampled at each control
/// tick (N).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Verdict {
    pub name: String,
    pub region: &'static str,
    /// The link whose patch carried the peak (by name); `None` if never touched.
    pub link: Option<String>,
    /// Largest contact force over the run (N): the transient figure.
    pub peak_contact_force: f64,
    /// Time of that tick (s); `None` if never touched.
    pub peak_time: Option<f64>,
    /// Largest mean of the contact force over any 0.5 s (N): the quasi-static figure.
    pub max_mean_contact_force_0_5s: f64,
    /// Relative normal speed of the link's surface towards the obstacle's at the first tick
    /// of contact (m/s, positive closing); `None` if never touched. The transient peak
    /// follows from it (power and force limiting).
    pub first_contact_speed: Option<f64>,
    /// The region's limits (N); `None` for an object.
    pub transient_limit: Option<f64>,
    pub quasi_static_limit: Option<f64>,
    /// Limit minus figure (N): negative fails. `transient_margin` is the transient limit
    /// minus the peak, `quasi_static_margin` the quasi-static limit minus the 0.5 s mean.
    pub transient_margin: Option<f64>,
    pub quasi_static_margin: Option<f64>,
    /// Power and force limiting, at the first contact: the robot's reflected mass at the
    /// patch along its normal (kg), the permissible speed there by the region's body model
    /// and transient limit (m/s), and the speed ratio `first_contact_speed /
    /// permissible_speed`: over 1, the two-body model predicts the transient limit is
    /// exceeded, and the arm must arrive this many times slower to pass. `None` for an
    /// object or an obstacle never touched (the ratio also where no contact is
    /// permissible: the face, the skull).
    pub reflected_mass: Option<f64>,
    pub permissible_speed: Option<f64>,
    pub speed_ratio: Option<f64>,
    /// Over the run, before and during contact: the largest approach speed of the robot's
    /// point nearest the body part (within `pfl.reach`) over the permissible speed at
    /// contact there, when (s), on which link, at what gap (m). Over 1 while apart, the
    /// arm was heading in faster than it may arrive; `None` if never within reach.
    pub max_speed_ratio: Option<f64>,
    pub max_speed_ratio_time: Option<f64>,
    pub max_speed_ratio_link: Option<String>,
    pub max_speed_ratio_gap: Option<f64>,
    /// `"pass"`, `"fail"`, `"no_limit"` for an object, or `"invalid"` for a run that
    /// diverged (its forces say nothing about the robot).
    pub verdict: &'static str,
}

/// Running figures of one obstacle, O(1) per tick and allocation-free: the peak and a
/// sliding 0.5 s window (a ring of the last window's per-tick forces).
#[derive(Clone, Debug)]
pub struct ObstacleForces {
    pub name: String,
    pub region: Region,
    /// Its body model (the region's unless the obstacle overrides K or m_H).
    body_model: Option<BodyModel>,
    peak: f64,
    peak_time: Option<f64>,
    /// The body whose patch carried the peak.
    peak_body: Option<usize>,
    first_speed: Option<f64>,
    first_reflected_mass: Option<f64>,
    ring: Vec<f64>,
    head: usize,
    filled: usize,
    sum: f64,
    best_mean: f64,
    touched: bool,
    /// The largest approach speed over permissible speed seen before or at contact:
    /// (ratio, time s, body, gap m).
    max_ratio: Option<(f64, f64, Option<usize>, f64)>,
}

/// One obstacle's contact at one control tick, from the contacts at the tick's state. A
/// patch is one link's contact with the obstacle (the points of all the link's shapes);
/// its force is the sum of their normal forces (N). Friction is left out: it slides along
/// the body and does not press it, and the limits of ISO/TS 15066 are on the pressing
/// force.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ObstacleSample {
    /// The obstacle's contact force (N): the largest patch force, what presses the body at
    /// one place. Two links pressing from opposite sides do not cancel.
    pub force: f64,
    /// The sum of the patch forces (N): all that presses the obstacle.
    pub force_sum: f64,
    /// The body of that patch (the index of the joint moving it), `None` for the base.
    pub body: Option<usize>,
    /// Relative normal speed at the patch (m/s, positive closing).
    pub approach_speed: f64,
    /// The patch's deepest point and its contact normal (m, world; unit).
    pub point: nalgebra::Vector3<f64>,
    pub normal: nalgebra::Vector3<f64>,
    /// The robot's reflected mass at that point along the normal (kg), filled by the
    /// loop at the first tick of contact only (it costs a mass matrix).
    pub reflected_mass: Option<f64>,
}

impl ObstacleForces {
    /// `window_ticks` periods make the 0.5 s window.
    pub fn new(name: &str, region: Region, window_ticks: usize) -> Self {
        Self {
            name: name.to_string(),
            region,
            body_model: region.body_model(),
            peak: 0.0,
            peak_time: None,
            peak_body: None,
            first_speed: None,
            first_reflected_mass: None,
            ring: vec![0.0; window_ticks.max(1)],
            head: 0,
            filled: 0,
            sum: 0.0,
            best_mean: 0.0,
            touched: false,
            max_ratio: None,
        }
    }

    /// With `body` as its body model (an obstacle's K and m_H overriding the region's).
    pub fn with_body_model(mut self, body: Option<BodyModel>) -> Self {
        self.body_model = body;
        self
    }

    pub fn reset(&mut self) {
        let n = self.ring.len();
        let body = self.body_model;
        *self = Self::new(&std::mem::take(&mut self.name), self.region, n).with_body_model(body);
    }

    /// Takes in the tick's approach at `t` (s): the approach speed of the robot's point
    /// nearest (or limiting most) over the permissible speed at contact there. Over 1,
    /// that point would meet the body part faster than the two-body model allows, were it
    /// to go on; the run's largest is kept with when, which link, and at what gap.
    pub fn observe_approach(&mut self, t: f64, s: &crate::pfl::PflSample) {
        let ratio = s.approach_speed / s.permissible_speed;
        if !(ratio.is_finite() && s.permissible_speed > 0.0) {
            return;
        }
        if self.max_ratio.is_none_or(|(r, ..)| ratio > r) {
            self.max_ratio = Some((ratio, t, s.body, s.gap));
        }
    }

    /// Takes in the tick at `t` (s).
    pub fn observe(&mut self, t: f64, tick: &ObstacleSample) {
        let force = tick.force;
        if force > 0.0 && !self.touched {
            self.first_speed = Some(tick.approach_speed);
            self.first_reflected_mass = tick.reflected_mass;
        }
        if force > self.peak {
            self.peak = force;
            self.peak_time = Some(t);
            self.peak_body = tick.body;
        }
        self.touched |= force > 0.0;
        let n = self.ring.len();
        self.sum += force - self.ring[self.head];
        self.ring[self.head] = force;
        self.head = (self.head + 1) % n;
        self.filled = (self.filled + 1).min(n);
        // The mean over a full window; a run shorter than the window averages over its
        // length, which still bounds what any 0.5 s could hold.
        let mean = self.sum.max(0.0) / n as f64;
        self.best_mean = self.best_mean.max(mean);
    }

    /// Touched in a tick observed so far.
    pub fn touched(&self) -> bool {
        self.touched
    }

    /// The verdict so far; `valid` is false for a run that diverged (`"invalid"`), and
    /// `link_name` names a body.
    pub fn verdict(&self, valid: bool, link_name: impl Fn(Option<usize>) -> String) -> Verdict {
        let (tl, ql) = (
            self.region.transient_limit(),
            self.region.quasi_static_limit(),
        );
        let tm = tl.map(|l| l - self.peak);
        let qm = ql.map(|l| l - self.best_mean);
        let verdict = match (tl, ql) {
            _ if !valid => "invalid",
            (None, None) => "no_limit",
            _ if tl == Some(0.0) && self.touched => "fail",
            _ if tl == Some(0.0) => "pass",
            _ if tm.is_some_and(|m| m < 0.0) || qm.is_some_and(|m| m < 0.0) => "fail",
            _ => "pass",
        };
        let body = self.body_model;
        let permissible = match (body, self.first_reflected_mass, tl) {
            (Some(b), Some(m_r), Some(f)) => Some(b.permissible_speed(m_r, f)),
            _ => None,
        };
        let speed_ratio = match (self.first_speed, permissible) {
            (Some(v), Some(p)) if p > 0.0 => Some(v / p),
            _ => None,
        };
        let ratio = self.max_ratio;
        Verdict {
            max_speed_ratio: ratio.map(|r| r.0),
            max_speed_ratio_time: ratio.map(|r| r.1),
            max_speed_ratio_link: ratio.map(|r| link_name(r.2)),
            max_speed_ratio_gap: ratio.map(|r| r.3),
            reflected_mass: body.and(self.first_reflected_mass),
            permissible_speed: permissible,
            speed_ratio,
            name: self.name.clone(),
            region: self.region.word(),
            link: self.touched.then(|| link_name(self.peak_body)),
            peak_contact_force: self.peak,
            peak_time: self.peak_time,
            max_mean_contact_force_0_5s: self.best_mean,
            first_contact_speed: self.first_speed,
            transient_limit: tl,
            quasi_static_limit: ql,
            transient_margin: tm,
            quasi_static_margin: qm,
            verdict,
        }
    }
}

/// The run's verdict over its obstacles: `"invalid"` if the run diverged (any obstacle
/// then is), `"fail"` if any fails, `"pass"` if any region was judged and none failed,
/// `"no_limit"` when every obstacle is an object.
pub fn overall(verdicts: &[Verdict], valid: bool) -> &'static str {
    if !valid {
        "invalid"
    } else if verdicts.iter().any(|v| v.verdict == "fail") {
        "fail"
    } else if verdicts.iter().any(|v| v.verdict == "pass") {
        "pass"
    } else {
        "no_limit"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_are_table_a2() {
        assert_eq!(Region::LowerArm.quasi_static_limit(), Some(160.0));
        assert_eq!(Region::LowerArm.transient_limit(), Some(320.0));
        assert_eq!(Region::Face.transient_limit(), Some(0.0));
        assert_eq!(Region::Object.quasi_static_limit(), None);
        for r in Region::ALL {
            let w: Region = toml::Value::String(r.word().into()).try_into().unwrap();
            assert_eq!(w, r);
        }
    }

    #[test]
    fn window_mean_and_peak_decide() {
        // 1 ms periods, a 500-period window: 400 N for 10 periods is a transient that
        // passes the quasi-static test of the lower arm (mean 8 N) but fails its 320 N.
        let mut f = ObstacleForces::new("arm", Region::LowerArm, 500);
        for k in 0..2000 {
            let force = if (100..110).contains(&k) { 400.0 } else { 0.0 };
            f.observe_at(&tick(k, force));
        }
        let v = f.verdict(true, name);
        assert_eq!(v.peak_contact_force, 400.0);
        assert_eq!(v.peak_time, Some(0.1));
        assert_eq!(v.first_contact_speed, Some(0.25));
        assert_eq!(v.link.as_deref(), Some("link3"));
        assert!((v.max_mean_contact_force_0_5s - 8.0).abs() < 1e-9);
        assert_eq!(v.verdict, "fail");
        assert!((v.transient_margin.unwrap() + 80.0).abs() < 1e-9);
        // 170 N held for a second: the 0.5 s mean fails the 160 N quasi-static limit.
        let mut f = ObstacleForces::new("arm", Region::LowerArm, 500);
        for k in 0..1000 {
            f.observe_at(&tick(k, 170.0));
        }
        assert_eq!(f.verdict(true, name).verdict, "fail");
        let mut f = ObstacleForces::new("arm", Region::LowerArm, 500);
        for k in 0..1000 {
            f.observe_at(&tick(k, 150.0));
        }
        assert_eq!(f.verdict(true, name).verdict, "pass");
        // A diverged run is never a pass.
        assert_eq!(f.verdict(false, name).verdict, "invalid");
        let v = [f.verdict(true, name)];
        assert_eq!((overall(&v, true), overall(&v, false)), ("pass", "invalid"));
        let mut f = ObstacleForces::new("cheek", Region::Face, 500);
        f.observe_at(&tick(0, 0.5));
        assert_eq!(f.verdict(true, name).verdict, "fail");
        let o = ObstacleForces::new("box", Region::Object, 500);
        assert_eq!(o.verdict(true, name).verdict, "no_limit");
        assert_eq!(o.verdict(true, name).link, None);
    }

    /// The body model's figures by hand: a lower arm (K = 40 N/mm, m_H = 2 kg) hit by an
    /// arm of 4 kg reflected mass: μ = 4/3 kg, √(μ K) = √(53 333) = 230.9 N·s/m, so
    /// 320 N is reached at 1.386 m/s.
    #[test]
    fn the_permissible_speed_is_the_two_body_models() {
        let b = Region::LowerArm.body_model().unwrap();
        assert_eq!((b.stiffness, b.mass), (40_000.0, 2.0));
        assert!((b.reduced_mass(4.0) - 4.0 / 3.0).abs() < 1e-12);
        let v = b.permissible_speed(4.0, 320.0);
        assert!((v - 320.0 / (4.0f64 / 3.0 * 40_000.0).sqrt()).abs() < 1e-12);
        assert!((v - 1.3856).abs() < 1e-4, "{v}");
        assert!((b.impact_force(4.0, v) - 320.0).abs() < 1e-9);
        assert_eq!(Region::Object.body_model(), None);
        // The verdict of a touch at 0.25 m/s with 4 kg reflected.
        let mut f = ObstacleForces::new("arm", Region::LowerArm, 500);
        f.observe_at(&tick(0, 10.0));
        let v = f.verdict(true, name);
        assert_eq!(v.reflected_mass, Some(4.0));
        let p = v.permissible_speed.unwrap();
        assert!((p - 1.3856).abs() < 1e-4);
        assert!((v.speed_ratio.unwrap() - 0.25 / p).abs() < 1e-12);
        let o = ObstacleForces::new("box", Region::Object, 500);
        assert_eq!(o.verdict(true, name).permissible_speed, None);
    }

    /// Tick `k` of 1 ms periods on link 3, closing at 0.25 m/s.
    fn tick(k: usize, force: f64) -> (f64, ObstacleSample) {
        let s = ObstacleSample {
            force,
            force_sum: force,
            body: Some(3),
            approach_speed: 0.25,
            reflected_mass: Some(4.0),
            ..ObstacleSample::default()
        };
        (k as f64 * 1e-3, s)
    }

    impl ObstacleForces {
        fn observe_at(&mut self, (t, s): &(f64, ObstacleSample)) {
            self.observe(*t, s);
        }
    }

    fn name(body: Option<usize>) -> String {
        format!("link{}", body.unwrap_or(0))
    }
}
