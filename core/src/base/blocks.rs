//! Per-robot stages on every core: a stage's arrays split in lock-step into
//! blocks of robots, each block run by the serial loop. A robot's outputs
//! depend on its own inputs alone, so the bits never depend on the split.

/// Arrays (or tuples of them) that split at a robot index, every array at
/// the same robot.
#[cfg_attr(
    not(feature = "parallel"),
    allow(dead_code, reason = "only the parallel feature splits")
)]
pub(crate) trait Split: Sized + Send {
    /// Robots held.
    fn len(&self) -> usize;
    /// The first `mid` robots and the rest.
    fn split_at(self, mid: usize) -> (Self, Self);
}

impl<T: Send> Split for &mut [T] {
    fn len(&self) -> usize {
        <[T]>::len(self)
    }
    fn split_at(self, mid: usize) -> (Self, Self) {
        self.split_at_mut(mid)
    }
}

impl<T: Sync> Split for &[T] {
    fn len(&self) -> usize {
        <[T]>::len(self)
    }
    fn split_at(self, mid: usize) -> (Self, Self) {
        <[T]>::split_at(self, mid)
    }
}

/// Arrays that may be absent (a buffer nobody keeps): absent in every block.
impl<T: Split> Split for Option<T> {
    fn len(&self) -> usize {
        self.as_ref().map_or(0, Split::len)
    }
    fn split_at(self, mid: usize) -> (Self, Self) {
        match self {
            Some(v) => {
                let (a, b) = v.split_at(mid);
                (Some(a), Some(b))
            }
            None => (None, None),
        }
    }
}

macro_rules! split_tuple {
    ($($t:ident $i:tt),+) => {
        impl<$($t: Split),+> Split for ($($t,)+) {
            fn len(&self) -> usize {
                self.0.len()
            }
            fn split_at(self, mid: usize) -> (Self, Self) {
                let parts = ($(self.$i.split_at(mid),)+);
                (($(parts.$i.0,)+), ($(parts.$i.1,)+))
            }
        }
    };
}

split_tuple!(A 0);
split_tuple!(A 0, B 1);
split_tuple!(A 0, B 1, C 2);
split_tuple!(A 0, B 1, C 2, D 3);
split_tuple!(A 0, B 1, C 2, D 3, E 4);
split_tuple!(A 0, B 1, C 2, D 3, E 4, F 5);

/// Below this many robots a stage stays on one thread even when parallel:
/// handing out blocks would cost more than it saves.
pub const PARALLEL_MIN_ROBOTS: usize = 2048;

/// Robots a block holds (the last may hold fewer): small enough that a
/// thread done early takes another block while a slow one (robots by the
/// walls cast every ray) is still on its own.
#[cfg(feature = "parallel")]
const BLOCK: usize = 2048;

/// Runs `f(first, block)` over `view` — whole, or in blocks of [`BLOCK`]
/// robots on every core of rayon's pool when `parallel` (with the
/// `parallel` feature) and there are at least [`PARALLEL_MIN_ROBOTS`]
/// robots; `first` is the block's first robot. Returns the sum of what the
/// blocks return (counts add up the same in any order).
pub(crate) fn for_blocks<V, F>(parallel: bool, view: V, f: F) -> u64
where
    V: Split,
    F: Fn(usize, V) -> u64 + Sync + Send,
{
    fold_blocks(parallel, view, f, u64::saturating_add)
}

/// [`for_blocks`], with the blocks' results merged by `merge`, which must
/// not care about the order it merges in (a sum of counts, a minimum).
pub(crate) fn fold_blocks<V, T, F, M>(parallel: bool, view: V, f: F, merge: M) -> T
where
    V: Split,
    T: Send,
    F: Fn(usize, V) -> T + Sync + Send,
    M: Fn(T, T) -> T + Sync + Send,
{
    #[cfg(feature = "parallel")]
    if parallel && view.len() >= PARALLEL_MIN_ROBOTS {
        use rayon::iter::{IntoParallelIterator, ParallelIterator};
        let mut blocks = alloc::vec::Vec::with_capacity(view.len().div_ceil(BLOCK));
        let (mut first, mut rest) = (0, view);
        while rest.len() > BLOCK {
            let (block, tail) = rest.split_at(BLOCK);
            blocks.push((first, block));
            (first, rest) = (first + BLOCK, tail);
        }
        // The last block beside the others, so there is always a result.
        let (last, others) = rayon::join(
            || f(first, rest),
            || {
                blocks
                    .into_par_iter()
                    .map(|(first, v)| f(first, v))
                    .reduce_with(&merge)
            },
        );
        return match others {
            Some(others) => merge(others, last),
            None => last,
        };
    }
    let _ = (parallel, &merge);
    f(0, view)
}

#[cfg(test)]
mod tests {
    use super::for_blocks;
    use alloc::vec::Vec;

    /// Each robot's outputs land at its own index and the counts add up,
    /// whole or in blocks.
    #[test]
    #[expect(clippy::cast_precision_loss, reason = "small counts")]
    fn blocks_write_their_own_robots_and_sum_their_counts() {
        for n in [0, 5, 2047, 2048, 10_000] {
            for parallel in [false, true] {
                let input: Vec<f64> = (0..n).map(|i| i as f64 * 0.5).collect();
                let (mut a, mut b) = (alloc::vec![0.0; n], alloc::vec![0u32; n]);
                let count = for_blocks(
                    parallel,
                    (&input[..], &mut a[..], &mut b[..]),
                    |first, (input, a, b)| {
                        for k in 0..a.len() {
                            a[k] = input[k] * 2.0;
                            b[k] = u32::try_from(first + k).expect("small");
                        }
                        a.len() as u64
                    },
                );
                assert_eq!(count, n as u64, "{n} robots, parallel {parallel}");
                for i in 0..n {
                    assert_eq!((a[i], b[i] as usize), (i as f64, i), "robot {i}");
                }
            }
        }
    }
}
