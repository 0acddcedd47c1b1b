//! The mutable state of a run, as a structure of arrays (one `Vec` per field and component).

use serde::{Deserialize, Serialize};

use crate::model::Body;

/// Per-node and per-bond arrays that change during a run (serialisable whole for checkpoints,
/// `sim::resume`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct State {
    /// Current positions x = X + u (m), per component.
    pub pos: [Vec<f64>; 3],
    /// Velocities (m/s).
    pub vel: [Vec<f64>; 3],
    /// Force densities of the last evaluation (N/m³).
    pub force: [Vec<f64>; 3],
    /// 1 while a bond is intact, 0 once broken (one byte per bond, each bond once, run order).
    pub intact: Vec<u8>,
    /// β_i = −α·min_j s_ij of the previous evaluation: bond i–j breaks when
    /// s > s_family + min(β_i, β_j), which is docs/MODEL.md §3's `s > min(s0_i, s0_j)` for one family.
    /// +∞ before the first evaluation and for nodes without intact bonds.
    pub beta: Vec<f64>,
    /// β being written by the current evaluation (swapped with `beta` afterwards).
    pub beta_next: Vec<f64>,
    /// Intact directed bonds per node (numerator of the damage, Eq. 8).
    pub intact_count: Vec<u32>,
    /// Per-node damping power of the last evaluation (W), summed per group.
    pub damping_power: Vec<f64>,
    /// Per-node elastic energy of bonds that broke in the last evaluation (J).
    pub broken_energy: Vec<f64>,
    /// Current lengths of the periodic box (m; 0 on non-periodic axes). Tests that impose a homogeneous
    /// deformation on a periodic block stretch it together with the positions.
    pub box_m: [f64; 3],
}

impl State {
    /// Heap bytes of the state's arrays (the memory report of `bench --json`).
    pub fn heap_bytes(&self) -> usize {
        use std::mem::size_of_val;
        let three = |v: &[Vec<f64>; 3]| v.iter().map(|c| size_of_val(&c[..])).sum::<usize>();
        three(&self.pos)
            + three(&self.vel)
            + three(&self.force)
            + size_of_val(&self.intact[..])
            + size_of_val(&self.beta[..])
            + size_of_val(&self.beta_next[..])
            + size_of_val(&self.intact_count[..])
            + size_of_val(&self.damping_power[..])
            + size_of_val(&self.broken_energy[..])
    }

    /// The undeformed, resting state of a body.
    pub fn new(body: &Body) -> State {
        let n = body.nodes();
        let pos = std::array::from_fn(|c| body.lattice.position.iter().map(|p| p[c]).collect());
        State {
            pos,
            vel: std::array::from_fn(|_| vec![0.0; n]),
            force: std::array::from_fn(|_| vec![0.0; n]),
            intact: vec![1; body.bonds.pairs],
            beta: vec![f64::INFINITY; n],
            beta_next: vec![f64::INFINITY; n],
            intact_count: body.bonds.initial_count.clone(),
            damping_power: vec![0.0; n],
            broken_energy: vec![0.0; n],
            box_m: body.lattice.periods_m().map(|p| p.unwrap_or(0.0)),
        }
    }

    /// Displacement u = x − X of a node (m).
    pub fn displacement(&self, body: &Body, node: usize) -> [f64; 3] {
        let x0 = body.lattice.position[node];
        std::array::from_fn(|c| self.pos[c][node] - x0[c])
    }
}
