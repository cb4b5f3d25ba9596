//! The [`Validator`] and the checks every table uses: a sign, a range of `crate::limits`, finite
//! coordinates, a named choice.

use nalgebra::Vector3;

use crate::limits::{COORDINATE_M, Span};
use crate::scene::error::SceneError;
use crate::sim::model::UnknownName;

/// Checks the raw tables of one file; `file` names it in every error.
pub(crate) struct Validator<'a> {
    pub(crate) file: &'a str,
}

impl Validator<'_> {
    pub(crate) fn err(&self, field: impl AsRef<str>, message: impl AsRef<str>) -> SceneError {
        SceneError::new(self.file, field, message)
    }

    /// A named choice (`Model`, `Cost`, `Search`) from its one spelling.
    pub(crate) fn choice<T: std::str::FromStr<Err = UnknownName>>(
        &self,
        field: &str,
        word: &str,
    ) -> Result<T, SceneError> {
        word.parse()
            .map_err(|e: UnknownName| self.err(field, e.to_string()))
    }

    pub(crate) fn positive(&self, field: &str, value: f64, unit: &str) -> Result<f64, SceneError> {
        if value.is_finite() && value > 0.0 {
            Ok(value)
        } else {
            Err(self.err(
                field,
                format!("is {value:?}; it must be a finite number > 0 ({unit})"),
            ))
        }
    }

    pub(crate) fn non_negative(
        &self,
        field: &str,
        value: f64,
        unit: &str,
    ) -> Result<f64, SceneError> {
        if value.is_finite() && value >= 0.0 {
            Ok(value)
        } else {
            Err(self.err(
                field,
                format!("is {value:?}; it must be a finite number >= 0 ({unit})"),
            ))
        }
    }

    pub(crate) fn finite3(
        &self,
        field: &str,
        v: [f64; 3],
        unit: &str,
    ) -> Result<Vector3<f64>, SceneError> {
        if v.iter().all(|c| c.is_finite()) {
            Ok(Vector3::from(v))
        } else {
            Err(self.err(
                field,
                format!("is {v:?}; every coordinate must be a finite number ({unit})"),
            ))
        }
    }

    /// `value` finite, > 0 and inside `span`: [`Validator::positive`]'s message, then
    /// [`Validator::within`]'s.
    pub(crate) fn positive_within(
        &self,
        field: &str,
        value: f64,
        unit: &str,
        span: &Span,
    ) -> Result<f64, SceneError> {
        let value = self.positive(field, value, unit)?;
        self.within(field, value, span)
    }

    /// `value` (already finite and of the right sign) inside `span`, the range in which pivot
    /// computes correctly.
    pub(crate) fn within(&self, field: &str, value: f64, span: &Span) -> Result<f64, SceneError> {
        span.check(value).map_err(|range| {
            self.err(
                field,
                format!("is {value:?}; allowed: {range} (where pivot computes correctly)"),
            )
        })
    }

    /// A point whose every coordinate lies in `COORDINATE_M`.
    pub(crate) fn coordinates(
        &self,
        field: &str,
        p: Vector3<f64>,
    ) -> Result<Vector3<f64>, SceneError> {
        if p.iter().all(|c| COORDINATE_M.contains(*c)) {
            return Ok(p);
        }
        Err(self.err(
            field,
            format!(
                "is {:?}; allowed: every coordinate {COORDINATE_M} (where pivot computes correctly)",
                [p.x, p.y, p.z]
            ),
        ))
    }
}
