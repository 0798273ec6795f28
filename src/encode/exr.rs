//! OpenEXR frames for compositing: the film's linear, scene-referred values, unclipped and
//! without exposure or tone mapping, with optional render passes (emission split by source,
//! disk coordinates, sky STMap and escape directions, horizon mask).
//!
//! One single-part scan-line file per frame, channels in EXR's alphabetical order, line order
//! increasing Y, data window = display window = the film, pixel aspect 1, Rec.709 / sRGB
//! primaries with a D65 white in the `chromaticities` attribute, and the frame's rate, time
//! code and camera ([`attributes`]). A stereo pair may share one multi-view file: the left
//! eye is the default view with the usual names, the right eye's channels are the same
//! names prefixed `right.`, and the `multiView` attribute lists `left` and `right`. Nothing
//! depends on the clock, so the same film and settings always give the same bytes. Blocks
//! are built one at a time straight from the film and compressed on the calling thread (the
//! next frame renders meanwhile: a run keeps a frame in flight).

use std::io::{self, Seek, Write};
use std::path::Path;

use exr::block::lines::LineIndex;
use exr::block::writer::ChunksWriter;
use exr::block::{BlockIndex, UncompressedBlock};
use exr::math::Vec2;
use exr::meta::BlockDescription;
use exr::meta::attribute::{
    ChannelDescription, ChannelList, Chromaticities, Compression, LineOrder, SampleType, Text,
};
use exr::meta::header::{Header, LayerAttributes};
use exr::prelude::{SmallVec, f16};
use serde::Deserialize;

use super::FrameRate;
use super::atomic::write_atomically;
use crate::render::{Beauty, Film, Passes};
pub use attributes::FrameAttributes;

pub mod attributes;
mod canonical;

use canonical::sort_header_attributes;

/// Sample type of the colour channels (RGB, alpha, emission, horizon mask, disk order).
/// Data channels (disk radius and azimuth, sky coordinates and directions) are always f32.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq, Hash)]
pub enum ExrPrecision {
    /// 16-bit half floats: ample for light, half the size. Values beyond ±65504, the largest
    /// finite half, are written as ±65504 (never as infinities), and NaN as 0.
    #[default]
    Half,
    /// 32-bit floats.
    Float,
}

/// How the pixel blocks are compressed.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq, Hash)]
pub enum ExrCompression {
    /// Uncompressed scan lines: largest files, fastest to write.
    None,
    /// Lossless deflate in blocks of 16 lines (ZIP): the usual choice.
    #[default]
    Zip,
    /// Lossless wavelet compression in blocks of 32 lines (PIZ): good on noisy images.
    Piz,
    /// Lossy DCT compression in blocks of 32 lines (DWAA, default level 45). Only RGB channels
    /// (`R G B` and `*.R *.G *.B`) are compressed lossily; alpha and every data channel are
    /// stored losslessly. DWA codes the colour channels as half floats, so with either
    /// precision their values are clipped at ±32768 (its rounding could take values near
    /// the largest half, 65504, to infinity).
    Dwaa,
}

/// Groups of channels to write.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Hash)]
pub enum ExrPass {
    /// `R G B A`: the beauty image and its alpha. The colour is emission composited over
    /// the background, so it is already premultiplied by alpha, as EXR expects.
    Beauty,
    /// `sky.* disk.* dust.* horizon.*` RGB: the light of each source; they sum to the beauty.
    Emission,
    /// `disk.radius disk.azimuth disk.order disk.shift disk.temperature`: where the first
    /// visible disk hit lies, its
    /// image order, the shift factor g of its light and its observed temperature g·T.
    Disk,
    /// `sky.u sky.v skydir.*`: an equirectangular STMap of the escape direction, and the
    /// direction itself.
    Sky,
    /// `horizon.mask`: the fraction of the pixel's samples that fell into the horizon.
    Horizon,
}

impl ExrPass {
    /// Every pass, in the order of the documentation.
    pub const ALL: [ExrPass; 5] = [
        ExrPass::Beauty,
        ExrPass::Emission,
        ExrPass::Disk,
        ExrPass::Sky,
        ExrPass::Horizon,
    ];

