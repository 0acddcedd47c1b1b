//! The simple cubic lattice of nodes: plate or block, rows, layers and the clamp (docs/MODEL.md §1).
//!
//! Nodes are stored in lattice order — x fastest, then z, then y — grouped in *rows* of constant (j, k).
//! A row is a contiguous index range, which is what lets the bond builder describe bonds as runs of
//! consecutive node pairs (see `bonds`). y is the slowest axis so that a slab of rows with j in a range
//! (all layers) is one contiguous index range: the pair kernel gives out such slabs to parallel tasks.

use crate::config::{GeometryKind, GeometrySpec};

/// The storage order of the nodes (fastest axis first), as result files record it: `damage.csv` and
/// `final.vtu` list nodes in this order, so a folder written with another order (v0.1 stored them
/// x, then y, then z) must not be reused or read back row by row. Change it whenever the order changes.
pub const NODE_ORDER: &str = "x,z,y";

/// Relative tolerance of lattice-unit radius comparisons (docs/MODEL.md §1).
pub const RADIUS_TOL: f64 = 1e-9;

/// One row of nodes at fixed (j, k): nodes `first .. first + (i_max - i_min + 1)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Row {
    /// Lattice index along y.
    pub j: i32,
    /// Lattice index along z (layer, 0 = bottom).
    pub k: i32,
    /// First lattice index along x in the row.
    pub i_min: i32,
    /// Last lattice index along x in the row (inclusive).
    pub i_max: i32,
    /// Index of the node at `i_min`.
    pub first: u32,
}

impl Row {
    /// Number of nodes in the row.
    pub fn len(&self) -> usize {
        (self.i_max - self.i_min + 1) as usize
    }

    /// Always false: rows are never built empty.
    pub fn is_empty(&self) -> bool {
        false
    }
}

/// The body's shape, as the lattice needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// Circular plate of radius `radius_m` centred on the z axis; the outer ring of width
    /// `clamp_width_m` is clamped.
    Plate {
        /// Plate radius R (m).
        radius_m: f64,
        /// Width w of the clamped outer ring (m); 0 leaves the plate free.
        clamp_width_m: f64,
    },
    /// Block of `n` nodes per axis, each axis optionally periodic.
    Block {
        /// Nodes along x, y, z.
        n: [usize; 3],
        /// Whether each axis wraps around (minimum-image bonds).
        periodic: [bool; 3],
    },
}

/// All nodes of the body with their reference positions and labels.
#[derive(Debug, Clone)]
pub struct Lattice {
    /// Lattice spacing a (m).
    pub spacing_m: f64,
    /// Plate or block, with its dimensions.
    pub shape: Shape,
    /// Number of node layers through the thickness (k = 0 bottom).
    pub n_layers: usize,
    /// Integer lattice coordinates (i, j, k) of each node.
    pub ijk: Vec<[i32; 3]>,
    /// Reference position of each node (m).
    pub position: Vec<[f64; 3]>,
    /// Clamped nodes keep u = v = 0 (docs/MODEL.md [D9]).
    pub clamped: Vec<bool>,
    /// Rows in storage order.
    pub rows: Vec<Row>,
    /// Row index for (j − j_min, k), `u32::MAX` where there is none.
    row_lookup: Vec<u32>,
    j_min: i32,
    j_count: usize,
}

