//! The kinds of range: a span of reals with its unit, a count, a pixel size; each says itself in
//! words for the one-line error a user sees.

use std::fmt;

/// Whether an end of a [`Span`] belongs to it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum End {
    Closed,
    Open,
}

/// A range of real numbers with a unit, e.g. `(0, 1000] frames per second`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Span {
    pub min: f64,
    pub min_end: End,
    pub max: f64,
    pub max_end: End,
    /// The unit in words, after the numbers ("degrees"); empty for none.
    pub unit: &'static str,
}

impl Span {
    /// `[min, max]`.
    pub const fn closed(min: f64, max: f64, unit: &'static str) -> Self {
        Self {
            min,
            min_end: End::Closed,
            max,
            max_end: End::Closed,
            unit,
        }
    }

    /// `(min, max]`.
    pub const fn open_closed(min: f64, max: f64, unit: &'static str) -> Self {
        Self {
            min,
            min_end: End::Open,
            max,
            max_end: End::Closed,
            unit,
        }
    }

    /// `[min, max)`.
    pub const fn closed_open(min: f64, max: f64, unit: &'static str) -> Self {
        Self {
            min,
            min_end: End::Closed,
            max,
            max_end: End::Open,
            unit,
        }
    }

    /// True for a finite `v` inside the range.
    pub fn contains(&self, v: f64) -> bool {
        let above = match self.min_end {
            End::Closed => v >= self.min,
            End::Open => v > self.min,
        };
        let below = match self.max_end {
            End::Closed => v <= self.max,
            End::Open => v < self.max,
        };
        v.is_finite() && above && below
    }

    /// `v` if it lies in the range, else the words of the range (for "allowed: ...").
    pub fn check(&self, v: f64) -> Result<f64, OutOfRange> {
        if self.contains(v) {
            Ok(v)
        } else {
            Err(OutOfRange(self.to_string()))
        }
    }
}

impl fmt::Display for Span {
    /// `1 to 150 degrees` for a closed range, `(0, 1000] frames per second` otherwise.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        let (min, max) = (bound(self.min), bound(self.max));
        match (self.min_end, self.max_end) {
            (End::Closed, End::Closed) => write!(f, "{min} to {max}{unit}"),
            (lo, hi) => {
                let l = if lo == End::Closed { '[' } else { '(' };
                let h = if hi == End::Closed { ']' } else { ')' };
                write!(f, "{l}{min}, {max}{h}{unit}")
            }
        }
    }
}

/// An end of a range as a user reads it: whole numbers as they are, others to 9 significant
/// digits (a bound computed as 1e6 / 30 reads 33333.3333, not 33333.333333333336).
fn bound(v: f64) -> String {
    if v.fract() == 0.0 && v.abs() < 1e15 {
        return format!("{v}");
    }
    let digits = (8 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.digits$}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// A range of whole numbers, both ends included.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Count {
    pub min: u64,
    pub max: u64,
}

impl Count {
    pub fn contains(&self, v: u64) -> bool {
        (self.min..=self.max).contains(&v)
    }

    pub fn check(&self, v: u64) -> Result<u64, OutOfRange> {
        if self.contains(v) {
            Ok(v)
        } else {
            Err(OutOfRange(self.to_string()))
        }
    }
}

impl fmt::Display for Count {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} to {}", self.min, self.max)
    }
}

/// A range of picture sizes in pixels, `min` to `max` on each side.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PixelSize {
    pub min: (u32, u32),
    pub max: (u32, u32),
}

impl PixelSize {
    pub fn contains(&self, (w, h): (u32, u32)) -> bool {
        (self.min.0..=self.max.0).contains(&w) && (self.min.1..=self.max.1).contains(&h)
    }

    /// `(w, h)` if it lies in the range, else the words of the range.
    pub fn check(&self, size: (u32, u32)) -> Result<(u32, u32), OutOfRange> {
        if self.contains(size) {
            Ok(size)
        } else {
            Err(OutOfRange(self.to_string()))
        }
    }

    /// Parses `WxH` (or `WXH`) and checks the range. The error says which is wrong: the form
    /// or the range.
    pub fn parse(&self, s: &str) -> Result<(u32, u32), SizeError> {
        let parsed = s.split_once(['x', 'X']).and_then(|(w, h)| {
            Some((w.trim().parse::<u32>().ok()?, h.trim().parse::<u32>().ok()?))
        });
        let size = parsed.ok_or(SizeError::Form)?;
        self.check(size).map_err(|_| SizeError::Range(*self))
    }
}

impl fmt::Display for PixelSize {
    /// `16x16 to 8192x8192 pixels`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}x{} to {}x{} pixels",
            self.min.0, self.min.1, self.max.0, self.max.1
        )
    }
}

/// A value outside its range; displays the range's words ("1 to 150 degrees"), for "allowed: ...".
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct OutOfRange(pub String);

/// Why a `WxH` text is not a size in its range.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SizeError {
    #[error("expected WIDTHxHEIGHT in pixels, e.g. 1280x720")]
    Form,
    #[error("allowed: {0}")]
    Range(PixelSize),
}
