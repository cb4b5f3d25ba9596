//! The scripted mode (`pivot view SCENE --script FILE`), for tests and CI.
//!
//! One event a line, `FRAME COMMAND [ARGS]`; `#` starts a comment. Events run in frame order; a
//! frame's events run before its UI is built (`screenshot` and `plan-json` after it is presented).
//! While a re-plan is under way the script waits, so an event after `mu` sees the new plan.
//!
//! | command | effect |
//! |---|---|
//! | `time T` | set the time to T s (pauses playback) |
//! | `play`, `pause` | playback |
//! | `speed X` | playback speed (x real time) |
//! | `click X Y` | a left click at window pixel (X, Y) |
//! | `key NAME` | a key press: space, left, right, home, end, f, t |
//! | `mu V`, `duration V`, `cost NAME`, `model NAME` | edit the plan settings |
//! | `select I` | select spacecraft I (0-based); `select none` |
//! | `screenshot PATH` | the window's presented frame as PNG, and `PATH.json` with the 3-D view's rectangle |
//! | `plan-json PATH` | the plan panel's numbers as JSON |
//! | `export` | the whole maneuver through the headless path into out/view-export/ (the script waits for it) |
//! | `quit` | close the window (prints frames/s) |

use std::path::{Path, PathBuf};

#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Action {
    Time(f64),
    Play,
    Pause,
    Speed(f64),
    Click(f32, f32),
    Key(String),
    Mu(f64),
    Duration(f64),
    Cost(String),
    Model(String),
    Select(Option<usize>),
    Screenshot(PathBuf),
    PlanJson(PathBuf),
    Export,
    Quit,
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Event {
    pub frame: u64,
    pub action: Action,
}

impl Action {
    /// Runs after the frame is presented.
    pub fn after_frame(&self) -> bool {
        matches!(
            self,
            Action::Screenshot(_) | Action::PlanJson(_) | Action::Quit
        )
    }
}

fn num<T: std::str::FromStr>(s: Option<&str>, line: usize, what: &str) -> Result<T, String> {
    s.and_then(|v| v.parse().ok())
        .ok_or_else(|| format!("line {line}: {what} needs a number"))
}

/// Parses a script; the message names the line.
pub(crate) fn parse(text: &str) -> Result<Vec<Event>, String> {
    let mut events = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let body = raw.split('#').next().unwrap_or("").trim();
        if body.is_empty() {
            continue;
        }
        let mut it = body.split_whitespace();
        let frame: u64 = it
            .next()
            .and_then(|f| f.parse().ok())
            .ok_or_else(|| format!("line {line}: starts with a frame number, e.g. `10 time 5`"))?;
        let cmd = it.next().unwrap_or("");
        let rest: Vec<&str> = it.collect();
        let arg = rest.first().copied();
        let path = || -> Result<PathBuf, String> {
            if rest.is_empty() {
                Err(format!("line {line}: {cmd} needs a path"))
            } else {
                Ok(PathBuf::from(rest.join(" ")))
            }
        };
        let action = match cmd {
            "time" => Action::Time(num(arg, line, "time")?),
            "play" => Action::Play,
            "pause" => Action::Pause,
            "speed" => Action::Speed(num(arg, line, "speed")?),
            "click" => Action::Click(
                num(arg, line, "click X Y")?,
                num(rest.get(1).copied(), line, "click X Y")?,
            ),
            "key" => Action::Key(
                arg.ok_or_else(|| format!("line {line}: key needs a name"))?
                    .to_ascii_lowercase(),
            ),
            "mu" => Action::Mu(num(arg, line, "mu")?),
            "duration" => Action::Duration(num(arg, line, "duration")?),
            "cost" => Action::Cost(arg.unwrap_or("").to_string()),
            "model" => Action::Model(arg.unwrap_or("").to_string()),
            "select" => match arg {
                Some("none") => Action::Select(None),
                _ => Action::Select(Some(num(arg, line, "select")?)),
            },
            "screenshot" => Action::Screenshot(path()?),
            "plan-json" => Action::PlanJson(path()?),
            "export" => Action::Export,
            "quit" => Action::Quit,
            other => {
                return Err(format!(
                    "line {line}: unknown command `{other}` (time, play, pause, speed, click, key, mu, duration, cost, model, select, screenshot, plan-json, export, quit)"
                ));
            }
        };
        events.push(Event { frame, action });
    }
    events.sort_by_key(|e| e.frame);
    Ok(events)
}

pub(crate) fn load(path: &Path) -> Result<Vec<Event>, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read the script: {e}", path.display()))?;
    parse(&text).map_err(|e| format!("{}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_sorts() {
        let ev = parse(
            "# c\n5 screenshot out/a b.png\n1 time 2.5\n2 click 10 20\n3 key Space\n9 quit\n",
        )
        .unwrap();
        assert_eq!(ev[0].action, Action::Time(2.5));
        assert_eq!(ev[1].action, Action::Click(10.0, 20.0));
        assert_eq!(ev[2].action, Action::Key("space".into()));
        assert_eq!(
            ev[3].action,
            Action::Screenshot(PathBuf::from("out/a b.png"))
        );
        assert_eq!(ev[4].frame, 9);
    }

    #[test]
    fn rejects_bad_lines() {
        assert!(parse("x time 1").unwrap_err().contains("line 1"));
        assert!(parse("1 time").is_err());
        assert!(parse("1 jump").unwrap_err().contains("unknown command"));
    }
}
