//! Handing out disjoint mutable sub-slices of one array to parallel tasks without allocating.
//!
//! The force pass's tasks (`sim::schedule`) write ranges of the per-node and per-bond arrays that
//! `split_at_mut` cannot hand out: a slab's write range (its nodes and its bonds' neighbours,
//! `model::bonds::Group::writes`) overlaps the write ranges of slabs of other colours, and which
//! ranges are live at once is decided by the task graph at run time. This wrapper keeps the raw
//! pointer and hands out a range per task; the schedule keeps overlapping ranges from being live
//! together. (Work on the slabs' own, disjoint node ranges splits safely: `sim::slabs`.)

use std::marker::PhantomData;

/// A mutable slice shared across tasks that each take a different range of it.
pub struct Disjoint<'a, T> {
    ptr: *mut T,
    len: usize,
    _borrow: PhantomData<&'a mut [T]>,
}

// SAFETY: `Disjoint` only gives out `&mut [T]` for ranges that the caller guarantees to be disjoint
// (see `range`); sending it to other threads is then as safe as sending those sub-slices.
unsafe impl<T: Send> Send for Disjoint<'_, T> {}
// SAFETY: sharing `&Disjoint` only allows `range`, whose results the caller keeps disjoint, so no two
// threads reach the same element; `T: Send` because each element is then used from one other thread.
unsafe impl<T: Send> Sync for Disjoint<'_, T> {}

impl<'a, T> Disjoint<'a, T> {
    /// Borrow `slice` mutably for the lifetime of the wrapper.
    pub fn new(slice: &'a mut [T]) -> Self {
        Disjoint {
            ptr: slice.as_mut_ptr(),
            len: slice.len(),
            _borrow: PhantomData,
        }
    }

    /// The sub-slice `start..end`.
    ///
    /// # Safety
    /// No two live results of `range` on the same wrapper may overlap. The write ranges of slabs of
    /// different colours do overlap: the force pass takes one only inside a task that `sim::schedule`
    /// starts after every task holding an overlapping range has ended (slabs of one colour write
    /// disjoint ranges, `BondSet::build`).
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn range(&self, start: usize, end: usize) -> &'a mut [T] {
        assert!(start <= end && end <= self.len, "range out of bounds");
        // SAFETY: in bounds (checked above); disjointness is the caller's contract.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(start), end - start) }
    }
}
