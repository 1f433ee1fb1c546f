//! `formica serve`'s answers, over real sockets to the server run in-process
//! on 127.0.0.1: what it serves (types, folders, HEAD, ranges, 304s), what it
//! refuses (climbing out, symlinks out, dotfiles, the test scripts, bad
//! paths, other methods), and the headers every answer carries.
#![expect(
    clippy::expect_used,
    reason = "tests: a failed expectation is a failed test"
)]

mod http;

use formica_headless::serve::{CSP, PAGE_CSP};
use http::{ask, exchange, get, limits, pattern, put, site, start, Reply, SECRET};

/// The page's real files, as `scripts/serve.sh` serves them.
fn web() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../web")
}

fn assert_secure(reply: &Reply, what: &str) {
    for (name, want) in [
        ("x-content-type-options", "nosniff"),
        ("content-security-policy", CSP),
        ("referrer-policy", "no-referrer"),
        ("cross-origin-resource-policy", "same-origin"),
    ] {
        assert_eq!(
            reply.header(name),
            Some(want),
            "{name} on {what}: {reply:?}"
        );
    }
}

fn assert_not_found(reply: &Reply, what: &str) {
    assert_eq!(reply.status, 404, "{what}: {}", reply.text());
    assert_eq!(
        reply.text(),
        "Not Found\n",
        "{what}: the one 404, whatever lies there"
    );
    assert!(!reply.text().contains(SECRET), "{what}");
    assert_secure(reply, what);
}

#[test]
fn files_come_with_their_types_and_folders_with_their_index() {
    let (root, _) = site("types");
    let files = [
        ("index.html", "text/html; charset=utf-8"),
        ("pkg/formica_wasm_bg.wasm", "application/wasm"),
        ("pkg/formica_wasm.js", "text/javascript; charset=utf-8"),
        ("pkg/formica_wasm.d.ts", "text/plain; charset=utf-8"),
        ("pkg/package.json", "application/json"),
        ("worker.mjs", "text/javascript; charset=utf-8"),
        ("style.css", "text/css; charset=utf-8"),
        ("a.png", "image/png"),
        ("a.svg", "image/svg+xml"),
        ("test8.toml", "text/plain; charset=utf-8"),
        ("README.md", "text/plain; charset=utf-8"),
        ("run.webm", "video/webm"),
        ("caf\u{e9} au lait.txt", "text/plain; charset=utf-8"),
        ("sub/index.html", "text/html; charset=utf-8"),
    ];
    for (i, (name, _)) in files.iter().enumerate() {
        put(&root, name, format!("file {i}: {name}"));
    }
    std::fs::create_dir(root.join("empty")).expect("dir");
    let server = start(&root, limits());
    for (i, (name, mime)) in files.iter().enumerate() {
        let path = format!("/{}", name.replace('\u{e9}', "%C3%A9").replace(' ', "%20"));
        let reply = get(server.address, &path);
        assert_eq!(reply.status, 200, "{path}");
        assert_eq!(reply.header("content-type"), Some(*mime), "{path}");
        assert_eq!(reply.text(), format!("file {i}: {name}"), "{path}");
        assert_eq!(reply.header("accept-ranges"), Some("bytes"), "{path}");
    }
    for path in ["/", "/?preset=test8", "//"] {
        assert_eq!(
            get(server.address, path).text(),
            "file 0: index.html",
            "{path}"
        );
    }
    for path in ["/sub", "/sub/"] {
        assert_eq!(
            get(server.address, path).text(),
            "file 13: sub/index.html",
            "{path}"
        );
    }
    assert_not_found(
        &get(server.address, "/empty/"),
        "a folder with no index.html",
    );
    assert_not_found(&get(server.address, "/missing.js"), "a missing file");
}

