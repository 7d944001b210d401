//! HTML pieces shared by the report and its league section: text escaping and a heat map's
//! cell.

/// `text` with the characters HTML gives a meaning (`&`, `<`, `>`, `"`) escaped.
pub fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A heat map's table cell for `v` in [0, 1] (clamped), shaded from white (0) to red (1),
/// showing the value to three decimals.
pub fn heat_cell(v: f64) -> String {
    let v = v.clamp(0.0, 1.0);
    let shade = (255.0 * (1.0 - v)).round() as u8;
    format!("<td style=\"background:rgb(255,{shade},{shade})\">{v:.3}</td>")
}
