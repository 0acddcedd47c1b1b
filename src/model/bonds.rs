//! Bonds within the horizon, stored as *runs* (MODEL.md §1–§2).
//!
//! On a lattice stored row by row, consecutive nodes i, i+1, … of a row have their neighbour at the same
//! offset d in consecutive nodes j, j+1, … of another row. So instead of one (neighbour, length) entry per
//! bond (the CSR layout ARCHITECTURE.md sketches), a bond set is a list of [`Run`]s: `len` directed bonds
//! from nodes `node..node+len` to `nbr..nbr+len`, all with the same lattice offset ([`Stencil`]) and the
//! same [`BondFamily`]. Per bond only the intact flag remains (one byte, in `State`). The kernel then
//! streams contiguous memory for both ends of every bond, which is what makes it fast; the reference
//! length, direction and partial volume come from the stencil table. Every bond is stored from both ends.
//! Runs are ordered by row and, within a row, by stencil, so each node sums its bonds in a fixed order.

use std::ops::ControlFlow;

use super::lattice::Lattice;
use super::material::BondFamily;
use crate::config::PartialVolume;

/// Relative tolerance of the neighbour test ‖ξ‖ ≤ δ(1 + 1e-9) (MODEL.md §1).
pub const HORIZON_TOL: f64 = 1e-9;

/// A lattice offset inside the horizon with its reference geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stencil {
    /// Offset in lattice units.
    pub d: [i32; 3],
    /// Reference bond vector ξ (m).
    pub xi: [f64; 3],
    /// ‖ξ‖ (m).
    pub len: f64,
    /// 1/‖ξ‖ (1/m).
    pub inv_len: f64,
    /// Partial-volume factor ν (MODEL.md [D8]); 1 without partial volumes.
    pub nu: f64,
}

/// `len` directed bonds from consecutive nodes to consecutive neighbours with one stencil and family.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Run {
    /// First node of the run (owner of the bonds).
    pub node: u32,
    /// Neighbour of `node`; node `node + t` is bonded to `nbr + t`.
    pub nbr: u32,
    pub len: u32,
    /// Index of the first bond in the per-bond arrays.
    pub bond: u32,
    pub stencil: u16,
    pub family: u8,
    /// Periodic image of the neighbour, in box lengths per axis: y = x_nbr − x_node + wrap·L_box
    /// (all zero except across the faces of a periodic block).
    pub wrap: [i8; 3],
}

/// A contiguous slice of rows processed as one parallel task: its nodes, runs and bonds are contiguous.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Group {
    pub nodes: (u32, u32),
    pub runs: (u32, u32),
    pub bonds: (u32, u32),
}

/// All bonds of a body.
#[derive(Debug, Clone)]
pub struct BondSet {
    pub stencils: Vec<Stencil>,
    pub families: Vec<BondFamily>,
    pub runs: Vec<Run>,
    pub groups: Vec<Group>,
    /// Directed bonds per node at t = 0 (denominator of the damage, Eq. 8).
    pub initial_count: Vec<u32>,
    /// Total directed bonds (twice the number of bonds).
    pub directed: usize,
}

/// Why a bond set cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BondError {
    #[error("more than 255 distinct bond families")]
    TooManyFamilies,
    /// The setup hook asked to stop ([`BondSet::build_with`]).
    #[error("cancelled")]
    Cancelled,
}

/// Target number of nodes per parallel group (rows are never split).
const GROUP_NODES: usize = 384;

impl BondSet {
    /// Build all bonds of `lattice` within `horizon_m`. `classify(layer, d)` gives the family of a bond
    /// from a node of `layer` along offset `d`, or `None` where the material has no bond (e.g. between
    /// plies two layers apart).
    pub fn build(
        lattice: &Lattice,
        horizon_m: f64,
        partial_volume: PartialVolume,
        classify: impl FnMut(usize, [i32; 3]) -> Option<BondFamily>,
    ) -> Result<BondSet, BondError> {
        Self::build_with(lattice, horizon_m, partial_volume, classify, &mut |_| {
            ControlFlow::Continue(())
        })
    }

    /// [`BondSet::build`], calling `progress(fraction of rows done)` every few hundred rows; a `Break`
    /// stops the build with [`BondError::Cancelled`] (a large plate takes many seconds to build).
    pub fn build_with(
        lattice: &Lattice,
        horizon_m: f64,
        partial_volume: PartialVolume,
        mut classify: impl FnMut(usize, [i32; 3]) -> Option<BondFamily>,
        progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
    ) -> Result<BondSet, BondError> {
        let stencils = stencils(lattice.spacing_m, horizon_m, partial_volume);
        let mut families: Vec<BondFamily> = Vec::new();
        let mut runs = Vec::new();
        let mut groups = Vec::new();
        let mut initial_count = vec![0u32; lattice.len()];
        let mut bond = 0u32;
        let mut group_start = (0u32, 0u32, 0u32);
        for (r, row) in lattice.rows.iter().enumerate() {
            if r % 256 == 0 && progress(r as f64 / lattice.rows.len() as f64).is_break() {
                return Err(BondError::Cancelled);
            }
            for (m, st) in stencils.iter().enumerate() {
                let [di, dj, dk] = st.d;
                if lattice.row_at(row.j + dj, row.k + dk).is_none() {
                    continue;
                }
                let Some(family) = classify(row.k as usize, st.d) else {
                    continue;
                };
                let family = match families.iter().position(|f| *f == family) {
                    Some(f) => f,
                    None => {
                        families.push(family);
                        families.len() - 1
                    }
                };
                let family = u8::try_from(family).map_err(|_| BondError::TooManyFamilies)?;
                let mut open: Option<Run> = None;
                for i in row.i_min..=row.i_max {
                    let node = row.first + (i - row.i_min) as u32;
                    let Some(nbr) = lattice.node_at(i + di, row.j + dj, row.k + dk) else {
                        runs.extend(open.take());
                        continue;
                    };
                    let nbr = nbr as u32;
                    let wrap = lattice.wrap_counts([i + di, row.j + dj, row.k + dk]);
                    initial_count[node as usize] += 1;
                    match open.as_mut() {
                        Some(r)
                            if r.node + r.len == node && r.nbr + r.len == nbr && r.wrap == wrap =>
                        {
                            r.len += 1
                        }
                        _ => {
                            runs.extend(open.take());
                            open = Some(Run {
                                node,
                                nbr,
                                len: 1,
                                bond,
                                stencil: m as u16,
                                family,
                                wrap,
                            });
                        }
                    }
                    bond += 1;
                }
                runs.extend(open.take());
            }
            let end_node = row.first + row.len() as u32;
            if (end_node - group_start.0) as usize >= GROUP_NODES
                || end_node as usize == lattice.len()
            {
                groups.push(Group {
                    nodes: (group_start.0, end_node),
                    runs: (group_start.1, runs.len() as u32),
                    bonds: (group_start.2, bond),
                });
                group_start = (end_node, runs.len() as u32, bond);
            }
        }
        Ok(BondSet {
            stencils,
            families,
            runs,
            groups,
            initial_count,
            directed: bond as usize,
        })
    }

