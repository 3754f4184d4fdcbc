//! Labels of the pixel-lattice method: equal to a brute-force nearest seed (exact distances,
//! ties to the smallest id) on small cases, identical for 1 and 2 threads.

use vorocosm::lattice::cut::PlaneLattice;
use vorocosm::lattice::{IndexBox, Labeller, LatticeSpec, Neighbourhood, PixelGrid, VolumeScan};
use vorocosm::prelude::*;
use vorocosm::sections::plane::Plane;

fn scan_labels(l: &Labeller, spec: &LatticeSpec, nbh: Neighbourhood) -> (Vec<u32>, Vec<u8>) {
    let scan = VolumeScan {
        labeller: l,
        spec,
        range: IndexBox::all(spec),
        neighbourhood: nbh,
    };
    let (mut lab, mut face) = (Vec::new(), Vec::new());
    scan.run(|ly| {
        lab.extend_from_slice(ly.labels);
        face.extend_from_slice(ly.face);
        Ok(())
    })
    .unwrap();
    (lab, face)
}

#[test]
fn poisson_labels_equal_brute_force_walls_and_periodic() {
    for periodic in [false, true] {
        let d = if periodic {
            Domain::periodic([0.0; 3], [1.0, 1.5, 0.75])
        } else {
            Domain::walls([0.0; 3], [1.0, 1.5, 0.75])
        };
        let s = SeedSet::poisson(150, &d.bounds, 5).unwrap();
        let l = Labeller::new(&s.xyz, &d).unwrap();
        let spec = LatticeSpec::new(d.bounds, 17, PixelGrid::Nodes).unwrap();
        let (lab, _) = scan_labels(&l, &spec, Neighbourhood::Six);
        let p = spec.pixels;
        for z in 0..p {
            for i in 0..p {
                for j in 0..p {
                    let x = spec.point(i, j, z);
                    assert_eq!(
                        lab[(z * p + i) * p + j],
                        l.label_brute_force(&x),
                        "periodic {periodic}, point {x:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn ties_go_to_the_smallest_id_and_match_brute_force() {
    // SC seeds at (i + 1/2)/4: binary coordinates, so lattice points j/8 lie exactly on faces,
    // edges and vertices of the cubes.
    let d = Domain::cube(1.0);
    let s = SeedSet::lattice(Lattice::Sc, 4, &d.bounds).unwrap();
    let l = Labeller::new(&s.xyz, &d).unwrap();
    let spec = LatticeSpec::new(d.bounds, 9, PixelGrid::Nodes).unwrap();
    let (lab, face) = scan_labels(&l, &spec, Neighbourhood::Six);
    let p = 9;
    let mut ties = 0;
    for z in 0..p {
        for i in 0..p {
            for j in 0..p {
                let x = spec.point(i, j, z);
                let got = lab[(z * p + i) * p + j];
                assert_eq!(got, l.label_brute_force(&x), "{x:?}");
                // The smallest id among the exactly nearest seeds.
                let d2 = |q: &[f64; 3]| (0..3).map(|k| (x[k] - q[k]).powi(2)).sum::<f64>();
                let m = s.xyz.iter().map(d2).fold(f64::INFINITY, f64::min);
                let tied: Vec<usize> = (0..s.len()).filter(|&k| d2(&s.xyz[k]) == m).collect();
                assert_eq!(got as usize, tied[0], "{x:?}");
                if tied.len() > 1 {
                    ties += 1;
                }
            }
        }
    }
    assert!(ties > 300, "{ties}");
    // The point (0.25, 0.125, 0.125) is on the face between the seeds i = 0 and i = 1 (ids 0
    // and 16): it goes to 0, and it is a face pixel (its +x neighbour belongs to 16).
    let k = (spec.nearest_index(2, 0.125) * p + 2) * p + 1;
    assert_eq!(lab[k], 0);
    assert_eq!(face[k], 1);
}

#[test]
fn plane_lattice_labels_equal_brute_force() {
    let d = Domain::cube(1.0);
    let s = SeedSet::poisson(200, &d.bounds, 8).unwrap();
    let l = Labeller::new(&s.xyz, &d).unwrap();
    let spec = LatticeSpec::new(d.bounds, 40, PixelGrid::Nodes).unwrap();
    for pl in [
        Plane::axis(1, 0.3).unwrap(),
        Plane::new([0.3, -0.5, 0.8], 0.2).unwrap(),
    ] {
        let lat = PlaneLattice::new(&pl, &spec).unwrap();
        let lab = lat.label(&l);
        let mut inside = 0;
        for a in 0..lat.n[0] {
            for b in 0..lat.n[1] {
                let x = lat.point(a, b);
                let got = lab[a * lat.n[1] + b];
                if d.bounds.contains(&x) {
                    inside += 1;
                    assert_eq!(got, l.label_brute_force(&x));
                } else {
                    assert_eq!(got, vorocosm::lattice::NO_LABEL);
                }
            }
        }
        assert!(inside > 1000);
    }
}

#[test]
fn one_and_two_threads_give_identical_labels_and_faces() {
    let d = Domain::cube(2.0);
    let s = SeedSet::poisson(3000, &d.bounds, 3).unwrap();
    let l = Labeller::new(&s.xyz, &d).unwrap();
    let spec = LatticeSpec::new(d.bounds, 48, PixelGrid::Centres).unwrap();
    let run = |threads: usize, nbh| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| scan_labels(&l, &spec, nbh))
    };
    for nbh in [Neighbourhood::Six, Neighbourhood::TwentySix] {
        let a = run(1, nbh);
        let b = run(2, nbh);
        assert_eq!(a.0, b.0);
        assert_eq!(a.1, b.1);
    }
    let pl = PlaneLattice::new(&Plane::new([1.0, 2.0, 3.0], 4.0).unwrap(), &spec).unwrap();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| pl.label(&l));
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap()
        .install(|| pl.label(&l));
    assert_eq!(one, two);
}

#[test]
fn face_pixels_with_26_neighbours_include_those_with_6() {
    let d = Domain::cube(1.0);
    let s = SeedSet::poisson(100, &d.bounds, 2).unwrap();
    let l = Labeller::new(&s.xyz, &d).unwrap();
    let spec = LatticeSpec::new(d.bounds, 30, PixelGrid::Nodes).unwrap();
    let (_, f6) = scan_labels(&l, &spec, Neighbourhood::Six);
    let (_, f26) = scan_labels(&l, &spec, Neighbourhood::TwentySix);
    assert!(f6.iter().zip(&f26).all(|(a, b)| a <= b));
    let (n6, n26) = (
        f6.iter().map(|&x| x as usize).sum::<usize>(),
        f26.iter().map(|&x| x as usize).sum::<usize>(),
    );
    assert!(n26 > n6 && n6 > 0, "{n6} {n26}");
}
