//! The PNG file format as written here: RGB rows filtered, one zlib stream of them, chunks
//! with their CRCs.
//!
//! A PNG's pixels are a single zlib stream, which one deflate compressor makes on one core
//! while the other cores idle. Here the rows are cut into bands of about [`BAND_BYTES`],
//! each filtered and deflated on its own core and ended with a sync flush (an empty stored
//! block that brings the stream to a byte boundary), so that the bands' deflate streams,
//! joined, are one valid stream; the Adler-32 checksums of the bands are combined into the
//! stream's. A band's matches never reach back into the band before it, which makes the
//! file a fraction of a per cent larger than one compressor's. The bands depend on the
//! image alone (its size and bit depth), never on the number of cores, so every thread
//! count writes the same bytes. [`Deflate::Fast`] is fdeflate's single pass, quicker on one
//! core than any band of the others on two.

use std::io::{self, Write};

use flate2::{Compress, Compression, FlushCompress, Status};
use rayon::prelude::*;

/// The bytes of filtered rows a band holds, about: large enough that its compressor's
/// 32 KiB window is rarely the limit, small enough for several bands per core at 1080p.
const BAND_BYTES: usize = 256 * 1024;

/// The most bytes an IDAT chunk holds (any length up to 2³¹ − 1 is valid).
const IDAT_BYTES: usize = 1 << 20;

/// How the rows are compressed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Deflate {
    /// The Sub filter on every row and fdeflate's fast single pass.
    Fast,
    /// Each row with the filter of smallest sum of absolute values, and deflate at this
    /// level (1–9) in parallel bands.
    Level(u8),
}

/// An RGB image of 8 or 16 bits a sample, its samples in PNG's order (row by row,
/// big-endian for 16 bits).
pub(crate) struct RgbImage<'a> {
    /// Pixels across.
    pub(crate) width: u32,
    /// Pixels down.
    pub(crate) height: u32,
    /// 16 bits a sample instead of 8.
    pub(crate) sixteen_bit: bool,
    /// width × height × 3 samples.
    pub(crate) samples: &'a [u8],
}

impl RgbImage<'_> {
    /// Bytes a pixel takes.
    fn pixel_bytes(&self) -> usize {
        if self.sixteen_bit { 6 } else { 3 }
    }

    /// Bytes a row of samples takes.
    fn row_bytes(&self) -> usize {
        self.width as usize * self.pixel_bytes()
    }

    /// The samples of row `y`.
    fn row(&self, y: usize) -> &[u8] {
        let n = self.row_bytes();
        &self.samples[y * n..(y + 1) * n]
    }
}

/// Writes `image` to `out` as a PNG file (signature, IHDR, sRGB, IDAT, IEND), its rows
/// compressed as `deflate` says.
pub(crate) fn write(out: &mut impl Write, image: &RgbImage, deflate: Deflate) -> io::Result<()> {
    assert_eq!(
        image.samples.len(),
        image.row_bytes() * image.height as usize,
        "an image's samples fill its rows"
    );
    let stream = match deflate {
        Deflate::Fast => fast_stream(image)?,
        Deflate::Level(level) => banded_stream(image, level.clamp(1, 9))?,
    };
    out.write_all(b"\x89PNG\r\n\x1a\n")?;
    let mut header = Vec::with_capacity(13);
    header.extend_from_slice(&image.width.to_be_bytes());
    header.extend_from_slice(&image.height.to_be_bytes());
    // Bit depth, colour type 2 (RGB), deflate, adaptive filtering, no interlace.
    header.extend_from_slice(&[if image.sixteen_bit { 16 } else { 8 }, 2, 0, 0, 0]);
    write_chunk(out, b"IHDR", &header)?;
    // The samples are sRGB-encoded, with the perceptual rendering intent.
    write_chunk(out, b"sRGB", &[0])?;
    for part in stream.chunks(IDAT_BYTES) {
        write_chunk(out, b"IDAT", part)?;
    }
    write_chunk(out, b"IEND", &[])
}

/// One chunk: its length, type, data and the CRC-32 of type and data.
fn write_chunk(out: &mut impl Write, kind: &[u8; 4], data: &[u8]) -> io::Result<()> {
    let length = u32::try_from(data.len()).map_err(io::Error::other)?;
    let mut crc = crc32fast::Hasher::new();
    crc.update(kind);
    crc.update(data);
    out.write_all(&length.to_be_bytes())?;
    out.write_all(kind)?;
    out.write_all(data)?;
    out.write_all(&crc.finalize().to_be_bytes())
}

