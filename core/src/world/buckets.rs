//! A monotone bucket queue (Dial's): the navigation wavefront's priority
//! queue. Keys fall in buckets `width` wide and come out lowest bucket first,
//! in any order within a bucket. With `width` below the shortest step of the
//! grid, every entry of the lowest bucket is final when it comes out (no
//! entry of its own bucket can improve it by a step), so Dijkstra settles the
//! same distances as with a binary heap, at O(1) a push and a pop.

use alloc::collections::VecDeque;
use alloc::vec::Vec;

/// Entries (a key's `f64` bits, a cell) in buckets of keys. Two queues are
/// equal when they hold the same entries in the same buckets in the same
/// order (so they give the same entries out), however many empty buckets
/// each has passed.
#[derive(Clone, Debug)]
pub struct BucketQueue {
    /// Keys each bucket spans.
    width: f64,
    /// 1 / `width`: a key's bucket by a product, not a division (rounding
    /// moves a key across a bucket's edge by parts in 10¹⁶, far inside the
    /// margin [`Self::for_step`] leaves).
    per_width: f64,
    /// Bucket `first + k` is `buckets[k]`.
    buckets: VecDeque<Vec<(u64, u32)>>,
    first: u64,
    len: usize,
}

impl BucketQueue {
    /// An empty queue of buckets `width` wide: for Dijkstra, less than the
    /// shortest edge (by a margin over rounding, see [`Self::for_step`]).
    #[must_use]
    pub fn new(width: f64) -> Self {
        Self {
            width,
            per_width: 1.0 / width,
            buckets: VecDeque::new(),
            first: 0,
            len: 0,
        }
    }

    /// An empty queue for a grid whose shortest step is `step` metres: the
    /// buckets a billionth narrower, far beyond the rounding of a key's
    /// bucket (a few parts in 10¹⁶), so an entry whose bucket comes out is
    /// never more than `step` past another entry of it.
    #[must_use]
    pub fn for_step(step: f64) -> Self {
        Self::new(step * (1.0 - 1e-9))
    }

    /// Keys each bucket spans.
    #[must_use]
    pub fn width(&self) -> f64 {
        self.width
    }

    /// Entries held.
    #[must_use]
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no entry is held.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Adds `cell` at distance `key` (finite and not negative). A key below
    /// the bucket coming out (which Dijkstra never pushes) joins that bucket.
    #[inline]
    pub fn push(&mut self, key: f64, cell: u32) {
        // Truncation is the floor of a key that is not negative.
        #[expect(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "a distance over the width: a grid's diagonal in cells at most"
        )]
        let bucket = (key * self.per_width) as u64;
        let k = usize::try_from(bucket.saturating_sub(self.first)).unwrap_or(usize::MAX);
        if self.buckets.len() <= k {
            self.buckets.resize_with(k + 1, Vec::new);
        }
        self.buckets[k].push((key.to_bits(), cell));
        self.len += 1;
    }

    /// An entry of the lowest bucket (the last pushed into it), if any.
    #[inline]
    pub fn pop(&mut self) -> Option<(u64, u32)> {
        while let Some(lowest) = self.buckets.front_mut() {
            if let Some(e) = lowest.pop() {
                self.len -= 1;
                return Some(e);
            }
            self.buckets.pop_front();
            self.first += 1;
        }
        None
    }

    /// Every entry, lowest bucket first and in the order each bucket got
    /// them (as a snapshot writes them).
    pub fn entries(&self) -> impl Iterator<Item = (u64, u32)> + '_ {
        self.buckets.iter().flatten().copied()
    }

    /// A queue of buckets `width` wide holding `entries` (as
    /// [`Self::entries`] gave them): the same buckets in the same order.
    #[must_use]
    pub fn from_entries(width: f64, entries: impl IntoIterator<Item = (u64, u32)>) -> Self {
        let mut q = Self::new(width);
        for (bits, cell) in entries {
            q.push(f64::from_bits(bits), cell);
        }
        q
    }

    /// The buckets that hold entries, each with its number.
    fn held(&self) -> impl Iterator<Item = (u64, &Vec<(u64, u32)>)> + '_ {
        (self.first..)
            .zip(&self.buckets)
            .filter(|(_, b)| !b.is_empty())
    }
}

