//! Validators of a file (ETag, Last-Modified) and the conditional headers
//! that use them: `If-None-Match` and `If-Modified-Since` (304), `If-Range`
//! (a range only of the version the client already holds).

use std::fs::Metadata;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use hyper::header::{self, HeaderMap};

/// What identifies one version of a file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Validators {
    /// A strong entity tag, `"<length>-<mtime>"` in hex: a rewrite of the
    /// file changes its time (or length), and so its tag. None when the file
    /// system gives no modification time.
    pub etag: Option<String>,
    /// The modification time, to the second (as HTTP dates are).
    pub modified: Option<SystemTime>,
}

impl Validators {
    /// The validators of a file from its metadata.
    #[must_use]
    pub fn of(meta: &Metadata) -> Self {
        let since = meta
            .modified()
            .ok()
            .and_then(|t| t.duration_since(UNIX_EPOCH).ok());
        Self {
            etag: since.map(|d| {
                format!(
                    "\"{:x}-{:x}.{:x}\"",
                    meta.len(),
                    d.as_secs(),
                    d.subsec_nanos()
                )
            }),
            modified: since.map(|d| UNIX_EPOCH + Duration::from_secs(d.as_secs())),
        }
    }

    /// Whether the client's copy is this version (a 304 answers).
    /// `If-None-Match` decides when present (weak comparison, `*` for any);
    /// otherwise `If-Modified-Since`.
    #[must_use]
    pub fn not_modified(&self, headers: &HeaderMap) -> bool {
        if let Some(tags) = headers.get(header::IF_NONE_MATCH) {
            let Some(etag) = &self.etag else {
                return false;
            };
            return tags.to_str().is_ok_and(|tags| {
                tags.split(',')
                    .map(str::trim)
                    .any(|tag| tag == "*" || tag.strip_prefix("W/").unwrap_or(tag) == etag)
            });
        }
        match (self.modified, http_date(headers, header::IF_MODIFIED_SINCE)) {
            (Some(modified), Some(since)) => modified <= since,
            _ => false,
        }
    }

    /// Whether a `Range` may be honoured: there is no `If-Range`, or it
    /// names this version exactly (a strong tag, or the exact date).
    #[must_use]
    pub fn range_applies(&self, headers: &HeaderMap) -> bool {
        let Some(value) = headers.get(header::IF_RANGE) else {
            return true;
        };
        let Ok(value) = value.to_str() else {
            return false;
        };
        if value.starts_with('"') || value.starts_with("W/") {
            self.etag.as_deref() == Some(value.trim())
        } else {
            self.modified.is_some() && self.modified == httpdate::parse_http_date(value).ok()
        }
    }
}

fn http_date(headers: &HeaderMap, name: header::HeaderName) -> Option<SystemTime> {
    httpdate::parse_http_date(headers.get(name)?.to_str().ok()?).ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use hyper::header::HeaderValue;

    fn version() -> Validators {
        Validators {
            etag: Some("\"10-5.0\"".into()),
            modified: Some(UNIX_EPOCH + Duration::from_secs(1_000_000_000)),
        }
    }

    fn with(name: header::HeaderName, value: &'static str) -> HeaderMap {
        let mut headers = HeaderMap::new();
        headers.insert(name, HeaderValue::from_static(value));
        headers
    }

    #[test]
    fn if_none_match_compares_weakly_and_wins_over_the_date() {
        let v = version();
        assert!(v.not_modified(&with(header::IF_NONE_MATCH, "\"10-5.0\"")));
        assert!(v.not_modified(&with(header::IF_NONE_MATCH, "\"x\", W/\"10-5.0\"")));
        assert!(v.not_modified(&with(header::IF_NONE_MATCH, "*")));
        assert!(!v.not_modified(&with(header::IF_NONE_MATCH, "\"10-5.1\"")));
        let mut both = with(header::IF_NONE_MATCH, "\"other\"");
        both.insert(
            header::IF_MODIFIED_SINCE,
            HeaderValue::from_static("Sun, 09 Sep 2001 01:46:40 GMT"),
        );
        assert!(!v.not_modified(&both), "a tag that differs decides");
        assert!(!v.not_modified(&HeaderMap::new()));
    }

    #[test]
    fn if_modified_since_is_to_the_second() {
        let v = version();
        // 1 000 000 000 s after the epoch is Sun, 09 Sep 2001 01:46:40 GMT.
        assert!(v.not_modified(&with(
            header::IF_MODIFIED_SINCE,
            "Sun, 09 Sep 2001 01:46:40 GMT"
        )));
        assert!(v.not_modified(&with(
            header::IF_MODIFIED_SINCE,
            "Sun, 09 Sep 2001 01:46:41 GMT"
        )));
        assert!(!v.not_modified(&with(
            header::IF_MODIFIED_SINCE,
            "Sun, 09 Sep 2001 01:46:39 GMT"
        )));
        assert!(!v.not_modified(&with(header::IF_MODIFIED_SINCE, "yesterday")));
    }

    #[test]
    fn if_range_needs_this_very_version() {
        let v = version();
        assert!(v.range_applies(&HeaderMap::new()));
        assert!(v.range_applies(&with(header::IF_RANGE, "\"10-5.0\"")));
        assert!(
            !v.range_applies(&with(header::IF_RANGE, "W/\"10-5.0\"")),
            "weak never"
        );
        assert!(!v.range_applies(&with(header::IF_RANGE, "\"old\"")));
        assert!(v.range_applies(&with(header::IF_RANGE, "Sun, 09 Sep 2001 01:46:40 GMT")));
        assert!(!v.range_applies(&with(header::IF_RANGE, "Sun, 09 Sep 2001 01:46:41 GMT")));
    }
}
