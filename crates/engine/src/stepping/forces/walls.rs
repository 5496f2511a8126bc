//! Grain–wall contacts (`flow.boundary_y = "walls"`): flat rigid walls at y = 0 and
//! y = L_Y, each a fixed body of the contact law with its normal into the box.

use super::{body_velocity, fixed_body_force, writes, HistoryView};
use crate::measure::observe::{Wall, WallContact};
use crate::state::grain::RADIUS;
use crate::stepping::Parts;
use granlift_contact::{ContactGeometry, Model, Vector};

impl Parts<'_> {
    /// The grain–wall contacts, grain by grain in index order (the active grains in their
    /// order under the ballistic scheme: a ballistic grain is farther than `d/2 + skin/2`
    /// from the walls).
    pub(super) fn wall_contacts<M: Model>(&mut self, law: M, stepping: bool, ballistic: bool) {
        let history = HistoryView::of(
            self.scene.law().keeps_history(),
            &self.state.history,
            &self.state.ids,
            self.config.run.dt,
            stepping,
        );
        let guard = self.scene.guard().1;
        let ly = self.config.system.ly;
        let p = &mut self.state.p;
        let mut max_overlap = self.meas.diagnostics.max_overlap_wall;
        let write = writes(&history);
        let walls = [
            (1.0, crate::state::history::WALL_LOW),
            (-1.0, crate::state::history::WALL_HIGH),
        ];
        let n = p.x.len();
        let histories = &mut self.scratch.history_writes;
        let ids = &self.state.ids;
        // Filled only while an observer of walls is attached.
        let mut log = self
            .scratch
            .observing_walls
            .then_some(&mut self.scratch.wall_log);
        if let Some(l) = log.as_deref_mut() {
            l.clear();
        }
        let mut each = |i: usize| {
            for (dist, (n, body)) in [p.y[i], ly - p.y[i]].into_iter().zip(walls) {
                let Some(g) = ContactGeometry::disk_surface(
                    dist,
                    Vector::new(0.0, n),
                    Vector::zeros(),
                    RADIUS,
                    1.0,
                    guard,
                ) else {
                    continue;
                };
                max_overlap = max_overlap.max(g.overlap);
                let vi = body_velocity([&p.vx, &p.vy, &p.omega], i);
                let (f, shear) = fixed_body_force(&law, &g, &vi, &history, (i, body));
                p.fx[i] += f.force.x;
                p.fy[i] += f.force.y;
                p.torque[i] += f.torque_i;
                if write {
                    histories.push(shear);
                }
                if let Some(log) = log.as_deref_mut() {
                    log.push(WallContact {
                        step: 0,
                        grain: ids.get(i).copied().unwrap_or(i as u32),
                        wall: if body == crate::state::history::WALL_LOW {
                            Wall::Lower
                        } else {
                            Wall::Upper
                        },
                        overlap: g.overlap,
                        normal_force: f.normal,
                        tangential_force: f.tangential.norm(),
                        fx: f.force.x,
                        fy: f.force.y,
                        sliding: f.sliding,
                    });
                }
            }
        };
        if ballistic {
            self.ballistic
                .active_list
                .iter()
                .for_each(|&i| each(i as usize));
        } else {
            (0..n).for_each(&mut each);
        }
        self.meas.diagnostics.max_overlap_wall = max_overlap;
    }
}
