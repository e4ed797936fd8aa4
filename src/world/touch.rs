//! Touch detection with rapier3d: a kinematic hand collider against fixed
//! sensor spheres.
//!
//! Each control step the hand is placed at the pose forward kinematics gives
//! and rapier's collision pipeline runs (no dynamics to integrate: nothing
//! here moves by force). A sphere is touched when rapier reports the hand's
//! collider intersecting it. rapier works in f32 glam types; the rest of the
//! world is f64 nalgebra, converted here at the boundary.

use nalgebra::Vector3;
use rapier3d::prelude::*;

pub struct TouchSensor {
    physics: PhysicsWorld,
    hand_body: RigidBodyHandle,
    hand: ColliderHandle,
    spheres: Vec<ColliderHandle>,
}

fn to_glam(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x as f32, v.y as f32, v.z as f32)
}

impl TouchSensor {
    /// A world with the hand at `hand_at` and one fixed ball per sphere.
    pub fn new(hand_radius: f64, hand_at: &Vector3<f64>, spheres: &[([f64; 3], f64)]) -> Self {
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::ZERO;
        let types = ActiveCollisionTypes::default() | ActiveCollisionTypes::KINEMATIC_FIXED;
        let (hand_body, hand) = physics.insert(
            RigidBodyBuilder::kinematic_position_based().translation(to_glam(hand_at)),
            ColliderBuilder::ball(hand_radius as f32)
                .sensor(true)
                .active_collision_types(types),
        );
        let spheres = spheres
            .iter()
            .map(|(p, r)| {
                let (_, c) = physics.insert(
                    RigidBodyBuilder::fixed().translation(to_glam(&Vector3::from(*p))),
                    ColliderBuilder::ball(*r as f32)
                        .sensor(true)
                        .active_collision_types(types),
                );
                c
            })
            .collect();
        let mut sensor = TouchSensor {
            physics,
            hand_body,
            hand,
            spheres,
        };
        sensor.physics.detect_collisions(&(), &());
        sensor
    }

    /// Move the hand to `at` and report, per sphere, whether the hand touches it.
    pub fn sense(&mut self, at: &Vector3<f64>, touched: &mut [bool]) {
        let body = &mut self.physics.bodies[self.hand_body];
        body.set_position(Pose::from_translation(to_glam(at)), true);
        self.physics.detect_collisions(&(), &());
        for (t, &s) in touched.iter_mut().zip(&self.spheres) {
            *t = self
                .physics
                .intersection_pair(self.hand, s)
                .unwrap_or(false);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reports_intersection_only_within_touch_distance() {
        let spheres = [([0.0, 0.0, 0.0], 0.03), ([0.2, 0.0, 0.0], 0.03)];
        let mut s = TouchSensor::new(0.02, &Vector3::new(1.0, 1.0, 1.0), &spheres);
        let mut t = [false; 2];
        s.sense(&Vector3::new(0.049, 0.0, 0.0), &mut t);
        assert_eq!(t, [true, false]);
        s.sense(&Vector3::new(0.1, 0.0, 0.0), &mut t);
        assert_eq!(t, [false, false]);
        s.sense(&Vector3::new(0.16, 0.0, 0.0), &mut t);
        assert_eq!(t, [false, true]);
        s.sense(&Vector3::new(0.0, 0.051, 0.0), &mut t);
        assert_eq!(t, [false, false]);
    }
}