    /// The channels of this pass.
    fn channels(self) -> &'static [Channel] {
        match self {
            ExrPass::Beauty => &BEAUTY,
            ExrPass::Emission => &EMISSION,
            ExrPass::Disk => &DISK,
            ExrPass::Sky => &SKY,
            ExrPass::Horizon => &HORIZON,
        }
    }
}

/// What to write into an EXR file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExrSettings {
    /// Sample type of the colour channels.
    pub precision: ExrPrecision,
    /// Block compression.
    pub compression: ExrCompression,
    /// The passes to write; must not be empty. A pass listed twice is written once.
    pub passes: Vec<ExrPass>,
    /// The sequence's frame rate (`framesPerSecond`, and the time code).
    pub fps: FrameRate,
}

impl Default for ExrSettings {
    /// Half, ZIP, the beauty pass only, 24 frames per second.
    fn default() -> Self {
        ExrSettings {
            precision: ExrPrecision::default(),
            compression: ExrCompression::default(),
            passes: vec![ExrPass::Beauty],
            fps: FrameRate::whole(24).expect("24 is a positive whole rate"),
        }
    }
}

/// How a channel is stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    /// Radiance: the chosen precision, quantised perceptually by lossy compression.
    Light,
    /// Coverage fractions and image orders: the chosen precision (small integers are exact
    /// in half), quantised linearly.
    Amount,
    /// Radii, angles, texture coordinates and directions: always f32. Half resolves only
    /// 1/2048 just below 1, two pixels of a 4K STMap, and 1/64 radian near 2π.
    Coordinate,
}

/// Where a channel's value comes from: the film's beauty image or its passes.
#[derive(Clone, Copy)]
enum Source {
    Beauty(fn(&Beauty) -> f32),
    Passes(fn(&Passes) -> f32),
}

/// One channel of the file: its name, storage, and where its value comes from.
struct Channel {
    name: &'static str,
    kind: Kind,
    source: Source,
}

impl Channel {
    /// The sample type this channel is written with.
    fn sample_type(&self, precision: ExrPrecision) -> SampleType {
        match (self.kind, precision) {
            (Kind::Coordinate, _) | (_, ExrPrecision::Float) => SampleType::F32,
            (_, ExrPrecision::Half) => SampleType::F16,
        }
    }
}

impl FileChannel {
    /// The header's description of this channel.
    fn description(&self, precision: ExrPrecision) -> ChannelDescription {
        let linear = self.channel.kind != Kind::Light;
        ChannelDescription::new(
            self.name.as_str(),
            self.channel.sample_type(precision),
            linear,
        )
    }
}

/// Shorthand for the channel tables: a beauty channel.
const fn beauty(name: &'static str, kind: Kind, value: fn(&Beauty) -> f32) -> Channel {
    Channel {
        name,
        kind,
        source: Source::Beauty(value),
    }
}

/// Shorthand for the channel tables: a pass channel.
const fn channel(name: &'static str, kind: Kind, value: fn(&Passes) -> f32) -> Channel {
    Channel {
        name,
        kind,
        source: Source::Passes(value),
    }
}

const BEAUTY: [Channel; 4] = [
    beauty("R", Kind::Light, |p| p.rgb.x),
    beauty("G", Kind::Light, |p| p.rgb.y),
    beauty("B", Kind::Light, |p| p.rgb.z),
    beauty("A", Kind::Amount, |p| p.alpha),
];

const EMISSION: [Channel; 12] = [
    channel("sky.R", Kind::Light, |p| p.sky.x),
    channel("sky.G", Kind::Light, |p| p.sky.y),
    channel("sky.B", Kind::Light, |p| p.sky.z),
    channel("disk.R", Kind::Light, |p| p.disk.x),
    channel("disk.G", Kind::Light, |p| p.disk.y),
    channel("disk.B", Kind::Light, |p| p.disk.z),
    channel("dust.R", Kind::Light, |p| p.dust.x),
    channel("dust.G", Kind::Light, |p| p.dust.y),
    channel("dust.B", Kind::Light, |p| p.dust.z),
    channel("horizon.R", Kind::Light, |p| p.horizon.x),
    channel("horizon.G", Kind::Light, |p| p.horizon.y),
    channel("horizon.B", Kind::Light, |p| p.horizon.z),
];

