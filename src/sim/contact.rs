//! Short-range repulsion between nodes (docs/MODEL.md §5 [D11], the LAMMPS peri form): any two nodes closer
//! than d_ij = min(0.9‖X_i − X_j‖, 1.35a) push apart with force density 15·c_S·(d_ij − r)/δ · V_j.
//!
//! Candidate pairs come from a Verlet list built with a counting-sort cell list. Every node has a binned
//! position (where it stood when its list was last made); a pair is listed when its binned distance is
//! below its own d_ij + skin (a per-pair cut, not one global cut), and no node strays more than half the
//! skin from its binned position, so no unlisted pair can be closer than its d_ij. When one node passes
//! half the skin the list is *updated*, not rebuilt: the nodes that moved more than [`REBIN_FRACTION`] of
//! it get new binned positions and new lists, and the other nodes' lists only drop or gain those nodes.
//! Each node lists its own candidates in ascending order, so the force sum has a fixed order.
//!
//! **Quiet nodes.** Most candidates are bonds, and a bond intact at the start of the evaluation cannot be in
//! contact while its stretch is above −0.1 (r < d_ij ≤ 0.9‖ξ‖ means s < −0.1). The bond kernel already
//! finds every node's minimum stretch over those bonds. Each node's *open* list holds its candidates that
//! were not intact bonds when its list was made (not bonds at all, or bonds broken by then; empty in an
//! undamaged isotropic plate), and the list remembers the node's intact-bond count of that moment. A node
//! none of whose bonds broke since and whose minimum stretch is at least [`QUIET_STRETCH`] is *quiet*,
//! and its force sum visits only its open list: every candidate left out is a bond intact at the start
//! of the evaluation, so the terms skipped are exactly the ones that would have added nothing, and the
//! others are added in the same ascending order; the force is bit-identical to visiting every
//! candidate. An update re-classifies the lists of the nodes that lost a bond since theirs was made, so
//! that a damaged plate (half its nodes with a broken bond after perforation) stays mostly quiet.

use std::ops::ControlFlow;

use rayon::prelude::*;

use crate::model::bonds::BondSet;
use crate::model::Body;

/// Skin of the Verlet list, in lattice spacings (chosen by measurement, see README's performance section).
pub const SKIN_SPACINGS: f64 = 0.8;
/// Cap of the contact distance, in lattice spacings.
pub const CAP_SPACINGS: f64 = 1.35;
/// At an update, nodes that moved more than this fraction of half the skin are re-binned (not only the
/// ones past half the skin), so that the next update is not due at once (chosen by measurement).
pub const REBIN_FRACTION: f64 = 0.5;
/// A node whose minimum stretch over its intact bonds is at least this cannot touch any of the neighbours
/// it is still bonded to: contact needs s < −0.1 (d_ij ≤ 0.9‖ξ‖); the 1e-4 of slack covers the round-off
/// between the kernel's stretch and the contact's distance test many times over.
pub const QUIET_STRETCH: f64 = -0.0999;

/// Nodes per chunk of the candidate list: a chunk is rebuilt as a whole when one of its nodes needs a
/// new list, and chunks are the parallel tasks of a build.
const CHUNK: usize = 256;

/// Chunks built between two calls of the first build's progress hook (64 × 256 = 16,384 nodes).
const BUILD_BATCH: usize = 64;

/// Candidate pairs for the short-range contact, kept per chunk of [`CHUNK`] consecutive nodes.
///
/// Each node has a *binned* position b_i (where it stood when its list was last made). Invariant: every
/// pair with ‖b_i − b_j‖ < d_ij + skin is in both nodes' lists, and no node is more than half the skin from
/// b_i; so an unlisted pair is at least d_ij apart. Lists may hold extra pairs (they are tested exactly).
#[derive(Debug, Clone, Default)]
pub struct NeighbourList {
    chunks: Vec<ChunkLists>,
    /// Binned positions b_i (m).
    built_at: [Vec<f64>; 3],
    /// Each node's intact directed bonds when its list was made (its open list is exact while the
    /// node still has them all).
    listed_intact: Vec<u32>,
    /// The broken bonds, for the open lists.
    broken: Broken,
    /// Updates so far (the first build included).
    pub builds: u64,
    /// Nodes re-binned so far, over all updates (the first build counts every node).
    pub rebinned: u64,
}

/// A candidate pair seen from one node: the other node, d_ij, and whether the two are bonded (intact
/// or broken) in the lattice.
#[derive(Debug, Clone, Copy)]
struct Cand {
    j: u32,
    d: f64,
    bond: bool,
}

/// What a list needs of the body besides positions: reference positions, lattice coordinates, which
/// pairs are bonds, and which bonds are intact now (for the open lists of damaged nodes).
pub struct Topology<'a> {
    /// Reference positions X (m), for d_ij.
    pub x0: &'a [[f64; 3]],
    /// Lattice coordinates of every node.
    pub ijk: &'a [[i32; 3]],
    /// Which lattice pairs are bonds.
    pub table: &'a BondTable,
    /// The bond runs (to find the ends of broken bonds).
    pub bonds: &'a BondSet,
    /// Intact flag per bond (`State::intact`).
    pub intact: &'a [u8],
    /// Intact directed bonds per node (`State::intact_count`).
    pub intact_count: &'a [u32],
}

/// The bonds broken so far, per node: their other ends, ascending. Kept up to date at each list update
/// from the intact flags: only the runs whose flags changed since the last update are walked (bonds
/// break for good, so a flag only goes from 1 to 0).
#[derive(Debug, Clone, Default)]
struct Broken {
    /// The intact flags at the last update.
    seen: Vec<u8>,
    /// Other ends of each node's broken bonds, ascending.
    partners: Vec<Vec<u32>>,
}

