//! The band's times as cumulative variables (`time_variables = "cumulative"`): `T_q`, the time
//! at pose `q + 1`, in place of the interval `ΔT_q`, so that `ΔT_m = T_m − T_{m−1}`. The cost
//! is the same function of the band; what changes is what Levenberg–Marquardt steps in. A
//! pedestrian term on segment `k` reads the intervals before it only through their sum, its
//! start time `T_{k−1}`, so by the cumulative times it reads two, where by the intervals it
//! read `k + 1`: every term then reads consecutive poses and times, and the normal equations
//! are banded in [`crate::variables::band_position`]'s order.

use crate::band::Band;
use crate::variables::pose_vars;

/// Rewrites `jac`, a term's derivatives by the band's variables with the intervals among them,
/// into derivatives by the cumulative times: `∂r/∂T_q = ∂r/∂ΔT_q − ∂r/∂ΔT_{q+1}`. A time the
/// term does not depend on (the intervals before a pedestrian term's segment, whose
/// derivatives are one and the same) gets no entry. Each interval appears at most once in
/// `jac`, as both derivatives write them; `intervals` is scratch memory.
pub(super) fn by_cumulative_times(
    n: usize,
    jac: &mut Vec<(usize, [f64; 2])>,
    intervals: &mut Vec<(usize, [f64; 2])>,
) {
    let first = pose_vars(n);
    intervals.clear();
    jac.retain(|&(v, d)| {
        if v >= first {
            intervals.push((v - first, d));
            false
        } else {
            true
        }
    });
    if intervals.is_empty() {
        return;
    }
    intervals.sort_by_key(|e| e.0);
    let by_interval =
        |m: usize| intervals.binary_search_by_key(&m, |e| e.0).map_or([0.0; 2], |i| intervals[i].1);
    let mut last: Option<usize> = None;
    for &(m, _) in intervals.iter() {
        for q in [m.checked_sub(1), Some(m)].into_iter().flatten() {
            if last.is_some_and(|l| l >= q) {
                continue;
            }
            last = Some(q);
            let (this, next) = (by_interval(q), by_interval(q + 1));
            let d = [this[0] - next[0], this[1] - next[1]];
            if d != [0.0, 0.0] {
                jac.push((first + q, d));
            }
        }
    }
}

/// [`by_cumulative_times`] for a pedestrian term on segment `k ≥ 1` whose derivatives list
/// the first interval for every interval before the segment ([`super::shared_start`]): of
/// those, only `T_{k−1}` (the segment's start) and `T_k` (its end) are left, the times before
/// cancelling exactly. The same entries, bit for bit, as writing the intervals out first.
pub(super) fn shared_start_by_cumulative_times(n: usize, k: usize, jac: &mut Vec<(usize, [f64; 2])>) {
    let first = pose_vars(n);
    let (mut before, mut own) = ([0.0; 2], [0.0; 2]);
    jac.retain(|&(v, d)| {
        if v == first {
            before = d;
        } else if v == first + k {
            own = d;
        }
        v < first
    });
    for (q, d) in [(k - 1, [before[0] - own[0], before[1] - own[1]]), (k, [own[0] - 0.0, own[1] - 0.0])] {
        if d != [0.0, 0.0] {
            jac.push((first + q, d));
        }
    }
}

/// Writes out, for a pedestrian term on segment `k ≥ 1` ([`super::shared_start`]), the
/// derivative its first interval stands for on every interval before the segment: the
/// derivatives by the intervals in full.
pub(super) fn write_out_shared_start(n: usize, k: usize, jac: &mut Vec<(usize, [f64; 2])>) {
    let first = pose_vars(n);
    if let Some(&(_, d)) = jac.iter().find(|(v, _)| *v == first) {
        jac.extend((1..k).map(|m| (first + m, d)));
    }
}