const DISK: [Channel; 5] = [
    channel("disk.radius", Kind::Coordinate, |p| p.data.disk_radius),
    channel("disk.azimuth", Kind::Coordinate, |p| p.data.disk_azimuth),
    channel("disk.order", Kind::Amount, |p| p.data.disk_order),
    channel("disk.shift", Kind::Coordinate, |p| p.data.disk_redshift),
    channel("disk.temperature", Kind::Coordinate, |p| {
        p.data.disk_temperature
    }),
];

const SKY: [Channel; 5] = [
    channel("sky.u", Kind::Coordinate, |p| p.data.sky_uv.x),
    channel("sky.v", Kind::Coordinate, |p| p.data.sky_uv.y),
    channel("skydir.x", Kind::Coordinate, |p| p.data.sky_direction.x),
    channel("skydir.y", Kind::Coordinate, |p| p.data.sky_direction.y),
    channel("skydir.z", Kind::Coordinate, |p| p.data.sky_direction.z),
];

const HORIZON: [Channel; 1] = [channel("horizon.mask", Kind::Amount, |p| p.horizon_mask)];

/// Rec.709 / sRGB primaries with a D65 white point.
const REC709_D65: Chromaticities = Chromaticities {
    red: Vec2(0.64, 0.33),
    green: Vec2(0.30, 0.60),
    blue: Vec2(0.15, 0.06),
    white: Vec2(0.3127, 0.3290),
};

/// The largest width or height an EXR data window can hold.
const MAX_SIDE: u32 = i32::MAX as u32 / 2;

/// The channels of `passes`, each once, in file order (sorted by name, as EXR stores them).
fn channels(passes: &[ExrPass]) -> Vec<&'static Channel> {
    let mut list: Vec<&'static Channel> = passes.iter().flat_map(|p| p.channels()).collect();
    list.sort_by_key(|c| c.name);
    list.dedup_by_key(|c| c.name);
    list
}

/// The channel names a set of passes writes, in file order (for docs, `lensing check`,
/// tests): sorted by name as EXR stores them, each once.
pub fn channel_names(passes: &[ExrPass]) -> Vec<&'static str> {
    channels(passes).into_iter().map(|c| c.name).collect()
}

/// The prefix of the right eye's channels in a multi-view file.
const RIGHT_VIEW: &str = "right.";

/// One channel as the file stores it: its full name and which view's film it reads.
struct FileChannel {
    name: String,
    view: usize,
    channel: &'static Channel,
}

/// The file's channels for `views` views (1, or 2 for a multi-view stereo pair), sorted by
/// full name.
fn file_channels(passes: &[ExrPass], views: usize) -> Vec<FileChannel> {
    let own = channels(passes);
    let mut list: Vec<FileChannel> = (0..views)
        .flat_map(|view| {
            own.iter().map(move |&channel| FileChannel {
                name: match view {
                    0 => channel.name.to_string(),
                    _ => format!("{RIGHT_VIEW}{}", channel.name),
                },
                view,
                channel,
            })
        })
        .collect();
    list.sort_by(|a, b| a.name.cmp(&b.name));
    list
}

