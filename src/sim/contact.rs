//! Short-range repulsion between nodes (docs/MODEL.md §5 [D11], the LAMMPS peri form): any two nodes closer
//! than d_ij = min(0.9‖X_i − X_j‖, 1.35a) push apart with force density 15·c_S·(d_ij − r)/δ · V_j.
//!
//! Candidate pairs come from a Verlet list (cutoff 1.35a + skin) built with a counting-sort cell list and
//! rebuilt when any node has moved more than half the skin since the last build. Each node lists its own
//! candidates in ascending order, so the force sum has a fixed order.

use rayon::prelude::*;

/// Skin of the Verlet list, in lattice spacings.
pub const SKIN_SPACINGS: f64 = 0.8;
/// Cap of the contact distance, in lattice spacings.
pub const CAP_SPACINGS: f64 = 1.35;

/// Candidate pairs for the short-range contact.
#[derive(Debug, Clone, Default)]
pub struct NeighbourList {
    /// CSR offsets per node.
    pub offsets: Vec<u32>,
    /// Candidate neighbours, ascending per node.
    pub nbr: Vec<u32>,
    /// d_ij of each candidate (m).
    pub reach: Vec<f64>,
    /// Positions at the last build (m), to decide when to rebuild.
    pub built_at: [Vec<f64>; 3],
    /// Number of builds so far.
    pub builds: u64,
}

/// Geometry of the contact: spacing, skin and the force constant.
#[derive(Debug, Clone, Copy)]
pub struct ContactParams {
    /// Lattice spacing a (m): the contact cap 1.35a and the Verlet skin are multiples of it (docs/MODEL.md [D11]).
    pub spacing_m: f64,
    /// 15·c_S/δ·V (N/m³ per m of overlap).
    pub stiffness: f64,
}

impl ContactParams {
    /// Verlet cutoff 1.35a + skin (m).
    pub fn cutoff(&self) -> f64 {
        (CAP_SPACINGS + SKIN_SPACINGS) * self.spacing_m
    }

    /// Squared displacement since the last build that triggers a rebuild: (skin/2)².
    pub fn rebuild_sq(&self) -> f64 {
        (0.5 * SKIN_SPACINGS * self.spacing_m).powi(2)
    }
}

impl NeighbourList {
    /// Rebuild the list from the current positions `pos` and the reference positions `x0`: a counting
    /// pass and a filling pass over the nodes in parallel, without per-node allocations.
    pub fn build(&mut self, params: &ContactParams, pos: [&[f64]; 3], x0: &[[f64; 3]]) {
        let n = x0.len();
        let cut = params.cutoff();
        let cap = CAP_SPACINGS * params.spacing_m;
        let grid = CellGrid::new(pos, cut);
        // One pass over fixed chunks of nodes, each filling its own lists; concatenated in chunk order,
        // so the result does not depend on the thread count.
        const CHUNK: usize = 512;
        let chunks: Vec<(Vec<u32>, Vec<u32>, Vec<f64>)> = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                let mut counts = Vec::with_capacity(CHUNK);
                let mut list = Vec::with_capacity(CHUNK * 20);
                let mut reach = Vec::with_capacity(CHUNK * 20);
                for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                    let start = list.len();
                    near(&grid, pos, cut, i, |j| list.push(j));
                    list[start..].sort_unstable();
                    for &j in &list[start..] {
                        let j = j as usize;
                        let d0 = ((x0[j][0] - x0[i][0]).powi(2)
                            + (x0[j][1] - x0[i][1]).powi(2)
                            + (x0[j][2] - x0[i][2]).powi(2))
                        .sqrt();
                        reach.push((0.9 * d0).min(cap));
                    }
                    counts.push((list.len() - start) as u32);
                }
                (counts, list, reach)
            })
            .collect();
        self.offsets.clear();
        self.offsets.push(0);
        self.nbr.clear();
        self.reach.clear();
        let mut total = 0u32;
        for (counts, list, reach) in &chunks {
            for c in counts {
                total += c;
                self.offsets.push(total);
            }
            self.nbr.extend_from_slice(list);
            self.reach.extend_from_slice(reach);
        }
        for c in 0..3 {
            self.built_at[c].clear();
            self.built_at[c].extend_from_slice(pos[c]);
        }
        self.builds += 1;
    }

    /// Add the contact force densities of nodes `start..start + f[0].len()` to `f`.
    pub fn add_forces(
        &self,
        params: &ContactParams,
        pos: [&[f64]; 3],
        start: usize,
        f: [&mut [f64]; 3],
    ) {
        let [fx, fy, fz] = f;
        for (t, ((ax, ay), az)) in fx
            .iter_mut()
            .zip(fy.iter_mut())
            .zip(fz.iter_mut())
            .enumerate()
        {
            let i = start + t;
            let (lo, hi) = (self.offsets[i] as usize, self.offsets[i + 1] as usize);
            let (xi, yi, zi) = (pos[0][i], pos[1][i], pos[2][i]);
            for (&j, &d) in self.nbr[lo..hi].iter().zip(&self.reach[lo..hi]) {
                let j = j as usize;
                let dx = pos[0][j] - xi;
                let dy = pos[1][j] - yi;
                let dz = pos[2][j] - zi;
                let r2 = dx * dx + dy * dy + dz * dz;
                if r2 < d * d {
                    let r = r2.sqrt();
                    // Repulsive: pushes i away from j.
                    let f = -params.stiffness * (d - r) / r;
                    *ax += f * dx;
                    *ay += f * dy;
                    *az += f * dz;
                }
            }
        }
    }

    /// Elastic energy of the contact springs, ½·k·(d − r)²·V per pair (J), summed over nodes
    /// `start..end` (each pair seen from both ends, so each end counts half).
    pub fn energy(
        &self,
        params: &ContactParams,
        pos: [&[f64]; 3],
        volume: f64,
        node: usize,
    ) -> f64 {
        let (lo, hi) = (self.offsets[node] as usize, self.offsets[node + 1] as usize);
        let mut e = 0.0;
        for (&j, &d) in self.nbr[lo..hi].iter().zip(&self.reach[lo..hi]) {
            let j = j as usize;
            let r2: f64 = (0..3).map(|c| (pos[c][j] - pos[c][node]).powi(2)).sum();
            if r2 < d * d {
                let over = d - r2.sqrt();
                e += 0.25 * params.stiffness * over * over * volume;
            }
        }
        e
    }

    /// Largest squared displacement since the last build of the nodes `start..start + pos[0].len()`,
    /// whose current positions are `pos` (a group's slices).
    pub fn max_drift_sq(&self, pos: [&[f64]; 3], start: usize) -> f64 {
        let mut m: f64 = 0.0;
        for t in 0..pos[0].len() {
            let d2: f64 = (0..3)
                .map(|c| (pos[c][t] - self.built_at[c][start + t]).powi(2))
                .sum();
            m = m.max(d2);
        }
        m
    }
}

