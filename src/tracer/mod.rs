//! Traces light backwards along null geodesics and reports what each ray meets as a
//! [`Path`] of events: disk-plane crossings, dust columns, and how the ray ended. The tracer
//! knows nothing of colours; the scene shades paths.
//!
//! Two back-ends give the same events: direct integration of each ray ([`integrate`]) and a
//! precomputed table of the rays of one static observer ([`table`]).

pub mod integrate;
pub mod medium;
pub mod path;
pub mod runge_kutta;
pub mod table;

use std::sync::{Arc, Mutex};

use glam::DVec3;
use serde::Deserialize;

pub use integrate::{Integrator, Scheme};
pub use path::{DiskCrossing, Ending, Face, MAX_CROSSINGS, Path};
use table::RayTable;

use crate::spacetime::coordinate_direction;

/// A back-end ready to trace the rays of one observer.
#[derive(Clone, Debug)]
pub enum Tracer {
    /// Integrate every ray.
    Integrate(Integrator),
    /// Look rays up in a table built for the observer's radius and gravity strength.
    Table(Arc<RayTable>),
}

impl Tracer {
    /// The path of the ray leaving the static observer at `position` in the unit
    /// local-frame direction `local`, in gravity strength `strength`.
    pub fn trace(&self, position: DVec3, local: DVec3, strength: f64) -> Path {
        match self {
            Tracer::Integrate(integrator) => {
                let direction = coordinate_direction(position, local, strength);
                integrator.trace(position, direction, strength)
            }
            Tracer::Table(table) => table.trace(position, local),
        }
    }

    /// The paths of the rays leaving `position` in the unit local-frame directions
    /// `locals`, passed to `visit` in order: the same paths as [`Tracer::trace`] gives,
    /// found faster by the table for many rays together.
    pub fn trace_each(
        &self,
        position: DVec3,
        locals: &[DVec3],
        strength: f64,
        mut visit: impl FnMut(&Path),
    ) {
        match self {
            Tracer::Integrate(_) => {
                for &local in locals {
                    visit(&self.trace(position, local, strength));
                }
            }
            Tracer::Table(table) => table.trace_each(position, locals, visit),
        }
    }
}

/// Which back-end a sequence asks for (the RON field `tracer`).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
pub enum TracerMode {
    /// The table wherever it can serve, integration elsewhere.
    #[default]
    Auto,
    /// Always integrate.
    Integrate,
    /// Always the table (the sequence is refused where it cannot serve).
    Table,
}

/// How many tables [`TracerCache`] keeps (one per gravity strength, a few strengths
/// revisited).
const CACHED_TABLES: usize = 4;

/// A ray table [`TracerCache`] made, for a gravity strength (its rows are integrated as
/// rays need them, so their time is in the frames').
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TableBuild {
    /// The gravity strength.
    pub strength: f64,
}

/// Chooses a back-end per observer, building a ray table per gravity strength as needed
/// (one table serves observers at every radius) and keeping the last few.
#[derive(Debug, Default)]
pub struct TracerCache {
    mode: TracerMode,
    integrator: Integrator,
    tables: Mutex<Vec<Arc<RayTable>>>,
    /// The tables built since [`TracerCache::take_builds`] last emptied it.
    builds: Mutex<Vec<TableBuild>>,
}

impl TracerCache {
    /// Back-ends for `mode`, integrating with `integrator`.
    pub fn new(mode: TracerMode, integrator: Integrator) -> TracerCache {
        TracerCache {
            mode,
            integrator,
            tables: Mutex::new(Vec::new()),
            builds: Mutex::new(Vec::new()),
        }
    }

    /// Whether the table back-end will be used for an observer at `radius` in `strength`.
    pub fn uses_table(&self, radius: f64, strength: f64) -> bool {
        self.mode != TracerMode::Integrate && RayTable::serves(radius, strength)
    }

    /// The back-end for an observer at `position` in gravity strength `strength`.
    pub fn for_observer(&self, position: DVec3, strength: f64) -> Tracer {
        if !self.uses_table(position.length(), strength) {
            return Tracer::Integrate(self.integrator);
        }
        let mut tables = lock(&self.tables);
        let cached = tables.iter().position(|t| t.strength() == strength);
        let table = match cached {
            Some(i) => tables.remove(i),
            None => self.build(strength),
        };
        tables.push(Arc::clone(&table));
        if tables.len() > CACHED_TABLES {
            tables.remove(0);
        }
        Tracer::Table(table)
    }

    /// A new table for `strength`, its build noted.
    fn build(&self, strength: f64) -> Arc<RayTable> {
        lock(&self.builds).push(TableBuild { strength });
        Arc::new(RayTable::build(strength))
    }

    /// The ray tables built since the last call (or since the cache was made), oldest
    /// first, for reporting what a frame cost.
    pub fn take_builds(&self) -> Vec<TableBuild> {
        std::mem::take(&mut *lock(&self.builds))
    }
}

/// Locks `mutex`, also when a panic elsewhere poisoned it (its data is still consistent:
/// every change to it is a single push or remove).
fn lock<T>(mutex: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    mutex
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cache_reports_each_table_it_builds_once() {
        let cache = TracerCache::new(TracerMode::Auto, Integrator::default());
        let here = DVec3::new(0.0, 1.0, -20.0);
        // One table for every radius.
        for position in [here, 2.0 * here, 0.2 * here] {
            assert!(matches!(
                cache.for_observer(position, 1.0),
                Tracer::Table(_)
            ));
        }
        let builds = cache.take_builds();
        assert_eq!(builds.len(), 1, "{builds:?}");
        assert_eq!(builds[0].strength, 1.0);
        assert!(
            cache.take_builds().is_empty(),
            "a second call starts afresh"
        );
        // Inside the photon sphere the table cannot serve: nothing is built.
        let near = DVec3::new(0.0, 0.0, -1.2);
        assert!(matches!(
            cache.for_observer(near, 1.0),
            Tracer::Integrate(_)
        ));
        assert!(cache.take_builds().is_empty());
    }
}
