//! Export and import of the DEM's evolving state (see [`crate::checkpoint`]).

use super::{Body, DemSystem};
use crate::checkpoint::{same_len, DemState, DiscState, Spring, StateError};
use crate::particles::Vector;

impl DemSystem {
    /// The evolving state: disc kinematics, forces of the last evaluation, contact history
    /// and contacts, removals, time and step counters.
    pub fn export_state(&self) -> DemState {
        let mut springs: Vec<Spring> =
            self.history.iter().map(|(&(a, b), xi)| Spring { a, b, displacement: [xi.x, xi.y] }).collect();
        springs.sort_by_key(|p| (p.a, p.b));
        DemState {
            discs: self
                .discs
                .iter()
                .map(|d| DiscState {
                    position: [d.position.x, d.position.y],
                    velocity: [d.velocity.x, d.velocity.y],
                    angle: d.angle,
                    angular_velocity: d.angular_velocity,
                    removed: d.is_removed(),
                })
                .collect(),
            forces: self.forces.iter().map(|f| [f.x, f.y]).collect(),
            torques: self.torques.clone(),
            forces_current: self.forces_current,
            springs,
            contacts: self.contacts.clone(),
            removals: self.removals.clone(),
            time: self.time,
            steps: self.steps,
            last_stats: self.last_stats,
            advance_start: self.advance_start.iter().map(|(u, w)| ([u.x, u.y], *w)).collect(),
        }
    }

    /// Restores a state exported from a system built from the same scene.
    pub fn import_state(&mut self, s: &DemState) -> Result<(), StateError> {
        let n = self.discs.len();
        same_len("dem.discs", s.discs.len(), n)?;
        // Forces are sized on the first evaluation: 0 or n entries.
        if !s.forces.is_empty() {
            same_len("dem.forces", s.forces.len(), n)?;
        }
        same_len("dem.torques", s.torques.len(), s.forces.len())?;
        if !s.advance_start.is_empty() {
            same_len("dem.advance_start", s.advance_start.len(), n)?;
        }
        let disc_index = |part: &str, k: usize| {
            if k < n {
                Ok(())
            } else {
                Err(StateError { part: part.into(), message: format!("names disc {k} of {n}") })
            }
        };
        for sp in &s.springs {
            disc_index("dem.springs", sp.b)?;
            if let Body::Disc(a) = sp.a {
                disc_index("dem.springs", a)?;
            }
        }
        for c in &s.contacts {
            disc_index("dem.contacts", c.b)?;
        }
        for r in &s.removals {
            disc_index("dem.removals", r.disc)?;
        }
        for (d, st) in self.discs.iter_mut().zip(&s.discs) {
            d.position = Vector::new(st.position[0], st.position[1]);
            d.velocity = Vector::new(st.velocity[0], st.velocity[1]);
            d.angle = st.angle;
            d.angular_velocity = st.angular_velocity;
            if st.removed {
                d.remove();
            }
        }
        self.forces = s.forces.iter().map(|f| Vector::new(f[0], f[1])).collect();
        self.torques = s.torques.clone();
        self.forces_current = s.forces_current;
        self.history =
            s.springs.iter().map(|sp| ((sp.a, sp.b), Vector::new(sp.displacement[0], sp.displacement[1]))).collect();
        self.previous_history.clear();
        self.contacts = s.contacts.clone();
        self.removals = s.removals.clone();
        self.time = s.time;
        self.steps = s.steps;
        self.last_stats = s.last_stats;
        self.advance_start = s.advance_start.iter().map(|(u, w)| (Vector::new(u[0], u[1]), *w)).collect();
        Ok(())
    }
}
