//! Bonds within the horizon, stored as *runs* of pairs (docs/MODEL.md §1–§2).
//!
//! On a lattice stored row by row, consecutive nodes i, i+1, … of a row have their neighbour at the same
//! offset d in consecutive nodes j, j+1, … of another row. So instead of one (neighbour, length) entry per
//! bond (a CSR layout), a bond set is a list of [`Run`]s: `len` bonds between
//! nodes `node..node+len` and `nbr..nbr+len`, all with the same lattice offset ([`Stencil`]) and the same
//! [`BondFamily`]. Per bond only the intact flag remains (one byte, in `State`). The kernel streams
//! contiguous memory for both ends of every bond; the reference length, direction and partial volume come
//! from the stencil table.
//!
//! **Each bond is stored once**, from the end with the smaller index: only *forward* offsets, those after
//! 0 in (dj, dk, di) order, make runs. Since the lattice is stored y-slowest, then z, then x, the
//! neighbour of a forward bond always has the larger index (periodic images aside). The kernel evaluates
//! the pair once and applies +f to the node and −f to the neighbour.
//!
//! **Slabs and colours.** Rows are grouped into [`Group`]s, slabs of whole j-values at least the horizon
//! thick in y (all layers), each one contiguous range of nodes, runs and bonds. A slab writes the nodes of
//! its own rows and of the rows its forward bonds reach, one contiguous range (`Group::writes`). Slabs get
//! a colour greedily in order, the first colour none of whose earlier slabs' write ranges overlap; on a
//! plate this gives two colours (even and odd slabs). The time loop starts a slab's kernel once the slabs
//! of earlier colours whose write ranges overlap its own are done (`sim::schedule`): no node is written
//! by two tasks at once, and every node receives its terms in one order (colour, then slab, then run),
//! whatever the thread count.

use std::ops::ControlFlow;

use nalgebra::Vector3;

use super::lattice::{Lattice, Row, Shape};
use super::material::BondFamily;
use crate::config::PartialVolume;

/// Relative tolerance of the neighbour test ‖ξ‖ ≤ δ(1 + 1e-9) (docs/MODEL.md §1).
pub const HORIZON_TOL: f64 = 1e-9;

/// A lattice offset inside the horizon with its reference geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stencil {
    /// Offset in lattice units.
    pub d: [i32; 3],
    /// Reference bond vector ξ (m, Eq. 2).
    pub xi: Vector3<f64>,
    /// ‖ξ‖ (m).
    pub len: f64,
    /// 1/‖ξ‖ (1/m).
    pub inv_len: f64,
    /// Partial-volume factor ν (docs/MODEL.md [D8]); 1 without partial volumes.
    pub nu: f64,
}

impl Stencil {
    /// True for offsets after 0 in (dj, dk, di) order: the ones bonds are stored along.
    pub fn is_forward(&self) -> bool {
        let [di, dj, dk] = self.d;
        (dj, dk, di) > (0, 0, 0)
    }
}

/// `len` bonds between consecutive nodes and consecutive neighbours with one stencil and family.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Run {
    /// First node of the run (the end the bond is stored from).
    pub node: u32,
    /// Neighbour of `node`; node `node + t` is bonded to `nbr + t`.
    pub nbr: u32,
    /// Bonds in the run (consecutive nodes and neighbours).
    pub len: u32,
    /// Index of the first bond in the per-bond arrays.
    pub bond: u32,
    /// Index into `BondSet::stencils` (always a forward offset).
    pub stencil: u16,
    /// Index into `BondSet::families`: the run's micromodulus and critical stretch.
    pub family: u8,
    /// Periodic image of the neighbour, in box lengths per axis: y = x_nbr − x_node + wrap·L_box
    /// (all zero except across the faces of a periodic block).
    pub wrap: [i8; 3],
}

impl Run {
    /// True when the node range and the neighbour range overlap (bonds along x within one row
    /// longer than their offset): the kernel then cannot update both ends in one pass.
    pub fn overlaps(&self) -> bool {
        let (a0, a1) = (self.node, self.node + self.len);
        let (b0, b1) = (self.nbr, self.nbr + self.len);
        a0 < b1 && b0 < a1
    }
}

