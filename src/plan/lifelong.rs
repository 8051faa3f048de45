//! Lifelong Planning A* (Koenig, Likhachev, Furcy 2004): the planner of the live loop, which
//! keeps its search from one query to the next.
//!
//! From one start (the robot, which does not move while it waits for its goal), the queries
//! change in two ways between ticks: the goal β moves, and the step costs change where the
//! gain map or the crop changed (around the people). LPA* keeps g (the cost found) and rhs (the
//! one-step lookahead, min over predecessors of g + step) for every area it has touched. A cost
//! change only re-examines the areas whose incoming steps changed; a new goal only re-orders
//! the queue with the new heuristic (the areas already consistent stay so: their g is the cost
//! from the start, whatever the goal). On nav2's warehouse, where nearly all of a search lies
//! outside the region of interest, a tick after the people moved re-expands a few hundred
//! areas instead of 31 000.
//!
//! **A fresh start** runs plain A* (the radix heap of [`AStar`](super::AStar), no area opened
//! twice), then puts the areas it closed in order of cost and recomputes each one's cost from
//! its predecessors. That repair makes their costs the fixed point g = min(g(p) + step) exactly,
//! also where A* closed an area before a predecessor of equal f that reaches it one rounding
//! error cheaper; the frontier becomes LPA*'s queue.
//!
//! **The same path as a search from scratch.** A path is read back from the goal by taking, at
//! each area, the predecessor p of least g(p) + step (ties to the lowest id). That is the same
//! path whatever the search's history, provided every area on any optimal path has its exact
//! cost. Both phases therefore run until the queue's least key exceeds the goal's (with a
//! relative slack of 1e-9 for rounding), not merely reaches it, which makes every area of key
//! ≤ the goal's consistent. A property test holds a kept search to a fresh one over random cost
//! changes and goal moves, path for path.
//!
//! Moves must go both ways with the same length and cost, as on a grid: the predecessors of an
//! area are its neighbours. A start on an untraversable cell (a robot inside a wall's cell) is
//! handled: its moves out are kept apart.

use super::{AreaTable, Path, PlanError, PlanRequest, RadixHeap, check, heuristic, path_length, step_cost};
use crate::space::{AreaId, Space, Step};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

#[derive(Debug, Clone, Copy)]
struct Node {
    g: f64,
    rhs: f64,
    /// In the queue (locally inconsistent: g ≠ rhs).
    open: bool,
    /// A neighbour with a cost has looked at it (even if it was blocked then).
    touched: bool,
    /// The gain (bits) and blocked flag of the area when it was touched, or last re-examined:
    /// a change noted since matters only if they differ now.
    blocked_seen: bool,
    gain_seen: u32,
    /// The query that last re-keyed it (to queue each open area once per query).
    stamp: u32,
}

const FRESH: Node = Node {
    g: f64::INFINITY,
    rhs: f64::INFINITY,
    open: false,
    touched: false,
    blocked_seen: false,
    gain_seen: 0,
    stamp: 0,
};

impl Default for Node {
    fn default() -> Self {
        FRESH
    }
}

/// A queue entry: the key (k1, k2) = (min(g, rhs) + h, min(g, rhs)) as ordered bit patterns of
/// non-negative doubles, and the area.
type Entry = Reverse<(u64, u64, u32)>;

/// Past this share of the map changed since the last query, a fresh search is cheaper.
const MAX_PENDING_SHARE: usize = 4;

/// The slack of "past the goal's key": relative, and absolute for a goal at the start.
fn past(k1: f64, goal: f64) -> bool {
    k1 > goal * (1.0 + 1e-9) + 1e-12
}

