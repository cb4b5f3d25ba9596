//! The scripted mode (`pivot view SCENE --script FILE`), for tests and CI.
//!
//! One event a line, `FRAME COMMAND [ARGS]`; `#` starts a comment. Events run in frame order; a
//! frame's events run before its UI is built (`screenshot`, `plan-json` and `camera-json` after it
//! is presented). While a re-plan is under way the script waits, so an event after `mu` sees the
//! new plan; it also waits until the pointer and key events of earlier lines are all delivered
//! (a drag takes several frames) and a scroll's smoothing is over.
//!
//! Pointer events go through egui-winit as winit window events (`CursorMoved`, `MouseInput`,
//! `MouseWheel`, `ModifiersChanged`), as a user's mouse would; keys go to egui as the key events
//! egui-winit makes of a key press (winit's key events cannot be made outside winit). X and Y are
//! window pixels.
//!
//! The commands are [`COMMANDS`], one table that the parser reads and [`help`] renders (the
//! `--script` help of `pivot view --help`).

use std::path::{Path, PathBuf};

use super::command::Command;
use super::error::ViewerError;

/// A mouse button of `drag`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Button {
    Left,
    Right,
    Middle,
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Action {
    /// One of the viewer's commands, as the panel's widgets give them.
    Apply(Command),
    Click(f32, f32),
    DoubleClick(f32, f32),
    Drag {
        from: (f32, f32),
        to: (f32, f32),
        button: Button,
        shift: bool,
        steps: u32,
    },
    Scroll {
        at: (f32, f32),
        notches: f32,
    },
    Key(egui::Key),
    Screenshot(PathBuf),
    PlanJson(PathBuf),
    CameraJson(PathBuf),
    LayoutJson(PathBuf),
    Quit,
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Event {
    pub frame: u64,
    /// Line of the script (1-based), for messages.
    pub line: usize,
    pub action: Action,
}

impl Action {
    /// Runs after the frame is presented.
    pub fn after_frame(&self) -> bool {
        matches!(
            self,
            Action::Screenshot(_)
                | Action::PlanJson(_)
                | Action::CameraJson(_)
                | Action::LayoutJson(_)
                | Action::Quit
        )
    }
}

/// The words after a line's command, and the line's number for messages.
struct Words<'a> {
    line: usize,
    rest: &'a [&'a str],
}

impl Words<'_> {
    fn get(&self, i: usize) -> Option<&str> {
        self.rest.get(i).copied()
    }

    /// Word `i` as a number.
    fn num<T: std::str::FromStr>(&self, i: usize, what: &'static str) -> Result<T, ViewerError> {
        self.get(i)
            .and_then(|v| v.parse().ok())
            .ok_or(ViewerError::NeedsNumber {
                line: self.line,
                what,
            })
    }

    /// Word `i` as a finite window coordinate (pixels; a point outside the window is allowed).
    fn coord(&self, i: usize, what: &'static str) -> Result<f32, ViewerError> {
        let v: f32 = self.num(i, what)?;
        if v.is_finite() && v.abs() <= 1e6 {
            Ok(v)
        } else {
            Err(ViewerError::NotACoordinate {
                line: self.line,
                what,
                value: v,
            })
        }
    }

    /// Words `i` and `i + 1` as a point of the window.
    fn point(&self, i: usize, what: &'static str) -> Result<(f32, f32), ViewerError> {
        Ok((self.coord(i, what)?, self.coord(i + 1, what)?))
    }

    /// All the words as a path (it may hold spaces).
    fn path(&self, command: &'static str) -> Result<PathBuf, ViewerError> {
        if self.rest.is_empty() {
            Err(ViewerError::NeedsPath {
                line: self.line,
                command,
            })
        } else {
            Ok(PathBuf::from(self.rest.join(" ")))
        }
    }
}

