// A frame on a plant without a URDF. (The URDF's own errors are tested in
// codegen/tests/urdf.rs: trybuild builds each case in a crate of its own, where a path
// relative to this crate does not resolve.)
vsc::plant! {
    pub struct NoUrdf {
        coordinates: [x, y],
        velocities: [dx, dy],
        kinetic: 0.5 * (dx.powi(2) + dy.powi(2)),
        potential: 9.81 * y,
        constraint: [tool.x - 1.0],
    }
}

fn main() {}
