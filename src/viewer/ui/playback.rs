//! Playback: the time shown, playing or not, its speed and looping; the timeline at the bottom
//! of the window (phases, rotation boundaries or a campaign's retargets, the cursor) and the
//! playback buttons.

use egui::{Color32, Rect, RichText, Sense, Ui, pos2, vec2};

use super::shown::Shown;
use crate::viewer::command::Command;

/// Playback speeds (times real time) of the slider and the script.
pub(crate) const SPEED_RANGE: (f64, f64) = (0.1, 1000.0);

/// The time and how it moves.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Playback {
    pub t: f64,
    pub playing: bool,
    /// Times real time.
    pub speed: f64,
    pub looping: bool,
}

impl Default for Playback {
    fn default() -> Self {
        Self {
            t: 0.0,
            playing: false,
            speed: 1.0,
            looping: true,
        }
    }
}

impl Playback {
    /// Goes to `t`, within the `duration`.
    pub fn set_time(&mut self, t: f64, duration: f64) {
        self.t = if t.is_finite() {
            t.clamp(0.0, duration)
        } else {
            0.0
        };
    }

    /// One step of the arrow keys: a frame at 60 frames/s of the current speed, at least 1/1000
    /// of the maneuver.
    pub fn step(&self, duration: f64) -> f64 {
        (self.speed / 60.0).max(duration / 1000.0)
    }

    pub fn set_speed(&mut self, s: f64) {
        self.speed = s.clamp(SPEED_RANGE.0, SPEED_RANGE.1);
    }

    /// Play or pause; from the end, play starts again.
    pub fn toggle(&mut self, duration: f64) {
        if !self.playing && self.t >= duration {
            self.t = 0.0;
        }
        self.playing = !self.playing;
    }

    /// Advances by `dt` seconds of wall time: loops, or stops at the end.
    pub fn advance(&mut self, dt: f64, duration: f64) {
        if !self.playing {
            return;
        }
        let mut t = self.t + dt * self.speed;
        if t >= duration {
            if self.looping && duration > 0.0 {
                t %= duration;
            } else {
                t = duration;
                self.playing = false;
            }
        }
        self.t = t;
    }

    /// The timeline: the bar and the row of buttons under it (`selected`: the spacecraft a
    /// swarm's snapshot holds besides its usual ones).
    pub fn ui(
        &self,
        ui: &mut Ui,
        (shown, selected): (&Shown, Option<usize>),
        out: &mut Vec<Command>,
    ) {
        ui.add_space(4.0);
        self.bar(ui, shown, out);
        ui.add_space(3.0);
        // Wraps onto a second row in a narrow window (the panel grows to fit).
        ui.horizontal_wrapped(|ui| self.buttons(ui, (shown, selected), out));
    }

    /// The bar: phases shaded, rotation boundaries marked, the cursor; a click or drag scrubs.
    fn bar(&self, ui: &mut Ui, shown: &Shown, out: &mut Vec<Command>) {
        let d = shown.duration();
        let (bar, resp) =
            ui.allocate_exact_size(vec2(ui.available_width(), 20.0), Sense::click_and_drag());
        let painter = ui.painter_at(bar);
        painter.rect_filled(bar, 3.0, Color32::from_rgb(30, 34, 44));
        let x_of = |t: f64| bar.min.x + (t / d.max(1e-12)) as f32 * bar.width();
        for (t0, t1, p) in shown.planned.timeline.phase_spans() {
            let r = Rect::from_min_max(
                pos2(x_of(t0), bar.min.y + 3.0),
                pos2(x_of(t1), bar.max.y - 3.0),
            );
            painter.rect_filled(r, 0.0, crate::render::phase_color(p));
        }
        let bounds = &shown.planned.statics.info.rotation_boundaries;
        if shown.planned.strategy.is_some() {
            retarget_ticks(&painter, bar, bounds);
        } else {
            for &b in bounds {
                let x = x_of(b);
                painter.line_segment(
                    [pos2(x, bar.min.y), pos2(x, bar.max.y)],
                    egui::Stroke::new(2.0, Color32::from_rgb(230, 230, 240)),
                );
            }
        }
        let x = x_of(self.t);
        painter.line_segment(
            [pos2(x, bar.min.y - 1.0), pos2(x, bar.max.y + 1.0)],
            egui::Stroke::new(3.0, Color32::from_rgb(255, 210, 80)),
        );
        if (resp.dragged() || resp.clicked())
            && let Some(p) = resp.interact_pointer_pos()
        {
            let f = ((p.x - bar.min.x) / bar.width().max(1.0)).clamp(0.0, 1.0) as f64;
            out.push(Command::Scrub(f * d));
        }
    }

