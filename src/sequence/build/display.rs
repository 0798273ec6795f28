//! How 8-bit outputs show the film: metering, tone curve, saturation and bloom.

use super::{Context, Result};
use crate::color::tone::ToneMap;
use crate::render::bloom::Bloom;
use crate::render::display::Display;
use crate::scene::Scene;
use crate::scene::disk::DiskShading;
use crate::sequence::Comparison;
use crate::sequence::schema::{
    BloomConfig, DisplayConfig, default_bloom_radius, default_bloom_strength,
};

/// The display of 8-bit outputs. `Auto` bloom is on when `scene` or the `comparison` scene
/// has a blackbody disk.
pub fn display(
    ctx: &Context,
    config: &DisplayConfig,
    scene: &Scene,
    comparison: Option<&Comparison>,
) -> Result<Display> {
    if let Some(percentile) = config.auto_exposure {
        ctx.in_range(f64::from(percentile), 0.0, 100.0, "display.auto_exposure")?;
    }
    ctx.in_range(
        f64::from(config.saturation),
        0.0,
        10.0,
        "display.saturation",
    )?;
    if let ToneMap::Reinhard { white } = config.tone_map {
        ctx.in_range(f64::from(white), 1e-3, 1e6, "display.tone_map.white")?;
    }
    let has_blackbody_disk = |scene: &Scene| {
        scene
            .disk
            .as_ref()
            .is_some_and(|d| matches!(d.shading, DiskShading::Blackbody(_)))
    };
    let blackbody_disk =
        has_blackbody_disk(scene) || comparison.is_some_and(|c| has_blackbody_disk(&c.scene));
    let bloom = match config.bloom {
        BloomConfig::Off => None,
        BloomConfig::Auto if !blackbody_disk => None,
        BloomConfig::Auto => Some(Bloom {
            strength: default_bloom_strength(),
            radius: default_bloom_radius(),
        }),
        BloomConfig::On { strength, radius } => {
            ctx.in_range(f64::from(strength), 0.0, 1.0, "display.bloom.strength")?;
            ctx.in_range(f64::from(radius), 1e-4, 1.0, "display.bloom.radius")?;
            Some(Bloom { strength, radius })
        }
    };
    Ok(Display {
        bloom,
        auto_exposure: config.auto_exposure,
        tone_map: config.tone_map,
        saturation: config.saturation,
    })
}
