//! The integration tests, in one test binary (one link step instead of one per file): the
//! physics against exact values, the two tracer back-ends against each other, and the
//! command line end to end with its files read back by decoders this project did not write.

mod common;

mod backends;
mod bad_input;
mod blackbody;
mod cli;
mod disk;
mod exr_attributes;
mod ffmpeg_faults;
mod format_doc;
mod geodesics;
mod guards;
mod input_bounds;
mod long_work;
mod motion;
mod quality;
mod reliability;
mod runs;
mod sequences;
mod shadow;
mod stars;
mod textures;
mod video;
