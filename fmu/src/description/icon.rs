//! `model.png`, the FMU's icon (FMI 2.0 section 2.2.1: a picture of the model at the archive's
//! root): a sketch of the 3-RPS robot (base, three legs of cylinder and piston with their
//! revolute and spherical joints, the tilted platform), drawn when the archive is written.
//!
//! The picture is made with integer and IEEE basic arithmetic only (no `sin`, no `sqrt`), so
//! the bytes are the same on every platform and every build: the archive stays reproducible
//! and no generated binary file is committed. The encoder writes the smallest valid PNG
//! that needs no compression library: 8-bit RGBA, one IDAT of zlib "stored" blocks (the
//! archive's deflate compresses it).

/// Width and height of the icon (pixels).
pub const ICON_SIZE: usize = 128;

/// Anti-aliasing: every pixel is the mean of `AA x AA` samples.
const AA: usize = 4;

type Rgb = [u8; 3];

const STEEL: Rgb = [88, 97, 110];
const STEEL_BACK: Rgb = [150, 158, 170];
const PLATFORM: Rgb = [36, 92, 168];
const CYLINDER: Rgb = [206, 112, 38];
const CYLINDER_BACK: Rgb = [226, 170, 120];
const PISTON: Rgb = [178, 186, 196];
const PISTON_BACK: Rgb = [210, 215, 222];
const JOINT: Rgb = [40, 42, 52];
const PIN: Rgb = [236, 238, 242];

/// A filled shape of the sketch, in pixel coordinates (x right, y down).
enum Shape {
    /// The points within `r` of the segment from `a` to `b` (a rod with round ends).
    Capsule { a: [f64; 2], b: [f64; 2], r: f64 },
    Disc { c: [f64; 2], r: f64 },
}

impl Shape {
    fn contains(&self, p: [f64; 2]) -> bool {
        match *self {
            Shape::Capsule { a, b, r } => {
                let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                let (px, py) = (p[0] - a[0], p[1] - a[1]);
                let len2 = dx * dx + dy * dy;
                let t = ((px * dx + py * dy) / len2).clamp(0.0, 1.0);
                let (ex, ey) = (px - t * dx, py - t * dy);
                ex * ex + ey * ey <= r * r
            }
            Shape::Disc { c, r } => {
                let (ex, ey) = (p[0] - c[0], p[1] - c[1]);
                ex * ex + ey * ey <= r * r
            }
        }
    }
}

/// The point `t` of the way from `a` to `b`.
fn lerp(a: [f64; 2], b: [f64; 2], t: f64) -> [f64; 2] {
    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
}

/// The sketch in painting order (later shapes cover earlier ones).
fn scene() -> Vec<(Shape, Rgb)> {
    use Shape::{Capsule, Disc};
    // Revolute joints a_i on the base, spherical joints b_i under the platform; leg 3 is the
    // one behind (drawn first and lighter).
    let base = [[28.0, 101.0], [100.0, 101.0], [64.0, 93.0]];
    let top = [[33.0, 41.0], [97.0, 31.0], [66.0, 33.0]];
    // The base plate's far edge, which carries leg 3.
    let mut s = vec![(Capsule { a: [24.0, 96.0], b: [104.0, 96.0], r: 6.0 }, STEEL_BACK)];
    let leg = |s: &mut Vec<(Shape, Rgb)>, i: usize, cyl: Rgb, pis: Rgb| {
        let (a, b) = (base[i], top[i]);
        s.push((Capsule { a: lerp(a, b, 0.45), b, r: 2.6 }, pis));
        s.push((Capsule { a, b: lerp(a, b, 0.58), r: 5.2 }, cyl));
    };
    leg(&mut s, 2, CYLINDER_BACK, PISTON_BACK);
    // The base plate and the platform (tilted: beta, gamma != 0).
    s.push((Capsule { a: [16.0, 110.0], b: [112.0, 110.0], r: 7.0 }, STEEL));
    s.push((Capsule { a: [20.0, 35.0], b: [108.0, 22.0], r: 7.0 }, PLATFORM));
    for i in [0, 1] {
        leg(&mut s, i, CYLINDER, PISTON);
    }
    for i in 0..3 {
        s.push((Disc { c: base[i], r: 5.5 }, JOINT));
        s.push((Disc { c: base[i], r: 2.0 }, PIN));
        s.push((Disc { c: top[i], r: 4.5 }, JOINT));
    }
    s
}

