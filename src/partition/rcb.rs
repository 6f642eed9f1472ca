//! Recursive coordinate bisection of weighted groups of units.
//!
//! A set of groups for the ranks `lo..hi` is cut across its longest extent (of the group
//! centroids) where the weight before the cut is nearest `(n/2) / n` of the whole (`n`
//! ranks, the left half gets `n/2`, so any number of ranks works); each side is cut again
//! for its ranks. Groups are sorted by coordinate and then by number, so every rank
//! computes the same partition.

use super::constraint::Groups;

/// The rank of every group.
pub(super) fn bisect(
    groups: &Groups,
    unit_weight: &[f64],
    unit_centroid: &[[f64; 3]],
    ranks: usize,
) -> Vec<u32> {
    let n = groups.count;
    let mut weight = vec![0.0; n];
    let mut centroid = vec![[0.0; 3]; n];
    let mut units = vec![0usize; n];
    for (u, &g) in groups.of_unit.iter().enumerate() {
        let g = g as usize;
        weight[g] += unit_weight[u];
        units[g] += 1;
        for k in 0..3 {
            centroid[g][k] += unit_centroid[u][k];
        }
    }
    for g in 0..n {
        centroid[g] = centroid[g].map(|x| x / units[g].max(1) as f64);
    }
    let mut order: Vec<u32> = (0..n as u32).collect();
    let mut rank = vec![0u32; n];
    let input = Input {
        weight: &weight,
        centroid: &centroid,
    };
    split(&input, &mut order, 0, ranks, &mut rank);
    rank
}

struct Input<'a> {
    weight: &'a [f64],
    centroid: &'a [[f64; 3]],
}

fn split(input: &Input, groups: &mut [u32], lo: usize, hi: usize, rank: &mut [u32]) {
    let n = hi - lo;
    if n == 1 || groups.is_empty() {
        for &g in groups.iter() {
            rank[g as usize] = lo as u32;
        }
        return;
    }
    let axis = longest_axis(input, groups);
    groups.sort_by(|&a, &b| {
        let (ca, cb) = (
            input.centroid[a as usize][axis],
            input.centroid[b as usize][axis],
        );
        ca.total_cmp(&cb).then(a.cmp(&b))
    });
    let left = n / 2;
    let total: f64 = groups.iter().map(|&g| input.weight[g as usize]).sum();
    let cut = cut_at(input, groups, total * left as f64 / n as f64);
    let (a, b) = groups.split_at_mut(cut);
    split(input, a, lo, lo + left, rank);
    split(input, b, lo + left, hi, rank);
}

/// The axis along which the group centroids spread most.
fn longest_axis(input: &Input, groups: &[u32]) -> usize {
    let mut min = [f64::INFINITY; 3];
    let mut max = [f64::NEG_INFINITY; 3];
    for &g in groups {
        let c = input.centroid[g as usize];
        for k in 0..3 {
            min[k] = min[k].min(c[k]);
            max[k] = max[k].max(c[k]);
        }
    }
    (0..3)
        .max_by(|&a, &b| {
            (max[a] - min[a])
                .total_cmp(&(max[b] - min[b]))
                .then(b.cmp(&a))
        })
        .unwrap_or(0)
}

/// The number of sorted groups whose weight comes nearest `target`.
fn cut_at(input: &Input, groups: &[u32], target: f64) -> usize {
    let mut before = 0.0;
    let mut best = (f64::INFINITY, 0);
    for (i, &g) in groups.iter().enumerate() {
        let miss = (before - target).abs();
        if miss < best.0 {
            best = (miss, i);
        }
        before += input.weight[g as usize];
    }
    if (before - target).abs() < best.0 {
        best.1 = groups.len();
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Ten equal groups along x: two ranks get five each, the cut across x.
    #[test]
    fn a_bar_is_cut_across_its_length() {
        let groups = Groups {
            of_unit: (0..10).collect(),
            count: 10,
            weight: vec![1.0; 10],
            of_constraint: Vec::new(),
        };
        let centroid: Vec<[f64; 3]> = (0..10)
            .map(|i| [i as f64, 0.1 * (i % 2) as f64, 0.0])
            .collect();
        let rank = bisect(&groups, &[1.0; 10], &centroid, 2);
        assert_eq!(rank, [0, 0, 0, 0, 0, 1, 1, 1, 1, 1]);
        // Three ranks: a third on the left, the rest halved.
        let rank = bisect(&groups, &[1.0; 10], &centroid, 3);
        assert_eq!(rank, [0, 0, 0, 1, 1, 1, 2, 2, 2, 2]);
    }
}