/// Applies a step by the cumulative times to `band`'s intervals: `ΔT_m += δT_m − δT_{m−1}`
/// (a component that is not finite counts as no step, as for any other variable).
pub(super) fn step_intervals(n: usize, step: &[f64], band: &mut Band) {
    let first = pose_vars(n);
    let delta = |q: usize| {
        let s = step[first + q];
        if s.is_finite() {
            s
        } else {
            0.0
        }
    };
    for m in 0..n - 1 {
        band.dts[m] += delta(m) - m.checked_sub(1).map_or(0.0, delta);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::dt_var;

    #[test]
    fn a_pedestrian_terms_shared_start_time_becomes_two_times() {
        // n = 6 poses: a term on segment 3 reads intervals 0..=3, the first three through
        // the start time (all g0) and interval 3 itself (g1).
        let n = 6;
        let (g0, g1) = ([0.5, 0.0], [0.25, 0.0]);
        let mut jac = vec![
            (0, [1.0, 0.0]),
            (dt_var(n, 0), g0),
            (dt_var(n, 1), g0),
            (dt_var(n, 2), g0),
            (dt_var(n, 3), g1),
        ];
        by_cumulative_times(n, &mut jac, &mut Vec::new());
        // T_2 (the segment's start): g0 − g1; T_3 (its end): g1; nothing before.
        assert_eq!(jac, vec![(0, [1.0, 0.0]), (dt_var(n, 2), [0.25, 0.0]), (dt_var(n, 3), [0.25, 0.0])]);
    }

    proptest::proptest! {
        /// A pedestrian term's derivatives listed with the first interval for all before its
        /// segment, turned into the times, are those of the intervals written out, bit for bit.
        #[test]
        fn the_shared_start_by_the_times_is_the_written_out_one_bit_for_bit(
            k in 1usize..12,
            before in proptest::prop_oneof![proptest::strategy::Just(0.0), -2.0f64..2.0],
            own in proptest::prop_oneof![proptest::strategy::Just(0.0), -2.0f64..2.0],
        ) {
            let n = 14;
            let mut listed = vec![(0, [0.5, 0.0]), (1, [-0.25, 0.0])];
            for (m, d) in [(0, before), (k, own)] {
                if d != 0.0 {
                    listed.push((dt_var(n, m), [d, 0.0]));
                }
            }
            let mut written = listed.clone();
            write_out_shared_start(n, k, &mut written);
            by_cumulative_times(n, &mut written, &mut Vec::new());
            shared_start_by_cumulative_times(n, k, &mut listed);
            let bits = |j: &[(usize, [f64; 2])]| j.iter().map(|(v, d)| (*v, d[0].to_bits(), d[1].to_bits())).collect::<Vec<_>>();
            proptest::prop_assert_eq!(bits(&listed), bits(&written));
        }
    }

    #[test]
    fn the_derivatives_by_the_times_give_the_same_first_order_change() {
        // r changes by Σ ∂r/∂ΔT·δΔT for a step in the intervals, and by Σ ∂r/∂T·δT for the
        // same step in the times: equal for every step.
        let n = 7;
        let by_dt: Vec<(usize, [f64; 2])> =
            (0..n - 1).map(|m| (dt_var(n, m), [0.1 * m as f64 - 0.2, (m as f64).sin()])).collect();
        let mut by_t = by_dt.clone();
        by_cumulative_times(n, &mut by_t, &mut Vec::new());
        let step_t: Vec<f64> = (0..pose_vars(n) + n - 1).map(|v| ((v * 7 % 5) as f64 - 2.0) * 0.01).collect();
        let mut band = Band { poses: vec![socnav_core::Pose2::new(0.0, 0.0, 0.0); n], dts: vec![0.3; n - 1] };
        step_intervals(n, &step_t, &mut band);
        for row in 0..2 {
            let change_dt: f64 = by_dt.iter().map(|(v, d)| d[row] * (band.dts[v - pose_vars(n)] - 0.3)).sum();
            let change_t: f64 = by_t.iter().map(|(v, d)| d[row] * step_t[*v]).sum();
            assert!((change_dt - change_t).abs() < 1e-12, "row {row}: {change_dt} vs {change_t}");
        }
    }
}
