//! The one font of every figure, embedded in the binary (no system font lookup): DejaVu
//! Sans (Bitstream Vera licence, `assets/DejaVuSans-LICENSE.txt`).

use plotters::style::{register_font, FontStyle};
use std::sync::Once;

/// The family name figures use.
pub const FAMILY: &str = "sans-serif";

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// Registers the embedded font with plotters (once per process).
pub fn ensure_registered() {
    REGISTER.call_once(|| {
        if register_font(FAMILY, FontStyle::Normal, FONT).is_err() {
            panic!("the embedded DejaVu Sans font is invalid");
        }
    });
}
