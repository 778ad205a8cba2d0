//! An orbit camera around a target point, z up (the ROS convention), that can frame a bounding
//! box; matrices for wgpu's 0…1 depth range.

use nalgebra::{Matrix4, Perspective3, Point3, Vector3};

/// The farthest a camera stands from its target (metres): a scene larger than this is seen
/// from here, not framed.
pub const MAX_DISTANCE: f32 = 1e6;

/// Yaw and pitch in radians, distance in metres, looking at `target`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OrbitCamera {
    pub yaw: f32,
    pub pitch: f32,
    pub distance: f32,
    pub target: [f32; 3],
    /// Vertical field of view in radians.
    pub fov_y: f32,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        Self {
            yaw: 0.6,
            pitch: 0.35,
            distance: 2.0,
            target: [0.0, 0.0, 0.4],
            fov_y: 45f32.to_radians(),
        }
    }
}

impl OrbitCamera {
    /// A camera at the default angles that sees the whole box.
    pub fn framing(lo: [f64; 3], hi: [f64; 3]) -> Self {
        let mut cam = Self::default();
        cam.frame(lo, hi);
        cam
    }

    /// Keeps the angles and moves target and distance so the box fills a square view.
    pub fn frame(&mut self, lo: [f64; 3], hi: [f64; 3]) {
        self.frame_for_aspect(lo, hi, 1.0);
    }

    /// Like [`Self::frame`] for a viewport of the given aspect ratio (width / height): a tall
    /// view uses its narrower horizontal field of view.
    pub fn frame_for_aspect(&mut self, lo: [f64; 3], hi: [f64; 3], aspect: f32) {
        if !(lo.iter().chain(&hi).all(|v| v.is_finite())) {
            return;
        }
        let center = [
            (lo[0] + hi[0]) / 2.0,
            (lo[1] + hi[1]) / 2.0,
            (lo[2] + hi[2]) / 2.0,
        ];
        let radius = ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2) + (hi[2] - lo[2]).powi(2))
            .sqrt()
            / 2.0;
        let radius = radius.max(0.05) as f32;
        let target = center.map(|c| c as f32);
        let half_y = self.fov_y / 2.0;
        let half_x = (aspect.max(1e-3) * half_y.tan()).atan();
        let distance = radius / half_y.min(half_x).sin() * 1.05;
        // a box past what f32 holds (a bone of 1e308): the view stays where it is
        if distance.is_finite() && distance <= MAX_DISTANCE && target.iter().all(|c| c.is_finite())
        {
            self.target = target;
            self.distance = distance;
        }
    }

    /// Turns the camera by mouse deltas (radians); the pitch stays short of the poles.
    pub fn orbit(&mut self, dyaw: f32, dpitch: f32) {
        self.yaw += dyaw;
        self.pitch = (self.pitch + dpitch).clamp(-1.5, 1.5);
    }

    /// Zooms by a factor (> 1 moves away).
    pub fn zoom(&mut self, factor: f32) {
        self.distance = (self.distance * factor).clamp(0.01, 1000.0);
    }

    /// Moves the target in the view plane by a fraction of the distance.
    pub fn pan(&mut self, dx: f32, dy: f32) {
        let eye = self.eye();
        let forward = (Vector3::from(self.target) - Vector3::from(eye)).normalize();
        let right = forward
            .cross(&Vector3::z())
            .try_normalize(1e-6)
            .unwrap_or(Vector3::x());
        let up = right.cross(&forward);
        let shift = (right * -dx + up * dy) * self.distance;
        for k in 0..3 {
            self.target[k] += shift[k];
        }
    }

    /// The eye position.
    pub fn eye(&self) -> [f32; 3] {
        let (cp, sp) = (self.pitch.cos(), self.pitch.sin());
        let distance = self.usable_distance();
        [
            self.target[0] + distance * cp * self.yaw.cos(),
            self.target[1] + distance * cp * self.yaw.sin(),
            self.target[2] + distance * sp,
        ]
    }

    /// The distance within bounds (a stored one from a file may be anything): finite, at most
    /// [`MAX_DISTANCE`], so that near and far stay apart as the projection needs.
    fn usable_distance(&self) -> f32 {
        match self.distance.is_finite() {
            true => self.distance.clamp(1e-3, MAX_DISTANCE),
            false => Self::default().distance,
        }
    }

    /// Projection × view for a viewport aspect ratio (width / height), depth mapped to 0…1.
    pub fn view_proj(&self, aspect: f32) -> Matrix4<f32> {
        let eye = Point3::from(self.eye());
        let view = Matrix4::look_at_rh(&eye, &Point3::from(self.target), &Vector3::z());
        let distance = self.usable_distance();
        let near = (distance * 0.01).max(1e-3);
        let far = distance * 20.0 + 10.0;
        let proj = Perspective3::new(aspect.max(1e-3), self.fov_y, near, far).to_homogeneous();
        // OpenGL clip z ∈ [−1, 1] → wgpu z ∈ [0, 1]
        let depth = Matrix4::new(
            1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.5, 0.5, 0.0, 0.0, 0.0, 1.0,
        );
        depth * proj * view
    }
}

