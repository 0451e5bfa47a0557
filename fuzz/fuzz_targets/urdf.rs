//! The URDF loader on arbitrary bytes, with the limits `Model::load` applies to files.
//! A loaded model then runs every algorithm once at rest; a refused one must give one
//! short line. Either way: no panic, no hang, bounded memory.
#![no_main]

use dynamics::{Data, Model};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    match Model::from_urdf_bytes(data.to_vec(), "fuzz.urdf", None) {
        Ok(mut model) => {
            let n = model.dof();
            let mut d = Data::new(&model);
            let zero = vec![0.0; n];
            dynamics::inverse_dynamics(&model, &mut d, &zero, &zero, &zero, None);
            dynamics::mass_matrix(&model, &mut d, &zero);
            dynamics::coriolis_matrix(&model, &mut d, &zero, &zero);
            dynamics::forward_dynamics(&model, &mut d, &zero, &zero, &zero, None);
            dynamics::forward_kinematics(&model, &mut d, &zero);
            // Tree edits on what was loaded: removing a non-root link must keep a model.
            if let Some(link) = model.links().get(1).map(|l| l.name.clone()) {
                let _ = model.remove_body(&link);
            }
        }
        Err(e) => {
            let line = e.to_string();
            assert!(!line.contains('\n'), "two lines: {line:?}");
            // Values are cut to 40 characters and name lists to 12 names.
            assert!(
                line.len() < 2000,
                "{} bytes: {:?}",
                line.len(),
                &line[..200]
            );
        }
    }
});
