//! The limit lines the scopes draw: the ISO/TS 15066 limits of the body-region obstacles
//! on the force scope, and the colours of them and of the scaling's thresholds.

use eframe::egui::Color32;

/// One limit line of the force scope: its label and value (N), transient or quasi-static.
#[derive(Clone, Debug, PartialEq)]
pub struct ForceLimit {
    pub label: String,
    pub newtons: f64,
    pub transient: bool,
}

/// The limit lines of every obstacle whose region has limits: its transient limit (a
/// peak must stay under it) and its quasi-static one (the largest 0.5 s mean must),
/// labelled "NAME transient" and "NAME quasi-static". Objects (no limit) draw none.
pub fn force_limits(verdicts: &[sim::iso::Verdict]) -> Vec<ForceLimit> {
    let mut out = Vec::new();
    for v in verdicts {
        for (limit, transient, kind) in [
            (v.transient_limit, true, "transient"),
            (v.quasi_static_limit, false, "quasi-static"),
        ] {
            if let Some(newtons) = limit.filter(|l| l.is_finite()) {
                out.push(ForceLimit {
                    label: format!("{} {kind} {newtons:.0} N", v.name),
                    newtons,
                    transient,
                });
            }
        }
    }
    out
}

/// The colour of a limit line: the transient one red as tau_stop, the quasi-static one
/// orange as tau_low (the stronger bound the stronger colour).
pub fn limit_color(transient: bool) -> Color32 {
    threshold_color(transient)
}

/// The colour of a threshold line: tau_stop red, tau_low orange.
pub(super) fn threshold_color(stop: bool) -> Color32 {
    if stop {
        Color32::from_rgb(255, 90, 80)
    } else {
        Color32::from_rgb(240, 190, 80)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_body_region_draws_its_two_limits_and_an_object_none() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let sc = sim::Scenario::from_file(root.join("scenarios/chest.toml")).unwrap();
        let mut simulation = sim::Simulation::new(&sc).unwrap();
        simulation.tick();
        let (verdicts, _) = simulation.verdicts();
        let chest = verdicts.iter().find(|v| v.name == "chest").unwrap();
        let lines = force_limits(&verdicts);
        let transient = chest.transient_limit.unwrap();
        let quasi = chest.quasi_static_limit.unwrap();
        assert!(lines.contains(&ForceLimit {
            label: format!("chest transient {transient:.0} N"),
            newtons: transient,
            transient: true,
        }));
        assert!(lines.contains(&ForceLimit {
            label: format!("chest quasi-static {quasi:.0} N"),
            newtons: quasi,
            transient: false,
        }));
        // The box of box_on_table is an object: no limit to draw.
        let sc = sim::Scenario::from_file(root.join("scenarios/box_on_table.toml")).unwrap();
        let mut simulation = sim::Simulation::new(&sc).unwrap();
        simulation.tick();
        assert_eq!(force_limits(&simulation.verdicts().0), vec![]);
    }
}