/// The key of a script's `key NAME`.
fn key_named(name: &str) -> Option<egui::Key> {
    let short = match name.to_ascii_lowercase().as_str() {
        "space" => Some(egui::Key::Space),
        "left" => Some(egui::Key::ArrowLeft),
        "right" => Some(egui::Key::ArrowRight),
        "up" => Some(egui::Key::ArrowUp),
        "down" => Some(egui::Key::ArrowDown),
        "home" => Some(egui::Key::Home),
        "end" => Some(egui::Key::End),
        "f" => Some(egui::Key::F),
        "t" => Some(egui::Key::T),
        "escape" | "esc" => Some(egui::Key::Escape),
        "enter" | "return" => Some(egui::Key::Enter),
        "tab" => Some(egui::Key::Tab),
        _ => None,
    };
    short.or_else(|| egui::Key::from_name(name))
}

fn parse_drag(w: &Words) -> Result<Action, ViewerError> {
    const USAGE: &str = super::error::DRAG_USAGE;
    let line = w.line;
    if w.rest.len() < 4 {
        return Err(ViewerError::DragUsage(line));
    }
    let (from, to) = (w.point(0, USAGE)?, w.point(2, USAGE)?);
    let mut button = Button::Left;
    let mut shift = false;
    let mut steps = 5u32;
    let mut it = w.rest[4..].iter();
    while let Some(&word) = it.next() {
        match word.to_ascii_lowercase().as_str() {
            "left" => button = Button::Left,
            "right" => button = Button::Right,
            "middle" => button = Button::Middle,
            "shift" => shift = true,
            "steps" => {
                steps = it
                    .next()
                    .and_then(|v| v.parse().ok())
                    .filter(|n| (1..=1000).contains(n))
                    .ok_or(ViewerError::DragSteps(line))?;
            }
            other => {
                let option = other.to_string();
                return Err(ViewerError::DragOption { line, option });
            }
        }
    }
    Ok(Action::Drag {
        from,
        to,
        button,
        shift,
        steps,
    })
}

fn parse_scroll(w: &Words) -> Result<Action, ViewerError> {
    let at = w.point(0, "scroll X Y N")?;
    let notches: f32 = w.num(2, "scroll X Y N")?;
    if !(notches.is_finite() && notches.abs() <= 1000.0) {
        return Err(ViewerError::Notches(w.line));
    }
    Ok(Action::Scroll { at, notches })
}

fn parse_key(w: &Words) -> Result<Action, ViewerError> {
    let name = w.get(0).ok_or(ViewerError::KeyName(w.line))?;
    let key = key_named(name).ok_or_else(|| ViewerError::NotAKey {
        line: w.line,
        name: name.to_string(),
    })?;
    Ok(Action::Key(key))
}

/// One command of the script: its name, the usage of its arguments, what it does and how its
/// words are read.
pub(crate) struct CommandSpec {
    pub name: &'static str,
    pub args: &'static str,
    pub effect: &'static str,
    parse: fn(&Words) -> Result<Action, ViewerError>,
}

fn apply(c: Command) -> Result<Action, ViewerError> {
    Ok(Action::Apply(c))
}

/// A word that names a value of `T` (`cost`, `model`, `strategy`), else `missing`.
fn named<T: std::str::FromStr>(
    w: &Words,
    missing: fn(usize) -> ViewerError,
) -> Result<T, ViewerError> {
    w.get(0).and_then(|s| s.parse().ok()).ok_or(missing(w.line))
}

