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
use std::time::Instant;

use glam::DVec3;
use serde::Deserialize;

pub use integrate::{Integrator, Scheme};
pub use path::{DiskCrossing, Ending, Face, MAX_CROSSINGS, Path};
use table::RayTable;
use table::legs::OrbitLegs;

use crate::spacetime::coordinate_direction;

/// A back-end ready to trace the rays of one observer.
#[derive(Clone, Debug)]
pub enum Tracer {
    /// Integrate every ray.
    Integrate(Integrator),
    /// Look rays up in a table built for the observer's radius and gravity strength.
    Table(Arc<RayTable>),
    /// Trace rays directly on the orbit legs of the gravity strength, at any radius.
    Legs(Arc<OrbitLegs>),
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
            Tracer::Legs(legs) => legs.trace(position, local),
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
            Tracer::Legs(legs) => legs.trace_each(position, locals, visit),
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
    /// Always the table back-end: a ray table of the observer's radius, or for small views
    /// the orbit legs it is read off, as for `Auto` (the sequence is refused where they
    /// cannot serve).
    Table,
}

/// How many tables [`TracerCache`] keeps (stereo eyes, and a few radii revisited).
const CACHED_TABLES: usize = 4;

/// The fewest first-pass rays of a view for which [`TracerCache`] makes a table of the
/// observer's radius; the rays of smaller views are traced on the orbit legs directly. A
/// table is 1,024 rows read off the legs; a ray costs a few hundred instructions more on
/// the legs than in a table. Measured on a frame of the fly-by (8 radii, adaptive
/// sampling; docs/PERFORMANCE.md), the legs take 14% fewer instructions at 32×24, as many
/// at 64×48 and 8% more at 96×72.
pub const TABLE_FROM_RAYS: u64 = 3_000;

/// A ray table [`TracerCache`] built: for which observer, and how long it took.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TableBuild {
    /// The observer radius.
    pub radius: f64,
    /// The gravity strength.
    pub strength: f64,
    /// Wall-clock seconds the build took.
    pub seconds: f64,
}

/// Chooses a back-end per observer, building ray tables as needed and keeping the last few
/// so that a sequence at a fixed radius (an orbit) builds its table once. Tables are made
/// from the orbit legs of their gravity strength ([`OrbitLegs`]), kept for every strength
/// seen, which serve every radius.
#[derive(Debug, Default)]
pub struct TracerCache {
    mode: TracerMode,
    integrator: Integrator,
    legs: Mutex<Vec<Arc<OrbitLegs>>>,
    tables: Mutex<Vec<Arc<RayTable>>>,
    /// The tables built since [`TracerCache::take_builds`] last emptied it.
    builds: Mutex<Vec<TableBuild>>,
}

/// Low bits of a radius's mantissa that [`table_radius`] rounds away.
const TABLE_RADIUS_DROPPED_BITS: u32 = 12;

/// The radius a ray table is built at for an observer at `radius`: `radius` rounded to 41
/// significant bits (a relative step of 9·10⁻¹³, far below anything a picture shows).
/// Radii equal to rounding (an orbit's |position| wobbles in its last bits) so share one
/// table, and which table a frame uses depends on its own radius alone, never on the
/// frames rendered before it: every `--frames` range and every resume renders the same
/// bytes.
fn table_radius(radius: f64) -> f64 {
    let half = 1_u64 << (TABLE_RADIUS_DROPPED_BITS - 1);
    let bits = (radius.to_bits() + half) >> TABLE_RADIUS_DROPPED_BITS;
    f64::from_bits(bits << TABLE_RADIUS_DROPPED_BITS)
}

impl TracerCache {
    /// Back-ends for `mode`, integrating with `integrator`.
    pub fn new(mode: TracerMode, integrator: Integrator) -> TracerCache {
        TracerCache {
            mode,
            integrator,
            legs: Mutex::new(Vec::new()),
            tables: Mutex::new(Vec::new()),
            builds: Mutex::new(Vec::new()),
        }
    }

    /// Whether the table back-end will be used for an observer at `radius` in `strength`.
    pub fn uses_table(&self, radius: f64, strength: f64) -> bool {
        self.mode != TracerMode::Integrate && RayTable::serves(radius, strength)
    }

    /// The back-end for an observer at `position` in gravity strength `strength` whose
    /// view traces `rays` rays in its first pass: a ray table of its radius from
    /// [`TABLE_FROM_RAYS`] rays up, the orbit legs directly below. Which it is depends on
    /// the observer and the render's settings alone, never on what the cache holds, so
    /// that every `--frames` range and every resume renders the same bytes.
    pub fn for_observer(&self, position: DVec3, strength: f64, rays: u64) -> Tracer {
        let radius = position.length();
        if !self.uses_table(radius, strength) {
            return Tracer::Integrate(self.integrator);
        }
        if rays < TABLE_FROM_RAYS {
            return Tracer::Legs(self.legs_of(strength));
        }
        let radius = table_radius(radius);
        let mut tables = lock(&self.tables);
        let cached = tables
            .iter()
            .position(|t| t.radius() == radius && t.strength() == strength);
        let table = match cached {
            Some(i) => tables.remove(i),
            None => self.build(radius, strength),
        };
        tables.push(Arc::clone(&table));
        if tables.len() > CACHED_TABLES {
            tables.remove(0);
        }
        Tracer::Table(table)
    }

