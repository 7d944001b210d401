//! `pursuit report`: one self-contained HTML file with the training figures, the evaluation
//! table, the configs and animated replays, assembled by `pursuit_learn::apps::report`; this
//! file names the figures' folder and prints where the page went.

use anyhow::Result;
use pursuit_learn::apps::report::{write_report, ReportRequest};
use std::path::Path;

/// Builds the report of `request` into `out` (figures also as files in `OUT.figures/`, the
/// page's name without `.html`).
pub fn run(request: &ReportRequest<'_>, out: &Path) -> Result<()> {
    let stop = crate::interrupt::flag()?;
    write_report(request, out, &out.with_extension("figures"), &stop)?;
    println!("{}", out.display());
    Ok(())
}