    /// Number of bonds counted once (half the directed bonds).
    pub fn undirected(&self) -> usize {
        self.directed / 2
    }
}

/// Every lattice offset with ‖ξ‖ ≤ δ(1 + 1e-9), ordered by (dk, dj, di), with ν from [D8].
pub fn stencils(a: f64, delta: f64, partial_volume: PartialVolume) -> Vec<Stencil> {
    let reach = (delta / a * (1.0 + HORIZON_TOL)).floor() as i32;
    let mut out = Vec::new();
    for dk in -reach..=reach {
        for dj in -reach..=reach {
            for di in -reach..=reach {
                if (di, dj, dk) == (0, 0, 0) {
                    continue;
                }
                let xi = [f64::from(di) * a, f64::from(dj) * a, f64::from(dk) * a];
                let len = (xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2]).sqrt();
                if len > delta * (1.0 + HORIZON_TOL) {
                    continue;
                }
                let nu = match partial_volume {
                    PartialVolume::None => 1.0,
                    PartialVolume::Lammps if (len - delta).abs() <= a / 2.0 => {
                        (delta + a / 2.0 - len) / a
                    }
                    PartialVolume::Lammps => 1.0,
                };
                out.push(Stencil {
                    d: [di, dj, dk],
                    xi,
                    len,
                    inv_len: 1.0 / len,
                    nu,
                });
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::GeometrySpec;
    use crate::model::material::FamilyKind;

    fn iso() -> BondFamily {
        BondFamily {
            kind: FamilyKind::Isotropic,
            micromodulus: 1.0,
            critical_stretch: 1.0,
        }
    }

    #[test]
    fn stencil_has_122_offsets_for_delta_3a() {
        // Lattice points with 0 < i² + j² + k² ≤ 9: 122 (123 in the closed ball of radius 3).
        assert_eq!(stencils(0.0005, 0.0015, PartialVolume::None).len(), 122);
    }

    #[test]
    fn partial_volume_values() {
        // MODEL.md [D8]: ν = (δ + a/2 − ‖ξ‖)/a: 0.5002 at ‖ξ‖ = 3a for δ = 0.0015001, a = 0.0005.
        // At √8·a the formula gives (0.0017501 − √8·0.0005)/0.0005 = 0.671773 (MODEL.md quotes
        // 0.6723, which the formula it states does not give; see the README's Model section).
        let st = stencils(0.0005, 0.0015001, PartialVolume::Lammps);
        let at = |d: [i32; 3]| st.iter().find(|s| s.d == d).unwrap().nu;
        assert!((at([3, 0, 0]) - 0.5002).abs() < 1e-12);
        let expected = (0.0015001 + 0.00025 - 8f64.sqrt() * 0.0005) / 0.0005;
        assert!((at([2, 2, 0]) - expected).abs() < 1e-12);
        assert!((expected - 0.671773).abs() < 1e-6);
        assert_eq!(at([1, 1, 0]), 1.0);
    }

    #[test]
    fn runs_cover_every_bond_once_and_symmetrically() {
        let g = GeometrySpec {
            radius_m: 0.004,
            ..GeometrySpec::default()
        };
        let lat = Lattice::build(&g);
        let b = BondSet::build(&lat, 0.0015, PartialVolume::None, |_, _| Some(iso())).unwrap();
        // Brute force over all pairs: the same directed pairs.
        let mut brute = Vec::new();
        for i in 0..lat.len() {
            for j in 0..lat.len() {
                let d: [i32; 3] = std::array::from_fn(|c| lat.ijk[j][c] - lat.ijk[i][c]);
                let r2 = d.iter().map(|x| x * x).sum::<i32>();
                if i != j && r2 <= 9 {
                    brute.push((i as u32, j as u32));
                }
            }
        }
        let mut from_runs: Vec<(u32, u32)> = b
            .runs
            .iter()
            .flat_map(|r| (0..r.len).map(move |t| (r.node + t, r.nbr + t)))
            .collect();
        from_runs.sort_unstable();
        brute.sort_unstable();
        assert_eq!(from_runs, brute);
        assert_eq!(b.directed, brute.len());
        let last = b.groups.last().unwrap();
        assert_eq!(last.nodes.1 as usize, lat.len());
        assert_eq!(last.bonds.1 as usize, b.directed);
    }
}
