//! The overlay's numbers as text: thousands, fuel left, thrust, ordinals.

use crate::format::fmt_kg;

/// `12345.6` -> "12 346" (thin-space thousands).
pub(super) fn group_thousands(x: f64) -> String {
    if !x.is_finite() {
        return "–".into();
    }
    let neg = x < 0.0;
    let digits = format!("{:.0}", x.abs());
    let mut out = String::new();
    for (i, ch) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push('\u{2009}');
        }
        out.push(ch);
    }
    if neg && out.chars().any(|c| c != '0' && c != '\u{2009}') {
        out.insert(0, '−');
    }
    out
}

/// Fuel left and %, with as many decimals as it takes to see what was burnt (a quarter turn of
/// JGCD Table 1 burns 0.03 % of a tank), in the unit that suits the tank (kg, g or mg). A compact
/// panel has room for the percentage only.
pub(super) fn fuel_text(fuel: f64, initial: f64, compact: bool) -> String {
    if !(fuel.is_finite() && initial.is_finite() && initial > 0.0) {
        return format!("{} kg", fmt_kg(fuel));
    }
    let used = ((initial - fuel) / initial).clamp(0.0, 1.0);
    // Decimals of the percentage that show the used part to two significant digits.
    let pct_dec = if used <= 0.0 || used >= 0.1 {
        0
    } else {
        ((-(used * 100.0).log10()).ceil() as i32 + 1).clamp(1, 3) as usize
    };
    let pct = format!("{:.pct_dec$} %", 100.0 * fuel / initial);
    if compact {
        return pct;
    }
    let (scale, unit) = if initial >= 1.0 {
        (1.0, "kg")
    } else if initial >= 1e-3 {
        (1e3, "g")
    } else {
        (1e6, "mg")
    };
    let shown = fuel * scale;
    let whole_digits = (initial * scale).abs().log10().floor().max(0.0) as usize + 1;
    // Three significant digits of the tank, more when the percentage needs them.
    let dec = (pct_dec + 2)
        .max(3usize.saturating_sub(whole_digits))
        .min(6);
    format!("{shown:.dec$} {unit} {pct}")
}

pub(super) fn fmt_newton(x: f64) -> String {
    if !x.is_finite() || x <= 0.0 {
        "0 N".into()
    } else if x >= 1.0 {
        format!("{x:.2} N")
    } else if x >= 1e-3 {
        format!("{:.2} mN", x * 1e3)
    } else {
        format!("{:.2} µN", x * 1e6)
    }
}

/// "every 2 500th": 1 is "every", then the English ordinal suffix.
pub(super) fn ordinal(k: usize) -> String {
    if k <= 1 {
        return "one".into();
    }
    let suffix = match (k % 10, k % 100) {
        (_, 11..=13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("{}{suffix}", group_thousands(k as f64))
}

pub(super) fn fmt_grid(s: f32) -> String {
    if s >= 1.0 {
        group_thousands(s as f64)
    } else {
        format!("{s}")
    }
}