impl Broken {
    /// Take in the bonds broken since the last call.
    fn sync(&mut self, topo: &Topology) {
        if self.partners.len() != topo.intact_count.len() || self.seen.len() != topo.intact.len() {
            self.partners = vec![Vec::new(); topo.intact_count.len()];
            self.seen = vec![1; topo.intact.len()];
        }
        if topo.intact == &self.seen[..] {
            return;
        }
        for run in &topo.bonds.runs {
            let (b, len) = (run.bond as usize, run.len as usize);
            let (now, seen) = (&topo.intact[b..b + len], &mut self.seen[b..b + len]);
            if now == seen {
                continue;
            }
            for t in 0..len {
                if now[t] != seen[t] {
                    debug_assert_eq!(now[t], 0, "a broken bond cannot heal");
                    seen[t] = now[t];
                    let (i, j) = (run.node + t as u32, run.nbr + t as u32);
                    for (x, y) in [(i, j), (j, i)] {
                        let list = &mut self.partners[x as usize];
                        let at = list.partition_point(|&p| p < y);
                        list.insert(at, y);
                    }
                }
            }
        }
    }

    /// The other ends of node `i`'s broken bonds, ascending.
    fn of_node(&self, i: usize) -> &[u32] {
        self.partners.get(i).map_or(&[], |v| &v[..])
    }

    /// Heap bytes (the memory report).
    fn heap_bytes(&self) -> usize {
        self.seen.len()
            + self.partners.len() * std::mem::size_of::<Vec<u32>>()
            + self
                .partners
                .iter()
                .map(|v| 4 * v.capacity())
                .sum::<usize>()
    }
}

/// Which of one node's candidates (visited ascending) are open: not bonds, or bonds among its broken ones.
struct OpenTest<'a> {
    /// Other ends of the node's broken bonds, ascending.
    broken: &'a [u32],
    /// First entry of `broken` not below the candidates seen so far.
    at: usize,
}

impl OpenTest<'_> {
    #[inline]
    fn is_open(&mut self, c: Cand) -> bool {
        if !c.bond {
            return true;
        }
        while self.broken.get(self.at).is_some_and(|&b| b < c.j) {
            self.at += 1;
        }
        self.broken.get(self.at) == Some(&c.j)
    }
}

/// One chunk's lists: per node its candidates and, separately, the open ones (not intact bonds when
/// the list was made).
#[derive(Debug, Clone, Default)]
struct ChunkLists {
    /// CSR offsets per node of the chunk (chunk-local).
    offsets: Vec<u32>,
    /// Candidate neighbours, ascending per node.
    nbr: Vec<u32>,
    /// d_ij of each candidate (m).
    reach: Vec<f64>,
    /// Whether each candidate is a lattice bond (intact or broken).
    bond: Vec<bool>,
    /// CSR offsets per node of the open candidates (visited for quiet nodes).
    open_offsets: Vec<u32>,
    /// Open candidates, ascending per node.
    open_nbr: Vec<u32>,
    /// d_ij of each open candidate (m).
    open_reach: Vec<f64>,
}

impl ChunkLists {
    /// Empty lists for `nodes` nodes with room for `cands` candidates and `open` open ones.
    fn with_capacity(nodes: usize, cands: usize, open: usize) -> ChunkLists {
        let mut c = ChunkLists {
            offsets: Vec::with_capacity(nodes + 1),
            nbr: Vec::with_capacity(cands),
            reach: Vec::with_capacity(cands),
            bond: Vec::with_capacity(cands),
            open_offsets: Vec::with_capacity(nodes + 1),
            open_nbr: Vec::with_capacity(open),
            open_reach: Vec::with_capacity(open),
        };
        c.offsets.push(0);
        c.open_offsets.push(0);
        c
    }

    /// Append a copy of local node `t`'s lists from `old`.
    fn copy_node(&mut self, old: &ChunkLists, t: usize) {
        let (lo, hi) = (old.offsets[t] as usize, old.offsets[t + 1] as usize);
        self.nbr.extend_from_slice(&old.nbr[lo..hi]);
        self.reach.extend_from_slice(&old.reach[lo..hi]);
        self.bond.extend_from_slice(&old.bond[lo..hi]);
        let (lo, hi) = (
            old.open_offsets[t] as usize,
            old.open_offsets[t + 1] as usize,
        );
        self.open_nbr.extend_from_slice(&old.open_nbr[lo..hi]);
        self.open_reach.extend_from_slice(&old.open_reach[lo..hi]);
        self.close_node();
    }

    /// Append a node's list (ascending); `broken` are the other ends of its broken bonds (ascending).
    fn push_node(&mut self, cands: &[Cand], broken: &[u32]) {
        let mut open = OpenTest { broken, at: 0 };
        for &c in cands {
            self.push(c, open.is_open(c));
        }
        self.close_node();
    }

    /// Append local node `t`'s list from `old` without the nodes `gone`, merged with `add` (ascending,
    /// none of them in the old list); `broken` as in [`ChunkLists::push_node`].
    fn push_merged(
        &mut self,
        old: &ChunkLists,
        t: usize,
        gone: impl Fn(u32) -> bool,
        add: &[Cand],
        broken: &[u32],
    ) {
        let mut open = OpenTest { broken, at: 0 };
        let mut a = 0;
        for k in old.offsets[t] as usize..old.offsets[t + 1] as usize {
            let j = old.nbr[k];
            if gone(j) {
                continue;
            }
            while let Some(&c) = add.get(a).filter(|c| c.j < j) {
                self.push(c, open.is_open(c));
                a += 1;
            }
            let c = Cand {
                j,
                d: old.reach[k],
                bond: old.bond[k],
            };
            self.push(c, open.is_open(c));
        }
        for &c in &add[a..] {
            self.push(c, open.is_open(c));
        }
        self.close_node();
    }

    /// Append one candidate of the node being listed, and to the open list when `open`.
    #[inline]
    fn push(&mut self, c: Cand, open: bool) {
        self.nbr.push(c.j);
        self.reach.push(c.d);
        self.bond.push(c.bond);
        if open {
            self.open_nbr.push(c.j);
            self.open_reach.push(c.d);
        }
    }