/// Every command of the script, in the order the help lists them.
pub(crate) const COMMANDS: &[CommandSpec] = &[
    CommandSpec {
        name: "time",
        args: "T",
        effect: "set the time to T s (pauses playback)",
        parse: |w| apply(Command::Seek(w.num(0, "time")?)),
    },
    CommandSpec {
        name: "play",
        args: "",
        effect: "start playback",
        parse: |_| apply(Command::Play),
    },
    CommandSpec {
        name: "pause",
        args: "",
        effect: "pause playback",
        parse: |_| apply(Command::Pause),
    },
    CommandSpec {
        name: "speed",
        args: "X",
        effect: "playback speed (x real time)",
        parse: |w| apply(Command::Speed(w.num(0, "speed")?)),
    },
    CommandSpec {
        name: "click",
        args: "X Y",
        effect: "a left click at (X, Y): move, press, release on the next frame",
        parse: |w| w.point(0, "click X Y").map(|(x, y)| Action::Click(x, y)),
    },
    CommandSpec {
        name: "dblclick",
        args: "X Y",
        effect: "two left clicks at (X, Y), on four frames in a row",
        parse: |w| {
            w.point(0, "dblclick X Y")
                .map(|(x, y)| Action::DoubleClick(x, y))
        },
    },
    CommandSpec {
        name: "drag",
        args: "X0 Y0 X1 Y1 [left|right|middle] [shift] [steps N]",
        effect: "press at (X0, Y0) (default left; with shift held), move to (X1, Y1) in N equal \
                 steps, one a frame (default 5; 1: in one frame), release on the next frame",
        parse: parse_drag,
    },
    CommandSpec {
        name: "scroll",
        args: "X Y N",
        effect: "the pointer to (X, Y), then N notches of the mouse wheel (N > 0: away from \
                 you, zoom in; fractions allowed)",
        parse: parse_scroll,
    },
    CommandSpec {
        name: "key",
        args: "NAME",
        effect: "a key press and release: space, left, right, home, end, f, t (or any egui key \
                 name)",
        parse: parse_key,
    },
    CommandSpec {
        name: "mu",
        args: "V",
        effect: "the plan's mu (re-plans)",
        parse: |w| apply(Command::Mu(w.num(0, "mu")?)),
    },
    CommandSpec {
        name: "duration",
        args: "V",
        effect: "the duration (s) of the rotation under way, or a campaign's slew (re-plans; \
                 refused where t_f is an output)",
        parse: |w| apply(Command::Duration(w.num(0, "duration")?)),
    },
    CommandSpec {
        name: "cost",
        args: "NAME",
        effect: "the cost: entropy or pairwise (re-plans)",
        parse: |w| apply(Command::Cost(named(w, ViewerError::CostName)?)),
    },
    CommandSpec {
        name: "model",
        args: "NAME",
        effect: "the model: jgcd, acc-fixed or acc-dynamic (re-plans)",
        parse: |w| apply(Command::Model(named(w, ViewerError::ModelName)?)),
    },
    CommandSpec {
        name: "strategy",
        args: "NAME",
        effect: "a campaign scene: fly that strategy's campaign (one the scene lists)",
        parse: |w| apply(Command::Strategy(named(w, ViewerError::StrategyName)?)),
    },
    CommandSpec {
        name: "select",
        args: "I|none",
        effect: "select spacecraft I (0-based), or none",
        parse: |w| {
            apply(Command::Select(match w.get(0) {
                Some("none") => None,
                _ => Some(w.num(0, "select")?),
            }))
        },
    },
    CommandSpec {
        name: "screenshot",
        args: "PATH",
        effect: "the window's presented frame as PNG, and PATH.json with the 3-D view's \
                 rectangle and camera",
        parse: |w| w.path("screenshot").map(Action::Screenshot),
    },
    CommandSpec {
        name: "plan-json",
        args: "PATH",
        effect: "the plan panel's numbers as JSON",
        parse: |w| w.path("plan-json").map(Action::PlanJson),
    },
    CommandSpec {
        name: "camera-json",
        args: "PATH",
        effect: "the 3-D view's camera as JSON: azimuth, elevation, dolly, pan, distance, \
                 target (and the pixel it is drawn at), eye, right and up, metres per pixel",
        parse: |w| w.path("camera-json").map(Action::CameraJson),
    },
    CommandSpec {
        name: "layout-json",
        args: "PATH",
        effect: "where the window's parts are, as JSON (window pixels): the side panel and \
                 every widget in it, the 3-D view and the fuel panel drawn on it",
        parse: |w| w.path("layout-json").map(Action::LayoutJson),
    },
    CommandSpec {
        name: "export",
        args: "",
        effect: "the whole maneuver through the headless path into out/view-export/ (the \
                 script waits for it)",
        parse: |_| apply(Command::Export),
    },
    CommandSpec {
        name: "export-html",
        args: "",
        effect: "the maneuver shown as an HTML replay, out/view-replay.html (the script waits \
                 for it)",
        parse: |_| apply(Command::ExportHtml),
    },
    CommandSpec {
        name: "quit",
        args: "",
        effect: "close the window (prints frames/s)",
        parse: |_| Ok(Action::Quit),
    },
];