impl Lattice {
    /// Build the lattice of a validated geometry.
    pub fn build(g: &GeometrySpec) -> Lattice {
        let a = g.spacing_m;
        match g.kind {
            GeometryKind::Plate => {
                let n_layers = (g.thickness_m / a).round() as usize;
                let r_lat = g.radius_m / a;
                let clamp_width_m = g.clamp_width_m;
                let r_free = (g.radius_m - clamp_width_m) / a;
                let m = (r_lat + RADIUS_TOL).floor() as i32;
                let mut rows_ijk = Vec::new();
                for j in -m..=m {
                    // i² + j² ≤ (R/a)², compared in lattice units with a tolerance.
                    let half = ((r_lat + RADIUS_TOL).powi(2) - f64::from(j * j)).sqrt();
                    let i_max = half.floor() as i32;
                    for k in 0..n_layers as i32 {
                        rows_ijk.push((j, k, -i_max, i_max));
                    }
                }
                let clamp = move |i: i32, j: i32| {
                    clamp_width_m > 0.0 && f64::from(i * i + j * j).sqrt() > r_free + RADIUS_TOL
                };
                Self::from_rows(
                    a,
                    Shape::Plate {
                        radius_m: g.radius_m,
                        clamp_width_m,
                    },
                    n_layers,
                    -m,
                    (2 * m + 1) as usize,
                    &rows_ijk,
                    |[i, j, k]| [f64::from(i) * a, f64::from(j) * a, (f64::from(k) + 0.5) * a],
                    clamp,
                )
            }
            GeometryKind::Block => {
                let n = [
                    (g.lx_m / a).round() as usize,
                    (g.ly_m / a).round() as usize,
                    (g.lz_m / a).round() as usize,
                ];
                let mut rows_ijk = Vec::new();
                for j in 0..n[1] as i32 {
                    for k in 0..n[2] as i32 {
                        rows_ijk.push((j, k, 0, n[0] as i32 - 1));
                    }
                }
                Self::from_rows(
                    a,
                    Shape::Block {
                        n,
                        periodic: g.periodic,
                    },
                    n[2],
                    0,
                    n[1],
                    &rows_ijk,
                    |[i, j, k]| {
                        [
                            (f64::from(i) + 0.5) * a,
                            (f64::from(j) + 0.5) * a,
                            (f64::from(k) + 0.5) * a,
                        ]
                    },
                    |_, _| false,
                )
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn from_rows(
        spacing_m: f64,
        shape: Shape,
        n_layers: usize,
        j_min: i32,
        j_count: usize,
        rows_ijk: &[(i32, i32, i32, i32)],
        place: impl Fn([i32; 3]) -> [f64; 3],
        clamp: impl Fn(i32, i32) -> bool,
    ) -> Lattice {
        let mut lattice = Lattice {
            spacing_m,
            shape,
            n_layers,
            ijk: Vec::new(),
            position: Vec::new(),
            clamped: Vec::new(),
            rows: Vec::with_capacity(rows_ijk.len()),
            row_lookup: vec![u32::MAX; j_count * n_layers],
            j_min,
            j_count,
        };
        for &(j, k, i_min, i_max) in rows_ijk {
            if i_max < i_min {
                continue;
            }
            let slot = k as usize * j_count + (j - j_min) as usize;
            lattice.row_lookup[slot] = lattice.rows.len() as u32;
            lattice.rows.push(Row {
                j,
                k,
                i_min,
                i_max,
                first: lattice.ijk.len() as u32,
            });
            for i in i_min..=i_max {
                lattice.ijk.push([i, j, k]);
                lattice.position.push(place([i, j, k]));
                lattice.clamped.push(clamp(i, j));
            }
        }
        lattice
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.ijk.len()
    }

    /// True for a lattice without nodes (never built by `build`).
    pub fn is_empty(&self) -> bool {
        self.ijk.is_empty()
    }

    /// Layer index k of a node (0 = bottom face).
    pub fn layer(&self, node: usize) -> usize {
        self.ijk[node][2] as usize
    }

    /// Row at (j, k), wrapping periodic axes of a block.
    pub fn row_at(&self, j: i32, k: i32) -> Option<&Row> {
        let (j, k) = (self.wrap(1, j)?, self.wrap(2, k)?);
        let slot = k as usize * self.j_count + (j - self.j_min) as usize;
        let idx = *self.row_lookup.get(slot)?;
        (idx != u32::MAX).then(|| &self.rows[idx as usize])
    }

    /// Index of node (i, j, k), wrapping periodic axes.
    pub fn node_at(&self, i: i32, j: i32, k: i32) -> Option<usize> {
        let row = self.row_at(j, k)?;
        let i = self.wrap(0, i)?;
        (row.i_min..=row.i_max)
            .contains(&i)
            .then(|| row.first as usize + (i - row.i_min) as usize)
    }

    /// Map a coordinate along `axis` into range for periodic blocks; `None` when out of range.
    fn wrap(&self, axis: usize, v: i32) -> Option<i32> {
        match self.shape {
            Shape::Block { n, periodic } => {
                let n = n[axis] as i32;
                if periodic[axis] {
                    Some(v.rem_euclid(n))
                } else {
                    (0..n).contains(&v).then_some(v)
                }
            }
            Shape::Plate { .. } => match axis {
                1 => {
                    let hi = self.j_min + self.j_count as i32 - 1;
                    (self.j_min..=hi).contains(&v).then_some(v)
                }
                2 => (0..self.n_layers as i32).contains(&v).then_some(v),
                _ => Some(v),
            },
        }
    }

    /// How many box lengths a (possibly out-of-range) lattice coordinate lies beyond the periodic box,
    /// per axis: 0 inside, ±1 one image away. Always 0 for plates and non-periodic axes.
    pub fn wrap_counts(&self, ijk: [i32; 3]) -> [i8; 3] {
        match self.shape {
            Shape::Block { n, periodic } => std::array::from_fn(|a| {
                if periodic[a] {
                    ijk[a].div_euclid(n[a] as i32) as i8
                } else {
                    0
                }
            }),
            Shape::Plate { .. } => [0; 3],
        }
    }

    /// Periodic box lengths (m) per axis, `None` for non-periodic axes.
    pub fn periods_m(&self) -> [Option<f64>; 3] {
        match self.shape {
            Shape::Block { n, periodic } => {
                std::array::from_fn(|a| periodic[a].then(|| n[a] as f64 * self.spacing_m))
            }
            Shape::Plate { .. } => [None; 3],
        }
    }

    /// In-plane distance of a node from the plate axis, in lattice units.
    pub fn radius_lattice(&self, node: usize) -> f64 {
        let [i, j, _] = self.ijk[node];
        f64::from(i * i + j * j).sqrt()
    }

    /// Thickness of the body (m): the top face sits at z = n_layers·a.
    pub fn thickness_m(&self) -> f64 {
        self.n_layers as f64 * self.spacing_m
    }

    /// Heap bytes held by the lattice's arrays (per-node labels and positions, rows, row lookup).
    pub fn heap_bytes(&self) -> usize {
        use std::mem::size_of_val;
        size_of_val(&self.ijk[..])
            + size_of_val(&self.position[..])
            + size_of_val(&self.clamped[..])
            + size_of_val(&self.rows[..])
            + size_of_val(&self.row_lookup[..])
    }

    /// Number of clamped nodes.
    pub fn clamped_count(&self) -> usize {
        self.clamped.iter().filter(|&&c| c).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_plate_counts() {
        // docs/MODEL.md §1: 5,025 nodes per layer (Gauss circle count for radius 40), 30,150 nodes,
        // 4,392 clamped (6 × (5025 − 4293), 4293 lattice points with i² + j² ≤ 37²).
        let lat = Lattice::build(&crate::config::resolve_geometry(GeometrySpec::default()));
        assert_eq!(lat.len(), 30_150);
        assert_eq!(lat.n_layers, 6);
        assert_eq!(lat.clamped_count(), 4_392);
        assert_eq!(lat.node_at(0, 0, 5).map(|n| lat.ijk[n]), Some([0, 0, 5]));
        assert_eq!(lat.node_at(40, 0, 0).map(|n| lat.ijk[n]), Some([40, 0, 0]));
        assert_eq!(lat.node_at(40, 1, 0), None);
        let top = lat.node_at(0, 0, 5).unwrap();
        assert!((lat.position[top][2] - 0.00275).abs() < 1e-15);
    }

    #[test]
    fn periodic_block_wraps() {
        let g = GeometrySpec {
            kind: GeometryKind::Block,
            lx_m: 0.004,
            ly_m: 0.004,
            lz_m: 0.004,
            periodic: [true, false, true],
            ..GeometrySpec::default()
        };
        let lat = Lattice::build(&crate::config::resolve_geometry(g.clone()));
        assert_eq!(lat.len(), 512);
        assert_eq!(lat.node_at(-1, 0, 0), lat.node_at(7, 0, 0));
        assert_eq!(lat.node_at(0, -1, 0), None);
        assert_eq!(lat.node_at(0, 0, 8), lat.node_at(0, 0, 0));
    }
}
