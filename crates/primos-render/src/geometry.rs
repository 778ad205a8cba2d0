//! Triangle meshes for URDF primitives (box, cylinder, sphere) and the bounds of a posed robot.

use nalgebra::{Isometry3, Point3};

use primos_robot::{Robot, Shape, TriMesh};

const SEGMENTS: usize = 32;
const RINGS: usize = 16;

/// A box of the given full size, centred at the origin (flat normals per face).
pub fn box_mesh(size: [f64; 3]) -> TriMesh {
    let h = [
        size[0] as f32 / 2.0,
        size[1] as f32 / 2.0,
        size[2] as f32 / 2.0,
    ];
    let mut m = TriMesh {
        positions: Vec::new(),
        normals: Vec::new(),
        colors: None,
        indices: Vec::new(),
    };
    // each face: normal axis, sign
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let base = m.positions.len() as u32;
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                let mut p = [0.0f32; 3];
                p[axis] = sign * h[axis];
                p[u] = a * h[u];
                p[v] = b * h[v];
                m.positions.push(p);
                let mut n = [0.0f32; 3];
                n[axis] = sign;
                m.normals.push(n);
            }
            if sign > 0.0 {
                m.indices
                    .extend([base, base + 1, base + 2, base, base + 2, base + 3]);
            } else {
                m.indices
                    .extend([base, base + 2, base + 1, base, base + 3, base + 2]);
            }
        }
    }
    m
}

/// A closed cylinder along z, centred at the origin.
pub fn cylinder_mesh(radius: f64, length: f64) -> TriMesh {
    let (r, h) = (radius as f32, length as f32 / 2.0);
    let mut m = TriMesh {
        positions: Vec::new(),
        normals: Vec::new(),
        colors: None,
        indices: Vec::new(),
    };
    for i in 0..=SEGMENTS {
        let a = i as f32 / SEGMENTS as f32 * std::f32::consts::TAU;
        let (c, s) = (a.cos(), a.sin());
        m.positions.push([r * c, r * s, -h]);
        m.positions.push([r * c, r * s, h]);
        m.normals.push([c, s, 0.0]);
        m.normals.push([c, s, 0.0]);
    }
    for i in 0..SEGMENTS as u32 {
        let k = 2 * i;
        m.indices.extend([k, k + 2, k + 1, k + 1, k + 2, k + 3]);
    }
    for (z, nz) in [(-h, -1.0f32), (h, 1.0)] {
        let center = m.positions.len() as u32;
        m.positions.push([0.0, 0.0, z]);
        m.normals.push([0.0, 0.0, nz]);
        for i in 0..=SEGMENTS {
            let a = i as f32 / SEGMENTS as f32 * std::f32::consts::TAU;
            m.positions.push([r * a.cos(), r * a.sin(), z]);
            m.normals.push([0.0, 0.0, nz]);
        }
        for i in 0..SEGMENTS as u32 {
            if nz > 0.0 {
                m.indices.extend([center, center + 1 + i, center + 2 + i]);
            } else {
                m.indices.extend([center, center + 2 + i, center + 1 + i]);
            }
        }
    }
    m
}

/// A UV sphere centred at the origin.
pub fn sphere_mesh(radius: f64) -> TriMesh {
    let r = radius as f32;
    let mut m = TriMesh {
        positions: Vec::new(),
        normals: Vec::new(),
        colors: None,
        indices: Vec::new(),
    };
    for ring in 0..=RINGS {
        let theta = ring as f32 / RINGS as f32 * std::f32::consts::PI;
        for seg in 0..=SEGMENTS {
            let phi = seg as f32 / SEGMENTS as f32 * std::f32::consts::TAU;
            let n = [
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            ];
            m.positions.push([r * n[0], r * n[1], r * n[2]]);
            m.normals.push(n);
        }
    }
    let row = SEGMENTS as u32 + 1;
    for ring in 0..RINGS as u32 {
        for seg in 0..SEGMENTS as u32 {
            let a = ring * row + seg;
            let b = a + row;
            m.indices.extend([a, b, a + 1, a + 1, b, b + 1]);
        }
    }
    m
}

/// The drawable mesh of a shape; `None` for a mesh that failed to load.
pub fn shape_mesh(shape: &Shape) -> Option<std::sync::Arc<TriMesh>> {
    match shape {
        Shape::Box { size } => Some(std::sync::Arc::new(box_mesh(*size))),
        Shape::Cylinder { radius, length } => {
            Some(std::sync::Arc::new(cylinder_mesh(*radius, *length)))
        }
        Shape::Sphere { radius } => Some(std::sync::Arc::new(sphere_mesh(*radius))),
        Shape::Mesh { mesh, .. } => mesh.clone(),
    }
}

/// Axis-aligned world bounds of the robot's visuals at the given link poses (link origins
/// alone when nothing is drawable).
pub fn robot_bounds(robot: &Robot, world_from_link: &[Isometry3<f64>]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut add = |p: Point3<f64>| {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    };
    for (link, pose) in robot.links.iter().zip(world_from_link) {
        add(Point3::from(pose.translation.vector));
        for v in &link.visuals {
            let Some(mesh) = shape_mesh(&v.shape) else {
                continue;
            };
            let Some((a, b)) = mesh.bounds() else {
                continue;
            };
            let world_from_visual = pose * v.link_from_visual;
            for i in 0..8 {
                let c = Point3::new(
                    if i & 1 == 0 { a[0] } else { b[0] } as f64,
                    if i & 2 == 0 { a[1] } else { b[1] } as f64,
                    if i & 4 == 0 { a[2] } else { b[2] } as f64,
                );
                add(world_from_visual * c);
            }
        }
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primitives_have_the_right_extent() {
        assert_eq!(
            box_mesh([1.0, 2.0, 3.0]).bounds().unwrap(),
            ([-0.5, -1.0, -1.5], [0.5, 1.0, 1.5])
        );
        let (lo, hi) = cylinder_mesh(0.5, 2.0).bounds().unwrap();
        assert!((lo[2] + 1.0).abs() < 1e-6 && (hi[0] - 0.5).abs() < 1e-6);
        let s = sphere_mesh(2.0);
        assert!(
            s.positions
                .iter()
                .all(|p| ((p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() - 2.0).abs() < 1e-5)
        );
        for m in [
            box_mesh([1.0; 3]),
            cylinder_mesh(1.0, 1.0),
            sphere_mesh(1.0),
        ] {
            assert_eq!(m.indices.len() % 3, 0);
            assert!(m.indices.iter().all(|&i| (i as usize) < m.positions.len()));
        }
    }
}
