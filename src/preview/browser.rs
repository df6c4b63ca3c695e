//! `kinema preview --open`: the page opened in the desktop's default browser, with the
//! program each platform has for it (`open` on macOS, `explorer` on Windows, `xdg-open`
//! elsewhere). Opening is spawned and not waited for: the preview keeps serving.

/// The program that opens a URL in the default browser here.
pub const BROWSER_OPENER: &str = if cfg!(target_os = "macos") {
    "open"
} else if cfg!(windows) {
    "explorer"
} else {
    "xdg-open"
};

/// Starts [`BROWSER_OPENER`] on `url`.
///
/// # Errors
/// A sentence naming the program and why it did not start (none installed, say); the
/// caller tells the user to open the page themselves.
pub fn open_in_browser(url: &str) -> Result<(), String> {
    std::process::Command::new(BROWSER_OPENER)
        .arg(url)
        .spawn()
        .map(drop)
        .map_err(|e| format!("cannot open a browser ({BROWSER_OPENER}: {e})"))
}