/// An LPA* search kept between queries from one start. See the module documentation.
#[derive(Debug, Clone, Default)]
pub struct Lifelong {
    nodes: AreaTable<Node>,
    heap: BinaryHeap<Entry>,
    /// The start of the kept search, its gain weight, and whether it used a gain map.
    root: Option<(AreaId, u64, bool)>,
    /// The root's moves out (a root on an untraversable cell is no neighbour's neighbour).
    root_out: Vec<Step>,
    /// Areas whose costs changed since the last query; `None`: unknown.
    pending: Option<Vec<AreaId>>,
    /// The areas touched since the search started afresh (to start afresh by resetting them
    /// only, not the whole map).
    used: Vec<u32>,
    /// The fresh start's queue and closed areas.
    radix: RadixHeap,
    closed: Vec<(u64, u32)>,
    query: u32,
    steps: Vec<Step>,
    expanded: usize,
}

impl Lifelong {
    /// A planner with nothing kept.
    pub fn new() -> Self {
        Self::default()
    }

    /// Records that the gain or blocked flag of `changed` areas may differ at the next query
    /// from the last one; `None` says any area may have, and the next query starts afresh.
    /// Call it after every change of the maps, whether or not a query follows.
    pub fn note_changes(&mut self, changed: Option<&[AreaId]>) {
        let limit = self.nodes.len() / MAX_PENDING_SHARE;
        match (changed, self.pending.as_mut()) {
            (Some(c), Some(p)) if p.len() + c.len() <= limit => p.extend_from_slice(c),
            _ => self.pending = None,
        }
    }

    /// The path from `req.start` to `req.goal` minimising the planner's cost (as
    /// [`AStar::plan`](super::AStar::plan)); `Ok(None)` when the goal is blocked or
    /// unreachable. The kept search serves when the start, the gain weight and the use of a
    /// gain map are those of the last query, and the changes since were noted.
    pub fn plan<S: Space + ?Sized>(
        &mut self,
        space: &S,
        req: &PlanRequest,
    ) -> Result<Option<Path>, PlanError> {
        let n = space.len();
        check(req, n)?;
        if n >= u32::MAX as usize {
            return Err(PlanError::TooLarge(n));
        }
        if req.blocked.is_some_and(|b| b[req.goal]) {
            return Ok(None); // the changes noted stay for the next query
        }
        let h = heuristic(space, req);
        self.expanded = 0;
        let changed = match self.kept_changes(space, req) {
            Some(changed) => changed,
            None => self.fresh(space, req, &h),
        };
        self.requeue(&h, &changed);
        self.search(space, req, &h);
        let goal = self.nodes[req.goal];
        if !(goal.g.is_finite() && goal.g == goal.rhs) {
            return Ok(None);
        }
        Ok(self.read_back(space, req))
    }

    /// With the kept search serving `req`: re-examines the areas noted as changed whose entry
    /// cost did change, and returns them. `None` when a fresh start is needed.
    fn kept_changes<S: Space + ?Sized>(&mut self, space: &S, req: &PlanRequest) -> Option<Vec<AreaId>> {
        let n = space.len();
        let root = (req.start, req.gain_weight.to_bits(), req.gain.is_some());
        let pending = self.pending.replace(Vec::new());
        let mut changed = pending.filter(|_| self.root == Some(root) && self.nodes.len() == n)?;
        changed.retain(|&a| {
            a < n && a != req.start && self.nodes[a].touched && {
                let (gain, blocked) = seen(req, a);
                let node = &mut self.nodes[a];
                let differs = node.gain_seen != gain || node.blocked_seen != blocked;
                (node.gain_seen, node.blocked_seen) = (gain, blocked);
                differs
            }
        });
        let mut steps = std::mem::take(&mut self.steps);
        for &a in &changed {
            self.nodes[a].rhs = self.lookahead(space, req, a, &mut steps);
        }
        self.steps = steps;
        Some(changed)
    }

