//! The spanning forest of a system's elements, rooted at centres, built once and shared by every kernel.

use super::GROUND;

/// A spanning forest of the graph whose vertices are DOFs and whose edges are elements between two DOFs
/// (elements to the [`GROUND`] only add to a diagonal and do not shape it), with an elimination order.
///
/// Each component is rooted at a centre (the middle of a longest path): elimination then runs up all
/// branches side by side, so a chain's sweeps are chains of dependent operations half as long.
#[derive(Clone, Debug, PartialEq)]
pub struct Forest {
    /// DOFs, every child before its parent (leaves first, roots last).
    pub(super) order: Vec<usize>,
    /// Parent of each DOF, [`GROUND`] for roots.
    pub(super) parent: Vec<usize>,
    /// True when the edges have no loop (parallel edges between the same two DOFs are one edge).
    is_tree: bool,
    /// True when it is a forest of chains (no DOF has more than two neighbours).
    chains: bool,
}

impl Forest {
    /// The forest of `n` DOFs and the `edges` (pairs of DOFs, [`GROUND`] allowed at either end). Edges
    /// closing a loop are left out of the forest and make [`Forest::is_tree`] false. O(N + E) (times the
    /// degree of a DOF, to merge parallel edges).
    pub fn new(n: usize, edges: impl IntoIterator<Item = (usize, usize)>) -> Forest {
        let adj = Adjacency::new(n, edges);
        let pairs = adj.next.len() / 2;
        let roots = centres(&adj);
        let mut parent = vec![GROUND; n];
        let mut seen = vec![false; n];
        let mut order = Vec::with_capacity(n);
        for &root in &roots {
            seen[root] = true;
            let mut head = order.len();
            order.push(root);
            while head < order.len() {
                let x = order[head];
                head += 1;
                for &y in adj.of(x) {
                    if !seen[y] {
                        seen[y] = true;
                        parent[y] = x;
                        order.push(y);
                    }
                }
            }
        }
        order.reverse();
        let chains = (0..n).all(|x| adj.of(x).len() <= 2);
        Forest { order, parent, is_tree: pairs == n - roots.len(), chains }
    }

    /// Number of DOFs.
    pub fn len(&self) -> usize {
        self.parent.len()
    }

    /// True when there are no DOFs.
    pub fn is_empty(&self) -> bool {
        self.parent.is_empty()
    }

    /// True when every component is a chain (no DOF with more than two neighbours): the sweeps' steps then
    /// alternate between the two halves of each chain.
    pub fn is_chains(&self) -> bool {
        self.chains
    }

    /// True when the edges form a forest: elimination in [`Forest::order`] is exact and creates no fill-in.
    pub fn is_tree(&self) -> bool {
        self.is_tree
    }

    /// DOFs, every child before its parent.
    pub fn order(&self) -> &[usize] {
        &self.order
    }

    /// Parent of each DOF, [`GROUND`] for roots.
    pub fn parents(&self) -> &[usize] {
        &self.parent
    }

    /// The child end of an edge between `a` and `b` of the forest, which carries the edge's off-diagonal
    /// value; `None` when an end is the ground or the edge is not in the forest (an edge left out of
    /// [`Forest::new`] as zero, or one closing a loop).
    pub fn child(&self, a: usize, b: usize) -> Option<usize> {
        if a == GROUND || b == GROUND {
            None
        } else if self.parent[a] == b {
            Some(a)
        } else if self.parent[b] == a {
            Some(b)
        } else {
            None
        }
    }
}

/// The neighbours of each DOF in one array (no allocation per DOF: systems reach 10^5 DOFs), parallel
/// edges merged, in the order of their first edge (which fixes the order of elimination among siblings).
struct Adjacency {
    /// `next[start[x]..start[x + 1]]` are the neighbours of x.
    start: Vec<usize>,
    next: Vec<usize>,
}