/// The icon as 8-bit RGBA rows (transparent background).
fn pixels() -> Vec<u8> {
    let shapes = scene();
    let n = (AA * AA) as u32;
    let mut rgba = Vec::with_capacity(ICON_SIZE * ICON_SIZE * 4);
    for y in 0..ICON_SIZE {
        for x in 0..ICON_SIZE {
            let (mut hits, mut sum) = (0u32, [0u32; 3]);
            for sy in 0..AA {
                for sx in 0..AA {
                    let p = [
                        x as f64 + (sx as f64 + 0.5) / AA as f64,
                        y as f64 + (sy as f64 + 0.5) / AA as f64,
                    ];
                    if let Some((_, c)) = shapes.iter().rev().find(|(s, _)| s.contains(p)) {
                        hits += 1;
                        for k in 0..3 {
                            sum[k] += u32::from(c[k]);
                        }
                    }
                }
            }
            let mean = |k: usize| sum[k].checked_div(hits).unwrap_or(0) as u8;
            rgba.extend_from_slice(&[mean(0), mean(1), mean(2), (hits * 255 / n) as u8]);
        }
    }
    rgba
}

/// CRC-32 (ISO 3309, the polynomial of PNG and zip), bit by bit: the icon is small.
fn crc32(bytes: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in bytes {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 == 1 { 0xedb8_8320 ^ (c >> 1) } else { c >> 1 };
        }
    }
    !c
}

fn adler32(bytes: &[u8]) -> u32 {
    let (mut a, mut b) = (1u32, 0u32);
    for &x in bytes {
        a = (a + u32::from(x)) % 65521;
        b = (b + a) % 65521;
    }
    (b << 16) | a
}

/// A zlib stream of stored (uncompressed) deflate blocks (RFC 1950, RFC 1951 section 3.2.4).
fn zlib_stored(data: &[u8]) -> Vec<u8> {
    let mut z = vec![0x78, 0x01];
    let mut blocks = data.chunks(65535).peekable();
    if blocks.peek().is_none() {
        z.extend_from_slice(&[1, 0, 0, 0xff, 0xff]);
    }
    while let Some(block) = blocks.next() {
        let last = u8::from(blocks.peek().is_none());
        let len = block.len() as u16;
        z.push(last);
        z.extend_from_slice(&len.to_le_bytes());
        z.extend_from_slice(&(!len).to_le_bytes());
        z.extend_from_slice(block);
    }
    z.extend_from_slice(&adler32(data).to_be_bytes());
    z
}

fn chunk(png: &mut Vec<u8>, kind: &[u8; 4], body: &[u8]) {
    png.extend_from_slice(&(body.len() as u32).to_be_bytes());
    let start = png.len();
    png.extend_from_slice(kind);
    png.extend_from_slice(body);
    let crc = crc32(&png[start..]);
    png.extend_from_slice(&crc.to_be_bytes());
}

