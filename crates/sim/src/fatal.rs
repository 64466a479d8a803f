//! MuJoCo's fatal errors (`mju_error`: stack or arena overflow, corrupt model data) returned as
//! [`SimError::MujocoFatal`] instead of ending the process.
//!
//! MuJoCo's default handler prints the error and calls `exit(1)`: one contact-rich step of one
//! sampled grasp would end a whole evaluation or synthesis run. MuJoCo's dispatcher keeps no
//! state across an error handler's call (its recursion guard is not set for errors, so that a
//! handler may leave by a non-local exit; its Python bindings throw through it), so the handler
//! installed here unwinds to the nearest [`step`] / [`forward`] call on the same thread, which
//! catches it and returns the message. MuJoCo's frames hold no destructors and libmujoco has
//! unwind tables; the two entry points are declared `C-unwind` below so the unwind is defined
//! on the Rust side.
//!
//! An error outside those two calls (model compilation, which reports through its own error
//! buffer, or another MuJoCo call) still prints and exits, as MuJoCo's default does: unwinding
//! into a caller declared plain `extern "C"` is undefined behaviour.
//!
//! After an error the `mjData` is left mid-step (its stack marks and contact arena are
//! inconsistent): reset it (`mj_resetData`, [`crate::Rollout::reset`]) before stepping it again.

use crate::error::SimError;
use mujoco_rs::mujoco_c::{mjData, mjLogMessage, mjModel, mju_setLogHandler};
use mujoco_rs::prelude::{MjData, MjtLogLevel, MjtLogTopic};
use mujoco_rs::wrappers::mj_model::traits::ModelType;
use std::cell::Cell;
use std::panic::AssertUnwindSafe;
use std::sync::Once;

// The same libmujoco symbols mujoco-rs binds, declared as possibly unwinding so that the unwind
// out of the error handler below is defined behaviour at this call site.
#[allow(clashing_extern_declarations)]
unsafe extern "C-unwind" {
    #[link_name = "mj_step"]
    fn mj_step_unwinding(m: *const mjModel, d: *mut mjData);
    #[link_name = "mj_forward"]
    fn mj_forward_unwinding(m: *const mjModel, d: *mut mjData);
}

thread_local! {
    /// How many guarded MuJoCo calls this thread is inside (0: an error must exit).
    static GUARDED_DEPTH: Cell<u32> = const { Cell::new(0) };
}

/// The unwind payload that carries a MuJoCo error message to [`guarded`].
struct MujocoFatal(String);

static INSTALL: Once = Once::new();

/// Installs the handler once per process. Called by [`crate::Scene`] construction, before any
/// thread steps, and again (a no-op) by every guarded call.
pub(crate) fn install_handler() {
    INSTALL.call_once(|| {
        // SAFETY: `on_message` has the C calling convention MuJoCo calls handlers with; it is
        // declared `C-unwind` because it unwinds on errors, which MuJoCo's C frames allow (see
        // the module docs). The transmute changes only the unwind annotation of the pointer
        // type, not the calling convention. `Once` makes this the only write of MuJoCo's
        // handler global by this program.
        unsafe {
            let handler: unsafe extern "C-unwind" fn(*const mjLogMessage) = on_message;
            let as_c: unsafe extern "C" fn(*const mjLogMessage) = std::mem::transmute(handler);
            mju_setLogHandler(Some(as_c));
        }
    });
}

/// MuJoCo's log handler: errors unwind inside a guarded call (exit outside one), warnings and
/// untopiced info go to stderr as MuJoCo's default prints them (without its MUJOCO_LOG.TXT file
/// in the working directory).
unsafe extern "C-unwind" fn on_message(raw: *const mjLogMessage) {
    // SAFETY: MuJoCo passes a valid message that lives for the whole call.
    let message = unsafe { &*raw };
    let text = message_text(message);
    match message.level() {
        MjtLogLevel::mjLOG_ERROR => {
            if GUARDED_DEPTH.with(Cell::get) > 0 {
                // `resume_unwind` skips the panic hook: the caller reports the error itself.
                std::panic::resume_unwind(Box::new(MujocoFatal(text)));
            }
            eprintln!("MuJoCo error: {text}");
            std::process::exit(1);
        }
        MjtLogLevel::mjLOG_WARNING => eprintln!("MuJoCo warning: {text}"),
        MjtLogLevel::mjLOG_INFO if message.topic() == MjtLogTopic::mjTOPIC_NONE => {
            eprintln!("MuJoCo: {text}")
        }
        _ => {}
    }
}