/// A slab of rows processed as one parallel task: its nodes, runs and bonds are contiguous, and every
/// node its bonds touch lies in `writes`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Group {
    /// Half-open range of the slab's own nodes (the bonds' stored ends).
    pub(crate) nodes: (u32, u32),
    /// Half-open range of its runs in `BondSet::runs`.
    pub(crate) runs: (u32, u32),
    /// Half-open range of its bonds in the per-bond arrays.
    pub(crate) bonds: (u32, u32),
    /// Nodes written by the slab's bonds (its own and the neighbours'), `writes.0 ≤ nodes.0`.
    pub(crate) writes: (u32, u32),
    /// Colour: slabs of one colour have disjoint `writes`.
    pub(crate) colour: u8,
}

/// All bonds of a body. The fields are the crate's own: the force pass's `unsafe` relies on the
/// groups' ranges and colours (`sim::schedule`), so outside code reads them through the methods below
/// and cannot change the schedule:
///
/// ```compile_fail
/// # use pdimpact::model::bonds::BondSet;
/// fn recolour(bonds: &mut BondSet) {
///     bonds.groups[0].colour = 1; // error[E0616]: field `groups` is private
/// }
/// ```
///
/// ```compile_fail
/// # use pdimpact::model::bonds::Group;
/// fn widen(group: &mut Group) {
///     group.writes.1 += 1; // error[E0616]: field `writes` is private
/// }
/// ```
#[derive(Debug, Clone)]
pub struct BondSet {
    /// Every offset inside the horizon (both directions); runs use the forward ones.
    pub(crate) stencils: Vec<Stencil>,
    /// Distinct (micromodulus, critical stretch, kind) families; a run's `family` indexes this.
    pub(crate) families: Vec<BondFamily>,
    /// The bonds as runs, in node order.
    pub(crate) runs: Vec<Run>,
    /// Slabs of rows, the parallel tasks of the kernel, in node order.
    pub(crate) groups: Vec<Group>,
    /// Group indices of each colour, in group order.
    pub(crate) colours: Vec<Vec<u32>>,
    /// Bonds per node at t = 0 (denominator of the damage, Eq. 8).
    pub(crate) initial_count: Vec<u32>,
    /// Bonds, each counted once (the length of the per-bond arrays).
    pub(crate) pairs: usize,
    /// Directed bonds (twice `pairs`): the unit of the performance figures.
    pub(crate) directed: usize,
}

/// Why a bond set cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BondError {
    /// A run stores its family in a `u8`.
    #[error("more than 255 distinct bond families")]
    TooManyFamilies,
    /// The bond from `layer` along `d` and the one back along −d got different families.
    #[error("bond families are not symmetric: offset {d:?} from layer {layer}")]
    Asymmetric {
        /// Layer of the bond's first node.
        layer: usize,
        /// Lattice offset of the bond.
        d: [i32; 3],
    },
    /// The setup hook asked to stop ([`BondSet::build_with`]).
    #[error("cancelled")]
    Cancelled,
}

