//! The `rgb_array` frame: the field seen from above, drawn straight into an H x W x 3 byte
//! buffer (world y points up, so rows are flipped). Pursuers are blue, active evaders red,
//! captured evaders grey; each UAV has a heading tick and a fading trail, each evader its
//! capture ring, each pursuer a faint line to its allocated evader.

use std::collections::VecDeque;

/// Longest side of a frame in pixels.
pub const FRAME_PIXELS: usize = 600;
/// Trail points kept per UAV.
pub const TRAIL_POINTS: usize = 300;

const BACKGROUND: [u8; 3] = [246, 246, 241];
const BORDER: [u8; 3] = [60, 60, 60];
const PURSUER: [u8; 3] = [31, 119, 180];
const EVADER: [u8; 3] = [214, 39, 40];
const CAPTURED: [u8; 3] = [150, 150, 150];
const TARGET_LINE: [u8; 3] = [190, 205, 225];

/// One UAV as drawn: position (m), heading (rad), trail (oldest first).
pub struct Mark<'a> {
    pub x: f64,
    pub y: f64,
    pub heading: f64,
    pub colour_kind: Kind,
    pub trail: &'a VecDeque<(f64, f64)>,
}

/// What a mark is, for its colour.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Pursuer,
    Evader,
    Captured,
}

/// Frame size in pixels (width, height) for a W x H field.
pub fn frame_size(width: f64, height: f64) -> (usize, usize) {
    let scale = FRAME_PIXELS as f64 / width.max(height);
    (
        ((width * scale).round() as usize).max(8),
        ((height * scale).round() as usize).max(8),
    )
}

/// A frame buffer with the world-to-pixel map of one field.
pub struct Canvas<'a> {
    pixels: &'a mut [u8],
    width: usize,
    height: usize,
    scale: f64,
}

impl<'a> Canvas<'a> {
    /// `pixels` holds `frame_size(field_w, field_h)` RGB pixels, row-major.
    pub fn new(pixels: &'a mut [u8], field_w: f64, field_h: f64) -> Self {
        let (width, height) = frame_size(field_w, field_h);
        assert_eq!(pixels.len(), width * height * 3, "frame buffer size");
        let scale = (width as f64 - 1.0) / field_w;
        Canvas {
            pixels,
            width,
            height,
            scale,
        }
    }

    fn to_px(&self, x: f64, y: f64) -> (f64, f64) {
        (x * self.scale, (self.height as f64 - 1.0) - y * self.scale)
    }

    fn put(&mut self, px: i64, py: i64, colour: [u8; 3]) {
        if px >= 0 && py >= 0 && (px as usize) < self.width && (py as usize) < self.height {
            let k = (py as usize * self.width + px as usize) * 3;
            self.pixels[k..k + 3].copy_from_slice(&colour);
        }
    }

    fn line(&mut self, a: (f64, f64), b: (f64, f64), colour: [u8; 3]) {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        // Non-finite or absurdly long segments (a UAV far outside) are clipped by `put`,
        // but their step count must stay bounded.
        let steps = dx
            .abs()
            .max(dy.abs())
            .ceil()
            .clamp(1.0, 4.0 * FRAME_PIXELS as f64) as usize;
        for s in 0..=steps {
            let t = s as f64 / steps as f64;
            self.put(
                (a.0 + t * dx).round() as i64,
                (a.1 + t * dy).round() as i64,
                colour,
            );
        }
    }

    fn disc(&mut self, centre: (f64, f64), radius: f64, colour: [u8; 3]) {
        let r = radius.ceil() as i64;
        let (cx, cy) = (centre.0.round() as i64, centre.1.round() as i64);
        for oy in -r..=r {
            for ox in -r..=r {
                if ((ox * ox + oy * oy) as f64) <= radius * radius {
                    self.put(cx + ox, cy + oy, colour);
                }
            }
        }
    }

    fn ring(&mut self, centre: (f64, f64), radius: f64, colour: [u8; 3]) {
        let segments = ((radius * 6.0).ceil() as usize).clamp(12, 720);
        for s in 0..segments {
            let a = std::f64::consts::TAU * s as f64 / segments as f64;
            let b = std::f64::consts::TAU * (s + 1) as f64 / segments as f64;
            self.line(
                (centre.0 + radius * a.cos(), centre.1 + radius * a.sin()),
                (centre.0 + radius * b.cos(), centre.1 + radius * b.sin()),
                colour,
            );
        }
    }

    /// Draws the whole scene; `targets[i]` is the index in `marks` of pursuer i's evader.
    pub fn draw(&mut self, marks: &[Mark<'_>], targets: &[(usize, usize)], capture_radius: f64) {
        for chunk in self.pixels.chunks_exact_mut(3) {
            chunk.copy_from_slice(&BACKGROUND);
        }
        let (w, h) = (self.width as f64 - 1.0, self.height as f64 - 1.0);
        for (a, b) in [
            ((0.0, 0.0), (w, 0.0)),
            ((w, 0.0), (w, h)),
            ((w, h), (0.0, h)),
            ((0.0, h), (0.0, 0.0)),
        ] {
            self.line(a, b, BORDER);
        }
        for &(p, e) in targets {
            let (a, b) = (
                self.to_px(marks[p].x, marks[p].y),
                self.to_px(marks[e].x, marks[e].y),
            );
            self.line(a, b, TARGET_LINE);
        }
        for mark in marks {
            let colour = colour_of(mark.colour_kind);
            let faded = fade(colour);
            let points: Vec<(f64, f64)> = mark.trail.iter().map(|&(x, y)| self.to_px(x, y)).collect();
            for pair in points.windows(2) {
                self.line(pair[0], pair[1], faded);
            }
        }
        for mark in marks {
            let centre = self.to_px(mark.x, mark.y);
            let colour = colour_of(mark.colour_kind);
            if mark.colour_kind == Kind::Evader {
                let r = capture_radius * self.scale;
                if r >= 3.0 {
                    self.ring(centre, r, fade(colour));
                }
            }
            self.disc(centre, 4.5, colour);
            let tip = (
                centre.0 + 12.0 * mark.heading.cos(),
                centre.1 - 12.0 * mark.heading.sin(),
            );
            self.line(centre, tip, colour);
        }
    }
}

fn colour_of(kind: Kind) -> [u8; 3] {
    match kind {
        Kind::Pursuer => PURSUER,
        Kind::Evader => EVADER,
        Kind::Captured => CAPTURED,
    }
}

/// Halfway between a colour and the background.
fn fade(colour: [u8; 3]) -> [u8; 3] {
    [0, 1, 2].map(|k| ((colour[k] as u16 + 2 * BACKGROUND[k] as u16) / 3) as u8)
}