#[test]
fn paths_that_climb_out_are_not_found_and_tell_nothing() {
    let (root, _) = site("climb");
    put(&root, "index.html", "home");
    put(&root, "sub/a.txt", "a");
    let server = start(&root, limits());
    for path in [
        "/../outside/secret.txt",
        "/sub/../../outside/secret.txt",
        "/%2e%2e/outside/secret.txt",
        "/%2E%2E/outside/secret.txt",
        "/.%2e/outside/secret.txt",
        "/%2e%2e%2foutside%2fsecret.txt",
        "/sub/..%2F..%2Foutside%2Fsecret.txt",
        "/..%5coutside%5csecret.txt",
        "/%2e%2e/%2e%2e/%2e%2e/%2e%2e/%2e%2e/%2e%2e/%2e%2e/etc/passwd",
        "//etc/passwd",
        "/%2fetc%2fpasswd",
        "/sub/%00/../../outside/secret.txt",
        // The same climbs to a file that does not exist: the same answer.
        "/../outside/nothing.txt",
        "/%2e%2e/outside/nothing.txt",
    ] {
        assert_not_found(&get(server.address, path), path);
    }
    // The absolute form of a target, as a proxy would send it.
    let reply = exchange(
        server.address,
        b"GET http://test/../outside/secret.txt HTTP/1.1\r\nHost: test\r\nConnection: close\r\n\r\n",
    );
    assert_not_found(&reply, "an absolute-form target");
    // The folder's own absolute path is not a way in either.
    let absolute = format!("{}/../outside/secret.txt", root.display());
    assert_not_found(&get(server.address, &absolute), &absolute);
}

#[test]
#[cfg(unix)]
fn symlinks_are_followed_only_to_files_inside_the_folder() {
    use std::os::unix::fs::symlink;
    let (root, outside) = site("links");
    put(&root, "pkg/m.js", "the module");
    put(&root, ".env", "TOKEN=hidden");
    put(&root, "tests/e2e.mjs", "a test script");
    symlink(outside.join("secret.txt"), root.join("leak.txt")).expect("link");
    symlink("../outside/secret.txt", root.join("relative-leak.txt")).expect("link");
    symlink(&outside, root.join("leak-dir")).expect("link");
    symlink(root.join("leak.txt"), root.join("chain.txt")).expect("link");
    std::fs::create_dir(root.join("trap")).expect("dir");
    symlink(outside.join("secret.txt"), root.join("trap/index.html")).expect("link");
    symlink(root.join(".env"), root.join("env.txt")).expect("link");
    symlink(root.join("tests/e2e.mjs"), root.join("visible.mjs")).expect("link");
    symlink(root.join("pkg/m.js"), root.join("alias.js")).expect("link");
    symlink(root.join("pkg"), root.join("lib")).expect("link");
    let server = start(&root, limits());
    for path in [
        "/leak.txt",
        "/relative-leak.txt",
        "/leak-dir/secret.txt",
        "/leak-dir/",
        "/chain.txt",
        "/trap/",
        "/env.txt",
        "/visible.mjs",
    ] {
        assert_not_found(&get(server.address, path), path);
    }
    // A link inside the folder to a file inside it is served: the page may
    // keep one module under two names.
    for path in ["/alias.js", "/lib/m.js"] {
        let reply = get(server.address, path);
        assert_eq!(
            (reply.status, reply.text().as_str()),
            (200, "the module"),
            "{path}"
        );
    }
}

#[test]
fn dotfiles_and_the_test_scripts_are_not_served() {
    let (root, _) = site("hidden");
    for name in [
        ".env",
        ".git/config",
        "pkg/.gitignore",
        ".well-hidden/file.txt",
        "tests/e2e.mjs",
        "tests/package.json",
        "tests/node_modules/playwright-core/index.js",
        "node_modules/x/index.js",
        "sub/tests/a.html",
    ] {
        put(&root, name, format!("{SECRET}: {name}"));
    }
    put(&root, "pkg/formica_wasm.js", "served");
    let server = start(&root, limits());
    for path in [
        "/.env",
        "/%2eenv",
        "/.git/config",
        "/.git/",
        "/pkg/.gitignore",
        "/.well-hidden/file.txt",
        "/tests/e2e.mjs",
        "/tests/",
        "/tests",
        "/TESTS/e2e.mjs",
        "/tests/package.json",
        "/tests/node_modules/playwright-core/index.js",
        "/node_modules/x/index.js",
        "/sub/tests/a.html",
    ] {
        assert_not_found(&get(server.address, path), path);
    }
    assert_eq!(get(server.address, "/pkg/formica_wasm.js").status, 200);
}

#[test]
fn the_pages_own_folder_is_served_without_its_tests() {
    let server = start(&web(), limits());
    let page = get(server.address, "/");
    assert_eq!(page.status, 200);
    assert!(
        page.text()
            .contains(">Formica — robot formations held by potential fields</title>"),
        "{}",
        page.text()
    );
    assert_eq!(get(server.address, "/main.js").status, 200);
    for path in [
        "/tests/e2e.mjs",
        "/tests/package.json",
        "/tests/hostile.mjs",
    ] {
        assert_not_found(&get(server.address, path), path);
    }
}

