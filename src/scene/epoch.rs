//! `[export].epoch`: UTC instants and the proleptic Gregorian calendar they are written in.

/// An instant in UTC, whole microseconds since 1970-01-01T00:00:00 (no leap seconds: the scene's
/// time is uniform, and CCSDS UTC epochs are written as civil date and time).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Epoch {
    pub micros: i64,
}

const MICROS_PER_DAY: i64 = 86_400_000_000;

/// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's days_from_civil).
pub fn days_from_civil(y: i64, m: i64, d: i64) -> i64 {
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let doy = (153 * (m + if m > 2 { -3 } else { 9 }) + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

/// The date (y, m, d) of a day count since 1970-01-01: the inverse of [`days_from_civil`].
pub fn civil_from_days(z: i64) -> (i64, i64, i64) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

impl Epoch {
    /// 2000-01-01T12:00:00 UTC: the default (J2000's civil noon, read as UTC).
    pub const DEFAULT: Epoch = Epoch {
        micros: 946_728_000_000_000,
    };

    /// `YYYY-MM-DDTHH:MM:SS[.fraction][Z]` (ISO 8601 extended form, UTC, years 1000 to 9999, up to
    /// 9 digits of fraction rounded to the microsecond); None for anything else.
    pub fn parse(text: &str) -> Option<Epoch> {
        let t = text.strip_suffix('Z').unwrap_or(text);
        let b = t.as_bytes();
        if b.len() < 19 || [b[4], b[7], b[10], b[13], b[16]] != *b"--T::" {
            return None;
        }
        let num = |r: std::ops::Range<usize>| -> Option<i64> {
            let s = t.get(r)?;
            s.bytes()
                .all(|c| c.is_ascii_digit())
                .then(|| s.parse().ok())?
        };
        let (y, mo, d) = (num(0..4)?, num(5..7)?, num(8..10)?);
        let (h, mi, s) = (num(11..13)?, num(14..16)?, num(17..19)?);
        let micros = Epoch::fraction(&t[19..])?;
        let month_days = days_from_civil(y + (mo / 12), mo % 12 + 1, 1) - days_from_civil(y, mo, 1);
        let valid = (1000..=9999).contains(&y)
            && (1..=12).contains(&mo)
            && d >= 1
            && d <= month_days
            && h < 24
            && mi < 60
            && s < 60;
        let secs = (days_from_civil(y, mo, d) * 86_400) + h * 3600 + mi * 60 + s;
        valid.then_some(Epoch {
            micros: secs * 1_000_000 + micros,
        })
    }

    /// `.ddd` (1 to 9 digits) as microseconds, rounded; "" as 0.
    fn fraction(f: &str) -> Option<i64> {
        if f.is_empty() {
            return Some(0);
        }
        let digits = f.strip_prefix('.')?;
        if digits.is_empty() || digits.len() > 9 || !digits.bytes().all(|c| c.is_ascii_digit()) {
            return None;
        }
        let nanos: i64 = format!("{digits:0<9}").parse().ok()?;
        Some((nanos + 500) / 1000)
    }

    /// The instant `t` seconds later, rounded to the microsecond.
    pub fn after(self, t: f64) -> Epoch {
        Epoch {
            micros: self.micros + (t * 1e6).round() as i64,
        }
    }

    /// `YYYY-MM-DDTHH:MM:SS.ffffff` (no zone letter: CCSDS declares the time system apart).
    pub fn iso(self) -> String {
        let days = self.micros.div_euclid(MICROS_PER_DAY);
        let us = self.micros.rem_euclid(MICROS_PER_DAY);
        let (y, m, d) = civil_from_days(days);
        let s = us / 1_000_000;
        format!(
            "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}.{:06}",
            s / 3600,
            s / 60 % 60,
            s % 60,
            us % 1_000_000
        )
    }
}