    /// A fresh start: A* to past the goal's key, the repair of the closed areas' costs, and
    /// the frontier (returned) for LPA*'s queue. See the module documentation.
    fn fresh<S: Space + ?Sized>(
        &mut self,
        space: &S,
        req: &PlanRequest,
        h: &impl Fn(AreaId) -> f64,
    ) -> Vec<AreaId> {
        let n = space.len();
        self.nodes.reset(n);
        self.used.clear();
        self.heap.clear();
        self.closed.clear();
        self.radix.clear();
        self.root = Some((req.start, req.gain_weight.to_bits(), req.gain.is_some()));
        space.neighbours(req.start, &mut self.root_out);
        let blocked = |a: AreaId| req.blocked.is_some_and(|b| b[a]);
        let (start, goal) = (req.start, req.goal);
        self.touch(req, start);
        self.nodes[start].rhs = 0.0;
        self.radix.push(h(start), start as u32);
        let mut steps = std::mem::take(&mut self.steps);
        let mut bound = f64::INFINITY;
        // A*: rhs holds the best cost offered, g is set when the area is closed.
        while let Some(u) = self.radix.pop() {
            let u = u as usize;
            let node = self.nodes[u];
            if node.g.is_finite() {
                continue; // closed already
            }
            let g = node.rhs;
            if bound.is_finite() && past(g + h(u), bound) {
                break;
            }
            self.nodes[u].g = g;
            self.closed.push((g.to_bits(), u as u32));
            self.expanded += 1;
            if u == goal {
                bound = g + h(u);
            }
            space.neighbours(u, &mut steps);
            for s in &steps {
                let v = s.to;
                self.touch(req, v);
                if v == start || blocked(v) || self.nodes[v].g.is_finite() {
                    continue;
                }
                let c = g + step_cost(req, s.length, s.cost, v);
                if c < self.nodes[v].rhs {
                    self.nodes[v].rhs = c;
                    self.radix.push(c + h(v), v as u32);
                }
            }
        }
        // The repair, in order of cost: a predecessor costs at least one step less than its
        // successor, far more than A*'s rounding, so each area comes after its predecessors.
        self.closed.sort_unstable();
        let closed = std::mem::take(&mut self.closed);
        for &(_, a) in &closed {
            self.nodes[a as usize].g = f64::INFINITY;
        }
        for &(_, a) in &closed {
            let a = a as usize;
            let v = self.lookahead(space, req, a, &mut steps);
            let node = &mut self.nodes[a];
            (node.g, node.rhs) = (v, v);
        }
        self.closed = closed;
        // The frontier: every other area touched gets its lookahead from the repaired costs.
        let mut frontier = Vec::new();
        for k in 0..self.used.len() {
            let a = self.used[k] as usize;
            if self.nodes[a].g.is_infinite() {
                self.nodes[a].rhs = self.lookahead(space, req, a, &mut steps);
                frontier.push(a);
            }
        }
        self.steps = steps;
        frontier
    }

    /// Marks `a` touched, noting the gain and blocked flag its costs are computed from.
    #[inline]
    fn touch(&mut self, req: &PlanRequest, a: AreaId) {
        if !self.nodes[a].touched {
            let (gain, blocked) = seen(req, a);
            let node = &mut self.nodes[a];
            (node.touched, node.gain_seen, node.blocked_seen) = (true, gain, blocked);
            self.used.push(a as u32);
        }
    }