    fn close_node(&mut self) {
        self.offsets.push(self.nbr.len() as u32);
        self.open_offsets.push(self.open_nbr.len() as u32);
    }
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
    /// Verlet skin (m).
    pub fn skin(&self) -> f64 {
        SKIN_SPACINGS * self.spacing_m
    }

    /// Search radius of a build, the largest d_ij plus the skin: 1.35a + skin (m).
    pub fn cutoff(&self) -> f64 {
        (CAP_SPACINGS + SKIN_SPACINGS) * self.spacing_m
    }

    /// Squared displacement since the last build that triggers a rebuild: (skin/2)².
    pub fn rebuild_sq(&self) -> f64 {
        (0.5 * SKIN_SPACINGS * self.spacing_m).powi(2)
    }
}

/// Which lattice pairs are bonds: the family of a bond depends only on the layer of its node and its
/// lattice offset (`model::bonds::BondSet::build`), so a table (layer, offset) → bonded, read off the
/// runs, tells for any two nodes whether they are bonded without a periodic image.
#[derive(Debug, Clone)]
pub struct BondTable {
    /// Largest |offset| component of a stencil.
    reach: i32,
    /// Stencil index of each offset in the cube [−reach, reach]³, `u16::MAX` outside the horizon.
    index: Vec<u16>,
    /// Stencils per layer row of `bonded`.
    stencils: usize,
    /// `bonded[layer · stencils + m]`: a node of `layer` is bonded along stencil m wherever that
    /// neighbour exists.
    bonded: Vec<bool>,
}

impl BondTable {
    /// Read the table off a body's runs.
    pub fn of(body: &Body) -> BondTable {
        let b = &body.bonds;
        let reach = b
            .stencils
            .iter()
            .flat_map(|s| s.d)
            .map(i32::abs)
            .max()
            .unwrap_or(0);
        let side = (2 * reach + 1) as usize;
        let mut table = BondTable {
            reach,
            index: vec![u16::MAX; side * side * side],
            stencils: b.stencils.len(),
            bonded: Vec::new(),
        };
        for (m, s) in b.stencils.iter().enumerate() {
            let slot = table.slot(s.d).expect("stencil inside its own reach");
            table.index[slot] = m as u16;
        }
        let ijk = &body.lattice.ijk;
        // Layers k = 0, 1, … (both lattice builders start at 0).
        let layers = ijk
            .iter()
            .map(|p| p[2].max(0) as usize + 1)
            .max()
            .unwrap_or(1);
        table.bonded = vec![false; layers * table.stencils];
        for run in &b.runs {
            let d = b.stencils[run.stencil as usize].d;
            let back = table.stencil_of([-d[0], -d[1], -d[2]]);
            let (ki, kj) = (ijk[run.node as usize][2], ijk[run.nbr as usize][2]);
            table.bonded[ki as usize * table.stencils + run.stencil as usize] = true;
            if let Some(back) = back {
                table.bonded[kj as usize * table.stencils + back] = true;
            }
        }
        table
    }

    fn slot(&self, d: [i32; 3]) -> Option<usize> {
        let r = self.reach;
        if d.iter().any(|c| c.abs() > r) {
            return None;
        }
        let side = (2 * r + 1) as usize;
        let [x, y, z] = d.map(|c| (c + r) as usize);
        Some((z * side + y) * side + x)
    }

    fn stencil_of(&self, d: [i32; 3]) -> Option<usize> {
        let m = self.index[self.slot(d)?];
        (m != u16::MAX).then_some(m as usize)
    }

    /// True when nodes with lattice coordinates `i` and `j` are bonded directly (no periodic image).
    pub fn is_bond(&self, i: [i32; 3], j: [i32; 3]) -> bool {
        let d = [j[0] - i[0], j[1] - i[1], j[2] - i[2]];
        self.stencil_of(d).is_some_and(|m| {
            self.bonded
                .get(i[2] as usize * self.stencils + m)
                .copied()
                .unwrap_or(false)
        })
    }
}

impl NeighbourList {
    /// Make every node's list from the current positions `pos` (the first build), given the body's
    /// topology and intact bonds `topo`.
    pub fn build(&mut self, params: &ContactParams, pos: [&[f64]; 3], topo: &Topology) {
        let mut go_on = |_| ControlFlow::Continue(());
        self.build_with(params, pos, topo, &mut go_on);
    }

    /// [`NeighbourList::build`] with a progress hook (the fraction of nodes listed), called between
    /// batches of chunks so that a stop request acts during the setup of a large plate; `None` when
    /// the hook returned `Break` (the list is then empty). The lists do not depend on the batches.
    pub fn build_with(
        &mut self,
        params: &ContactParams,
        pos: [&[f64]; 3],
        topo: &Topology,
        progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
    ) -> Option<()> {
        *self = NeighbourList::default();
        let n = topo.x0.len();
        let n_chunks = n.div_ceil(CHUNK);
        self.built_at = std::array::from_fn(|c| pos[c].to_vec());
        self.broken.sync(topo);
        let broken = &self.broken;
        let b = as_slices(&self.built_at);
        let grid = CellGrid::new(b, params.cutoff());
        let search = Search::new(&grid, b, params, topo);
        let mut chunks = Vec::with_capacity(n_chunks);
        let mut start = 0;
        while start < n_chunks {
            if progress(start as f64 / n_chunks.max(1) as f64).is_break() {
                *self = NeighbourList::default();
                return None;
            }
            let end = (start + BUILD_BATCH).min(n_chunks);
            chunks.par_extend((start..end).into_par_iter().map(|c| {
                let nodes = c * CHUNK..((c + 1) * CHUNK).min(n);
                let mut out = ChunkLists::with_capacity(nodes.len(), nodes.len() * 48, 0);
                let (mut found, mut cands) = (Vec::with_capacity(64), Vec::with_capacity(64));
                for i in nodes {
                    search.list(i, &mut found, &mut cands);
                    out.push_node(&cands, broken.of_node(i));
                }
                out
            }));
            start = end;
        }
        self.chunks = chunks;
        self.listed_intact = topo.intact_count.to_vec();
        self.builds = 1;
        self.rebinned = n as u64;
        Some(())
    }