/// Writes `views` (one film, or a stereo pair's left and right eyes as one multi-view file)
/// to `path` as an OpenEXR file with the passes of `settings` and the frame's `attributes`,
/// atomically. Values are linear and unclipped. Fails with `InvalidInput` (before touching
/// the disk) if no pass is selected, there are not one or two views, or a film is empty,
/// too large, or inconsistent.
pub fn write_exr(
    views: &[&Film],
    settings: &ExrSettings,
    attributes: &FrameAttributes,
    path: &Path,
) -> io::Result<()> {
    if !(1..=2).contains(&views.len()) {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "an EXR file holds one view or a stereo pair",
        ));
    }
    for film in views {
        validate(film, settings)?;
    }
    if views
        .iter()
        .any(|f| (f.width, f.height) != (views[0].width, views[0].height))
    {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "the views of a multi-view EXR must be the same size",
        ));
    }
    let channels = file_channels(&settings.passes, views.len());
    let header = header(views[0], settings, &channels, attributes);
    write_atomically(path, |writer| {
        encode(views, &channels, &mut *writer, header).map_err(io_error)?;
        writer.flush()?;
        sort_header_attributes(writer.get_mut())
    })
}

/// Rejects what cannot make a valid file.
fn validate(film: &Film, settings: &ExrSettings) -> io::Result<()> {
    let invalid = |message: &str| Err(io::Error::new(io::ErrorKind::InvalidInput, message));
    if settings.passes.is_empty() {
        return invalid("no EXR passes selected");
    }
    if film.width == 0 || film.height == 0 {
        return invalid("cannot write an empty film as EXR");
    }
    if film.width > MAX_SIDE || film.height > MAX_SIDE {
        return invalid("film too large for EXR");
    }
    let needs_passes = settings.passes.iter().any(|p| *p != ExrPass::Beauty);
    if needs_passes && !film.has_passes() {
        return invalid("the film was rendered without the passes this EXR output writes");
    }
    if film.beauty.len() as u64 != u64::from(film.width) * u64::from(film.height) {
        return invalid("film pixel count does not match its size");
    }
    Ok(())
}

/// The header of the single part: channels, encoding, colour, time and camera attributes.
fn header(
    film: &Film,
    settings: &ExrSettings,
    channels: &[FileChannel],
    attributes: &FrameAttributes,
) -> Header {
    let descriptions: SmallVec<[ChannelDescription; 5]> = channels
        .iter()
        .map(|c| c.description(settings.precision))
        .collect();
    let size = Vec2(film.width as usize, film.height as usize);
    let mut layer = LayerAttributes {
        software_name: Some(Text::from(concat!("lensing ", env!("CARGO_PKG_VERSION")))),
        ..LayerAttributes::default()
    };
    if channels.iter().any(|c| c.view > 0) {
        layer.multi_view_names = Some(vec![Text::from("left"), Text::from("right")]);
    }
    let mut header = Header::new(Text::default(), size, descriptions).with_encoding(
        compression(settings.compression),
        BlockDescription::ScanLines,
        LineOrder::Increasing,
    );
    attributes.apply(settings.fps, &mut header.shared_attributes, &mut layer);
    header.own_attributes = layer;
    header.shared_attributes.chromaticities = Some(REC709_D65);
    header
}

/// The exr crate's compression for ours.
fn compression(compression: ExrCompression) -> Compression {
    match compression {
        ExrCompression::None => Compression::Uncompressed,
        ExrCompression::Zip => Compression::ZIP16,
        ExrCompression::Piz => Compression::PIZ,
        ExrCompression::Dwaa => Compression::DWAA(None),
    }
}

/// Writes the header and every block, built from the films one at a time.
fn encode(
    views: &[&Film],
    channels: &[FileChannel],
    writer: impl Write + Seek,
    header: Header,
) -> exr::error::UnitResult {
    exr::block::write(
        writer,
        SmallVec::from_elem(header, 1),
        true,
        |meta, chunks| {
            let list = &meta.headers[0].channels;
            let lossy = matches!(
                meta.headers[0].compression,
                Compression::DWAA(_) | Compression::DWAB(_)
            );
            let blocks = meta.collect_ordered_blocks(|index: BlockIndex| {
                UncompressedBlock::from_lines(list, index, |line| {
                    fill_line(views, channels, (list, lossy), line.location, line.value);
                })
            });
            let mut compressor = chunks.sequential_blocks_compressor(&meta);
            for (index_in_header, block) in blocks {
                compressor.compress_block(index_in_header, block)?;
            }
            Ok(())
        },
    )
}

