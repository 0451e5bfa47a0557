//! Orbit camera: a target point, yaw and pitch around it, a distance. World z is up.
//! Left drag orbits, right or middle drag (or shift + left drag) pans, the wheel zooms.

use nalgebra::{Matrix4, Point3, Vector3, Vector4};

#[derive(Clone, Debug, PartialEq)]
pub struct OrbitCamera {
    pub target: Vector3<f32>,
    /// Angle of the eye around world z, measured from +x (rad).
    pub yaw: f32,
    /// Elevation of the eye above the target's horizontal plane (rad).
    pub pitch: f32,
    pub distance: f32,
    /// Vertical field of view (rad).
    pub fov_y: f32,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        // Looks at the arm from its side, slightly from above: the wall stands at the right
        // of the arm, its face towards the hand, so the approach and the contact show; the
        // pedestal stands clear of the hint lines at the bottom of the view.
        Self {
            target: Vector3::new(0.42, 0.05, -0.08),
            yaw: -1.75,
            pitch: 0.22,
            distance: 2.75,
            fov_y: 40f32.to_radians(),
        }
    }
}

/// Standard views: the eye on the world's -y axis (front: the robot's x to the right),
/// on its +x axis (side), straight above (top), or at 45 degrees between +x and -y, 35
/// degrees up (iso). A preset keeps the target and the distance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Preset {
    Front,
    Side,
    Top,
    Iso,
}

impl Preset {
    pub const ALL: [Preset; 4] = [Preset::Front, Preset::Side, Preset::Top, Preset::Iso];

    pub fn label(self) -> &'static str {
        match self {
            Preset::Front => "front",
            Preset::Side => "side",
            Preset::Top => "top",
            Preset::Iso => "iso",
        }
    }

    /// (yaw, pitch) of the eye (rad), as [`OrbitCamera`] measures them.
    pub fn angles(self) -> (f32, f32) {
        use std::f32::consts::FRAC_PI_2;
        match self {
            Preset::Front => (-FRAC_PI_2, 0.0),
            Preset::Side => (0.0, 0.0),
            // Not quite 90 degrees: the view's up vector is world z, undefined straight down.
            Preset::Top => (-FRAC_PI_2, 1.55),
            Preset::Iso => (-std::f32::consts::FRAC_PI_4, 35f32.to_radians()),
        }
    }
}

impl OrbitCamera {
    /// Turns the eye to a standard view around the current target.
    pub fn apply(&mut self, preset: Preset) {
        (self.yaw, self.pitch) = preset.angles();
    }

    pub fn eye(&self) -> Vector3<f32> {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + self.distance * Vector3::new(cp * cy, cp * sy, sp)
    }

    pub fn view(&self) -> Matrix4<f32> {
        let eye = self.eye();
        Matrix4::look_at_rh(
            &Point3::from(eye),
            &Point3::from(self.target),
            &Vector3::z(),
        )
    }

    /// OpenGL-style projection (clip z in [-1, 1]) for the given width / height.
    pub fn projection(&self, aspect: f32) -> Matrix4<f32> {
        // far / near about 200 (was 2000): a 24-bit depth buffer then resolves 0.03 mm at
        // the target, ten times finer than before, so close surfaces sort steadily. The
        // near plane at 1/40 of the distance still lets the eye come within 2.5 cm of
        // the target at the closest zoom.
        let near = (self.distance * 0.025).max(0.0025);
        let far = self.distance * 5.0 + 4.0;
        Matrix4::new_perspective(aspect.max(1e-3), self.fov_y, near, far)
    }

    pub fn view_projection(&self, aspect: f32) -> Matrix4<f32> {
        self.projection(aspect) * self.view()
    }

    /// Rotates the eye around the target by a pointer drag of (dx, dy) points.
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.yaw -= dx * 0.008;
        self.pitch = (self.pitch + dy * 0.008).clamp(-1.55, 1.55);
    }

    /// Moves the target in the view plane so the scene follows a drag of (dx, dy) points
    /// in a view `view_height` points tall.
    pub fn pan(&mut self, dx: f32, dy: f32, view_height: f32) {
        let eye = self.eye();
        let forward = (self.target - eye).normalize();
        let right = forward.cross(&Vector3::z());
        let right = if right.norm() < 1e-6 {
            Vector3::x()
        } else {
            right.normalize()
        };
        let up = right.cross(&forward);
        let metres_per_point =
            2.0 * self.distance * (self.fov_y / 2.0).tan() / view_height.max(1.0);
        self.target += (-dx * right + dy * up) * metres_per_point;
    }

    /// Zooms by a wheel delta (positive: closer).
    pub fn zoom(&mut self, scroll: f32) {
        self.distance = (self.distance * (-scroll * 0.0015).exp()).clamp(0.1, 50.0);
    }

    /// Projects a world point into a view rectangle of `size` (x right, y down, in the
    /// rectangle's own coordinates). `None` behind the eye.
    pub fn project(&self, world: Vector3<f32>, size: [f32; 2]) -> Option<[f32; 2]> {
        let clip = self.view_projection(size[0] / size[1].max(1.0))
            * Vector4::new(world.x, world.y, world.z, 1.0);
        if clip.w <= 1e-6 {
            return None;
        }
        let ndc_x = clip.x / clip.w;
        let ndc_y = clip.y / clip.w;
        Some([(ndc_x + 1.0) / 2.0 * size[0], (1.0 - ndc_y) / 2.0 * size[1]])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn target_projects_to_centre() {
        let cam = OrbitCamera::default();
        let p = cam.project(cam.target, [800.0, 600.0]).unwrap();
        assert!((p[0] - 400.0).abs() < 1e-2 && (p[1] - 300.0).abs() < 1e-2);
        // A point above the target is drawn above the centre (smaller y).
        let above = cam
            .project(cam.target + Vector3::new(0.0, 0.0, 0.2), [800.0, 600.0])
            .unwrap();
        assert!(above[1] < 300.0);
    }

    #[test]
    fn presets_look_along_the_axes() {
        let mut cam = OrbitCamera::default();
        let target = cam.target;
        cam.apply(Preset::Front);
        let d = (cam.eye() - target) / cam.distance;
        assert!((d - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-5, "{d:?}");
        cam.apply(Preset::Side);
        let d = (cam.eye() - target) / cam.distance;
        assert!((d - Vector3::x()).norm() < 1e-5, "{d:?}");
        cam.apply(Preset::Top);
        assert!((cam.eye() - target).z / cam.distance > 0.999);
        // Top view: world +x is drawn to the right of the centre.
        let right = cam
            .project(target + Vector3::new(0.1, 0.0, 0.0), [800.0, 600.0])
            .unwrap();
        assert!(right[0] > 400.0 + 10.0, "{right:?}");
        assert_eq!(cam.target, target);
    }

    #[test]
    fn pan_moves_scene_with_pointer() {
        let mut cam = OrbitCamera::default();
        let probe = cam.target;
        let before = cam.project(probe, [800.0, 600.0]).unwrap();
        cam.pan(50.0, 0.0, 600.0);
        let after = cam.project(probe, [800.0, 600.0]).unwrap();
        assert!(
            (after[0] - before[0] - 50.0).abs() < 1.0,
            "{before:?} -> {after:?}"
        );
        cam.zoom(100.0);
        assert!(cam.distance < OrbitCamera::default().distance);
        cam.orbit(0.0, 10_000.0);
        assert!(cam.pitch <= 1.55);
    }
}