#[test]
fn the_header_policy_is_the_pages_own_plus_frame_ancestors() {
    let html = std::fs::read_to_string(web().join("index.html")).expect("web/index.html");
    let meta = html
        .split("http-equiv=\"Content-Security-Policy\" content=\"")
        .nth(1)
        .and_then(|rest| rest.split('"').next())
        .expect("the page's CSP <meta>");
    assert_eq!(meta, PAGE_CSP, "web/index.html and the server say the same");
    let server = start(&web(), limits());
    let page = get(server.address, "/");
    assert_eq!(
        page.header("content-security-policy"),
        Some(format!("{meta}; frame-ancestors *").as_str()),
        "the page may be framed by teaching material on any site"
    );
    assert_eq!(
        page.header("x-frame-options"),
        None,
        "it would forbid embedding"
    );
}

#[test]
fn paths_that_do_not_decode_get_a_400_not_a_closed_socket() {
    let (root, _) = site("bad-paths");
    put(&root, "index.html", "home");
    let server = start(&root, limits());
    for path in [
        "/%ff",
        "/%FF%FE",
        "/%zz",
        "/a%",
        "/a%4",
        "/%c3%28",
        "/ok/%e2%82",
    ] {
        let reply = get(server.address, path);
        assert_eq!(reply.status, 400, "{path}: {}", reply.text());
        assert_secure(&reply, path);
    }
    // Raw bytes outside ASCII never reach a handler: hyper itself answers
    // 400 (see the module's doc) — an answer still, not a dropped connection.
    let reply = exchange(
        server.address,
        b"GET /\xff\xfe.js HTTP/1.1\r\nHost: test\r\nConnection: close\r\n\r\n",
    );
    assert_eq!(reply.status, 400);
}

#[test]
fn other_methods_get_405_with_allow() {
    let (root, _) = site("methods");
    put(&root, "index.html", "home");
    let server = start(&root, limits());
    for method in ["POST", "PUT", "DELETE", "OPTIONS", "PATCH", "TRACE", "BREW"] {
        let reply = ask(
            server.address,
            method,
            "/index.html",
            &[("Content-Length", "0")],
        );
        assert_eq!(reply.status, 405, "{method}");
        assert_eq!(reply.header("allow"), Some("GET, HEAD"), "{method}");
        assert_secure(&reply, method);
    }
    let with_body = exchange(
        server.address,
        b"POST / HTTP/1.1\r\nHost: test\r\nContent-Length: 5\r\nConnection: close\r\n\r\nhello",
    );
    assert_eq!(with_body.status, 405);
}

#[test]
fn head_gives_gets_headers_and_no_body() {
    let (root, _) = site("head");
    let bytes = pattern(50_000);
    put(&root, "pkg/m.wasm", &bytes);
    let server = start(&root, limits());
    let full = get(server.address, "/pkg/m.wasm");
    let head = ask(server.address, "HEAD", "/pkg/m.wasm", &[]);
    assert_eq!(head.status, 200);
    assert_eq!(head.header("content-length"), Some("50000"));
    assert!(head.body.is_empty(), "{} body bytes", head.body.len());
    for name in ["content-type", "etag", "last-modified", "accept-ranges"] {
        assert_eq!(head.header(name), full.header(name), "{name}");
    }
    assert_secure(&head, "HEAD");
    let missing = ask(server.address, "HEAD", "/missing", &[]);
    assert_eq!(
        (missing.status, missing.header("content-length")),
        (404, Some("10"))
    );
    assert!(missing.body.is_empty());
    // On one connection, the next answer starts right after HEAD's head:
    // not a byte of body came between.
    let both = exchange(
        server.address,
        b"HEAD /pkg/m.wasm HTTP/1.1\r\nHost: test\r\n\r\nGET /pkg/m.wasm HTTP/1.1\r\nHost: test\r\nConnection: close\r\n\r\n",
    );
    assert_eq!(both.status, 200);
    let second = http::parse(&both.body).expect("a second answer right after the first head");
    assert_eq!(second.status, 200);
    assert_eq!(second.body, bytes);
}

