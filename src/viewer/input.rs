//! The script's pointer and key commands as the input events a user's mouse and keyboard give,
//! one frame's worth at a time.

use winit::dpi::PhysicalPosition;
use winit::event::{
    DeviceId, ElementState, MouseButton, MouseScrollDelta, TouchPhase, WindowEvent,
};
use winit::keyboard::ModifiersState;

use super::script::{Action, Button};

/// An input event of the script, delivered on a frame of its own.
#[derive(Debug)]
pub(crate) enum Input {
    /// Through egui-winit, as the window's own events are.
    Window(WindowEvent),
    /// Straight to egui (keys: winit's key events cannot be made outside winit).
    Egui(egui::Event),
}

fn cursor(x: f32, y: f32) -> Input {
    Input::Window(WindowEvent::CursorMoved {
        device_id: DeviceId::dummy(),
        position: PhysicalPosition::new(x as f64, y as f64),
    })
}

fn mouse(button: Button, pressed: bool) -> Input {
    Input::Window(WindowEvent::MouseInput {
        device_id: DeviceId::dummy(),
        state: if pressed {
            ElementState::Pressed
        } else {
            ElementState::Released
        },
        button: match button {
            Button::Left => MouseButton::Left,
            Button::Right => MouseButton::Right,
            Button::Middle => MouseButton::Middle,
        },
    })
}

fn shift_key(down: bool) -> Input {
    let m = if down {
        ModifiersState::SHIFT
    } else {
        ModifiersState::empty()
    };
    Input::Window(WindowEvent::ModifiersChanged(m.into()))
}

fn key(key: egui::Key, pressed: bool) -> Input {
    Input::Egui(egui::Event::Key {
        key,
        physical_key: None,
        pressed,
        repeat: false,
        modifiers: Default::default(),
    })
}

/// A drag from `from` to `to` with `button` (and shift held): the press, `steps` moves and the
/// release, each on a frame of its own.
fn drag(
    (from, to): ((f32, f32), (f32, f32)),
    button: Button,
    shift: bool,
    steps: u32,
) -> Vec<Vec<Input>> {
    let mut frames = Vec::with_capacity(steps as usize + 2);
    let mut first = Vec::new();
    if shift {
        first.push(shift_key(true));
    }
    first.push(cursor(from.0, from.1));
    first.push(mouse(button, true));
    frames.push(first);
    for k in 1..=steps {
        let f = k as f32 / steps as f32;
        frames.push(vec![cursor(
            from.0 + (to.0 - from.0) * f,
            from.1 + (to.1 - from.1) * f,
        )]);
    }
    let mut last = vec![mouse(button, false)];
    if shift {
        last.push(shift_key(false));
    }
    frames.push(last);
    frames
}

/// The frames of input events that a script's pointer or key command stands for (none for
/// the other commands).
pub(crate) fn inputs(action: &Action) -> Vec<Vec<Input>> {
    match *action {
        Action::Click(x, y) => vec![
            vec![cursor(x, y), mouse(Button::Left, true)],
            vec![mouse(Button::Left, false)],
        ],
        Action::DoubleClick(x, y) => vec![
            vec![cursor(x, y), mouse(Button::Left, true)],
            vec![mouse(Button::Left, false)],
            vec![mouse(Button::Left, true)],
            vec![mouse(Button::Left, false)],
        ],
        Action::Drag {
            from,
            to,
            button,
            shift,
            steps,
        } => drag((from, to), button, shift, steps),
        Action::Scroll { at, notches } => vec![vec![
            cursor(at.0, at.1),
            Input::Window(WindowEvent::MouseWheel {
                device_id: DeviceId::dummy(),
                delta: MouseScrollDelta::LineDelta(0.0, notches),
                phase: TouchPhase::Moved,
            }),
        ]],
        Action::Key(k) => vec![vec![key(k, true)], vec![key(k, false)]],
        _ => Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Where the cursor goes in a frame's events.
    fn cursor_at(frame: &[Input]) -> Option<(f64, f64)> {
        frame.iter().find_map(|i| match i {
            Input::Window(WindowEvent::CursorMoved { position, .. }) => {
                Some((position.x, position.y))
            }
            _ => None,
        })
    }

    fn presses(frame: &[Input]) -> Vec<(MouseButton, bool)> {
        frame
            .iter()
            .filter_map(|i| match i {
                Input::Window(WindowEvent::MouseInput { state, button, .. }) => {
                    Some((*button, *state == ElementState::Pressed))
                }
                _ => None,
            })
            .collect()
    }

    #[test]
    fn a_click_is_a_press_then_a_release_on_the_next_frame() {
        let f = inputs(&Action::Click(3.0, 4.0));
        assert_eq!(f.len(), 2);
        assert_eq!(cursor_at(&f[0]), Some((3.0, 4.0)));
        assert_eq!(presses(&f[0]), [(MouseButton::Left, true)]);
        assert_eq!(presses(&f[1]), [(MouseButton::Left, false)]);
        assert_eq!(inputs(&Action::DoubleClick(1.0, 1.0)).len(), 4);
        assert!(inputs(&Action::Quit).is_empty());
    }

    #[test]
    fn a_drag_moves_in_equal_steps_with_shift_held_throughout() {
        let f = inputs(&Action::Drag {
            from: (0.0, 10.0),
            to: (40.0, 30.0),
            button: Button::Right,
            shift: true,
            steps: 4,
        });
        assert_eq!(f.len(), 6);
        assert!(matches!(
            f[0][0],
            Input::Window(WindowEvent::ModifiersChanged(m)) if m.state().shift_key()
        ));
        assert_eq!(presses(&f[0]), [(MouseButton::Right, true)]);
        let at: Vec<_> = f[1..5].iter().map(|fr| cursor_at(fr).unwrap()).collect();
        assert_eq!(at, [(10.0, 15.0), (20.0, 20.0), (30.0, 25.0), (40.0, 30.0)]);
        assert_eq!(presses(&f[5]), [(MouseButton::Right, false)]);
        assert!(matches!(
            f[5][1],
            Input::Window(WindowEvent::ModifiersChanged(m)) if !m.state().shift_key()
        ));
    }

    #[test]
    fn a_key_goes_to_egui_pressed_then_released() {
        let f = inputs(&Action::Key(egui::Key::Space));
        let pressed: Vec<bool> = f
            .iter()
            .map(|fr| match &fr[0] {
                Input::Egui(egui::Event::Key { key, pressed, .. }) => {
                    assert_eq!(*key, egui::Key::Space);
                    *pressed
                }
                other => panic!("{other:?}"),
            })
            .collect();
        assert_eq!(pressed, [true, false]);
    }
}
