//! Line segments built one call chain at a time, in the spirit of rerun's `re_renderer`
//! `LineDrawableBuilder`: `batch.add_segment(a, b).width_px(2.0).color(c).round_caps()`.

use glam::Vec3;

use super::style::{LineFlags, LineInstance};

/// A list of line segments drawn in one call (one layer of the frame).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LineBatch {
    pub segments: Vec<LineInstance>,
}

impl LineBatch {
    /// Adds the segment `p0`-`p1` (1 px wide, white, solid, flat caps, no head) and returns it to
    /// be styled. A segment with a non-finite end is not added; its styling then does nothing.
    pub fn add_segment(&mut self, p0: Vec3, p1: Vec3) -> SegmentBuilder<'_> {
        if !(p0.is_finite() && p1.is_finite()) {
            return SegmentBuilder(None);
        }
        self.segments.push(LineInstance {
            p0: p0.to_array(),
            width_px: 1.0,
            p1: p1.to_array(),
            c0: [1.0; 4],
            c1: [1.0; 4],
            ..Default::default()
        });
        SegmentBuilder(self.segments.last_mut())
    }

    pub fn len(&self) -> usize {
        self.segments.len()
    }

    pub fn is_empty(&self) -> bool {
        self.segments.is_empty()
    }
}

/// The style of the segment just added by [`LineBatch::add_segment`].
pub struct SegmentBuilder<'a>(Option<&'a mut LineInstance>);

impl SegmentBuilder<'_> {
    fn with(mut self, f: impl FnOnce(&mut LineInstance)) -> Self {
        if let Some(s) = self.0.as_deref_mut() {
            f(s);
        }
        self
    }

    pub fn width_px(self, w: f32) -> Self {
        self.with(|s| s.width_px = w)
    }

    /// One sRGB colour and opacity over the whole segment.
    pub fn color(self, c: [f32; 4]) -> Self {
        self.colors(c, c)
    }

    /// Colour at `p0` blending into the colour at `p1`.
    pub fn colors(self, c0: [f32; 4], c1: [f32; 4]) -> Self {
        self.with(|s| {
            s.c0 = c0;
            s.c1 = c1;
        })
    }

    pub fn round_caps(self) -> Self {
        self.with(|s| s.flags |= LineFlags::ROUND_CAPS)
    }

    /// Dashes (and gaps) of `px` pixels.
    pub fn dashed(self, px: f32) -> Self {
        self.with(|s| s.dash_px = px)
    }

    /// A filled arrow head of `px` pixels at the `p1` end.
    pub fn arrow_head(self, px: f32) -> Self {
        self.with(|s| s.head_px = px)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_take_their_style_and_broken_ones_are_dropped() {
        let mut b = LineBatch::default();
        b.add_segment(Vec3::ZERO, Vec3::X)
            .width_px(2.0)
            .colors([1.0, 0.0, 0.0, 1.0], [0.0, 0.0, 1.0, 0.5])
            .round_caps()
            .dashed(5.0)
            .arrow_head(9.0);
        b.add_segment(Vec3::NAN, Vec3::X).width_px(3.0);
        b.add_segment(Vec3::Y, Vec3::Z);
        assert_eq!(b.len(), 2);
        let s = b.segments[0];
        assert_eq!((s.width_px, s.dash_px, s.head_px), (2.0, 5.0, 9.0));
        assert_eq!(s.flags, LineFlags::ROUND_CAPS);
        assert_eq!(s.c1, [0.0, 0.0, 1.0, 0.5]);
        let plain = b.segments[1];
        assert_eq!((plain.width_px, plain.flags), (1.0, LineFlags::empty()));
        assert_eq!((plain.dash_px, plain.head_px), (0.0, 0.0));
    }
}
