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
