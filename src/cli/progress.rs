//! Progress on stderr for work that takes more than a moment: a bar (indicatif) that appears
//! after a second, only when stderr is a terminal, fed from the control's count of outputs
//! done (or, for a run of outputs of M candidates, of candidates drawn: the work), and
//! cleared when the work ends.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use ris_lab::core::parallel::Control;

/// Delay before a bar appears: quick work shows none.
const DELAY: Duration = Duration::from_secs(1);

/// A bar that follows `control.done()` towards `total` until dropped.
pub struct Watch {
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

/// Starts following `control` (outputs done out of `total`, called `unit`) for `what`.
pub fn watch(control: &Arc<Control>, total: u64, unit: &'static str, what: String) -> Watch {
    follow(control, total, unit, what, Control::done)
}

/// Starts following a run of `n` outputs of `m` candidates each in candidates drawn
/// ([`Control::candidates`]): one output of 4·10⁹ candidates moves the bar as it is drawn,
/// and the time left is that of the work.
pub fn watch_candidates(control: &Arc<Control>, m: u64, n: u64, what: String) -> Watch {
    follow(
        control,
        m.saturating_mul(n),
        "candidates",
        what,
        move |c: &Control| c.candidates(m),
    )
}

/// A bar of `total` steps called `unit` following `position(control)`.
fn follow(
    control: &Arc<Control>,
    total: u64,
    unit: &'static str,
    what: String,
    position: impl Fn(&Control) -> u64 + Send + 'static,
) -> Watch {
    let stop = Arc::new(AtomicBool::new(false));
    let thread = {
        let stop = stop.clone();
        let control = control.clone();
        let start = position(&control);
        std::thread::Builder::new()
            .name("progress".into())
            .spawn(move || {
                let began = Instant::now();
                while began.elapsed() < DELAY {
                    if stop.load(Ordering::Relaxed) {
                        return;
                    }
                    std::thread::sleep(Duration::from_millis(20));
                }
                let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
                if let Ok(style) = ProgressStyle::with_template(&format!(
                    "{{msg}} {{bar:30}} {{human_pos}}/{{human_len}} {unit} ({{eta}} left, Ctrl+C stops)"
                )) {
                    bar.set_style(style);
                }
                bar.set_message(what);
                while !stop.load(Ordering::Relaxed) {
                    bar.set_position(position(&control).saturating_sub(start).min(total));
                    std::thread::sleep(Duration::from_millis(100));
                }
                bar.finish_and_clear();
            })
            .ok()
    };
    Watch { stop, thread }
}

impl Drop for Watch {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// A bar for steps counted by the caller (`set`), shown like [`watch`]'s.
pub struct Bar {
    count: Arc<Control>,
    _watch: Watch,
}

impl Bar {
    /// A bar of `total` steps called `unit`, for `what`.
    pub fn new(total: u64, unit: &'static str, what: String) -> Bar {
        let count = Arc::new(Control::new());
        let watch = watch(&count, total, unit, what);
        Bar {
            count,
            _watch: watch,
        }
    }

    /// `done` steps are done.
    pub fn set(&self, done: u64) {
        self.count.add_done(done.saturating_sub(self.count.done()));
    }
}
