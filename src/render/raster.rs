//! The software rasteriser: an RGB image, a colour + depth layer, triangles with perspective-correct
//! normals, and the 2D overlays (discs, lines, rectangles) drawn after shading.
//!
//! Depth is stored as inverse camera depth `1/z` (larger is nearer, 0 = nothing drawn), which is affine
//! in screen space and so interpolates exactly across a triangle.

/// An 8-bit RGB image, rows top to bottom.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub rgb: Vec<u8>,
}

impl Image {
    pub fn new(width: usize, height: usize, fill: [u8; 3]) -> Image {
        let mut rgb = Vec::with_capacity(width * height * 3);
        for _ in 0..width * height {
            rgb.extend_from_slice(&fill);
        }
        Image { width, height, rgb }
    }

    pub fn pixel(&self, x: usize, y: usize) -> [u8; 3] {
        let i = 3 * (y * self.width + x);
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }

    pub fn set_pixel(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            let i = 3 * (y as usize * self.width + x as usize);
            self.rgb[i..i + 3].copy_from_slice(&c);
        }
    }

    /// Blend `c` over the pixel with opacity `alpha` in [0, 1].
    pub fn blend_pixel(&mut self, x: i64, y: i64, c: [u8; 3], alpha: f32) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            let i = 3 * (y as usize * self.width + x as usize);
            for (dst, src) in self.rgb[i..i + 3].iter_mut().zip(c) {
                let old = *dst as f32;
                *dst = (old + (src as f32 - old) * alpha).round().clamp(0.0, 255.0) as u8;
            }
        }
    }

    pub fn fill_rect(&mut self, x: i64, y: i64, w: usize, h: usize, c: [u8; 3]) {
        for yy in y..y + h as i64 {
            for xx in x..x + w as i64 {
                self.set_pixel(xx, yy, c);
            }
        }
    }

    pub fn blend_rect(&mut self, x: i64, y: i64, w: usize, h: usize, c: [u8; 3], alpha: f32) {
        for yy in y..y + h as i64 {
            for xx in x..x + w as i64 {
                self.blend_pixel(xx, yy, c, alpha);
            }
        }
    }

    /// A filled disc with a soft (one pixel) edge.
    pub fn disc(&mut self, cx: f64, cy: f64, radius: f64, c: [u8; 3]) {
        let r = radius.ceil() as i64 + 1;
        let (ix, iy) = (cx.round() as i64, cy.round() as i64);
        for y in iy - r..=iy + r {
            for x in ix - r..=ix + r {
                let d = ((x as f64 - cx).powi(2) + (y as f64 - cy).powi(2)).sqrt();
                let cover = (radius + 0.5 - d).clamp(0.0, 1.0) as f32;
                if cover > 0.0 {
                    self.blend_pixel(x, y, c, cover);
                }
            }
        }
    }

    /// A line of the given width with soft edges.
    pub fn line(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, width: f64, c: [u8; 3]) {
        let (dx, dy) = (x1 - x0, y1 - y0);
        let len2 = dx * dx + dy * dy;
        let half = width / 2.0;
        let (minx, maxx) = (x0.min(x1) - half - 1.0, x0.max(x1) + half + 1.0);
        let (miny, maxy) = (y0.min(y1) - half - 1.0, y0.max(y1) + half + 1.0);
        for y in miny.floor() as i64..=maxy.ceil() as i64 {
            for x in minx.floor() as i64..=maxx.ceil() as i64 {
                let (px, py) = (x as f64 - x0, y as f64 - y0);
                let t = if len2 > 0.0 {
                    ((px * dx + py * dy) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let d = ((px - t * dx).powi(2) + (py - t * dy).powi(2)).sqrt();
                let cover = (half + 0.5 - d).clamp(0.0, 1.0) as f32;
                if cover > 0.0 {
                    self.blend_pixel(x, y, c, cover);
                }
            }
        }
    }

    /// Copy `src` into this image with its top-left corner at (x, y).
    pub fn blit(&mut self, src: &Image, x: usize, y: usize) {
        for row in 0..src.height.min(self.height.saturating_sub(y)) {
            let w = src.width.min(self.width.saturating_sub(x));
            let d = 3 * ((y + row) * self.width + x);
            let s = 3 * row * src.width;
            self.rgb[d..d + 3 * w].copy_from_slice(&src.rgb[s..s + 3 * w]);
        }
    }
}

/// A vertex after projection: pixel position, inverse depth and the world normal divided by depth
/// (so that interpolating it linearly in screen space is perspective-correct).
#[derive(Clone, Copy, Debug, Default)]
pub struct ScreenVertex {
    pub x: f32,
    pub y: f32,
    pub inv_z: f32,
    pub n_over_z: [f32; 3],
}

/// Linear-light colour plus inverse depth per pixel, at the internal (supersampled) resolution, and a
/// tag per pixel saying what was drawn there (0 = nothing / background, else the caller's tag).
pub struct Layer {
    pub width: usize,
    pub height: usize,
    pub colour: Vec<[f32; 3]>,
    pub inv_z: Vec<f32>,
    pub tag: Vec<u8>,
}

impl Layer {
    pub fn new(width: usize, height: usize) -> Layer {
        let n = width * height;
        Layer {
            width,
            height,
            colour: vec![[0.0; 3]; n],
            inv_z: vec![0.0; n],
            tag: vec![0; n],
        }
    }

    /// Forget depth and tags (colour is overwritten wherever something is drawn).
    pub fn clear(&mut self) {
        self.inv_z.fill(0.0);
        self.tag.fill(0);
    }

    /// Per block of `factor` x `factor` pixels, the tag drawn on at least half of them (else 0).
    pub fn majority_tags(&self, factor: usize) -> Vec<u8> {
        let (w, h) = (self.width / factor, self.height / factor);
        let mut out = vec![0; w * h];
        let mut counts = [0usize; 256];
        for y in 0..h {
            for x in 0..w {
                counts.fill(0);
                for sy in 0..factor {
                    let row = (y * factor + sy) * self.width + x * factor;
                    for t in &self.tag[row..row + factor] {
                        counts[*t as usize] += 1;
                    }
                }
                let (best, n) = counts
                    .iter()
                    .enumerate()
                    .skip(1)
                    .max_by_key(|(_, n)| **n)
                    .expect("255 tags");
                if 2 * n >= factor * factor {
                    out[y * w + x] = best as u8;
                }
            }
        }
        out
    }

    /// Fill one triangle, depth-tested against this layer, tagging its pixels with `tag`; `shade` maps
    /// the interpolated world normal (not normalised) to a colour.
    pub fn triangle(
        &mut self,
        v: [ScreenVertex; 3],
        tag: u8,
        shade: &impl Fn([f32; 3]) -> [f32; 3],
    ) {
        let [a, b, c] = v;
        let area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
        if area.abs() < 1e-12 {
            return;
        }
        let inv_area = 1.0 / area;
        let minx = a.x.min(b.x).min(c.x).floor().max(0.0) as usize;
        let miny = a.y.min(b.y).min(c.y).floor().max(0.0) as usize;
        let maxx = (a.x.max(b.x).max(c.x).ceil() as i64).min(self.width as i64 - 1);
        let maxy = (a.y.max(b.y).max(c.y).ceil() as i64).min(self.height as i64 - 1);
        if maxx < minx as i64 || maxy < miny as i64 {
            return;
        }
        for py in miny..=maxy as usize {
            let sy = py as f32 + 0.5;
            for px in minx..=maxx as usize {
                let sx = px as f32 + 0.5;
                // Barycentric weights; the sign of `area` makes either winding work.
                let w0 = ((b.x - sx) * (c.y - sy) - (b.y - sy) * (c.x - sx)) * inv_area;
                let w1 = ((c.x - sx) * (a.y - sy) - (c.y - sy) * (a.x - sx)) * inv_area;
                let w2 = 1.0 - w0 - w1;
                if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                    continue;
                }
                let iz = w0 * a.inv_z + w1 * b.inv_z + w2 * c.inv_z;
                let i = py * self.width + px;
                if iz <= self.inv_z[i] {
                    continue;
                }
                let n = [
                    w0 * a.n_over_z[0] + w1 * b.n_over_z[0] + w2 * c.n_over_z[0],
                    w0 * a.n_over_z[1] + w1 * b.n_over_z[1] + w2 * c.n_over_z[1],
                    w0 * a.n_over_z[2] + w1 * b.n_over_z[2] + w2 * c.n_over_z[2],
                ];
                self.inv_z[i] = iz;
                self.tag[i] = tag;
                self.colour[i] = shade(n);
            }
        }
    }
}