    /// Called when some node has moved more than half the skin from its binned position: re-bin every
    /// node that moved more than [`REBIN_FRACTION`] of half the skin, and make new lists for them and
    /// for every node within the search radius of their new positions (all other lists stay valid);
    /// the nodes that lost a bond since their list was made get their open lists anew.
    pub fn update(&mut self, params: &ContactParams, pos: [&[f64]; 3], topo: &Topology) {
        let limit = REBIN_FRACTION * REBIN_FRACTION * params.rebuild_sq();
        let b = &self.built_at;
        let moved = (0..topo.x0.len())
            .filter(|&i| (0..3).map(|c| (pos[c][i] - b[c][i]).powi(2)).sum::<f64>() > limit)
            .map(|i| i as u32)
            .collect();
        self.refresh(params, pos, topo, moved);
    }

    /// Each node's intact directed bonds when its list was made: a node with fewer now may have
    /// broken bonds missing from its open list, and is not quiet.
    pub fn listed_intact(&self) -> &[u32] {
        &self.listed_intact
    }

    /// Forget which bonds the open lists were made with (the caller may have changed the intact flags
    /// by hand): no node is quiet until the next update makes every open list anew from the flags.
    pub fn forget_open_lists(&mut self) {
        self.listed_intact.fill(u32::MAX);
        self.broken = Broken::default();
    }

    /// True after [`NeighbourList::forget_open_lists`] until the next update.
    pub fn open_lists_forgotten(&self) -> bool {
        self.listed_intact.first() == Some(&u32::MAX)
    }

    /// Re-bin the nodes `moved` (on a list never built: build it) and make their lists anew from a search
    /// around their new binned positions; then, in every other node's list, drop the moved nodes and
    /// insert those whose new list holds it (the pair relation is symmetric). Chunks are remade in
    /// parallel, each its own, and only those with a changed node; the lists do not depend on the thread
    /// count.
    fn refresh(
        &mut self,
        params: &ContactParams,
        pos: [&[f64]; 3],
        topo: &Topology,
        moved: Vec<u32>,
    ) {
        let n = topo.x0.len();
        if self.built_at[0].len() != n || self.chunks.is_empty() {
            let (builds, rebinned) = (self.builds, self.rebinned);
            self.build(params, pos, topo);
            self.builds += builds;
            self.rebinned += rebinned;
            return;
        }
        for &i in &moved {
            for c in 0..3 {
                self.built_at[c][i as usize] = pos[c][i as usize];
            }
        }
        let b = as_slices(&self.built_at);
        let grid = CellGrid::new(b, params.cutoff());
        let search = Search::new(&grid, b, params, topo);
        self.broken.sync(topo);
        let broken = &self.broken;
        let fresh_of =
            |i: usize, found: &mut Vec<(u32, f64)>, out: &mut Vec<Cand>| search.list(i, found, out);
        let old = std::mem::take(&mut self.chunks);
        let n_chunks = n.div_ceil(CHUNK);
        // New lists of the moved nodes, in node order.
        let fresh: Vec<Vec<Cand>> = moved
            .par_iter()
            .map_init(
                || Vec::with_capacity(64),
                |found, &i| {
                    let mut cands = Vec::with_capacity(32);
                    fresh_of(i as usize, found, &mut cands);
                    cands
                },
            )
            .collect();
        let plan = UpdatePlan::of(n, &moved, &fresh, &old, topo, &self.listed_intact);
        let remake = |c: usize| plan.remake(c, n, &old[c], &fresh, broken);
        let remade: Vec<Option<ChunkLists>> = (0..n_chunks).into_par_iter().map(remake).collect();
        self.chunks = remade
            .into_iter()
            .zip(old)
            .map(|(new, old)| new.unwrap_or(old))
            .collect();
        for (i, listed) in self.listed_intact.iter_mut().enumerate() {
            if plan.touched[i] || plan.relisted[i] {
                *listed = topo.intact_count[i];
            }
        }
        self.builds += 1;
        self.rebinned += moved.len() as u64;
    }

    /// The candidates of node `i` to visit: the open ones for a quiet node, else all.
    #[inline(always)]
    fn candidates(&self, i: usize, quiet: bool) -> (&[u32], &[f64]) {
        let ch = &self.chunks[i / CHUNK];
        let t = i % CHUNK;
        if quiet {
            let (lo, hi) = (ch.open_offsets[t] as usize, ch.open_offsets[t + 1] as usize);
            (&ch.open_nbr[lo..hi], &ch.open_reach[lo..hi])
        } else {
            let (lo, hi) = (ch.offsets[t] as usize, ch.offsets[t + 1] as usize);
            (&ch.nbr[lo..hi], &ch.reach[lo..hi])
        }
    }

    /// Heap bytes of the lists and the binned positions (the memory report of `bench --json`).
    pub fn heap_bytes(&self) -> usize {
        use std::mem::size_of_val;
        let chunks: usize = self
            .chunks
            .iter()
            .map(|c| {
                size_of_val(&c.offsets[..])
                    + size_of_val(&c.nbr[..])
                    + size_of_val(&c.reach[..])
                    + size_of_val(&c.bond[..])
                    + size_of_val(&c.open_offsets[..])
                    + size_of_val(&c.open_nbr[..])
                    + size_of_val(&c.open_reach[..])
            })
            .sum();
        chunks
            + size_of_val(&self.listed_intact[..])
            + self.broken.heap_bytes()
            + self
                .built_at
                .iter()
                .map(|v| size_of_val(&v[..]))
                .sum::<usize>()
    }