/// Visit every node j ≠ i closer than `cut` to node i (current positions).
#[inline]
fn near(grid: &CellGrid, pos: [&[f64]; 3], cut: f64, i: usize, mut visit: impl FnMut(u32)) {
    let p = [pos[0][i], pos[1][i], pos[2][i]];
    grid.for_each_near(p, cut, |j| {
        let ju = j as usize;
        if ju != i {
            let d2 = (pos[0][ju] - p[0]).powi(2)
                + (pos[1][ju] - p[1]).powi(2)
                + (pos[2][ju] - p[2]).powi(2);
            if d2 < cut * cut {
                visit(j);
            }
        }
    });
}

/// A dense cell grid over the nodes' bounding box, filled by counting sort.
struct CellGrid {
    lo: [f64; 3],
    size: f64,
    dims: [usize; 3],
    start: Vec<u32>,
    items: Vec<u32>,
}

impl CellGrid {
    fn new(pos: [&[f64]; 3], cut: f64) -> CellGrid {
        let n = pos[0].len();
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for c in 0..3 {
            for &x in pos[c] {
                lo[c] = lo[c].min(x);
                hi[c] = hi[c].max(x);
            }
        }
        // Cells half the cutoff wide (searched ±2 cells, pruned by box distance); grow them if debris
        // spread the box too far (keeps memory bounded).
        let mut size = 0.5 * cut;
        let dims = loop {
            let d: [usize; 3] =
                std::array::from_fn(|c| ((hi[c] - lo[c]) / size).floor() as usize + 1);
            if d[0] * d[1] * d[2] <= 16 * n + 1024 {
                break d;
            }
            size *= 1.5;
        };
        let mut grid = CellGrid {
            lo,
            size,
            dims,
            start: vec![0; dims[0] * dims[1] * dims[2] + 1],
            items: vec![0; n],
        };
        let cells: Vec<usize> = (0..n)
            .map(|i| grid.cell_of([pos[0][i], pos[1][i], pos[2][i]]))
            .collect();
        for &c in &cells {
            grid.start[c + 1] += 1;
        }
        for c in 0..grid.start.len() - 1 {
            grid.start[c + 1] += grid.start[c];
        }
        let mut fill = grid.start.clone();
        for (i, &c) in cells.iter().enumerate() {
            grid.items[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        grid
    }

    fn coord(&self, p: [f64; 3]) -> [usize; 3] {
        std::array::from_fn(|c| {
            (((p[c] - self.lo[c]) / self.size).floor().max(0.0) as usize).min(self.dims[c] - 1)
        })
    }

    fn cell_of(&self, p: [f64; 3]) -> usize {
        let [x, y, z] = self.coord(p);
        (z * self.dims[1] + y) * self.dims[0] + x
    }

    /// Visit the nodes of every cell that has a point closer than `cut` to `p`.
    fn for_each_near(&self, p: [f64; 3], cut: f64, mut visit: impl FnMut(u32)) {
        let c = self.coord(p);
        let reach = (cut / self.size).ceil() as usize;
        // Distance from p to the slab of cell index k along axis a.
        let gap = |a: usize, k: usize| {
            let lo = self.lo[a] + k as f64 * self.size;
            (lo - p[a]).max(p[a] - (lo + self.size)).max(0.0)
        };
        let range = |a: usize| c[a].saturating_sub(reach)..=(c[a] + reach).min(self.dims[a] - 1);
        let cut2 = cut * cut;
        for z in range(2) {
            let gz = gap(2, z).powi(2);
            if gz >= cut2 {
                continue;
            }
            for y in range(1) {
                let gyz = gz + gap(1, y).powi(2);
                if gyz >= cut2 {
                    continue;
                }
                for x in range(0) {
                    if gyz + gap(0, x).powi(2) >= cut2 {
                        continue;
                    }
                    let cell = (z * self.dims[1] + y) * self.dims[0] + x;
                    for &j in &self.items[self.start[cell] as usize..self.start[cell + 1] as usize]
                    {
                        visit(j);
                    }
                }
            }
        }
    }
}
