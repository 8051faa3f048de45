//! Where each area of a list sits in it, without an index the size of the map.
//!
//! The maps keep some layers only over a list of areas (the region of interest, a constraint's
//! support) and must find an area's value by its id. An index of every area of a 1.7 M-cell
//! grid is 7 MB to allocate and clear on a first tick for a list of 24 000; on a grid the index
//! covers only the list's bounding box of cells instead (the disc's square), as a field of view
//! does. Other spaces are small: their index covers every area.

use crate::space::{AreaId, Space};

/// The positions of the areas of one list (see the module documentation).
#[derive(Debug, Clone, Default)]
pub(super) struct Positions {
    /// Areas per row of the indexed box (the grid's width; the number of areas elsewhere).
    width: usize,
    /// The box: its lowest column and row, its columns and rows.
    lo: (usize, usize),
    size: (usize, usize),
    /// Per cell of the box, 1 + the area's position in the list, or 0.
    pos: Vec<u32>,
}

impl Positions {
    /// The positions of `areas` (distinct areas of `space`).
    #[cfg(test)]
    pub fn of(space: &dyn Space, areas: &[AreaId]) -> Self {
        let mut p = Self::default();
        p.index(space, areas);
        p
    }

    /// Indexes `areas` afresh, reusing the memory.
    pub fn index(&mut self, space: &dyn Space, areas: &[AreaId]) {
        self.width = space.as_grid().map_or(space.len(), |g| g.width());
        let cell = |a: AreaId| (a % self.width.max(1), a / self.width.max(1));
        let (mut lo, mut hi) = ((usize::MAX, usize::MAX), (0, 0));
        for &a in areas {
            let (i, j) = cell(a);
            lo = (lo.0.min(i), lo.1.min(j));
            hi = (hi.0.max(i), hi.1.max(j));
        }
        self.pos.clear();
        if areas.is_empty() {
            self.size = (0, 0);
            return;
        }
        self.lo = lo;
        self.size = (hi.0 - lo.0 + 1, hi.1 - lo.1 + 1);
        self.pos.resize(self.size.0 * self.size.1, 0);
        for (k, &a) in areas.iter().enumerate() {
            let (i, j) = cell(a);
            self.pos[(j - lo.1) * self.size.0 + (i - lo.0)] = k as u32 + 1;
        }
    }

    /// The position of `a` in the list, if it is in it.
    #[inline]
    pub fn get(&self, a: AreaId) -> Option<usize> {
        if self.width == 0 {
            return None;
        }
        let (i, j) = (a % self.width, a / self.width);
        let (di, dj) = (i.wrapping_sub(self.lo.0), j.wrapping_sub(self.lo.1));
        if di < self.size.0 && dj < self.size.1 {
            match self.pos[dj * self.size.0 + di] {
                0 => None,
                p => Some(p as usize - 1),
            }
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Point2;
    use crate::space::GridSpace;

    #[test]
    fn finds_the_areas_of_a_disc_and_nothing_else() {
        let rows = vec![".".repeat(50); 40];
        let refs: Vec<&str> = rows.iter().map(String::as_str).collect();
        let g = GridSpace::from_ascii(&refs, 0.1, Point2::default(), ".", "").unwrap();
        let mut disc = Vec::new();
        g.areas_within(Point2::new(2.0, 1.5), 0.7, &mut disc);
        let p = Positions::of(&g, &disc);
        for a in 0..g.len() {
            assert_eq!(p.get(a), disc.iter().position(|&d| d == a), "area {a}");
        }
        assert_eq!(Positions::of(&g, &[]).get(3), None);
        assert!(p.pos.len() < g.len() / 10, "the box only: {}", p.pos.len());
    }
}