impl BondSet {
    /// Build all bonds of `lattice` within `horizon_m`. `classify(layer, d)` gives the family of a bond
    /// from a node of `layer` along offset `d`, or `None` where the material has no bond (e.g. between
    /// plies two layers apart). It must be symmetric: the bond seen from its other end, along −d,
    /// has the same family (checked).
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
        let per_node = matches!(lattice.shape, Shape::Block { periodic, .. } if periodic[0]);
        Self::build_runs(
            lattice,
            horizon_m,
            partial_volume,
            &mut classify,
            progress,
            per_node,
        )
    }

    /// [`BondSet::build_with`]; `per_node` finds each row's runs node by node (needed where x wraps
    /// around, a periodic block) instead of as one interval (every other body; the same runs).
    fn build_runs(
        lattice: &Lattice,
        horizon_m: f64,
        partial_volume: PartialVolume,
        classify: &mut impl FnMut(usize, [i32; 3]) -> Option<BondFamily>,
        progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
        per_node: bool,
    ) -> Result<BondSet, BondError> {
        let stencils = stencils(lattice.spacing_m, horizon_m, partial_volume);
        let reach = stencils.iter().map(|s| s.d[1]).max().unwrap_or(0).max(1);
        let mut families: Vec<BondFamily> = Vec::new();
        let mut runs = Vec::new();
        let mut initial_count = vec![0u32; lattice.len()];
        let mut bond = 0u32;
        // Slab boundaries: (first row, first run, first bond) of each slab.
        let mut slabs: Vec<(usize, u32, u32)> = Vec::new();
        let mut slab_j = i32::MIN;
        for (r, row) in lattice.rows.iter().enumerate() {
            if r % 256 == 0 && progress(r as f64 / lattice.rows.len() as f64).is_break() {
                return Err(BondError::Cancelled);
            }
            if slabs.is_empty() || (row.j - slab_j >= reach && lattice.rows[r - 1].j != row.j) {
                slabs.push((r, runs.len() as u32, bond));
                slab_j = row.j;
            }
            for (m, st) in stencils.iter().enumerate() {
                if !st.is_forward() {
                    continue;
                }
                let [di, dj, dk] = st.d;
                let Some(other) = lattice.row_at(row.j + dj, row.k + dk) else {
                    continue;
                };
                let Some(family) = classify(row.k as usize, st.d) else {
                    continue;
                };
                if classify(other.k as usize, [-di, -dj, -dk]) != Some(family) {
                    return Err(BondError::Asymmetric {
                        layer: row.k as usize,
                        d: st.d,
                    });
                }
                let family = match families.iter().position(|f| *f == family) {
                    Some(f) => f,
                    None => {
                        families.push(family);
                        families.len() - 1
                    }
                };
                let family = u8::try_from(family).map_err(|_| BondError::TooManyFamilies)?;
                let run = Run {
                    node: 0,
                    nbr: 0,
                    len: 0,
                    bond,
                    stencil: m as u16,
                    family,
                    wrap: [0; 3],
                };
                let before = runs.len();
                if per_node {
                    row_runs_per_node(lattice, row, st.d, run, &mut runs);
                } else {
                    row_run_by_interval(lattice, row, other, st.d, run, &mut runs);
                }
                for r in &runs[before..] {
                    for t in 0..r.len {
                        initial_count[(r.node + t) as usize] += 1;
                        initial_count[(r.nbr + t) as usize] += 1;
                    }
                    bond += r.len;
                }
            }
        }
        let groups = slab_groups(lattice, &slabs, &runs, bond);
        let n_colours = groups
            .iter()
            .map(|g| g.colour as usize + 1)
            .max()
            .unwrap_or(0);
        let colours = (0..n_colours)
            .map(|c| {
                (0..groups.len() as u32)
                    .filter(|&g| groups[g as usize].colour as usize == c)
                    .collect()
            })
            .collect();
        Ok(BondSet {
            stencils,
            families,
            runs,
            groups,
            colours,
            initial_count,
            pairs: bond as usize,
            directed: 2 * bond as usize,
        })
    }

    /// Number of bonds counted once (half the directed bonds).
    pub fn undirected(&self) -> usize {
        self.pairs
    }

    /// Directed bonds (twice [`BondSet::undirected`]): the unit of the performance figures.
    pub fn directed(&self) -> usize {
        self.directed
    }

    /// Every offset inside the horizon (both directions); runs use the forward ones.
    pub fn stencils(&self) -> &[Stencil] {
        &self.stencils
    }

    /// The distinct bond families; a run's `family` indexes this.
    pub fn families(&self) -> &[BondFamily] {
        &self.families
    }

    /// The bonds as runs, in node order.
    pub fn runs(&self) -> &[Run] {
        &self.runs
    }

    /// Bonds per node at t = 0 (the denominator of the damage, Eq. 8).
    pub fn initial_count(&self) -> &[u32] {
        &self.initial_count
    }

    /// Heap bytes held by the bond set: runs, slabs, colours, stencils, families and the per-node
    /// initial bond counts (the per-bond intact flags live in the simulation state).
    pub fn heap_bytes(&self) -> usize {
        use std::mem::size_of_val;
        size_of_val(&self.runs[..])
            + size_of_val(&self.groups[..])
            + self
                .colours
                .iter()
                .map(|c| size_of_val(&c[..]))
                .sum::<usize>()
            + size_of_val(&self.stencils[..])
            + size_of_val(&self.families[..])
            + size_of_val(&self.initial_count[..])
    }

    /// Bytes held per bond by the bond set and the per-bond state (runs and the intact byte).
    pub fn bytes_per_bond(&self) -> f64 {
        let runs = self.runs.len() * std::mem::size_of::<Run>();
        (runs + self.pairs) as f64 / self.pairs.max(1) as f64
    }
}

