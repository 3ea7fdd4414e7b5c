//! Small meshes written to temporary files, for the integration tests.

#![allow(dead_code)]

use std::io::Write;
use std::path::PathBuf;

pub struct Scratch {
    pub dir: tempfile::TempDir,
}

impl Scratch {
    pub fn new() -> Scratch {
        Scratch { dir: tempfile::tempdir().expect("temp dir") }
    }

    pub fn write(&self, name: &str, bytes: &[u8]) -> PathBuf {
        let path = self.dir.path().join(name);
        let mut f = std::fs::File::create(&path).expect("create");
        f.write_all(bytes).expect("write");
        path
    }
}

/// Corners of an axis-aligned box [0,sx] x [0,sy] x [0,sz].
pub fn box_vertices(sx: f64, sy: f64, sz: f64) -> Vec<[f64; 3]> {
    let mut v = Vec::new();
    for &z in &[0.0, sz] {
        for &y in &[0.0, sy] {
            for &x in &[0.0, sx] {
                v.push([x, y, z]);
            }
        }
    }
    v
}

/// The six faces of the box as outward counter-clockwise quads (0-based indices into
/// `box_vertices`).
pub const BOX_QUADS: [[usize; 4]; 6] = [
    [0, 2, 3, 1], // bottom z=0, normal -z
    [4, 5, 7, 6], // top z=sz, normal +z
    [0, 1, 5, 4], // y=0, normal -y
    [2, 6, 7, 3], // y=sy, normal +y
    [0, 4, 6, 2], // x=0, normal -x
    [1, 3, 7, 5], // x=sx, normal +x
];

pub fn box_triangles() -> Vec<[usize; 3]> {
    BOX_QUADS.iter().flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect()
}

pub fn obj_text(vertices: &[[f64; 3]], faces: &[Vec<usize>]) -> String {
    let mut s = String::new();
    for v in vertices {
        s += &format!("v {} {} {}\n", v[0], v[1], v[2]);
    }
    for f in faces {
        s += "f";
        for i in f {
            s += &format!(" {}", i + 1);
        }
        s += "\n";
    }
    s
}

pub fn binary_stl(vertices: &[[f64; 3]], triangles: &[[usize; 3]], header: &[u8]) -> Vec<u8> {
    let mut out = vec![0u8; 80];
    out[..header.len().min(80)].copy_from_slice(&header[..header.len().min(80)]);
    out.extend_from_slice(&(triangles.len() as u32).to_le_bytes());
    for t in triangles {
        out.extend_from_slice(&[0u8; 12]);
        for &i in t {
            for c in vertices[i] {
                out.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&[0u8; 2]);
    }
    out
}

pub fn ascii_stl(vertices: &[[f64; 3]], triangles: &[[usize; 3]]) -> String {
    let mut s = String::from("solid test\n");
    for t in triangles {
        s += "facet normal 0 0 0\nouter loop\n";
        for &i in t {
            s += &format!("vertex {} {} {}\n", vertices[i][0], vertices[i][1], vertices[i][2]);
        }
        s += "endloop\nendfacet\n";
    }
    s += "endsolid test\n";
    s
}

pub fn ascii_ply(vertices: &[[f64; 3]], faces: &[Vec<usize>]) -> String {
    let mut s = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty double x\nproperty double y\nproperty double z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        vertices.len(),
        faces.len()
    );
    for v in vertices {
        s += &format!("{} {} {}\n", v[0], v[1], v[2]);
    }
    for f in faces {
        s += &format!("{}", f.len());
        for i in f {
            s += &format!(" {i}");
        }
        s += "\n";
    }
    s
}

pub fn binary_ply(vertices: &[[f64; 3]], faces: &[Vec<usize>]) -> Vec<u8> {
    let mut out = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nelement face {}\nproperty list uchar uint vertex_indices\nend_header\n",
        vertices.len(),
        faces.len()
    )
    .into_bytes();
    for v in vertices {
        for c in v {
            out.extend_from_slice(&(*c as f32).to_le_bytes());
        }
    }
    for f in faces {
        out.push(f.len() as u8);
        for &i in f {
            out.extend_from_slice(&(i as u32).to_le_bytes());
        }
    }
    out
}
