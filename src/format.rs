//! Numbers as figures and the overlay print them, defined once.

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