    /// LPA* until the goal is consistent and the queue's least key is past the goal's.
    fn search<S: Space + ?Sized>(&mut self, space: &S, req: &PlanRequest, h: &impl Fn(AreaId) -> f64) {
        let blocked = |a: AreaId| req.blocked.is_some_and(|b| b[a]);
        let goal = req.goal;
        let mut steps = std::mem::take(&mut self.steps);
        let mut out = Vec::new();
        let h_goal = h(goal);
        while let Some(&Reverse((k1, k2, u))) = self.heap.peek() {
            let gn = self.nodes[goal];
            if gn.g == gn.rhs && gn.g.is_finite() && past(f64::from_bits(k1), key(gn, h_goal).0) {
                break;
            }
            self.heap.pop();
            let u = u as usize;
            let node = self.nodes[u];
            if !node.open {
                continue;
            }
            let current = key(node, h(u));
            let entry = (f64::from_bits(k1), f64::from_bits(k2));
            if entry != current {
                if entry < current {
                    self.push(u, current);
                }
                continue; // a lower entry of the same area is queued
            }
            self.expanded += 1;
            space.neighbours(u, &mut out);
            if node.g > node.rhs {
                // Overconsistent: its cost is now known; offer it to the neighbours.
                let g = node.rhs;
                self.nodes[u].g = g;
                self.nodes[u].open = false;
                for s in &out {
                    let v = s.to;
                    self.touch(req, v);
                    if v == req.start || blocked(v) {
                        continue;
                    }
                    let c = g + step_cost(req, s.length, s.cost, v);
                    if c < self.nodes[v].rhs {
                        self.nodes[v].rhs = c;
                        self.settle_membership(v, h);
                    }
                }
            } else {
                // Underconsistent: its cost rose; those that took it as their best predecessor
                // look again.
                let old = node.g;
                self.nodes[u].g = f64::INFINITY;
                self.settle_membership(u, h);
                for s in &out {
                    let v = s.to;
                    if v == req.start || blocked(v) {
                        continue;
                    }
                    if self.nodes[v].rhs == old + step_cost(req, s.length, s.cost, v) {
                        self.nodes[v].rhs = self.lookahead(space, req, v, &mut steps);
                        self.settle_membership(v, h);
                    }
                }
            }
        }
        self.steps = steps;
    }

    /// rhs(a): 0 at the start, ∞ when blocked, else the least g(p) + step over its
    /// predecessors.
    fn lookahead<S: Space + ?Sized>(
        &self,
        space: &S,
        req: &PlanRequest,
        a: AreaId,
        steps: &mut Vec<Step>,
    ) -> f64 {
        if a == req.start {
            return 0.0;
        }
        if req.blocked.is_some_and(|b| b[a]) {
            return f64::INFINITY;
        }
        let mut best = f64::INFINITY;
        for s in self.root_out.iter().filter(|s| s.to == a) {
            best = best.min(step_cost(req, s.length, s.cost, a));
        }
        space.neighbours(a, steps);
        for s in steps.iter() {
            let g = self.nodes[s.to].g;
            if g.is_finite() {
                best = best.min(g + step_cost(req, s.length, s.cost, a));
            }
        }
        best
    }

    /// Queues `a` with its current key when it is inconsistent, and takes it out otherwise.
    fn settle_membership(&mut self, a: AreaId, h: &impl Fn(AreaId) -> f64) {
        let node = self.nodes[a];
        self.nodes[a].open = node.g != node.rhs;
        if node.g != node.rhs {
            self.push(a, key(node, h(a)));
        }
    }

    fn push(&mut self, a: AreaId, (k1, k2): (f64, f64)) {
        self.heap.push(Reverse((k1.to_bits(), k2.to_bits(), a as u32)));
    }

    /// Re-keys the queue for this query's heuristic: every open area once, and the changed
    /// areas that have become inconsistent.
    fn requeue(&mut self, h: &impl Fn(AreaId) -> f64, changed: &[AreaId]) {
        // `query` only grows (a fresh start does not reset it), so that stamps left by an
        // earlier search never match.
        self.query = self.query.wrapping_add(1);
        if self.query == 0 {
            self.nodes.values_mut().for_each(|n| n.stamp = 0);
            self.query = 1;
        }
        let q = self.query;
        let mut open: Vec<u32> = std::mem::take(&mut self.heap).into_iter().map(|Reverse(e)| e.2).collect();
        open.extend(changed.iter().map(|&a| a as u32));
        let mut entries = Vec::with_capacity(open.len());
        for a in open {
            let a = a as usize;
            let node = &mut self.nodes[a];
            if node.stamp == q {
                continue;
            }
            node.stamp = q;
            node.open = node.g != node.rhs;
            if node.open {
                let (k1, k2) = key(*node, h(a));
                entries.push(Reverse((k1.to_bits(), k2.to_bits(), a as u32)));
            }
        }
        self.heap = BinaryHeap::from(entries);
    }

