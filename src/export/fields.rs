//! The per-node fields of a running simulation, gathered once into owned arrays, and the `.vtu` point
//! cloud built from them ([`write_vtu_for`]).
//!
//! This is the one place in `export` that reads a [`Simulation`]: it copies what the VTK writer needs
//! out of the solver's structure-of-arrays state, so the writer itself stays plain data.

use std::io;
use std::path::Path;

use super::vtu::{write_vtu, PointCloud, PointData, VtuFormat};
use crate::report;
use crate::sim::{observe, Simulation};

/// Names of the `.vtu` point arrays, in file order.
pub const VTU_ARRAYS: [&str; 8] = [
    "damage",
    "displacement",
    "velocity",
    "layer",
    "ply_angle_deg",
    "clamped",
    "delamination_below",
    "delamination_above",
];

/// Every per-node quantity an export needs, one entry per node in lattice order.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeFields {
    /// Current (deformed) positions x = X + u (m): the `.vtu` points.
    pub position_m: Vec<[f64; 3]>,
    /// Displacement u = x − X (m); ParaView's "Warp By Vector" with factor −1 recovers the reference.
    pub displacement_m: Vec<[f64; 3]>,
    /// Velocity (m/s).
    pub velocity_m_s: Vec<[f64; 3]>,
    /// Damage φ (Eq. 8/15), 0..1.
    pub damage: Vec<f64>,
    /// Layer index, 0 = bottom face.
    pub layer: Vec<i32>,
    /// Fibre angle of the node's ply (degrees); `NaN` in an isotropic plate, which has none.
    pub ply_angle_deg: Vec<f64>,
    /// 1 for a clamped node, else 0.
    pub clamped: Vec<u8>,
    /// Broken fraction of the node's interlayer bonds to the layer below (0 where it has none).
    pub delamination_below: Vec<f64>,
    /// Broken fraction of the node's interlayer bonds to the layer above (0 where it has none).
    pub delamination_above: Vec<f64>,
}

impl NodeFields {
    /// Copies the fields out of the simulation's current state.
    pub fn of(sim: &Simulation) -> NodeFields {
        let body = &sim.body();
        let st = &sim.state();
        let n = body.nodes();
        let rows3 = |v: &[Vec<f64>; 3]| (0..n).map(|i| [v[0][i], v[1][i], v[2][i]]).collect();
        let layer: Vec<i32> = (0..n).map(|i| body.lattice.layer(i) as i32).collect();
        let (below, above) = observe::delamination_fractions(&observe::interlayer_counts(sim));
        NodeFields {
            position_m: rows3(&st.pos),
            displacement_m: (0..n).map(|i| st.displacement(body, i)).collect(),
            velocity_m_s: rows3(&st.vel),
            damage: observe::damage(sim),
            ply_angle_deg: report::node_ply_angles_deg(sim),
            layer,
            clamped: body.lattice.clamped.iter().map(|&c| u8::from(c)).collect(),
            delamination_below: below,
            delamination_above: above,
        }
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.position_m.len()
    }

    /// Whether there are no nodes.
    pub fn is_empty(&self) -> bool {
        self.position_m.is_empty()
    }

    /// The point cloud with every array of [`VTU_ARRAYS`], borrowing from `self`.
    pub fn point_cloud(&self) -> PointCloud<'_> {
        PointCloud {
            time_s: None,
            points: &self.position_m,
            scalars: vec![
                (VTU_ARRAYS[0], PointData::F64(&self.damage)),
                (VTU_ARRAYS[1], PointData::Vec3(&self.displacement_m)),
                (VTU_ARRAYS[2], PointData::Vec3(&self.velocity_m_s)),
                (VTU_ARRAYS[3], PointData::I32(&self.layer)),
                (VTU_ARRAYS[4], PointData::F64(&self.ply_angle_deg)),
                (VTU_ARRAYS[5], PointData::U8(&self.clamped)),
                (VTU_ARRAYS[6], PointData::F64(&self.delamination_below)),
                (VTU_ARRAYS[7], PointData::F64(&self.delamination_above)),
            ],
        }
    }
}

/// Writes the simulation's current state as a `.vtu` point cloud (one vertex cell per node, the
/// arrays of [`VTU_ARRAYS`]), atomically.
pub fn write_vtu_for(path: &Path, sim: &Simulation, format: VtuFormat) -> io::Result<()> {
    let fields = NodeFields::of(sim);
    let cloud = PointCloud {
        time_s: Some(sim.time_s()),
        ..fields.point_cloud()
    };
    write_vtu(path, &cloud, format)
}
