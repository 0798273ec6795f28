//! The one hash behind every random choice of a render (a blurred pixel's instants, the
//! dither's grain): a choice is a hash of what it is for (pixel, frame, sample), so that
//! every `--frames` range, resume and thread count gives the same bytes.

/// A 64-bit finalising mix (the one of SplitMix64): every input bit changes about half the
/// output bits.
pub(crate) fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}
