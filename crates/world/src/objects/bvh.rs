//! A bounding-volume hierarchy over triangles: binned SAH build (Wald 2007,
//! "On fast Construction of SAH-based Bounding Volume Hierarchies"), flattened
//! depth first so that the left child follows its parent; the same nodes are
//! traversed on the CPU here and on the GPU (`lib/objects.wgsl`).

/// Triangles a leaf holds at most.
pub const LEAF_TRIANGLES: usize = 4;
/// SAH bins per axis.
const BINS: usize = 12;
/// Traversal stack depth both traversals carry; the build keeps the tree within it.
pub const STACK_DEPTH: usize = 48;

/// One node: a leaf (`count` > 0) holds triangles `first .. first + count`
/// of [`Bvh::order`]'s order; an inner node (`count` = 0) has its left child
/// next in the array and its right child at `first`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Node {
    pub min: [f32; 3],
    pub first: u32,
    pub max: [f32; 3],
    pub count: u32,
}

#[derive(Debug, Clone, Default)]
pub struct Bvh {
    pub nodes: Vec<Node>,
    /// The triangles' indices in leaf order.
    pub order: Vec<u32>,
}

#[derive(Clone, Copy)]
struct Aabb {
    min: [f32; 3],
    max: [f32; 3],
}

impl Aabb {
    const EMPTY: Aabb = Aabb { min: [f32::INFINITY; 3], max: [f32::NEG_INFINITY; 3] };
    fn grow(&mut self, o: &Aabb) {
        for k in 0..3 {
            self.min[k] = self.min[k].min(o.min[k]);
            self.max[k] = self.max[k].max(o.max[k]);
        }
    }
    fn grow_point(&mut self, p: [f32; 3]) {
        for k in 0..3 {
            self.min[k] = self.min[k].min(p[k]);
            self.max[k] = self.max[k].max(p[k]);
        }
    }
    fn area(&self) -> f32 {
        let e: [f32; 3] = std::array::from_fn(|k| (self.max[k] - self.min[k]).max(0.0));
        e[0] * e[1] + e[1] * e[2] + e[2] * e[0]
    }
}

impl Bvh {
    /// The hierarchy over `triangles` (world positions).
    pub fn build(triangles: &[[[f32; 3]; 3]]) -> Bvh {
        let n = triangles.len();
        let mut bvh = Bvh { nodes: Vec::with_capacity(2 * n / LEAF_TRIANGLES + 1), order: (0..n as u32).collect() };
        if n == 0 {
            return bvh;
        }
        let boxes: Vec<Aabb> = triangles
            .iter()
            .map(|t| {
                let mut b = Aabb::EMPTY;
                t.iter().for_each(|v| b.grow_point(*v));
                b
            })
            .collect();
        let centres: Vec<[f32; 3]> = boxes.iter().map(|b| std::array::from_fn(|k| 0.5 * (b.min[k] + b.max[k]))).collect();
        bvh.split(&boxes, &centres, 0, n, 0);
        bvh
    }

