//! Makes at build time the star table of the embedded catalogue (see
//! `src/scene/stars/table.rs`) and the cube map of the Milky Way glow (see
//! `src/scene/sky/glow_model.rs`), so that a render does not compute every star's direction
//! and cell, or every texel of the glow, when it starts.

use std::path::PathBuf;

#[path = "src/scene/sky/glow_model.rs"]
mod glow_model;
#[path = "src/scene/stars/table.rs"]
mod table;

/// The embedded catalogue, whose format `src/scene/stars/catalogue.rs` describes.
const CATALOGUE: &str = "data/hipparcos_hp10.bin";
/// Bytes of the catalogue's header: magic, version, star count.
const CATALOGUE_HEADER_LEN: usize = 12;

fn main() {
    println!("cargo::rerun-if-changed={CATALOGUE}");
    println!("cargo::rerun-if-changed=src/scene/stars/table.rs");
    println!("cargo::rerun-if-changed=src/scene/sky/glow_model.rs");
    let bytes = std::fs::read(CATALOGUE).expect("the star catalogue is readable");
    assert!(
        bytes.starts_with(b"LSTR") && bytes.len().is_multiple_of(table::RECORD_LEN),
        "{CATALOGUE} is not a star catalogue"
    );
    let stars: Vec<table::Star> = bytes[CATALOGUE_HEADER_LEN..]
        .chunks_exact(table::RECORD_LEN)
        .map(table::record)
        .collect();
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    std::fs::write(out.join("star_table.bin"), table::encode(&stars))
        .expect("the star table can be written");
    let glow = glow_model::tabulate(glow_model::glow);
    std::fs::write(out.join("milky_way_glow.bin"), glow).expect("the glow map can be written");
}