/// The zlib stream of `image`'s rows, each with the Sub filter, by fdeflate.
fn fast_stream(image: &RgbImage) -> io::Result<Vec<u8>> {
    let mut filtered = Vec::with_capacity((image.row_bytes() + 1) * image.height as usize);
    let mut row = vec![0; image.row_bytes() + 1];
    let zeros = vec![0; image.row_bytes()];
    let mut compressor = fdeflate::Compressor::new(Vec::new())?;
    for y in 0..image.height as usize {
        filter_row(
            Filter::Sub,
            image.row(y),
            &zeros,
            image.pixel_bytes(),
            &mut row,
        );
        filtered.extend_from_slice(&row);
        if filtered.len() >= BAND_BYTES {
            compressor.write_data(&filtered)?;
            filtered.clear();
        }
    }
    compressor.write_data(&filtered)?;
    compressor.finish()
}

/// The zlib stream of `image`'s rows, adaptively filtered and deflated at `level` in
/// bands of rows on every core.
fn banded_stream(image: &RgbImage, level: u8) -> io::Result<Vec<u8>> {
    let rows = image.height as usize;
    let rows_per_band = (BAND_BYTES / (image.row_bytes() + 1)).max(1);
    let bands: Vec<(Vec<u8>, Adler32)> = (0..rows.div_ceil(rows_per_band))
        .into_par_iter()
        .map(|band| {
            let first = band * rows_per_band;
            let filtered = filtered_rows(image, first..(first + rows_per_band).min(rows));
            let last = first + rows_per_band >= rows;
            Ok((
                deflate_band(&filtered, level, last)?,
                Adler32::of(&filtered),
            ))
        })
        .collect::<io::Result<_>>()?;
    // The zlib header: deflate with a 32 KiB window, the level's flag, a valid check.
    let flag = match level {
        1 => 0x01,
        2..=5 => 0x5e,
        6 => 0x9c,
        _ => 0xda,
    };
    let mut stream = vec![0x78, flag];
    let mut checksum = Adler32::of(&[]);
    for (deflated, adler) in &bands {
        stream.extend_from_slice(deflated);
        checksum = checksum.then(*adler);
    }
    stream.extend_from_slice(&checksum.value().to_be_bytes());
    Ok(stream)
}

/// The rows `rows` of `image`, each with its filter-type byte and filtered by the filter
/// of smallest sum of absolute values (as signed bytes), the heuristic the PNG
/// specification suggests.
fn filtered_rows(image: &RgbImage, rows: std::ops::Range<usize>) -> Vec<u8> {
    let bytes = image.row_bytes() + 1;
    let mut out = vec![0; bytes * rows.len()];
    let mut trial = vec![0; bytes];
    let zeros = vec![0; image.row_bytes()];
    for (y, place) in rows.zip(out.chunks_exact_mut(bytes)) {
        let above = y
            .checked_sub(1)
            .map_or(zeros.as_slice(), |above| image.row(above));
        let mut best = u64::MAX;
        for filter in Filter::ALL {
            filter_row(filter, image.row(y), above, image.pixel_bytes(), &mut trial);
            let cost = trial[1..]
                .iter()
                .map(|&b| u64::from((b as i8).unsigned_abs()))
                .sum();
            if cost < best {
                best = cost;
                place.copy_from_slice(&trial);
            }
        }
    }
    out
}

/// The raw deflate stream of `data` at `level`, ended by a sync flush, or as the last
/// block of the stream if `last`.
fn deflate_band(data: &[u8], level: u8, last: bool) -> io::Result<Vec<u8>> {
    let mut compressor = Compress::new(Compression::new(u32::from(level)), false);
    let flush = if last {
        FlushCompress::Finish
    } else {
        FlushCompress::Sync
    };
    // Deflate's worst case is the data in stored blocks of 5 bytes' overhead each.
    let mut out = vec![0; data.len() + data.len() / 1000 + 64];
    loop {
        let (read, written) = (
            compressor.total_in() as usize,
            compressor.total_out() as usize,
        );
        let status = compressor
            .compress(&data[read..], &mut out[written..], flush)
            .map_err(io::Error::other)?;
        let written = compressor.total_out() as usize;
        let done = if last {
            status == Status::StreamEnd
        } else {
            compressor.total_in() as usize == data.len() && written < out.len()
        };
        if done {
            out.truncate(written);
            return Ok(out);
        }
        out.resize(2 * out.len(), 0);
    }
}

/// PNG's five row filters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Filter {
    None = 0,
    Sub = 1,
    Up = 2,
    Average = 3,
    Paeth = 4,
}