/// Entries of the linear-to-8-bit table, which is indexed by the square root of linear light so the
/// darks (where gamma 2.2 is steep) get enough entries: every 8-bit level round-trips.
pub const GAMMA_STEPS: usize = 1 << 12;

/// Linear light to 8-bit gamma 2.2, tabulated once: entry i is the level of linear (i / (N - 1))^2.
pub fn gamma_table() -> &'static [u8] {
    static TABLE: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        (0..GAMMA_STEPS)
            .map(|i| {
                let root = i as f32 / (GAMMA_STEPS - 1) as f32;
                (255.0 * (root * root).powf(1.0 / 2.2)).round() as u8
            })
            .collect()
    })
}

/// Linear light in [0, 1] to 8-bit gamma 2.2 through `table` (from [`gamma_table`]).
#[inline]
pub fn to_srgb(table: &[u8], v: f32) -> u8 {
    table[(v.clamp(0.0, 1.0).sqrt() * (GAMMA_STEPS - 1) as f32 + 0.5) as usize]
}

/// sRGB-ish 8-bit colour to linear light (gamma 2.2), the space shading and blending happen in.
pub fn linear(c: [u8; 3]) -> [f32; 3] {
    c.map(|v| (v as f32 / 255.0).powf(2.2))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vert(x: f32, y: f32, z: f32) -> ScreenVertex {
        ScreenVertex {
            x,
            y,
            inv_z: 1.0 / z,
            n_over_z: [0.0, 0.0, 1.0 / z],
        }
    }

    #[test]
    fn gamma_table_round_trips_8_bit_levels() {
        let t = gamma_table();
        for v in 0u8..=255 {
            assert_eq!(to_srgb(t, linear([v; 3])[0]), v);
        }
    }

    #[test]
    fn triangle_covers_its_interior_in_either_winding_and_respects_depth() {
        for flip in [false, true] {
            let mut layer = Layer::new(20, 20);
            let (p, q) = if flip {
                (vert(18.0, 2.0, 2.0), vert(2.0, 18.0, 2.0))
            } else {
                (vert(2.0, 18.0, 2.0), vert(18.0, 2.0, 2.0))
            };
            layer.triangle([vert(2.0, 2.0, 2.0), p, q], 1, &|_| [1.0, 0.0, 0.0]);
            assert!(layer.inv_z[5 * 20 + 5] > 0.0);
            assert_eq!(layer.inv_z[17 * 20 + 17], 0.0, "outside the hypotenuse");
            // A farther triangle over the same pixels changes nothing; a nearer one wins.
            layer.triangle(
                [
                    vert(0.0, 0.0, 5.0),
                    vert(0.0, 19.0, 5.0),
                    vert(19.0, 0.0, 5.0),
                ],
                2,
                &|_| [0.0, 1.0, 0.0],
            );
            assert_eq!(layer.colour[5 * 20 + 5], [1.0, 0.0, 0.0]);
            layer.triangle(
                [
                    vert(0.0, 0.0, 1.0),
                    vert(0.0, 19.0, 1.0),
                    vert(19.0, 0.0, 1.0),
                ],
                3,
                &|_| [0.0, 0.0, 1.0],
            );
            assert_eq!(layer.colour[5 * 20 + 5], [0.0, 0.0, 1.0]);
            assert_eq!(layer.tag[5 * 20 + 5], 3);
        }
    }
}
