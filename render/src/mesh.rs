//! The two low-poly meshes everything is drawn with: a cube (walls, pegs, boxes, and flattened
//! to zero height, the floor and the pads) and an 80-triangle sphere (the walker).
//!
//! Software rasterisers pay per vertex, so the meshes are as small as their looks allow.

use std::collections::HashMap;

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

/// One mesh vertex: position and outward normal in the mesh's local frame.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    /// Local position.
    pub position: [f32; 3],
    /// Outward unit normal.
    pub normal: [f32; 3],
}

/// Vertices and triangle indices (counter-clockwise seen from outside) of one mesh.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Vertices.
    pub vertices: Vec<Vertex>,
    /// Three indices per triangle.
    pub indices: Vec<u16>,
}

/// The cube `[-1, 1]^3` with one flat-shaded quad per face: 24 vertices, 12 triangles; a
/// shape scales it by its half-extents. Faces come in the order +x, -x, +y, -y, +z, -z, four
/// vertices each, which is what [`FACE_BITS`] refers to.
pub fn cube() -> Mesh {
    // (normal, u, v) with u x v = normal, so (-u-v, u-v, u+v, -u+v) winds counter-clockwise.
    let faces = [
        (Vec3::X, Vec3::Y, Vec3::Z),
        (-Vec3::X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::Z, Vec3::X),
        (-Vec3::Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (-Vec3::Z, Vec3::Y, Vec3::X),
    ];
    let mut mesh = Mesh::default();
    for (n, u, v) in faces {
        let base = mesh.vertices.len() as u16;
        for corner in [-u - v, u - v, u + v, -u + v] {
            mesh.vertices.push(Vertex {
                position: (n + corner).to_array(),
                normal: n.to_array(),
            });
        }
        mesh.indices
            .extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    mesh
}

/// Bit of a cube face in an instance's face mask: bit `i` hides face `i` of [`cube`] (order
/// +x, -x, +y, -y, +z, -z).
pub const FACE_BITS: [u32; 6] = [1, 2, 4, 8, 16, 32];

/// The unit sphere as an icosahedron subdivided once: 42 vertices, 80 triangles, smooth
/// normals. At 64x64 pixels a walker sphere covers a few dozen pixels, where more triangles
/// would not show.
pub fn sphere() -> Mesh {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut points: Vec<Vec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| Vec3::new(x, y, z).normalize())
    .collect();
    let faces: [[u16; 3]; 20] = [
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    let mut midpoints: HashMap<(u16, u16), u16> = HashMap::new();
    let mut midpoint = |a: u16, b: u16, points: &mut Vec<Vec3>| -> u16 {
        *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
            points.push(((points[a as usize] + points[b as usize]) * 0.5).normalize());
            (points.len() - 1) as u16
        })
    };
    let mut indices = Vec::with_capacity(80 * 3);
    for [a, b, c] in faces {
        let ab = midpoint(a, b, &mut points);
        let bc = midpoint(b, c, &mut points);
        let ca = midpoint(c, a, &mut points);
        for tri in [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]] {
            let [p, q, r] = tri.map(|i| points[i as usize]);
            // Wind every triangle counter-clockwise seen from outside.
            if (q - p).cross(r - p).dot(p + q + r) >= 0.0 {
                indices.extend_from_slice(&tri);
            } else {
                indices.extend_from_slice(&[tri[0], tri[2], tri[1]]);
            }
        }
    }
    Mesh {
        vertices: points
            .iter()
            .map(|p| Vertex {
                position: p.to_array(),
                normal: p.to_array(),
            })
            .collect(),
        indices,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_outward(mesh: &Mesh) {
        for tri in mesh.indices.chunks(3) {
            let [a, b, c] = [0, 1, 2].map(|k| Vec3::from(mesh.vertices[tri[k] as usize].position));
            let n = Vec3::from(mesh.vertices[tri[0] as usize].normal);
            let area = (b - a).cross(c - a);
            assert!(area.length() > 1e-6, "degenerate triangle {tri:?}");
            assert!(area.dot(n) > 0.0, "triangle {tri:?} winds inward");
        }
    }

    #[test]
    fn cube_has_24_vertices_and_12_outward_triangles() {
        let cube = cube();
        assert_eq!((cube.vertices.len(), cube.indices.len()), (24, 36));
        assert_outward(&cube);
        for v in &cube.vertices {
            assert!(v.position.iter().all(|c| c.abs() == 1.0));
        }
    }

    #[test]
    fn sphere_has_42_vertices_and_80_outward_triangles() {
        let sphere = sphere();
        assert_eq!((sphere.vertices.len(), sphere.indices.len()), (42, 240));
        assert_outward(&sphere);
        for v in &sphere.vertices {
            assert!((Vec3::from(v.position).length() - 1.0).abs() < 1e-5);
        }
    }
}
