//! A latitude/longitude grid painted on a sphere of directions, antialiased by box-filtering
//! the lines over each sample's footprint. The sky grid and the horizon grid both use it.

use glam::Vec3;

use super::footprint::Footprint;
use crate::rules::{Checked, colour, in_range, require};

/// Grid lines every `spacing` degrees of latitude and longitude, `width` degrees wide (an
/// angular width on the sphere, so meridians merge near the poles), over a background.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LatLongGrid {
    spacing: f32,
    width: f32,
    background: Vec3,
    lines: Vec3,
}

impl LatLongGrid {
    /// Lines every `spacing` degrees (from 0.1 to 90), `width` degrees wide (more than 0,
    /// less than the spacing), in the linear RGB colour `lines` over `background`.
    pub fn new(spacing: f32, width: f32, background: Vec3, lines: Vec3) -> Checked<LatLongGrid> {
        in_range(f64::from(spacing), (0.1, 90.0), "spacing")?;
        require(
            width > 0.0 && width < spacing,
            "width",
            format_args!("must be positive and less than the spacing ({spacing}), got {width}"),
        )?;
        Ok(LatLongGrid {
            spacing,
            width,
            background: colour(background, "background")?,
            lines: colour(lines, "lines")?,
        })
    }
}

/// Latitude (from +y, degrees in [-90, 90]) and longitude (degrees in (-180, 180], 0 at +z,
/// +90 towards -x) of a unit direction: the same convention as the equirectangular sky.
pub fn latitude_longitude(d: Vec3) -> (f32, f32) {
    let latitude = d.y.clamp(-1.0, 1.0).asin().to_degrees();
    let longitude = (-d.x).atan2(d.z).to_degrees();
    (latitude, longitude)
}

/// Difference of two longitudes in degrees, wrapped into [-180, 180].
fn longitude_difference(a: f32, b: f32) -> f32 {
    let d = a - b;
    d - 360.0 * (d / 360.0).round()
}

/// ∫₀^x of the line indicator (1 within `width` after every multiple of `spacing`).
fn cumulative_lines(x: f32, spacing: f32, width: f32) -> f32 {
    let cell = (x / spacing).floor();
    cell * width + (x - cell * spacing).min(width)
}

/// Fraction of the interval of length `extent` centred on `x` covered by lines of `width`
/// centred on the multiples of `spacing`: the exact box filter of the line pattern.
fn line_coverage(x: f32, extent: f32, spacing: f32, width: f32) -> f32 {
    let width = width.min(spacing);
    let shifted = x + 0.5 * width;
    if extent <= 1e-6 * spacing {
        let offset = shifted - spacing * (shifted / spacing).floor();
        return if offset < width { 1.0 } else { 0.0 };
    }
    let high = cumulative_lines(shifted + 0.5 * extent, spacing, width);
    let low = cumulative_lines(shifted - 0.5 * extent, spacing, width);
    ((high - low) / extent).clamp(0.0, 1.0)
}

impl LatLongGrid {
    /// The grid's colour seen over the footprint of a sample looking at direction `d`.
    pub fn colour(&self, d: Vec3, footprint: &Footprint) -> Vec3 {
        let (lat, lon) = latitude_longitude(d);
        let (lat_x, lon_x) = latitude_longitude((d + footprint.dx).normalize());
        let (lat_y, lon_y) = latitude_longitude((d + footprint.dy).normalize());
        let lat_extent = (lat_x - lat).abs() + (lat_y - lat).abs();
        let lon_extent =
            longitude_difference(lon_x, lon).abs() + longitude_difference(lon_y, lon).abs();
        let meridian_width = self.width / lat.to_radians().cos().max(1e-6);
        let parallels = line_coverage(lat, lat_extent, self.spacing, self.width);
        let meridians = line_coverage(lon, lon_extent, self.spacing, meridian_width);
        let coverage = 1.0 - (1.0 - parallels) * (1.0 - meridians);
        self.background.lerp(self.lines, coverage)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coverage_of_a_large_footprint_is_the_line_fraction() {
        let c = line_coverage(3.7, 1000.0, 10.0, 1.0);
        assert!((c - 0.1).abs() < 2e-3, "{c}");
    }

    #[test]
    fn coverage_is_one_on_a_line_and_zero_between_lines() {
        assert_eq!(line_coverage(0.1, 0.2, 10.0, 1.0), 1.0);
        assert_eq!(line_coverage(5.0, 0.2, 10.0, 1.0), 0.0);
        assert_eq!(line_coverage(-20.2, 0.0, 10.0, 1.0), 1.0);
        assert_eq!(line_coverage(-20.6, 0.0, 10.0, 1.0), 0.0);
    }

    #[test]
    fn coverage_of_a_half_covering_footprint_is_a_half() {
        // Footprint [0, 1] against the line [-0.5, 0.5]: half covered.
        let c = line_coverage(0.5, 1.0, 10.0, 1.0);
        assert!((c - 0.5).abs() < 1e-5, "{c}");
    }

    #[test]
    fn latitude_and_longitude_follow_the_sky_convention() {
        let close =
            |a: (f32, f32), b: (f32, f32)| (a.0 - b.0).abs() < 1e-4 && (a.1 - b.1).abs() < 1e-4;
        assert!(close(latitude_longitude(Vec3::Z), (0.0, 0.0)));
        assert!(close(latitude_longitude(-Vec3::X), (0.0, 90.0)));
        assert!(latitude_longitude(Vec3::Y).0 == 90.0);
        assert!((longitude_difference(179.0, -179.0) + 2.0).abs() < 1e-4);
    }
}