impl Adjacency {
    fn new(n: usize, edges: impl IntoIterator<Item = (usize, usize)>) -> Adjacency {
        let inner: Vec<(usize, usize)> =
            edges.into_iter().filter(|&(a, b)| a != GROUND && b != GROUND && a != b).collect();
        let mut start = vec![0; n + 1];
        for &(a, b) in &inner {
            start[a + 1] += 1;
            start[b + 1] += 1;
        }
        for x in 0..n {
            start[x + 1] += start[x];
        }
        let mut fill = start.clone();
        let mut next = vec![0; start[n]];
        for &(a, b) in &inner {
            next[fill[a]] = b;
            fill[a] += 1;
            next[fill[b]] = a;
            fill[b] += 1;
        }
        // Merge parallel edges in place, keeping first occurrences (degrees are small).
        let mut kept = 0;
        for x in 0..n {
            let first = kept;
            for k in start[x]..start[x + 1] {
                let y = next[k];
                if !next[first..kept].contains(&y) {
                    next[kept] = y;
                    kept += 1;
                }
            }
            start[x] = first;
        }
        start[n] = kept;
        next.truncate(kept);
        Adjacency { start, next }
    }

    fn of(&self, x: usize) -> &[usize] {
        &self.next[self.start[x]..self.start[x + 1]]
    }
}

/// A centre of each component of `adj`, in the order of the components' lowest DOFs: the middle of the
/// path between the DOF farthest from the lowest one and the DOF farthest from that one.
fn centres(adj: &Adjacency) -> Vec<usize> {
    let n = adj.start.len() - 1;
    let mut roots = Vec::new();
    // The last search that reached each DOF (0: none yet): no pass to reset marks between searches.
    let mut reached = vec![0_usize; n];
    let mut search = 0;
    let mut from = vec![GROUND; n];
    let mut queue = Vec::with_capacity(n);
    // Breadth-first search from `s` within its component: returns the last (farthest) DOF reached.
    let mut bfs = |s: usize, from: &mut Vec<usize>, reached: &mut Vec<usize>| {
        search += 1;
        queue.clear();
        queue.push(s);
        reached[s] = search;
        from[s] = GROUND;
        let mut head = 0;
        while head < queue.len() {
            let x = queue[head];
            head += 1;
            for &y in adj.of(x) {
                if reached[y] != search {
                    reached[y] = search;
                    from[y] = x;
                    queue.push(y);
                }
            }
        }
        queue[queue.len() - 1]
    };
    for s in 0..n {
        if reached[s] != 0 {
            continue;
        }
        let far = bfs(s, &mut from, &mut reached);
        let other = bfs(far, &mut from, &mut reached);
        // Walk half-way back along the path other -> far.
        let mut length = 0;
        let mut x = other;
        while from[x] != GROUND {
            x = from[x];
            length += 1;
        }
        let mut centre = other;
        for _ in 0..length / 2 {
            centre = from[centre];
        }
        roots.push(centre);
    }
    roots
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chain_is_rooted_at_its_centre() {
        let f = Forest::new(5, [(0, 1), (1, 2), (2, 3), (3, 4), (4, GROUND)]);
        assert!(f.is_tree());
        assert_eq!(f.parents()[2], GROUND);
        assert_eq!(*f.order().last().unwrap(), 2);
        assert_eq!(f.child(1, 2), Some(1));
        assert_eq!(f.child(3, 2), Some(3));
        assert_eq!(f.child(4, GROUND), None);
    }

    #[test]
    fn parallel_edges_are_one_and_loops_are_found() {
        let f = Forest::new(3, [(0, 1), (1, 0), (1, 2)]);
        assert!(f.is_tree());
        let f = Forest::new(3, [(0, 1), (1, 2), (2, 0)]);
        assert!(!f.is_tree());
        // Two components, an isolated DOF among them.
        let f = Forest::new(4, [(0, 1), (2, GROUND)]);
        assert!(f.is_tree());
        assert_eq!(f.parents().iter().filter(|&&p| p == GROUND).count(), 3);
    }
}
