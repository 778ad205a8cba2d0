//! Any bytes given to the mesh reader (as COLLADA, STL or OBJ, by the first byte) give a mesh or a
//! warning, never a panic; a mesh's indices address its vertices.
#![no_main]

#[path = "bounded.rs"]
mod bounded;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&kind, bytes)) = data.split_first() else { return };
    let name = ["fuzz.dae", "fuzz.stl", "fuzz.obj"][kind as usize % 3];
    bounded::bounded(data.len(), || {
        if let Ok(mesh) = primos::robot::mesh::parse_mesh(name, bytes, [1.0, 2.0, 0.5]) {
            assert!(mesh.indices.iter().all(|&i| (i as usize) < mesh.positions.len()));
            assert_eq!(mesh.normals.len(), mesh.positions.len());
        }
    });
});
