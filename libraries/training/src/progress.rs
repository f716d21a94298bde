//! Progress of the long steps (rendering, training) on standard error.

/// A bar for a long step; it draws only on a terminal, so logs stay clean.
pub fn progress_bar(len: u64, what: &str) -> indicatif::ProgressBar {
    let style = indicatif::ProgressStyle::with_template(
        "{prefix} [{bar:30}] {pos}/{len} {msg} ({elapsed}, eta {eta})",
    )
    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
    .progress_chars("=> ");
    indicatif::ProgressBar::new(len).with_style(style).with_prefix(what.to_string())
}