/// The commands' names, comma-separated.
fn names() -> String {
    let names: Vec<&str> = COMMANDS.iter().map(|c| c.name).collect();
    names.join(", ")
}

/// `text` in lines of at most `width` characters (a longer word has a line of its own), each
/// after `indent`.
fn wrap(text: &str, width: usize, indent: &str) -> String {
    let mut out = String::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.len() + 1 + word.len() > width {
            out.push_str(&format!("{indent}{line}\n"));
            line.clear();
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        out.push_str(&format!("{indent}{line}\n"));
    }
    out
}

/// The script's help: its form and every command of [`COMMANDS`].
pub(crate) fn help() -> String {
    let mut s = wrap(
        "Run the events of this script and exit. One event a line, `FRAME COMMAND [ARGS]`; `#` \
         starts a comment. Events run in frame order, a frame's before its UI is built \
         (screenshot, plan-json, camera-json and layout-json after it is presented); the \
         script waits for a re-plan, an export and the pointer events of earlier lines. X and \
         Y are window pixels.",
        80,
        "",
    );
    s.push_str("\nCommands:\n");
    for c in COMMANDS {
        let usage = format!("{} {}", c.name, c.args);
        s.push_str(&format!("  {}\n", usage.trim_end()));
        s.push_str(&wrap(c.effect, 74, "      "));
    }
    s
}

/// The action of command `cmd` with its words `w`.
fn action(cmd: &str, w: &Words) -> Result<Action, ViewerError> {
    match COMMANDS.iter().find(|c| c.name == cmd) {
        Some(c) => (c.parse)(w),
        None => Err(ViewerError::UnknownCommand {
            line: w.line,
            command: cmd.to_string(),
            known: names(),
        }),
    }
}

/// One line of the script (comment and blanks removed): `FRAME COMMAND [ARGS]`.
fn parse_line(line: usize, body: &str) -> Result<Event, ViewerError> {
    let mut it = body.split_whitespace();
    let frame: u64 = it
        .next()
        .and_then(|f| f.parse().ok())
        .ok_or(ViewerError::NoFrame(line))?;
    let cmd = it.next().unwrap_or("");
    let rest: Vec<&str> = it.collect();
    let action = action(cmd, &Words { line, rest: &rest })?;
    Ok(Event {
        frame,
        line,
        action,
    })
}

/// Parses a script; the message names the line.
pub(crate) fn parse(text: &str) -> Result<Vec<Event>, ViewerError> {
    let mut events = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let body = raw.split('#').next().unwrap_or("").trim();
        if !body.is_empty() {
            events.push(parse_line(k + 1, body)?);
        }
    }
    // Stable: a frame's events keep the script's order.
    events.sort_by_key(|e| e.frame);
    Ok(events)
}

