//! The band's optimisation variables: the free poses' coordinates, then the intervals, in one
//! flat index space, and how to read and write a band through it.

use crate::band::Band;

/// Variable index of coordinate `c` (0 x, 1 y, 2 θ) of pose `i`, if that pose is free. The
/// first pose is the robot and the last the local goal, both fixed as in teb: a free end
/// would let the band shrink short of the goal, where no one it would meet can be seen.
pub(crate) fn pose_var(n: usize, i: usize, c: usize) -> Option<usize> {
    (i > 0 && i + 1 < n).then(|| 3 * (i - 1) + c)
}

/// Number of pose variables of an `n`-pose band.
pub(crate) fn pose_vars(n: usize) -> usize {
    3 * (n - 2)
}

pub(crate) fn dt_var(n: usize, k: usize) -> usize {
    pose_vars(n) + k
}

/// Where variable `var` of an `n`-pose band goes in the order that makes the normal equations
/// banded once every term reads consecutive poses only: interval `k` at `4k`, free pose `i`'s
/// coordinates just after interval `i − 1` (at `4(i − 1) + 1 + c`), so that a term over poses
/// `k ..= k + 2` and intervals `k, k + 1` spans at most 11 positions.
pub(crate) fn band_position(n: usize, var: usize) -> usize {
    if var < pose_vars(n) {
        let (i, c) = (var / 3 + 1, var % 3);
        4 * (i - 1) + 1 + c
    } else {
        4 * (var - pose_vars(n))
    }
}

pub(crate) fn get(b: &Band, var: usize) -> f64 {
    let n = b.poses.len();
    if var < pose_vars(n) {
        let (i, c) = (var / 3 + 1, var % 3);
        let p = b.poses[i];
        [p.position.x, p.position.y, p.theta_rad][c]
    } else {
        b.dts[var - pose_vars(n)]
    }
}

pub(crate) fn set(b: &mut Band, var: usize, v: f64) {
    let n = b.poses.len();
    if var < pose_vars(n) {
        let (i, c) = (var / 3 + 1, var % 3);
        let p = &mut b.poses[i];
        match c {
            0 => p.position.x = v,
            1 => p.position.y = v,
            _ => p.theta_rad = v,
        }
    } else {
        b.dts[var - pose_vars(n)] = v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_banded_order_is_a_permutation_with_each_interval_beside_its_poses() {
        for n in 3..50 {
            let nv = pose_vars(n) + n - 1;
            let mut seen = vec![false; nv];
            for v in 0..nv {
                let p = band_position(n, v);
                assert!(p < nv && !seen[p], "n {n}: variable {v} at {p}");
                seen[p] = true;
            }
            for k in 0..n - 1 {
                for i in [k, k + 1] {
                    for c in 0..3 {
                        if let Some(v) = pose_var(n, i, c) {
                            assert!(band_position(n, v).abs_diff(band_position(n, dt_var(n, k))) <= 7);
                        }
                    }
                }
            }
        }
    }
}