    /// The back-ends of the observers (position, gravity strength) of one render whose
    /// first pass traces `rays` rays, such as the instants of a motion-blurred frame: each
    /// as [`TracerCache::for_observer`] chooses when they all share one radius and
    /// strength (one table serves them all), else the orbit legs, which serve every radius,
    /// for each one a table could serve (a table per instant would cost more than the
    /// render).
    pub fn for_observers(&self, observers: &[(DVec3, f64)], rays: u64) -> Vec<Tracer> {
        let key =
            |&(position, strength): &(DVec3, f64)| (table_radius(position.length()), strength);
        let one_table = observers
            .windows(2)
            .all(|pair| key(&pair[0]) == key(&pair[1]));
        let rays = if one_table { rays } else { 0 };
        observers
            .iter()
            .map(|&(position, strength)| self.for_observer(position, strength, rays))
            .collect()
    }

    /// A new table for an observer at `radius` in `strength`, its build noted.
    fn build(&self, radius: f64, strength: f64) -> Arc<RayTable> {
        let started = Instant::now();
        let table = Arc::new(RayTable::from_legs(radius, &self.legs_of(strength)));
        lock(&self.builds).push(TableBuild {
            radius,
            strength,
            seconds: started.elapsed().as_secs_f64(),
        });
        table
    }

    /// The orbit legs of strength `strength`, made (with none of their legs yet) the first
    /// time it is seen.
    fn legs_of(&self, strength: f64) -> Arc<OrbitLegs> {
        let mut legs = lock(&self.legs);
        if let Some(found) = legs.iter().find(|l| l.strength() == strength) {
            return Arc::clone(found);
        }
        let made = Arc::new(OrbitLegs::new(strength));
        legs.push(Arc::clone(&made));
        made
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
    fn radii_equal_to_rounding_get_one_table_radius_close_to_theirs() {
        let step = 2.0_f64.powi(-(52 - TABLE_RADIUS_DROPPED_BITS as i32));
        for radius in [3.1_f64, 12.000000000001, 20.024984394500787, 1.0e4 + 0.3] {
            let snapped = table_radius(radius);
            assert!((snapped - radius).abs() <= radius * step, "{radius}");
            assert_eq!(table_radius(snapped), snapped, "a grid point stays");
        }
        // Radii on the grid (few significant bits) wobbled by a few ulps either way.
        for radius in [2.0_f64, 12.0, 37.25, 1.0e4] {
            for ulps in 1..64 {
                for wobbled in [radius.to_bits() + ulps, radius.to_bits() - ulps] {
                    assert_eq!(table_radius(f64::from_bits(wobbled)), radius, "{radius}");
                }
            }
        }
        // An orbit at r = 12 whose |position| wobbles in its last bits: one radius.
        let orbit: Vec<f64> = (0..64)
            .map(|i| {
                let angle = f64::from(i) * 0.1;
                DVec3::new(12.0 * angle.cos(), 0.0, 12.0 * angle.sin()).length()
            })
            .collect();
        assert!(orbit.iter().any(|&r| r != 12.0), "the radii wobble");
        assert!(orbit.iter().all(|&r| table_radius(r) == 12.0), "{orbit:?}");
    }

    #[test]
    fn the_cache_reports_each_table_it_builds_once() {
        let cache = TracerCache::new(TracerMode::Auto, Integrator::default());
        let here = DVec3::new(0.0, 1.0, -20.0);
        assert!(matches!(
            cache.for_observer(here, 1.0, TABLE_FROM_RAYS),
            Tracer::Table(_)
        ));
        assert!(matches!(
            cache.for_observer(here, 1.0, TABLE_FROM_RAYS),
            Tracer::Table(_)
        ));
        let builds = cache.take_builds();
        assert_eq!(builds.len(), 1, "{builds:?}");
        assert_eq!(builds[0].strength, 1.0);
        assert!((builds[0].radius - here.length()).abs() < 1e-12 * here.length());
        assert!(builds[0].seconds > 0.0);
        assert!(
            cache.take_builds().is_empty(),
            "a second call starts afresh"
        );
        // Inside the photon sphere the table cannot serve: nothing is built.
        let near = DVec3::new(0.0, 0.0, -1.2);
        assert!(matches!(
            cache.for_observer(near, 1.0, TABLE_FROM_RAYS),
            Tracer::Integrate(_)
        ));
        assert!(cache.take_builds().is_empty());
    }

    #[test]
    fn small_views_trace_on_the_legs_with_no_table_and_share_the_legs_with_tables() {
        let cache = TracerCache::new(TracerMode::Auto, Integrator::default());
        let here = DVec3::new(0.0, 1.0, -20.0);
        let Tracer::Legs(small) = cache.for_observer(here, 1.0, TABLE_FROM_RAYS - 1) else {
            panic!("a view of fewer rays than a table pays for is traced on the legs");
        };
        assert!(cache.take_builds().is_empty(), "no table was made");
        let Tracer::Table(_) = cache.for_observer(here * 2.0, 1.0, TABLE_FROM_RAYS) else {
            panic!("a larger view gets a table");
        };
        let Tracer::Legs(again) = cache.for_observer(here * 3.0, 1.0, 1) else {
            panic!("a small view at another radius is traced on the legs too");
        };
        assert!(
            Arc::ptr_eq(&small, &again),
            "one set of legs per gravity strength"
        );
    }
}
