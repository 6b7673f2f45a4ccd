//! The grid finder against the reference sort finder: identical lists and h.

use sph1d::sph::neighbors::grid::{cyclic_descents, CellGrid};
use sph1d::sph::neighbors::{
    periodic_separation, GridFinder, NeighborFinder, SortFinder, SupportCounts,
};
use sph1d::testing::NeighborList;

/// SplitMix64: a seeded generator, so a failure can be replayed.
struct SplitMix(u64);

impl SplitMix {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Puts particles in position order with the grid's counting sort, then rotates the
/// slots by `rotate` so that the cyclic order does not start at x = 0.
fn ordered(position: Vec<f64>, length: f64, rotate: usize) -> (Vec<f64>, Vec<u32>) {
    let id: Vec<u32> = (0..position.len() as u32)
        .map(|i| i * 7 % 1_000_003)
        .collect();
    let order = CellGrid::default()
        .position_order(&position, &id, length)
        .to_vec();
    let mut x: Vec<f64> = order.iter().map(|&s| position[s as usize]).collect();
    let mut ids: Vec<u32> = order.iter().map(|&s| id[s as usize]).collect();
    x.rotate_left(rotate);
    ids.rotate_left(rotate);
    assert!(cyclic_descents(&x, &ids) <= 1);
    (x, ids)
}

fn assert_finders_agree(x: &[f64], id: &[u32], length: f64, k: usize, what: &str) {
    let n = x.len();
    let (mut h_sort, mut h_grid) = (vec![0.0; n], vec![0.0; n]);
    SortFinder.smoothing_lengths_into(x, id, length, k, &mut h_sort);
    GridFinder.smoothing_lengths_into(x, id, length, k, &mut h_grid);
    assert_eq!(h_sort, h_grid, "{what}: smoothing lengths differ (k = {k})");
    // The support counts: exact from the sort finder (walking out from each slot), the
    // same from the grid finder's windows but where slots tie at the support's edge,
    // which the grid's counts may include (they add zeros).
    let (mut c_sort, mut c_grid) = (SupportCounts::default(), SupportCounts::default());
    let mut h = vec![0.0; n];
    SortFinder.smoothing_lengths_and_counts_into(x, id, length, k, &mut h, &mut c_sort);
    GridFinder.smoothing_lengths_and_counts_into(x, id, length, k, &mut h, &mut c_grid);
    assert_eq!(
        h, h_sort,
        "{what}: smoothing lengths with the counts differ (k = {k})"
    );
    for i in 0..n {
        let (exact, grid) = (
            (c_sort.before[i], c_sort.after[i]),
            (c_grid.before[i], c_grid.after[i]),
        );
        let reach = 2.0 * h[i];
        let ties = |counted: u32, forward: bool| {
            let slot = if forward {
                (i + counted as usize) % n
            } else {
                (i + n - counted as usize) % n
            };
            periodic_separation(x[i], x[slot], length).abs() >= reach
        };
        let before_ok = grid.0 == exact.0 || (grid.0 == exact.0 + 1 && ties(grid.0, false));
        let after_ok = grid.1 == exact.1 || (grid.1 == exact.1 + 1 && ties(grid.1, true));
        assert!(
            before_ok && after_ok && grid.0 + grid.1 < k as u32,
            "{what}: support counts of slot {i}: grid {grid:?}, exact {exact:?} (k = {k})"
        );
    }
    let (mut l_sort, mut l_grid) = (NeighborList::default(), NeighborList::default());
    SortFinder.neighbor_lists_into(x, id, length, k, &mut l_sort);
    GridFinder.neighbor_lists_into(x, id, length, k, &mut l_grid);
    for i in 0..n {
        assert_eq!(
            l_sort.of(i),
            l_grid.of(i),
            "{what}: lists of slot {i} differ (k = {k})"
        );
        assert_eq!(l_sort.of(i).len(), k);
        assert!(
            !l_sort.of(i).contains(&(i as u32)),
            "{what}: slot {i} lists itself"
        );
    }
}

#[test]
fn random_positions_agree() {
    for (seed, n, length) in [(1u64, 300usize, 1.0), (2, 1000, 2.5), (3, 129, 0.1)] {
        let mut rng = SplitMix(seed);
        let position: Vec<f64> = (0..n).map(|_| rng.next_f64() * length).collect();
        let (x, id) = ordered(position, length, n / 3);
        for k in [2, 3, 8, 33, 64] {
            if 2 * k < n {
                assert_finders_agree(&x, &id, length, k, &format!("seed {seed}"));
            }
        }
    }
}

#[test]
fn lattice_with_exact_ties_agrees() {
    // A uniform lattice: the left and right neighbours are at equal distances, so the
    // tie-break by id decides, and both finders must decide alike.
    for (n, length) in [(200usize, 1.0), (256, 1.0), (3600, 1.0)] {
        let dx = length / n as f64;
        let position: Vec<f64> = (0..n).map(|i| i as f64 * dx).collect();
        let (x, id) = ordered(position, length, 17);
        for k in [2, 5, 16, 64] {
            assert_finders_agree(&x, &id, length, k, &format!("lattice n = {n}"));
        }
    }
}

#[test]
fn clusters_across_the_periodic_wrap_agree() {
    // Half the particles just above 0, half just below L: every list crosses the wrap.
    let mut rng = SplitMix(99);
    let length = 1.0;
    let position: Vec<f64> = (0..400)
        .map(|i| {
            let r = rng.next_f64() * 0.01;
            if i % 2 == 0 {
                r
            } else {
                length - 1e-9 - r
            }
        })
        .collect();
    let (x, id) = ordered(position, length, 0);
    for k in [2, 10, 64, 150] {
        assert_finders_agree(&x, &id, length, k, "wrap clusters");
    }
}

#[test]
fn sort_finder_does_not_need_order() {
    let mut rng = SplitMix(5);
    let n = 300;
    let x: Vec<f64> = (0..n).map(|_| rng.next_f64()).collect();
    let id: Vec<u32> = (0..n as u32).collect();
    let mut h = vec![0.0; n];
    SortFinder.smoothing_lengths_into(&x, &id, 1.0, 10, &mut h);
    let (xs, ids) = ordered(x.clone(), 1.0, 0);
    let mut h_sorted = vec![0.0; n];
    GridFinder.smoothing_lengths_into(&xs, &ids, 1.0, 10, &mut h_sorted);
    // Same particles, other slots: compare by position.
    for (i, &xi) in x.iter().enumerate() {
        let slot = xs.iter().position(|&v| v == xi).unwrap();
        assert_eq!(h[i], h_sorted[slot]);
    }
}

#[test]
fn lattice_density_from_finder_smoothing_lengths_is_exact() {
    use sph1d::sph::hydro::density_within_into;
    use sph1d::sph::kernel::CubicSpline;
    use sph1d::sph::neighbors::SupportCounts;
    let (n, length, rho0) = (3600usize, 1.0, 0.125);
    let dx = length / n as f64;
    let position: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) * dx).collect();
    let id: Vec<u32> = (0..n as u32).collect();
    let mass = vec![rho0 * dx; n];
    for k in [4, 8, 64] {
        let mut h = vec![0.0; n];
        let mut counts = SupportCounts::default();
        GridFinder.smoothing_lengths_and_counts_into(
            &position,
            &id,
            length,
            k,
            &mut h,
            &mut counts,
        );
        let mut density = vec![0.0; n];
        density_within_into(
            &CubicSpline,
            &position,
            &mass,
            &h,
            length,
            &counts,
            &mut density,
        );
        for (i, rho) in density.iter().enumerate() {
            assert!(
                (rho - rho0).abs() < 1e-10 * rho0,
                "k = {k}, slot {i}: {rho}"
            );
        }
    }
}
