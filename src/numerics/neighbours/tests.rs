//! The lists against a brute-force search, open and periodic, in 2D and 3D.

use super::*;
use crate::particles::Vector;
use proptest::prelude::*;

fn brute<const D: usize>(
    pos: &[Vector<D>],
    dom: &Domain<D>,
    i: usize,
    range: std::ops::Range<usize>,
    r: f64,
) -> Vec<u32> {
    let mut v: Vec<u32> =
        range.filter(|&j| j != i && dom.displacement(&pos[i], &pos[j]).norm() < r).map(|j| j as u32).collect();
    v.sort();
    v
}

fn check<const D: usize>(pos: Vec<Vector<D>>, n_fluid: usize, dom: Domain<D>, r: f64) {
    let mut nl = NeighbourLists::new(r, dom, &pos, n_fluid);
    nl.update(&pos, n_fluid);
    for i in 0..n_fluid {
        let mut got = nl.fluid_fluid.row(i).to_vec();
        got.sort();
        assert_eq!(got, brute(&pos, &dom, i, 0..n_fluid, r), "fluid-fluid row {i}");
        let mut got = nl.fluid_wall.row(i).to_vec();
        got.sort();
        assert_eq!(got, brute(&pos, &dom, i, n_fluid..pos.len(), r), "fluid-wall row {i}");
    }
    // the active walls' rows are the full wall's; every other wall
    // particle has no fluid within reach
    let mut k = 0;
    for w in 0..pos.len() - n_fluid {
        let want = brute(&pos, &dom, n_fluid + w, 0..n_fluid, r);
        if nl.active_walls.get(k) == Some(&(w as u32)) {
            let mut got = nl.wall_fluid.row(k).to_vec();
            got.sort();
            assert_eq!(got, want, "wall-fluid row {w}");
            k += 1;
        } else {
            assert!(want.is_empty(), "wall {w} has fluid within reach but is not active");
        }
    }
    assert_eq!(k, nl.active_walls.len());
}

fn cloud<const D: usize>(coords: &[f64], snap: bool, cell: f64) -> Vec<Vector<D>> {
    coords
        .chunks(D)
        .filter(|c| c.len() == D)
        .map(|c| {
            // snapping puts many particles exactly on cell edges
            Vector::<D>::from_iterator(c.iter().map(|&v| if snap { (v / cell).round() * cell } else { v }))
        })
        .collect()
}

/// With a skin, every pair closer than the radius stays listed while no
/// particle has moved more than skin/2, and the lists rebuild after.
#[test]
fn verlet_lists_keep_every_close_pair() {
    let mut s = 17u64;
    let mut rnd = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s % 1_000_000) as f64 / 1_000_000.0 - 0.5
    };
    let mut pos: Vec<Vector<2>> = (0..400).map(|_| Vector::<2>::new(rnd(), rnd())).collect();
    let (r, skin) = (0.1, 0.02);
    let dom = Domain::open(Vector::<2>::repeat(-1.0));
    let mut nl = NeighbourLists::with_skin(r, skin, dom, &pos, 300);
    assert!(nl.update(&pos, 300));
    for step in 0..40 {
        for x in pos.iter_mut().take(300) {
            *x += Vector::<2>::new(rnd(), rnd()) * 0.004;
        }
        let rebuilt = nl.update(&pos, 300);
        let _ = (step, rebuilt);
        for i in 0..300 {
            let want = brute(&pos, &dom, i, 0..300, r);
            let got = nl.fluid_fluid.row(i);
            assert!(want.iter().all(|j| got.contains(j)), "missing pair at step {step}");
            let want = brute(&pos, &dom, i, 300..400, r);
            assert!(want.iter().all(|j| nl.fluid_wall.row(i).contains(j)));
        }
    }
    assert!(nl.builds > 1 && nl.builds < 40, "builds {}", nl.builds);
}