    /// Start, step, play, step, end; loop, speed and where the time is.
    fn buttons(&self, ui: &mut Ui, now: (&Shown, Option<usize>), out: &mut Vec<Command>) {
        let play = if self.playing { "Pause" } else { "Play" };
        let buttons = [
            ("|<", "start (Home)", Command::ToStart),
            ("<", "step back (Left)", Command::StepBack),
            (play, "Space", Command::TogglePlay),
            (">", "step (Right)", Command::StepForward),
            (">|", "end (End)", Command::ToEnd),
        ];
        for (label, hover, cmd) in buttons {
            if ui.button(label).on_hover_text(hover).clicked() {
                out.push(cmd);
            }
        }
        let mut looping = self.looping;
        if ui.checkbox(&mut looping, "loop").changed() {
            out.push(Command::Looping(looping));
        }
        ui.label("speed");
        let mut speed = self.speed;
        let slider = egui::Slider::new(&mut speed, SPEED_RANGE.0..=SPEED_RANGE.1)
            .logarithmic(true)
            .max_decimals(1)
            .suffix("x");
        if ui.add(slider).changed() {
            out.push(Command::Speed(speed));
        }
        // Whole: where the row is too narrow it goes onto the next one.
        ui.add(
            egui::Label::new(RichText::new(self.position(now)).monospace())
                .wrap_mode(egui::TextWrapMode::Extend),
        );
    }

    /// Where the time is: t, the rotation or retarget, the phase.
    fn position(&self, (shown, selected): (&Shown, Option<usize>)) -> String {
        let snap = shown.now(self.t, selected);
        let part = match &snap.campaign {
            Some(c) => format!("retarget {}/{}", c.retarget, c.retargets),
            None => format!(
                "rotation {}/{}",
                snap.rotation_index + 1,
                shown.planned.plan.rotations.len()
            ),
        };
        format!(
            "t = {:.2} / {:.2} s   {part}   {}",
            self.t,
            shown.duration(),
            snap.phase.label()
        )
    }
}

/// Retargets between ticks on a bar `px` wide: 1, 2 or 5 times a power of ten, so that ticks
/// stand at least 4 pixels apart.
pub(crate) fn tick_stride(retargets: usize, px: f32) -> usize {
    let mut stride = 1;
    for k in 0.. {
        for m in [1, 2, 5] {
            stride = m * 10usize.pow(k);
            if retargets as f32 / stride as f32 * 4.0 <= px.max(1.0) || stride >= retargets {
                return stride.max(1);
            }
        }
    }
    stride
}

/// A campaign's retargets on the bar: a thin tick at every `tick_stride`-th retarget's start, a
/// taller one every fifth of those.
fn retarget_ticks(painter: &egui::Painter, bar: Rect, bounds: &[f64]) {
    let d = bounds.last().copied().filter(|d| *d > 0.0);
    let Some(d) = d else { return };
    let n = bounds.len().saturating_sub(1);
    let stride = tick_stride(n, bar.width());
    for (k, &b) in bounds.iter().enumerate().step_by(stride) {
        let x = bar.min.x + (b / d) as f32 * bar.width();
        let major = (k / stride).is_multiple_of(5);
        let top = if major { bar.min.y } else { bar.min.y + 8.0 };
        painter.line_segment(
            [pos2(x, top), pos2(x, bar.max.y)],
            egui::Stroke::new(1.0, Color32::from_rgba_unmultiplied(230, 230, 240, 170)),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn retarget_ticks_stand_at_least_four_pixels_apart() {
        assert_eq!(tick_stride(36, 800.0), 1);
        assert_eq!(tick_stride(3230, 800.0), 20);
        assert_eq!(tick_stride(100_000, 1000.0), 500);
        assert_eq!(tick_stride(3, 0.0), 5);
        for n in [1, 7, 150, 861, 3230, 99_999] {
            let s = tick_stride(n, 900.0);
            assert!(n as f32 / s as f32 * 4.0 <= 900.0 || s >= n, "{n}: {s}");
        }
    }

    #[test]
    fn playback_loops_or_stops_at_the_end() {
        let mut p = Playback {
            playing: true,
            speed: 10.0,
            ..Default::default()
        };
        p.advance(1.5, 100.0);
        assert_eq!(p.t, 15.0);
        p.advance(10.0, 100.0);
        assert_eq!(p.t, 15.0);
        p.looping = false;
        p.advance(10.0, 100.0);
        assert_eq!((p.t, p.playing), (100.0, false));
        // Paused: time stands still; play from the end starts again.
        p.advance(1.0, 100.0);
        assert_eq!(p.t, 100.0);
        p.toggle(100.0);
        assert_eq!((p.t, p.playing), (0.0, true));
    }

    #[test]
    fn time_and_speed_stay_in_range() {
        let mut p = Playback::default();
        p.set_time(-5.0, 50.0);
        assert_eq!(p.t, 0.0);
        p.set_time(1e9, 50.0);
        assert_eq!(p.t, 50.0);
        p.set_time(f64::NAN, 50.0);
        assert_eq!(p.t, 0.0);
        p.set_speed(1e9);
        assert_eq!(p.speed, SPEED_RANGE.1);
        p.set_speed(0.0);
        assert_eq!(p.speed, SPEED_RANGE.0);
        // A step: a frame at 60 frames/s, at least 1/1000 of the maneuver.
        p.set_speed(60.0);
        assert_eq!(p.step(100.0), 1.0);
        assert_eq!(p.step(1e6), 1000.0);
    }
}