#[test]
fn ranges_give_exact_bytes_and_416_past_the_end() {
    let (root, _) = site("ranges");
    let bytes = pattern(100_000);
    put(&root, "big.bin", &bytes);
    let server = start(&root, limits());
    let whole = get(server.address, "/big.bin");
    assert_eq!(whole.body, bytes);
    for (range, first, last) in [
        ("bytes=0-0", 0, 0),
        ("bytes=10-19", 10, 19),
        ("bytes=1000-70000", 1000, 70_000),
        ("bytes=99990-", 99_990, 99_999),
        ("bytes=-7", 99_993, 99_999),
        ("bytes=5-999999", 5, 99_999),
        ("bytes=-999999", 0, 99_999),
    ] {
        let reply = ask(server.address, "GET", "/big.bin", &[("Range", range)]);
        assert_eq!(reply.status, 206, "{range}");
        assert_eq!(
            reply.header("content-range"),
            Some(format!("bytes {first}-{last}/100000").as_str()),
            "{range}"
        );
        assert_eq!(
            reply.header("content-length"),
            Some((last - first + 1).to_string().as_str())
        );
        assert!(
            reply.body == bytes[first..=last],
            "{range}: the bytes, exactly"
        );
        assert_secure(&reply, range);
    }
    for range in ["bytes=100000-", "bytes=200000-300000", "bytes=-0"] {
        let reply = ask(server.address, "GET", "/big.bin", &[("Range", range)]);
        assert_eq!(reply.status, 416, "{range}");
        assert_eq!(
            reply.header("content-range"),
            Some("bytes */100000"),
            "{range}"
        );
        assert_secure(&reply, range);
    }
    // Several ranges, or one that does not parse: the whole file.
    for range in ["bytes=0-1,5-6", "bytes=9-3", "lines=1-2"] {
        let reply = ask(server.address, "GET", "/big.bin", &[("Range", range)]);
        assert_eq!(reply.status, 200, "{range}");
        assert!(reply.body == bytes, "{range}");
    }
    // If-Range: a range of the version the client holds, else the whole.
    let etag = whole.header("etag").expect("an ETag");
    let same = ask(
        server.address,
        "GET",
        "/big.bin",
        &[("Range", "bytes=0-9"), ("If-Range", etag)],
    );
    assert_eq!(same.status, 206);
    let stale = ask(
        server.address,
        "GET",
        "/big.bin",
        &[("Range", "bytes=0-9"), ("If-Range", "\"old\"")],
    );
    assert_eq!((stale.status, stale.body.len()), (200, 100_000));
    // HEAD ignores Range (ranges are GET's alone).
    let head = ask(
        server.address,
        "HEAD",
        "/big.bin",
        &[("Range", "bytes=0-9")],
    );
    assert_eq!(
        (head.status, head.header("content-length")),
        (200, Some("100000"))
    );
}

#[test]
fn a_client_holding_this_version_gets_304() {
    let (root, _) = site("not-modified");
    put(&root, "main.js", "version one");
    let server = start(&root, limits());
    let first = get(server.address, "/main.js");
    let etag = first.header("etag").expect("an ETag").to_string();
    let modified = first.header("last-modified").expect("a date").to_string();
    assert_eq!(first.header("cache-control"), Some("no-cache"));
    for (name, value) in [
        ("If-None-Match", etag.as_str()),
        ("If-Modified-Since", modified.as_str()),
    ] {
        let reply = ask(server.address, "GET", "/main.js", &[(name, value)]);
        assert_eq!(reply.status, 304, "{name}");
        assert!(reply.body.is_empty(), "{name}");
        assert_eq!(reply.header("etag"), Some(etag.as_str()));
        assert_secure(&reply, name);
    }
    put(&root, "main.js", "version two, longer");
    let changed = ask(
        server.address,
        "GET",
        "/main.js",
        &[("If-None-Match", etag.as_str())],
    );
    assert_eq!(
        (changed.status, changed.text().as_str()),
        (200, "version two, longer")
    );
}

#[test]
fn every_kind_of_answer_carries_the_security_headers() {
    let (root, _) = site("headers");
    put(&root, "index.html", "home");
    let server = start(&root, limits());
    let etag = get(server.address, "/")
        .header("etag")
        .expect("etag")
        .to_string();
    let answers = [
        (200, get(server.address, "/")),
        (200, ask(server.address, "HEAD", "/", &[])),
        (
            206,
            ask(server.address, "GET", "/", &[("Range", "bytes=0-1")]),
        ),
        (
            304,
            ask(
                server.address,
                "GET",
                "/",
                &[("If-None-Match", etag.as_str())],
            ),
        ),
        (400, get(server.address, "/%ff")),
        (404, get(server.address, "/missing")),
        (404, ask(server.address, "HEAD", "/missing", &[])),
        (405, ask(server.address, "DELETE", "/", &[])),
        (
            416,
            ask(server.address, "GET", "/", &[("Range", "bytes=99-")]),
        ),
    ];
    for (status, reply) in &answers {
        assert_eq!(reply.status, *status);
        assert_secure(reply, &status.to_string());
    }
}
