//! Text on images with the public-domain 8x8 bitmap font of the `font8x8` crate
//! (no font files to ship or find).

use font8x8::UnicodeFonts;

/// Draws `text` at (x, y) with each font pixel `scale` x `scale` image pixels.
pub fn draw_text(img: &mut image::RgbaImage, x: u32, y: u32, scale: u32, color: [u8; 4], text: &str) {
    let mut cx = x;
    for ch in text.chars() {
        let glyph = font8x8::BASIC_FONTS.get(ch).or_else(|| font8x8::BASIC_FONTS.get('?')).unwrap_or([0; 8]);
        for (row, bits) in glyph.iter().enumerate() {
            for col in 0..8u32 {
                if bits >> col & 1 == 1 {
                    for dy in 0..scale {
                        for dx in 0..scale {
                            let (px, py) = (cx + col * scale + dx, y + row as u32 * scale + dy);
                            if px < img.width() && py < img.height() {
                                img.put_pixel(px, py, image::Rgba(color));
                            }
                        }
                    }
                }
            }
        }
        cx += 8 * scale;
    }
}

/// Width in pixels of `text` at `scale`.
pub fn text_width(text: &str, scale: u32) -> u32 {
    text.chars().count() as u32 * 8 * scale
}
