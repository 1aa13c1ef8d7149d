//! A small ray-casting renderer: one ray per pixel from a fixed corner camera against every collider
//! of the scene (parry's ray casts, with an AABB pre-test), Lambert shading with one directional
//! light, plus the goal as a red sphere. The view is like Meta-World's corner camera: from the
//! front-right of the table, looking at the object.

use rapier3d::parry::query::{Ray, RayCast};
use rapier3d::prelude::*;
use rayon::prelude::*;

use crate::api::Image;
use crate::config::Task;
use crate::error::EnvError;
use crate::scene::{ColliderKind, Scene};

/// Camera eye, look-at point and vertical field of view (degrees).
pub const CAMERA_EYE: [f32; 3] = [0.75, 0.3, 0.6];
pub const CAMERA_TARGET: [f32; 3] = [0.0, 0.75, 0.1];
pub const CAMERA_FOVY_DEG: f32 = 45.0;
/// Largest image side accepted.
pub const MAX_SIDE: usize = 2048;

fn base_color(kind: ColliderKind, z_top: f32, task: Task) -> [f32; 3] {
    match kind {
        ColliderKind::Gripper => [0.25, 0.25, 0.3],
        ColliderKind::Object if task.is_drawer() => [0.2, 0.55, 0.25],
        ColliderKind::Object => [0.3, 0.5, 0.8],
        // table top (below z = 0) brown, walls and frames lighter
        ColliderKind::Static if z_top <= 0.001 => [0.55, 0.4, 0.28],
        ColliderKind::Static => [0.75, 0.75, 0.7],
    }
}

/// Renders `scene` at `width` × `height` pixels.
pub fn render(scene: &Scene, task: Task, goal: [f64; 3], width: usize, height: usize) -> Result<Image, EnvError> {
    if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
        return Err(EnvError::InvalidConfig(format!(
            "image size {width}x{height} must be between 1x1 and {MAX_SIDE}x{MAX_SIDE}"
        )));
    }
    let items: Vec<(&Collider, [f32; 3], rapier3d::parry::bounding_volume::Aabb)> = scene
        .colliders()
        .map(|(c, kind)| {
            let aabb = c.compute_aabb();
            (c, base_color(kind, aabb.maxs.z, task), aabb)
        })
        .collect();
    let eye = Vector::from(CAMERA_EYE);
    let forward = (Vector::from(CAMERA_TARGET) - eye).normalize();
    let right = forward.cross(Vector::Z).normalize();
    let up = right.cross(forward);
    let half_h = (CAMERA_FOVY_DEG.to_radians() * 0.5).tan();
    let half_w = half_h * width as f32 / height as f32;
    let light = Vector::new(-0.3, -0.5, 1.0).normalize();
    let goal = Vector::new(goal[0] as f32, goal[1] as f32, goal[2] as f32);
    let goal_radius = 0.012f32;

    let mut rgb = vec![0u8; width * height * 3];
    rgb.par_chunks_mut(width * 3).enumerate().for_each(|(row, line)| {
        for col in 0..width {
            let u = ((col as f32 + 0.5) / width as f32 * 2.0 - 1.0) * half_w;
            let v = (1.0 - (row as f32 + 0.5) / height as f32 * 2.0) * half_h;
            let dir = (forward + right * u + up * v).normalize();
            let ray = Ray::new(eye, dir);
            let mut best = f32::MAX;
            let mut hit: Option<([f32; 3], Vector)> = None;
            for (c, color, aabb) in &items {
                if aabb.cast_local_ray(&ray, best, true).is_none() {
                    continue;
                }
                if let Some(x) = c.shape().cast_ray_and_get_normal(c.position(), &ray, best, true) {
                    if x.time_of_impact < best {
                        best = x.time_of_impact;
                        hit = Some((*color, x.normal));
                    }
                }
            }
            // Goal marker: analytic ray-sphere intersection.
            let oc = eye - goal;
            let b = oc.dot(dir);
            let disc = b * b - (oc.length_squared() - goal_radius * goal_radius);
            if disc >= 0.0 {
                let t = -b - disc.sqrt();
                if t > 0.0 && t < best {
                    let n = (eye + dir * t - goal).normalize();
                    hit = Some(([0.85, 0.1, 0.1], n));
                }
            }
            let px = match hit {
                Some((color, n)) => {
                    let shade = 0.35 + 0.65 * n.dot(light).max(0.0);
                    color.map(|c| (c * shade).clamp(0.0, 1.0))
                }
                None => {
                    let t = 0.5 * (dir.z + 1.0);
                    [0.55 + 0.25 * t, 0.65 + 0.2 * t, 0.8 + 0.15 * t]
                }
            };
            for k in 0..3 {
                line[col * 3 + k] = (px[k] * 255.0).round() as u8;
            }
        }
    });
    Ok(Image { width, height, rgb })
}