    /// The path back from the goal, by least g(p) + step, ties to the lowest id.
    fn read_back<S: Space + ?Sized>(&mut self, space: &S, req: &PlanRequest) -> Option<Path> {
        let mut steps = std::mem::take(&mut self.steps);
        let mut areas = vec![req.goal];
        let mut a = req.goal;
        while a != req.start {
            let mut best = (f64::INFINITY, usize::MAX);
            let mut consider = |c: f64, p: AreaId| {
                if c < best.0 || (c == best.0 && p < best.1) {
                    best = (c, p);
                }
            };
            for s in self.root_out.iter().filter(|s| s.to == a) {
                consider(step_cost(req, s.length, s.cost, a), req.start);
            }
            space.neighbours(a, &mut steps);
            for s in steps.iter() {
                let g = self.nodes[s.to].g;
                if g.is_finite() {
                    consider(g + step_cost(req, s.length, s.cost, a), s.to);
                }
            }
            // g falls strictly along the way back; a longer walk means a broken search.
            if best.1 == usize::MAX || areas.len() > self.nodes.len() {
                self.steps = steps;
                return None;
            }
            a = best.1;
            areas.push(a);
        }
        areas.reverse();
        let length = path_length(space, &areas, &mut steps);
        self.steps = steps;
        Some(Path { areas, length, cost: self.nodes[req.goal].g, expanded: self.expanded })
    }
}

/// What an area's entry cost depends on: its gain's bits (0 without a gain map) and whether
/// it is blocked.
#[inline]
fn seen(req: &PlanRequest, a: AreaId) -> (u32, bool) {
    (req.gain.map_or(0, |g| g[a].to_bits()), req.blocked.is_some_and(|b| b[a]))
}