/// A world point in normalized device coordinates (x, y ∈ [−1, 1] on screen, y up; z the
/// depth, 0…1), or `None` behind the eye. In f64: depth near the far plane needs the digits.
pub fn project(view_proj: &Matrix4<f32>, p: [f64; 3]) -> Option<[f64; 3]> {
    let clip = view_proj.cast::<f64>() * nalgebra::Vector4::new(p[0], p[1], p[2], 1.0);
    (clip.w > 1e-12).then(|| [clip.x / clip.w, clip.y / clip.w, clip.z / clip.w])
}

/// The world point at normalized device coordinates `ndc` (the inverse of [`project`]); at a
/// fixed depth z, a plane facing the camera.
pub fn unproject(view_proj: &Matrix4<f32>, ndc: [f64; 3]) -> Option<[f64; 3]> {
    let inverse = view_proj.cast::<f64>().try_inverse()?;
    let w = inverse * nalgebra::Vector4::new(ndc[0], ndc[1], ndc[2], 1.0);
    (w.w.abs() > 1e-15).then(|| [w.x / w.w, w.y / w.w, w.z / w.w])
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector4;

    #[test]
    fn a_box_past_f32_leaves_the_view_and_its_projection_finite() {
        for (lo, hi) in [
            ([-1e308, 0.0, 0.0], [1e308, 1.0, 1.0]),
            ([0.0, 0.0, 0.0], [1e39, 0.0, 0.0]),
            ([1e300, 1e300, 1e300], [1e300, 1e300, 1e300]),
        ] {
            let cam = OrbitCamera::framing(lo, hi);
            assert!(cam.distance.is_finite() && cam.distance <= MAX_DISTANCE);
            assert!(
                cam.view_proj(1.5).iter().all(|v| v.is_finite()),
                "{lo:?} {hi:?}"
            );
        }
        let far = OrbitCamera {
            distance: f32::INFINITY,
            ..OrbitCamera::default()
        };
        assert!(far.view_proj(1.0).iter().all(|v| v.is_finite()));
    }

    #[test]
    fn unproject_inverts_project() {
        let cam = OrbitCamera::framing([-0.5, -0.5, 0.0], [0.5, 0.5, 1.0]);
        let vp = cam.view_proj(1.3);
        for p in [[0.1, -0.2, 0.4], [0.4, 0.3, 0.9], [-0.3, 0.0, 0.1]] {
            let ndc = project(&vp, p).unwrap();
            let back = unproject(&vp, ndc).unwrap();
            for k in 0..3 {
                assert!((back[k] - p[k]).abs() < 1e-9, "{back:?} vs {p:?}");
            }
        }
        // behind the eye: nothing on screen
        let eye = cam.eye();
        let behind = [
            2.0 * eye[0] as f64 - cam.target[0] as f64,
            2.0 * eye[1] as f64 - cam.target[1] as f64,
            2.0 * eye[2] as f64 - cam.target[2] as f64,
        ];
        assert!(project(&vp, behind).is_none());
    }

    #[test]
    fn target_projects_to_the_centre_inside_depth_range() {
        let cam = OrbitCamera::framing([-0.5, -0.5, 0.0], [0.5, 0.5, 1.0]);
        let clip = cam.view_proj(1.5) * Vector4::new(0.0, 0.0, 0.5, 1.0);
        let ndc = clip / clip.w;
        assert!(ndc.x.abs() < 1e-5 && ndc.y.abs() < 1e-5);
        assert!(ndc.z > 0.0 && ndc.z < 1.0);
        // every corner of the framed box is on screen
        for i in 0..8 {
            let p = Vector4::new(
                if i & 1 == 0 { -0.5 } else { 0.5 },
                if i & 2 == 0 { -0.5 } else { 0.5 },
                if i & 4 == 0 { 0.0 } else { 1.0 },
                1.0,
            );
            let c = cam.view_proj(1.0) * p;
            assert!(
                (c.x / c.w).abs() <= 1.0 && (c.y / c.w).abs() <= 1.0,
                "corner {i}"
            );
        }
    }

    #[test]
    fn orbit_clamps_pitch_and_zoom() {
        let mut cam = OrbitCamera::default();
        cam.orbit(0.0, 10.0);
        assert_eq!(cam.pitch, 1.5);
        cam.zoom(1e9);
        assert_eq!(cam.distance, 1000.0);
    }
}
