//! One input line of `safetrack dynamics`, through the same function the command calls,
//! on builtin:sawyer (8 joints). An answer has no `null` (every number finite); an error
//! is one short line.
#![no_main]

use std::sync::OnceLock;

use dynamics::{Data, Model};
use libfuzzer_sys::fuzz_target;

fn sawyer() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(|| Model::load("builtin:sawyer").expect("builtin:sawyer loads"))
}

fuzz_target!(|data: &[u8]| {
    let model = sawyer();
    let mut d = Data::new(model);
    match dynamics::jsonl::evaluate_line(model, &mut d, data) {
        Ok(Some(answer)) => {
            let text = answer.to_string();
            assert!(!text.contains("null"), "a non-finite number: {text}");
        }
        // Only blank lines go unanswered.
        Ok(None) => assert!(std::str::from_utf8(data).is_ok_and(|t| t.trim().is_empty())),
        Err(e) => {
            let line = e.to_string();
            assert!(!line.contains('\n'), "two lines: {line:?}");
            assert!(line.len() < 2000, "{} bytes", line.len());
        }
    }
});
