//! Work per slab on the slabs' own node ranges, in parallel and without `unsafe`: the ranges are
//! increasing and disjoint (`model::bonds::Group::nodes`), so each array is cut at slab boundaries
//! with `split_at_mut`, the two halves of the slabs going to `rayon::join`. Nothing is allocated per
//! step. (The force pass cannot do this: its write ranges overlap across colours, `sim::disjoint`.)

use crate::model::bonds::Group;

/// Something that splits like a slice: a `&mut [T]`, or arrays and pairs of them, all at one index.
pub(crate) trait Split: Sized + Send {
    /// `self[..mid]` and `self[mid..]`.
    fn split_at(self, mid: usize) -> (Self, Self);
}

impl<T: Send> Split for &mut [T] {
    fn split_at(self, mid: usize) -> (Self, Self) {
        self.split_at_mut(mid)
    }
}

impl<S: Split> Split for [S; 3] {
    fn split_at(self, mid: usize) -> (Self, Self) {
        let [a, b, c] = self.map(|s| s.split_at(mid));
        ([a.0, b.0, c.0], [a.1, b.1, c.1])
    }
}

impl<A: Split, B: Split> Split for (A, B) {
    fn split_at(self, mid: usize) -> (Self, Self) {
        let (a, b) = (self.0.split_at(mid), self.1.split_at(mid));
        ((a.0, b.0), (a.1, b.1))
    }
}

/// `f(slab, its nodes' part of arrays, its entry of parts)` for every slab of `groups`, in parallel;
/// `arrays` starts at node `start` (0 at the top call) and `parts` has one entry per slab.
pub(crate) fn for_each<A: Split, P: Send>(
    groups: &[Group],
    start: usize,
    arrays: A,
    parts: &mut [P],
    f: &(impl Fn(&Group, A, &mut P) + Sync),
) {
    match groups {
        [] => {}
        [g] => {
            let (n0, n1) = (g.nodes.0 as usize - start, g.nodes.1 as usize - start);
            let (_, own) = arrays.split_at(n0);
            let (own, _) = own.split_at(n1 - n0);
            f(g, own, &mut parts[0]);
        }
        _ => {
            let mid = groups.len() / 2;
            let cut = groups[mid].nodes.0 as usize;
            let (left, right) = arrays.split_at(cut - start);
            let (pl, pr) = parts.split_at_mut(mid);
            rayon::join(
                || for_each(&groups[..mid], start, left, pl, f),
                || for_each(&groups[mid..], cut, right, pr, f),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_slab_gets_exactly_its_own_nodes() {
        // Five slabs over 0..23 with a gap (17..18 belongs to none): each writes its index into its
        // nodes and its length into its part.
        let ranges = [(0, 4), (4, 9), (9, 10), (10, 17), (18, 23)];
        let groups: Vec<Group> = ranges
            .iter()
            .map(|&nodes| Group {
                nodes,
                runs: (0, 0),
                bonds: (0, 0),
                writes: nodes,
                colour: 0,
            })
            .collect();
        let mut a = vec![usize::MAX; 23];
        let mut b = [vec![0u8; 23], vec![0u8; 23], vec![0u8; 23]];
        let mut parts = vec![0usize; 5];
        let [b0, b1, b2] = &mut b;
        let arrays = (&mut a[..], [&mut b0[..], &mut b1[..], &mut b2[..]]);
        for_each(&groups, 0, arrays, &mut parts, &|g, (a, b), p| {
            let k = ranges.iter().position(|&r| r == g.nodes).unwrap();
            a.fill(k);
            for c in b {
                c.fill(1);
            }
            *p = a.len();
        });
        let mut expect = vec![usize::MAX; 23];
        for (k, &(n0, n1)) in ranges.iter().enumerate() {
            expect[n0 as usize..n1 as usize].fill(k);
        }
        assert_eq!(a, expect);
        assert_eq!(parts, [4, 5, 1, 7, 5]);
        assert_eq!(b[2].iter().filter(|&&x| x == 1).count(), 22);
    }
}
