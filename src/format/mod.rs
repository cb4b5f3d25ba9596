//! Numbers, masses and vectors as reports, figures, the overlay and the viewer print them,
//! defined once.

/// A number for a label: 3 significant digits, exponent form when very large or small; a dash
/// where there is no number (a label never shows `inf` or `NaN`).
///
/// ```
/// use pivot::format::{fmt_mu, fmt_num};
/// assert_eq!(fmt_num(0.00213), "2.13e-3");
/// assert_eq!(fmt_num(f64::NAN), "–");
/// assert_eq!(fmt_mu(1e5), "1e5");
/// ```
pub fn fmt_num(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !v.is_finite() {
        return "–".into();
    }
    let a = v.abs();
    if !(1e-2..1e5).contains(&a) {
        let s = format!("{v:.2e}");
        // 1.00e5 -> 1e5, 2.50e-3 -> 2.5e-3
        match s.split_once('e') {
            Some((m, e)) => {
                let m = m.trim_end_matches('0').trim_end_matches('.');
                format!("{m}e{e}")
            }
            None => s,
        }
    } else {
        let digits = (2 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    }
}

/// mu as the papers write it: 0, 100, 1000, 1e5.
pub fn fmt_mu(mu: f64) -> String {
    if mu != 0.0 && mu.abs() >= 1e4 && (mu.log10().fract()).abs() < 1e-12 {
        format!("1e{}", mu.log10().round() as i32)
    } else {
        fmt_num(mu)
    }
}

/// A mass in kg with `sig` significant digits, never in exponent form (figures' labels); a dash
/// where there is no number.
///
/// ```
/// use pivot::format::fmt_kg_sig;
/// assert_eq!(fmt_kg_sig(0.0014, 3), "0.00140");
/// assert_eq!(fmt_kg_sig(39.99, 4), "39.99");
/// ```
pub fn fmt_kg_sig(v: f64, sig: i32) -> String {
    if !v.is_finite() {
        return "–".into();
    }
    if v == 0.0 {
        return format!("{v}");
    }
    let decimals = (sig - 1 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.decimals$}")
}

/// A tank's mass in kg with decimals by its size (0 from 100 kg, 1 from 10 kg, else 3): the
/// fuel panel's column, which keeps its width as the tank drains.
///
/// ```
/// use pivot::format::fmt_kg;
/// assert_eq!(fmt_kg(123.4), "123");
/// assert_eq!(fmt_kg(2.5), "2.500");
/// ```
pub fn fmt_kg(x: f64) -> String {
    if !x.is_finite() {
        "–".into()
    } else if x.abs() >= 100.0 {
        format!("{x:.0}")
    } else if x.abs() >= 10.0 {
        format!("{x:.1}")
    } else {
        format!("{x:.3}")
    }
}

/// A vector as `[x, y, z]` with `decimals` decimals: the one spelling of reports and panels.
///
/// ```
/// use pivot::format::fmt_vec3;
/// assert_eq!(fmt_vec3([1.0, -2.0, 0.5], 3), "[1.000, -2.000, 0.500]");
/// ```
pub fn fmt_vec3(v: impl Into<[f64; 3]>, decimals: usize) -> String {
    let [x, y, z] = v.into();
    format!("[{x:.decimals$}, {y:.decimals$}, {z:.decimals$}]")
}

/// Coordinates as `(x, y)` or `(x, y, z)` with `decimals` decimals: the figures' spelling of
/// points and directions in their legends and axis titles.
///
/// ```
/// use pivot::format::fmt_tuple;
/// assert_eq!(fmt_tuple(&[0.5, -1.0], 1), "(0.5, -1.0)");
/// ```
pub fn fmt_tuple(v: &[f64], decimals: usize) -> String {
    let parts: Vec<String> = v.iter().map(|c| format!("{c:.decimals$}")).collect();
    format!("({})", parts.join(", "))
}

/// A number rounded to a whole one, as an axis tick in metres.
///
/// ```
/// use pivot::format::fmt_round;
/// assert_eq!(fmt_round(-12.6), "-13");
/// ```
pub fn fmt_round(v: f64) -> String {
    format!("{v:.0}")
}

/// A count as an axis tick: whole numbers only, nothing between them (a short axis gets no
/// "0 1 1").
///
/// ```
/// use pivot::format::fmt_whole;
/// assert_eq!(fmt_whole(3.0), "3");
/// assert_eq!(fmt_whole(2.5), "");
/// ```
pub fn fmt_whole(v: f64) -> String {
    if (v - v.round()).abs() < 1e-9 {
        format!("{}", v.round() as i64)
    } else {
        String::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers() {
        assert_eq!(fmt_num(0.0), "0");
        assert_eq!(fmt_num(0.00213), "2.13e-3");
        assert_eq!(fmt_num(516.6), "517");
        assert_eq!(fmt_num(1.5), "1.5");
        assert_eq!(fmt_num(-138629.4), "-1.39e5");
        assert_eq!(fmt_mu(1e5), "1e5");
        assert_eq!(fmt_mu(100.0), "100");
        assert_eq!(fmt_mu(3000.0), "3000");
    }
}