/// The active wall set follows the fluid: a wall particle enters it
/// when a fluid particle comes within radius + skin, and is released
/// when none is left there; the first build releases every wall
/// particle outside it, and with `all_walls_active` every wall is in it.
#[test]
fn active_walls_follow_the_fluid() {
    let (r, skin) = (1.0, 0.2);
    // wall particles at x = 0, 1, ..., 9 on y = 0; one fluid particle above x = 0
    let mut pos = vec![Vector::<2>::new(0.0, 0.5)];
    pos.extend((0..10).map(|k| Vector::<2>::new(k as f64, 0.0)));
    let dom = Domain::open(Vector::<2>::repeat(-5.0));
    let mut nl = NeighbourLists::with_skin(r, skin, dom, &pos, 1);
    nl.update(&pos, 1);
    assert_eq!(nl.active_walls, vec![0, 1]);
    assert_eq!(nl.released_walls, (2..10).collect::<Vec<u32>>());
    assert_eq!(nl.wall_fluid.rows(), 2);
    nl.released_walls.clear(); // as the wall-state pass does
    pos[0] = Vector::<2>::new(5.0, 0.5);
    assert!(nl.update(&pos, 1));
    assert_eq!(nl.active_walls, vec![4, 5, 6]);
    assert_eq!(nl.released_walls, vec![0, 1]);
    // releases accumulate until the wall-state pass takes them
    pos[0] = Vector::<2>::new(8.0, 0.5);
    assert!(nl.update(&pos, 1));
    assert_eq!(nl.active_walls, vec![7, 8, 9]);
    assert_eq!(nl.released_walls, vec![0, 1, 4, 5, 6]);
    nl.all_walls_active = true;
    nl.rebuild_from(&pos, 1);
    assert_eq!(nl.active_walls, (0..10).collect::<Vec<u32>>());
    assert!(nl.released_walls.is_empty());
    assert!(nl.wall_fluid.row(5).is_empty() && nl.wall_fluid.row(8) == [0]);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn matches_brute_force_2d(coords in prop::collection::vec(-1.0f64..1.0, 2..400),
                               nf in 1usize..150, snap in any::<bool>()) {
        let r = 0.23;
        let pos = cloud::<2>(&coords, snap, r / 2.0);
        let nf = nf.min(pos.len());
        check(pos, nf, Domain::open(Vector::<2>::repeat(-1.0)), r);
    }

    #[test]
    fn matches_brute_force_3d(coords in prop::collection::vec(-1.0f64..1.0, 3..600),
                               nf in 1usize..150, snap in any::<bool>()) {
        let r = 0.37;
        let pos = cloud::<3>(&coords, snap, r / 2.0);
        let nf = nf.min(pos.len());
        check(pos, nf, Domain::open(Vector::<3>::repeat(-1.0)), r);
    }

    #[test]
    fn matches_brute_force_periodic_2d(coords in prop::collection::vec(0.0f64..1.0, 2..400),
                                        nf in 1usize..150) {
        let r = 0.3;
        let pos = cloud::<2>(&coords, false, 1.0);
        let nf = nf.min(pos.len());
        let dom = Domain { lo: Vector::<2>::zeros(), length: Vector::<2>::repeat(1.0), periodic: [true, true] };
        check(pos, nf, dom, r);
    }

    #[test]
    fn matches_brute_force_periodic_x_3d(coords in prop::collection::vec(0.0f64..1.0, 3..600),
                                          nf in 1usize..150) {
        let r = 0.3;
        let pos = cloud::<3>(&coords, false, 1.0);
        let nf = nf.min(pos.len());
        let dom = Domain { lo: Vector::<3>::zeros(), length: Vector::<3>::new(1.0, 1.0, f64::INFINITY), periodic: [true, true, false] };
        check(pos, nf, dom, r);
    }
}

/// Memory: after a build the lists keep at most 1/16 of unused index
/// capacity and 4 bytes per row, and the fluid grid holds nothing.
#[test]
fn lists_hold_little_more_than_their_entries() {
    let (nx, dx) = (60usize, 1.0);
    let mut pos: Vec<Vector<2>> =
        (0..nx * nx).map(|k| Vector::<2>::new((k % nx) as f64 * dx, (k / nx) as f64 * dx)).collect();
    let nf = pos.len();
    pos.extend((0..nx).map(|k| Vector::<2>::new(k as f64 * dx, -dx)));
    let dom = Domain::open(Vector::<2>::repeat(-10.0));
    let mut nl = NeighbourLists::with_skin(2.6 * dx, 0.39 * dx, dom, &pos, nf);
    for _ in 0..3 {
        nl.rebuild_from(&pos.clone(), nf);
        let entries = nl.fluid_fluid.total() + nl.fluid_wall.total() + nl.wall_fluid.total();
        let rows = nl.fluid_fluid.rows() + nl.fluid_wall.rows() + nl.wall_fluid.rows();
        let wall_grid = (pos.len() - nf) * 16;
        let reference = pos.len() * 16;
        let walls = (pos.len() - nf) * 9 + 64;
        let bound = entries * 4 * 17 / 16 + rows * 4 + wall_grid + reference + walls + 4096;
        assert!(nl.heap_bytes() <= bound, "{} bytes held, bound {bound}", nl.heap_bytes());
    }
}
