//! What every answer of `formica serve` says about itself: the security
//! headers (one place, so no answer can leave them out) and the MIME type of a
//! file by its name.

use std::path::Path;

use hyper::header::{self, HeaderMap, HeaderValue};

/// The page's own policy, the one web/index.html carries as a `<meta>` (a
/// test reads the page and compares): a share link is untrusted input, so
/// only the site's own scripts, styles and wasm module may run. Two exact
/// style attributes are allowed by their hashes (`'unsafe-hashes'`), no
/// other: plotters measures the plots' labels (sans-serif at 10 and 13 px,
/// in wasm/src/plots.rs) with a `<span>` styled by such an attribute. Images
/// and media may be `data:`/`blob:` because the plots' PNG export and the
/// WebM recorder hand their results over as blob URLs.
macro_rules! page_policy {
    () => {
        "default-src 'self'; script-src 'self' 'wasm-unsafe-eval'; style-src 'self' 'unsafe-hashes' 'sha256-XOAiOaF2cCpgDrZD3eOk3gSFwhL2DyVSBgGYmo2k0KU=' 'sha256-SGv2RoMEiDiquni0d2hRt3svFYmL+pk2L3jsGSOUnfU='; img-src 'self' data: blob:; media-src 'self' blob:; object-src 'none'; base-uri 'none'; form-action 'none'"
    };
}

/// The policy of web/index.html's `<meta>`, word for word.
pub const PAGE_CSP: &str = page_policy!();

/// The Content-Security-Policy header: the page's policy plus
/// `frame-ancestors *`, which a `<meta>` cannot carry (browsers ignore it
/// there). `*` on purpose: the page is made to be embedded in teaching
/// material (`?embed=1`), and a course site, a wiki or a slide deck on any
/// http(s) origin must be able to frame it. Framing cannot hurt the page:
/// it has no login, no session and nothing a click could spend, so the
/// clickjacking `frame-ancestors` guards against has nothing to take. (A
/// deck opened from a `file:` URL has no origin `*` matches; it has to be
/// served over http(s), for instance by this server.)
pub const CSP: &str = concat!(page_policy!(), "; frame-ancestors *");

/// Sets the headers every answer carries, whatever its status: a file, an
/// error, a 304, a 206 or a 416.
pub fn secure(headers: &mut HeaderMap) {
    // Never guess a type: a text file must not be run as a script.
    headers.insert(
        header::X_CONTENT_TYPE_OPTIONS,
        HeaderValue::from_static("nosniff"),
    );
    headers.insert(
        header::CONTENT_SECURITY_POLICY,
        HeaderValue::from_static(CSP),
    );
    // A query (`?preset=…`) is the only part of the page's address that a
    // Referer could carry (share links live in the fragment, never sent);
    // the page fetches nothing from elsewhere, so it sends no referrer.
    headers.insert(
        header::REFERRER_POLICY,
        HeaderValue::from_static("no-referrer"),
    );
    // Other sites may frame the page (a navigation, which this header does
    // not govern) but not pull its module or scripts into their own pages.
    headers.insert(
        "cross-origin-resource-policy",
        HeaderValue::from_static("same-origin"),
    );
}

/// Extensions and their types (a match on the lower-cased extension would
/// allocate; the list is short).
const TYPES: [(&str, &str); 17] = [
    ("html", "text/html; charset=utf-8"),
    ("js", "text/javascript; charset=utf-8"),
    ("mjs", "text/javascript; charset=utf-8"),
    ("css", "text/css; charset=utf-8"),
    ("wasm", "application/wasm"),
    ("json", "application/json"),
    ("png", "image/png"),
    ("bmp", "image/bmp"),
    ("svg", "image/svg+xml"),
    ("ico", "image/x-icon"),
    ("webm", "video/webm"),
    ("csv", "text/csv; charset=utf-8"),
    // Scenarios and notes are for a person to read in the browser:
    // text/plain shows them where text/markdown or application/toml
    // would be downloaded.
    ("toml", "text/plain; charset=utf-8"),
    ("md", "text/plain; charset=utf-8"),
    ("txt", "text/plain; charset=utf-8"),
    ("map", "application/json"),
    ("gif", "image/gif"),
];

/// The MIME type of a file, by its name.
#[must_use]
pub fn mime(path: &Path) -> &'static str {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
    let extension = name.rsplit_once('.').map_or("", |(_, e)| e);
    let is = |e: &str| extension.eq_ignore_ascii_case(e);
    // wasm-pack writes TypeScript declarations (`.d.ts`) beside the module:
    // they are for reading, so a browser shows them as text, and with
    // `nosniff` it never runs them as a script.
    if is("ts") {
        return "text/plain; charset=utf-8";
    }
    TYPES
        .iter()
        .find(|(e, _)| is(e))
        .map_or("application/octet-stream", |(_, t)| t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn types_follow_the_extension_in_any_case() {
        for (name, want) in [
            ("pkg/formica_wasm_bg.wasm", "application/wasm"),
            ("main.js", "text/javascript; charset=utf-8"),
            ("e2e.mjs", "text/javascript; charset=utf-8"),
            ("pkg/formica_wasm.d.ts", "text/plain; charset=utf-8"),
            ("pkg/package.json", "application/json"),
            ("style.css", "text/css; charset=utf-8"),
            ("INDEX.HTML", "text/html; charset=utf-8"),
            ("a.png", "image/png"),
            ("a.svg", "image/svg+xml"),
            ("test8.toml", "text/plain; charset=utf-8"),
            ("README.md", "text/plain; charset=utf-8"),
            ("run.webm", "video/webm"),
            ("no-extension", "application/octet-stream"),
            ("archive.tar.xz", "application/octet-stream"),
        ] {
            assert_eq!(mime(Path::new(name)), want, "{name}");
        }
    }

    #[test]
    fn the_header_policy_is_the_pages_and_lets_any_site_frame_it() {
        assert_eq!(
            CSP.strip_suffix("; frame-ancestors *"),
            Some(PAGE_CSP),
            "{CSP}"
        );
        let mut headers = HeaderMap::new();
        secure(&mut headers);
        assert_eq!(headers["x-content-type-options"], "nosniff");
        assert_eq!(headers["content-security-policy"], CSP);
        assert!(headers.contains_key("referrer-policy"));
        assert!(headers.contains_key("cross-origin-resource-policy"));
        assert!(
            !headers.contains_key("x-frame-options"),
            "would forbid embedding"
        );
    }
}
