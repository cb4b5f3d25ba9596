//! The automatic camera: framed once on the whole maneuver, the same for every frame. It frames
//! the scene inside a region of the image it is given; where that region comes from (the space
//! the overlay leaves) is not its concern.

use glam::{Mat4, Vec3, Vec4};

use super::options::CameraOptions;
use super::scene::{SceneStatics, axis_basis};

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

/// Margin around the framed maneuver.
const MARGIN: f32 = 1.10;

/// The camera's axes and the maneuver's extents along them, before the eye is placed.
struct Aim {
    fwd: Vec3,
    up: Vec3,
    right: Vec3,
    /// Centre of the extents (local frame).
    target: Vec3,
    /// xmin, xmax, ymin, ymax along `right` and `up`, padded by a body's size.
    ext: [f32; 4],
    pad: f32,
    radius: f32,
    /// Width over height of the region.
    aspect: f32,
    /// How far the shift can bring a framed point towards or away from the eye.
    reach: f32,
}

/// The eye's direction (forward) and up vector: down the axis in the top view, else from the
/// azimuth and elevation in the axis frame.
fn look_direction(statics: &SceneStatics, opts: &CameraOptions) -> (Vec3, Vec3) {
    let (e1, e2, a) = axis_basis(statics.axis0);
    if opts.top_view {
        (-a, e2)
    } else {
        let az = (opts.azimuth_deg as f32).to_radians();
        let el = (opts.elevation_deg as f32).clamp(-89.0, 89.0).to_radians();
        let to_eye = (e1 * az.sin() - e2 * az.cos()) * el.cos() + a * el.sin();
        (-to_eye.normalize(), a)
    }
}

impl Aim {
    fn new(statics: &SceneStatics, opts: &CameraOptions, aspect: f32, reach: f32) -> Self {
        let radius = statics.radius.max(1e-3);
        let (fwd, up) = look_direction(statics, opts);
        let right = fwd.cross(up).normalize();
        let up = right.cross(fwd).normalize();
        let mut ext = [
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::INFINITY,
            f32::NEG_INFINITY,
        ];
        for p in &statics.frame_points {
            let (x, y) = (p.dot(right), p.dot(up));
            ext = [ext[0].min(x), ext[1].max(x), ext[2].min(y), ext[3].max(y)];
        }
        if !ext[0].is_finite() || !ext[2].is_finite() {
            ext = [-radius, radius, -radius, radius];
        }
        let pad = statics.sphere_radius * 2.0;
        let ext = [ext[0] - pad, ext[1] + pad, ext[2] - pad, ext[3] + pad];
        let target = right * (0.5 * (ext[0] + ext[1])) + up * (0.5 * (ext[2] + ext[3]));
        Self {
            fwd,
            up,
            right,
            target,
            ext,
            pad,
            radius,
            aspect,
            reach,
        }
    }

    /// The top view: (view, projection of the region, eye, target).
    fn orthographic(&self, distance: Option<f64>, mv: CameraMove) -> (Mat4, Mat4, Vec3, Vec3) {
        let half_w = 0.5 * (self.ext[1] - self.ext[0]) * MARGIN;
        let half_h = 0.5 * (self.ext[3] - self.ext[2]) * MARGIN;
        let mut hh = half_h.max(half_w / self.aspect).max(1e-3);
        if let Some(d) = distance {
            // In the top view "distance" sets the half height of the view (m).
            hh = (d as f32).max(1e-3);
        }
        let hh = (hh * mv.dolly).max(1e-3);
        let hw = hh * self.aspect;
        let target = self.target + mv.shift;
        let (radius, reach) = (self.radius, self.reach);
        let dist = radius * 4.0 + 1.0 + reach;
        let eye = target - self.fwd * dist;
        let view = Mat4::look_at_rh(eye, target, self.up);
        let proj = Mat4::orthographic_rh(-hw, hw, -hh, hh, 0.0, dist + radius * 4.0 + 1.0 + reach);
        (view, proj, eye, target)
    }

    /// Smallest distance at which every point is inside the view.
    fn fit_distance(&self, points: &[Vec3], tan: (f32, f32)) -> f32 {
        let mut need = 0.0f32;
        for p in points {
            let q = *p - self.target;
            let x = q.dot(self.right).abs() * MARGIN;
            let y = q.dot(self.up).abs() * MARGIN;
            let z = q.dot(self.fwd);
            need = need.max(x / tan.0 - z).max(y / tan.1 - z);
        }
        need.max(self.radius * 0.5) + self.pad
    }

