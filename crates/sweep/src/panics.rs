//! A panic in one case's run becomes that case's message instead of ending the sweep.
//!
//! The run is wrapped in [`std::panic::catch_unwind`]. The default panic hook would still
//! print `thread '…' panicked at …` to stderr for every such case, in the middle of the
//! progress bar; a hook installed once per process instead keeps the message of a panic
//! raised inside [`catch`] (a thread-local flag says so) for the row, and hands every
//! other panic to the hook that was there before, unchanged.

use std::cell::{Cell, RefCell};
use std::panic::{self, UnwindSafe};
use std::sync::Once;

thread_local! {
    /// This thread is inside [`catch`]: its panic is a row's message.
    static CATCHING: Cell<bool> = const { Cell::new(false) };
    /// The message and place of the last panic caught on this thread.
    static CAUGHT: RefCell<Option<String>> = const { RefCell::new(None) };
}

static HOOK: Once = Once::new();

fn install_hook() {
    HOOK.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            if !CATCHING.with(Cell::get) {
                return previous(info);
            }
            let payload = info.payload();
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".into());
            let at = info
                .location()
                .map(|l| format!(" at {}:{}", l.file(), l.line()))
                .unwrap_or_default();
            let one_line = what.split_whitespace().collect::<Vec<_>>().join(" ");
            CAUGHT.with(|c| *c.borrow_mut() = Some(format!("{one_line}{at}")));
        }));
    });
}

/// `f()`, or the message of its panic: `panicked: MESSAGE at FILE:LINE (a bug of
/// safetrack; please report it with this case's values)`. Nothing is printed.
///
/// `f` must be [`UnwindSafe`]: a case's run borrows the case and its scenario immutably
/// and owns its simulation, which the unwinding drops, so nothing half-updated is seen
/// after a panic. (A case with `--keep-logs` may leave a partial log in its folder.)
pub fn catch<T>(f: impl FnOnce() -> T + UnwindSafe) -> Result<T, String> {
    install_hook();
    let was = CATCHING.with(|c| c.replace(true));
    let result = panic::catch_unwind(f);
    CATCHING.with(|c| c.set(was));
    result.map_err(|_| {
        let message = CAUGHT
            .with(|c| c.borrow_mut().take())
            .unwrap_or_else(|| "a panic without a message".into());
        format!(
            "panicked: {message} (a bug of safetrack; please report it with this case's values)"
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_is_its_message_and_the_thread_goes_on() {
        assert_eq!(catch(|| 7), Ok(7));
        let e = catch(|| -> u32 { panic!("index {} out of\nbounds", 3) }).unwrap_err();
        assert!(e.starts_with("panicked: index 3 out of bounds at "), "{e}");
        assert!(e.contains("panics.rs:"), "{e}");
        assert!(!e.contains('\n'));
        // Outside `catch` the flag is down again.
        assert!(!CATCHING.with(Cell::get));
        assert_eq!(catch(|| "again"), Ok("again"));
    }
}
