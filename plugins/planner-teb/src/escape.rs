//! Getting out of the way ([`TebPlanner::escape`]): when no band along the plan is free of
//! collisions, short escape bands in every direction are optimised and the robot takes one
//! that stays free, or else the one that meets someone latest, unless standing still meets
//! them later still.

use socnav_core::KinematicInput;

use crate::band::Band;
use crate::candidates::{escape_bands, BandPool};
use crate::feasibility::{first_collision_s, Feasibility};
use crate::params::TebParams;
use crate::planner::TebPlanner;

/// No one: the forecast of a check against walls alone.
static NO_PEOPLE: socnav_core::Forecast = socnav_core::Forecast::EMPTY;

impl TebPlanner {
    /// When `band` first meets a wall or a person (widened by their σ) within the feasibility
    /// check's lookahead, if it does (teb's feasibility check).
    pub(crate) fn collides(&self, p: &TebParams, input: &KinematicInput<'_>, band: &Band) -> Option<f64> {
        let check = Feasibility {
            lookahead_s: p.feasibility_check_lookahead_s,
            radius_m: input.robot.radius_m,
            field: &self.field,
            forecast: input.forecast,
            now_s: input.robot.time_s,
            sigma_scale: p.feasibility_check_sigma_scale,
        };
        first_collision_s(band, &check)
    }

    /// Whether `band` touches a wall before the robot could brake to a stop (and replan). A
    /// wall is where it is; a forecast person may not be. So such a band is never taken,
    /// however late it meets someone — standing still never touches one. A contact later than
    /// that is left to the next cycles, as teb does.
    fn hits_wall(&self, p: &TebParams, input: &KinematicInput<'_>, band: &Band) -> bool {
        let braking_s = input.robot.forward_speed_mps().abs() / p.acc_lim_x + 2.0 * self.period_s;
        let walls = Feasibility {
            lookahead_s: braking_s.min(p.feasibility_check_lookahead_s),
            radius_m: input.robot.radius_m,
            field: &self.field,
            forecast: &NO_PEOPLE,
            now_s: input.robot.time_s,
            sigma_scale: 0.0,
        };
        first_collision_s(band, &walls).is_some()
    }

    /// Appends the escape bands to `pool`, optimises them into `ranked` (after the bands along
    /// the plan, none of them free), and returns the position in `ranked` of the band to take,
    /// or `None` where standing still is the least bad.
    ///
    /// Escaping the same way as last cycle is kept while that way stays free: turning back and
    /// forth between two ways out is slower than either. That band is optimised first, and
    /// when it stays free the other directions, which could not be chosen over it, are not
    /// optimised at all (the choice is the same; most escape cycles continue an escape).
    pub(crate) fn escape(
        &mut self,
        p: &TebParams,
        input: &KinematicInput<'_>,
        pool: &mut BandPool,
        ranked: &mut Vec<(f64, usize)>,
    ) -> Option<usize> {
        let robot = input.robot;
        let first_escape = ranked.len();
        let first_escape_band = pool.as_slice().len();
        let previous_escape = self.escape_heading_rad;
        escape_bands(robot.pose, previous_escape, p, pool);
        let escapes = first_escape_band..pool.as_slice().len();
        let mut optimise_into_ranked = |planner: &mut Self, i: usize, pool: &mut BandPool| {
            let band = &mut pool.as_mut_slice()[i];
            let own_line = [band.poses[0].position, band.poses[band.poses.len() - 1].position];
            let cost = planner.optimise(p, band, &own_line, input);
            if cost.is_finite() {
                ranked.push((cost, i));
            }
            cost.is_finite()
        };
        let mut rest = escapes.clone();
        if previous_escape.is_some() {
            let i = escapes.start;
            rest.start += 1;
            if optimise_into_ranked(self, i, pool) {
                let band = &pool.as_slice()[i];
                if !self.hits_wall(p, input, band) && self.collides(p, input, band).is_none() {
                    return Some(first_escape);
                }
            }
        }
        for i in rest {
            optimise_into_ranked(self, i, pool);
        }
        let bands = pool.as_slice();
        let mut times = std::mem::take(&mut self.first_contact_s);
        times.clear();
        times.extend(ranked.iter().map(|&(_, i)| {
            if self.hits_wall(p, input, &bands[i]) {
                f64::NEG_INFINITY
            } else {
                self.collides(p, input, &bands[i]).unwrap_or(f64::INFINITY)
            }
        }));
        let free = (first_escape..ranked.len()).filter(|&i| times[i] == f64::INFINITY);
        let free_escape = match free.clone().next() {
            Some(i) if previous_escape.is_some() && i == first_escape => Some(i),
            _ => free.min_by(|&a, &b| ranked[a].0.total_cmp(&ranked[b].0)),
        };
        self.standing.poses.clear();
        self.standing.poses.extend([robot.pose; 2]);
        self.standing.dts.clear();
        self.standing.dts.push(p.feasibility_check_lookahead_s);
        let standing_s = self.collides(p, input, &self.standing).unwrap_or(f64::INFINITY);
        let latest = (0..ranked.len()).max_by(|&a, &b| times[a].total_cmp(&times[b]));
        let chosen = free_escape.or(latest.filter(|&i| times[i] > standing_s));
        self.first_contact_s = times;
        chosen
    }
}

#[cfg(test)]
mod tests;