    /// Builds the node for order[lo..hi] at the end of `nodes`; returns its index.
    fn split(&mut self, boxes: &[Aabb], centres: &[[f32; 3]], lo: usize, hi: usize, depth: usize) -> usize {
        let mut bounds = Aabb::EMPTY;
        let mut cbounds = Aabb::EMPTY;
        for &i in &self.order[lo..hi] {
            bounds.grow(&boxes[i as usize]);
            cbounds.grow_point(centres[i as usize]);
        }
        let index = self.nodes.len();
        self.nodes.push(Node { min: bounds.min, first: lo as u32, max: bounds.max, count: (hi - lo) as u32 });
        let count = hi - lo;
        if count <= LEAF_TRIANGLES {
            return index;
        }
        // The best binned SAH split over the three axes.
        let mut best: Option<(f32, usize, f32)> = None;
        for axis in 0..3 {
            let (c0, c1) = (cbounds.min[axis], cbounds.max[axis]);
            if c1 - c0 <= 0.0 {
                continue;
            }
            let scale = BINS as f32 / (c1 - c0);
            let bin_of = |c: f32| (((c - c0) * scale) as usize).min(BINS - 1);
            let mut bin_box = [Aabb::EMPTY; BINS];
            let mut bin_count = [0usize; BINS];
            for &i in &self.order[lo..hi] {
                let b = bin_of(centres[i as usize][axis]);
                bin_box[b].grow(&boxes[i as usize]);
                bin_count[b] += 1;
            }
            // Sweep from the right, then from the left.
            let mut right_area = [0.0f32; BINS];
            let mut right_count = [0usize; BINS];
            let (mut acc, mut cnt) = (Aabb::EMPTY, 0);
            for b in (1..BINS).rev() {
                acc.grow(&bin_box[b]);
                cnt += bin_count[b];
                right_area[b] = acc.area();
                right_count[b] = cnt;
            }
            let (mut acc, mut cnt) = (Aabb::EMPTY, 0);
            for b in 0..BINS - 1 {
                acc.grow(&bin_box[b]);
                cnt += bin_count[b];
                if cnt == 0 || right_count[b + 1] == 0 {
                    continue;
                }
                let cost = acc.area() * cnt as f32 + right_area[b + 1] * right_count[b + 1] as f32;
                if best.is_none_or(|(c, _, _)| cost < c) {
                    best = Some((cost, axis, c0 + (b + 1) as f32 / scale));
                }
            }
        }
        let leaf_cost = bounds.area() * count as f32;
        if depth >= STACK_DEPTH - 2 {
            // The traversal stacks' depth: what is left stays one (large) leaf.
            return index;
        }
        let mid = match best {
            // A leaf when splitting does not pay (up to twice the leaf size).
            Some((cost, _, _)) if cost >= leaf_cost && count <= 2 * LEAF_TRIANGLES => return index,
            Some((_, axis, plane)) => {
                let slice = &mut self.order[lo..hi];
                let mut k = 0;
                for j in 0..slice.len() {
                    if centres[slice[j] as usize][axis] < plane {
                        slice.swap(j, k);
                        k += 1;
                    }
                }
                lo + k
            }
            // Coincident centres: split the list in half.
            None => lo + count / 2,
        };
        let mid = if mid == lo || mid == hi { lo + count / 2 } else { mid };
        self.nodes[index].count = 0;
        self.split(boxes, centres, lo, mid, depth + 1);
        let right = self.split(boxes, centres, mid, hi, depth + 1);
        self.nodes[index].first = right as u32;
        index
    }

    /// The nearest hit t in (t_min, t_max) of o + t d with the triangles
    /// (`hit(tri, t_max)` intersects one triangle, returning its t below t_max),
    /// and the triangle's index.
    pub fn traverse(&self, o: [f64; 3], d: [f64; 3], t_max: f64, mut hit: impl FnMut(u32, f64) -> Option<f64>) -> Option<(f64, u32)> {
        if self.nodes.is_empty() {
            return None;
        }
        let inv = d.map(|v| 1.0 / v);
        let mut best: Option<(f64, u32)> = None;
        let mut t_best = t_max;
        let mut stack = [0u32; STACK_DEPTH];
        let mut sp = 1;
        while sp > 0 {
            sp -= 1;
            let node = self.nodes[stack[sp] as usize];
            if slab(&node, o, inv) >= t_best {
                continue;
            }
            if node.count > 0 {
                for &tri in &self.order[node.first as usize..(node.first + node.count) as usize] {
                    if let Some(t) = hit(tri, t_best) {
                        t_best = t;
                        best = Some((t, tri));
                    }
                }
            } else {
                let left = stack[sp] + 1;
                stack[sp] = node.first;
                stack[sp + 1] = left;
                sp += 2;
            }
        }
        best
    }
}

/// The entry distance of a ray into a node's box (∞ when it misses; ≥ 0).
fn slab(n: &Node, o: [f64; 3], inv: [f64; 3]) -> f64 {
    let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
    for k in 0..3 {
        let a = (n.min[k] as f64 - o[k]) * inv[k];
        let b = (n.max[k] as f64 - o[k]) * inv[k];
        let (lo, hi) = if a < b { (a, b) } else { (b, a) };
        // NaN (0 · ∞ on a box face) keeps the other axes' interval.
        if lo > t0 {
            t0 = lo;
        }
        if hi < t1 {
            t1 = hi;
        }
    }
    if t0 <= t1 {
        t0
    } else {
        f64::INFINITY
    }
}