    /// Candidates listed in all (each pair counted from both ends) and the open ones (not intact bonds
    /// when listed).
    pub fn len(&self) -> (usize, usize) {
        self.chunks
            .iter()
            .fold((0, 0), |(a, o), c| (a + c.nbr.len(), o + c.open_nbr.len()))
    }

    /// Add the contact force densities of nodes `start..start + f[0].len()` to `f`; `quiet[t]` marks
    /// node `start + t` quiet (see the module notes; all `false` visits every candidate).
    pub fn add_forces(
        &self,
        params: &ContactParams,
        pos: [&[f64]; 3],
        start: usize,
        quiet: &[bool],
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
            let (nbr, reach) = self.candidates(i, quiet[t]);
            if nbr.is_empty() {
                continue;
            }
            let (xi, yi, zi) = (pos[0][i], pos[1][i], pos[2][i]);
            for (&j, &d) in nbr.iter().zip(reach) {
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

    /// Elastic energy of the contact springs, ½·k·(d − r)²·V per pair (J), of node `node`'s pairs (each
    /// pair seen from both ends, so each end counts half). `quiet` as in [`NeighbourList::add_forces`]:
    /// a quiet node visits only its open candidates, which skips only terms that would be zero.
    pub fn energy(
        &self,
        params: &ContactParams,
        pos: [&[f64]; 3],
        volume: f64,
        node: usize,
        quiet: bool,
    ) -> f64 {
        let (nbr, reach) = self.candidates(node, quiet);
        let mut e = 0.0;
        for (&j, &d) in nbr.iter().zip(reach) {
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

/// How an update changes the lists of the nodes that did not move: which nodes are touched (their
/// list gains or may lose a moved node) and, per node, the pairs to insert.
struct UpdatePlan {
    /// Index of each node in `moved`, `u32::MAX` for the nodes that did not move.
    slot: Vec<u32>,
    /// Nodes whose list changes (the moved ones included).
    touched: Vec<bool>,
    /// Nodes that lost a bond since their list was made: their open lists are made anew.
    relisted: Vec<bool>,
    /// CSR offsets into `inserts` per node.
    ins_off: Vec<u32>,
    /// Pairs to insert, per node ascending in the moved node (a counting sort by node of the moved
    /// nodes' fresh candidates; ascending since `moved` is).
    inserts: Vec<Cand>,
}

impl UpdatePlan {
    /// The plan of an update that re-binned `moved` (ascending) with fresh lists `fresh`, over the
    /// old lists `old` of `n` nodes made when the nodes had `listed_intact` intact bonds.
    fn of(
        n: usize,
        moved: &[u32],
        fresh: &[Vec<Cand>],
        old: &[ChunkLists],
        topo: &Topology,
        listed_intact: &[u32],
    ) -> UpdatePlan {
        let mut slot = vec![u32::MAX; n];
        for (k, &i) in moved.iter().enumerate() {
            slot[i as usize] = k as u32;
        }
        let relisted = topo
            .intact_count
            .iter()
            .zip(listed_intact)
            .map(|(now, listed)| now != listed)
            .collect();
        let mut touched = vec![false; n];
        let mut ins_off = vec![0u32; n + 1];
        for (&i, cands) in moved.iter().zip(fresh) {
            touched[i as usize] = true;
            for c in cands.iter().filter(|c| slot[c.j as usize] == u32::MAX) {
                ins_off[c.j as usize + 1] += 1;
                touched[c.j as usize] = true;
            }
            let ch = &old[i as usize / CHUNK];
            let t = i as usize % CHUNK;
            for &j in &ch.nbr[ch.offsets[t] as usize..ch.offsets[t + 1] as usize] {
                touched[j as usize] = true;
            }
        }
        for k in 0..n {
            ins_off[k + 1] += ins_off[k];
        }
        let mut fill = ins_off.clone();
        let empty = Cand {
            j: 0,
            d: 0.0,
            bond: false,
        };
        let mut inserts = vec![empty; ins_off[n] as usize];
        for (&i, cands) in moved.iter().zip(fresh) {
            for c in cands.iter().filter(|c| slot[c.j as usize] == u32::MAX) {
                let k = &mut fill[c.j as usize];
                inserts[*k as usize] = Cand { j: i, ..*c };
                *k += 1;
            }
        }
        UpdatePlan {
            slot,
            touched,
            relisted,
            ins_off,
            inserts,
        }
    }

    /// Chunk `c`'s new lists (`None`: none of its nodes is touched or re-listed, keep `old`): a moved
    /// node takes its fresh list, a touched one its old list without the moved nodes merged with its
    /// inserts, a re-listed one its old list; all three get their open lists from the bonds `broken`
    /// now.
    fn remake(
        &self,
        c: usize,
        n: usize,
        old: &ChunkLists,
        fresh: &[Vec<Cand>],
        broken: &Broken,
    ) -> Option<ChunkLists> {
        let nodes = c * CHUNK..((c + 1) * CHUNK).min(n);
        if !nodes.clone().any(|i| self.touched[i] || self.relisted[i]) {
            return None;
        }
        // Room for the old lists and a tenth more (no reallocation in the common case).
        let room = |len: usize| len + len / 10 + 64;
        let mut out =
            ChunkLists::with_capacity(nodes.len(), room(old.nbr.len()), room(old.open_nbr.len()));
        for i in nodes {
            let t = i - c * CHUNK;
            if self.slot[i] != u32::MAX {
                out.push_node(&fresh[self.slot[i] as usize], broken.of_node(i));
                continue;
            }
            if !self.touched[i] {
                if self.relisted[i] {
                    // The same candidates, the open list made anew.
                    out.push_merged(old, t, |_| false, &[], broken.of_node(i));
                } else {
                    out.copy_node(old, t);
                }
                continue;
            }
            // Moved nodes leave (those still near come back from their new lists), and the two
            // ascending sequences merge into one.
            let gone = |j: u32| self.slot[j as usize] != u32::MAX;
            let add = &self.inserts[self.ins_off[i] as usize..self.ins_off[i + 1] as usize];
            out.push_merged(old, t, gone, add, broken.of_node(i));
        }
        Some(out)
    }
}

/// Three per-component arrays as slices.
fn as_slices(v: &[Vec<f64>; 3]) -> [&[f64]; 3] {
    [&v[0][..], &v[1][..], &v[2][..]]
}

/// What a fresh search for one node's list needs: the cell grid over the binned positions and the
/// pair data.
struct Search<'a> {
    grid: &'a CellGrid,
    binned: [&'a [f64]; 3],
    cut: f64,
    params: &'a ContactParams,
    x0: &'a [[f64; 3]],
    ijk: &'a [[i32; 3]],
    bonds: &'a BondTable,
}

impl<'a> Search<'a> {
    fn new(
        grid: &'a CellGrid,
        binned: [&'a [f64]; 3],
        params: &'a ContactParams,
        topo: &Topology<'a>,
    ) -> Search<'a> {
        Search {
            grid,
            binned,
            cut: params.cutoff(),
            params,
            x0: topo.x0,
            ijk: topo.ijk,
            bonds: topo.table,
        }
    }

    /// Node `i`'s candidates, ascending in the neighbour, into `out` (`found` is scratch).
    fn list(&self, i: usize, found: &mut Vec<(u32, f64)>, out: &mut Vec<Cand>) {
        found.clear();
        near(self.grid, self.binned, self.cut, i, |j, r2| {
            found.push((j, r2))
        });
        found.sort_unstable_by_key(|&(j, _)| j);
        candidates_of(out, self.params, found, i, self.x0, self.ijk, self.bonds);
    }
}

/// Node `i`'s candidates among `found` (nodes near its binned position, ascending, with squared
/// distances) into `out` (cleared first): the per-pair cut keeps a pair only if it is closer than its own
/// d_ij + skin, so only pairs that can come below d_ij before the next update are tested every step.
fn candidates_of(
    out: &mut Vec<Cand>,
    params: &ContactParams,
    found: &[(u32, f64)],
    i: usize,
    x0: &[[f64; 3]],
    ijk: &[[i32; 3]],
    bonds: &BondTable,
) {
    let cap = CAP_SPACINGS * params.spacing_m;
    // A hair more than the skin, so that round-off at the boundary can only add candidates.
    let skin = params.skin() * (1.0 + 1e-9);
    out.clear();
    for &(j, r2) in found {
        let ju = j as usize;
        let d0 = ((x0[ju][0] - x0[i][0]).powi(2)
            + (x0[ju][1] - x0[i][1]).powi(2)
            + (x0[ju][2] - x0[i][2]).powi(2))
        .sqrt();
        let d = (0.9 * d0).min(cap);
        if r2 < (d + skin) * (d + skin) {
            out.push(Cand {
                j,
                d,
                bond: bonds.is_bond(ijk[i], ijk[ju]),
            });
        }
    }
}

/// Visit every node j ≠ i closer than `cut` to node i (binned positions), with its squared distance.
#[inline]
fn near(grid: &CellGrid, pos: [&[f64]; 3], cut: f64, i: usize, visit: impl FnMut(u32, f64)) {
    let p = [pos[0][i], pos[1][i], pos[2][i]];
    grid.for_each_near(p, cut, i as u32, visit);
}

/// A dense cell grid over the nodes' bounding box, filled by counting sort; cells are numbered x
/// fastest, so the cells of one (y, z) row are contiguous and a search streams a row's nodes and
/// their positions (structure of arrays) in one slice.
struct CellGrid {
    lo: [f64; 3],
    size: f64,
    dims: [usize; 3],
    start: Vec<u32>,
    items: Vec<u32>,
    /// Position of each entry of `items`, per component.
    item_pos: [Vec<f64>; 3],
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
        // Cells half the cutoff wide (a search reads ±2 cells, as row slices pruned by their distance);
        // grow them if debris spread the box too far (keeps memory bounded).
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
            item_pos: std::array::from_fn(|_| vec![0.0; n]),
        };
        let cells: Vec<u32> = (0..n)
            .map(|i| grid.cell_of([pos[0][i], pos[1][i], pos[2][i]]) as u32)
            .collect();
        for &c in &cells {
            grid.start[c as usize + 1] += 1;
        }
        for c in 0..grid.start.len() - 1 {
            grid.start[c + 1] += grid.start[c];
        }
        let mut fill = grid.start.clone();
        for (i, &c) in cells.iter().enumerate() {
            let k = fill[c as usize] as usize;
            grid.items[k] = i as u32;
            for a in 0..3 {
                grid.item_pos[a][k] = pos[a][i];
            }
            fill[c as usize] += 1;
        }
        grid
    }

    /// Cell index along axis `a` of coordinate `x`, clamped to the grid.
    fn index(&self, a: usize, x: f64) -> usize {
        (((x - self.lo[a]) / self.size).floor().max(0.0) as usize).min(self.dims[a] - 1)
    }

    fn cell_of(&self, p: [f64; 3]) -> usize {
        let [x, y, z] = std::array::from_fn(|a| self.index(a, p[a]));
        (z * self.dims[1] + y) * self.dims[0] + x
    }

    /// Visit every node other than `skip` closer than `cut` to `p`, with its squared distance. Rows of
    /// cells (fixed y, z) farther than `cut` are skipped; within a row, only the cells spanning
    /// [p_x − cut, p_x + cut] are read, as one contiguous slice.
    fn for_each_near(&self, p: [f64; 3], cut: f64, skip: u32, mut visit: impl FnMut(u32, f64)) {
        let cut2 = cut * cut;
        // Distance from p to the slab of cell index k along axis a.
        let gap = |a: usize, k: usize| {
            let lo = self.lo[a] + k as f64 * self.size;
            (lo - p[a]).max(p[a] - (lo + self.size)).max(0.0)
        };
        let range = |a: usize| self.index(a, p[a] - cut)..=self.index(a, p[a] + cut);
        let (x_lo, x_hi) = (self.index(0, p[0] - cut), self.index(0, p[0] + cut));
        let [xs, ys, zs] = &self.item_pos;
        for z in range(2) {
            let gz = gap(2, z).powi(2);
            if gz >= cut2 {
                continue;
            }
            for y in range(1) {
                if gz + gap(1, y).powi(2) >= cut2 {
                    continue;
                }
                let row = (z * self.dims[1] + y) * self.dims[0];
                let (lo, hi) = (
                    self.start[row + x_lo] as usize,
                    self.start[row + x_hi + 1] as usize,
                );
                for k in lo..hi {
                    let d2 =
                        (xs[k] - p[0]).powi(2) + (ys[k] - p[1]).powi(2) + (zs[k] - p[2]).powi(2);
                    if d2 < cut2 && self.items[k] != skip {
                        visit(self.items[k], d2);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config;

    /// A small clamped plate (radius 3.5 mm, 0.5 mm lattice, δ = 3a) of the iso-60 or lam45-60 preset.
    fn body(preset: &str) -> Body {
        let set = ["geometry.radius_m=0.0035", "projectile.radius_m=0.001"].map(String::from);
        let scenario = config::load_sets(preset, &set).unwrap();
        Body::build(&scenario).unwrap()
    }

    fn params(body: &Body) -> ContactParams {
        ContactParams {
            spacing_m: body.lattice.spacing_m,
            stiffness: 1.0,
        }
    }

    /// The contact force of every node from all pairs, j ascending: what the list must reproduce.
    fn brute_force(body: &Body, p: &ContactParams, pos: [&[f64]; 3]) -> Vec<[f64; 3]> {
        let x0 = &body.lattice.position;
        let cap = CAP_SPACINGS * p.spacing_m;
        (0..x0.len())
            .map(|i| {
                let mut a = [0.0; 3];
                for j in (0..x0.len()).filter(|&j| j != i) {
                    let d0: f64 = (0..3).map(|c| (x0[j][c] - x0[i][c]).powi(2)).sum::<f64>();
                    let d = (0.9 * d0.sqrt()).min(cap);
                    let (dx, dy, dz) = (
                        pos[0][j] - pos[0][i],
                        pos[1][j] - pos[1][i],
                        pos[2][j] - pos[2][i],
                    );
                    let r2 = dx * dx + dy * dy + dz * dz;
                    if r2 < d * d {
                        let r = r2.sqrt();
                        let f = -p.stiffness * (d - r) / r;
                        a[0] += f * dx;
                        a[1] += f * dy;
                        a[2] += f * dz;
                    }
                }
                a
            })
            .collect()
    }

    /// Quiet nodes by their definition: every bonded pair's stretch at least `QUIET_STRETCH` (the
    /// bodies here have no broken bonds).
    fn quiet_of(body: &Body, pos: [&[f64]; 3]) -> Vec<bool> {
        let b = &body.bonds;
        let mut min = vec![f64::INFINITY; body.nodes()];
        for run in &b.runs {
            let st = &b.stencils[run.stencil as usize];
            for t in 0..run.len as usize {
                let (i, j) = (run.node as usize + t, run.nbr as usize + t);
                let r = (0..3)
                    .map(|c| (pos[c][j] - pos[c][i]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                let s = (r - st.len) * st.inv_len;
                min[i] = min[i].min(s);
                min[j] = min[j].min(s);
            }
        }
        min.iter().map(|&s| s >= QUIET_STRETCH).collect()
    }

    fn list_forces(
        list: &NeighbourList,
        p: &ContactParams,
        pos: [&[f64]; 3],
        quiet: &[bool],
    ) -> Vec<[f64; 3]> {
        let n = pos[0].len();
        let mut f: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0; n]);
        let [a, b, c] = &mut f;
        list.add_forces(p, pos, 0, quiet, [a, b, c]);
        (0..n).map(|i| [f[0][i], f[1][i], f[2][i]]).collect()
    }

    #[test]
    fn the_bond_table_agrees_with_the_runs() {
        for preset in ["iso-60", "lam45-60"] {
            let body = body(preset);
            let table = BondTable::of(&body);
            let mut bonded = std::collections::HashSet::new();
            for run in &body.bonds.runs {
                assert_eq!(run.wrap, [0; 3], "a plate has no periodic images");
                for t in 0..run.len {
                    bonded.insert((run.node + t, run.nbr + t));
                    bonded.insert((run.nbr + t, run.node + t));
                }
            }
            let ijk = &body.lattice.ijk;
            let n = body.nodes() as u32;
            let mut checked = 0;
            for i in 0..n {
                for j in (0..n).filter(|&j| j != i) {
                    let table_says = table.is_bond(ijk[i as usize], ijk[j as usize]);
                    assert_eq!(table_says, bonded.contains(&(i, j)), "{preset}: {i}–{j}");
                    checked += u64::from(table_says);
                }
            }
            assert_eq!(checked as usize, body.bonds.directed, "{preset}");
        }
    }

    #[test]
    fn updated_lists_and_quiet_nodes_give_the_brute_force_bits() {
        // A plate sheared, squeezed through the thickness and with a few nodes thrown across it, step
        // by step; the list is updated whenever a node passes half the skin, as the time loop does.
        // At every step the listed force (all nodes visited, and quiet nodes by their definition) must
        // equal the all-pairs force bit for bit.
        for preset in ["iso-60", "lam45-60"] {
            let body = body(preset);
            let p = params(&body);
            let table = BondTable::of(&body);
            let x0 = &body.lattice.position;
            let intact = vec![1u8; body.bonds.pairs];
            let topo = Topology {
                x0,
                ijk: &body.lattice.ijk,
                table: &table,
                bonds: &body.bonds,
                intact: &intact,
                intact_count: &body.bonds.initial_count,
            };
            let n = body.nodes();
            let a = p.spacing_m;
            let mut pos: [Vec<f64>; 3] = std::array::from_fn(|c| x0.iter().map(|x| x[c]).collect());
            let mut list = NeighbourList::default();
            let view = |pos: &[Vec<f64>; 3]| -> [Vec<f64>; 3] { pos.clone() };
            {
                let v = view(&pos);
                list.build(&p, [&v[0], &v[1], &v[2]], &topo);
            }
            let mut saw_contact = false;
            let mut saw_quiet_skip = false;
            for step in 1..=12 {
                let s = step as f64;
                for i in 0..n {
                    let [x, y, z] = x0[i];
                    // Shear and a through-thickness squeeze that grows to 25 % (contact between
                    // bonded layers), plus a rigid drift that forces updates.
                    pos[0][i] = x + 0.02 * s * (z - 0.0015) + 0.05 * a * s;
                    pos[1][i] = y + 0.01 * s * x;
                    pos[2][i] = 0.0015 + (z - 0.0015) * (1.0 - 0.021 * s * (1.0 + x / 0.003));
                }
                // Debris: every 97th node flies across the plate.
                for i in (0..n).step_by(97) {
                    pos[0][i] = x0[i][0] - 0.4 * a * s;
                    pos[1][i] = x0[i][1] + 0.3 * a * s;
                }
                let v = view(&pos);
                let pv = [&v[0][..], &v[1][..], &v[2][..]];
                let drift = list.max_drift_sq(pv, 0);
                if drift > p.rebuild_sq() {
                    list.update(&p, pv, &topo);
                }
                let expect = brute_force(&body, &p, pv);
                let all = list_forces(&list, &p, pv, &vec![false; n]);
                assert!(
                    expect
                        .iter()
                        .zip(&all)
                        .all(|(e, g)| (0..3).all(|c| e[c].to_bits() == g[c].to_bits())),
                    "{preset} step {step}: listed forces differ from all pairs"
                );
                let quiet = quiet_of(&body, pv);
                let skipping = list_forces(&list, &p, pv, &quiet);
                assert!(
                    expect
                        .iter()
                        .zip(&skipping)
                        .all(|(e, g)| (0..3).all(|c| e[c].to_bits() == g[c].to_bits())),
                    "{preset} step {step}: quiet nodes changed the force"
                );
                saw_contact |= expect.iter().any(|f| f != &[0.0; 3]);
                saw_quiet_skip |= quiet.iter().any(|&q| q) && quiet.iter().any(|&q| !q);
            }
            // The test exercised what it is about: contact forces, quiet and busy nodes, updates.
            assert!(saw_contact && saw_quiet_skip, "{preset}");
            assert!(list.builds > 3, "{preset}: {} updates", list.builds);
            assert!(
                list.rebinned < list.builds * n as u64,
                "{preset}: the updates re-binned only some nodes"
            );
        }
    }
    #[test]
    fn in_a_perforated_plate_the_list_gives_the_brute_force_bits_at_every_step() {
        // The damaged phase of a real run: a small plate perforated at 300 m/s (broken bonds, a plug
        // and fragments moving fast, list updates every few steps). At every step the listed force
        // with the run's own quiet nodes, and the contact energy with and without them, must equal
        // the all-pairs values bit for bit.
        let set = ["projectile.velocity_m_s=300", "run.end_time_s=3e-5"].map(String::from);
        let scenario = config::load_sets("small-plate", &set).unwrap();
        let mut sim = crate::sim::Simulation::new(&scenario, Some(2)).unwrap();
        let n = sim.body.nodes();
        let (mut saw_contact, mut saw_busy, mut saw_damaged_quiet) = (false, false, false);
        while !sim.is_finished() {
            // A hand-changed state: the open lists are forgotten and made anew at the next step.
            let by_hand = sim.step_count() == 40;
            if by_hand {
                sim.state_mut();
                assert!(sim.contact.as_ref().unwrap().1.open_lists_forgotten());
            }
            sim.step().unwrap();
            let (params, list, _) = sim.contact.as_ref().unwrap();
            assert!(!list.open_lists_forgotten());
            let st = &sim.state;
            let pos = [&st.pos[0][..], &st.pos[1][..], &st.pos[2][..]];
            let expect = brute_force(&sim.body, params, pos);
            let got = list_forces(list, params, pos, &sim.quiet);
            assert!(
                expect
                    .iter()
                    .zip(&got)
                    .all(|(e, g)| (0..3).all(|c| e[c].to_bits() == g[c].to_bits())),
                "step {}: listed forces differ from all pairs",
                sim.step_count()
            );
            let v = sim.body.node_volume_m3;
            let quiet = sim.quiet_nodes().expect("quiet nodes of this evaluation");
            for i in 0..n {
                let all = list.energy(params, pos, v, i, false);
                assert_eq!(
                    all.to_bits(),
                    list.energy(params, pos, v, i, quiet[i]).to_bits()
                );
            }
            saw_contact |= expect.iter().any(|f| f != &[0.0; 3]);
            saw_busy |= quiet.iter().any(|&q| !q) && quiet.iter().any(|&q| q);
            // Quiet nodes with broken bonds: their open lists hold the broken ones.
            let initial = &sim.body.bonds.initial_count;
            saw_damaged_quiet |= (0..n).any(|i| quiet[i] && st.intact_count[i] < initial[i]);
        }
        let list = &sim.contact.as_ref().unwrap().1;
        assert!(sim.broken_bonds() > 1000, "{} broken", sim.broken_bonds());
        assert!(saw_contact && saw_busy && saw_damaged_quiet);
        assert!(list.builds > 5, "{} updates", list.builds);
    }
}
