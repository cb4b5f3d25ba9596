//! The automatic camera: framed once on the whole maneuver, the same for every frame.

use glam::{Mat4, Vec3, Vec4};

use super::CameraOptions;
use super::scene::SceneStatics;

/// The part of the image where the 3-D scene is framed (pixels, y down), the rest being left to
/// the overlay panels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Framing {
    pub x0: f32,
    pub y0: f32,
    pub x1: f32,
    pub y1: f32,
}

/// How an interactive viewer moves the automatic camera: a dolly along the line of sight and a
/// shift of the point it looks at. The default moves nothing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraMove {
    /// Distance to the target over the framed one (< 1: closer). In the top view (orthographic,
    /// where distance changes nothing) it scales the half height of the view instead.
    pub dolly: f32,
    /// Moves the target (and the eye with it), local frame, m.
    pub shift: Vec3,
}

impl Default for CameraMove {
    fn default() -> Self {
        Self {
            dolly: 1.0,
            shift: Vec3::ZERO,
        }
    }
}

/// A camera in the scene's local frame (world positions minus [`SceneStatics::origin`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    pub view: Mat4,
    pub proj: Mat4,
    pub eye: Vec3,
    /// The point looked at (the framed centre, unless moved).
    pub target: Vec3,
    pub forward: Vec3,
    pub ortho: bool,
    pub width: u32,
    pub height: u32,
}

/// An orthonormal basis (e1, e2, axis) of the axis frame.
pub(crate) fn axis_basis(axis: Vec3) -> (Vec3, Vec3, Vec3) {
    let a = if axis.is_finite() && axis.length_squared() > 1e-12 {
        axis.normalize()
    } else {
        Vec3::Z
    };
    // Take world x projected onto the plane as e1 when possible, so that z-axis scenes keep x/y.
    let mut e1 = Vec3::X - a * a.dot(Vec3::X);
    if e1.length_squared() < 1e-6 {
        e1 = Vec3::Y - a * a.dot(Vec3::Y);
    }
    let e1 = e1.normalize();
    let e2 = a.cross(e1);
    (e1, e2, a)
}

impl Camera {
    /// Frames `points` (local frame) from the options, inside `region` of a `width` x `height`
    /// image.
    pub fn frame(
        statics: &SceneStatics,
        opts: &CameraOptions,
        width: u32,
        height: u32,
        region: Framing,
    ) -> Camera {
        Self::frame_moved(statics, opts, width, height, region, CameraMove::default())
    }