pub(crate) fn load(path: &Path) -> Result<Vec<Event>, ViewerError> {
    let text = std::fs::read_to_string(path).map_err(|source| ViewerError::ScriptRead {
        path: path.to_path_buf(),
        source,
    })?;
    parse(&text).map_err(|e| ViewerError::InScript {
        path: path.to_path_buf(),
        source: Box::new(e),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::model::Model;

    #[test]
    fn parses_and_sorts() {
        let ev = parse(
            "# c\n5 screenshot out/a b.png\n1 time 2.5\n2 click 10 20\n3 key Space\n9 quit\n",
        )
        .unwrap();
        assert_eq!(ev[0].action, Action::Apply(Command::Seek(2.5)));
        assert_eq!(ev[0].line, 3);
        assert_eq!(ev[1].action, Action::Click(10.0, 20.0));
        assert_eq!(ev[2].action, Action::Key(egui::Key::Space));
        assert_eq!(
            ev[3].action,
            Action::Screenshot(PathBuf::from("out/a b.png"))
        );
        assert_eq!(ev[4].frame, 9);
    }

    #[test]
    fn parses_pointer_commands() {
        let ev = parse(
            "1 drag 10 20 110 70\n2 drag 1 2 3 4 right steps 1\n3 drag 1 2 3 4 shift middle\n4 scroll 5 6 -2.5\n5 dblclick 7 8\n6 camera-json c.json\n",
        )
        .unwrap();
        assert_eq!(
            ev[0].action,
            Action::Drag {
                from: (10.0, 20.0),
                to: (110.0, 70.0),
                button: Button::Left,
                shift: false,
                steps: 5
            }
        );
        assert_eq!(
            ev[1].action,
            Action::Drag {
                from: (1.0, 2.0),
                to: (3.0, 4.0),
                button: Button::Right,
                shift: false,
                steps: 1
            }
        );
        assert!(matches!(
            ev[2].action,
            Action::Drag {
                button: Button::Middle,
                shift: true,
                ..
            }
        ));
        assert_eq!(
            ev[3].action,
            Action::Scroll {
                at: (5.0, 6.0),
                notches: -2.5
            }
        );
        assert_eq!(ev[4].action, Action::DoubleClick(7.0, 8.0));
        assert_eq!(ev[5].action, Action::CameraJson(PathBuf::from("c.json")));
        assert!(ev[5].action.after_frame());
    }

    /// Each command of the table is parsed by its name (with its words it may still be refused,
    /// but not as unknown) and is in the help; the unknown command's message lists them all.
    #[test]
    fn every_command_is_parsed_and_in_the_help() {
        let help = help();
        for (i, c) in COMMANDS.iter().enumerate() {
            assert!(COMMANDS[..i].iter().all(|o| o.name != c.name), "{}", c.name);
            let line = format!("  {} {}", c.name, c.args);
            assert!(help.contains(line.trim_end()), "{} not in\n{help}", c.name);
            let parsed = parse(&format!("1 {}", c.name));
            assert!(
                !matches!(parsed, Err(ViewerError::UnknownCommand { .. })),
                "{} is unknown",
                c.name
            );
        }
        assert_eq!(wrap("a bb ccc", 4, "> "), "> a bb\n> ccc\n");
        let err = parse("1 teleport").unwrap_err().to_string();
        assert!(err.contains(&names()), "{err}");
        assert_eq!(COMMANDS.len(), 22);
    }

    #[test]
    fn rejects_bad_lines() {
        let err = |s: &str| parse(s).unwrap_err().to_string();
        assert!(err("x time 1").contains("line 1"));
        assert!(parse("1 time").is_err());
        assert!(err("1 jump").contains("unknown command"));
        assert!(err("1 play\n2 drag 1 2 3").contains("line 2: drag X0 Y0 X1 Y1"));
        assert!(err("1 drag 1 2 3 4 sideways").contains("unknown option `sideways`"));
        assert!(err("1 drag 1 2 3 4 steps 0").contains("steps N"));
        assert!(err("1 drag 1 2 3 4 steps").contains("steps N"));
        assert!(err("1 drag 1 2 nan 4").contains("not a window coordinate"));
        assert!(err("1 scroll 1 2").contains("line 1: scroll X Y N"));
        assert!(err("1 scroll 1 2 inf").contains("notches"));
        assert!(err("1 dblclick 1").contains("dblclick X Y"));
        assert!(err("1 key warp").contains("key `warp`"));
        assert!(err("1 camera-json").contains("needs a path"));
        assert!(err("1 cost cheap").contains("entropy or pairwise"));
        assert!(err("1 model acc").contains("jgcd, acc-fixed or acc-dynamic"));
        assert_eq!(
            parse("1 model acc-dynamic").unwrap()[0].action,
            Action::Apply(Command::Model(Model::AccDynamic))
        );
    }
}