impl Filter {
    const ALL: [Filter; 5] = [
        Filter::None,
        Filter::Sub,
        Filter::Up,
        Filter::Average,
        Filter::Paeth,
    ];
}

/// Writes `row` filtered by `filter` into `out` (its filter-type byte first), with `above`
/// the row before it (zeros for the first row) and `step` bytes a pixel.
fn filter_row(filter: Filter, row: &[u8], above: &[u8], step: usize, out: &mut [u8]) {
    out[0] = filter as u8;
    let out = &mut out[1..];
    let (head, tail) = out.split_at_mut(step);
    let ahead = row.iter().skip(step);
    match filter {
        Filter::None => {
            head.copy_from_slice(&row[..step]);
            tail.copy_from_slice(&row[step..]);
        }
        Filter::Sub => {
            head.copy_from_slice(&row[..step]);
            for ((place, &x), &left) in tail.iter_mut().zip(ahead).zip(row) {
                *place = x.wrapping_sub(left);
            }
        }
        Filter::Up => {
            for ((place, &x), &up) in head.iter_mut().chain(tail).zip(row).zip(above) {
                *place = x.wrapping_sub(up);
            }
        }
        Filter::Average => {
            for ((place, &x), &up) in head.iter_mut().zip(row).zip(above) {
                *place = x.wrapping_sub(up / 2);
            }
            let above_ahead = above.iter().skip(step);
            for (((place, &x), &left), &up) in tail.iter_mut().zip(ahead).zip(row).zip(above_ahead)
            {
                *place = x.wrapping_sub(u8::midpoint(left, up));
            }
        }
        Filter::Paeth => {
            // With no pixel to the left, a and c are 0: the predictor is the byte above.
            for ((place, &x), &up) in head.iter_mut().zip(row).zip(above) {
                *place = x.wrapping_sub(up);
            }
            let above_ahead = above.iter().skip(step);
            for ((((place, &x), &left), &up), &corner) in tail
                .iter_mut()
                .zip(ahead)
                .zip(row)
                .zip(above_ahead)
                .zip(above)
            {
                *place = x.wrapping_sub(paeth(left, up, corner));
            }
        }
    }
}

/// The Paeth predictor: of left `a`, above `b` and upper left `c`, the one nearest
/// a + b − c (ties to a, then b).
fn paeth(a: u8, b: u8, c: u8) -> u8 {
    let (a16, b16, c16) = (i16::from(a), i16::from(b), i16::from(c));
    let p = a16 + b16 - c16;
    let (pa, pb, pc) = ((p - a16).abs(), (p - b16).abs(), (p - c16).abs());
    if pa <= pb && pa <= pc {
        a
    } else if pb <= pc {
        b
    } else {
        c
    }
}

/// An Adler-32 checksum of some bytes, with their count, so that checksums of parts can
/// be joined into the checksum of the whole.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Adler32 {
    /// 1 + the sum of the bytes, modulo 65521.
    a: u32,
    /// The sum of the running values of `a`, modulo 65521.
    b: u32,
    /// How many bytes.
    length: u64,
}

/// Adler-32's modulus, the largest prime below 2¹⁶.
const ADLER_MODULUS: u32 = 65521;

impl Adler32 {
    /// The checksum of `bytes`.
    fn of(bytes: &[u8]) -> Adler32 {
        let (mut a, mut b) = (1_u32, 0_u32);
        // 5552 bytes is the most that keep b below 2³² before it is reduced.
        for part in bytes.chunks(5552) {
            for &byte in part {
                a += u32::from(byte);
                b += a;
            }
            a %= ADLER_MODULUS;
            b %= ADLER_MODULUS;
        }
        Adler32 {
            a,
            b,
            length: bytes.len() as u64,
        }
    }

    /// The checksum of these bytes followed by those of `next`: each of next's n bytes adds
    /// this part's a − 1 once more to b.
    fn then(self, next: Adler32) -> Adler32 {
        let m = u64::from(ADLER_MODULUS);
        let n = next.length % m;
        let a = (u64::from(self.a) + u64::from(next.a) + m - 1) % m;
        let b = (u64::from(self.b) + u64::from(next.b) + n * ((u64::from(self.a) + m - 1) % m)) % m;
        Adler32 {
            a: a as u32,
            b: b as u32,
            length: self.length + next.length,
        }
    }

