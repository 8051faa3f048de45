//! Per-area search state that costs only the areas a search touches.
//!
//! A search over a map of 1.7 M cells that stops after 30 000 expansions touches a few per cent
//! of it; a dense `Vec` of per-area nodes costs its whole size on the first query all the same
//! (tens of megabytes written, a page fault for every 4 KiB of them). An [`AreaTable`] keeps a
//! slot index of 4 bytes per area, allocated zeroed (the operating system maps zero pages
//! lazily, so only the pages of the touched areas are ever faulted in), and the nodes
//! themselves densely, in the order the search first touched them.

use crate::space::AreaId;
use std::ops::{Index, IndexMut};

/// Per-area values of type `T` over `len()` areas; an area never written reads as the fresh
/// value (`T::default()`). Writing through `table[a]` stores a node for `a`.
#[derive(Debug, Clone, Default)]
pub(crate) struct AreaTable<T> {
    /// Per area, 1 + the position of its node in `values`, or 0 when it has none.
    slot: Vec<u32>,
    values: Vec<T>,
    /// The area of each node, to clear the slots.
    areas: Vec<u32>,
    fresh: T,
}

impl<T: Copy + Default> AreaTable<T> {
    /// The number of areas.
    pub fn len(&self) -> usize {
        self.slot.len()
    }

    /// Makes the table cover `n` areas, every one fresh.
    pub fn reset(&mut self, n: usize) {
        if self.slot.len() == n {
            for &a in &self.areas {
                self.slot[a as usize] = 0;
            }
        } else {
            self.slot = vec![0; n];
        }
        self.values.clear();
        self.areas.clear();
    }

    /// How many areas have a node.
    #[cfg(test)]
    pub fn stored(&self) -> usize {
        self.values.len()
    }

    /// The nodes stored (the areas written since the last reset).
    pub fn values_mut(&mut self) -> impl Iterator<Item = &mut T> {
        self.values.iter_mut()
    }
}

impl<T: Copy + Default> Index<AreaId> for AreaTable<T> {
    type Output = T;
    #[inline]
    fn index(&self, a: AreaId) -> &T {
        let s = self.slot[a];
        if s == 0 { &self.fresh } else { &self.values[s as usize - 1] }
    }
}

impl<T: Copy + Default> IndexMut<AreaId> for AreaTable<T> {
    #[inline]
    fn index_mut(&mut self, a: AreaId) -> &mut T {
        let mut s = self.slot[a];
        if s == 0 {
            self.values.push(self.fresh);
            self.areas.push(a as u32);
            s = self.values.len() as u32;
            self.slot[a] = s;
        }
        &mut self.values[s as usize - 1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unwritten_areas_read_fresh_and_a_reset_forgets_the_written() {
        let mut t: AreaTable<(u32, f64)> = AreaTable::default();
        t.reset(10);
        assert_eq!(t.len(), 10);
        assert_eq!(t[3], (0, 0.0));
        t[3] = (7, 1.5);
        t[9].0 = 2;
        assert_eq!((t[3], t[9], t[4]), ((7, 1.5), (2, 0.0), (0, 0.0)));
        assert_eq!(t.stored(), 2);
        t.reset(10);
        assert_eq!((t[3], t[9], t.stored()), ((0, 0.0), (0, 0.0), 0));
        t.reset(4);
        assert_eq!(t.len(), 4);
    }
}
