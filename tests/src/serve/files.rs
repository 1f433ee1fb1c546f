//! The static-file handler: a GET or HEAD of a path becomes a file of the
//! served folder (200, 206, 304) or a short text error (400, 404, 405, 416,
//! 500) — every one of them with the security headers.

use std::io::{self, SeekFrom};
use std::path::{Path, PathBuf};

use hyper::body::Incoming;
use hyper::header::{self, HeaderMap, HeaderValue};
use hyper::{Method, Request, Response, StatusCode};
use tokio::io::AsyncSeekExt;

use super::body::Body;
use super::conditional::Validators;
use super::headers::{mime, secure};
use super::path::{self, Refused};
use super::range::{self, Part};
use super::server::Handler;

/// Bytes read from a file at a time: what one download holds in memory
/// (with hyper's buffer of the same size, see `Limits::max_head_bytes`).
pub const CHUNK_BYTES: usize = 16 * 1024;

/// Serves the files of one folder.
#[derive(Clone, Debug)]
pub struct StaticFiles {
    root: PathBuf,
    chunk: usize,
}

impl StaticFiles {
    /// Serves `root`, which must be a folder (it is resolved now, once, so
    /// every file is compared with its real path).
    ///
    /// # Errors
    /// When `root` is missing or not a folder.
    pub fn new(root: &Path) -> io::Result<Self> {
        let root = std::fs::canonicalize(root)?;
        if !root.is_dir() {
            return Err(io::Error::new(io::ErrorKind::NotADirectory, "not a folder"));
        }
        Ok(Self {
            root,
            chunk: CHUNK_BYTES,
        })
    }

    /// The folder served, canonical.
    #[must_use]
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The answer to `request`. HEAD gets GET's headers, its length
    /// included, and no body.
    pub async fn answer<B>(&self, request: &Request<B>) -> Response<Body> {
        let mut response = self.route(request).await;
        secure(response.headers_mut());
        if request.method() == Method::HEAD {
            let len = response.body().len();
            if response.status() != StatusCode::NOT_MODIFIED {
                response
                    .headers_mut()
                    .entry(header::CONTENT_LENGTH)
                    .or_insert_with(|| HeaderValue::from(len));
            }
            // Dropping a file body closes the file: nothing is read.
            *response.body_mut() = Body::empty();
        }
        response
    }

    async fn route<B>(&self, request: &Request<B>) -> Response<Body> {
        if !matches!(*request.method(), Method::GET | Method::HEAD) {
            let mut response = error(StatusCode::METHOD_NOT_ALLOWED);
            response
                .headers_mut()
                .insert(header::ALLOW, HeaderValue::from_static("GET, HEAD"));
            return response;
        }
        let found = match path::segments(request.uri().path()) {
            Ok(segments) => path::resolve(&self.root, &segments).await,
            Err(refused) => Err(refused),
        };
        match found {
            Ok(file) => self
                .send(request, &file)
                .await
                .unwrap_or_else(|_| error(StatusCode::INTERNAL_SERVER_ERROR)),
            Err(Refused::BadRequest) => error(StatusCode::BAD_REQUEST),
            Err(Refused::NotFound) => error(StatusCode::NOT_FOUND),
        }
    }

    /// The file at `path` (checked by `path::resolve`): whole, in part, or
    /// "not modified".
    async fn send<B>(&self, request: &Request<B>, path: &Path) -> io::Result<Response<Body>> {
        let mut file = tokio::fs::File::open(path).await?;
        let meta = file.metadata().await?;
        let len = meta.len();
        let version = Validators::of(&meta);
        let mut headers = HeaderMap::new();
        headers.insert(header::ACCEPT_RANGES, HeaderValue::from_static("bytes"));
        // The page changes with every build: the browser asks each time and
        // a 304 answers when nothing changed.
        headers.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-cache"));
        if let Some(etag) = &version.etag {
            headers.insert(header::ETAG, value(etag.clone())?);
        }
        if let Some(modified) = version.modified {
            headers.insert(
                header::LAST_MODIFIED,
                value(httpdate::fmt_http_date(modified))?,
            );
        }
        if version.not_modified(request.headers()) {
            return Ok(with_headers(
                StatusCode::NOT_MODIFIED,
                headers,
                Body::empty(),
            ));
        }
        // Ranges are defined for GET alone (RFC 9110 §14.2): HEAD gets the whole.
        let asked = request
            .headers()
            .get(header::RANGE)
            .filter(|_| request.method() == Method::GET && version.range_applies(request.headers()))
            .and_then(|r| r.to_str().ok());
        let part = asked.map_or(Part::Whole, |r| range::part(r, len));
        let (status, body) = match part {
            Part::Whole => (StatusCode::OK, Body::file(file, len, self.chunk)),
            Part::Bytes { first, last } => {
                file.seek(SeekFrom::Start(first)).await?;
                headers.insert(
                    header::CONTENT_RANGE,
                    value(format!("bytes {first}-{last}/{len}"))?,
                );
                let body = Body::file(file, last - first + 1, self.chunk);
                (StatusCode::PARTIAL_CONTENT, body)
            }
            Part::Unsatisfiable => {
                let mut response = error(StatusCode::RANGE_NOT_SATISFIABLE);
                headers.insert(header::CONTENT_RANGE, value(format!("bytes */{len}"))?);
                headers.remove(header::CACHE_CONTROL);
                response.headers_mut().extend(headers);
                return Ok(response);
            }
        };
        headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(mime(path)));
        Ok(with_headers(status, headers, body))
    }
}

impl Handler for StaticFiles {
    async fn handle(&self, request: Request<Incoming>) -> Response<Body> {
        self.answer(&request).await
    }
}

fn with_headers(status: StatusCode, headers: HeaderMap, body: Body) -> Response<Body> {
    let mut response = Response::new(body);
    *response.status_mut() = status;
    *response.headers_mut() = headers;
    response
}

/// A short text answer for an error: its status line's words.
fn error(status: StatusCode) -> Response<Body> {
    let text = format!("{}\n", status.canonical_reason().unwrap_or("error"));
    let mut headers = HeaderMap::new();
    headers.insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("text/plain; charset=utf-8"),
    );
    with_headers(status, headers, Body::bytes(text))
}

fn value(text: String) -> io::Result<HeaderValue> {
    HeaderValue::try_from(text).map_err(io::Error::other)
}