/// The bytes of `model.png`: the same on every call, platform and build.
pub fn model_png() -> Vec<u8> {
    let rgba = pixels();
    // Every row starts with its filter type (0: none).
    let mut raw = Vec::with_capacity(ICON_SIZE * (1 + 4 * ICON_SIZE));
    for row in rgba.chunks(4 * ICON_SIZE) {
        raw.push(0);
        raw.extend_from_slice(row);
    }
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = Vec::new();
    ihdr.extend_from_slice(&(ICON_SIZE as u32).to_be_bytes());
    ihdr.extend_from_slice(&(ICON_SIZE as u32).to_be_bytes());
    // Bit depth 8, colour type 6 (RGBA), deflate, adaptive filtering, no interlace.
    ihdr.extend_from_slice(&[8, 6, 0, 0, 0]);
    chunk(&mut png, b"IHDR", &ihdr);
    chunk(&mut png, b"tEXt", b"Title\0RPS3 3-RPS parallel robot (rpsgen)");
    chunk(&mut png, b"IDAT", &zlib_stored(&raw));
    chunk(&mut png, b"IEND", &[]);
    png
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A PNG reader for exactly what [`model_png`] writes: checks the signature, every
    /// chunk's CRC, the header, the zlib stream (stored blocks, Adler-32) and the filters,
    /// and returns the RGBA rows.
    fn decode(png: &[u8]) -> Vec<u8> {
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let (mut at, mut kinds, mut idat, mut ihdr) = (8, Vec::new(), Vec::new(), Vec::new());
        while at < png.len() {
            let len = u32::from_be_bytes(png[at..at + 4].try_into().unwrap()) as usize;
            let kind = &png[at + 4..at + 8];
            let body = &png[at + 8..at + 8 + len];
            let crc = u32::from_be_bytes(png[at + 8 + len..at + 12 + len].try_into().unwrap());
            assert_eq!(crc, crc32(&png[at + 4..at + 8 + len]), "CRC of {:?}", std::str::from_utf8(kind));
            match kind {
                b"IHDR" => ihdr = body.to_vec(),
                b"IDAT" => idat.extend_from_slice(body),
                _ => {}
            }
            kinds.push(String::from_utf8(kind.to_vec()).unwrap());
            at += 12 + len;
        }
        assert_eq!(kinds.first().map(String::as_str), Some("IHDR"));
        assert_eq!(kinds.last().map(String::as_str), Some("IEND"));
        let n = ICON_SIZE as u32;
        assert_eq!(ihdr, [&n.to_be_bytes()[..], &n.to_be_bytes(), &[8, 6, 0, 0, 0]].concat());
        // zlib header: deflate, a multiple of 31.
        assert_eq!(idat[0] & 0x0f, 8);
        assert_eq!((u16::from(idat[0]) << 8 | u16::from(idat[1])) % 31, 0);
        let (mut raw, mut at) = (Vec::new(), 2);
        loop {
            let last = idat[at] & 1;
            assert_eq!(idat[at] >> 1, 0, "stored block");
            let len = u16::from_le_bytes([idat[at + 1], idat[at + 2]]);
            assert_eq!(!len, u16::from_le_bytes([idat[at + 3], idat[at + 4]]));
            raw.extend_from_slice(&idat[at + 5..at + 5 + len as usize]);
            at += 5 + len as usize;
            if last == 1 {
                break;
            }
        }
        assert_eq!(u32::from_be_bytes(idat[at..at + 4].try_into().unwrap()), adler32(&raw));
        assert_eq!(at + 4, idat.len());
        let row = 1 + 4 * ICON_SIZE;
        assert_eq!(raw.len(), ICON_SIZE * row);
        raw.chunks(row)
            .flat_map(|r| {
                assert_eq!(r[0], 0, "filter type none");
                r[1..].to_vec()
            })
            .collect()
    }

    #[test]
    fn the_icon_is_a_valid_deterministic_png_of_the_robot() {
        let png = model_png();
        assert_eq!(png, model_png(), "deterministic");
        let rgba = decode(&png);
        let at = |x: usize, y: usize| -> [u8; 4] { rgba[4 * (y * ICON_SIZE + x)..][..4].try_into().unwrap() };
        // Transparent corners, the base plate and the platform where the sketch puts them,
        // a leg's cylinder between them.
        for (x, y) in [(0, 0), (127, 0), (0, 127), (127, 127), (48, 70)] {
            assert_eq!(at(x, y)[3], 0, "({x}, {y}) is background");
        }
        assert_eq!(at(64, 112), [STEEL[0], STEEL[1], STEEL[2], 255]);
        assert_eq!(at(60, 29), [PLATFORM[0], PLATFORM[1], PLATFORM[2], 255]);
        let cyl = lerp([28.0, 101.0], [33.0, 41.0], 0.3);
        assert_eq!(at(cyl[0] as usize, cyl[1] as usize), [CYLINDER[0], CYLINDER[1], CYLINDER[2], 255]);
        // Anti-aliased edges: partly covered pixels exist.
        assert!(rgba.chunks(4).any(|p| p[3] > 0 && p[3] < 255));
        let opaque = rgba.chunks(4).filter(|p| p[3] == 255).count();
        assert!((2000..8000).contains(&opaque), "{opaque} opaque pixels");
    }

    /// `RPS3_ICON_OUT=path cargo test -p rps3-fmu --lib icon` writes the icon to look at.
    #[test]
    fn the_icon_can_be_written_out_to_look_at() {
        if let Ok(path) = std::env::var("RPS3_ICON_OUT") {
            std::fs::write(path, model_png()).unwrap();
        }
    }

    #[test]
    fn checksums_match_their_standard_check_values() {
        // The check values of the CRC catalogue and of RFC 1950's Adler-32 for "123456789".
        assert_eq!(crc32(b"123456789"), 0xcbf4_3926);
        assert_eq!(adler32(b"123456789"), 0x091e_01de);
        assert_eq!(adler32(b""), 1);
        let big = vec![7u8; 70_000];
        let z = zlib_stored(&big);
        assert_eq!(z.len(), 2 + 5 + 65535 + 5 + (70_000 - 65535) + 4);
    }
}