/// (min(g, rhs) + h, min(g, rhs)).
#[inline]
fn key(node: Node, h: f64) -> (f64, f64) {
    let m = node.g.min(node.rhs);
    (m + h, m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Point2;
    use crate::plan::{AStar, GainBound};
    use crate::space::GridSpace;
    use proptest::prelude::*;

    /// A square grid of `width` columns, walls where `walls` says.
    fn walled(walls: &[bool], width: usize, res: f64) -> GridSpace {
        use crate::space::Occupancy;
        let occ = walls.iter().map(|&w| if w { Occupancy::Occupied } else { Occupancy::Free }).collect();
        GridSpace::new(width, walls.len() / width, res, Point2::default(), occ, Default::default()).unwrap()
    }

    fn request<'a>(start: AreaId, goal: AreaId, gain: &'a [f32], blocked: &'a [bool]) -> PlanRequest<'a> {
        PlanRequest {
            start,
            goal,
            gain: Some(gain),
            blocked: Some(blocked),
            gain_weight: 2.0,
            gain_bound: None,
        }
    }

    #[test]
    fn a_kept_search_follows_cost_changes() {
        let g = GridSpace::from_ascii(&["........", "........", "........"], 1.0, Point2::default(), ".", "")
            .unwrap();
        let (s, t) = (g.id(0, 1), g.id(7, 1));
        let mut gain = vec![1.0f32; g.len()];
        let mut blocked = vec![false; g.len()];
        let mut lpa = Lifelong::new();
        let first = lpa.plan(&g, &request(s, t, &gain, &blocked)).unwrap().unwrap();
        assert!((first.cost - 7.0).abs() < 1e-9, "{}", first.cost);
        // Wall off the middle row but one cell: the path must bend, and cost more.
        let mut changed = Vec::new();
        for i in 2..6 {
            blocked[g.id(i, 1)] = true;
            gain[g.id(i, 0)] = 0.0;
            changed.extend([g.id(i, 1), g.id(i, 0)]);
        }
        lpa.note_changes(Some(&changed));
        let second = lpa.plan(&g, &request(s, t, &gain, &blocked)).unwrap().unwrap();
        let fresh = AStar::new().plan(&g, &request(s, t, &gain, &blocked)).unwrap().unwrap();
        assert!((second.cost - fresh.cost).abs() < 1e-9, "{} vs {}", second.cost, fresh.cost);
        assert!(second.cost > first.cost + 0.5);
        assert!(second.areas.iter().all(|&a| !blocked[a]));
        // The goal moves only: nothing changed, the kept search answers.
        lpa.note_changes(Some(&[]));
        let third = lpa.plan(&g, &request(s, g.id(7, 2), &gain, &blocked)).unwrap().unwrap();
        let again = Lifelong::new().plan(&g, &request(s, g.id(7, 2), &gain, &blocked)).unwrap().unwrap();
        assert_eq!(third.areas, again.areas);
    }

    #[test]
    fn a_change_near_the_goal_re_expands_little() {
        let rows = vec![".".repeat(60); 30];
        let rows: Vec<&str> = rows.iter().map(String::as_str).collect();
        let g = GridSpace::from_ascii(&rows, 1.0, Point2::default(), ".", "").unwrap();
        let (s, t) = (g.id(2, 15), g.id(55, 15));
        let mut gain = vec![0.3f32; g.len()];
        let blocked = vec![false; g.len()];
        let mut lpa = Lifelong::new();
        lpa.plan(&g, &request(s, t, &gain, &blocked)).unwrap().unwrap();
        let mut changed = Vec::new();
        for j in 12..19 {
            for i in 50..58 {
                gain[g.id(i, j)] = 0.9;
                changed.push(g.id(i, j));
            }
        }
        let goal = g.id(54, 16);
        lpa.note_changes(Some(&changed));
        let kept = lpa.plan(&g, &request(s, goal, &gain, &blocked)).unwrap().unwrap();
        let fresh = Lifelong::new().plan(&g, &request(s, goal, &gain, &blocked)).unwrap().unwrap();
        assert_eq!(kept.areas, fresh.areas);
        assert!(kept.expanded * 4 < fresh.expanded, "{} vs {}", kept.expanded, fresh.expanded);
    }

    #[test]
    fn unreachable_and_blocked_goals_have_no_path() {
        let g = GridSpace::from_ascii(&["..#..", "..#.."], 1.0, Point2::default(), ".", "").unwrap();
        let gain = vec![1.0f32; g.len()];
        let mut blocked = vec![false; g.len()];
        let mut lpa = Lifelong::new();
        assert!(lpa.plan(&g, &request(g.id(0, 0), g.id(4, 0), &gain, &blocked)).unwrap().is_none());
        blocked[g.id(1, 1)] = true;
        let req = request(g.id(0, 0), g.id(1, 1), &gain, &blocked);
        lpa.note_changes(Some(&[g.id(1, 1)]));
        assert!(lpa.plan(&g, &req).unwrap().is_none());
        let bad = request(g.id(0, 0), 99, &gain, &blocked);
        assert!(matches!(lpa.plan(&g, &bad), Err(PlanError::BadArea { .. })));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Every cost a fresh start settles is the fixed point g = min(g(p) + step) to the
        /// last bit, as Bellman–Ford iterated to a standstill gives it.
        #[test]
        fn settled_costs_are_the_fixed_point(
            walls in proptest::collection::vec(proptest::bool::weighted(0.15), 400),
            gains in proptest::collection::vec(0.0f32..=1.0, 400),
            plateau in proptest::bool::ANY,
            start in 0usize..400,
            goal in 0usize..400,
        ) {
            let g = walled(&walls, 20, 0.1);
            prop_assume!(g.passable(start));
            let gain: Vec<f32> = if plateau { vec![1.0; 400] } else { gains };
            let blocked = vec![false; 400];
            let req = request(start, goal, &gain, &blocked);
            let mut lpa = Lifelong::new();
            lpa.plan(&g, &req).unwrap();
            let mut fixed = vec![f64::INFINITY; 400];
            fixed[start] = 0.0;
            let mut steps = Vec::new();
            loop {
                let mut moved = false;
                for a in 0..400 {
                    g.neighbours(a, &mut steps);
                    for s in &steps {
                        let c = fixed[s.to] + step_cost(&req, s.length, s.cost, a);
                        if a != start && g.passable(a) && c < fixed[a] {
                            fixed[a] = c;
                            moved = true;
                        }
                    }
                }
                if !moved {
                    break;
                }
            }
            for (a, want) in fixed.iter().enumerate() {
                let node = lpa.nodes[a];
                if node.g.is_finite() && node.g == node.rhs {
                    prop_assert_eq!(node.g.to_bits(), want.to_bits(), "area {}", a);
                }
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(96))]
        /// Over a sequence of goal moves and cost changes, the kept search gives the path of a
        /// fresh search (area for area) and the cost of A*.
        #[test]
        fn a_kept_search_equals_a_fresh_one(
            walls in proptest::collection::vec(proptest::bool::weighted(0.2), 256),
            gains in proptest::collection::vec(proptest::collection::vec(0.0f32..=1.0, 256), 4),
            plateaus in proptest::collection::vec(proptest::bool::ANY, 4),
            crops in proptest::collection::vec(proptest::collection::vec(proptest::bool::weighted(0.08), 256), 4),
            goals in proptest::collection::vec(0usize..256, 4),
            start in 0usize..256,
            bounded in proptest::bool::ANY,
        ) {
            let g = walled(&walls, 16, 0.5);
            let mut lpa = Lifelong::new();
            let mut astar = AStar::new();
            let mut prev: Option<(Vec<f32>, Vec<bool>)> = None;
            for k in 0..4 {
                // Half the rounds: a map of equal gains, where many paths tie.
                let mut gain: Vec<f32> = if plateaus[k] { vec![1.0; 256] } else { gains[k].clone() };
                // As in the live loop: a region of interest around the goal that moves, with
                // the gain at most λ = 0.3 outside it, and the heuristic that bound gives.
                let centre = g.centre(goals[k]);
                let bound = GainBound { centre, radius: 2.0, max_gain: 0.3 };
                if bounded {
                    for (a, v) in gain.iter_mut().enumerate() {
                        if g.centre(a).dist(centre) > 2.0 {
                            *v = v.min(0.3);
                        }
                    }
                }
                let blocked = crops[k].clone();
                let changed: Vec<AreaId> = match &prev {
                    Some((pg, pb)) => (0..256).filter(|&a| pg[a] != gain[a] || pb[a] != blocked[a]).collect(),
                    None => Vec::new(),
                };
                let mut req = request(start, goals[k], &gain, &blocked);
                req.gain_bound = bounded.then_some(bound);
                lpa.note_changes(Some(&changed));
                let kept = lpa.plan(&g, &req).unwrap();
                let fresh = Lifelong::new().plan(&g, &req).unwrap();
                let reference = astar.plan(&g, &req).unwrap();
                prop_assert_eq!(kept.is_some(), reference.is_some());
                if let (Some(kept), Some(fresh), Some(reference)) = (kept, fresh, reference) {
                    prop_assert_eq!(&kept.areas, &fresh.areas);
                    prop_assert!((kept.cost - reference.cost).abs() < 1e-9, "{} vs {}", kept.cost, reference.cost);
                }
                prev = Some((gain, blocked));
            }
        }
    }
}
