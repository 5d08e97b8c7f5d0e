//! Where two posed characters touch, found from their shapes (so any producer's poses get contact marks,
//! with or without a simulation). Each shape is taken as a capsule (a sphere is a capsule of zero length;
//! a box the capsule along its longest side with the smaller of its other half-extents as radius), and a
//! contact is a pair of shapes whose surfaces are within [`TOUCH_TOLERANCE`].

use nalgebra::{Point3, Vector3};

use super::scene::{BodyPoses, Contact};
use crate::humanoid::{Humanoid, Shape, NUM_BODIES};

/// Surfaces this close (m) count as touching: the simulation's contact margin plus the capsule
/// approximation of boxes.
pub const TOUCH_TOLERANCE: f64 = 0.01;

/// A shape as a capsule in its body's frame.
#[derive(Clone, Copy, Debug)]
struct Segment {
    p0: Vector3<f64>,
    p1: Vector3<f64>,
    radius: f64,
}

/// The humanoid's shapes as capsules, once, for [`ContactFinder::find`].
#[derive(Clone, Debug)]
pub struct ContactFinder {
    segments: Vec<(usize, Segment)>,
}

impl ContactFinder {
    pub fn new(h: &Humanoid) -> ContactFinder {
        let mut segments = Vec::new();
        for b in 0..NUM_BODIES {
            for s in &h.bodies[b].shapes {
                let seg = match *s {
                    Shape::Capsule { from, to, radius } => Segment {
                        p0: from.into(),
                        p1: to.into(),
                        radius,
                    },
                    Shape::Sphere { center, radius } => Segment {
                        p0: center.into(),
                        p1: center.into(),
                        radius,
                    },
                    Shape::Box {
                        center,
                        half_extents,
                    } => {
                        let c = Vector3::from(center);
                        let long = (0..3)
                            .max_by(|&i, &j| half_extents[i].total_cmp(&half_extents[j]))
                            .expect("3 axes");
                        let radius = (0..3)
                            .filter(|&k| k != long)
                            .map(|k| half_extents[k])
                            .fold(f64::INFINITY, f64::min);
                        let mut d = Vector3::zeros();
                        d[long] = (half_extents[long] - radius).max(0.0);
                        Segment {
                            p0: c - d,
                            p1: c + d,
                            radius,
                        }
                    }
                };
                segments.push((b, seg));
            }
        }
        ContactFinder { segments }
    }

    /// Contacts between `a` and `b`: the midpoint between the two surfaces of each touching shape pair.
    /// `force` (N, on `b`) is shared equally among them along each contact's normal from `a` to `b`;
    /// zero gives points only.
    pub fn find(&self, a: &BodyPoses, b: &BodyPoses, force: f64) -> Vec<Contact> {
        let world = |c: &BodyPoses, body: usize, s: &Segment| {
            let (p, q) = (c.pos[body], c.rot[body]);
            (p + q * s.p0, p + q * s.p1, s.radius)
        };
        let bs: Vec<_> = self
            .segments
            .iter()
            .map(|(body, s)| world(b, *body, s))
            .collect();
        let mut found: Vec<(Point3<f64>, Vector3<f64>)> = Vec::new();
        for (body, s) in &self.segments {
            let (a0, a1, ra) = world(a, *body, s);
            for &(b0, b1, rb) in &bs {
                let (pa, pb) = closest_points(&a0, &a1, &b0, &b1);
                let gap = pb - pa;
                let dist = gap.norm();
                if dist - ra - rb <= TOUCH_TOLERANCE {
                    let normal = if dist > 1e-9 {
                        gap / dist
                    } else {
                        Vector3::z()
                    };
                    let sa = pa + normal * ra;
                    let sb = pb - normal * rb;
                    found.push((Point3::from((sa.coords + sb.coords) / 2.0), normal));
                }
            }
        }
        let share = if found.is_empty() {
            0.0
        } else {
            force / found.len() as f64
        };
        found
            .into_iter()
            .map(|(point, n)| Contact {
                point,
                force: n * share,
            })
            .collect()
    }
}

/// Closest points between segments p0-p1 and q0-q1 (Ericson, Real-Time Collision Detection, 5.1.9).
fn closest_points(
    p0: &Point3<f64>,
    p1: &Point3<f64>,
    q0: &Point3<f64>,
    q1: &Point3<f64>,
) -> (Point3<f64>, Point3<f64>) {
    let (d1, d2, r) = (p1 - p0, q1 - q0, p0 - q0);
    let (a, e, f) = (d1.dot(&d1), d2.dot(&d2), d2.dot(&r));
    let eps = 1e-12;
    let (s, t) = if a <= eps && e <= eps {
        (0.0, 0.0)
    } else if a <= eps {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(&r);
        if e <= eps {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s = if denom > eps {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    (p0 + d1 * s, q0 + d2 * t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_points_of_crossing_and_parallel_segments() {
        let o = Point3::origin;
        let (p, q) = closest_points(
            &Point3::new(-1.0, 0.0, 0.0),
            &Point3::new(1.0, 0.0, 0.0),
            &Point3::new(0.3, -1.0, 0.5),
            &Point3::new(0.3, 1.0, 0.5),
        );
        assert!(
            (p - Point3::new(0.3, 0.0, 0.0)).norm() < 1e-12
                && (q - Point3::new(0.3, 0.0, 0.5)).norm() < 1e-12
        );
        let (p, q) = closest_points(
            &o(),
            &Point3::new(1.0, 0.0, 0.0),
            &Point3::new(2.0, 1.0, 0.0),
            &Point3::new(3.0, 1.0, 0.0),
        );
        assert!(
            (p - Point3::new(1.0, 0.0, 0.0)).norm() < 1e-12
                && (q - Point3::new(2.0, 1.0, 0.0)).norm() < 1e-12
        );
    }
}
