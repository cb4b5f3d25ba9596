//! The HTML replay: one self-contained page (three.js, the page's script and style, and the
//! [`Replay`] data inline) that plays the maneuver offline in any browser.

use super::replay::Replay;

/// The page's pieces, kept in `assets/web/` and compiled in (no npm at build time).
const TEMPLATE: &str = include_str!("../../../assets/web/replay.html");
const STYLE: &str = include_str!("../../../assets/web/replay.css");
const APP: &str = include_str!("../../../assets/web/replay.js");
const THREE: &str = include_str!("../../../assets/web/three.min.js");

/// The template's slots, in the order they appear in it.
const SLOTS: [&str; 5] = [
    "{{title}}",
    "/*{{style}}*/",
    "/*{{three}}*/",
    "{{data}}",
    "/*{{app}}*/",
];

/// Text as HTML character data or a quoted attribute's value: nothing in it can open a tag or an
/// entity, or end the attribute.
pub fn html_text(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

/// JSON that may stand inside a `<script>` element: `<`, `>` and `&` (which could end the
/// element or open a comment) and the two line separators written as `\u` escapes. JSON puts
/// them only inside strings, where the escape means the same character.
fn script_json(replay: &Replay) -> String {
    // Strings, numbers (a non-finite one is written null) and lists: serialising cannot fail.
    let json = serde_json::to_string(replay).unwrap_or_else(|_| "null".into());
    let mut out = String::with_capacity(json.len());
    for c in json.chars() {
        match c {
            '<' => out.push_str("\\u003c"),
            '>' => out.push_str("\\u003e"),
            '&' => out.push_str("\\u0026"),
            '\u{2028}' => out.push_str("\\u2028"),
            '\u{2029}' => out.push_str("\\u2029"),
            _ => out.push(c),
        }
    }
    out
}

/// The whole page as a string.
pub fn html_page(replay: &Replay) -> String {
    let fills = [
        html_text(&replay.scene),
        STYLE.to_string(),
        THREE.to_string(),
        script_json(replay),
        APP.to_string(),
    ];
    let mut out =
        String::with_capacity(TEMPLATE.len() + fills.iter().map(String::len).sum::<usize>());
    let mut rest = TEMPLATE;
    // Each slot is found in the template only, never in what was filled in before it.
    for (slot, fill) in SLOTS.iter().zip(&fills) {
        // The template holds every slot in order (tested below).
        let Some((head, tail)) = rest.split_once(slot) else {
            break;
        };
        out.push_str(head);
        out.push_str(fill);
        rest = tail;
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_template_holds_every_slot_once_in_order() {
        let mut rest = TEMPLATE;
        for slot in SLOTS {
            let (_, tail) = rest.split_once(slot).unwrap();
            assert!(!tail.contains(slot), "{slot} twice");
            rest = tail;
        }
    }

    #[test]
    fn no_inlined_script_can_end_its_element() {
        for (name, text) in [("three", THREE), ("app", APP)] {
            let lower = text.to_ascii_lowercase();
            for bad in ["</script", "<script", "<!--"] {
                assert!(!lower.contains(bad), "{name} holds {bad}");
            }
        }
    }

    #[test]
    fn markup_in_text_stays_text() {
        assert_eq!(
            html_text("</title><script>x='1'&\"</script>"),
            "&lt;/title&gt;&lt;script&gt;x=&#39;1&#39;&amp;&quot;&lt;/script&gt;"
        );
    }
}
