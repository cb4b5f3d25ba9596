//! The jobs' progress as bars on standard error (shown only on a terminal, after a while).

use std::sync::Mutex;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};

use crate::jobs::{Progress, Stage};

/// One bar at a time, styled by the stage it shows.
#[derive(Default)]
pub struct Bars(Mutex<Option<ProgressBar>>);

fn styled(template: &str, fallback: fn() -> ProgressStyle) -> ProgressStyle {
    ProgressStyle::with_template(template).unwrap_or_else(|_| fallback())
}

fn bar_of(stage: Stage, len: Option<u64>) -> ProgressBar {
    let counted = "{msg} {bar:30} {pos}/{len} [{elapsed_precise}, {eta} left]";
    let (bar, style, msg, tick) = match stage {
        Stage::Planning | Stage::Simulating => {
            let msg = if stage == Stage::Planning {
                "planning"
            } else {
                "simulating"
            };
            let style = styled(counted, ProgressStyle::default_bar);
            (
                ProgressBar::new(len.unwrap_or(0)),
                style,
                msg.to_string(),
                true,
            )
        }
        Stage::Runs => {
            let t = "{msg} {bar:30} {pos}/{len} [{per_sec}, {elapsed_precise}, {eta} left]";
            let style = styled(t, ProgressStyle::default_bar);
            (
                ProgressBar::new(len.unwrap_or(0)),
                style,
                "runs".into(),
                true,
            )
        }
        Stage::Campaign(strategy) => {
            let t = "{msg} {pos} retargets [{elapsed_precise}]";
            let style = styled(t, ProgressStyle::default_spinner);
            let msg = match strategy.is_empty() {
                true => "campaign".to_string(),
                false => format!("campaign ({strategy})"),
            };
            (ProgressBar::no_length(), style, msg, strategy.is_empty())
        }
        Stage::Rendering => {
            let t = "rendering {bar:30} {pos}/{len} frames, {msg} [{elapsed_precise}, {eta} left]";
            let style = styled(t, ProgressStyle::default_bar);
            (
                ProgressBar::new(len.unwrap_or(0)),
                style,
                String::new(),
                false,
            )
        }
    };
    bar.set_style(style);
    bar.set_message(msg);
    if tick {
        bar.enable_steady_tick(Duration::from_millis(250));
    }
    bar
}

impl Bars {
    fn with(&self, f: impl FnOnce(&ProgressBar)) {
        let held = self.0.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(bar) = held.as_ref() {
            f(bar);
        }
    }
}

impl Progress for Bars {
    fn begin(&self, stage: Stage, len: Option<u64>) {
        let bar = bar_of(stage, len);
        let old = self
            .0
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .replace(bar);
        if let Some(old) = old {
            old.finish_and_clear();
        }
    }

    fn advance(&self, n: u64) {
        self.with(|b| b.inc(n));
    }

    fn set_len(&self, len: u64) {
        self.with(|b| b.set_length(len));
    }

    fn set_position(&self, pos: u64) {
        self.with(|b| b.set_position(pos));
    }

    fn message(&self, text: String) {
        self.with(|b| b.set_message(text));
    }

    fn end(&self) {
        if let Some(bar) = self.0.lock().unwrap_or_else(|e| e.into_inner()).take() {
            bar.finish_and_clear();
        }
    }
}
