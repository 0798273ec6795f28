//! A soft glow along the galactic plane, so that the star sky does not look empty: a band of
//! Gaussian latitude profile, brighter towards the galactic centre, with a central bulge and
//! a faint dark lane (the Great Rift) along the plane. An artistic model placed exactly:
//! the ICRS → galactic rotation is the one of the Hipparcos catalogue (ESA 1997, vol. 1, §1.5.3).

use std::sync::{Arc, OnceLock};

use super::cube_map::CubeMap;
pub use super::glow_model::{galactic_coordinates, glow};

/// The [`glow`] tabulated in the cube map of [`glow_map`], made by the build script.
const EMBEDDED_GLOW: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/milky_way_glow.bin"));

/// The [`glow`] tabulated in a cube map in the ICRS frame: the texels made by the build
/// script, read in place (nothing is computed or copied when a render starts).
pub fn glow_map() -> Arc<CubeMap> {
    static MAP: OnceLock<Arc<CubeMap>> = OnceLock::new();
    Arc::clone(MAP.get_or_init(|| Arc::new(CubeMap::from_bytes(EMBEDDED_GLOW))))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::stars::equatorial_direction;
    use glam::Vec3;

    fn icrs(ra_deg: f64, dec_deg: f64) -> Vec3 {
        equatorial_direction(ra_deg.to_radians(), dec_deg.to_radians()).as_vec3()
    }

    #[test]
    fn galactic_centre_and_pole_are_where_the_iau_puts_them() {
        // Galactic centre: RA 266.405°, Dec -28.936°; north pole: RA 192.859°, Dec 27.128°.
        let (l, b) = galactic_coordinates(icrs(266.405, -28.936));
        assert!(l.abs() < 0.01 && b.abs() < 0.01, "{l} {b}");
        let (_, b) = galactic_coordinates(icrs(192.859, 27.128));
        assert!((b - 90.0).abs() < 0.01, "{b}");
    }

    #[test]
    fn the_embedded_glow_map_is_the_glow_tabulated() {
        assert!(EMBEDDED_GLOW == super::super::glow_model::tabulate(glow).as_slice());
        let (map, direct) = (glow_map(), CubeMap::from_fn(glow));
        for d in [
            Vec3::X,
            Vec3::new(-0.3, 0.5, 0.8),
            Vec3::new(0.2, -0.9, -0.1),
        ] {
            assert_eq!(map.sample(d), direct.sample(d));
        }
    }

    #[test]
    fn glow_is_brightest_towards_the_centre_and_faint_at_the_poles() {
        let centre = glow(icrs(266.405, -33.0)).length();
        let anticentre = glow(icrs(86.405, 28.936)).length();
        let pole = glow(icrs(192.859, 27.128)).length();
        assert!(centre > 2.0 * anticentre && anticentre > 50.0 * pole);
    }
}