/// `func: subject` as MuJoCo's legacy handlers receive it. MuJoCo formats its own messages in
/// ASCII; anything else is replaced rather than panicking across the FFI boundary.
fn message_text(message: &mjLogMessage) -> String {
    let subject = std::panic::catch_unwind(AssertUnwindSafe(|| message.subject().to_owned()))
        .unwrap_or_else(|_| "(message text is not UTF-8)".into());
    let func = std::panic::catch_unwind(AssertUnwindSafe(|| message.func().map(str::to_owned)))
        .ok()
        .flatten();
    match func {
        Some(f) if !f.is_empty() => format!("{f}: {subject}"),
        _ => subject,
    }
}

/// Runs `f` (a MuJoCo call) so that a MuJoCo error inside it returns `Err(message)`.
fn guarded<R>(f: impl FnOnce() -> R) -> Result<R, String> {
    install_handler();
    GUARDED_DEPTH.with(|d| d.set(d.get() + 1));
    let result = std::panic::catch_unwind(AssertUnwindSafe(f));
    GUARDED_DEPTH.with(|d| d.set(d.get() - 1));
    match result {
        Ok(v) => Ok(v),
        Err(payload) => match payload.downcast::<MujocoFatal>() {
            Ok(fatal) => Err(fatal.0),
            // Not MuJoCo's: a genuine panic, passed on unchanged.
            Err(other) => std::panic::resume_unwind(other),
        },
    }
}

/// One `mj_step`; a MuJoCo error during it is [`SimError::MujocoFatal`] naming `stage`.
pub fn step<M: ModelType>(data: &mut MjData<M>, stage: &str) -> Result<(), SimError> {
    let model: *const mjModel = data.model().ffi();
    // SAFETY: `model` and `data` are the valid, matching pair the wrapper holds; mj_step only
    // writes `data`.
    let d: *mut mjData = unsafe { data.ffi_mut() };
    guarded(|| unsafe { mj_step_unwinding(model, d) }).map_err(|message| fatal(stage, message))
}

/// One `mj_forward`; a MuJoCo error during it is [`SimError::MujocoFatal`] naming `stage`.
pub fn forward<M: ModelType>(data: &mut MjData<M>, stage: &str) -> Result<(), SimError> {
    let model: *const mjModel = data.model().ffi();
    // SAFETY: as in `step`.
    let d: *mut mjData = unsafe { data.ffi_mut() };
    guarded(|| unsafe { mj_forward_unwinding(model, d) }).map_err(|message| fatal(stage, message))
}

fn fatal(stage: &str, message: String) -> SimError {
    SimError::MujocoFatal {
        stage: stage.into(),
        message,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mujoco_rs::wrappers::MjModel;

    /// Two spheres resting in a box: 16 kB of arena cannot hold the step's constraint data.
    const TINY_ARENA: &str = r#"<mujoco><size memory="16K"/><worldbody>
        <geom type="box" size="1 1 0.1"/>
        <body pos="0 0 0.2"><freejoint/><geom size="0.1"/></body>
        <body pos="0.05 0 0.45"><freejoint/><geom size="0.1"/></body>
        </worldbody></mujoco>"#;

    #[test]
    fn an_arena_overflow_is_an_error_and_the_process_goes_on() {
        let model = MjModel::from_xml_string(TINY_ARENA).expect("the scene compiles");
        let mut data = model.make_data();
        let mut first_error = None;
        for i in 0..200 {
            if let Err(e) = step(&mut data, "the overflow test") {
                first_error = Some((i, e));
                break;
            }
        }
        let (_, e) = first_error.expect("16 kB of arena overflows within 200 steps");
        let text = e.to_string();
        eprintln!("{text}");
        let lower = text.to_lowercase();
        assert!(
            matches!(e, SimError::MujocoFatal { .. })
                && text.contains("the overflow test")
                && ["memory", "stack", "arena"]
                    .iter()
                    .any(|w| lower.contains(w)),
            "the error names the stage and MuJoCo's reason: {text}"
        );
        // The thread is usable afterwards: a fresh model steps normally.
        let ok = MjModel::from_xml_string(
            r#"<mujoco><worldbody><body pos="0 0 1"><freejoint/><geom size="0.1"/></body></worldbody></mujoco>"#,
        )
        .expect("model");
        let mut d = ok.make_data();
        for _ in 0..50 {
            step(&mut d, "after the error").expect("a normal model steps");
        }
        assert!(d.qpos()[2] < 1.0, "the body fell: z = {}", d.qpos()[2]);
    }

    #[test]
    fn a_non_mujoco_panic_inside_a_guarded_call_is_not_swallowed() {
        let r = std::panic::catch_unwind(|| guarded(|| panic!("not MuJoCo's")));
        let payload = r.expect_err("the panic passes through");
        assert_eq!(payload.downcast_ref::<&str>(), Some(&"not MuJoCo's"));
        assert_eq!(
            GUARDED_DEPTH.with(Cell::get),
            0,
            "the guard depth is restored"
        );
    }
}