impl PartialEq for BucketQueue {
    fn eq(&self, other: &Self) -> bool {
        self.width.to_bits() == other.width.to_bits()
            && self.len == other.len
            && self.held().eq(other.held())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::collections::BinaryHeap;
    use core::cmp::Reverse;

    /// Dijkstra on an 8-connected grid of `free` cells (steps `s` and `s√2`)
    /// from `source`, with the bucket queue or a binary heap.
    fn distances(free: &[bool], cols: usize, s: f64, source: usize, buckets: bool) -> Vec<u64> {
        let mut dist = alloc::vec![f64::INFINITY; free.len()];
        let mut queue = BucketQueue::for_step(s);
        let mut heap = BinaryHeap::new();
        dist[source] = 0.0;
        let start = u32::try_from(source).expect("a small test grid");
        if buckets {
            queue.push(0.0, start);
        } else {
            heap.push(Reverse((0_u64, start)));
        }
        loop {
            let next = if buckets {
                queue.pop()
            } else {
                heap.pop().map(|Reverse(e)| e)
            };
            let Some((bits, i)) = next else { break };
            let (d, i) = (f64::from_bits(bits), i as usize);
            if d > dist[i] {
                continue;
            }
            let (c, r) = (i % cols, i / cols);
            for (dc, dr) in crate::world::navigation::NEIGHBOURS {
                let (Some(nc), Some(nr)) = (c.checked_add_signed(dc), r.checked_add_signed(dr))
                else {
                    continue;
                };
                if nc >= cols || nr >= free.len() / cols || !free[nr * cols + nc] {
                    continue;
                }
                let j = nr * cols + nc;
                let nd = d + if dc != 0 && dr != 0 {
                    s * core::f64::consts::SQRT_2
                } else {
                    s
                };
                if nd < dist[j] {
                    dist[j] = nd;
                    #[expect(clippy::cast_possible_truncation, reason = "a small test grid")]
                    if buckets {
                        queue.push(nd, j as u32);
                    } else {
                        heap.push(Reverse((nd.to_bits(), j as u32)));
                    }
                }
            }
        }
        dist.iter().map(|d| d.to_bits()).collect()
    }

    /// On grids of random walls at several cell sizes, Dijkstra with the
    /// buckets settles every cell at the heap's distance, bit for bit.
    #[test]
    fn dijkstra_with_buckets_gives_the_heaps_distances_bit_for_bit() {
        let mut rng = crate::base::rng::Rng::new(7);
        for (cols, rows, s, walls) in [
            (60, 40, 0.1, 0.2),
            (80, 30, 0.05, 0.35),
            (33, 47, 1.0 / 3.0, 0.1),
            (50, 50, 0.25, 0.0),
        ] {
            let source = cols * rows / 2 + cols / 3;
            let free: Vec<bool> = (0..cols * rows)
                .map(|i| i == source || rng.uniform(0.0, 1.0) >= walls)
                .collect();
            let with_heap = distances(&free, cols, s, source, false);
            let with_buckets = distances(&free, cols, s, source, true);
            let reached = with_heap
                .iter()
                .filter(|d| f64::from_bits(**d).is_finite())
                .count();
            assert!(
                reached > cols * rows / 3,
                "the test reaches most cells: {reached}"
            );
            assert_eq!(
                with_buckets, with_heap,
                "{cols} × {rows} at {s} m, walls {walls}"
            );
        }
    }

    #[test]
    fn a_queue_made_again_from_its_entries_is_the_same_queue() {
        let mut q = BucketQueue::for_step(0.1);
        for (k, cell) in [(0.05, 1), (0.31, 2), (0.33, 3), (0.12, 4), (0.9, 5)] {
            q.push(k, cell);
        }
        q.pop();
        let again = BucketQueue::from_entries(q.width, q.entries());
        assert_eq!(again, q);
        let mut other = again.clone();
        other.push(0.5, 9);
        assert_ne!(other, q);
        let (mut a, mut b) = (q.clone(), again);
        while let Some(e) = a.pop() {
            assert_eq!(b.pop(), Some(e));
        }
        assert!(b.is_empty());
    }

    #[test]
    fn entries_come_out_lowest_bucket_first_and_all_of_them() {
        let mut q = BucketQueue::for_step(1.0);
        for (k, cell) in [(3.5, 1), (0.2, 2), (3.1, 3), (1.9, 4), (7.0, 5)] {
            q.push(k, cell);
        }
        assert_eq!(q.len(), 5);
        assert_eq!(q.entries().count(), 5);
        let mut out = Vec::new();
        while let Some((bits, cell)) = q.pop() {
            out.push((f64::from_bits(bits), cell));
        }
        assert_eq!(out, [(0.2, 2), (1.9, 4), (3.1, 3), (3.5, 1), (7.0, 5)]);
        assert!(q.is_empty());
        // A key below the bucket coming out joins it, and still comes out.
        q.push(9.0, 6);
        assert_eq!(q.pop().map(|e| e.1), Some(6));
        q.push(2.0, 7);
        assert_eq!(q.pop().map(|e| e.1), Some(7));
    }
}
