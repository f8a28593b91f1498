//! Every term's analytic derivatives against central differences of the term itself, on random
//! bands among walls and walking people, with limits low enough that every hinge is met.

use proptest::prelude::*;

use super::super::central_differences::DIFFERENCE_STEP;
use super::super::test_scenes::{field, forecast, params, wobbly_band, Fixture};
use super::super::TermList;

/// The derivative `jac` holds for `var` (none: zero).
fn entry(jac: &[(usize, [f64; 2])], var: usize) -> [f64; 2] {
    jac.iter().find(|(v, _)| *v == var).map_or([0.0; 2], |(_, d)| *d)
}

fn close(a: [f64; 2], b: [f64; 2], tolerance: f64) -> bool {
    (0..2).all(|r| (a[r] - b[r]).abs() <= tolerance * (1.0 + b[r].abs()))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    /// For every term of a random band whose residual is smooth where the band is (two step
    /// sizes of the central difference agree: no hinge, clamp or sign flip in between), the
    /// analytic derivatives are the differences', and they name only the term's variables.
    #[test]
    fn every_terms_derivatives_are_its_central_differences(
        wobble in proptest::collection::vec((-0.3f64..0.3, -0.3f64..0.3, -1.0f64..1.0, 0.05f64..0.8), 3..12),
        cells in proptest::collection::vec((0usize..60, 0usize..60), 0..8),
        people in proptest::collection::vec(((-0.5f64..4.0, -2.0f64..2.0), (-1.2f64..1.2, -1.2f64..1.2)), 0..4),
        age_s in 0.0f64..0.2,
        start_velocity in (-0.2f64..1.0, -1.0f64..1.0),
        holonomic in any::<bool>(),
        tight in any::<bool>(),
        fixed_times in any::<bool>(),
    ) {
        let n = wobble.len();
        let mut band = wobbly_band(&wobble);
        let mut p = params(tight);
        p.fix_pedestrian_times = fixed_times;
        let fixture = Fixture::new(p, field(&cells), forecast(&people, age_s), n);
        let scene = fixture.scene(start_velocity, holonomic);
        let mut list = TermList::default();
        scene.terms(&band, &mut list);
        let mut checked = 0;
        for (term, range) in &list.terms {
            let mut r = [0.0; 2];
            let m = scene.eval(term, &band, &mut r);
            if term.is_hinge() && r[..m].iter().all(|x| *x == 0.0) {
                continue;
            }
            let vars = &list.vars[range.clone()];
            let mut jac = Vec::new();
            scene.jacobian(term, &band, &mut jac);
            for (var, _) in &jac {
                prop_assert!(vars.contains(var), "{term:?}: variable {var} is not among {vars:?}");
            }
            // The optimiser's central differences at its step and at a finer one.
            let (mut coarse_jac, mut fine_jac) = (Vec::new(), Vec::new());
            scene.central_differences(term, vars, &mut band, DIFFERENCE_STEP, &mut coarse_jac);
            scene.central_differences(term, vars, &mut band, 1e-7, &mut fine_jac);
            for &var in vars {
                let (coarse, fine) = (entry(&coarse_jac, var), entry(&fine_jac, var));
                if !close(coarse, fine, 1e-4) {
                    continue; // a kink within the step: the difference is not a derivative
                }
                let analytic = entry(&jac, var);
                prop_assert!(
                    close(analytic, coarse, 2e-4),
                    "{term:?}, variable {var}: analytic {analytic:?}, differences {coarse:?} / {fine:?}"
                );
                checked += 1;
            }
        }
        prop_assert!(checked > 0);
    }
}
