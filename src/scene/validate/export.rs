//! `[export]`: where `pivot export` places the scene in time and space (docs/exports.md).

use super::checks::Validator;
use crate::limits::{EXPORT_NAME_LEN, EXPORT_ORIGIN};
use crate::scene::epoch::Epoch;
use crate::scene::error::SceneError;
use crate::scene::raw::RawExport;
use crate::scene::settings::ExportSettings;

impl Validator<'_> {
    pub(crate) fn export(&self, raw: Option<&RawExport>) -> Result<ExportSettings, SceneError> {
        let mut out = ExportSettings::default();
        let Some(raw) = raw else { return Ok(out) };
        if let Some(e) = &raw.epoch {
            out.epoch = Epoch::parse(e).ok_or_else(|| {
                self.err(
                    "export.epoch",
                    format!("is {e:?}; allowed: an ISO 8601 UTC date and time YYYY-MM-DDTHH:MM:SS[.fraction][Z], years 1000 to 9999"),
                )
            })?;
        }
        if let Some(c) = &raw.center_name {
            let ok = c.len() <= EXPORT_NAME_LEN
                && c.bytes().next().is_some_and(|b| b.is_ascii_uppercase())
                && c.bytes()
                    .all(|b| b.is_ascii_uppercase() || b.is_ascii_digit() || b" _-".contains(&b));
            if !ok {
                return Err(self.err("export.center_name", format!("is {c:?}; allowed: 1 to {EXPORT_NAME_LEN} characters A-Z, 0-9, space, '_' or '-', starting with a letter (a CCSDS CENTER_NAME such as EARTH)")));
            }
            out.center_name = c.clone();
        }
        if let Some(r) = &raw.ref_frame {
            out.ref_frame = self.choice("export.ref_frame", r)?;
        }
        if let Some(o) = raw.origin {
            out.origin = self.finite3("export.origin", o, "m")?;
            if !EXPORT_ORIGIN.contains(out.origin.norm()) {
                return Err(self.err(
                    "export.origin",
                    format!(
                        "is {o:?}, {:?} m from the frame's centre; allowed: {EXPORT_ORIGIN}",
                        out.origin.norm()
                    ),
                ));
            }
        }
        Ok(out)
    }
}