    /// The 32-bit value: b in the high half.
    fn value(self) -> u32 {
        (self.b << 16) | self.a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Samples of a `width`×`height` image (16-bit if `sixteen_bit`) with flat, smooth and
    /// noisy parts, so that the adaptive choice meets every filter.
    fn test_samples(width: usize, height: usize, sixteen_bit: bool) -> Vec<u8> {
        let bytes = if sixteen_bit { 6 } else { 3 };
        let mut samples = Vec::with_capacity(width * height * bytes);
        for y in 0..height {
            for x in 0..width * bytes {
                let noise = ((x * 7919 + y * 104_729) ^ (x * y)) % 251;
                let value = match (y / 3) % 4 {
                    0 => 200,
                    1 => x + 3 * y,
                    2 => noise,
                    _ => (x / 9) * 11 + (y % 7) * 5,
                };
                samples.push(value as u8);
            }
        }
        samples
    }

    /// The samples and bit depth an independent decoder (the png crate) reads from `file`.
    fn decoded(file: &[u8]) -> (Vec<u8>, png::BitDepth, (u32, u32)) {
        let mut reader = png::Decoder::new(std::io::Cursor::new(file))
            .read_info()
            .expect("the header reads");
        let mut samples = vec![0; reader.output_buffer_size().expect("a size")];
        let frame = reader.next_frame(&mut samples).expect("the rows decode");
        samples.truncate(frame.buffer_size());
        assert_eq!(frame.color_type, png::ColorType::Rgb);
        (samples, frame.bit_depth, (frame.width, frame.height))
    }

    #[test]
    fn every_compression_and_bit_depth_decodes_to_the_samples_written() {
        // 301×700 is two or more bands; 1×1 and 7×3 have no pixel to the left of most bytes.
        for (width, height) in [(1, 1), (7, 3), (301, 700)] {
            for sixteen_bit in [false, true] {
                let samples = test_samples(width, height, sixteen_bit);
                let image = RgbImage {
                    width: width as u32,
                    height: height as u32,
                    sixteen_bit,
                    samples: &samples,
                };
                for deflate in [
                    Deflate::Fast,
                    Deflate::Level(1),
                    Deflate::Level(6),
                    Deflate::Level(9),
                ] {
                    let mut file = Vec::new();
                    write(&mut file, &image, deflate).unwrap();
                    let (read, depth, size) = decoded(&file);
                    let expected = if sixteen_bit {
                        png::BitDepth::Sixteen
                    } else {
                        png::BitDepth::Eight
                    };
                    assert_eq!((depth, size), (expected, (width as u32, height as u32)));
                    assert!(
                        read == samples,
                        "{width}x{height}, 16-bit {sixteen_bit}, {deflate:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_test_image_meets_every_filter_and_fills_several_bands() {
        let samples = test_samples(301, 700, false);
        let image = RgbImage {
            width: 301,
            height: 700,
            sixteen_bit: false,
            samples: &samples,
        };
        let filtered = filtered_rows(&image, 0..700);
        let row_bytes = image.row_bytes() + 1;
        for filter in Filter::ALL {
            assert!(
                filtered.chunks(row_bytes).any(|row| row[0] == filter as u8),
                "no row chose {filter:?}"
            );
        }
        assert!(filtered.len() > 2 * BAND_BYTES);
    }

    #[test]
    fn the_bytes_do_not_depend_on_the_number_of_threads() {
        let samples = test_samples(301, 700, true);
        let image = RgbImage {
            width: 301,
            height: 700,
            sixteen_bit: true,
            samples: &samples,
        };
        let file = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut file = Vec::new();
            pool.install(|| write(&mut file, &image, Deflate::Level(6)))
                .unwrap();
            file
        };
        assert!(file(1) == file(3));
    }

    #[test]
    fn joined_adler_checksums_are_the_checksum_of_the_joined_bytes() {
        let bytes: Vec<u8> = (0..40_000_u32).map(|i| (i * 7919 % 251) as u8).collect();
        let whole = adler2::adler32_slice(&bytes);
        for cut in [0, 1, 5552, 12_345, 39_999, 40_000] {
            let (first, second) = bytes.split_at(cut);
            let joined = Adler32::of(first).then(Adler32::of(second));
            assert_eq!(joined.value(), whole, "cut at {cut}");
        }
    }

    #[test]
    fn paeth_predicts_by_the_specifications_rule() {
        // p = a + b − c; ties go to a, then b.
        assert_eq!(paeth(10, 20, 10), 20);
        assert_eq!(paeth(20, 10, 10), 20);
        assert_eq!(paeth(10, 10, 10), 10);
        assert_eq!(paeth(0, 255, 255), 0);
        assert_eq!(paeth(100, 50, 200), 50);
    }
}