/// Fills the `bytes` of the line `at` of one channel with its film's values, in native
/// byte order, as the sample type the header `list` gives that channel. (`channels` is in
/// the header's order; `lossy` if the file's compression is DWA, which stores its colour
/// channels as half floats whatever their sample type.)
fn fill_line(
    views: &[&Film],
    channels: &[FileChannel],
    (list, lossy): (&ChannelList, bool),
    at: LineIndex,
    bytes: &mut [u8],
) {
    let (Some(channel), Some(description)) = (channels.get(at.channel), list.list.get(at.channel))
    else {
        return;
    };
    let Some(film) = views.get(channel.view) else {
        return;
    };
    let largest = if lossy && channel.channel.kind == Kind::Light {
        DWA_LARGEST
    } else {
        f32::MAX
    };
    let start = at.position.y() * film.width as usize + at.position.x();
    let range = start..start + at.sample_count;
    match channel.channel.source {
        Source::Beauty(value) => {
            if let Some(pixels) = film.beauty.get(range) {
                put_line(bytes, pixels, value, description.sample_type, largest);
            }
        }
        Source::Passes(value) => {
            if let Some(pixels) = film.passes.get(range) {
                put_line(bytes, pixels, value, description.sample_type, largest);
            }
        }
    }
}

/// The largest colour value written with DWA compression: half of the largest half float,
/// since its lossy coding (in half floats, on a logarithmic curve above 1) may round a value
/// near 65504 up to infinity.
const DWA_LARGEST: f32 = 32_768.0;

/// Writes `value` of each pixel into `bytes` as samples of `sample_type`, always finite
/// (see [`finite_f32`] and [`finite_f16`]) and at most ±`largest`.
fn put_line<P>(
    bytes: &mut [u8],
    pixels: &[P],
    value: fn(&P) -> f32,
    sample_type: SampleType,
    largest: f32,
) {
    match sample_type {
        SampleType::F32 => put_samples(bytes, pixels, |p| {
            finite_f32(value(p), largest).to_ne_bytes()
        }),
        SampleType::F16 => put_samples(bytes, pixels, |p| {
            finite_f16(value(p).clamp(-largest, largest)).to_ne_bytes()
        }),
        SampleType::U32 => {}
    }
}

/// `x` as a finite f32 of at most ±`largest`: infinities become ±`largest`, NaN becomes 0.
fn finite_f32(x: f32, largest: f32) -> f32 {
    if x.is_nan() {
        0.0
    } else {
        x.clamp(-largest, largest)
    }
}

/// `x` as a finite half: values beyond ±65504 (the largest finite half, `f16::MAX`) become
/// ±65504 instead of ±∞, NaN becomes 0. (Values just below 65504 round to the nearest half
/// as usual; the clamp only keeps the rounding from overflowing.)
fn finite_f16(x: f32) -> f16 {
    let max = f16::MAX.to_f32();
    if x.is_nan() {
        f16::ZERO
    } else {
        f16::from_f32(x.clamp(-max, max))
    }
}

/// Writes `encode(pixel)` for each pixel into consecutive `N`-byte slots of `bytes`.
fn put_samples<P, const N: usize>(bytes: &mut [u8], pixels: &[P], encode: impl Fn(&P) -> [u8; N]) {
    for (slot, pixel) in bytes.chunks_exact_mut(N).zip(pixels) {
        slot.copy_from_slice(&encode(pixel));
    }
}

/// An exr crate error as an I/O error.
fn io_error(error: exr::error::Error) -> io::Error {
    use exr::error::Error;
    match error {
        Error::Io(error) => error,
        Error::NotSupported(message) => io::Error::new(io::ErrorKind::Unsupported, message),
        Error::Invalid(message) => io::Error::new(io::ErrorKind::InvalidInput, message),
        Error::Aborted => io::Error::from(io::ErrorKind::Interrupted),
    }
}

#[cfg(test)]
mod tests;