    /// [`Self::frame`], then dollied and shifted by `mv` (the same camera for the default).
    pub fn frame_moved(
        statics: &SceneStatics,
        opts: &CameraOptions,
        width: u32,
        height: u32,
        region: Framing,
        mv: CameraMove,
    ) -> Camera {
        let dolly = if mv.dolly.is_finite() && mv.dolly > 0.0 {
            mv.dolly
        } else {
            1.0
        };
        let shift = if mv.shift.is_finite() {
            mv.shift
        } else {
            Vec3::ZERO
        };
        // How far the shift can bring a framed point towards or away from the eye.
        let reach = shift.length();
        let w = width.max(1) as f32;
        let h = height.max(1) as f32;
        let rw = (region.x1 - region.x0).max(8.0);
        let rh = (region.y1 - region.y0).max(8.0);
        let aspect = rw / rh;
        let (e1, e2, a) = axis_basis(statics.axis0);
        let radius = statics.radius.max(1e-3);
        let points = &statics.frame_points;

        let (fwd, up) = if opts.top_view {
            (-a, e2)
        } else {
            let az = (opts.azimuth_deg as f32).to_radians();
            let el = (opts.elevation_deg as f32).clamp(-89.0, 89.0).to_radians();
            let to_eye = (e1 * az.sin() - e2 * az.cos()) * el.cos() + a * el.sin();
            (-to_eye.normalize(), a)
        };
        let right = fwd.cross(up).normalize();
        let up = right.cross(fwd).normalize();

        // Extents of the maneuver in the camera's screen axes, about the framed centre.
        let mut xmin = f32::INFINITY;
        let mut xmax = f32::NEG_INFINITY;
        let mut ymin = f32::INFINITY;
        let mut ymax = f32::NEG_INFINITY;
        for p in points {
            let x = p.dot(right);
            let y = p.dot(up);
            xmin = xmin.min(x);
            xmax = xmax.max(x);
            ymin = ymin.min(y);
            ymax = ymax.max(y);
        }
        if !xmin.is_finite() || !ymin.is_finite() {
            xmin = -radius;
            xmax = radius;
            ymin = -radius;
            ymax = radius;
        }
        let pad = statics.sphere_radius * 2.0;
        xmin -= pad;
        xmax += pad;
        ymin -= pad;
        ymax += pad;
        let target = right * (0.5 * (xmin + xmax)) + up * (0.5 * (ymin + ymax));
        let margin = 1.10;

        let (view, proj_region, eye, target) = if opts.top_view {
            let half_w = 0.5 * (xmax - xmin) * margin;
            let half_h = 0.5 * (ymax - ymin) * margin;
            let mut hh = half_h.max(half_w / aspect).max(1e-3);
            if let Some(d) = opts.distance {
                // In the top view "distance" sets the half height of the view (m).
                hh = (d as f32).max(1e-3);
            }
            let hh = (hh * dolly).max(1e-3);
            let hw = hh * aspect;
            let target = target + shift;
            let dist = radius * 4.0 + 1.0 + reach;
            let eye = target - fwd * dist;
            let view = Mat4::look_at_rh(eye, target, up);
            let proj =
                Mat4::orthographic_rh(-hw, hw, -hh, hh, 0.0, dist + radius * 4.0 + 1.0 + reach);
            (view, proj, eye, target)
        } else {
            let fov = (opts.fov_deg as f32).to_radians();
            let tan_y = (0.5 * fov).tan();
            let tan_x = tan_y * aspect;
            let dist = match opts.distance {
                Some(d) => d as f32,
                None => {
                    // Smallest distance at which every point is inside the view.
                    let mut need = 0.0f32;
                    for p in points {
                        let q = *p - target;
                        let x = q.dot(right).abs() * margin;
                        let y = q.dot(up).abs() * margin;
                        let z = q.dot(fwd);
                        need = need.max(x / tan_x - z).max(y / tan_y - z);
                    }
                    need.max(radius * 0.5) + pad
                }
            };
            let mut target = target;
            let mut dist = dist;
            if opts.distance.is_none() {
                // Refine on the projected extents: centre them in the region and fill it.
                for _ in 0..4 {
                    let mut b = [
                        f32::INFINITY,
                        f32::NEG_INFINITY,
                        f32::INFINITY,
                        f32::NEG_INFINITY,
                    ];
                    for p in points {
                        let q = *p - target;
                        let z = dist + q.dot(fwd);
                        if z <= dist * 0.02 {
                            continue;
                        }
                        let x = q.dot(right) / (z * tan_x);
                        let y = q.dot(up) / (z * tan_y);
                        b = [b[0].min(x), b[1].max(x), b[2].min(y), b[3].max(y)];
                    }
                    if !b.iter().all(|v| v.is_finite()) {
                        break;
                    }
                    let padx = pad / (dist * tan_x);
                    let pady = pad / (dist * tan_y);
                    let (cx, cy) = (0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]));
                    let ex = 0.5 * (b[1] - b[0]) + padx;
                    let ey = 0.5 * (b[3] - b[2]) + pady;
                    let scale = ex.max(ey) * margin;
                    if !(scale.is_finite() && scale > 1e-6) {
                        break;
                    }
                    target += right * (cx * dist * tan_x) + up * (cy * dist * tan_y);
                    dist = (dist * scale).max(radius * 0.05);
                }
            }
            let target = target + shift;
            let dist = dist * dolly;
            let eye = target - fwd * dist;
            let view = Mat4::look_at_rh(eye, target, up);
            let near = (dist - radius * 6.0 - reach).max(dist * 0.01).max(1e-3);
            let far = dist + radius * 6.0 + 1.0 + reach;
            let proj = Mat4::perspective_rh(fov, aspect, near, far);
            (view, proj, eye, target)
        };

        // Squeeze the projection into the region (NDC y up, pixels y down).
        let nx0 = region.x0 / w * 2.0 - 1.0;
        let nx1 = region.x1 / w * 2.0 - 1.0;
        let ny0 = 1.0 - region.y1 / h * 2.0;
        let ny1 = 1.0 - region.y0 / h * 2.0;
        let squeeze = Mat4::from_cols(
            Vec4::new(0.5 * (nx1 - nx0), 0.0, 0.0, 0.0),
            Vec4::new(0.0, 0.5 * (ny1 - ny0), 0.0, 0.0),
            Vec4::new(0.0, 0.0, 1.0, 0.0),
            Vec4::new(0.5 * (nx0 + nx1), 0.5 * (ny0 + ny1), 0.0, 1.0),
        );
        Camera {
            view,
            proj: squeeze * proj_region,
            eye,
            target,
            forward: fwd,
            ortho: opts.top_view,
            width,
            height,
        }
    }

    /// The same camera for a local frame whose origin moved by `delta` (local points become
    /// `p - delta`): what a held camera needs when a re-plan moves [`SceneStatics::origin`].
    pub fn rebased(&self, delta: Vec3) -> Camera {
        Camera {
            view: self.view * Mat4::from_translation(delta),
            eye: self.eye - delta,
            target: self.target - delta,
            ..self.clone()
        }
    }

    /// Distance from the eye to the target (m).
    pub fn distance(&self) -> f32 {
        (self.target - self.eye).length()
    }

    pub fn view_proj(&self) -> Mat4 {
        self.proj * self.view
    }

    /// Pixel position (y down) and view depth of a local point; `None` behind the camera.
    pub fn project(&self, p: Vec3) -> Option<(f32, f32, f32)> {
        let c = self.view_proj() * p.extend(1.0);
        if !c.is_finite() || c.w <= 1e-6 {
            return None;
        }
        let ndc = c.truncate() / c.w;
        let x = (ndc.x * 0.5 + 0.5) * self.width as f32;
        let y = (0.5 - ndc.y * 0.5) * self.height as f32;
        Some((x, y, c.w))
    }

    /// Size of one pixel in world units at view depth `depth`.
    pub fn world_per_pixel(&self, depth: f32) -> f32 {
        let p11 = self.proj.y_axis.y.abs().max(1e-9);
        if self.ortho {
            2.0 / (p11 * self.height as f32)
        } else {
            2.0 * depth / (p11 * self.height as f32)
        }
    }
}