/// The runs of `row` along offset `d` (template `run`: stencil, family, first bond), node by node:
/// consecutive nodes whose neighbours are consecutive (and in the same periodic image) share a run.
fn row_runs_per_node(lattice: &Lattice, row: &Row, d: [i32; 3], run: Run, runs: &mut Vec<Run>) {
    let [di, dj, dk] = d;
    let mut open: Option<Run> = None;
    let mut bond = run.bond;
    for i in row.i_min..=row.i_max {
        let node = row.first + (i - row.i_min) as u32;
        let Some(nbr) = lattice.node_at(i + di, row.j + dj, row.k + dk) else {
            runs.extend(open.take());
            continue;
        };
        let nbr = nbr as u32;
        let wrap = lattice.wrap_counts([i + di, row.j + dj, row.k + dk]);
        match open.as_mut() {
            Some(r) if r.node + r.len == node && r.nbr + r.len == nbr && r.wrap == wrap => {
                r.len += 1
            }
            _ => {
                runs.extend(open.take());
                open = Some(Run {
                    node,
                    nbr,
                    len: 1,
                    bond,
                    wrap,
                    ..run
                });
            }
        }
        bond += 1;
    }
    runs.extend(open.take());
}

/// The run of `row` along offset `d` into row `other` (the row at (j + dj, k + dk)) where x does not
/// wrap: the nodes i with i + di inside `other`'s range, one interval, so at most one run.
fn row_run_by_interval(
    lattice: &Lattice,
    row: &Row,
    other: &Row,
    d: [i32; 3],
    run: Run,
    runs: &mut Vec<Run>,
) {
    let [di, dj, dk] = d;
    let lo = row.i_min.max(other.i_min - di);
    let hi = row.i_max.min(other.i_max - di);
    if lo > hi {
        return;
    }
    runs.push(Run {
        node: row.first + (lo - row.i_min) as u32,
        nbr: other.first + (lo + di - other.i_min) as u32,
        len: (hi - lo + 1) as u32,
        wrap: lattice.wrap_counts([lo + di, row.j + dj, row.k + dk]),
        ..run
    });
}

