//! Triangle meshes of the humanoid's shapes, in each body's own frame, built once per humanoid.
//!
//! Capsules and spheres get smooth (radial) normals, boxes flat face normals. Every normal points
//! outwards, which is what the renderer's back-face test relies on.

use nalgebra::{Point3, Vector3};

use crate::humanoid::{Humanoid, Shape, NUM_BODIES};

/// Segments around a capsule's axis and latitude rings per hemisphere: enough that silhouettes look
/// round at 640 px, few enough that 300 frames render faster than real time.
const SEGMENTS: usize = 12;
const HEMI_RINGS: usize = 4;

#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub positions: Vec<Point3<f32>>,
    pub normals: Vec<Vector3<f32>>,
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// The meshes of all shapes of every body, one mesh per body.
    pub fn for_humanoid(h: &Humanoid) -> Vec<Mesh> {
        (0..NUM_BODIES)
            .map(|b| {
                let mut m = Mesh::default();
                for s in &h.bodies[b].shapes {
                    m.add_shape(s);
                }
                m
            })
            .collect()
    }

    pub fn add_shape(&mut self, shape: &Shape) {
        match *shape {
            Shape::Capsule { from, to, radius } => self.add_capsule(v(from), v(to), radius as f32),
            Shape::Sphere { center, radius } => {
                self.add_capsule(v(center), v(center), radius as f32)
            }
            Shape::Box {
                center,
                half_extents,
            } => self.add_box(v(center), v(half_extents)),
        }
    }

    /// A capsule from `p0` to `p1` (a sphere when they coincide): rings from the pole beyond `p0` to the
    /// pole beyond `p1`; the band between the two equators is the cylinder.
    fn add_capsule(&mut self, p0: Vector3<f32>, p1: Vector3<f32>, r: f32) {
        let axis = p1 - p0;
        let d = if axis.norm() > 1e-9 {
            axis.normalize()
        } else {
            Vector3::z()
        };
        let helper = if d.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let u = d.cross(&helper).normalize();
        let w = d.cross(&u);
        let base = self.positions.len() as u32;
        let rings = 2 * (HEMI_RINGS + 1);
        for ring in 0..rings {
            // Latitude from -90 deg (pole at p0) through the equators to +90 deg (pole at p1).
            let (centre, lat) = if ring <= HEMI_RINGS {
                (
                    p0,
                    -std::f32::consts::FRAC_PI_2 * (1.0 - ring as f32 / HEMI_RINGS as f32),
                )
            } else {
                (
                    p1,
                    std::f32::consts::FRAC_PI_2
                        * ((ring - HEMI_RINGS - 1) as f32 / HEMI_RINGS as f32),
                )
            };
            for s in 0..SEGMENTS {
                let lon = std::f32::consts::TAU * s as f32 / SEGMENTS as f32;
                let n = d * lat.sin() + (u * lon.cos() + w * lon.sin()) * lat.cos();
                self.positions.push(Point3::from(centre + n * r));
                self.normals.push(n);
            }
        }
        for ring in 0..rings - 1 {
            for s in 0..SEGMENTS {
                let a = base + (ring * SEGMENTS + s) as u32;
                let b = base + (ring * SEGMENTS + (s + 1) % SEGMENTS) as u32;
                let c = a + SEGMENTS as u32;
                let e = b + SEGMENTS as u32;
                self.triangles.push([a, b, e]);
                self.triangles.push([a, e, c]);
            }
        }
    }

    fn add_box(&mut self, c: Vector3<f32>, h: Vector3<f32>) {
        for axis in 0..3 {
            for sign in [-1.0f32, 1.0] {
                let mut n = Vector3::zeros();
                n[axis] = sign;
                let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
                let base = self.positions.len() as u32;
                for (si, sj) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                    let mut p = c;
                    p[axis] += sign * h[axis];
                    p[i] += si * h[i];
                    p[j] += sj * h[j];
                    self.positions.push(Point3::from(p));
                    self.normals.push(n);
                }
                self.triangles.push([base, base + 1, base + 2]);
                self.triangles.push([base, base + 2, base + 3]);
            }
        }
    }
}

fn v(a: [f64; 3]) -> Vector3<f32> {
    Vector3::new(a[0] as f32, a[1] as f32, a[2] as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn capsule_vertices_lie_on_its_surface_with_outward_normals() {
        let mut m = Mesh::default();
        m.add_shape(&Shape::Capsule {
            from: [0.0, 0.0, -0.2],
            to: [0.0, 0.0, 0.3],
            radius: 0.1,
        });
        for (p, n) in m.positions.iter().zip(&m.normals) {
            // Distance to the segment equals the radius.
            let z = p.z.clamp(-0.2, 0.3);
            let d = (p.coords - Vector3::new(0.0, 0.0, z)).norm();
            assert!((d - 0.1).abs() < 1e-5, "{p:?}");
            assert!((n.norm() - 1.0).abs() < 1e-5);
            assert!(n.dot(&(p.coords - Vector3::new(0.0, 0.0, z))) >= -1e-6);
        }
        assert_eq!(m.triangles.len(), 2 * SEGMENTS * (2 * (HEMI_RINGS + 1) - 1));
    }

    #[test]
    fn every_body_of_the_shipped_humanoid_has_a_mesh() {
        let meshes = Mesh::for_humanoid(&Humanoid::default_description());
        assert_eq!(meshes.len(), NUM_BODIES);
        assert!(meshes.iter().all(|m| !m.triangles.is_empty()));
    }
}