    /// Refines target and distance on the projected extents: centres them in the region and
    /// fills it.
    fn refine(&self, points: &[Vec3], tan: (f32, f32), dist: f32) -> (Vec3, f32) {
        let (tan_x, tan_y) = tan;
        let (mut target, mut dist) = (self.target, dist);
        for _ in 0..4 {
            let mut b = [
                f32::INFINITY,
                f32::NEG_INFINITY,
                f32::INFINITY,
                f32::NEG_INFINITY,
            ];
            for p in points {
                let q = *p - target;
                let z = dist + q.dot(self.fwd);
                if z <= dist * 0.02 {
                    continue;
                }
                let x = q.dot(self.right) / (z * tan_x);
                let y = q.dot(self.up) / (z * tan_y);
                b = [b[0].min(x), b[1].max(x), b[2].min(y), b[3].max(y)];
            }
            if !b.iter().all(|v| v.is_finite()) {
                break;
            }
            let padx = self.pad / (dist * tan_x);
            let pady = self.pad / (dist * tan_y);
            let (cx, cy) = (0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]));
            let ex = 0.5 * (b[1] - b[0]) + padx;
            let ey = 0.5 * (b[3] - b[2]) + pady;
            let scale = ex.max(ey) * MARGIN;
            if !(scale.is_finite() && scale > 1e-6) {
                break;
            }
            target += self.right * (cx * dist * tan_x) + self.up * (cy * dist * tan_y);
            dist = (dist * scale).max(self.radius * 0.05);
        }
        (target, dist)
    }

    /// A perspective view: (view, projection of the region, eye, target).
    fn perspective(
        &self,
        points: &[Vec3],
        opts: &CameraOptions,
        mv: CameraMove,
    ) -> (Mat4, Mat4, Vec3, Vec3) {
        let fov = (opts.fov_deg as f32).to_radians();
        let tan_y = (0.5 * fov).tan();
        let tan = (tan_y * self.aspect, tan_y);
        let (target, dist) = match opts.distance {
            Some(d) => (self.target, d as f32),
            None => self.refine(points, tan, self.fit_distance(points, tan)),
        };
        let target = target + mv.shift;
        let dist = dist * mv.dolly;
        let eye = target - self.fwd * dist;
        let view = Mat4::look_at_rh(eye, target, self.up);
        let (radius, reach) = (self.radius, self.reach);
        let near = (dist - radius * 6.0 - reach).max(dist * 0.01).max(1e-3);
        let far = dist + radius * 6.0 + 1.0 + reach;
        let proj = Mat4::perspective_rh(fov, self.aspect, near, far);
        (view, proj, eye, target)
    }
}

/// The matrix that squeezes a projection of the whole image into `region` (NDC y up, pixels y
/// down).
fn squeeze(region: Framing, w: f32, h: f32) -> Mat4 {
    let nx0 = region.x0 / w * 2.0 - 1.0;
    let nx1 = region.x1 / w * 2.0 - 1.0;
    let ny0 = 1.0 - region.y1 / h * 2.0;
    let ny1 = 1.0 - region.y0 / h * 2.0;
    Mat4::from_cols(
        Vec4::new(0.5 * (nx1 - nx0), 0.0, 0.0, 0.0),
        Vec4::new(0.0, 0.5 * (ny1 - ny0), 0.0, 0.0),
        Vec4::new(0.0, 0.0, 1.0, 0.0),
        Vec4::new(0.5 * (nx0 + nx1), 0.5 * (ny0 + ny1), 0.0, 1.0),
    )
}

/// A usable move: a dolly that is not positive or finite, or a shift that is not finite, moves
/// nothing.
fn sane(mv: CameraMove) -> CameraMove {
    CameraMove {
        dolly: if mv.dolly.is_finite() && mv.dolly > 0.0 {
            mv.dolly
        } else {
            1.0
        },
        shift: if mv.shift.is_finite() {
            mv.shift
        } else {
            Vec3::ZERO
        },
    }
}

impl Camera {
    /// Frames the maneuver of `statics` from the options, inside `region` of a `width` x
    /// `height` image.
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
        let mv = sane(mv);
        let w = width.max(1) as f32;
        let h = height.max(1) as f32;
        let rw = (region.x1 - region.x0).max(8.0);
        let rh = (region.y1 - region.y0).max(8.0);
        let aim = Aim::new(statics, opts, rw / rh, mv.shift.length());
        let (view, proj_region, eye, target) = if opts.top_view {
            aim.orthographic(opts.distance, mv)
        } else {
            aim.perspective(&statics.frame_points, opts, mv)
        };
        Camera {
            view,
            proj: squeeze(region, w, h) * proj_region,
            eye,
            target,
            forward: aim.fwd,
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