/// Close the slabs: node, run and bond ranges, write ranges and the greedy colouring.
fn slab_groups(
    lattice: &Lattice,
    slabs: &[(usize, u32, u32)],
    runs: &[Run],
    bonds: u32,
) -> Vec<Group> {
    let mut groups: Vec<Group> = Vec::with_capacity(slabs.len());
    for (s, &(row, run0, bond0)) in slabs.iter().enumerate() {
        let (run1, bond1, node1) = match slabs.get(s + 1) {
            Some(&(next_row, r, b)) => (r, b, lattice.rows[next_row].first),
            None => (runs.len() as u32, bonds, lattice.len() as u32),
        };
        let node0 = lattice.rows[row].first;
        let mut writes = (node0, node1);
        for r in &runs[run0 as usize..run1 as usize] {
            writes.0 = writes.0.min(r.nbr);
            writes.1 = writes.1.max(r.nbr + r.len);
        }
        let overlaps = |g: &Group| g.writes.0 < writes.1 && writes.0 < g.writes.1;
        let colour = (0u8..)
            .find(|&c| !groups.iter().any(|g| g.colour == c && overlaps(g)))
            .expect("fewer than 256 colours");
        groups.push(Group {
            nodes: (node0, node1),
            runs: (run0, run1),
            bonds: (bond0, bond1),
            writes,
            colour,
        });
    }
    groups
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
                let xi = Vector3::new(f64::from(di) * a, f64::from(dj) * a, f64::from(dk) * a);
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
        // docs/MODEL.md [D8]: ν = (δ + a/2 − ‖ξ‖)/a: 0.5002 at ‖ξ‖ = 3a for δ = 0.0015001, a = 0.0005.
        // At √8·a the formula gives (0.0017501 − √8·0.0005)/0.0005 = 0.671773 (an earlier
        // specification quoted 0.6723, which this formula does not give; docs/MODEL.md §10).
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
        let lat = Lattice::build(&crate::config::resolve_geometry(g.clone()));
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
        // Every bond once, from its smaller end; both directions together are the brute-force set.
        let pairs: Vec<(u32, u32)> = b
            .runs
            .iter()
            .flat_map(|r| (0..r.len).map(move |t| (r.node + t, r.nbr + t)))
            .collect();
        assert!(pairs.iter().all(|(i, j)| i < j));
        let mut from_runs: Vec<(u32, u32)> =
            pairs.iter().flat_map(|&(i, j)| [(i, j), (j, i)]).collect();
        from_runs.sort_unstable();
        brute.sort_unstable();
        assert_eq!(from_runs, brute);
        assert_eq!(b.directed, brute.len());
        assert_eq!(b.pairs, pairs.len());
        let last = b.groups.last().unwrap();
        assert_eq!(last.nodes.1 as usize, lat.len());
        assert_eq!(last.bonds.1 as usize, b.pairs);
    }

    #[test]
    fn interval_runs_are_the_per_node_runs() {
        // The fast path (one interval per row and offset) builds the same bonds in the same order as
        // the node-by-node search, on the paper plate with layer-dependent families and on a block
        // periodic in y and z (x not periodic: the fast path's domain).
        // Symmetric in the bond's two ends: in-layer families depend on the layer, interlayer ones not.
        let layered = |layer: usize, d: [i32; 3]| {
            let base = if d[2] == 0 { layer as f64 } else { 100.0 };
            (d[2].abs() <= 1).then_some(BondFamily {
                kind: FamilyKind::Matrix,
                micromodulus: 1.0 + base + f64::from(d[0].abs()),
                critical_stretch: 1.0,
            })
        };
        let block = GeometrySpec {
            kind: crate::config::GeometryKind::Block,
            lx_m: 0.004,
            ly_m: 0.006,
            lz_m: 0.002,
            periodic: [false, true, true],
            ..GeometrySpec::default()
        };
        for g in [GeometrySpec::default(), block] {
            let lat = Lattice::build(&crate::config::resolve_geometry(g.clone()));
            let build = |per_node| {
                let mut classify = layered;
                BondSet::build_runs(
                    &lat,
                    0.0015,
                    PartialVolume::Lammps,
                    &mut classify,
                    &mut |_| ControlFlow::Continue(()),
                    per_node,
                )
                .unwrap()
            };
            let (fast, slow) = (build(false), build(true));
            assert_eq!(fast.runs, slow.runs);
            assert_eq!(fast.families, slow.families);
            assert_eq!(fast.groups, slow.groups);
            assert_eq!(fast.colours, slow.colours);
            assert_eq!(fast.initial_count, slow.initial_count);
            assert_eq!(fast.pairs, slow.pairs);
            assert!(fast.families.len() > 1 && fast.pairs > 0);
        }
    }

    #[test]
    fn slabs_of_one_colour_write_disjoint_nodes() {
        // The paper plate (81 rows in y, reach 3 spacings): slabs of 3 j-values, two colours.
        let lat = Lattice::build(&crate::config::resolve_geometry(GeometrySpec::default()));
        let b = BondSet::build(&lat, 0.0015, PartialVolume::None, |_, _| Some(iso())).unwrap();
        assert_eq!(b.groups.len(), 27);
        assert_eq!(b.colours.len(), 2);
        for g in &b.groups {
            for r in &b.runs[g.runs.0 as usize..g.runs.1 as usize] {
                assert!(g.nodes.0 <= r.node && r.node + r.len <= g.nodes.1);
                assert!(g.writes.0 <= r.nbr && r.nbr + r.len <= g.writes.1);
            }
        }
        for colour in &b.colours {
            for (x, &p) in colour.iter().enumerate() {
                for &q in &colour[x + 1..] {
                    let (p, q) = (b.groups[p as usize].writes, b.groups[q as usize].writes);
                    assert!(p.1 <= q.0 || q.1 <= p.0, "{p:?} and {q:?} overlap");
                }
            }
        }
    }

    #[test]
    fn periodic_blocks_colour_the_wrapping_slabs_apart() {
        let g = GeometrySpec {
            kind: crate::config::GeometryKind::Block,
            lx_m: 0.004,
            ly_m: 0.006,
            lz_m: 0.002,
            periodic: [true, true, false],
            ..GeometrySpec::default()
        };
        let lat = Lattice::build(&crate::config::resolve_geometry(g.clone()));
        let b = BondSet::build(&lat, 0.0015, PartialVolume::None, |_, _| Some(iso())).unwrap();
        // The last slab's bonds wrap to j = 0: it cannot share a colour with the first.
        let (first, last) = (b.groups[0], *b.groups.last().unwrap());
        assert!(first.colour != last.colour);
        let total: u32 = b.initial_count.iter().sum();
        assert_eq!(total as usize, b.directed);
    }
}
