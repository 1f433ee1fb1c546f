//! The body of an answer: nothing, a few bytes held in memory (an error's
//! line of text), or a file read in chunks as the connection takes them — so
//! a download holds one chunk at a time, whatever the file's size.

use std::io;
use std::pin::Pin;
use std::task::{ready, Context, Poll};

use bytes::{Bytes, BytesMut};
use hyper::body::{Frame, SizeHint};
use tokio::fs::File;
use tokio::io::Take;

/// A response body with an exact length.
#[derive(Debug)]
pub struct Body(Kind);

#[derive(Debug)]
enum Kind {
    Empty,
    Bytes(Option<Bytes>),
    File {
        file: Take<File>,
        /// The chunk being read; a fresh one of `chunk` bytes once the last
        /// is handed to hyper.
        buf: BytesMut,
        chunk: usize,
        /// Bytes still to send: the length promised in Content-Length.
        left: u64,
    },
}

impl Body {
    /// No body.
    #[must_use]
    pub const fn empty() -> Self {
        Self(Kind::Empty)
    }

    /// Bytes held in memory (small ones: a line of text).
    #[must_use]
    pub fn bytes(bytes: impl Into<Bytes>) -> Self {
        Self(Kind::Bytes(Some(bytes.into())))
    }

    /// `len` bytes of `file` from where it stands, read `chunk` bytes at a
    /// time: hyper asks for the next chunk only once it has room for it, so
    /// a slow client holds one chunk, not the file.
    #[must_use]
    pub fn file(file: File, len: u64, chunk: usize) -> Self {
        use tokio::io::AsyncReadExt;
        Self(Kind::File {
            file: file.take(len),
            buf: BytesMut::new(),
            chunk,
            left: len,
        })
    }

    /// The body's length in bytes.
    #[must_use]
    pub fn len(&self) -> u64 {
        match &self.0 {
            Kind::Empty | Kind::Bytes(None) => 0,
            Kind::Bytes(Some(b)) => b.len() as u64,
            Kind::File { left, .. } => *left,
        }
    }

    /// Whether the body has no bytes (left).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl hyper::body::Body for Body {
    type Data = Bytes;
    type Error = io::Error;

    fn poll_frame(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
    ) -> Poll<Option<Result<Frame<Bytes>, io::Error>>> {
        match &mut self.0 {
            Kind::Empty | Kind::File { left: 0, .. } => Poll::Ready(None),
            Kind::Bytes(bytes) => Poll::Ready(bytes.take().map(|b| Ok(Frame::data(b)))),
            Kind::File {
                file,
                buf,
                chunk,
                left,
            } => {
                if buf.capacity() == 0 {
                    buf.reserve(*chunk);
                }
                let read = ready!(tokio_util::io::poll_read_buf(Pin::new(file), cx, buf));
                Poll::Ready(Some(match read {
                    // The file shrank under us: the promised length cannot
                    // be kept, so the connection must end rather than
                    // pass off a short body as whole.
                    Ok(0) => Err(io::Error::new(
                        io::ErrorKind::UnexpectedEof,
                        "the file got shorter while it was sent",
                    )),
                    Ok(n) => {
                        *left -= n as u64;
                        Ok(Frame::data(buf.split().freeze()))
                    }
                    Err(e) => Err(e),
                }))
            }
        }
    }

    fn is_end_stream(&self) -> bool {
        self.is_empty()
    }

    fn size_hint(&self) -> SizeHint {
        SizeHint::with_exact(self.len())
    }
}
