//! The task graph of one force evaluation: each slab's bond kernel and each slab's *finish* (β, the quiet
//! flags, short-range contact, the projectile's penalty force and the closing half kick of its own nodes),
//! run as soon as what they read is ready instead of colour after colour with a barrier between.
//!
//! Dependencies (`model::bonds::Group`): the bonds of a slab wait for every slab of an earlier colour
//! whose write range overlaps theirs, so each node still receives its bond terms in colour order, one
//! slab per colour; the finish of a slab waits for every slab whose write range overlaps its nodes (the
//! kernels read velocities only inside their write ranges, and the finish kicks its nodes'). The order of the terms every node
//! sums is therefore the one of the colour-by-colour loop, whatever the thread count or the order in
//! which the tasks happen to run: the results are bit-identical.

use std::sync::atomic::{AtomicU32, Ordering};

use crate::model::bonds::Group;

/// One task of the evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Task {
    /// The bond kernel of group `g`.
    Bonds(usize),
    /// The finish of group `g`'s own nodes.
    Finish(usize),
}

/// The dependency graph over the tasks of a bond set's groups (built once per run).
#[derive(Debug, Clone)]
pub struct Schedule {
    groups: usize,
    /// Tasks each task waits for (bond tasks are `0..groups`, finish tasks `groups..2·groups`).
    waits: Vec<u32>,
    /// Tasks that wait for each task.
    then: Vec<Vec<u32>>,
}

impl Schedule {
    /// The graph of `groups` (their colours and write ranges, `model::bonds::BondSet`).
    pub fn of(groups: &[Group]) -> Schedule {
        let n = groups.len();
        let overlap = |a: (u32, u32), b: (u32, u32)| a.0 < b.1 && b.0 < a.1;
        let mut then = vec![Vec::new(); 2 * n];
        let mut waits = vec![0u32; 2 * n];
        for (h, gh) in groups.iter().enumerate() {
            for (g, gg) in groups.iter().enumerate() {
                if gg.colour < gh.colour && overlap(gg.writes, gh.writes) {
                    then[g].push(h as u32);
                    waits[h] += 1;
                }
                // A slab's finish also waits for its own kernel (both write its partial).
                if g == h || overlap(gg.writes, gh.nodes) {
                    then[g].push((n + h) as u32);
                    waits[n + h] += 1;
                }
            }
        }
        Schedule {
            groups: n,
            waits,
            then,
        }
    }

    /// Run every task once on the current rayon pool, each after the tasks it waits for (the
    /// completion of a task happens-before the start of the tasks waiting for it).
    pub fn run(&self, work: &(impl Fn(Task) + Sync)) {
        let left: Vec<AtomicU32> = self.waits.iter().map(|&w| AtomicU32::new(w)).collect();
        rayon::scope(|s| {
            for t in (0..self.waits.len()).filter(|&t| self.waits[t] == 0) {
                self.spawn(s, t, &left, work);
            }
        });
    }

    fn spawn<'s, F: Fn(Task) + Sync>(
        &'s self,
        s: &rayon::Scope<'s>,
        t: usize,
        left: &'s [AtomicU32],
        work: &'s F,
    ) {
        s.spawn(move |s| {
            work(self.task(t));
            for &u in &self.then[t] {
                // AcqRel: this task's writes are visible to the one that becomes ready.
                if left[u as usize].fetch_sub(1, Ordering::AcqRel) == 1 {
                    self.spawn(s, u as usize, left, work);
                }
            }
        });
    }

    fn task(&self, t: usize) -> Task {
        if t < self.groups {
            Task::Bonds(t)
        } else {
            Task::Finish(t - self.groups)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    fn group(nodes: (u32, u32), writes: (u32, u32), colour: u8) -> Group {
        Group {
            nodes,
            runs: (0, 0),
            bonds: (0, 0),
            writes,
            colour,
        }
    }

    #[test]
    fn every_task_runs_once_after_the_tasks_it_waits_for() {
        // Four slabs of 10 nodes on a strip; each writes its own nodes and the next slab's (two colours).
        let groups: Vec<Group> = (0..4u32)
            .map(|s| {
                let writes = (10 * s, (10 * s + 20).min(40));
                group((10 * s, 10 * s + 10), writes, (s % 2) as u8)
            })
            .collect();
        let schedule = Schedule::of(&groups);
        for threads in [1, 2, 4] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let order = Mutex::new(Vec::new());
            pool.install(|| schedule.run(&|t| order.lock().unwrap().push(t)));
            let order = order.into_inner().unwrap();
            assert_eq!(order.len(), 8, "{threads} threads: {order:?}");
            let at = |t: Task| order.iter().position(|&x| x == t).unwrap();
            // Odd slabs' bonds after both even neighbours' (their write ranges overlap).
            assert!(at(Task::Bonds(1)) > at(Task::Bonds(0)));
            assert!(at(Task::Bonds(1)) > at(Task::Bonds(2)));
            assert!(at(Task::Bonds(3)) > at(Task::Bonds(2)));
            // A slab's finish after every slab writing its nodes: its own and the one before.
            for s in 0..4 {
                assert!(at(Task::Finish(s)) > at(Task::Bonds(s)));
                if s > 0 {
                    assert!(at(Task::Finish(s)) > at(Task::Bonds(s - 1)));
                }
            }
        }
    }
}
